"""Damped eigenvalues, Campbell diagram, log decrement and whirl direction.

At each spin speed Omega the first-order system over x = [q, q', z]
(:mod:`rotordrop_cli.analyses.amb_state_space`: rotor, bearings at Omega, gyroscopics
Omega G, linear AMBs with their controller states z) has eigenvalues
s = sigma + j omega_d. For each mode

    log decrement  delta = -2 pi sigma / omega_d
    damping ratio  zeta  = -sigma / |s|       (delta = 2 pi zeta / sqrt(1 - zeta^2))

and the whirl direction follows from the rotor part of the mode shape:
x = Re(X e^{st}), y = Re(Y e^{st}) turns from +x to +y (forward, with the
spin) when sum Im(X conj(Y)) > 0.

Solvers: a dense eigen-solve of the state matrix (``dense``), sparse
shift-invert Arnoldi (ARPACK) about s = 0 on the balanced pencil for the
modes of lowest |s| on large models (``arnoldi``,
:mod:`rotordrop_cli.analyses.sparse_eigen`: a banded factorization, once
per model), or the QZ algorithm on the descriptor pencil when some DOFs
carry no mass (``qz``, massless shafts).

The modes kept at each speed are the oscillatory eigenvalues (Im s > 0) of
lowest |s|, listed by damped frequency. Degenerate pairs (isotropic rotor at
rest, or no gyroscopics) are rotated into their forward and backward
circular combinations so that whirl and tracking are defined. Modes are
tracked across speeds by the modal assurance criterion
MAC = |u^H v|^2 / (|u|^2 |v|^2) of the complex shapes (optimal assignment),
so Campbell curves follow a mode through crossings.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg as sla
from scipy.optimize import brentq, linear_sum_assignment
from threadpoolctl import threadpool_limits

from rotordrop_cli.analyses import AnalysisError
from rotordrop_cli.analyses.amb_state_space import (
    SecondOrderSystem,
    descriptor,
    mass_is_regular,
    second_order_system,
    standard_form,
)
from rotordrop_cli.analyses.sparse_eigen import StatePencil, dense_shift_invert
from rotordrop_cli.deck.stability import StabilityAnalysis
from rotordrop_cli.model.amb_linear import amb_linear_system
from rotordrop_cli.model.dofs import TX, TY, X, Y
from rotordrop_cli.model.rotor import RotorModel, speed_dependent
from rotordrop_cli.results.types import StabilityResult

#: state size above which "auto" uses shift-invert Arnoldi for the lowest modes
ARNOLDI_MIN_STATES = 160
#: above this state size Arnoldi works on the sparse pencil (factored once), below on the
#: dense state matrix (one O(N^3) LU per speed): measured crossover 208 states dense faster
#: (0.48 vs 0.67 s, 51 speeds), 408 and 552 states the pencil (0.83 vs 0.95 s, 0.84 vs 1.60 s)
SPARSE_MIN_STATES = 400
#: an eigenvalue with Re s > STABLE_TOL |s| is unstable (round-off leaves undamped modes at ~0)
STABLE_TOL = 1e-8
WHIRL_PLANAR = 0.02  # |whirl ratio| below this: planar (straight-line) whirl
_DEGENERATE = 1e-7
_OSCILLATORY = 1e-3  # Im s > 1e-3 |s|: an oscillatory mode (else a real pole)


@dataclass(frozen=True)
class DampedModes:
    """Oscillatory modes at one spin speed, by damped frequency.

    ``shapes`` are the rotor-DOF parts of the eigenvectors on all model DOFs
    (pinned DOFs zero), shape (n, n_dof), complex.
    """

    omega: float
    s: np.ndarray  # (n,) complex eigenvalues, Im > 0, ascending Im
    shapes: np.ndarray  # (n, n_dof) complex
    whirl_ratio: np.ndarray  # (n,)
    max_real_part: float  # over every computed eigenvalue (incl. real ones)
    stable: bool  # no computed eigenvalue with Re s > 1e-8 |s| + 1e-9 (undamped counts as stable)
    solver: str
    n_states: int

    @property
    def frequencies(self) -> np.ndarray:
        return self.s.imag

    @property
    def log_dec(self) -> np.ndarray:
        return -2.0 * np.pi * self.s.real / self.s.imag

    @property
    def damping_ratio(self) -> np.ndarray:
        return -self.s.real / np.abs(self.s)

    @property
    def whirl(self) -> np.ndarray:
        return whirl_sign(self.whirl_ratio)


def whirl_sign(ratio: np.ndarray) -> np.ndarray:
    """+1 forward, -1 backward, 0 planar (|ratio| < WHIRL_PLANAR), as int."""
    r = np.asarray(ratio)
    return np.where(r > WHIRL_PLANAR, 1, np.where(r < -WHIRL_PLANAR, -1, 0)).astype(int)


def _live_states(sys: SecondOrderSystem) -> np.ndarray:
    """Controller states that act on the rotor or on another state.

    An integrator state with Ci = 0 feeds nothing: its eigenvalue s = 0 is
    neither observable in nor controllable from the rotor, so it is left out.
    """
    off = sys.A - np.diag(np.diag(sys.A))
    return np.flatnonzero(np.any(sys.B != 0, axis=0) | np.any(off != 0, axis=0))


def _keep_states(sys: SecondOrderSystem, keep: np.ndarray) -> SecondOrderSystem:
    return replace(
        sys, B=sys.B[:, keep], A=sys.A[np.ix_(keep, keep)], Eq=sys.Eq[keep], Ev=sys.Ev[keep]
    )


class _Assembler:
    """State matrices vs spin speed, assembled once when only Omega G depends on speed.

    Dense matrices (``at``) are built on first use; the sparse shift-invert
    operator (``pencil``) is factored once unless the supports depend on speed.
    """

    def __init__(self, model: RotorModel):
        self.model = model
        self.varies = speed_dependent(model)
        sys0 = second_order_system(model, 0.0, amb_linear_system(model, 0.0))
        self.live = _live_states(sys0)
        self.sys0 = _keep_states(sys0, self.live)
        self.regular = mass_is_regular(self.sys0.M)
        self.free = self.sys0.free
        n = self.sys0.n
        self.n_states = 2 * n + self.sys0.n_z
        self.n_real = self.sys0.n_z  # real poles expected among the lowest eigenvalues
        self._base: np.ndarray | None = None
        self._pencil: StatePencil | None = None
        self._scale: np.ndarray | None = None  # balancing of the sparse pencil
        self.scale: np.ndarray | None = None  # balancing of the dense state matrix

    def _dense_base(self) -> None:
        n = self.sys0.n
        self._base = self._matrices(self.sys0)
        Gf = self.model.G[np.ix_(self.free, self.free)]
        self._dG = np.zeros_like(self._base)
        if self.regular:
            self._dG[n : 2 * n, n : 2 * n] = -sla.cho_solve(sla.cho_factor(self.sys0.M), Gf)
        else:
            self._E = descriptor(self.sys0)[0]
            self._dG[n : 2 * n, n : 2 * n] = -Gf

    def _matrices(self, sys: SecondOrderSystem) -> np.ndarray:
        if self.regular:
            return standard_form(sys)
        E, A = descriptor(sys)
        self._E = E
        return A

    def _system(self, omega: float) -> SecondOrderSystem:
        sys = second_order_system(self.model, omega, amb_linear_system(self.model, omega))
        return _keep_states(sys, self.live)

    def at(self, omega: float) -> tuple[np.ndarray, np.ndarray | None]:
        """(A, E) at spin speed ``omega``; E is None for the standard form x' = A x."""
        if self.varies:
            A = self._matrices(self._system(omega))
        else:
            if self._base is None:
                self._dense_base()
            A = self._base + omega * self._dG
        return A, (None if self.regular else self._E)

    def pencil(self, omega: float) -> tuple[StatePencil, float]:
        """Sparse shift-invert operator and the speed to evaluate it at (Omega G added there)."""
        if not self.varies and self._pencil is not None:
            return self._pencil, omega
        sys = self._system(omega) if self.varies else self.sys0
        Gf = self.model.G[np.ix_(self.free, self.free)]
        pen = StatePencil(sys.K, sys.D, Gf, sys.M, sys.B, sys.Eq, sys.Ev, sys.A, self._scale)
        self._scale = pen.scale
        if self.varies:
            return pen, 0.0  # D of the system at omega already holds omega G
        self._pencil = pen
        return pen, omega


def _eig_dense(A: np.ndarray, E: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    if E is None:
        return sla.eig(A, check_finite=False)
    alpha_beta, V = sla.eig(A, E, homogeneous_eigvals=True, check_finite=False)
    alpha, beta = alpha_beta
    scale = np.maximum(np.abs(alpha), np.abs(beta))
    scale[scale == 0] = 1.0
    finite = np.abs(beta) > 1e-9 * scale
    # a massless DOF gives an infinite eigenvalue (beta = 0 up to round-off)
    return alpha[finite] / beta[finite], V[:, finite]


#: tilts enter the whirl form weighted by this fraction of the rotor length: translations
#: decide the whirl; tilts only when the translations vanish (a pure conical mode)
TILT_WEIGHT = 1e-3


def _whirl_components(model: RotorModel, shapes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x-like and y-like parts of each row of ``shapes``: [x, l theta_y] and [y, -l theta_x].

    The slopes dx/dz = theta_y and dy/dz = -theta_x whirl like x and y; l is
    :data:`TILT_WEIGHT` times the rotor length, so a pure tilt (conical) mode has a
    whirl direction too.
    """
    d = model.dofs
    z = np.asarray(model.node_z, dtype=float)
    ell = TILT_WEIGHT * max(float(z.max() - z.min()), 1e-3) if z.size else 1.0
    a = np.concatenate([shapes[:, d.rotor_dofs(X)], ell * shapes[:, d.rotor_dofs(TY)]], axis=1)
    b = np.concatenate([shapes[:, d.rotor_dofs(Y)], -ell * shapes[:, d.rotor_dofs(TX)]], axis=1)
    return a, b


def _whirl_ratio(model: RotorModel, shapes: np.ndarray) -> np.ndarray:
    """2 sum Im(a conj b) / sum(|a|^2 + |b|^2) per row of ``shapes`` (a, b: x-like, y-like)."""
    a, b = _whirl_components(model, shapes)
    num = 2.0 * np.sum(np.imag(a * np.conj(b)), axis=1)
    den = np.sum(np.abs(a) ** 2 + np.abs(b) ** 2, axis=1)
    den[den == 0] = 1.0
    return num / den


def _split_degenerate(model: RotorModel, s: np.ndarray, shapes: np.ndarray) -> np.ndarray:
    """Rotate each degenerate pair of shapes into its forward and backward circular modes.

    The rotated shapes are scaled to unit length (the MAC of :func:`_mac` needs it).
    """
    shapes = shapes.copy()
    i = 0
    while i < len(s) - 1:
        if abs(s[i + 1] - s[i]) <= _DEGENERATE * abs(s[i]):
            V = shapes[[i, i + 1]]  # (2, n_dof)
            x, y = (p.T for p in _whirl_components(model, V))  # (n_parts, 2)
            # forwardness form W = 2 sum Im(a conj b) = c^H H c, H = j (A^H B - B^H A)
            H = 1j * (x.conj().T @ y - y.conj().T @ x)
            N = x.conj().T @ x + y.conj().T @ y
            H = 0.5 * (H + H.conj().T)
            N = 0.5 * (N + N.conj().T)
            try:
                _, c = sla.eigh(H, N)
            except np.linalg.LinAlgError:
                i += 2
                continue
            W = _normalize((V.T @ c[:, ::-1]).T)  # forward (largest) first
            shapes[i], shapes[i + 1] = W[0], W[1]
            i += 2
        else:
            i += 1
    return shapes


def _normalize(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    n[n == 0] = 1.0
    return v / n


def _modes_from(
    model: RotorModel,
    omega: float,
    lam: np.ndarray,
    V: np.ndarray,
    free: np.ndarray,
    n_keep: int,
    solver: str,
    n_states: int,
) -> DampedModes:
    n = len(free)
    finite = np.isfinite(lam)
    lam, V = lam[finite], V[:, finite]
    max_re = float(lam.real.max()) if lam.size else np.nan
    stable = bool(np.all(lam.real <= STABLE_TOL * np.abs(lam) + 1e-9))
    osc = lam.imag > _OSCILLATORY * np.abs(lam)
    lam, V = lam[osc], V[:, osc]
    pick = np.argsort(np.abs(lam), kind="stable")[:n_keep]
    pick = pick[np.argsort(lam[pick].imag, kind="stable")]
    s = lam[pick]
    full = np.zeros((len(pick), model.n_dof), dtype=complex)
    full[:, free] = V[:n, pick].T
    full = _split_degenerate(model, s, _normalize(full))
    return DampedModes(omega, s, full, _whirl_ratio(model, full), max_re, stable, solver, n_states)


def _choose(solver: str, asm: _Assembler, k: int) -> str:
    if not asm.regular:
        return "qz"
    if solver == "auto":
        return "arnoldi" if asm.n_states > ARNOLDI_MIN_STATES and k < asm.n_states // 2 else "dense"
    return solver


def _solve(asm: _Assembler, omega: float, n_keep: int, solver: str) -> DampedModes:
    n_z = asm.sys0.n_z
    k = min(2 * n_keep + n_z + 4, asm.n_states - 2)
    method = _choose(solver, asm, k)
    found = None
    if method == "arnoldi":
        if asm.n_states > SPARSE_MIN_STATES:
            pencil, at = asm.pencil(omega)
            eigs = lambda k: pencil.eigs(at, k)  # noqa: E731
        else:
            A = asm.at(omega)[0]
            if asm.scale is None:
                asm.scale = sla.matrix_balance(A, permute=False, separate=True)[1][0]
            eigs = lambda k: dense_shift_invert(A, k, asm.scale)  # noqa: E731
        # room for the wanted pairs and the real poles met last time within their radius
        k = min(2 * n_keep + asm.n_real + 2, asm.n_states - 2)
        while (found := eigs(k)) is not None:
            lam = found[0]
            osc = lam.imag > _OSCILLATORY * np.abs(lam)
            if int(osc.sum()) >= n_keep or k >= asm.n_states - 2:
                radius = np.sort(np.abs(lam[osc]))[n_keep - 1] if osc.sum() >= n_keep else np.inf
                asm.n_real = int(np.sum(~osc & (lam.imag >= 0) & (np.abs(lam) <= radius)))
                break
            k = min(k + 2 * n_keep, asm.n_states - 2)
    if found is None:
        method = "dense" if method == "arnoldi" else method
        found = _eig_dense(*asm.at(omega))
    lam, V = found
    return _modes_from(asm.model, omega, lam, V, asm.free, n_keep, method, asm.n_states)


def damped_modes(
    model: RotorModel, omega: float, n_modes: int = 12, solver: str = "auto"
) -> DampedModes:
    """The ``n_modes`` oscillatory modes of lowest |s| at spin speed ``omega`` [rad/s].

    ``solver``: "auto", "dense" or "arnoldi" (a model with massless DOFs always uses QZ).
    """
    return _solve(_Assembler(model), omega, n_modes, solver)


def all_eigenvalues(model: RotorModel, omega: float) -> np.ndarray:
    """Every finite eigenvalue [1/s] at spin speed ``omega`` (dense or QZ), shape (n,).

    Controller integrator states with Ci = 0 (which feed nothing) are left out.
    """
    A, E = _Assembler(model).at(omega)
    return _eig_dense(A, E)[0]


def _mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """MAC between rows of ``a`` (n_a, n) and ``b`` (n_b, n), both unit norm: (n_a, n_b)."""
    return np.abs(a.conj() @ b.T) ** 2


def _track(
    prev: np.ndarray, prev_f: np.ndarray, cand: DampedModes
) -> tuple[np.ndarray, np.ndarray]:
    """Assign each previous tracked shape to one candidate: (index, MAC) per tracked mode."""
    mac = _mac(prev, cand.shapes)
    f = cand.frequencies
    rel = np.abs(f[None, :] - prev_f[:, None]) / np.maximum(np.abs(prev_f[:, None]), 1e-9)
    cost = (1.0 - mac) + 0.05 * np.minimum(rel, 1.0)
    cost[~np.isfinite(cost)] = 10.0
    rows, cols = linear_sum_assignment(cost)
    idx = np.full(len(prev), -1)
    idx[rows] = cols
    return idx, np.where(idx >= 0, mac[np.arange(len(prev)), np.maximum(idx, 0)], np.nan)


def _crossings(
    speeds: np.ndarray, freq: np.ndarray, logdec: np.ndarray, whirl: np.ndarray, orders: list[int]
) -> tuple[np.ndarray, ...]:
    """Where tracked curves meet the n x Omega lines (local cubic through the grid points)."""
    out: list[tuple[float, int, int, int, float]] = []
    ns = len(speeds)
    for k in range(freq.shape[1]):
        for order in orders:
            g = freq[:, k] - order * speeds
            for i in range(ns - 1):
                a, b = g[i], g[i + 1]
                if not (np.isfinite(a) and np.isfinite(b)) or a == 0 or a * b > 0:
                    continue
                x0 = speeds[i] + (speeds[i + 1] - speeds[i]) * a / (a - b)  # linear
                lo, hi = max(0, i - 1), min(ns, i + 3)
                xs, ys = speeds[lo:hi], g[lo:hi]
                if np.all(np.isfinite(ys)) and len(xs) >= 3:
                    p = np.poly1d(np.polyfit(xs, ys, len(xs) - 1))  # local cubic (quadratic)
                    if p(speeds[i]) * p(speeds[i + 1]) < 0:
                        x0 = brentq(p, speeds[i], speeds[i + 1], xtol=1e-12)
                t = (x0 - speeds[i]) / (speeds[i + 1] - speeds[i])
                ld = (1 - t) * logdec[i, k] + t * logdec[i + 1, k]
                w = whirl[i, k] if t < 0.5 else whirl[i + 1, k]
                out.append((float(x0), k, order, int(w), float(ld)))
    out.sort()
    if not out:
        return (np.zeros(0), np.zeros(0, int), np.zeros(0, int), np.zeros(0, int), np.zeros(0))
    cols = list(zip(*out, strict=True))
    return (
        np.array(cols[0]),
        np.array(cols[1], dtype=int),
        np.array(cols[2], dtype=int),
        np.array(cols[3], dtype=int),
        np.array(cols[4]),
    )


def node_shapes(model: RotorModel, shapes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Complex x, y at nodes sorted by z, scaled so the largest orbit semi-axis is 1.

    ``shapes`` (n, n_dof) -> (x, y), each (n, n_nodes); the phase is set so
    that the largest |x| or |y| component is real and positive.
    """
    order = np.argsort(model.node_z, kind="stable")
    x = shapes[:, model.dofs.rotor_dofs(X)][:, order]
    y = shapes[:, model.dofs.rotor_dofs(Y)][:, order]
    # semi-major axis of each node's ellipse: |R_f| + |R_b|
    major = np.abs(x + 1j * y) / 2 + np.abs(np.conj(x) + 1j * np.conj(y)) / 2
    for r in range(len(x)):
        both = np.concatenate([x[r], y[r]])
        j = int(np.argmax(np.abs(both)))
        ph = both[j] / abs(both[j]) if abs(both[j]) > 0 else 1.0
        m = major[r].max() or 1.0
        x[r] = x[r] / ph / m
        y[r] = y[r] / ph / m
    return x, y


def solve_stability(model: RotorModel, options: StabilityAnalysis) -> StabilityResult:
    """Damped eigenvalues over the speeds of ``options``, tracked into Campbell curves."""
    # small dense matrices: one BLAS thread is faster, and steady on a busy machine
    with threadpool_limits(limits=1, user_api="blas"):
        return _stability(model, options)


def _stability(model: RotorModel, options: StabilityAnalysis) -> StabilityResult:
    speeds = options.speed_values()
    n_modes = options.n_modes
    solver = options.solver
    asm = _Assembler(model)
    if asm.n_states == 0:
        raise AnalysisError("analyses.stability: the model has no free DOFs")
    n_keep = n_modes + 2  # two spare candidates: a mode coming down into the window is tracked
    ns = len(speeds)
    shape = (ns, n_modes)
    s_out = np.full(shape, complex(np.nan, np.nan))
    ratio = np.full(shape, np.nan)
    number = np.zeros(shape, dtype=int)
    mac_out = np.full(shape, np.nan)
    max_re = np.full(ns, np.nan)
    stable = np.zeros(ns, dtype=bool)
    prev = prev_f = None
    method = ""
    for i, om in enumerate(speeds):
        modes = _solve(asm, float(om), n_keep, solver)
        method = modes.solver
        max_re[i] = modes.max_real_part
        stable[i] = modes.stable
        if prev is None:
            m = min(n_modes, len(modes.s))
            idx = np.full(n_modes, -1)
            idx[:m] = np.arange(m)
            mac = np.where(idx >= 0, 1.0, np.nan)
        else:
            idx, mac = _track(prev, prev_f, modes)
        ok = idx >= 0
        s_out[i, ok] = modes.s[idx[ok]]
        ratio[i, ok] = modes.whirl_ratio[idx[ok]]
        number[i, ok] = idx[ok] + 1
        mac_out[i] = mac
        new_prev = np.zeros((n_modes, model.n_dof), dtype=complex)
        new_f = np.full(n_modes, np.nan)
        if prev is not None:
            new_prev[:], new_f[:] = prev, prev_f
        new_prev[ok] = modes.shapes[idx[ok]]
        new_f[ok] = modes.s[idx[ok]].imag
        prev, prev_f = new_prev, new_f
    if np.all(np.isnan(s_out.real)):
        raise AnalysisError(
            "analyses.stability: no oscillatory modes found (is the rotor supported?)"
        )
    freq = s_out.imag
    logdec = -2.0 * np.pi * s_out.real / freq
    zeta = -s_out.real / np.abs(s_out)
    whirl = whirl_sign(np.nan_to_num(ratio))
    crossings = _crossings(speeds, freq, logdec, whirl, list(options.nx_lines))

    shape_speeds = np.array(options.mode_shape_speeds, dtype=float)
    order = np.argsort(model.node_z, kind="stable")
    nm, nn = len(shape_speeds), len(order)
    sh = {k: np.full((nm, n_modes, nn), np.nan) for k in ("xr", "xi", "yr", "yi")}
    sf = np.full((nm, n_modes), np.nan)
    sl = np.full((nm, n_modes), np.nan)
    sw = np.zeros((nm, n_modes), dtype=int)
    for j, om in enumerate(shape_speeds):
        modes = _solve(asm, float(om), n_modes, solver)
        m = min(n_modes, len(modes.s))
        x, y = node_shapes(model, modes.shapes[:m])
        sh["xr"][j, :m], sh["xi"][j, :m] = x.real, x.imag
        sh["yr"][j, :m], sh["yi"][j, :m] = y.real, y.imag
        sf[j, :m] = modes.frequencies[:m]
        sl[j, :m] = modes.log_dec[:m]
        sw[j, :m] = modes.whirl[:m]
    return StabilityResult(
        speeds=speeds,
        eigenvalues_real=s_out.real.copy(),
        eigenvalues_imag=s_out.imag.copy(),
        frequencies=freq.copy(),
        log_dec=logdec,
        damping_ratio=zeta,
        whirl=whirl,
        whirl_ratio=ratio,
        mode_number=number,
        tracking_mac=mac_out,
        max_real_part=max_re,
        stable=stable,
        nx_lines=np.array(options.nx_lines, dtype=int),
        crossing_speed=crossings[0],
        crossing_mode=crossings[1],
        crossing_order=crossings[2],
        crossing_whirl=crossings[3],
        crossing_log_dec=crossings[4],
        node_z=np.asarray(model.node_z)[order],
        shape_speeds=shape_speeds,
        shape_frequencies=sf,
        shape_log_dec=sl,
        shape_whirl=sw,
        shape_x_re=sh["xr"],
        shape_x_im=sh["xi"],
        shape_y_re=sh["yr"],
        shape_y_im=sh["yi"],
        n_states=asm.n_states,
        solver=method,
    )
