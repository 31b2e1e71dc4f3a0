"""The drop-transient driver: phases, factorizations, chunks, step halving, status.

The kernels (:mod:`rotordrop_cli.kernels.stepper`) advance one step at a time inside
chunks and roll a failed trial step back; this loop owns everything between them: the
uniform output grid (t = k dt), the phase change at the drop (the dropped AMBs leave the
linear system), refactorization when the spin speed has moved by ``speed_tolerance`` (with
the bearing and AMB coefficients at the new speed), halving a step whose Newton iteration
failed (its sub-steps never become output rows), RK4 sub-step counts, streaming output,
progress, Ctrl-C, divergence, the energy audit's start and end, and the resumable
checkpoints between chunks (:mod:`.checkpoint`: written and restored there). What a
finished run reports (energy audit, result record) is :mod:`.outcome`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from typing import Any

import numpy as np

from rotordrop_cli.analyses import AnalysisError
from rotordrop_cli.analyses.static import static_equilibrium
from rotordrop_cli.analyses.transient import (
    amb_axes,
    drop_setup,
    operators,
    outcome,
    reduced,
    setup,
)
from rotordrop_cli.analyses.transient.checkpoint import Checkpointer
from rotordrop_cli.analyses.transient.end_window import EndWindow
from rotordrop_cli.analyses.transient.event_rows import EventRows
from rotordrop_cli.analyses.transient.event_rows import Settings as EventSettings
from rotordrop_cli.analyses.transient.grid import ratio_fit, stride_schedule
from rotordrop_cli.analyses.unbalance import synchronous_response
from rotordrop_cli.deck.assessment import Assessment
from rotordrop_cli.deck.transient import TransientAnalysis
from rotordrop_cli.kernels import amb as amb_kernel
from rotordrop_cli.kernels import stepper as sk
from rotordrop_cli.kernels.amb import N_AMB_OUT
from rotordrop_cli.kernels.contact import N_COLUMNS
from rotordrop_cli.kernels.forcing import load_response, prescribed_speed
from rotordrop_cli.kernels.linalg import csr
from rotordrop_cli.model.amb_linear import amb_linear_system
from rotordrop_cli.model.dofs import X, Y
from rotordrop_cli.model.reduction import ReducedModel
from rotordrop_cli.model.rotor import RotorModel
from rotordrop_cli.results.stream import HistoryWriter
from rotordrop_cli.results.transient import TransientResult

CHUNK = 2000  # steps per kernel call (progress and Ctrl-C granularity)
CORRECTOR = 1  # fixed-point passes of the speed and support correction (every tolerance)
MAX_RK4_SUBSTEPS = 10000  # per step; a stiffer contact is an error (use an implicit method)


@dataclass
class _Phase:
    """One phase: a fixed set of powered AMBs."""

    active: list[bool]
    ctl: sk.Control
    loads: Any  # force-form Loads of the implicit path
    en: sk.EnergyOps
    constant: tuple | None = None  # (linear system, supports) when no coefficient has a table


@dataclass
class _Run:
    """Mutable bookkeeping of one transient run."""

    opt: TransientAnalysis
    model: RotorModel
    aux: np.ndarray
    s_dofs: np.ndarray
    speed: object
    loads: setup.LoadVectors
    out: sk.Output
    acc: Any
    cnt: Any
    history: HistoryWriter | None
    ambs: amb_axes.NonlinearAMBs
    scheme: sk.Scheme
    axes: object = None  # AMBAxes of the current phase (controller-state indices move)
    bk: Any = None  # state backup of the kernels (rollback)
    wk: Any = None  # work buffers of the kernels
    halvings: int = 0
    factorizations: int = 0
    rk4_substeps: int = 1
    cache: dict = field(default_factory=dict)
    drop: drop_setup.Prepared | None = None  # drop assessment: full-rate statistics
    asmt: Assessment = field(default_factory=Assessment)
    ckpt: Checkpointer | None = None  # checkpoints (analyses/transient/checkpoint.py)
    phase_index: int = 0
    phase_omega: float = 0.0  # speed at the start of the phase (its linear system)
    e_start: float | None = None
    end_window: EndWindow | None = None  # stop_speed runs: the final window from the end
    ratio: int = 1  # adaptive step: the kernel steps ratio x dt (a power of two)
    err_tol: float = 0.0  # adaptive step: local error bound per step [m]
    dt_changes: int = 0
    ratio_steps: dict[int, int] = field(default_factory=dict)  # grid steps taken at each ratio
    events: EventRows | None = None  # thinned runs: full-rate rows around events (built lazily)
    events_off: bool = False  # no event rows in this run (no thinning, or event_window 0)

    def event_rows(self) -> EventRows | None:
        """The event-row thinning of this run (None without it: the kernel thins)."""
        if self.events is None and self.drop is not None and not self.events_off:
            s = EventSettings.of(self.opt, self.drop.stats.static_load, bool(self.model.ambs))
            self.events_off = s is None
            if s is not None:
                self.events = EventRows(s, len(self.aux))
        return self.events

    def flush(self, final: bool = False) -> None:
        """The kernel's rows to the history; with event rows (event_rows.py) thinned here,
        a tail held back for pre-triggers; ``final``: the run has ended, write it all."""
        k = int(self.cnt.n_out[0])
        if self.history is not None and (k or final):
            o = self.out
            rows = (o.t[:k], o.speed[:k], o.x[:k], o.v[:k], o.aux[:k], o.amb[:k])
            ev = self.event_rows()
            kept = rows if ev is None else ev.push(rows, final)
            if kept is not None and len(kept[0]):
                self.history.append(*kept)
            if final and ev is not None:
                self.history.write_event_windows(*ev.segments(), ev.not_kept, ev.budget_used)
        self.cnt.n_out[0] = 0


def _output(model: RotorModel, n_aux: int, n_axes: int, cap: int) -> sk.Output:
    ns = model.n_stations
    return sk.Output(
        np.zeros(cap),
        np.zeros(cap),
        np.zeros((cap, ns, 2)),
        np.zeros((cap, ns, 2)),
        np.zeros((cap, n_aux, sk.N_AUX_OUT)),
        np.zeros((cap, n_axes, N_AMB_OUT)),
        csr(model.station_recovery()),
    )


def scheme_of(opt: TransientAnalysis) -> sk.Scheme:
    """The deck's method as a scheme (data)."""
    if opt.method == "wilson":
        return sk.wilson(opt.theta)
    if opt.method == "rk4":
        return sk.RK4
    return sk.newmark(opt.beta, opt.gamma)


def _consistent_acceleration(
    run: _Run, ls: setup.LinearSystem, st: Any, phase: _Phase, first: bool
) -> None:
    """M a0 = F(t0) - (C + Omega G) v0 - (K + Omega' G) q0 - B z0 + F_aux(q0, v0).

    Also sets the forces and stored energies of the state for the energy audit, and stores
    the state as an output row when nothing is stored yet (t = 0).
    """
    n = ls.M.shape[0]
    loads = run.loads.responses(np.eye(n), ls.pinned)
    F = np.empty(n)
    w, wd = st.omega[0], st.omega_dot[0]
    load_response(loads, st.t[0], w, wd, st.phi[0], F)
    F -= (ls.C + w * ls.G) @ st.v + (ls.K + wd * ls.G) @ st.q
    F -= ls.amb.B @ st.z
    m = len(run.s_dofs)
    nb = len(run.aux)
    wk = run.wk
    info = wk.info
    info[:] = 0.0
    wk.amb_info[:] = 0.0
    if m:
        st.f[:] = 0.0
        sk.aux_forces(
            run.aux, st.q[run.s_dofs].copy(), st.v[run.s_dofs].copy(), w, st.race_w, st.f,
            wk.jq, wk.jv, wk.jr, wk.dtf, info, wk.jac24,
        )  # fmt: skip
        st.f_aux[:] = st.f
        for b in range(nb):
            st.race_a[b] = sk.race_acceleration(run.aux[b], info[b, sk.AUX_T], st.race_w[b])[0]
        for ax, p in enumerate(run.axes.table):
            ia = int(p[amb_kernel.ACT])
            f_a = amb_kernel.amb_force(
                p, st.q[run.s_dofs[ia]], st.z[int(p[amb_kernel.Z2])], st.amb[ax], 0.0,
                wk.amb_info[ax],
            )[0]  # fmt: skip
            st.f[ia] += f_a
            st.f_amb[ax] = f_a
        F[run.s_dofs] += st.f
        st.torque[0] = sk.friction_torque(run.aux, info)
    F[ls.pinned] = 0.0
    M = setup._decouple(ls.M, ls.pinned, 1.0)
    st.a[:] = np.linalg.solve(M, F)
    if ls.amb.n_z:
        st.zd[:] = ls.amb.A @ st.z + ls.amb.Eq @ st.q + ls.amb.Ev @ st.v
    # stored energies with this phase's supports: a dropped AMB's stiffness energy is removed
    en = phase.en
    e_amb = sk.support_energy(en.ambk, w, st.q, wk.sup_k, wk.sup_c)
    if not first:
        run.acc.w_amb[0] += e_amb - st.e_amb[0]
    st.e_amb[0] = e_amb
    st.e_bearings[0] = sk.support_energy(en.bearings, w, st.q, wk.sup_k, wk.sup_c)
    st.e_contact[0] = sum(
        float(sk.contact_energy(run.aux[b], info[b, sk.AUX_DELTA])) for b in range(nb)
    )
    if run.history is not None and run.history.n == 0:
        R = run.model.station_recovery()
        ns = run.model.n_stations
        run.history.append(
            np.array([st.t[0]]),
            np.array([w]),
            (R @ st.q).reshape(1, ns, 2),
            (R @ st.v).reshape(1, ns, 2),
            info.copy()[None],
            wk.amb_info.copy()[None],
        )


def _operators(run: _Run, phase: _Phase, dt: float, w_ref: float, wd_ref: float) -> tuple:
    """Operators of a factorization at (dt, Omega_ref, Omega'_ref), cached within a phase.

    The linear system (bearing, pedestal and AMB coefficients) is built at Omega_ref: the
    speed-dependent supports follow the speed at every refactorization.
    """
    key = (dt, w_ref, wd_ref)
    if key in run.cache:
        return run.cache[key]
    if len(run.cache) > 8:
        run.cache.clear()
    if phase.constant is not None:  # no speed table: the same coefficients at every speed
        ls, sup = phase.constant
    else:
        ls = setup.linear_system(run.model, phase.active, w_ref)
        sup = setup.support_tables(run.model, phase.active, w_ref)[0]
    if run.scheme.explicit:
        ex, loads = operators.explicit_operators(ls, run.s_dofs, run.loads, sup, w_ref)
        run.rk4_substeps = max(run.rk4_substeps, operators.rk4_substeps(ex, dt))
        ops: tuple = (ex, loads)
    else:
        h = run.scheme.theta * dt
        sch = run.scheme
        op = operators.implicit_operators(
            ls, run.s_dofs, h, sch.beta, sch.gamma, w_ref, wd_ref, sup
        )
        ops = (op, phase.loads)
    run.factorizations += 1
    run.cache[key] = ops
    return ops


def _advance(
    run: _Run,
    phase: _Phase,
    st: Any,
    t_base: float,
    dt: float,
    k0: int,
    n_steps: int,
    stride: int,
    depth: int,
    progress: Callable[[float], None] | None,
    ref: tuple[float, float] | None = None,
) -> int:
    """Advance n_steps of dt from grid index k0 (t = t_base + k dt), halving failed steps;
    return a kernel status code. ``stride`` 0: sub-steps of a halved step (no output rows).
    ``ref``: the factorization speeds to start with (a resumed run), else the state's.

    Adaptive steps (deck ``adaptive``, top level only): the kernel steps m dt with m a power
    of two (``run.ratio``), on the same grid (k advances by m); see :func:`.grid.ratio_fit`."""
    opt, cnt = run.opt, run.cnt
    done = 0
    w_ref, wd_ref = ref if ref is not None else (float(st.omega[0]), float(st.omega_dot[0]))
    base_stride = stride
    adaptive = depth == 0 and opt.adaptive is not None and not run.scheme.explicit
    while done < n_steps:
        k = min(CHUNK * max(run.ratio, 1), n_steps - done)
        stride, k = stride_schedule(opt, base_stride, k0 + done, k)
        m = ratio_fit(run.ratio, k0 + done, k, stride) if adaptive else 1
        dtk, n_k = dt * m, min(CHUNK, k // m)
        stride_k = stride // m if stride % m == 0 else 1  # m a multiple of the stride: every step
        ops, loads = _operators(run, phase, dtk, w_ref, wd_ref)
        grow = adaptive and 2 * m <= opt.max_ratio and ratio_fit(2 * m, 0, 2 * m, stride) == 2 * m
        cfg = sk.Settings(
            dtk, t_base, (k0 + done) // m, stride_k, opt.newton_rtol, opt.newton_atol,
            opt.newton_max_iter, w_ref, wd_ref, opt.speed_tolerance, opt.divergence_factor,
            opt.stop_speed or 0.0, CORRECTOR, run.err_tol if adaptive else 0.0, int(m > 1),
            int(grow), opt.adaptive.calm_steps if adaptive else 0,
        )  # fmt: skip
        before = int(cnt.steps[0])
        if run.scheme.explicit:
            status = sk.explicit_chunk(
                st, run.bk, run.wk, ops, phase.ctl, loads, run.speed, run.aux, run.s_dofs,
                cfg, n_k, run.rk4_substeps, run.out, run.acc, cnt, phase.en, run.drop.stats,
            )  # fmt: skip
        else:
            status = sk.implicit_chunk(
                st, run.bk, run.wk, ops, phase.ctl, loads, run.speed, run.aux, run.axes,
                run.s_dofs, run.scheme, cfg, n_k, run.out, run.acc, cnt, phase.en,
                run.drop.stats,
            )  # fmt: skip
        taken = (int(cnt.steps[0]) - before) * m
        done += taken
        if adaptive:
            run.ratio_steps[m] = run.ratio_steps.get(m, 0) + taken
        if status != sk.REFACTOR or int(cnt.n_out[0]) > 3 * (len(run.out.t) // 4) - 2:
            run.flush()  # a refactorization (every 1 % of speed in a spin-down) keeps rows
        if run.end_window is not None:
            run.end_window.after_chunk(run.drop.stats, float(st.t[0]), float(st.omega[0]))
        if progress is not None:
            progress(float(st.t[0]))
        if status == sk.REFACTOR:
            w_ref, wd_ref = float(st.omega[0]), float(st.omega_dot[0])
        elif status == sk.DT_EVENT:  # impacts and lift-offs at dt
            run.ratio, run.dt_changes = 1, run.dt_changes + 1
        elif status == sk.DT_REDUCE or (status == sk.NEWTON_FAILED and m > 1):
            run.ratio, run.dt_changes = m // 2, run.dt_changes + 1  # the step is redone
        elif status == sk.DT_GROW:
            run.ratio, run.dt_changes = 2 * m, run.dt_changes + 1
        elif status == sk.NEED_SUBSTEPS:
            need = int(cnt.rk4_needed[0])
            if need > MAX_RK4_SUBSTEPS:
                raise AnalysisError(
                    f"analyses.transient.dt: at t = {st.t[0]:.6g} s the contact is too stiff "
                    f"for rk4 at dt = {dt:g} s (it needs {need} sub-steps per step, more "
                    f"than {MAX_RK4_SUBSTEPS}); use method = 'newmark' or a smaller dt"
                )
            run.rk4_substeps = max(run.rk4_substeps, need)
        elif status == sk.NEWTON_FAILED:
            if depth >= opt.max_halvings:
                return sk.NEWTON_FAILED
            run.halvings += 1
            steps_before = int(cnt.steps[0])
            sub = _advance(run, phase, st, float(st.t[0]), dt / 2, 0, 2, 0, depth + 1, None)
            if sub == sk.STOPPED and stride > 0:  # stopped within a halved step: keep its row
                sk.store_row(st, run.out, cnt, run.wk.info, run.wk.amb_info)
                run.flush()
            if sub != sk.DONE:
                return sub
            cnt.steps[0] = steps_before + 1  # the two half steps count as one step
            done += 1
            if adaptive:
                run.ratio_steps[1] = run.ratio_steps.get(1, 0) + 1
            kk = k0 + done
            st.t[0] = t_base + kk * dt  # back on the grid exactly
            if stride > 0 and kk % stride == 0:
                sk.store_row(st, run.out, cnt, run.wk.info, run.wk.amb_info)
                run.flush()
        elif status in (sk.DIVERGED, sk.STOPPED):
            return status
        if depth == 0 and run.ckpt is not None:  # on the grid, between chunks
            run.ckpt.after_chunk(run, st, k0 + done, w_ref, wd_ref)
    run.flush()
    return sk.DONE


def solve_transient(
    model: RotorModel,
    opt: TransientAnalysis,
    history: HistoryWriter | None = None,
    progress: Callable[[float], None] | None = None,
    assessment: Assessment | None = None,
    checkpoint: Checkpointer | None = None,
) -> TransientResult:
    """Run the drop transient; stream histories to ``history``; return headline figures
    and the drop assessment against ``assessment`` (deck ``[assessment]``; default criteria
    when None). ``checkpoint`` writes checkpoints and, holding a saved one, resumes from it
    (its history already restored into ``history``)."""
    wall = time.perf_counter()
    full = model  # static, modal and dt checks; the time loop may run on a reduced model
    names = [a.name for a in model.ambs]
    dropped = set(names if opt.drop.ambs == "all" else opt.drop.ambs)
    preloads: dict[str, np.ndarray] = {}
    q_static = np.zeros(model.n_dof)
    if model.ambs or opt.initial in ("static", "steady"):
        # AMB preloads (and bias currents) come from the static analysis: a failure is an error
        q_static, static = static_equilibrium(model)
        preloads = {k: np.array(v) for k, v in static.amb_preloads.items()}
    aux = np.array([setup.aux_parameters(a, opt.contact_ramp) for a in model.aux_bearings])
    aux = aux.reshape(-1, N_COLUMNS)
    check = None
    if opt.reduction is not None:  # Craig-Bampton: boundary DOFs keep their meaning
        model, check = reduced.reduce_for(full, opt, aux)
        q_static = model.reduce_state(q_static)
    d = model.dofs
    s_list = [d.node(model.node_of(a.station), c) for a in model.aux_bearings for c in (X, Y)]
    fc = setup.is_force_current(model)
    n_z_lin = setup.linear_system(full, [not f for f in fc], 0.0).amb.n_z - 4 * sum(fc)
    ambs = amb_axes.nonlinear_amb_axes(model, opt, preloads, s_list, n_z_lin)
    if opt.method == "rk4" and any(fc):
        raise AnalysisError(
            "analyses.transient.method: force-current AMBs need the implicit "
            "path (newmark or wilson), not rk4"
        )
    s_dofs = np.array(s_list, dtype=np.int64)
    speed = setup.speed_parameters(opt, model)
    linear_preloads = {
        a.name: preloads[a.name]
        for a, f in zip(model.ambs, fc, strict=True)
        if not f and a.name in preloads
    }
    t_drop = opt.drop.time if dropped else 0.0
    t_unbalance = 0.0 if opt.initial == "steady" else t_drop  # steady: running before the drop
    loads = setup.load_vectors(model, opt, linear_preloads, dropped, t_drop, t_unbalance)
    cap = 4 * (CHUNK // opt.output_stride + 2)  # rows of four chunks (flushes: _advance)
    n_axes = len(ambs.names)
    nb, m, n = len(aux), len(s_dofs), model.n_dof
    acc = sk.new_accumulators(sk.dims(n, 0, m, nb, n_axes))
    run = _Run(
        opt, model, aux, s_dofs, speed, loads, _output(model, nb, n_axes, cap), acc,
        sk.new_counters(), history, ambs, scheme_of(opt), ckpt=checkpoint,
    )  # fmt: skip

    n_total = int(round(opt.t_end / opt.dt))
    n_pre = min(int(round(t_drop / opt.dt)), n_total)
    # drop assessment: static loads, ratings, dt adequacy, the full-rate statistics
    run.asmt = assessment if assessment is not None else Assessment()
    powered = set(names) - dropped
    run.drop = drop_setup.prepare(
        full, opt, run.asmt, aux, speed, powered, t_drop, n_total * opt.dt
    )
    if opt.adaptive is not None:
        if not len(aux):
            raise AnalysisError(
                "analyses.transient.adaptive: step size control needs auxiliary bearings "
                "(its tolerance is a fraction of their clearance)"
            )
        run.err_tol = opt.adaptive.tolerance * float(np.min(run.drop.stats.clearance))
    if opt.stop_speed is not None:  # the run may end before t_end: window from its end
        win = run.drop.stats.window
        run.end_window = EndWindow.open(run.drop.stats, float(win[1] - win[0]), 0.0)
    phases = []
    if n_pre > 0:
        phases.append((n_pre, [True] * len(names)))
    phases.append((n_total - n_pre, [n not in dropped for n in names]))

    w0, wd0 = prescribed_speed(speed, 0.0)
    st = sk.new_state(sk.dims(n, 0, m, nb, n_axes))
    st.amb[:, 0] = ambs.bias_p
    st.amb[:, 1] = ambs.bias_n
    st.amb[:, 2] = 1.0
    st.q[:] = q_static if opt.initial in ("static", "steady") else 0.0
    st.omega[0], st.omega_dot[0] = w0, wd0
    status, message = sk.DONE, ""
    z_prev, owner_prev = np.zeros(0), np.zeros(0, dtype=int)
    if opt.initial == "steady":
        z_prev, owner_prev = _steady_start(model, full, st, w0)
    e_start: float | None = None
    k_grid = 0
    saved = checkpoint.saved if checkpoint is not None else None
    try:
        for ip, (n_steps, active) in enumerate(phases):
            resumed = saved is not None and ip == saved.phase
            if n_steps <= 0 or (saved is not None and ip < saved.phase):
                k_grid += n_steps
                continue
            w_phase = saved.values["phase_omega"] if resumed else float(st.omega[0])
            ls = setup.linear_system(model, active, w_phase)
            run.cache.clear()  # factorizations belong to one phase's linear system
            z = np.zeros(ls.amb.n_z)  # carry controller states of AMBs still powered
            for i, owner in enumerate(ls.amb.state_amb):
                same = np.flatnonzero(owner_prev == owner)
                if len(same):
                    k = int(np.sum(ls.amb.state_amb[:i] == owner))
                    z[i] = z_prev[same[k]]
            en = setup.energy_operators(model, ls, active, loads, s_dofs, nb, ambs.axes.table)
            ns = max(len(en.bearings.dofs), len(en.ambk.dofs), 1)
            ns = max(ns, len(setup.support_tables(model, active, 0.0)[0].dofs))
            dm = sk.dims(n, ls.amb.n_z, m, nb, n_axes, ns)
            st = sk.carry_state(st, dm)
            st.z[:] = z
            st.zd[:] = 0.0
            run.bk, run.wk = sk.new_state(dm), sk.new_work(dm)
            table = run.ambs.axes.table.copy()  # FC controller states follow the linear ones
            table[:, amb_kernel.Z2] = ls.amb.n_z - 2 * n_axes + 2 * np.arange(n_axes) + 1
            run.axes = amb_kernel.AMBAxes(table, run.ambs.axes.events)
            phase = _Phase(active, ls.control, setup.force_loads(loads, ls.pinned, n), en)
            sup0 = setup.support_tables(model, active, w_phase)[0]
            if len(sup0.w) == 1:
                phase.constant = (ls, sup0)
            k_start, ref = k_grid, None
            if resumed:  # the saved state, counters and factorizations; no new t = 0 row
                e_start, k_start, ref = checkpoint.restore(  # type: ignore[union-attr]
                    run, st, partial(_operators, run, phase)
                )
                saved = None
            else:
                _consistent_acceleration(run, ls, st, phase, first=e_start is None)
                if e_start is None:
                    e_start = outcome.energy_of(run, st)
            run.phase_index, run.phase_omega, run.e_start = ip, w_phase, e_start
            status = _advance(
                run, phase, st, 0.0, opt.dt, k_start, k_grid + n_steps - k_start,
                opt.output_stride, 0, progress, ref,
            )  # fmt: skip
            k_grid += n_steps
            z_prev, owner_prev = st.z.copy(), ls.amb.state_amb.copy()
            if status == sk.STOPPED:  # a spin-down reached its stop speed: the run ends here
                message = (
                    f"stopped: |speed| fell below stop_speed {opt.stop_speed:g} rad/s "
                    f"at t = {st.t[0]:.6g} s"
                )
                break
            if status != sk.DONE:
                break
    except KeyboardInterrupt:
        run.flush()
        status, message = -1, "interrupted by the user (Ctrl-C); results up to then are kept"
    if opt.stop_speed is not None and status == sk.DONE:
        message = f"stop_speed {opt.stop_speed:g} rad/s not reached by t_end"
    label = {
        sk.DONE: "ok",
        sk.STOPPED: "ok",
        sk.DIVERGED: "diverged",
        sk.NEWTON_FAILED: "newton_failed",
        -1: "interrupted",
    }[status]
    if status == sk.DIVERGED:
        message = (
            f"diverged at t = {st.t[0]:.6g} s: radial motion beyond "
            f"{opt.divergence_factor:g} x clearance or non-finite state"
        )
    elif status == sk.NEWTON_FAILED:
        message = (
            f"Newton failed at t = {st.t[0]:.6g} s after {opt.max_halvings} step "
            "halvings; reduce dt or check the contact stiffness"
        )
    run.flush(final=True)  # event rows: the held tail and the final window
    energy = outcome.energy_audit(run, st, e_start)
    if run.end_window is not None:
        run.end_window.finish(run.drop.stats, float(st.t[0]), float(st.omega[0]))
    return outcome.summarize(run, st, label, message, time.perf_counter() - wall, energy, check)


def _steady_start(
    model: RotorModel, full: RotorModel, st: Any, w0: float
) -> tuple[np.ndarray, np.ndarray]:
    """Add the synchronous unbalance response at w0 (all AMBs powered, full model) to the
    state at t = 0 (reduced coordinates when ``model`` is reduced).

    q = q_static + Re(Q), q' = Re(j w0 Q); returns the controller states Re(Z) and
    their owners (AMB index) to carry into the first phase.
    """
    Q, Z = synchronous_response(full, w0)
    q, v = Q.real, (1j * w0 * Q).real
    if isinstance(model, ReducedModel):
        q, v = model.reduce_state(q), model.reduce_state(v)
    st.q[:] += q
    st.v[:] = v
    return Z.real.copy(), amb_linear_system(full, w0).state_amb.copy()
