"""Build the kernel operands of the drop transient from a model and its deck options.

Everything here runs once per run (or once per factorization), in NumPy.
Pinned DOFs (rigid bearings) are kept in the arrays but decoupled: their rows
and columns of M, C, K are replaced by the identity in the effective matrix
and their loads are zero, so they stay at zero and indices stay those of the
:class:`~rotordrop_cli.model.dofs.DofMap`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from rotordrop_cli.deck.aux_bearing import PiecewiseContact
from rotordrop_cli.deck.schema import AMBForceCurrent, AuxBearing
from rotordrop_cli.deck.transient import (
    CoastDown,
    ConstantSpeed,
    LinearSpeed,
    TableSpeed,
    TransientAnalysis,
)
from rotordrop_cli.kernels import amb as ak
from rotordrop_cli.kernels import contact as ck
from rotordrop_cli.kernels.energy import EnergyOps
from rotordrop_cli.kernels.forcing import COASTDOWN, CONSTANT, LINEAR, TABLE, Loads, SpeedParams
from rotordrop_cli.kernels.linalg import (
    band_matrices,
    bandwidth_order,
    csr,
    half_bandwidth,
)
from rotordrop_cli.kernels.newmark import Control
from rotordrop_cli.kernels.supports import Supports, coefficients_at
from rotordrop_cli.model.amb_linear import AMBLinearSystem, amb_linear_system
from rotordrop_cli.model.dofs import X, Y
from rotordrop_cli.model.rotor import RotorModel, bearing_matrices


def aux_parameters(aux: AuxBearing, ramp: float) -> np.ndarray:
    """One row of the contact parameter table (see :mod:`rotordrop_cli.kernels.contact`)."""
    p = np.zeros(ck.N_COLUMNS)
    p[ck.R0] = aux.clearance
    p[ck.RADIUS] = aux.contact_radius
    p[ck.OX], p[ck.OY] = aux.offset
    p[ck.DAMP] = aux.damping
    p[ck.DMODE] = {"contact": ck.DAMP_CONTACT, "vector": ck.DAMP_VECTOR, "always": ck.DAMP_ALWAYS}[
        aux.damping_mode
    ]
    p[ck.VREG] = aux.friction_velocity
    p[ck.RAMP] = ramp
    if aux.race is not None:
        p[ck.RACE_J] = aux.race.inertia
        p[ck.RACE_T0] = aux.race.drag_torque
        p[ck.RACE_C] = aux.race.drag_viscous
    p[ck.RACE_R] = aux.contact_radius
    if aux.rolling_stiffness is not None:
        p[ck.HERTZ_K] = aux.rolling_stiffness.k
        p[ck.HERTZ_N] = aux.rolling_stiffness.exponent
    if aux.race is not None and aux.race.radius is not None:
        p[ck.RACE_R] = aux.race.radius
    c = aux.contact
    if isinstance(c, PiecewiseContact):
        p[ck.KIND] = ck.PIECEWISE
        p[ck.NLAY] = len(c.layers)
        start, force = aux.clearance, 0.0
        for j, layer in enumerate(c.layers):
            p[ck.K0 + j] = layer.k
            p[ck.RS0 + j] = start
            p[ck.MU0 + j] = layer.mu
            p[ck.F0 + j] = force
            if layer.until is not None:  # continuous in r (eq. 23 and 27 corrected)
                force += layer.k * (layer.until - start)
                start = layer.until
    else:
        p[ck.KIND] = ck.POWER_LAW
        p[ck.NLAY] = len(c.terms)
        for j, term in enumerate(c.terms):
            p[ck.K0 + j] = term.k
            p[ck.RS0 + j] = term.a
        p[ck.MU0] = c.mu
    return p


def speed_parameters(opt: TransientAnalysis, model: RotorModel) -> SpeedParams:
    sp = opt.speed
    p = np.zeros(9)
    tt, ww = np.zeros(2), np.zeros(2)
    if isinstance(sp, ConstantSpeed):
        p[:2] = CONSTANT, sp.speed
    elif isinstance(sp, LinearSpeed):
        p[:5] = LINEAR, sp.start, sp.slope, sp.t_start, sp.t_end
    elif isinstance(sp, CoastDown):
        J = sp.polar_inertia if sp.polar_inertia is not None else model.mass_properties.polar
        p[:2] = COASTDOWN, sp.start
        p[5:9] = J, sp.drag_constant, sp.drag_viscous, sp.drag_quadratic
    elif isinstance(sp, TableSpeed):
        p[:2] = TABLE, sp.speeds[0]
        tt, ww = np.array(sp.times), np.array(sp.speeds)
    return SpeedParams(p, tt, ww)


@dataclass(frozen=True)
class LinearSystem:
    """Linear matrices of one phase (a fixed set of powered AMBs), full DOF layout."""

    M: np.ndarray
    C: np.ndarray  # rotor + bearings + AMB damping, no gyroscopics
    K: np.ndarray  # rotor + bearings + AMB stiffness
    G: np.ndarray
    amb: AMBLinearSystem
    pinned: np.ndarray
    omega_bearings: float  # speed at which bearing/AMB coefficients were taken

    @cached_property
    def banded(self) -> Banded:
        """M, C, K, G by diagonals in a bandwidth-minimizing order (pinned DOFs zeroed)."""
        perm, w = band_order(self)
        d = band_matrices(
            [_decouple(A, self.pinned, 0.0) for A in (self.M, self.C, self.K, self.G)], perm, w
        ).d
        inv = np.empty_like(perm)
        inv[perm] = np.arange(len(perm))
        return Banded(perm, w, d[0], d[1], d[2], d[3], inv[np.asarray(self.pinned, dtype=int)])

    @cached_property
    def dense_banded(self) -> tuple[np.ndarray, ...]:
        """M, C, K, G as dense matrices in the band order (a small dense model)."""
        bd = self.banded
        return tuple(_dense_of(d) for d in (bd.M, bd.C, bd.K, bd.G))

    @property
    def control(self) -> Control:
        return Control(
            np.ascontiguousarray(self.amb.A),
            np.ascontiguousarray(self.amb.Eq),
            np.ascontiguousarray(self.amb.Ev),
        )


@dataclass(frozen=True)
class Banded:
    """The linear matrices of a phase in diagonal storage (kernels.linalg.BandMatrices)."""

    perm: np.ndarray
    w: int
    M: np.ndarray  # (2 w + 1, n)
    C: np.ndarray
    K: np.ndarray
    G: np.ndarray
    pinned: np.ndarray  # band positions of the pinned DOFs


def is_force_current(model: RotorModel) -> list[bool]:
    return [isinstance(a.controller, AMBForceCurrent) for a in model.ambs]


def _nonlinear_controllers(
    model: RotorModel,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """PID + low-pass states (eq. 9) of the force-current AMBs: (A, Eq, Ev, owner).

    Two states per axis, x then y per AMB: z1 = integral of x_s, z2 = i_c.
    """
    n = model.n_dof
    blocks, eq, ev, owner = [], [], [], []
    for i, a in enumerate(model.ambs):
        ctl = a.controller
        if not isinstance(ctl, AMBForceCurrent):
            continue
        sensor = model.node_of(a.sensor_station if a.sensor_station is not None else a.station)
        for axis, pid in ((X, ctl.x), (Y, ctl.y or ctl.x)):
            wc = 2.0 * np.pi * pid.fc
            js = model.dofs.node(sensor, axis)
            blocks.append(np.array([[0.0, 0.0], [wc * pid.ci, -wc]]))
            e = np.zeros((2, n))
            e[0, js], e[1, js] = 1.0, wc * pid.cp
            v = np.zeros((2, n))
            v[1, js] = wc * pid.cd
            eq.append(e)
            ev.append(v)
            owner += [i, i]
    if not blocks:
        return np.zeros((0, 0)), np.zeros((0, n)), np.zeros((0, n)), np.zeros(0, dtype=int)
    from scipy.linalg import block_diag

    return block_diag(*blocks), np.vstack(eq), np.vstack(ev), np.array(owner, dtype=int)


def linear_system(model: RotorModel, active: list[bool], omega: float) -> LinearSystem:
    """Linear matrices with the powered linear AMBs; force-current AMBs keep only their
    controller states here (their force is nonlinear, see :mod:`rotordrop_cli.kernels.amb`)."""
    Kb, Cb = bearing_matrices(model, omega)
    fc = is_force_current(model)
    lin = amb_linear_system(model, omega, [a and not f for a, f in zip(active, fc, strict=True)])
    A2, Eq2, Ev2, own2 = _nonlinear_controllers(model)
    amb = AMBLinearSystem(
        K=lin.K,
        C=lin.C,
        A=np.block([[lin.A, np.zeros((lin.n_z, len(A2)))], [np.zeros((len(A2), lin.n_z)), A2]]),
        Eq=np.vstack([lin.Eq, Eq2]),
        Ev=np.vstack([lin.Ev, Ev2]),
        B=np.hstack([lin.B, np.zeros((model.n_dof, len(A2)))]),
        state_amb=np.concatenate([lin.state_amb, own2]).astype(int),
    )
    return LinearSystem(
        M=np.array(model.M),
        C=model.C + Cb + amb.C,
        K=model.K + Kb + amb.K,
        G=np.array(model.G),
        amb=amb,
        pinned=np.array(model.pinned),
        omega_bearings=omega,
    )


def _decouple(A: np.ndarray, pinned: np.ndarray, diag: float) -> np.ndarray:
    A = A.copy()
    A[pinned, :] = 0.0
    A[:, pinned] = 0.0
    A[pinned, pinned] = diag
    return A


@dataclass(frozen=True)
class LoadVectors:
    """Loads in force units: constant, unbalance, decaying preload and shock DOFs."""

    base: np.ndarray  # (n,) gravity + preloads that stay on
    unb: np.ndarray  # (n_u, 4) [m e, angle, t_on, 0]
    unb_dofs: np.ndarray  # (2 n_u,) x, y DOF of each unbalance
    pre: np.ndarray  # (n_p,) decaying preload values
    pre_dofs: np.ndarray  # (n_p,)
    decay: np.ndarray  # [t_drop, tau]
    shock_dirs: np.ndarray  # (2, n): M e_x, M e_y (inertial load of a unit acceleration)
    shock: np.ndarray  # (n_s, 3)
    step_dofs: np.ndarray  # (2 n_l,) x, y DOF of each load step
    steps: np.ndarray  # (n_l, 4) [t_on, ramp, fx, fy]

    def responses(self, solve: np.ndarray, pinned: np.ndarray) -> Loads:
        """Loads as responses: ``solve`` is K_eff^-1 (implicit) or M^-1 (explicit)."""
        base = self.base.copy()
        base[pinned] = 0.0
        shock = self.shock_dirs.copy()
        shock[:, pinned] = 0.0
        return Loads(
            base=solve @ base,
            unb_h=np.ascontiguousarray(solve[:, self.unb_dofs].T),
            unb=self.unb,
            pre_h=np.ascontiguousarray(solve[:, self.pre_dofs].T),
            pre=self.pre,
            decay=self.decay,
            shock_h=np.ascontiguousarray(shock @ solve.T),
            shock=self.shock,
            step_h=np.ascontiguousarray(solve[:, self.step_dofs].T),
            steps=self.steps,
        )


def load_vectors(
    model: RotorModel,
    opt: TransientAnalysis,
    preloads: dict[str, np.ndarray],
    dropped: set[str],
    t_drop: float = 0.0,
    t_unbalance: float | None = None,
) -> LoadVectors:
    """Loads of the run; the deck imbalance acts from ``t_unbalance`` (default the drop time
    ``t_drop``: the paper's worst case), dropped AMB preloads decay from ``t_drop``."""
    t_unbalance = t_drop if t_unbalance is None else t_unbalance
    d = model.dofs
    base = model.gravity_force()
    pre, pre_dofs = [], []
    gone = t_drop <= 0.0 and opt.drop.decay_time == 0.0  # dropped preloads never act
    for a in model.ambs:
        if a.name not in preloads or (gone and a.name in dropped):
            continue
        node = model.node_of(a.station)
        dofs = [d.node(node, X), d.node(node, Y)]
        if a.name in dropped:
            pre += list(preloads[a.name])
            pre_dofs += dofs
        else:
            base[dofs] += preloads[a.name]
    unb, unb_dofs = [], []
    for node, me, ang in model.unbalance:
        unb.append([me, ang, t_unbalance, 0.0])
        unb_dofs += [d.node(int(node), X), d.node(int(node), Y)]
    for b in opt.blade_loss:
        node = model.node_of(b.station)
        unb.append([b.amount, b.angle, b.time, 0.0])
        unb_dofs += [d.node(node, X), d.node(node, Y)]
    steps, step_dofs = [], []
    for ld in opt.loads:
        node = model.node_of(ld.station)
        steps.append([ld.time, ld.ramp, ld.fx, ld.fy])
        step_dofs += [d.node(node, X), d.node(node, Y)]
    shock = np.zeros((0, 3))
    if opt.shock is not None:
        shock = np.column_stack([opt.shock.times, opt.shock.ax, opt.shock.ay])
    return LoadVectors(
        base=base,
        unb=np.array(unb, dtype=float).reshape(-1, 4),
        unb_dofs=np.array(unb_dofs, dtype=int),
        pre=np.array(pre, dtype=float),
        pre_dofs=np.array(pre_dofs, dtype=int),
        decay=np.array([t_drop, opt.drop.decay_time]),
        shock_dirs=np.vstack([model.translation_force(X), model.translation_force(Y)]),
        shock=shock,
        step_dofs=np.array(step_dofs, dtype=int),
        steps=np.array(steps, dtype=float).reshape(-1, 4),
    )


def _speed_grid(model: RotorModel) -> np.ndarray:
    """Union of the speed breakpoints of every bearing and AMB coefficient table."""
    pts: list[float] = []
    for b in model.bearings:
        if len(b.speeds) > 1:
            pts += list(b.speeds)
    for a in model.ambs:
        speeds = getattr(a.controller, "speeds", None)
        if speeds:
            pts += list(speeds)
    return np.unique(np.array(pts, dtype=float)) if len(pts) > 1 else np.zeros(1)


def _table(
    mats: list[tuple[np.ndarray, np.ndarray]], grid: np.ndarray, pinned: np.ndarray, w: float
) -> Supports:
    pattern = sum(np.abs(k) + np.abs(c) for k, c in mats)
    dofs = np.flatnonzero(np.asarray(pattern).sum(axis=0) + np.asarray(pattern).sum(axis=1))
    dofs = np.setdiff1d(dofs, pinned).astype(np.int64)
    ix = np.ix_(dofs, dofs)
    K = np.array([k[ix] for k, _ in mats]).reshape(len(grid), len(dofs), len(dofs))
    C = np.array([c[ix] for _, c in mats]).reshape(len(grid), len(dofs), len(dofs))
    sup = Supports(dofs, grid, K, C, np.zeros((len(dofs),) * 2), np.zeros((len(dofs),) * 2))
    coefficients_at(sup, w, sup.K_ref, sup.C_ref)
    return sup


def support_tables(
    model: RotorModel, active: list[bool], omega_ref: float
) -> tuple[Supports, Supports, Supports]:
    """Speed-dependent supports of a phase as tables on the union of their breakpoints:
    (bearings and AMBs together for the right-hand-side change, bearings, linear AMBs),
    each with its coefficients at ``omega_ref`` (the factorization's speed)."""
    grid = _speed_grid(model)
    fc = is_force_current(model)
    lin = [a and not f for a, f in zip(active, fc, strict=True)]
    bear, amb = [], []
    for w in grid:
        bear.append(bearing_matrices(model, float(w)))
        a = amb_linear_system(model, float(w), lin)
        amb.append((a.K, a.C))
    both = [(kb + ka, cb + ca) for (kb, cb), (ka, ca) in zip(bear, amb, strict=True)]
    pinned = np.asarray(model.pinned)
    return (
        _table(both, grid, pinned, omega_ref),
        _table(bear, grid, pinned, omega_ref),
        _table(amb, grid, pinned, omega_ref),
    )


def energy_operators(
    model: RotorModel,
    ls: LinearSystem,
    active: list[bool],
    loads: LoadVectors,
    s_dofs: np.ndarray,
    n_aux: int,
    amb_table: np.ndarray,
) -> EnergyOps:
    """Force matrices and load DOFs of the energy audit (kernels/energy.py) of one phase."""
    _, bear, amb = support_tables(model, active, 0.0)
    B = ls.amb.B.copy()
    B[ls.pinned] = 0.0
    shock = loads.shock_dirs.copy()
    shock[:, ls.pinned] = 0.0
    Cs, G = _decouple(model.C, ls.pinned, 0.0), _decouple(ls.G, ls.pinned, 0.0)
    return EnergyOps(
        Cs=csr(Cs),
        G=csr(G),
        B=csr(B),
        bearings=bear,
        ambk=amb,
        amb_dofs=np.array([s_dofs[int(p[ak.ACT])] for p in amb_table], dtype=np.int64),
        aux_dofs=np.ascontiguousarray(s_dofs[: 2 * n_aux], dtype=np.int64),
        unb_dofs=loads.unb_dofs.astype(np.int64),
        pre_dofs=loads.pre_dofs.astype(np.int64),
        step_dofs=loads.step_dofs.astype(np.int64),
        shock_f=np.ascontiguousarray(shock),
        Cs_t=_columns_if_dense(Cs),
        G_t=_columns_if_dense(G),
    )


def _columns_if_dense(A: np.ndarray) -> np.ndarray:
    """A by columns (rows of A^T) when more than half its entries are not zero (a reduced
    model: kernels.linalg.dense_form), else (0, 0) (the sparse form)."""
    if A.size and np.count_nonzero(A) > 0.5 * A.size:
        return np.ascontiguousarray(A.T)
    return np.zeros((0, 0))


_ORDERS: dict[tuple[int, int], tuple[np.ndarray, int]] = {}  # by pattern: phases reuse them


def band_order(ls: LinearSystem) -> tuple[np.ndarray, int]:
    """Reverse Cuthill-McKee order and half bandwidth of every matrix of the step (M, C,
    K, G and the condensed linear-AMB coupling B (Eq + Ev)), whatever the speed."""
    amb = ls.amb
    pattern = np.abs(ls.M) + np.abs(ls.C) + np.abs(ls.K) + np.abs(ls.G)
    if amb.n_z:  # B (I - h/2 A)^-1 (Eq + c1 Ev): the states an AMB's states reach through A
        reach = (np.abs(amb.A) + np.eye(amb.n_z)) > 0
        for _ in range(int(np.ceil(np.log2(amb.n_z))) + 1):
            reach = (reach.astype(float) @ reach) > 0
        pattern = pattern + np.abs(amb.B) @ reach @ (np.abs(amb.Eq) + np.abs(amb.Ev))
    pattern = _decouple(pattern, ls.pinned, 1.0) != 0
    n = pattern.shape[0]
    key = (n, hash(np.packbits(pattern).tobytes()))
    if key not in _ORDERS:
        if len(_ORDERS) > 32:
            _ORDERS.clear()
        perm = bandwidth_order(pattern) if n > 1 else np.arange(n, dtype=np.int64)
        _ORDERS[key] = (perm, half_bandwidth(pattern, perm))
    return _ORDERS[key]


def _dense_of(d: np.ndarray) -> np.ndarray:
    """The square matrix of a diagonal storage d[w + o, i] = A[i, i + o]."""
    w = (d.shape[0] - 1) // 2
    n = d.shape[1]
    i = np.broadcast_to(np.arange(n), d.shape)
    j = i + np.arange(-w, w + 1)[:, None]
    ok = (j >= 0) & (j < n)
    A = np.zeros((n, n))
    A[i[ok], j[ok]] = d[ok]
    return A


def force_loads(loads: LoadVectors, pinned: np.ndarray, n: int) -> Loads:
    """Loads of the implicit path, in force form (unit response rows)."""
    return loads.responses(np.eye(n), pinned)
