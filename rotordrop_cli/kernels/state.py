"""Typed state, accumulators and output buffers of the drop transient (numba NamedTuples).

Every record is built from a layout table (name, shape in terms of the run's sizes): its
fields are named views into one flat buffer ``buf``, so a copy of the whole record (the
rollback of a failed trial step) is one slice assignment and adding a variable is one line
of its layout. Scalars are 1-element arrays (``st.t[0]``), mutable inside the kernels.

Sizes: ``n`` DOFs, ``nz`` controller states, ``m`` Newton DOFs (2 per auxiliary bearing,
then the actuator/sensor DOFs of nonlinear AMBs), ``nb`` auxiliary bearings, ``na``
nonlinear AMB axes, ``nst`` output stations, ``mm`` = m + nb Newton unknowns.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from rotordrop_cli.kernels import drop_stats
from rotordrop_cli.kernels.amb import N_AMB_OUT
from rotordrop_cli.kernels.contact import R0, RACE_R
from rotordrop_cli.kernels.jit import kernel
from rotordrop_cli.kernels.linalg import CSR

Shape = tuple[str | int, ...]

# columns of the per-bearing output row (results.transient.AUX_COLUMNS)
AUX_FX, AUX_FY, AUX_N, AUX_T, AUX_VT, AUX_DELTA, AUX_CONTACT, AUX_RACE = range(8)
N_AUX_OUT = 8

#: the integration state: everything a step reads and writes, rolled back as a whole
STATE_LAYOUT: tuple[tuple[str, Shape], ...] = (
    ("q", ("n",)),
    ("v", ("n",)),
    ("a", ("n",)),
    ("z", ("nz",)),  # controller states
    ("zd", ("nz",)),
    ("f", ("m",)),  # nonlinear forces at the Newton DOFs (contact + force-current AMBs)
    ("f_aux", ("m",)),  # auxiliary-bearing share of f at the state (energy audit)
    ("race_w", ("nb",)),  # inner-race speed (0 for fixed races)
    ("race_a", ("nb",)),  # inner-race acceleration
    ("amb", ("na", 3)),  # nonlinear AMB axes: coil currents i1, i2, powered flag (kernels.amb)
    ("t", (1,)),
    ("phi", (1,)),  # spin angle
    ("omega", (1,)),  # spin speed
    ("omega_dot", (1,)),
    ("torque", (1,)),  # friction torque of the auxiliary bearings (drag > 0)
    ("next_event", (1,)),  # index of the next AMB power event
    ("f_amb", ("na",)),  # force of each nonlinear AMB axis at the state (energy audit)
    ("e_contact", (1,)),  # elastic energy stored in the contacts
    ("e_bearings", (1,)),  # elastic energy stored in the linear bearings
    ("e_amb", (1,)),  # elastic energy stored in the linear-AMB stiffness
)

#: per-step accumulators (statistics at full rate, never from the decimated output)
ACC_LAYOUT: tuple[tuple[str, Shape], ...] = (
    ("peak", ("nb",)),  # peak |F| per auxiliary bearing
    ("t_peak", ("nb",)),
    ("r_max", ("nb",)),
    ("t_first", ("nb",)),  # first contact (-1: none)
    ("impacts", ("nb",)),
    ("in_contact", ("nb",)),
    ("e_friction", ("nb",)),  # slip work of the friction force
    ("delta_max", ("nb",)),
    ("race_max", ("nb",)),
    ("w_prev", ("nb",)),  # race speed at the previous step
    # energy audit (kernels.energy): work done on the rotor over the run [J]
    ("w_unbalance", (1,)),  # imbalance and blade-loss forces
    ("w_loads", (1,)),  # load steps, shock, decaying AMB preloads
    ("w_drive", (1,)),  # speed changes: gyroscopic Omega' G q and Omega G q' forces
    ("w_structural", (1,)),  # structural (rotor, pedestal, coupling) damping
    ("w_bearings", (1,)),  # linear bearings, net of their stored elastic energy
    ("w_amb", (1,)),  # AMBs (linear and nonlinear), net of their stored elastic energy
    ("w_contact", (1,)),  # auxiliary bearings, net of their elastic energy (dissipation)
    # speed balance of a coast-down (kernels.forcing.speed_balance): J (Omega_0 - Omega) =
    ("friction_impulse", (1,)),  # integral of the friction torque that drove the speed [N m s]
    ("drag_impulse", (1,)),  # integral of the bearing drag + windage torque [N m s]
)

#: work counters
COUNTER_LAYOUT: tuple[tuple[str, Shape], ...] = (
    ("steps", (1,)),
    ("newton_total", (1,)),
    ("newton_max", (1,)),
    ("n_out", (1,)),  # rows in the output buffer
    ("rk4_needed", (1,)),  # sub-steps the RK4 path asked for (status NEED_SUBSTEPS)
    ("calm", (1,)),  # adaptive step: consecutive steps below the calm error level
)

#: preallocated work arrays of the step kernels (no allocation inside the time loop)
WORK_LAYOUT: tuple[tuple[str, Shape], ...] = (
    ("qt", ("n",)),  # predictors
    ("vt", ("n",)),
    ("ql", ("n",)),  # linear response
    ("rhs", ("n",)),
    ("load0", ("n",)),
    ("qp", ("n",)),  # predicted state at t + h (right-hand-side corrections)
    ("vp", ("n",)),
    ("tmp", ("n",)),
    ("band", ("n",)),
    ("px", ("n",)),  # vectors in the band order (kernels.linalg.BandMatrices products)
    ("py", ("n",)),
    ("pz", ("n",)),
    ("dsol", ("n",)),  # dense solve (a small reduced model: kernels.linalg.dense_solve_ordered)
    ("u", ("mm",)),  # Newton unknowns, residual, update
    ("g", ("mm",)),
    ("du", ("mm",)),
    ("vs", ("m",)),
    ("fs", ("m",)),
    ("jq", ("m", "m")),
    ("jv", ("m", "m")),
    ("jr", ("m", "nb")),
    ("dtf", ("nb", 5)),
    ("jac", ("mm", "mm")),
    ("tang", ("m", "m")),  # nonzero entries of each column of the force tangent
    ("kidx", ("m", "m")),  # their rows
    ("kcnt", ("m",)),  # their count
    ("jac24", (2, 4)),
    ("race_idx", ("nb",)),  # position of each rotating race among the Newton unknowns
    ("info", ("nb", N_AUX_OUT)),
    ("amb_info", ("na", N_AMB_OUT)),
    ("z0", ("nz",)),
    ("rhs_z", ("nz",)),
    ("sup_k", ("ns", "ns")),
    ("sup_c", ("ns", "ns")),
    # RK4 stages
    ("k_v", (4, "n")),
    ("k_a", (4, "n")),
    ("k_z", (4, "nz")),
    ("k_r", (4, "nb")),
    ("k_w", (4,)),
    ("k_p", (4,)),
    ("s_q", ("n",)),
    ("s_v", ("n",)),
    ("s_z", ("nz",)),
    ("s_r", ("nb",)),
    ("s_ar", ("nb",)),
)


def _make(cls: Any, layout: Sequence[tuple[str, Shape]], dims: dict[str, int], dtype: Any) -> Any:
    shapes = [tuple(dims[s] if isinstance(s, str) else s for s in shape) for _, shape in layout]
    sizes = [math.prod(s) for s in shapes]
    buf = np.zeros(sum(sizes), dtype=dtype)
    views, start = [], 0
    for shape, size in zip(shapes, sizes, strict=True):
        views.append(buf[start : start + size].reshape(shape))
        start += size
    return cls(buf, *views)


def _record_type(name: str, layout: Sequence[tuple[str, Shape]]) -> Any:
    return NamedTuple(name, [("buf", np.ndarray)] + [(f, np.ndarray) for f, _ in layout])


State = _record_type("State", STATE_LAYOUT)
Accumulators = _record_type("Accumulators", ACC_LAYOUT)
Counters = _record_type("Counters", COUNTER_LAYOUT)
Work = _record_type("Work", WORK_LAYOUT)


def dims(n: int, nz: int, m: int, nb: int, na: int, ns: int = 0) -> dict[str, int]:
    """Sizes of the records (see the module docstring)."""
    return {"n": n, "nz": nz, "m": m, "nb": nb, "na": na, "mm": m + nb, "ns": ns}


def new_state(d: dict[str, int]) -> Any:
    return _make(State, STATE_LAYOUT, d, float)


def new_accumulators(d: dict[str, int]) -> Any:
    acc = _make(Accumulators, ACC_LAYOUT, d, float)
    acc.t_first[:] = -1.0
    return acc


def new_counters() -> Any:
    return _make(Counters, COUNTER_LAYOUT, {}, np.int64)


def new_work(d: dict[str, int]) -> Any:
    return _make(Work, WORK_LAYOUT, d, float)


def scalars(st: Any) -> dict[str, float]:
    """The scalar fields of a state as a dict (tests, progress)."""
    return {name: float(getattr(st, name)[0]) for name, shape in STATE_LAYOUT if shape == (1,)}


def carry_state(src: Any, d: dict[str, int]) -> Any:
    """A new state of sizes ``d`` with every field of ``src`` whose shape still fits."""
    st = new_state(d)
    for name, _ in STATE_LAYOUT:
        a, b = getattr(src, name), getattr(st, name)
        if a.shape == b.shape:
            b[...] = a
    return st


@kernel
def copy_into(src: Any, dst: Any) -> None:
    """dst = src (a whole record: state backup before a trial step, and its rollback)."""
    a, b = src.buf, dst.buf
    for i in range(a.shape[0]):
        b[i] = a[i]


class Output(NamedTuple):
    """Decimated output rows, flushed by the driver to ``HistoryWriter.append``."""

    t: np.ndarray  # (cap,)
    speed: np.ndarray  # (cap,)
    x: np.ndarray  # (cap, n_st, 2) station displacements
    v: np.ndarray  # (cap, n_st, 2) station velocities
    aux: np.ndarray  # (cap, n_aux, 8)
    amb: np.ndarray  # (cap, n_axes, 5) nonlinear AMB axes: i1, i2, i_c, F, saturated
    stations: CSR  # (2 n_st, n): row 2 j + c is the x (c 0) / y (c 1) of station j


@kernel
def store_row(st: Any, out: Output, cnt: Any, info: np.ndarray, amb_info: np.ndarray) -> None:
    """Append the state at its time as one output row (dropped if the buffer is full)."""
    k = cnt.n_out[0]
    if k >= out.t.shape[0]:
        return
    out.t[k] = st.t[0]
    out.speed[k] = st.omega[0]
    rec = out.stations  # a selection (full model) or rows of the reduction basis
    for j in range(out.x.shape[1]):
        for d in range(2):
            sq, sv = 0.0, 0.0
            for p in range(rec.indptr[2 * j + d], rec.indptr[2 * j + d + 1]):
                c = rec.indices[p]
                sq += rec.data[p] * st.q[c]
                sv += rec.data[p] * st.v[c]
            out.x[k, j, d] = sq
            out.v[k, j, d] = sv
    for b in range(info.shape[0]):
        for c in range(info.shape[1]):
            out.aux[k, b, c] = info[b, c]
    for a in range(amb_info.shape[0]):
        for c in range(amb_info.shape[1]):
            out.amb[k, a, c] = amb_info[a, c]
    cnt.n_out[0] = k + 1


@kernel
def record_step(
    st: Any,
    acc: Any,
    cnt: Any,
    out: Output,
    aux: np.ndarray,
    s_dofs: np.ndarray,
    info: np.ndarray,
    amb_info: np.ndarray,
    dt: float,
    div: float,
    row: bool,
    on_grid: bool,
    ds: drop_stats.DropStats,
) -> bool:
    """THE per-accepted-step update: peaks, impacts, friction energy, the drop-assessment
    statistics (:func:`~rotordrop_cli.kernels.drop_stats.update`), divergence check and
    (``row``) the output row. Returns True if diverged (a diverged step on the output grid
    is stored too; sub-steps of a halved step, ``on_grid`` False, never are)."""
    t = st.t[0]
    drop_stats.update(
        ds, t, st.phi[0], st.omega[0], st.q, st.v, s_dofs, aux,
        info[:, AUX_FX], info[:, AUX_FY], info[:, AUX_N], info[:, AUX_T], info[:, AUX_VT],
        info[:, AUX_RACE], dt,
    )  # fmt: skip
    diverged = False
    for b in range(aux.shape[0]):
        nf = info[b, AUX_N]
        fmag = math.hypot(info[b, AUX_FX], info[b, AUX_FY])
        x = st.q[s_dofs[2 * b]] - aux[b, 3]
        y = st.q[s_dofs[2 * b + 1]] - aux[b, 4]
        r = math.hypot(x, y)
        if fmag > acc.peak[b]:
            acc.peak[b] = fmag
            acc.t_peak[b] = t
        if r > acc.r_max[b]:
            acc.r_max[b] = r
        if info[b, AUX_DELTA] > acc.delta_max[b]:
            acc.delta_max[b] = info[b, AUX_DELTA]
        if abs(info[b, AUX_RACE]) > acc.race_max[b]:
            acc.race_max[b] = abs(info[b, AUX_RACE])
        touching = nf > 0.0
        if touching and acc.in_contact[b] == 0.0:
            acc.impacts[b] += 1.0
            if acc.t_first[b] < 0.0:
                acc.t_first[b] = t
        acc.in_contact[b] = 1.0 if touching else 0.0
        # slip work of the step: with the race speed by backward Euler the slip over the step
        # is v_t + R_r dw / 2 on average, so a fast spin-up is not under-counted
        w_race = info[b, AUX_RACE]
        slip = info[b, AUX_VT] + 0.5 * aux[b, RACE_R] * (w_race - acc.w_prev[b])
        acc.e_friction[b] += info[b, AUX_T] * slip * dt
        acc.w_prev[b] = w_race
        if not (r <= div * aux[b, R0]):
            diverged = True
    for i in range(st.q.shape[0]):
        if not math.isfinite(st.q[i]):
            diverged = True
            break
    cnt.steps[0] += 1
    if row or (diverged and on_grid):
        store_row(st, out, cnt, info, amb_info)
    return diverged
