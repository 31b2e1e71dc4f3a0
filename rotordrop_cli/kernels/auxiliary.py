"""Forces of the auxiliary bearings at the Newton DOFs, the inner-race dynamics and the
friction torque on the spin (numba), shared by the implicit and explicit kernels."""

from __future__ import annotations

import math

import numpy as np

from rotordrop_cli.kernels.contact import (
    F0,
    HERTZ_K,
    HERTZ_N,
    K0,
    KIND,
    NLAY,
    POWER_LAW,
    R0,
    RACE_C,
    RACE_J,
    RACE_R,
    RACE_T0,
    RS0,
    contact_force_dt,
    radial_force,
    slip_speed,
)
from rotordrop_cli.kernels.jit import kernel
from rotordrop_cli.kernels.state import (
    AUX_CONTACT,
    AUX_DELTA,
    AUX_FX,
    AUX_FY,
    AUX_N,
    AUX_RACE,
    AUX_T,
    AUX_VT,
)

RACE_W0 = 1.0  # rad/s over which the constant race drag torque is regularized (tanh)


@kernel
def aux_forces(
    aux: np.ndarray,
    s_dofs_u: np.ndarray,
    vs: np.ndarray,
    omega: float,
    race_w: np.ndarray,
    f: np.ndarray,
    jq: np.ndarray,
    jv: np.ndarray,
    jr: np.ndarray,
    dtf: np.ndarray,
    info: np.ndarray,
    jac: np.ndarray,
) -> None:
    """Forces of every auxiliary bearing at contact-DOF displacements ``s_dofs_u``.

    Fills f (m,), the 2x2 blocks of jq, jv (m, m), jr (m, n_aux) = df/d(race speed),
    dtf (n_aux, 5) = dT/d(x, y, xdot, ydot, v_t) and info (n_aux, 8); ``jac`` (2, 4) is work.
    """
    for b in range(aux.shape[0]):
        i = 2 * b
        p = aux[b]
        fx, fy, nf, tf, vt, delta = contact_force_dt(
            p,
            s_dofs_u[i],
            s_dofs_u[i + 1],
            vs[i],
            vs[i + 1],
            slip_speed(p, omega, race_w[b]),
            jac,
            dtf[b],
        )
        f[i] = fx
        f[i + 1] = fy
        for r in range(2):
            for c in range(2):
                jq[i + r, i + c] = jac[r, c]
                jv[i + r, i + c] = jac[r, 2 + c]
        # F depends on the race speed through v_t only: dF/dw_r = -R_r dT/dv_t (s, -c)
        # (a fixed race is no Newton unknown: no column)
        jr[i, b] = 0.0
        jr[i + 1, b] = 0.0
        if p[RACE_J] > 0.0:
            dx, dy = s_dofs_u[i] - p[3], s_dofs_u[i + 1] - p[4]
            rr = math.hypot(dx, dy)
            if rr > 0.0:
                jr[i, b] = -p[RACE_R] * dtf[b, 4] * dy / rr
                jr[i + 1, b] = p[RACE_R] * dtf[b, 4] * dx / rr
        info[b, AUX_FX] = fx
        info[b, AUX_FY] = fy
        info[b, AUX_N] = nf
        info[b, AUX_T] = tf
        info[b, AUX_VT] = vt
        info[b, AUX_DELTA] = delta
        info[b, AUX_CONTACT] = 1.0 if nf > 0.0 else 0.0
        info[b, AUX_RACE] = race_w[b]


@kernel
def race_acceleration(p: np.ndarray, t_force: float, w: float) -> tuple[float, float, float]:
    """Race J w' = T R_r - T0 tanh(w / w0) - c w: (w', dw'/dT, dw'/dw); zeros for a fixed race."""
    J = p[RACE_J]
    if J <= 0.0:
        return 0.0, 0.0, 0.0
    th = math.tanh(w / RACE_W0)
    acc = (t_force * p[RACE_R] - p[RACE_T0] * th - p[RACE_C] * w) / J
    return acc, p[RACE_R] / J, (-p[RACE_T0] * (1.0 - th * th) / RACE_W0 - p[RACE_C]) / J


@kernel
def friction_torque(aux: np.ndarray, info: np.ndarray) -> float:
    """Torque of the friction forces on the rotor about the spin axis, as a drag (>0 slows)."""
    tq = 0.0
    for b in range(aux.shape[0]):
        tq += info[b, AUX_T] * aux[b, 2]
    return tq


@kernel
def contact_energy(p: np.ndarray, delta: float) -> float:
    """Elastic energy int_0^delta F_r of one contact: power law, piecewise layers, or the
    piecewise retainer in series with a rolling-element law (complementary energy)."""
    if delta <= 0.0:
        return 0.0
    n = int(p[NLAY])
    if int(p[KIND]) == POWER_LAW:
        e = 0.0
        for j in range(n):
            e += p[K0 + j] * delta ** (p[RS0 + j] + 1.0) / (p[RS0 + j] + 1.0)
        return e
    if p[HERTZ_K] > 0.0:
        # U = F delta - int_0^F delta(F') dF', delta(F) = d_retainer(F) + (F / k_h)^(1/n)
        f = radial_force(p, delta)[0]
        kh, nh = p[HERTZ_K], p[HERTZ_N]
        comp = nh / (nh + 1.0) * f ** ((nh + 1.0) / nh) / kh ** (1.0 / nh)
        for j in range(n):
            f_lo = p[F0 + j]
            f_hi = p[F0 + j + 1] if j + 1 < n else np.inf
            if f <= f_lo:
                break
            top = min(f, f_hi)
            d0 = p[RS0 + j] - p[R0]
            comp += d0 * (top - f_lo) + 0.5 * (top - f_lo) ** 2 / p[K0 + j]
        return f * delta - comp
    r = p[R0] + delta
    e = 0.0
    for j in range(n):
        r_start = p[RS0 + j]
        r_stop = p[RS0 + j + 1] if j + 1 < n else np.inf
        if r <= r_start:
            break
        x = min(r, r_stop) - r_start
        e += p[F0 + j] * x + 0.5 * p[K0 + j] * x * x
    return e
