"""Set-up of the drop assessment: static load per aux bearing, dt adequacy, the statistics.

Runs once per transient, in NumPy: the static load of each auxiliary bearing (rotor
resting on them, AMBs off), the periods the time step must resolve (paper: dt <=
T_cr / 20), and the preallocated :class:`~rotordrop_cli.kernels.drop_stats.DropStats`
with the thermal-network operators of every step size the run may take.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rotordrop_cli.analyses import AnalysisError
from rotordrop_cli.deck.assessment import Assessment, Rating
from rotordrop_cli.deck.transient import CoastDown, TransientAnalysis
from rotordrop_cli.kernels import contact as ck
from rotordrop_cli.kernels import thermal as th
from rotordrop_cli.kernels.drop_stats import OVER_LEVELS, DropStats
from rotordrop_cli.kernels.forcing import SpeedParams, prescribed_speed
from rotordrop_cli.model.dofs import X, Y
from rotordrop_cli.model.rotor import RotorModel, bearing_matrices

N_TEMPERATURE_SAMPLES = 2001  # temperature history: fixed times, independent of output_stride
ANGLE_RADIUS = 0.5  # whirl angle tracked while r >= this x clearance
STEPS_WARN, STEPS_ERROR = 20.0, 5.0  # steps per period: warn below 20 (paper T/20), error below 5


def static_aux_loads(model: RotorModel, powered_ambs: set[str] | None = None) -> np.ndarray:
    """Static load per auxiliary bearing [N]: K q = F_gravity with the aux-bearing stations
    pinned, linear bearings elastic, AMBs off (those in ``powered_ambs`` hold their station
    centred). NaN when the rotor is not supported that way."""
    d = model.dofs
    K = model.K + bearing_matrices(model, 0.0)[0]
    F = model.gravity_force()
    aux_dofs = [[d.node(model.node_of(a.station), c) for c in (X, Y)] for a in model.aux_bearings]
    pins = {i for g in aux_dofs for i in g} | {int(i) for i in model.pinned}
    for a in model.ambs:
        if powered_ambs and a.name in powered_ambs:
            n = model.node_of(a.station)
            pins |= {d.node(n, X), d.node(n, Y)}
    pinned = sorted(pins)
    free = np.setdiff1d(np.arange(d.n_dof), pinned)
    Kff = K[np.ix_(free, free)]
    if len(free) and _condition(Kff) > 1e14:
        return np.full(len(aux_dofs), np.nan)
    q = np.zeros(d.n_dof)
    q[free] = np.linalg.solve(Kff, F[free])
    residual = K @ q - F
    return np.array([float(np.hypot(*residual[g])) for g in aux_dofs])


def _symmetric(A: np.ndarray) -> bool:
    return bool(np.allclose(A, A.T, rtol=1e-12, atol=0.0))


def _condition(A: np.ndarray) -> float:
    """2-norm condition number (symmetric: |eigenvalue| ratio, 4x cheaper than the SVD)."""
    if _symmetric(A):
        lam = np.abs(np.linalg.eigvalsh(A))
        return float(lam.max() / lam.min()) if lam.min() > 0 else np.inf
    return float(np.linalg.cond(A))


def _eigenvalues(K: np.ndarray, M: np.ndarray) -> np.ndarray:
    """Real parts of the eigenvalues of M^-1 K (symmetric pair: the generalized symmetric
    solver, several times cheaper than the dense non-symmetric one)."""
    if _symmetric(K) and _symmetric(M):
        from scipy.linalg import LinAlgError, eigh

        try:
            return eigh(K, M, eigvals_only=True)
        except LinAlgError:  # M not positive definite: the general solver below
            pass
    return np.linalg.eigvals(np.linalg.solve(M, K)).real


def effective_ratings(model: RotorModel, asmt: Assessment) -> list[Rating | None]:
    """Ratings per aux bearing: ``[assessment.ratings]`` by name, else the bearing's own."""
    names = [a.name for a in model.aux_bearings]
    for name in asmt.ratings:
        if name not in names:
            raise AnalysisError(
                f"assessment.ratings.'{name}': no auxiliary bearing of that name "
                f"(aux bearings: {names or 'none'})"
            )
    out: list[Rating | None] = []
    for a in model.aux_bearings:
        if a.name in asmt.ratings:
            out.append(asmt.ratings[a.name])
        elif a.ratings is not None:
            out.append(Rating(**a.ratings.model_dump()))
        else:
            out.append(None)
    return out


@dataclass(frozen=True)
class Period:
    """A period the time step must resolve."""

    what: str
    period: float  # s

    def steps(self, dt: float) -> float:
        return self.period / dt


def _max_spin(speed: SpeedParams, opt: TransientAnalysis) -> float:
    if isinstance(opt.speed, CoastDown):
        return abs(opt.speed.start)
    ts = np.linspace(0.0, opt.t_end, 401)
    w = [abs(prescribed_speed(speed, float(t))[0]) for t in ts]
    return float(max(max(w), np.abs(speed.table_w).max(initial=0.0)))


def contact_stiffness(p: np.ndarray) -> float:
    """Stiffest contact tangent of one bearing (piecewise: max k_j; power law at 10 % r0)."""
    n = int(p[ck.NLAY])
    if int(p[ck.KIND]) == ck.POWER_LAW:
        d = 0.1 * p[ck.R0]
        return float(sum(p[ck.K0 + j] * p[ck.RS0 + j] * d ** (p[ck.RS0 + j] - 1) for j in range(n)))
    return float(p[ck.K0 : ck.K0 + n].max())


def periods(
    model: RotorModel,
    opt: TransientAnalysis,
    asmt: Assessment,
    speed: SpeedParams,
    aux: np.ndarray,
    static_load: np.ndarray,
) -> list[Period]:
    """Spin period, the highest mode below the cut-off (rotor on the first contact layers,
    linear bearings, AMBs off) and the contact "mode" of each bearing (the journal's share
    of the mass, static load / g, on the stiffest contact layer)."""
    out: list[Period] = []
    w_max = _max_spin(speed, opt)
    if w_max > 0:
        out.append(Period(f"spin period at {w_max * 30 / np.pi:.0f} rpm", 2 * np.pi / w_max))
    cutoff = asmt.mode_cutoff if asmt.mode_cutoff is not None else 5.0 * w_max / (2 * np.pi)
    d = model.dofs
    K = model.K + bearing_matrices(model, 0.0)[0]
    for b, a in enumerate(model.aux_bearings):
        n = model.node_of(a.station)
        for c in (X, Y):
            K[d.node(n, c), d.node(n, c)] += aux[b, ck.K0]
    free = np.setdiff1d(np.arange(d.n_dof), model.pinned)
    if cutoff > 0 and len(free):
        lam = _eigenvalues(K[np.ix_(free, free)], model.M[np.ix_(free, free)])
        f = np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi)
        below = f[(f > 0) & (f <= cutoff)]
        if len(below):
            out.append(
                Period(
                    f"highest mode below {cutoff:.0f} Hz ({below.max():.0f} Hz)", 1 / below.max()
                )
            )
    g = float(np.hypot(*model.gravity))
    mass = model.mass_properties.mass
    for b, a in enumerate(model.aux_bearings):
        m = static_load[b] / g if g > 0 and np.isfinite(static_load[b]) else 0.0
        if not m > 0:
            m = mass / max(len(model.aux_bearings), 1)
        k = contact_stiffness(aux[b])
        out.append(Period(f"contact mode at {a.name}", 2 * np.pi * np.sqrt(m / k)))
    return out


def dt_adequacy(dt: float, found: list[Period], allow_coarse: bool) -> tuple[str, ...]:
    """Warnings when dt > T/20 of a period; an AnalysisError when dt > T/5 (unless allowed)."""
    warnings = []
    for p in found:
        n = p.steps(dt)
        if n < STEPS_ERROR and not allow_coarse:
            raise AnalysisError(
                f"analyses.transient.dt: {dt:g} s is {n:.1f} steps per {p.what} "
                f"(T = {p.period:.3g} s); at least {STEPS_ERROR:g} are needed and "
                f"{STEPS_WARN:g} recommended (paper: dt <= T/20); reduce dt or set "
                "assessment.allow_coarse_dt = true"
            )
        if n < STEPS_WARN:
            warnings.append(
                f"coarse time step: dt = {dt:g} s is {n:.1f} steps per {p.what} "
                f"(T = {p.period:.3g} s), fewer than the {STEPS_WARN:g} recommended (T/20)"
            )
    return tuple(warnings)


def window_of(opt: TransientAnalysis, asmt: Assessment, t_end: float) -> tuple[float, float]:
    """Final window [t_end - w, t_end], w = assessment.window or min(0.1 s, t_end / 4)."""
    w = asmt.window if asmt.window is not None else min(0.1, 0.25 * t_end)
    return max(t_end - w, 0.0), t_end


def thermal_operators(
    asmt: Assessment, n_aux: int, dt: float, levels: int
) -> tuple[np.ndarray, ...]:
    """(op_phi, op_gam, op_psi, op_lam, to_ambient, capacity) for dt / 2^k, k < levels."""
    n = th.N_NODES
    ops = (
        np.zeros((levels, n_aux, n, n)),
        np.zeros((levels, n_aux, n)),
        np.zeros((levels, n_aux, n, n)),
        np.zeros((levels, n_aux, n)),
    )
    to_amb = np.zeros((n_aux, n))
    cap = np.ones((n_aux, n))
    t = asmt.thermal
    if t is None:
        return (*ops, to_amb, cap)
    net = th.chain_network(
        (
            t.capacity_journal,
            t.capacity_inner_race,
            t.capacity_balls,
            t.capacity_outer_race,
            t.capacity_housing,
        ),
        t.g_journal_ambient,
        t.g_inner_balls,
        t.g_balls_outer,
        t.g_outer_housing,
        t.g_housing_ambient,
        t.share_shaft,
    )
    for k in range(levels):
        mats = th.step_operators(net, dt / 2**k)
        for b in range(n_aux):
            for op, m in zip(ops, mats, strict=True):
                op[k, b] = m
    to_amb[:] = net.to_ambient
    cap[:] = net.capacity
    return (*ops, to_amb, cap)


def new_drop_stats(
    model: RotorModel,
    opt: TransientAnalysis,
    asmt: Assessment,
    aux: np.ndarray,
    static_load: np.ndarray,
    t_drop: float,
    t_end: float,
) -> tuple[DropStats, np.ndarray]:
    """Preallocated statistics of a run of ``t_end`` (and the node heat capacities)."""
    nb = len(model.aux_bearings)
    c = np.array([a.clearance for a in model.aux_bearings], dtype=float).reshape(nb)
    w = static_load.copy()
    ok = np.isfinite(w) & (w > 0)
    lo, hi = asmt.force_band
    over = np.full((nb, len(OVER_LEVELS)), np.inf)
    over[ok] = np.outer(w[ok], OVER_LEVELS)
    # levels of the thermal operators: dt_max / 2^k down to the smallest halved step
    dt_top = opt.dt * opt.max_ratio
    levels = opt.max_halvings + 1 + opt.max_ratio.bit_length() - 1
    phi, gam, psi, lam, to_amb, cap = thermal_operators(asmt, nb, dt_top, levels)
    growth = np.zeros((nb, th.N_NODES))
    tn = asmt.thermal
    if tn is not None and tn.thermal_growth:
        for b, a in enumerate(model.aux_bearings):
            r_race = a.race.radius if a.race is not None and a.race.radius else a.contact_radius
            growth[b, th.JOURNAL] = tn.expansion_journal * a.contact_radius
            growth[b, th.INNER_RACE] = -tn.expansion_inner_race * r_race
    n_samples = N_TEMPERATURE_SAMPLES if tn is not None else 1
    z = np.zeros(nb)
    ds = DropStats(
        static_load=np.where(ok, w, 0.0),
        clearance=c,
        hysteresis=asmt.hysteresis * c,
        angle_radius=ANGLE_RADIUS * c,
        band_lo=np.where(ok, lo * w, 0.0),
        band_hi=np.where(ok, hi * w, np.inf),
        over_force=over,
        window=np.array(window_of(opt, asmt, t_end)),
        t_drop=np.array([t_drop]),
        omega_floor=np.sqrt(max(float(np.hypot(*model.gravity)), 1e-300) / c),
        touching=z.copy(),
        armed=np.ones(nb),
        episodes=z.copy(),
        episode_peak=z.copy(),
        episode_peak_sum=z.copy(),
        over_count=np.zeros((nb, len(OVER_LEVELS))),
        peak=z.copy(),
        t_peak=z.copy(),
        first_contact=np.full(nb, -1.0),
        r_max=z.copy(),
        impulse=z.copy(),
        contact_time=z.copy(),
        friction_work=z.copy(),
        race_prev=z.copy(),
        t_unsettled=z.copy(),
        d_integral=z.copy(),
        v_integral=z.copy(),
        t_after=z.copy(),
        whirl_angle=z.copy(),
        angle_prev=np.full(nb, np.nan),
        angle_tracked=z.copy(),
        extreme=np.zeros((nb, 2)),
        onset=np.full((nb, 2), -1.0),
        angle_at_onset=np.zeros((nb, 2)),
        spin_at_onset=np.zeros((nb, 2)),
        spin_prev=np.zeros(1),
        win_started=np.zeros(1),
        win_time=np.zeros(1),
        win_spin0=np.zeros(1),
        win_angle0=z.copy(),
        win_episodes=z.copy(),
        win_contact_time=z.copy(),
        win_impulse=z.copy(),
        win_force_max=z.copy(),
        win_normal_min=np.full(nb, np.inf),
        win_normal_max=z.copy(),
        win_r_min=np.full(nb, np.inf),
        win_r_max=z.copy(),
        win_moments=np.zeros((nb, 5)),
        thermal_on=np.array([1.0 if tn is not None else 0.0]),
        dt0=np.array([dt_top]),
        theta=np.zeros((nb, th.N_NODES)),
        scratch=np.zeros(th.N_NODES),
        op_phi=phi,
        op_gam=gam,
        op_psi=psi,
        op_lam=lam,
        to_ambient=to_amb,
        heat_lost=z.copy(),
        theta_max=z.copy(),
        growth=growth,
        closure=z.copy(),
        sample_every=np.array([t_end / (n_samples - 1) if n_samples > 1 else np.inf]),
        sample_n=np.ones(1),  # sample 0: ambient at t = 0
        sample_t=np.zeros(n_samples),
        sample_theta=np.zeros((n_samples, nb, th.N_NODES)),
    )
    return ds, cap


@dataclass(frozen=True)
class Prepared:
    """What the driver keeps of the assessment set-up."""

    stats: DropStats
    static_load: np.ndarray  # N per aux bearing (NaN: not supported that way)
    ratings: list[Rating | None]
    warnings: tuple[str, ...]
    capacity: np.ndarray  # (nb, 5) J/K of the thermal nodes


def prepare(
    model: RotorModel,
    opt: TransientAnalysis,
    asmt: Assessment,
    aux: np.ndarray,
    speed: SpeedParams,
    powered_ambs: set[str],
    t_drop: float,
    t_end: float,
) -> Prepared:
    """Static loads, ratings, dt adequacy (may raise AnalysisError) and the statistics."""
    static = static_aux_loads(model, powered_ambs)
    ratings = effective_ratings(model, asmt)
    warnings: tuple[str, ...] = ()
    if opt.method != "rk4":  # RK4 sub-steps to its stability limit, which resolves them
        warnings = dt_adequacy(
            opt.dt, periods(model, opt, asmt, speed, aux, static), asmt.allow_coarse_dt
        )
    ds, cap = new_drop_stats(model, opt, asmt, aux, static, t_drop, t_end)
    return Prepared(ds, static, ratings, warnings, cap)
