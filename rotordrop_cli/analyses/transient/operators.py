"""Operators of one factorization of the drop transient: the implicit step's banded (or,
for a small dense model, explicit-inverse) effective matrix with its Newton blocks, and
the explicit (RK4) step's M^-1 products. Built once per factorization, in NumPy."""

from __future__ import annotations

import numpy as np

from rotordrop_cli.analyses import AnalysisError
from rotordrop_cli.analyses.transient.setup import LinearSystem, LoadVectors, _decouple
from rotordrop_cli.kernels.forcing import Loads
from rotordrop_cli.kernels.linalg import (
    Band,
    BandMatrices,
    band_factor_diagonals,
    band_matrices,
    band_stack,
    band_unit_solves,
    csr,
    is_dense,
)
from rotordrop_cli.kernels.newmark import Implicit
from rotordrop_cli.kernels.rk4 import RK4_LIMIT, Explicit
from rotordrop_cli.kernels.supports import Supports


def implicit_operators(
    ls: LinearSystem,
    s_dofs: np.ndarray,
    h: float,
    beta: float,
    gamma: float,
    omega: float,
    omega_dot: float,
    sup: Supports,
) -> Implicit:
    """Factor the effective matrix of a step h at speed omega (eq. 36 / 41 generalized);
    ``ls`` and ``sup`` hold the support coefficients at that speed. Banded LU after a
    reverse Cuthill-McKee order (the model's DOF numbering is untouched)."""
    c0, c1 = 1.0 / (beta * h * h), gamma / (beta * h)
    bd = ls.banded
    if is_dense(bd.w, ls.M.shape[0]):
        return _dense_implicit(ls, s_dofs, h, c0, c1, omega, omega_dot, sup)
    amb = ls.amb
    nz = amb.n_z
    n = ls.M.shape[0]
    C = bd.C + omega * bd.G  # diagonals: the same sums as the full matrices, entry by entry
    Keff = (bd.K + omega_dot * bd.G) + c1 * C + c0 * bd.M
    Zi, Zq = _condensed_controllers(ls, h, c1)
    if nz:
        Keff = Keff + band_matrices([_decouple(amb.B @ Zq, ls.pinned, 0.0)], bd.perm, bd.w).d[0]
    Keff[bd.w, bd.pinned] = 1.0
    try:
        band = band_factor_diagonals(Keff, bd.perm)
    except ArithmeticError as e:
        raise AnalysisError(f"analyses.transient: {e}; reduce dt") from None
    H = np.empty((len(s_dofs), n))
    band_unit_solves(band, np.asarray(s_dofs, dtype=np.int64), H, np.empty(n))
    used = np.flatnonzero((np.abs(C) + np.abs(bd.M) + np.abs(bd.G)).sum(axis=1) > 0)
    mcg = band_stack(np.stack([c0 * bd.M, C, -bd.G]), used)
    return _implicit(ls, s_dofs, band, mcg, H, Zi, Zq, sup, np.zeros((3, 0, 0)), np.zeros((0, 0)))


def _condensed_controllers(ls: LinearSystem, h: float, c1: float) -> tuple[np.ndarray, ...]:
    """Trapezoidal controller states condensed into the step: (I - h/2 A)^-1 and
    Zq = (I - h/2 A)^-1 h/2 (Eq + c1 Ev) (zero-size without linear AMB states)."""
    amb = ls.amb
    if not amb.n_z:
        return np.zeros((0, 0)), np.zeros((0, ls.M.shape[0]))
    Zi = np.linalg.inv(np.eye(amb.n_z) - 0.5 * h * amb.A)
    return Zi, Zi @ (0.5 * h * (amb.Eq + c1 * amb.Ev))


def _implicit(
    ls: LinearSystem,
    s_dofs: np.ndarray,
    band: Band,
    mcg: BandMatrices,
    H: np.ndarray,
    Zi: np.ndarray,
    Zq: np.ndarray,
    sup: Supports,
    Dt: np.ndarray,
    inv_t: np.ndarray,
) -> Implicit:
    """The operator record; ``H[j]`` = K_eff^-1 e_s_j in the model's DOF order."""
    B = ls.amb.B.copy()
    B[ls.pinned] = 0.0
    return Implicit(
        band=band,
        MCG=mcg,
        B=csr(B),
        HsT=H,
        # Hss[i, j] = K_eff^-1[s_i, s_j] = H[j, s_i]: the transpose of H[:, s], which
        # differs once the gyroscopic Omega G makes K_eff unsymmetric (Newton solved the
        # cross terms with the wrong sign and the state q = q_lin + H f left it)
        Hss=np.ascontiguousarray(H[:, s_dofs].T),
        Zi=np.ascontiguousarray(Zi),
        Zq=np.ascontiguousarray(Zq),
        sup=sup,
        Dt=np.ascontiguousarray(Dt),
        inv_t=np.ascontiguousarray(inv_t),
    )


def _dense_implicit(
    ls: LinearSystem,
    s_dofs: np.ndarray,
    h: float,
    c0: float,
    c1: float,
    omega: float,
    omega_dot: float,
    sup: Supports,
) -> Implicit:
    """:func:`implicit_operators` of a small dense model (a reduced one): the explicit
    inverse of K_eff and the product's matrices by columns, in the band order (the
    banded factors are not built: ``band`` only carries the order)."""
    bd, amb = ls.banded, ls.amb
    n, nz = ls.M.shape[0], amb.n_z
    M, C0, K, G = ls.dense_banded
    C = C0 + omega * G
    Kp = (K + omega_dot * G) + c1 * C + c0 * M
    Zi, Zq = _condensed_controllers(ls, h, c1)
    if nz:
        Kp += _decouple(amb.B @ Zq, ls.pinned, 0.0)[np.ix_(bd.perm, bd.perm)]
    Kp[bd.pinned, bd.pinned] = 1.0
    try:
        inv = np.linalg.inv(Kp)
    except np.linalg.LinAlgError:
        inv = np.full((n, n), np.nan)
    one = Kp @ (inv @ np.ones(n))
    if not np.all(np.abs(one - 1.0) <= 1e-8):
        raise AnalysisError("analyses.transient: singular effective matrix; reduce dt")
    ip = np.empty_like(bd.perm)
    ip[bd.perm] = np.arange(n)
    H = np.ascontiguousarray(inv[np.ix_(ip, ip[np.asarray(s_dofs, dtype=np.int64)])].T)
    i = np.arange(n, dtype=np.int64)
    band = Band(np.zeros((n, 1)), bd.perm, np.ones(n), i, i + 1)  # the order only
    mcg = BandMatrices(np.zeros((3, 1, n)), np.zeros(0, np.int64), np.zeros((3, 0), np.int64))
    Dt = np.stack([(c0 * M).T, C.T, -G.T])
    return _implicit(ls, s_dofs, band, mcg, H, Zi, Zq, sup, Dt, inv.T)


def explicit_operators(
    ls: LinearSystem, s_dofs: np.ndarray, loads: LoadVectors, sup: Supports, omega: float
) -> tuple[Explicit, Loads]:
    """M^-1 K, M^-1 C, M^-1 G, contact and support rows of M^-1, and the spectral radius
    of the linear first-order system (the RK4 sub-step size without contact)."""
    M = _decouple(ls.M, ls.pinned, 1.0)
    inv = np.linalg.inv(M)
    inv[ls.pinned, :] = 0.0
    K = _decouple(ls.K, ls.pinned, 0.0)
    C = _decouple(ls.C, ls.pinned, 0.0)
    G = _decouple(ls.G, ls.pinned, 0.0)
    n = M.shape[0]
    Cw = ls.C + abs(omega) * ls.G
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-inv @ K, -inv @ _decouple(Cw, ls.pinned, 0.0)]])
    lam = float(np.abs(np.linalg.eigvals(A)).max()) if n else 0.0
    ex = Explicit(
        MK=inv @ K,
        MC=inv @ C,
        MG=inv @ G,
        MsT=np.ascontiguousarray(inv[:, s_dofs].T),
        MBT=np.ascontiguousarray((inv @ ls.amb.B).T),
        MsupT=np.ascontiguousarray(inv[:, sup.dofs].T),
        minv_s=np.ascontiguousarray(np.diag(inv)[s_dofs]),
        lam_lin=lam,
        sup=sup,
    )
    return ex, loads.responses(inv, ls.pinned)


def rk4_substeps(ex: Explicit, dt: float) -> int:
    """Sub-steps per dt keeping RK4 inside its stability limit (|lambda| h < 2.5) without
    contact; the kernel asks for more when a contact's current tangent needs them."""
    return max(1, int(np.ceil(ex.lam_lin * dt / RK4_LIMIT)))
