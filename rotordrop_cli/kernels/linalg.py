"""Allocation-free linear algebra of the step kernels (numba): CSR products, a banded LU
(no pivoting, after a bandwidth-minimizing permutation) and a small dense solve.

The effective matrix of the implicit schemes, K + gamma/(beta h) C + M/(beta h^2), has a
positive definite symmetric part dominated by M/(beta h^2), so its LU factorization needs no
pivoting; :func:`band_factor` checks the factorization on a known solution all the same.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import uint64

from rotordrop_cli.kernels.jit import kernel


class CSR(NamedTuple):
    """Compressed sparse rows of an (n_rows, n_cols) matrix."""

    indptr: np.ndarray  # (n_rows + 1,) int64
    indices: np.ndarray  # (nnz,) int64
    data: np.ndarray  # (nnz,)
    rows: np.ndarray  # (nnz,) int64 row of each entry (entry-wise loops: :func:`csr_form`)


class CSR3(NamedTuple):
    """Three matrices on one sparsity pattern (one pass for a fused product)."""

    indptr: np.ndarray
    indices: np.ndarray
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray


class Band(NamedTuple):
    """LU factors of P A P^T in band storage ``lu[i, j - i + w] = (L\\U)[i, j]``; the rows
    of U are scaled by 1 / U[i, i] (a unit upper factor: one fused multiply-add per term
    on the back substitution's dependency chain).

    ``perm[i]`` is the original index of permuted row i.
    """

    lu: np.ndarray  # (n, 2 w + 1)
    perm: np.ndarray  # (n,) int64
    inv_diag: np.ndarray  # (n,) 1 / U[i, i]
    l_first: np.ndarray  # (n,) int64 first nonzero column of row i of L (i: none)
    u_end: np.ndarray  # (n,) int64 one past the last nonzero column of row i of U (i + 1: none)


class BandMatrices(NamedTuple):
    """Square matrices on one band, in the order of a :class:`Band` (``perm``), stored by
    diagonals: ``d[k, w + o, i] = (P A_k P^T)[i, i + o]`` (zero outside the matrix).

    A product is 2 w + 1 passes of contiguous multiply-adds (vectorized, no index
    arrays); ``diags`` lists the diagonals that are not zero in every matrix and ``used``
    which matrices are not zero on each of them (a mass matrix and a gyroscopic matrix
    of a beam share no diagonal in the band order: a pass skips the zero ones).
    """

    d: np.ndarray  # (n_mat, 2 w + 1, n)
    diags: np.ndarray  # (n_used,) int64 offsets o + w of the used diagonals
    used: np.ndarray  # (n_mat, n_used) int64, 1 where matrix k is not zero on diags[j]


def band_stack(d: np.ndarray, diags: np.ndarray) -> BandMatrices:
    """:class:`BandMatrices` of the diagonal storage ``d`` restricted to ``diags``."""
    diags = np.asarray(diags, dtype=np.int64)
    used = (np.abs(d[:, diags, :]).sum(axis=2) > 0).astype(np.int64)
    return BandMatrices(d, diags, np.ascontiguousarray(used.reshape(d.shape[0], len(diags))))


def csr(A: np.ndarray) -> CSR:
    """CSR of a dense matrix (exact zeros dropped)."""
    A = np.asarray(A, dtype=float)
    rows, cols = np.nonzero(A)
    indptr = np.zeros(A.shape[0] + 1, dtype=np.int64)
    np.add.at(indptr, rows + 1, 1)
    return CSR(
        np.cumsum(indptr), cols.astype(np.int64), np.ascontiguousarray(A[rows, cols]),
        rows.astype(np.int64),
    )  # fmt: skip


def csr3(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> CSR3:
    """The three matrices on the union of their patterns."""
    rows, cols = np.nonzero((A != 0) | (B != 0) | (C != 0))
    indptr = np.zeros(A.shape[0] + 1, dtype=np.int64)
    np.add.at(indptr, rows + 1, 1)
    pick = (rows, cols)
    return CSR3(
        np.cumsum(indptr), cols.astype(np.int64), np.ascontiguousarray(A[pick]),
        np.ascontiguousarray(B[pick]), np.ascontiguousarray(C[pick]),
    )  # fmt: skip


@kernel
def csr3_matvec_add(
    A: CSR3, x: np.ndarray, y: np.ndarray, z: np.ndarray, with_c: bool, out: np.ndarray
) -> None:
    """out += a x + b y (+ c z): one pass over the shared pattern."""
    for i in range(A.indptr.shape[0] - 1):
        s = 0.0
        if with_c:
            for k in range(A.indptr[i], A.indptr[i + 1]):
                j = A.indices[k]
                s += A.a[k] * x[j] + A.b[k] * y[j] + A.c[k] * z[j]
        else:
            for k in range(A.indptr[i], A.indptr[i + 1]):
                j = A.indices[k]
                s += A.a[k] * x[j] + A.b[k] * y[j]
        out[i] += s


@kernel
def csr_matvec_add(A: CSR, x: np.ndarray, alpha: float, out: np.ndarray) -> None:
    """out += alpha A x."""
    for i in range(A.indptr.shape[0] - 1):
        s = 0.0
        for k in range(A.indptr[i], A.indptr[i + 1]):
            s += A.data[k] * x[A.indices[k]]
        out[i] += alpha * s


@kernel
def csr_form(A: CSR, y: np.ndarray, x: np.ndarray) -> float:
    """The bilinear form y' A x (no temporaries).

    Entry by entry over four running sums (no per-row loop set-up, no single dependency
    chain): the same sum as row by row up to round-off.
    """
    rows, cols, a = A.rows, A.indices, A.data
    nnz = a.shape[0]
    s0 = s1 = s2 = s3 = 0.0
    k = 0
    while k + 4 <= nnz:
        s0 += y[rows[k]] * a[k] * x[cols[k]]
        s1 += y[rows[k + 1]] * a[k + 1] * x[cols[k + 1]]
        s2 += y[rows[k + 2]] * a[k + 2] * x[cols[k + 2]]
        s3 += y[rows[k + 3]] * a[k + 3] * x[cols[k + 3]]
        k += 4
    while k < nnz:
        s0 += y[rows[k]] * a[k] * x[cols[k]]
        k += 1
    return (s0 + s1) + (s2 + s3)


def band_matrices(mats: list[np.ndarray], perm: np.ndarray, w: int) -> BandMatrices:
    """Diagonal storage of ``mats`` in the order ``perm`` (half bandwidth at most w)."""
    n = len(perm)
    d = np.zeros((len(mats), 2 * w + 1, n))
    for k, A in enumerate(mats):
        Ap = np.asarray(A, dtype=float)[np.ix_(perm, perm)]
        rows, cols = np.nonzero(Ap)
        off = cols - rows
        if len(off) and np.abs(off).max() > w:
            raise ValueError("band_matrices: a matrix is wider than the band")
        d[k, off + w, rows] = Ap[rows, cols]
    return band_stack(d, np.flatnonzero(np.abs(d).sum(axis=(0, 2)) > 0))


def half_bandwidth(pattern: np.ndarray, perm: np.ndarray) -> int:
    rows, cols = np.nonzero(np.asarray(pattern)[np.ix_(perm, perm)])
    return int(np.abs(rows - cols).max()) if len(rows) else 0


@kernel
def band3_matvec_add(
    A: BandMatrices, x: np.ndarray, y: np.ndarray, z: np.ndarray, with_c: bool, out: np.ndarray
) -> None:
    """out += A_0 x + A_1 y (+ A_2 z), every vector in the band order (diagonal passes).

    Each pass works on slices with an unsigned counter: no negative-index wraparound
    test, so the loop vectorizes. A pass adds the terms of the matrices not zero on its
    diagonal, in the order 0, 1, 2 (the zero terms it skips would add exact zeros).
    """
    d = A.d
    n = out.shape[0]
    w = (d.shape[1] - 1) // 2
    for k in range(A.diags.shape[0]):
        c = A.diags[k]
        o = c - w
        lo, hi = max(0, -o), min(n, n - o)
        m = uint64(hi - lo)
        os = out[lo:hi]
        u0, u1 = A.used[0, k] != 0, A.used[1, k] != 0
        u2 = with_c and A.used[2, k] != 0
        xs, ys, zs = x[lo + o : hi + o], y[lo + o : hi + o], z[lo + o : hi + o]
        a0, a1, a2 = d[0, c, lo:hi], d[1, c, lo:hi], d[2, c, lo:hi]
        if u0 and u1 and u2:
            for i in range(m):
                os[i] += a0[i] * xs[i] + a1[i] * ys[i] + a2[i] * zs[i]
        elif u0 and u1:
            for i in range(m):
                os[i] += a0[i] * xs[i] + a1[i] * ys[i]
        elif u1 and u2:
            for i in range(m):
                os[i] += a1[i] * ys[i] + a2[i] * zs[i]
        elif u0 and u2:
            for i in range(m):
                os[i] += a0[i] * xs[i] + a2[i] * zs[i]
        elif u0:
            for i in range(m):
                os[i] += a0[i] * xs[i]
        elif u1:
            for i in range(m):
                os[i] += a1[i] * ys[i]
        elif u2:
            for i in range(m):
                os[i] += a2[i] * zs[i]


@kernel
def band_matvec_add(A: BandMatrices, k: int, x: np.ndarray, out: np.ndarray) -> None:
    """out += A_k x, vectors in the band order (the diagonals where A_k is not zero)."""
    d = A.d
    n = out.shape[0]
    w = (d.shape[1] - 1) // 2
    for c0 in range(A.diags.shape[0]):
        if A.used[k, c0] == 0:
            continue
        c = A.diags[c0]
        o = c - w
        lo, hi = max(0, -o), min(n, n - o)
        xs, os, a = x[lo + o : hi + o], out[lo:hi], d[k, c, lo:hi]
        for i in range(uint64(hi - lo)):
            os[i] += a[i] * xs[i]


DENSE_FILL = 0.75  # a band of (2 w + 1) >= this x n slots: dense column products instead


def is_dense(w: int, n: int) -> bool:
    """A band that is (almost) the whole matrix (a reduced model): dense kernels pay."""
    return n > 0 and 2 * w + 1 >= DENSE_FILL * n


@kernel
def dense3_matvec_add(
    Dt: np.ndarray, x: np.ndarray, y: np.ndarray, z: np.ndarray, with_c: bool, out: np.ndarray
) -> None:
    """out += A_0 x + A_1 y (+ A_2 z) with ``Dt[k, j]`` column j of A_k: one contiguous
    multiply-add pass per column (vectorized, the sums of each row in column order)."""
    n = out.shape[0]
    for j in range(n):
        a0, a1, a2 = Dt[0, j], Dt[1, j], Dt[2, j]
        xj, yj, zj = x[j], y[j], z[j]
        if with_c:
            for i in range(n):
                out[i] += a0[i] * xj + a1[i] * yj + a2[i] * zj
        else:
            for i in range(n):
                out[i] += a0[i] * xj + a1[i] * yj


@kernel
def dense_matvec_add(Dt: np.ndarray, k: int, x: np.ndarray, out: np.ndarray) -> None:
    """out += A_k x (``Dt`` as in :func:`dense3_matvec_add`)."""
    n = out.shape[0]
    for j in range(n):
        a, xj = Dt[k, j], x[j]
        for i in range(n):
            out[i] += a[i] * xj


@kernel
def dense_solve_ordered(
    inv_t: np.ndarray, perm: np.ndarray, b: np.ndarray, out: np.ndarray, work: np.ndarray,
    add: bool,
) -> None:  # fmt: skip
    """out (+)= A^-1 b for b in the band order, with ``inv_t[j]`` column j of (P A P^T)^-1
    (the explicit inverse of a small dense effective matrix: one pass per column)."""
    n = b.shape[0]
    for i in range(n):
        work[i] = 0.0
    for j in range(n):
        col, bj = inv_t[j], b[j]
        for i in range(n):
            work[i] += col[i] * bj
    if add:
        for i in range(n):
            out[perm[i]] += work[i]
    else:
        for i in range(n):
            out[perm[i]] = work[i]


@kernel
def dense_form(At: np.ndarray, y: np.ndarray, x: np.ndarray, work: np.ndarray) -> float:
    """The bilinear form y' A x with ``At[j]`` column j of A (a dense small matrix): A x by
    contiguous column passes into ``work``, then the dot product over four running sums."""
    n = y.shape[0]
    for i in range(n):
        work[i] = 0.0
    for j in range(n):
        col, xj = At[j], x[j]
        for i in range(n):
            work[i] += col[i] * xj
    s0 = s1 = s2 = s3 = 0.0
    k = 0
    while k + 4 <= n:
        s0 += y[k] * work[k]
        s1 += y[k + 1] * work[k + 1]
        s2 += y[k + 2] * work[k + 2]
        s3 += y[k + 3] * work[k + 3]
        k += 4
    while k < n:
        s0 += y[k] * work[k]
        k += 1
    return (s0 + s1) + (s2 + s3)


def bandwidth_order(A: np.ndarray) -> np.ndarray:
    """Reverse Cuthill-McKee order of the pattern of A + A^T (bandwidth-minimizing)."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    pattern = csr_matrix((np.abs(A) + np.abs(A.T)) > 0)
    return np.asarray(reverse_cuthill_mckee(pattern, symmetric_mode=True), dtype=np.int64)


def _finish(lu: np.ndarray, perm: np.ndarray, w: int, ok: bool) -> Band:
    """The :class:`Band` of factors ``lu`` (rows of U scaled to a unit diagonal) with the
    envelope of each row: the solves skip the zeros outside it (Gaussian elimination
    without pivoting fills no entry left of a row's first nonzero, nor right of a
    column's last)."""
    n = lu.shape[0]
    inv = 1.0 / lu[:, w] if ok else np.ones(n)
    if ok:
        _scale_upper(lu, inv, w)
    i = np.arange(n)
    if w == 0:
        return Band(lu, perm, inv, i.astype(np.int64), (i + 1).astype(np.int64))
    low, up = lu[:, :w] != 0.0, lu[:, w + 1 :] != 0.0
    first = np.where(low.any(axis=1), i - w + np.argmax(low, axis=1), i)
    last = w - 1 - np.argmax(up[:, ::-1], axis=1)  # last nonzero offset - 1
    end = np.where(up.any(axis=1), i + 2 + last, i + 1)
    return Band(lu, perm, inv, first.astype(np.int64), end.astype(np.int64))


def band_factor(A: np.ndarray, perm: np.ndarray | None = None, w: int | None = None) -> Band:
    """Banded LU of ``A`` after a reverse Cuthill-McKee permutation (or ``perm``, with a
    band of half width ``w`` at least A's); checked on x = 1."""
    n = A.shape[0]
    if perm is None:
        perm = bandwidth_order(A) if n > 1 else np.arange(n, dtype=np.int64)
    Ap = A[np.ix_(perm, perm)]
    rows, cols = np.nonzero(Ap)
    wa = int(np.abs(rows - cols).max()) if len(rows) else 0
    w = wa if w is None else w
    if wa > w:
        raise ValueError("band_factor: the matrix is wider than the band")
    lu = np.zeros((n, 2 * w + 1))
    lu[rows, cols - rows + w] = Ap[rows, cols]
    ok = _band_lu(lu, w)
    band = _finish(lu, perm, w, ok)
    ones = np.ones(n)
    x = np.empty(n)
    if ok:
        band_solve(band, A @ ones, x, np.empty(n))
    if not ok or not np.all(np.abs(x - 1.0) <= 1e-6):
        raise ArithmeticError("effective matrix: LU without pivoting failed (zero or tiny pivot)")
    return band


def band_factor_diagonals(d: np.ndarray, perm: np.ndarray) -> Band:
    """Banded LU of the matrix whose diagonal storage in the order ``perm`` is ``d``
    (:class:`BandMatrices` layout, (2 w + 1, n)); checked on x = 1."""
    w = (d.shape[0] - 1) // 2
    n = d.shape[1]
    lu = np.ascontiguousarray(d.T)  # lu[i, o + w] = A_p[i, i + o] = d[o + w, i]
    ok = _band_lu(lu, w)
    band = _finish(lu, perm, w, ok)
    if ok:
        x = np.empty(n)
        band_solve_ordered(band, d.sum(axis=0), x)  # A 1 in the band order
    if not ok or not np.all(np.abs(x - 1.0) <= 1e-6):
        raise ArithmeticError("effective matrix: LU without pivoting failed (zero or tiny pivot)")
    return band


@kernel
def band_unit_solves(band: Band, dofs: np.ndarray, out: np.ndarray, work: np.ndarray) -> None:
    """out[j] = A^-1 e_dofs[j] (original order), for every j."""
    perm = band.perm
    for j in range(dofs.shape[0]):
        for i in range(perm.shape[0]):
            work[i] = 1.0 if perm[i] == dofs[j] else 0.0
        band_solve_ordered(band, work, out[j])


@kernel
def _band_lu(lu: np.ndarray, w: int) -> bool:
    n = lu.shape[0]
    for k in range(n):
        piv = lu[k, w]
        if piv == 0.0 or not np.isfinite(piv):
            return False
        for i in range(k + 1, min(n, k + w + 1)):
            lik = lu[i, k - i + w] / piv
            lu[i, k - i + w] = lik
            if lik != 0.0:
                for j in range(k + 1, min(n, k + w + 1)):
                    lu[i, j - i + w] -= lik * lu[k, j - k + w]
    return True


@kernel
def _scale_upper(lu: np.ndarray, inv: np.ndarray, w: int) -> None:
    n = lu.shape[0]
    for i in range(n):
        for j in range(i + 1, min(n, i + w + 1)):
            lu[i, j - i + w] *= inv[i]


@kernel
def band_substitute(band: Band, work: np.ndarray) -> None:
    """work = P A^-1 P^T work in place (the band order): the two substitutions.

    Each row's sum runs over its envelope only (the zeros outside it would add exact
    zeros) and ends with the term of the row just solved, taken from a register, so the
    dependency chain from row to row is one multiply-add.
    """
    lu, inv = band.lu, band.inv_diag
    first, end = band.l_first, band.u_end
    n = lu.shape[0]
    w = (lu.shape[1] - 1) // 2
    if w == 0:  # diagonal
        for i in range(n):
            work[i] = work[i] * inv[i]
        return
    prev = work[0]  # the row just solved, kept in a register (no store-to-load wait)
    for i in range(1, n):  # L y = P b (row slices, unsigned counters: no wraparound tests)
        j0 = first[i]
        s = work[i]
        if j0 < i:
            row = lu[i, j0 - i + w : w]  # L[i, j0 .. i - 1]
            ws = work[j0:i]
            last = uint64(i - j0 - 1)
            for j in range(last):
                s -= row[j] * ws[j]
            s = s - row[last] * prev
            work[i] = s
        prev = s
    prev = 0.0
    for i in range(n - 1, -1, -1):  # (D^-1 U) x = D^-1 y
        s = work[i] * inv[i]
        j1 = end[i]
        if j1 > i + 1:
            row = lu[i, w + 1 : w + j1 - i]  # U'[i, i + 1 .. j1 - 1]
            ws = work[i + 1 : j1]
            for j in range(uint64(j1 - i - 2), uint64(0), -1):
                s -= row[j] * ws[j]
            s -= row[0] * prev
        work[i] = s
        prev = s


@kernel
def band_solve_ordered(band: Band, work: np.ndarray, out: np.ndarray) -> None:
    """out = A^-1 b for ``work`` = P b (b in the band order; ``work`` is overwritten)."""
    band_substitute(band, work)
    perm = band.perm
    for i in range(perm.shape[0]):
        out[perm[i]] = work[i]


@kernel
def band_solve_ordered_add(band: Band, work: np.ndarray, out: np.ndarray) -> None:
    """out += A^-1 b for ``work`` = P b (``work`` is overwritten)."""
    band_substitute(band, work)
    perm = band.perm
    for i in range(perm.shape[0]):
        out[perm[i]] += work[i]


@kernel
def band_solve(band: Band, rhs: np.ndarray, out: np.ndarray, work: np.ndarray) -> None:
    """out = A^-1 rhs with the factors of :func:`band_factor` (``out`` may alias ``rhs``)."""
    perm = band.perm
    for i in range(perm.shape[0]):
        work[i] = rhs[perm[i]]
    band_solve_ordered(band, work, out)


@kernel
def small_solve(A: np.ndarray, b: np.ndarray, k: int) -> bool:
    """Solve the leading k x k block A x = b in place (b becomes x); partial pivoting."""
    for c in range(k):
        p = c
        big = abs(A[c, c])
        for r in range(c + 1, k):
            if abs(A[r, c]) > big:
                big = abs(A[r, c])
                p = r
        if big == 0.0:
            return False
        if p != c:
            for j in range(k):
                A[c, j], A[p, j] = A[p, j], A[c, j]
            b[c], b[p] = b[p], b[c]
        for r in range(c + 1, k):
            f = A[r, c] / A[c, c]
            if f != 0.0:
                for j in range(c + 1, k):
                    A[r, j] -= f * A[c, j]
                b[r] -= f * b[c]
    for c in range(k - 1, -1, -1):
        s = b[c]
        for j in range(c + 1, k):
            s -= A[c, j] * b[j]
        b[c] = s / A[c, c]
    return True
