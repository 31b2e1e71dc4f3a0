"""Speed-dependent supports (bearing, pedestal-bearing and linear-AMB coefficients), numba.

Their stiffness and damping are tables in spin speed, interpolated linearly and held
outside the table (``np.interp``). All of them, stacked on the union of the breakpoints,
are therefore exactly piecewise linear in Omega on that grid: ``K_s(Omega)``, ``C_s(Omega)``
on the few DOFs ``dofs`` they act on. The effective matrix is factored with the
coefficients at Omega_ref; the change since, (K_s(Omega) - K_s(Omega_ref)) q +
(C_s(Omega) - C_s(Omega_ref)) q', goes on the right-hand side at the predicted state, like
the gyroscopic term (paper eq. 43, coefficients of eq. 29-30 at the current speed).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from rotordrop_cli.kernels.forcing import segment
from rotordrop_cli.kernels.jit import kernel


class Supports(NamedTuple):
    dofs: np.ndarray  # (ns,) int64 DOFs the speed-dependent coefficients act on
    w: np.ndarray  # (ng,) grid speeds (ng = 1: constant coefficients)
    K: np.ndarray  # (ng, ns, ns)
    C: np.ndarray  # (ng, ns, ns)
    K_ref: np.ndarray  # (ns, ns) at the speed of the factorization
    C_ref: np.ndarray


@kernel
def coefficients_at(sup: Supports, w: float, K: np.ndarray, C: np.ndarray) -> None:
    """K, C = the support coefficients at speed w (linear on the grid, held outside)."""
    g = sup.w
    ng = g.shape[0]
    if ng == 1 or w <= g[0]:
        j, s = 0, 0.0
    elif w >= g[ng - 1]:
        j, s = ng - 2, 1.0
    else:
        j = segment(g, w)
        s = (w - g[j]) / (g[j + 1] - g[j])
    ns = sup.dofs.shape[0]
    for a in range(ns):
        for b in range(ns):
            if ng == 1:
                K[a, b] = sup.K[0, a, b]
                C[a, b] = sup.C[0, a, b]
            else:
                K[a, b] = sup.K[j, a, b] + s * (sup.K[j + 1, a, b] - sup.K[j, a, b])
                C[a, b] = sup.C[j, a, b] + s * (sup.C[j + 1, a, b] - sup.C[j, a, b])


@kernel
def subtract_change(
    sup: Supports,
    w: float,
    q: np.ndarray,
    v: np.ndarray,
    K: np.ndarray,
    C: np.ndarray,
    out: np.ndarray,
) -> None:
    """out -= (K_s(w) - K_ref) q + (C_s(w) - C_ref) v on the support DOFs (K, C: work)."""
    if sup.w.shape[0] < 2:
        return
    coefficients_at(sup, w, K, C)
    d = sup.dofs
    for a in range(d.shape[0]):
        r = 0.0
        for b in range(d.shape[0]):
            r += (K[a, b] - sup.K_ref[a, b]) * q[d[b]] + (C[a, b] - sup.C_ref[a, b]) * v[d[b]]
        out[d[a]] -= r


@kernel
def forces_work(
    sup: Supports,
    w0: float,
    w1: float,
    q0: np.ndarray,
    v0: np.ndarray,
    q1: np.ndarray,
    v1: np.ndarray,
    K: np.ndarray,
    C: np.ndarray,
) -> tuple[float, float]:
    """Work of the support forces over a step (trapezoidal: dq . (f0 + f1) / 2), and the
    elastic energy 1/2 q1' sym(K_s(w1)) q1 at its end."""
    d = sup.dofs
    ns = d.shape[0]
    const = sup.w.shape[0] == 1  # constant coefficients: the table itself, no copies
    work = 0.0
    if not const:
        coefficients_at(sup, w0, K, C)
    Ka, Ca = (sup.K[0], sup.C[0]) if const else (K, C)
    for a in range(ns):
        f = 0.0
        for b in range(ns):
            f += Ka[a, b] * q0[d[b]] + Ca[a, b] * v0[d[b]]
        work -= 0.5 * (q1[d[a]] - q0[d[a]]) * f
    if not const:
        coefficients_at(sup, w1, K, C)
    e = 0.0
    for a in range(ns):
        f = 0.0
        fk = 0.0
        for b in range(ns):
            fk += Ka[a, b] * q1[d[b]]
            f += Ca[a, b] * v1[d[b]]
        work -= 0.5 * (q1[d[a]] - q0[d[a]]) * (f + fk)
        e += 0.5 * q1[d[a]] * fk
    return work, e
