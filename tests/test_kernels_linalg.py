"""Kernel linear algebra and the speed-dependent support tables against NumPy."""

from __future__ import annotations

import numpy as np
import pytest

from rotordrop_cli.kernels import linalg as la
from rotordrop_cli.kernels.supports import Supports, coefficients_at, subtract_change


@pytest.mark.parametrize(("n", "w"), [(1, 0), (5, 1), (40, 3), (104, 7)])
def test_banded_lu_after_rcm_solves_like_numpy(n: int, w: int) -> None:
    """A permuted band matrix (half bandwidth w, scrambled order): RCM recovers a band and
    the no-pivot LU solves it to round-off (diagonally dominant, as K_eff is)."""
    rng = np.random.default_rng(n)
    A = np.zeros((n, n))
    for i in range(n):
        for j in range(max(0, i - w), min(n, i + w + 1)):
            A[i, j] = rng.normal()
    A += 10 * np.eye(n)
    p = rng.permutation(n)
    A = A[np.ix_(p, p)]
    band = la.band_factor(A)
    assert band.lu.shape[1] <= 2 * (2 * w) + 1  # RCM found a band of the same order
    b = rng.normal(size=n)
    x = np.empty(n)
    la.band_solve(band, b, x, np.empty(n))
    np.testing.assert_allclose(x, np.linalg.solve(A, b), rtol=0, atol=1e-14)


def test_band_factor_refuses_a_zero_pivot() -> None:
    with pytest.raises(ArithmeticError):
        la.band_factor(np.array([[0.0, 1.0], [1.0, 0.0]]))


def test_small_solve_with_pivoting() -> None:
    rng = np.random.default_rng(3)
    A = rng.normal(size=(6, 6))
    A[0, 0] = 0.0  # needs a row exchange
    b = rng.normal(size=6)
    ref = np.linalg.solve(A, b)
    work, x = A.copy(), b.copy()
    assert la.small_solve(work, x, 6)
    np.testing.assert_allclose(x, ref, rtol=1e-12)


def test_fused_csr_product_and_bilinear_form() -> None:
    rng = np.random.default_rng(4)
    A, B, C = (rng.normal(size=(7, 7)) * (rng.random((7, 7)) < 0.4) for _ in range(3))
    x, y, z = rng.normal(size=(3, 7))
    out = np.ones(7)
    la.csr3_matvec_add(la.csr3(A, B, C), x, y, z, True, out)
    np.testing.assert_allclose(out, 1 + A @ x + B @ y + C @ z, rtol=1e-13)
    out = np.zeros(7)
    la.csr3_matvec_add(la.csr3(A, B, C), x, y, z, False, out)
    np.testing.assert_allclose(out, A @ x + B @ y, rtol=1e-13)
    assert la.csr_form(la.csr(A), y, x) == pytest.approx(y @ A @ x, rel=1e-13)


def test_support_table_is_np_interp_and_its_change_goes_to_the_rhs() -> None:
    """Coefficients on the grid = np.interp of each entry (held outside); the right-hand
    side change is -(K(w) - K_ref) q - (C(w) - C_ref) v on the support DOFs only."""
    w = np.array([0.0, 100.0, 300.0])
    K = np.array([[[1.0, 0.5], [0.2, 2.0]], [[3.0, 0.0], [0.0, 4.0]], [[9.0, 1.0], [1.0, 1.0]]])
    C = 0.1 * K
    sup = Supports(np.array([1, 3]), w, K, C, np.zeros((2, 2)), np.zeros((2, 2)))
    coefficients_at(sup, 50.0, sup.K_ref, sup.C_ref)
    Kw, Cw = np.empty((2, 2)), np.empty((2, 2))
    for speed in (-5.0, 0.0, 50.0, 100.0, 250.0, 400.0):
        coefficients_at(sup, speed, Kw, Cw)
        for a in range(2):
            for b in range(2):
                assert Kw[a, b] == pytest.approx(np.interp(speed, w, K[:, a, b]), rel=1e-14)
    q, v = np.arange(5.0), np.arange(5.0)[::-1].copy()
    out = np.zeros(5)
    subtract_change(sup, 250.0, q, v, Kw, Cw, out)
    coefficients_at(sup, 250.0, Kw, Cw)
    d = [1, 3]
    ref = -((Kw - sup.K_ref) @ q[d] + (Cw - sup.C_ref) @ v[d])
    np.testing.assert_allclose(out[d], ref, rtol=1e-13)
    assert out[0] == out[2] == out[4] == 0.0


def _banded(n: int, w: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A band matrix of half width w in a scrambled order, and that order's inverse."""
    rng = np.random.default_rng(seed)
    A = np.zeros((n, n))
    for i in range(n):
        for j in range(max(0, i - w), min(n, i + w + 1)):
            A[i, j] = rng.normal() * (rng.random() < 0.7)
    A += 10 * np.eye(n)
    p = rng.permutation(n)
    return A[np.ix_(p, p)], np.argsort(p)


@pytest.mark.parametrize(("n", "w"), [(1, 0), (6, 1), (50, 4), (104, 7)])
def test_band_matrices_product_in_the_band_order(n: int, w: int) -> None:
    """Diagonal storage in the order perm: the fused product equals P (A x + B y + C z)."""
    mats = [_banded(n, w, s)[0] for s in (1, 1, 1)]
    rng = np.random.default_rng(5)
    mats = [A * rng.normal(size=A.shape) for A in mats]  # same pattern, other values
    perm = la.bandwidth_order(sum(np.abs(A) for A in mats))
    wb = la.half_bandwidth(sum(np.abs(A) for A in mats), perm)
    bm = la.band_matrices(mats, perm, wb)
    x, y, z = rng.normal(size=(3, n))
    out = np.ones(n)
    la.band3_matvec_add(bm, x[perm], y[perm], z[perm], True, out)
    ref = mats[0] @ x + mats[1] @ y + mats[2] @ z
    np.testing.assert_allclose(out, 1 + ref[perm], rtol=1e-12, atol=1e-12)
    out = np.zeros(n)
    la.band3_matvec_add(bm, x[perm], y[perm], z[perm], False, out)
    np.testing.assert_allclose(out, (mats[0] @ x + mats[1] @ y)[perm], rtol=1e-12, atol=1e-12)
    if n > 2:  # a full matrix does not fit a narrower band
        with pytest.raises(ValueError):
            la.band_matrices([np.ones((n, n))], np.arange(n), n - 2)


@pytest.mark.parametrize(("n", "w"), [(1, 0), (6, 1), (50, 4), (104, 7)])
def test_band_factor_from_diagonals_and_unit_solves(n: int, w: int) -> None:
    """The LU built from diagonal storage solves like NumPy; unit solves are columns of A^-1."""
    A, _ = _banded(n, w, n + 7)
    perm = la.bandwidth_order(A) if n > 1 else np.arange(n, dtype=np.int64)
    wb = la.half_bandwidth(A != 0, perm)
    band = la.band_factor_diagonals(la.band_matrices([A], perm, wb).d[0], perm)
    ref = la.band_factor(A, perm, wb)
    np.testing.assert_array_equal(band.lu, ref.lu)
    b = np.random.default_rng(2).normal(size=n)
    x = np.empty(n)
    la.band_solve(band, b, x, np.empty(n))
    np.testing.assert_allclose(x, np.linalg.solve(A, b), rtol=0, atol=1e-13)
    dofs = np.array(sorted({0, n // 2, n - 1}), dtype=np.int64)
    H = np.empty((len(dofs), n))
    la.band_unit_solves(band, dofs, H, np.empty(n))
    np.testing.assert_allclose(H, np.linalg.inv(A)[:, dofs].T, rtol=0, atol=1e-13)
    with pytest.raises(ArithmeticError):
        la.band_factor_diagonals(np.zeros((1, 2)), np.arange(2))


def test_envelope_and_zero_diagonals_are_skipped_exactly() -> None:
    """A beam-like pattern: a "mass" on the even offsets, a "gyroscopic" matrix on the odd
    ones (no shared diagonal), rows starting inside the band. The solve over each row's
    envelope and the product over each matrix's own diagonals give bit for bit what the
    full band gives (the skipped terms are exact zeros), and match NumPy."""
    n, w = 60, 6
    rng = np.random.default_rng(11)
    i, j = np.indices((n, n))
    off = j - i
    M = np.where((np.abs(off) <= w) & (off % 2 == 0), rng.normal(size=(n, n)), 0.0)
    G = np.where((np.abs(off) <= w - 1) & (off % 2 == 1), rng.normal(size=(n, n)), 0.0)
    M[np.abs(off) > 2 * (i % 3)] = 0.0  # a profile: rows starting at different columns
    A = M + G + 20 * np.eye(n)
    perm = np.arange(n, dtype=np.int64)
    band = la.band_factor(A, perm, w)
    assert np.any(band.l_first > np.maximum(0, np.arange(n) - w))  # some rows start later
    full = band._replace(
        l_first=np.maximum(0, np.arange(n) - w), u_end=np.minimum(n, np.arange(n) + w + 1)
    )
    b = rng.normal(size=n)
    x, xf = np.empty(n), np.empty(n)
    la.band_solve(band, b, x, np.empty(n))
    la.band_solve(full, b, xf, np.empty(n))
    np.testing.assert_array_equal(x, xf)
    np.testing.assert_allclose(x, np.linalg.solve(A, b), rtol=0, atol=1e-13)
    bm = la.band_matrices([M, A, G], perm, w)
    assert bm.used.min() == 0 and bm.used.max() == 1
    allused = bm._replace(used=np.ones_like(bm.used))
    v = rng.normal(size=(3, n))
    for with_c in (True, False):
        out, ref = np.ones(n), np.ones(n)
        la.band3_matvec_add(bm, v[0], v[1], v[2], with_c, out)
        la.band3_matvec_add(allused, v[0], v[1], v[2], with_c, ref)
        np.testing.assert_array_equal(out, ref)
        dense = M @ v[0] + A @ v[1] + (G @ v[2] if with_c else 0.0)
        np.testing.assert_allclose(out, 1 + dense, rtol=1e-12, atol=1e-12)
    out, ref = np.zeros(n), np.zeros(n)
    la.band_matvec_add(bm, 2, v[2], out)
    la.band_matvec_add(allused, 2, v[2], ref)
    np.testing.assert_array_equal(out, ref)
    np.testing.assert_allclose(out, G @ v[2], rtol=1e-12, atol=1e-12)
