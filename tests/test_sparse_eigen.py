"""Banded factorizations and the damped-mode pencil (analyses.sparse_eigen)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

from rotordrop_cli.analyses.sparse_eigen import BandedLU, StatePencil, balance


def _chain(n: int, k: float = 1e8, kt: float = 1e4, grounded: bool = True) -> np.ndarray:
    """Stiffness of a chain with scattered numbering (a band only after RCM), SPD if grounded."""
    K = np.zeros((n, n))
    for i in range(n - 1):
        K[np.ix_([i, i + 1], [i, i + 1])] += (k if i % 2 else kt) * np.array([[1, -1], [-1, 1]])
    K[0, 0] += k if grounded else 0.0
    p = np.random.default_rng(3).permutation(n)
    return K[np.ix_(p, p)]


def test_symmetric_positive_definite_gets_cholesky_and_solves() -> None:
    K = _chain(40)
    lu = BandedLU(sp.csr_matrix(K))
    assert lu.cholesky is not None and not lu.singular
    b = np.random.default_rng(0).normal(size=(40, 3))
    x = lu.solve(b)
    assert np.linalg.norm(K @ x - b) <= 1e-9 * np.linalg.norm(b)
    assert np.allclose(x, np.linalg.solve(K, b), rtol=1e-8, atol=0)


@pytest.mark.parametrize("kind", ["nonsymmetric", "indefinite"])
def test_other_matrices_get_the_pivoted_lu(kind: str) -> None:
    K = _chain(30)
    if kind == "nonsymmetric":
        K[3, 5] += 0.3 * K[3, 3]
    else:
        K[7, 7] = -abs(K[7, 7])  # symmetric, not positive definite
    lu = BandedLU(sp.csr_matrix(K))
    assert lu.cholesky is None and not lu.singular
    b = np.random.default_rng(1).normal(size=30)
    assert np.allclose(lu.solve(b), np.linalg.solve(K, b), rtol=1e-8, atol=0)


def test_a_singular_stiffness_is_reported_singular() -> None:
    K = _chain(20, grounded=False)  # free-free chain: a rigid-body mode
    assert BandedLU(sp.csr_matrix(K)).singular


def test_balance_equals_its_definition_on_the_explicit_scaled_matrix() -> None:
    """The sweeps (two mat-vecs each) give the scaling of D^-1 |A| D built explicitly."""
    rng = np.random.default_rng(5)
    A = sp.random(60, 60, 0.1, random_state=7) * 1e6 + sp.diags(rng.uniform(1, 2, 60))
    A = sp.csr_matrix(A.toarray() * np.logspace(-4, 4, 60)[:, None])
    H = np.abs(A.toarray())
    np.fill_diagonal(H, 0.0)
    d = np.ones(60)
    for _ in range(40):
        B = H * d[None, :] / d[:, None]
        r, c = B.sum(axis=1), B.sum(axis=0)
        ok = (r > 0) & (c > 0)
        f = np.ones(60)
        f[ok] = 2.0 ** np.round(0.5 * np.log2(r[ok] / c[ok]))
        if np.all(f == 1.0):
            break
        d *= f
    assert np.any(d != 1.0)
    assert np.array_equal(balance(A), d)  # powers of 2: the scalings are exact


def test_pencil_eigenvalues_match_the_dense_state_matrix() -> None:
    """Lowest damped modes of M q'' + (D + Omega G) q' + K q = 0 vs a dense eigen-solve."""
    n = 24
    rng = np.random.default_rng(11)
    K = _chain(n)
    M = np.diag(rng.uniform(0.5, 2.0, n))
    D = 1e-4 * K + 0.1 * M
    G = np.zeros((n, n))
    for i in range(0, n - 1, 2):
        G[i, i + 1], G[i + 1, i] = 0.05, -0.05
    z = np.zeros((0, n))
    pen = StatePencil(K, D, G, M, np.zeros((n, 0)), z, z, np.zeros((0, 0)))
    assert pen.lu.cholesky is not None
    for omega in (0.0, 300.0):
        lam, _ = pen.eigs(omega, 12)
        Minv = np.linalg.inv(M)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ (D + omega * G)]])
        ref = sla.eigvals(A)
        ref = ref[np.argsort(np.abs(ref))][:12]
        got = lam[np.argsort(np.abs(lam))]
        assert np.allclose(np.sort_complex(got), np.sort_complex(ref), rtol=1e-9, atol=0)
