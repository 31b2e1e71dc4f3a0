"""Sparse shift-invert eigen-solvers for the lowest modes of large models.

Shaft FE matrices are banded once the nodes are put in axial order (refined
interior nodes are numbered after the stations, so a reverse Cuthill-McKee
order recovers the band). Both solvers factor a banded matrix with LAPACK
(dgbtrf) and let ARPACK find the eigenvalues of the shift-inverted operator
nearest the shift:

* damped modes (stability): the pencil A x = s E x over x = [q, q', z] with
  E = diag(I, M, I) and A = [[0, I, 0], [-K, -D, -B], [Eq, Ev, A_z]]. About
  s = 0, A y = b is y2 = b1 and [[K, B], [Eq, A_z]] [y1; y3] = [-b2 - D b1;
  b3 - Ev b1]: only that block, independent of the spin speed unless the
  supports are, is factored; Omega G enters through D as a product. ARPACK
  works on D^-1 A^-1 E D with D a diagonal balancing of the state matrix
  (built with the lumped mass); without it the lightly damped high modes
  lose digits;
* undamped planar modes (critical speed map): (K + k S) u = w^2 M_eff u with
  M_eff = M - P possibly indefinite, shift-inverted about a negative w^2 = -s
  so that rigid-body modes (w = 0) do not make the factored matrix singular.
  The accuracy of the low modes needs s of their order (with s = 1 (rad/s)^2
  a refined rotor loses 7 digits): the caller passes the lowest w^2 found
  at the previous point, or makes a rough first solve about -1.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.linalg.lapack import dgbtrf, dgbtrs, dgetrf, dgetrs, dpbtrf, dpbtrs
from scipy.sparse.csgraph import reverse_cuthill_mckee

ARPACK_TOL = 1e-13
PLANE_SHIFT = -1.0  # (rad/s)^2: shift of a rough first planar solve (below every w^2 >= 0)
BALANCE_SWEEPS = 40


class BandedLU:
    """Factors of a sparse square matrix in a bandwidth-reducing (RCM) order.

    A symmetric positive definite matrix (a stiffness without controller states) gets a
    banded Cholesky factorization (dpbtrf: its solve is two band sweeps, about half the
    time of the LU solve); any other matrix, or a nearly singular one, the banded LU
    with partial pivoting (dgbtrf).
    """

    def __init__(self, A: sp.spmatrix, order: np.ndarray | None = None):
        A = sp.csr_matrix(A)
        if order is None:
            pattern = (abs(A) + abs(A.T)).tocsr()
            order = reverse_cuthill_mckee(pattern, symmetric_mode=True)
        self.order = np.asarray(order)
        self._unorder = np.argsort(self.order)
        Ap = A[self.order][:, self.order].tocoo()
        n = A.shape[0]
        kl = int(max(0, (Ap.row - Ap.col).max(initial=0)))
        ku = int(max(0, (Ap.col - Ap.row).max(initial=0)))
        ab = np.zeros((2 * kl + ku + 1, n))
        ab[kl + ku + Ap.row - Ap.col, Ap.col] = Ap.data
        self.kl, self.ku = kl, ku
        scale = np.abs(Ap.data).max(initial=0.0)
        self.cholesky: np.ndarray | None = None
        if kl == ku and abs(A - A.T).max() == 0.0:
            upper = np.ascontiguousarray(ab[kl : kl + ku + 1])  # rows ku - (i - j) for i <= j
            c, info = dpbtrf(upper, lower=0, overwrite_ab=1)
            if info == 0 and (c[ku] ** 2).min(initial=1.0) > 1e-14 * scale:
                self.cholesky = c
        if self.cholesky is not None:
            self.singular = False
            return
        self.lu, self.piv, info = dgbtrf(ab, kl, ku, overwrite_ab=True)
        diag = np.abs(self.lu[kl + ku])
        self.singular = bool(info != 0 or diag.min(initial=1.0) <= 1e-14 * scale)

    def solve(self, b: np.ndarray) -> np.ndarray:
        """x with A x = b for a vector or a (n, m) block."""
        return self.solve_ordered(b[self.order])

    def solve_ordered(self, b_ordered: np.ndarray) -> np.ndarray:
        """x with A x = b, given b already in the factorization's order (``b[order]``)."""
        if self.cholesky is not None:
            x = dpbtrs(self.cholesky, b_ordered, lower=0, overwrite_b=1)[0]
        else:
            x = dgbtrs(self.lu, self.kl, self.ku, b_ordered, self.piv, overwrite_b=1)[0]
        return x[self._unorder]  # a gather (faster than scattering into x[order])


def balance(A: sp.spmatrix, sweeps: int = BALANCE_SWEEPS) -> np.ndarray:
    """Diagonal d (powers of 2) with off-diagonal row and column 1-norms of D^-1 |A| D equal."""
    H = abs(sp.csr_matrix(A)).tocoo()
    off = H.row != H.col
    H = sp.csr_matrix((H.data[off], (H.row[off], H.col[off])), shape=H.shape)
    H.eliminate_zeros()
    H.sort_indices()
    Ht = H.T.tocsr()
    d = np.ones(H.shape[0])
    for _ in range(sweeps):
        # row and column sums of D^-1 H D (d holds powers of 2: the scalings are exact)
        r = (H @ d) / d
        c = (Ht @ (1.0 / d)) * d
        ok = (r > 0) & (c > 0)
        f = np.ones_like(d)
        f[ok] = 2.0 ** np.round(0.5 * np.log2(r[ok] / c[ok]))
        if np.all(f == 1.0):
            break
        d *= f
    return d


class StatePencil:
    """Shift-invert operator of the damped first-order system about s = 0 (see module doc).

    ``K, D0, G, M`` (n, n), ``B`` (n, n_z), ``Eq, Ev`` (n_z, n), ``Az`` (n_z, n_z),
    dense or sparse, over the free DOFs; D(Omega) = D0 + Omega G.
    """

    def __init__(
        self,
        K: np.ndarray,
        D0: np.ndarray,
        G: np.ndarray,
        M: np.ndarray,
        B: np.ndarray,
        Eq: np.ndarray,
        Ev: np.ndarray,
        Az: np.ndarray,
        scale: np.ndarray | None = None,
    ):
        self.n, self.n_z = K.shape[0], Az.shape[0]
        c = sp.csr_matrix
        Ks = c(K)
        self.D0, self.G, self.M = c(D0), c(G), c(M)
        self.B, self.Eq, self.Ev = c(B), c(Eq), c(Ev)
        Kb = sp.bmat([[Ks, self.B], [self.Eq, c(Az)]]) if self.n_z else Ks
        self.lu = BandedLU(Kb)
        self.scale = scale if scale is not None else self._balance(Ks, self.M, Az)
        # right-hand side of the factored block from x = D v: [-b2 - D b1; b3 - Ev b1],
        # rows in the factorization's order; D(Omega) = D0 + Omega G enters as R0 + Omega RG
        n, nz = self.n, self.n_z
        if nz:
            R0 = sp.bmat(
                [[-self.D0, -self.M, None], [-self.Ev, None, sp.identity(nz, format="csr")]],
                format="csr",
            )
        else:
            R0 = sp.hstack([-self.D0, -self.M], format="csr")
        RG = sp.hstack([-self.G, sp.csr_matrix((n, n + nz))], format="csr")
        if nz:
            RG = sp.vstack([RG, sp.csr_matrix((nz, 2 * n + nz))], format="csr")
        Dg = sp.diags(self.scale)
        self._R0 = (R0 @ Dg).tocsr()[self.lu.order]
        self._RG = (RG @ Dg).tocsr()[self.lu.order]
        self._inv_scale = 1.0 / self.scale  # powers of 2: exact

    def _balance(self, K: sp.csr_matrix, M: sp.csr_matrix, Az: np.ndarray) -> np.ndarray:
        c = sp.csr_matrix
        # balancing of the state matrix [[0, I, 0], [-M_l^-1 K, -M_l^-1 D, -M_l^-1 B], ...]
        m = M.diagonal()
        ml = 1.0 / np.where(m > 0, m, 1.0)
        Ml = sp.diags(ml)
        eye = sp.identity(self.n, format="csr")
        Az_ = c(Az) if self.n_z else None
        rows = [
            [None, eye, None],
            [-(Ml @ K), -(Ml @ self.D0), -(Ml @ self.B) if self.n_z else None],
            [self.Eq, self.Ev, Az_] if self.n_z else [None, None, None],
        ]
        if not self.n_z:
            rows = [r[:2] for r in rows[:2]]
        return balance(sp.bmat(rows))

    @property
    def singular(self) -> bool:
        return self.lu.singular

    def operator(self, omega: float) -> Callable[[np.ndarray], np.ndarray]:
        """v -> D^-1 A(omega)^-1 E D v."""
        n, d, lu = self.n, self.scale, self.lu
        R = (self._R0 + omega * self._RG) if omega else self._R0
        inv = self._inv_scale
        mid = d[:n] * inv[n : 2 * n]
        N = 2 * n + self.n_z

        def matvec(v: np.ndarray) -> np.ndarray:
            y = lu.solve_ordered(R @ v)
            out = np.empty(N)
            out[:n] = y[:n] * inv[:n]
            out[n : 2 * n] = v[:n] * mid
            out[2 * n :] = y[n:] * inv[2 * n :]
            return out

        return matvec

    def eigs(
        self, omega: float, k: int, v0: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """The ``k`` eigenvalues s of smallest |s| and their vectors (columns), or None.

        ``v0`` (a state vector, e.g. from the previous speed) starts the Arnoldi
        iteration; the default is all ones.
        """
        N = 2 * self.n + self.n_z
        if self.singular or k >= N - 1:
            return None
        op = spla.LinearOperator((N, N), matvec=self.operator(omega), dtype=float)
        # 2k Arnoldi vectors: fewer restarts than 1.5k + 2 (about 2900 instead of 3400-4100
        # operator applications for a 51-speed NEDO Campbell at 104-804 DOF)
        ncv = min(N - 1, max(2 * k, 20))
        start = np.ones(N) if v0 is None else v0 / self.scale
        try:
            mu, U = spla.eigs(op, k=k, which="LM", ncv=ncv, tol=ARPACK_TOL, v0=start)
        except spla.ArpackNoConvergence:
            return None
        return 1.0 / mu, U * self.scale[:, None]


def plane_modes(
    K: sp.spmatrix,
    Meff: sp.spmatrix,
    n_wanted: int,
    n_extra: int,
    zero: float,
    shift: float = PLANE_SHIFT,
) -> tuple[np.ndarray, np.ndarray] | None:
    """Eigenvalues w^2 (ascending) and vectors of K u = w^2 Meff u nearest ``shift`` (< 0).

    At least ``n_wanted`` real values above ``zero`` come back, with every
    smaller one (rigid-body zeros included; |w^2| <= ``zero`` kept even when
    round-off made it a tiny complex pair), asking for ``n_extra`` more at a
    time. None when the shifted matrix is singular or ARPACK cannot deliver.
    """
    n = K.shape[0]
    lu = BandedLU(sp.csr_matrix(K) - shift * sp.csr_matrix(Meff))
    if lu.singular:
        return None
    Mc = sp.csr_matrix(Meff)
    op = spla.LinearOperator((n, n), matvec=lambda v: lu.solve(Mc @ v), dtype=float)
    k = n_wanted + n_extra
    while k < n - 1:
        try:
            mu, U = spla.eigs(
                op,
                k=k,
                which="LM",
                ncv=min(n - 1, max(2 * k + 1, 20)),
                tol=ARPACK_TOL,
                v0=np.ones(n),
            )
        except spla.ArpackNoConvergence:
            return None
        lam = shift + 1.0 / mu
        real = (np.abs(lam.imag) <= 1e-9 * np.abs(lam) + 1e-12) | (np.abs(lam) <= zero)
        lam, U = lam.real[real], U[:, real]
        if np.sum(lam > zero) >= n_wanted:
            order = np.argsort(lam)
            U = U[:, order]
            # a real eigenvalue's vector is real up to a phase
            j = np.argmax(np.abs(U), axis=0)
            ph = U[j, np.arange(U.shape[1])]
            ph = ph / np.where(np.abs(ph) > 0, np.abs(ph), 1.0)
            return lam[order], (U / ph).real
        k += max(n_extra, 4)
    return None


def dense_shift_invert(
    A: np.ndarray, k: int, scale: np.ndarray
) -> tuple[np.ndarray, np.ndarray] | None:
    """The ``k`` eigenvalues of smallest |s| of a dense state matrix by shift-invert Arnoldi.

    Works on the balanced matrix D^-1 A D (``scale`` = diag D, from LAPACK's
    balancing): without it the lightly damped high modes lose digits in their
    real parts. Faster than :class:`StatePencil` up to a few hundred states (one
    dense LU, cheap solves). None when A is singular (a free rigid-body mode).
    """
    Ab = (A / scale[:, None]) * scale[None, :]
    lu, piv, info = dgetrf(Ab, overwrite_a=True)
    if info != 0:
        return None
    op = spla.LinearOperator(A.shape, matvec=lambda v: dgetrs(lu, piv, v)[0], dtype=float)
    n = A.shape[0]
    ncv = min(n - 1, max(2 * k + 1, 20))
    try:
        mu, U = spla.eigs(op, k=k, which="LM", ncv=ncv, tol=ARPACK_TOL, v0=np.ones(n))
    except spla.ArpackNoConvergence:
        return None  # the caller falls back to the dense solver
    return 1.0 / mu, U * scale[:, None]
