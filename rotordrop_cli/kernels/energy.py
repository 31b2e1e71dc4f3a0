"""Energy audit of the drop transient, accumulated at every accepted step (numba).

Balance of the lateral motion (paper eq. 43 multiplied by q'):

    d/dt (1/2 q'M q' + 1/2 q'K q - F_g'q) = q'(F_u + F_l) - q'C_s q' - Omega q'G q'
        - Omega' q'G q + (bearing, AMB and contact forces) . q'

Each force's work over a step is the trapezoidal dq . (f_n + f_n+1) / 2 from the forces at
both ends of the step; average-acceleration Newmark (beta = 1/4, gamma = 1/2) satisfies
the balance of a linear system exactly (dq = h (v_n + v_n+1) / 2), so the residual
E(t) - E(0) - sum W is a self-check of the run; other schemes show their numerical
dissipation in it. Bearings, linear-AMB stiffness and contacts store elastic energy E_s:
their terms are W + dE_s, the work net of the stored energy (what they dissipated, < 0, or
fed in through cross-coupling or a speed-dependent stiffness), and E = 1/2 q'M q' +
1/2 q'K q - F_g'q + sum E_s (F_g: gravity and the preloads of powered AMBs).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from rotordrop_cli.kernels.auxiliary import contact_energy
from rotordrop_cli.kernels.forcing import (
    Loads,
    preload_scale,
    shock_acceleration,
    step_scale,
    unbalance_force,
)
from rotordrop_cli.kernels.jit import kernel
from rotordrop_cli.kernels.linalg import CSR, csr_form, dense_form
from rotordrop_cli.kernels.state import AUX_DELTA
from rotordrop_cli.kernels.supports import Supports, forces_work


class EnergyOps(NamedTuple):
    """What the audit needs besides the state: force matrices and load DOFs."""

    Cs: CSR  # structural damping
    G: CSR  # gyroscopic
    B: CSR  # (n, nz) linear-AMB control force -B z
    bearings: Supports  # linear bearings (pedestal links included)
    ambk: Supports  # linear-AMB stiffness and damping
    amb_dofs: np.ndarray  # (na,) actuator DOF of each nonlinear AMB axis
    aux_dofs: np.ndarray  # (2 nb,) x, y DOF of each auxiliary bearing
    unb_dofs: np.ndarray  # (2 n_u,)
    pre_dofs: np.ndarray  # (n_p,)
    step_dofs: np.ndarray  # (2 n_l,)
    shock_f: np.ndarray  # (2, n) inertial force of a unit load acceleration in x, y
    # Cs and G by columns when they are dense (a reduced model), else (0, 0)
    Cs_t: np.ndarray
    G_t: np.ndarray


@kernel
def _pair_work(dofs: np.ndarray, dq: np.ndarray, i: int, f0: tuple, f1: tuple) -> float:
    return 0.5 * (dq[dofs[2 * i]] * (f0[0] + f1[0]) + dq[dofs[2 * i + 1]] * (f0[1] + f1[1]))


@kernel
def support_energy(sup: Supports, w: float, q: np.ndarray, K: np.ndarray, C: np.ndarray) -> float:
    """1/2 q' K_s(w) q of a support table (K, C: work)."""
    return forces_work(sup, w, w, q, q, q, q, K, C)[1]


@kernel
def energy_step(
    bk: Any, st: Any, en: EnergyOps, ld: Loads, aux: np.ndarray, wk: Any, acc: Any
) -> None:
    """Add the work of every force over the step from state ``bk`` to ``st``."""
    n = st.q.shape[0]
    dq = wk.load0
    w0, w1 = bk.omega[0], st.omega[0]
    wd0, wd1 = bk.omega_dot[0], st.omega_dot[0]
    t0, t1 = bk.t[0], st.t[0]
    xm = wk.vp  # mean structural-damping and gyroscopic arguments over the step
    for i in range(n):
        dq[i] = st.q[i] - bk.q[i]
        wk.vp[i] = 0.5 * (bk.v[i] + st.v[i])
        wk.tmp[i] = 0.5 * (w0 * bk.v[i] + w1 * st.v[i] + wd0 * bk.q[i] + wd1 * st.q[i])
    if en.Cs_t.shape[0] > 0:
        acc.w_structural[0] -= dense_form(en.Cs_t, dq, xm, wk.dsol)
    elif en.Cs.indices.shape[0] > 0:
        acc.w_structural[0] -= csr_form(en.Cs, dq, xm)
    if en.G_t.shape[0] > 0:
        acc.w_drive[0] -= dense_form(en.G_t, dq, wk.tmp, wk.dsol)
    else:
        acc.w_drive[0] -= csr_form(en.G, dq, wk.tmp)
    # linear bearings and linear AMBs, net of their stored elastic energy
    if en.bearings.dofs.shape[0] > 0:
        wb, eb = forces_work(en.bearings, w0, w1, bk.q, bk.v, st.q, st.v, wk.sup_k, wk.sup_c)
        acc.w_bearings[0] += wb + (eb - bk.e_bearings[0])
        st.e_bearings[0] = eb
    w_amb = 0.0
    if en.ambk.dofs.shape[0] > 0:
        wa, ea = forces_work(en.ambk, w0, w1, bk.q, bk.v, st.q, st.v, wk.sup_k, wk.sup_c)
        w_amb = wa + (ea - bk.e_amb[0])
        st.e_amb[0] = ea
    nz = st.z.shape[0]
    if nz > 0 and bk.z.shape[0] == nz:
        w_amb -= 0.5 * (csr_form(en.B, dq, bk.z) + csr_form(en.B, dq, st.z))
    for ax in range(en.amb_dofs.shape[0]):
        w_amb += 0.5 * dq[en.amb_dofs[ax]] * (bk.f_amb[ax] + st.f_amb[ax])
    acc.w_amb[0] += w_amb
    # auxiliary bearings: work on the shaft net of the contact's elastic energy
    nb = aux.shape[0]
    e_c = 0.0
    w_c = 0.0
    for b in range(nb):
        e_c += contact_energy(aux[b], wk.info[b, AUX_DELTA])
        w_c += 0.5 * (
            dq[en.aux_dofs[2 * b]] * (bk.f_aux[2 * b] + st.f_aux[2 * b])
            + dq[en.aux_dofs[2 * b + 1]] * (bk.f_aux[2 * b + 1] + st.f_aux[2 * b + 1])
        )
    acc.w_contact[0] += w_c + (e_c - bk.e_contact[0])
    st.e_contact[0] = e_c
    # loads
    w_u = 0.0
    for i in range(ld.unb.shape[0]):
        on0, on1 = t0 >= ld.unb[i, 2], t1 >= ld.unb[i, 2]
        f0 = unbalance_force(ld.unb[i], w0, wd0, bk.phi[0]) if on0 else (0.0, 0.0)
        f1 = unbalance_force(ld.unb[i], w1, wd1, st.phi[0]) if on1 else (0.0, 0.0)
        w_u += _pair_work(en.unb_dofs, dq, i, f0, f1)
    acc.w_unbalance[0] += w_u
    w_l = 0.0
    if ld.pre.shape[0] > 0:
        s0, s1 = preload_scale(ld.decay, t0), preload_scale(ld.decay, t1)
        for j in range(ld.pre.shape[0]):
            w_l += 0.5 * dq[en.pre_dofs[j]] * ld.pre[j] * (s0 + s1)
    for i in range(ld.steps.shape[0]):
        s0, s1 = step_scale(ld.steps[i], t0), step_scale(ld.steps[i], t1)
        f0 = (s0 * ld.steps[i, 2], s0 * ld.steps[i, 3])
        f1 = (s1 * ld.steps[i, 2], s1 * ld.steps[i, 3])
        w_l += _pair_work(en.step_dofs, dq, i, f0, f1)
    if ld.shock.shape[0] > 0:
        ax0, ay0 = shock_acceleration(ld.shock, t0)
        ax1, ay1 = shock_acceleration(ld.shock, t1)
        if ax0 != 0.0 or ax1 != 0.0 or ay0 != 0.0 or ay1 != 0.0:
            for i in range(n):
                w_l += (
                    0.5 * dq[i] * (en.shock_f[0, i] * (ax0 + ax1) + en.shock_f[1, i] * (ay0 + ay1))
                )
    acc.w_loads[0] += w_l
