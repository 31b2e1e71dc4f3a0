"""Implicit step of the drop transient: Newmark (beta, gamma) and Wilson-theta, numba.

Equations of motion (paper eq. 43-45), with controller states z of linear AMBs:

    M q'' + (C + Omega G) q' + (K + Omega' G) q + B z = F(t) + F_aux(q, q', Omega)
    z' = A z + Eq q + Ev q'

A step of size h = theta dt uses Newmark's (beta, gamma) (Wilson: beta = 1/6, gamma = 1/2,
theta > 1; Newmark: theta = 1; see :class:`Scheme`). The controller states follow the
trapezoidal rule over the same step, linear in q_{n+1}, condensed into the effective matrix
K_eff = K + gamma/(beta h) C + M/(beta h^2) + B Zq (banded LU, once per factorization).
Per step: one right-hand side M (c0 q~) + C (c1 q~ - v~) + F(t + h) - corrections, one
banded solve for the linear response q_lin, then Newton-Raphson on the nonlinear DOFs only
(q = q_lin + H f, H = K_eff^-1 at those DOFs, full analytic tangent
I - H_SS (dF/dq + gamma/(beta h) dF/dq')). Wilson-theta interpolates back to t + dt
(linear acceleration, paper eq. 38-42). Everything is allocation-free: buffers are in
:data:`rotordrop_cli.kernels.state.WORK_LAYOUT`.

Contract: :func:`implicit_step` advances the state by one step and returns a status;
:func:`implicit_chunk` runs steps with a backup of the state before each trial step and
restores it when the step fails (also undoing AMB power events applied for that step).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from rotordrop_cli.kernels import drop_stats
from rotordrop_cli.kernels.amb import ACT, POWERED, SENS, Z2, AMBAxes, amb_force
from rotordrop_cli.kernels.auxiliary import aux_forces, friction_torque, race_acceleration
from rotordrop_cli.kernels.contact import RACE_J, RACE_R
from rotordrop_cli.kernels.energy import EnergyOps, energy_step
from rotordrop_cli.kernels.forcing import (
    COASTDOWN,
    Loads,
    SpeedParams,
    coastdown_rate,
    load_response,
    prescribed_speed,
    speed_balance,
)
from rotordrop_cli.kernels.jit import kernel
from rotordrop_cli.kernels.linalg import (
    CSR,
    Band,
    BandMatrices,
    band3_matvec_add,
    band_matvec_add,
    band_solve_ordered,
    band_solve_ordered_add,
    csr_matvec_add,
    dense3_matvec_add,
    dense_matvec_add,
    dense_solve_ordered,
    small_solve,
)
from rotordrop_cli.kernels.state import (
    AUX_FX,
    AUX_FY,
    AUX_T,
    AUX_VT,
    Output,
    copy_into,
    record_step,
)
from rotordrop_cli.kernels.step_control import CALM, contact_changed, local_error
from rotordrop_cli.kernels.supports import Supports, subtract_change

# the state's contact-DOF displacements may differ from the converged Newton iterate by
# its residual (<= atol + rtol |u|) and round-off; more is a Newton that did not solve the
# step's equations (the kernel's self-check: the step is rolled back as failed)
GAP_FACTOR = 4.0
# status codes (step and chunk)
DONE, REFACTOR, NEWTON_FAILED, DIVERGED, NEED_SUBSTEPS, STOPPED = 0, 1, 2, 3, 4, 5
# adaptive step: the trial step was rolled back (error too large / a contact closed or
# opened: back to dt) or the step may double
DT_REDUCE, DT_GROW, DT_EVENT = 6, 7, 8


class Scheme(NamedTuple):
    """A time integration scheme as data: Newmark (beta, gamma) over theta dt (Wilson:
    beta = 1/6, gamma = 1/2, theta > 1), or explicit RK4 (beta, gamma, theta unused)."""

    beta: float
    gamma: float
    theta: float
    explicit: bool


def newmark(beta: float = 0.25, gamma: float = 0.5) -> Scheme:
    return Scheme(beta, gamma, 1.0, False)


def wilson(theta: float = 1.4) -> Scheme:
    return Scheme(1.0 / 6.0, 0.5, theta, False)


RK4 = Scheme(0.0, 0.0, 0.0, True)


class Settings(NamedTuple):
    """What a chunk needs besides the operators: its time grid and the driver's policies.

    Step i of a chunk ends at t = t_base + (k0 + i + 1) dt (no accumulated addition); an
    output row is stored when (k0 + i + 1) is a multiple of ``stride`` (0: never, the
    sub-steps of a halved step).
    """

    dt: float
    t_base: float
    k0: int
    stride: int
    rtol: float
    atol: float
    max_iter: int
    omega_ref: float  # speed of the factorization
    omega_dot_ref: float
    speed_tol: float  # REFACTOR when |Omega - Omega_ref| > speed_tol max(|Omega_ref|, 1)
    div: float  # divergence factor x clearance
    stop_speed: float = 0.0  # STOPPED once |Omega| < stop_speed (0: never; a spin-down)
    corrector: int = 0  # fixed-point passes of the speed/support correction (0: predictor)
    err_tol: float = 0.0  # adaptive: local error bound per step at the s_dofs [m] (0: off)
    shrink: int = 0  # adaptive: 1 = a step above err_tol is rolled back (DT_REDUCE)
    grow: int = 0  # adaptive: 1 = DT_GROW after calm_steps calm steps at an even k
    calm_steps: int = 0


class Implicit(NamedTuple):
    """Operators of one factorization (step h = theta dt, coefficients at Omega_ref)."""

    band: Band  # K_eff
    MCG: BandMatrices  # c0 M, C + Omega_ref G, -G in the band order (pinned DOFs zeroed)
    B: CSR  # (n, nz)
    HsT: np.ndarray  # (m, n) response to a unit force at each Newton DOF
    Hss: np.ndarray  # (m, m)
    Zi: np.ndarray  # (nz, nz) (I - h/2 A)^-1
    Zq: np.ndarray  # (nz, n)
    sup: Supports
    # a small dense effective matrix (a reduced model, kernels.linalg.is_dense): the
    # product's matrices by columns Dt[k, j] and (P K_eff P^T)^-1 by columns; (3, 0, 0)
    # and (0, 0) for a banded step
    Dt: np.ndarray
    inv_t: np.ndarray


class Control(NamedTuple):
    """Linear controller-state dynamics z' = A z + Eq q + Ev q'."""

    A: np.ndarray
    Eq: np.ndarray
    Ev: np.ndarray


@kernel
def amb_events(st: Any, ambs: AMBAxes, t1: float) -> None:
    """Apply the AMB power events due before t1; a restored axis restarts its controller.

    Called with t1 = t_n + dt/2: an event acts from the grid time nearest to it.
    """
    ev = ambs.events
    k = int(st.next_event[0])
    while k < ev.shape[0] and ev[k, 0] < t1:
        ax = int(ev[k, 1])
        st.amb[ax, POWERED] = ev[k, 2]
        if ev[k, 2] > 0.0:
            k2 = int(ambs.table[ax, Z2])
            st.z[k2] = 0.0
            st.z[k2 - 1] = 0.0
            st.zd[k2] = 0.0
            st.zd[k2 - 1] = 0.0
        k += 1
    st.next_event[0] = k


@kernel
def advance_speed(st: Any, sp: SpeedParams, dt: float, t1: float) -> tuple[float, float, float]:
    """Speed, acceleration and spin angle at t1 = t + dt."""
    if int(sp.p[0]) == COASTDOWN:
        wd = coastdown_rate(sp, st.omega[0], st.torque[0])
        w1 = st.omega[0] + dt * wd  # friction torque lagged by one step (explicit)
    else:
        w1, wd = prescribed_speed(sp, t1)
    phi1 = st.phi[0] + 0.5 * dt * (st.omega[0] + w1)
    return w1, wd, phi1


@kernel
def _dense_add(A: np.ndarray, x: np.ndarray, alpha: float, out: np.ndarray) -> None:
    for i in range(A.shape[0]):
        s = 0.0
        for j in range(A.shape[1]):
            s += A[i, j] * x[j]
        out[i] += alpha * s


@kernel
def implicit_step(
    st: Any,
    wk: Any,
    op: Implicit,
    ctl: Control,
    ld: Loads,
    sp: SpeedParams,
    aux: np.ndarray,
    ambs: AMBAxes,
    s_dofs: np.ndarray,
    sch: Scheme,
    cfg: Settings,
    t1: float,
    cnt: Any,
) -> int:
    """One step from st.t to t1 (= st.t + cfg.dt on the grid); DONE or NEWTON_FAILED.

    Newton unknowns: the displacements at the nonlinear DOFs ``s_dofs`` (2 per auxiliary
    bearing first, then the actuator and sensor DOFs of nonlinear AMBs) and the speeds of
    the rotating inner races (backward Euler; fixed races are not unknowns).
    """
    n = st.q.shape[0]
    m = s_dofs.shape[0]
    nb = aux.shape[0]
    nz = st.z.shape[0]
    na = ambs.table.shape[0]
    dt, beta, gamma, theta = cfg.dt, sch.beta, sch.gamma, sch.theta
    h = theta * dt
    c0 = 1.0 / (beta * h * h)
    c1 = gamma / (beta * h)
    t = st.t[0]
    qt, vt, rhs, ql, tmp = wk.qt, wk.vt, wk.rhs, wk.ql, wk.tmp
    amb_events(st, ambs, t + 0.5 * dt)
    w1, wd1, phi1 = advance_speed(st, sp, dt, t1)
    # loads at t_n+1 (and t_n, linearly extrapolated to t_n + theta dt, eq. 40)
    load_response(ld, t1, w1, wd1, phi1, rhs)
    if theta != 1.0:
        load_response(ld, t, st.omega[0], st.omega_dot[0], st.phi[0], wk.load0)
        for i in range(n):
            rhs[i] = wk.load0[i] + theta * (rhs[i] - wk.load0[i])
    w_theta = st.omega[0] + theta * (w1 - st.omega[0])
    # speed moved since the factorization: (Omega - Omega_ref) G v + (Omega' - Omega'_ref) G q
    # and the support coefficients' change, on the right-hand side at the predicted state
    dw = w_theta - cfg.omega_ref
    dwd = wd1 - cfg.omega_dot_ref
    varying = op.sup.w.shape[0] > 1
    gyro = dw != 0.0 or dwd != 0.0
    # predictors, in one pass that also lays out the product's vectors in the band order
    # (px = q~, py = c1 q~ - v~, pz = dw v_p + dwd q_p)
    perm = op.band.perm
    px, py, pz, rp = wk.px, wk.py, wk.pz, wk.band
    hq = h * h * (0.5 - beta)
    hv = (1.0 - gamma) * h
    for i in range(n):
        k = perm[i]
        q, v, a = st.q[k], st.v[k], st.a[k]
        q_t = q + h * v + hq * a
        v_t = v + hv * a
        qt[k] = q_t
        vt[k] = v_t
        px[i] = q_t
        py[i] = c1 * q_t - v_t
        if nz > 0:
            tmp[k] = c1 * q_t - v_t
        if gyro or varying:
            v_p = v + h * a
            q_p = q + h * v + 0.5 * h * h * a
            wk.vp[k] = v_p
            wk.qp[k] = q_p
            pz[i] = dw * v_p + dwd * q_p
    # controller states: trapezoidal rule, condensed
    z0 = wk.z0
    if nz > 0:
        for k in range(nz):
            wk.rhs_z[k] = st.z[k] + 0.5 * h * st.zd[k]
        for k in range(nz):
            s = 0.0
            for j in range(n):
                s -= ctl.Ev[k, j] * tmp[j]
            wk.rhs_z[k] += 0.5 * h * s
        for k in range(nz):
            s = 0.0
            for j in range(nz):
                s += op.Zi[k, j] * wk.rhs_z[j]
            z0[k] = s
    if varying:
        subtract_change(op.sup, w_theta, wk.qp, wk.vp, wk.sup_k, wk.sup_c, rhs)
    if nz > 0:
        csr_matvec_add(op.B, z0, -1.0, rhs)
    for i in range(n):
        rp[i] = rhs[perm[i]]
    # one fused product c0 M q~ + (C + Omega_ref G) (c1 q~ - v~) - G (dw v_p + dwd q_p)
    # (diagonal passes in the band order), then the band solve
    dense = op.inv_t.shape[0] > 0
    if dense:
        dense3_matvec_add(op.Dt, px, py, pz, gyro, rp)
        dense_solve_ordered(op.inv_t, perm, rp, ql, wk.dsol, False)
    else:
        band3_matvec_add(op.MCG, px, py, pz, gyro, rp)
        band_solve_ordered(op.band, rp, ql)
    # Newton-Raphson on the nonlinear DOFs and the rotating-race speeds; with
    # cfg.corrector > 0, fixed-point passes put the speed and support corrections at the
    # solved state instead of the predictor (K_eff dq = -G (dw dv + dwd dq) - dK dq - dC dv)
    n_pass = 1 + (cfg.corrector if (gyro or varying) else 0)
    u, info, ridx = wk.u, wk.info, wk.race_idx
    g_conv, tol_conv = 0.0, 0.0  # residual and tolerance of the last converged Newton
    for pas in range(n_pass):
        solve = True
        if pas > 0:
            f = st.f
            H = op.HsT
            last = pas == n_pass - 1  # the state change of the last pass is not needed
            keep = varying or not last
            for i in range(n):
                k = perm[i]
                qk = ql[k]
                for j in range(m):
                    qk += f[j] * H[j, k]
                dq_k = qk - wk.qp[k]
                dv_k = vt[k] + c1 * (qk - qt[k]) - wk.vp[k]
                if keep:
                    wk.s_q[k] = dq_k
                    wk.s_v[k] = dv_k
                pz[i] = dw * dv_k + dwd * dq_k
                rp[i] = 0.0
            if dense:  # -G (dw dv + dwd dq)
                dense_matvec_add(op.Dt, 2, pz, rp)
            else:
                band_matvec_add(op.MCG, 2, pz, rp)
            if varying:
                for i in range(n):
                    rhs[i] = 0.0
                subtract_change(op.sup, w_theta, wk.s_q, wk.s_v, wk.sup_k, wk.sup_c, rhs)
                for i in range(n):
                    rp[i] += rhs[perm[i]]
            for i in range(m):
                wk.du[i] = ql[s_dofs[i]]
            if dense:
                dense_solve_ordered(op.inv_t, perm, rp, ql, wk.dsol, True)
            else:
                band_solve_ordered_add(op.band, rp, ql)
            # the correction moved the linear response at the Newton DOFs by less than the
            # converged residual's margin: the iterate still solves the step's equations
            # within tolerance (|g - dql_s| <= |g| + |dql_s|), no new iteration
            shift = 0.0
            for i in range(m):
                shift = max(shift, abs(ql[s_dofs[i]] - wk.du[i]))
            solve = g_conv + shift > tol_conv
            if not last:
                for i in range(n):
                    wk.qp[i] += wk.s_q[i]
                    wk.vp[i] += wk.s_v[i]
        if m > 0 and solve:
            u, g, du, vs, fs = wk.u, wk.g, wk.du, wk.vs, wk.fs
            jq, jv, jr, jac, info = wk.jq, wk.jv, wk.jr, wk.jac, wk.info
            ridx = wk.race_idx
            k_unk = m
            for b in range(nb):
                if aux[b, RACE_J] > 0.0:
                    ridx[b] = k_unk
                    k_unk += 1
                else:
                    ridx[b] = -1.0
            for i in range(m):
                s = ql[s_dofs[i]]
                for j in range(m):
                    s += op.Hss[i, j] * st.f[j]
                u[i] = s
            for b in range(nb):
                wk.s_r[b] = st.race_w[b]
                if ridx[b] >= 0:
                    u[int(ridx[b])] = st.race_w[b]
            converged = False
            g_prev = np.inf
            for i in range(k_unk):
                du[i] = 0.0
            backtracks = 0
            for it in range(cfg.max_iter):
                for i in range(m):
                    vs[i] = vt[s_dofs[i]] + c1 * (u[i] - qt[s_dofs[i]])
                for b in range(nb):
                    if ridx[b] >= 0:
                        wk.s_r[b] = u[int(ridx[b])]
                for i in range(m):
                    fs[i] = 0.0
                # the force tangent: aux_forces writes its 2 x 2 blocks whole, the AMB
                # axes add into their actuator rows (zeroed here); every other entry of
                # jq, jv is zero from the start and never written
                for ax in range(na):
                    ia = int(ambs.table[ax, ACT])
                    for j in range(m):
                        jq[ia, j] = 0.0
                        jv[ia, j] = 0.0
                aux_forces(aux, u, vs, w_theta, wk.s_r, fs, jq, jv, jr, wk.dtf, info, wk.jac24)
                for ax in range(na):
                    p = ambs.table[ax]
                    ia, js, k2 = int(p[ACT]), int(p[SENS]), int(p[Z2])
                    zq = op.Zq[k2, s_dofs[js]]
                    f_a, dfdx, dfdic = amb_force(
                        p, u[ia], z0[k2] + zq * u[js], st.amb[ax], h, wk.amb_info[ax]
                    )
                    fs[ia] += f_a
                    jq[ia, ia] += dfdx
                    jq[ia, js] += dfdic * zq
                gnorm = 0.0
                unorm = 0.0
                for i in range(m):
                    hf = 0.0
                    for j in range(m):
                        hf += op.Hss[i, j] * fs[j]
                    g[i] = u[i] - ql[s_dofs[i]] - hf
                    gnorm = max(gnorm, abs(g[i]))
                    unorm = max(unorm, abs(u[i]))
                for b in range(nb):  # race residuals (backward Euler, see the tangent)
                    if ridx[b] >= 0:
                        r = int(ridx[b])
                        alpha = race_acceleration(aux[b], info[b, AUX_T], u[r])[0]
                        g[r] = u[r] - st.race_w[b] - h * alpha
                        gnorm = max(gnorm, abs(g[r]) * aux[b, RACE_R] * h)  # as slip distance
                cnt.newton_total[0] += 1
                if gnorm <= cfg.atol + cfg.rtol * unorm:
                    converged = True
                    g_conv, tol_conv = gnorm, cfg.atol + cfg.rtol * unorm
                    cnt.newton_max[0] = max(cnt.newton_max[0], it + 1)
                    break
                if gnorm > g_prev and backtracks < 6:  # the last step made it worse: halve it
                    for i in range(k_unk):
                        du[i] *= 0.5
                        u[i] -= du[i]
                    backtracks += 1
                    continue
                backtracks = 0
                g_prev = gnorm
                # the tangent, only for an update: I - H_SS (dF/dq + c1 dF/dq') from the
                # nonzero entries of each column of the force tangent (2 x 2 blocks, AMB
                # pairs; the same sums without their zeros)
                for i in range(k_unk):
                    for j in range(k_unk):
                        jac[i, j] = 0.0
                tang, kidx, kcnt = wk.tang, wk.kidx, wk.kcnt
                for j in range(m):
                    c = 0
                    for k in range(m):
                        tkj = jq[k, j] + c1 * jv[k, j]
                        if tkj != 0.0:
                            tang[c, j] = tkj
                            kidx[c, j] = k
                            c += 1
                    kcnt[j] = c
                for i in range(m):
                    for j in range(m):
                        s = 0.0
                        for c in range(int(kcnt[j])):
                            s += op.Hss[i, int(kidx[c, j])] * tang[c, j]
                        jac[i, j] = (1.0 if i == j else 0.0) - s
                    for b in range(nb):
                        if ridx[b] >= 0:
                            s = 0.0
                            for k in range(m):
                                s += op.Hss[i, k] * jr[k, b]
                            jac[i, int(ridx[b])] = -s
                for b in range(nb):
                    if ridx[b] < 0:
                        continue
                    r = int(ridx[b])
                    p = aux[b]
                    da_dt, da_dw = race_acceleration(p, info[b, AUX_T], u[r])[1:]
                    # backward Euler (L-stable): a light race makes the rolling mode stiff,
                    # and the trapezoidal rule would let the slip ring at the Nyquist rate
                    for k in range(2):
                        jac[r, 2 * b + k] = -h * da_dt * (wk.dtf[b, k] + c1 * wk.dtf[b, 2 + k])
                    jac[r, r] = 1.0 - h * (da_dw - da_dt * wk.dtf[b, 4] * p[RACE_R])
                for i in range(k_unk):
                    du[i] = -g[i]
                if not small_solve(jac, du, k_unk):
                    break
                for b in range(nb):  # a race-speed update may not jump across rolling
                    if ridx[b] < 0:
                        continue
                    r = int(ridx[b])
                    vt0 = info[b, AUX_VT]
                    vt1 = vt0 - aux[b, RACE_R] * du[r]
                    if vt0 * vt1 < 0.0 and abs(vt1) > aux[b, 7]:
                        du[r] = vt0 / aux[b, RACE_R]  # land on v_t = 0
                for i in range(k_unk):
                    u[i] += du[i]
            if not converged:
                return NEWTON_FAILED
            for i in range(m):
                st.f[i] = fs[i]
    if m > 0:
        for b in range(nb):
            if ridx[b] < 0:
                continue
            r = int(ridx[b])
            alpha = race_acceleration(aux[b], info[b, AUX_T], u[r])[0]
            w_new = st.race_w[b] + (u[r] - st.race_w[b]) / theta
            st.race_a[b] = st.race_a[b] + (alpha - st.race_a[b]) / theta
            st.race_w[b] = w_new
    # state at t + theta dt: q = q_lin + H f (the same order of sums as a row-by-row update)
    q_th = tmp
    H = op.HsT
    f = st.f
    if theta == 1.0:
        gh = gamma * h
        for i in range(n):
            qi = ql[i]
            for j in range(m):
                qi += f[j] * H[j, i]
            q_th[i] = qi
            a_th = c0 * (qi - qt[i])
            st.v[i] = vt[i] + gh * a_th
            st.q[i] = qi
            st.a[i] = a_th
        if nz > 0:
            for k in range(nz):
                st.z[k] = z0[k]
            _dense_add(op.Zq, q_th, 1.0, st.z)
    else:  # Wilson: back to t + dt by linear acceleration (eq. 38)
        for i in range(n):
            qi = ql[i]
            for j in range(m):
                qi += f[j] * H[j, i]
            q_th[i] = qi
        if nz > 0:
            for k in range(nz):
                wk.rhs_z[k] = z0[k]
            _dense_add(op.Zq, q_th, 1.0, wk.rhs_z)
            for k in range(nz):
                st.z[k] = st.z[k] + (wk.rhs_z[k] - st.z[k]) / theta
        for i in range(n):
            a_th = c0 * (q_th[i] - qt[i])
            a0 = st.a[i]
            a1 = a0 + (a_th - a0) / theta
            st.q[i] = st.q[i] + dt * st.v[i] + dt * dt / 6.0 * (2.0 * a0 + a1)
            st.v[i] = st.v[i] + 0.5 * dt * (a0 + a1)
            st.a[i] = a1
    if nz > 0:
        for k in range(nz):
            st.zd[k] = 0.0
        _dense_add(ctl.A, st.z, 1.0, st.zd)
        _dense_add(ctl.Eq, st.q, 1.0, st.zd)
        _dense_add(ctl.Ev, st.v, 1.0, st.zd)
    # forces at the new state (outputs, friction torque, energy, next predictor). Newmark:
    # the contact forces of the converged Newton iterate, within the Newton tolerance of
    # the state (q_s = u - g, |g| <= atol + rtol |u|; the same spin and race speeds), are
    # kept; Wilson re-evaluates them at t + dt
    if m > 0:
        u, vs, fs = wk.u, wk.vs, wk.fs
        if theta == 1.0:  # the state is the Newton solution: q_s = u - g (a self-check)
            unorm = 0.0
            for i in range(m):
                unorm = max(unorm, abs(u[i]))
            gap = GAP_FACTOR * (cfg.atol + cfg.rtol * unorm)
            for i in range(m):
                if not abs(st.q[s_dofs[i]] - u[i]) <= gap:
                    return NEWTON_FAILED
        for i in range(m):
            u[i] = st.q[s_dofs[i]]
            vs[i] = st.v[s_dofs[i]]
            fs[i] = 0.0
        if theta == 1.0:
            for b in range(nb):
                fs[2 * b] = wk.info[b, AUX_FX]
                fs[2 * b + 1] = wk.info[b, AUX_FY]
        else:
            aux_forces(
                aux, u, vs, w1, st.race_w, fs, wk.jq, wk.jv, wk.jr, wk.dtf, wk.info, wk.jac24
            )
        for i in range(m):
            st.f_aux[i] = fs[i]
        for ax in range(na):
            p = ambs.table[ax]
            f_a = amb_force(p, u[int(p[ACT])], st.z[int(p[Z2])], st.amb[ax], dt, wk.amb_info[ax])[0]
            fs[int(p[ACT])] += f_a
            st.amb[ax, 0] = wk.amb_info[ax, 0]
            st.amb[ax, 1] = wk.amb_info[ax, 1]
            st.f_amb[ax] = f_a
        if theta != 1.0:
            for i in range(m):
                st.f[i] = fs[i]
    st.t[0] = t1
    st.phi[0] = phi1
    st.omega[0] = w1
    st.omega_dot[0] = wd1
    st.torque[0] = friction_torque(aux, wk.info)
    return DONE


@kernel
def implicit_chunk(
    st: Any,
    bk: Any,
    wk: Any,
    op: Implicit,
    ctl: Control,
    ld: Loads,
    sp: SpeedParams,
    aux: np.ndarray,
    ambs: AMBAxes,
    s_dofs: np.ndarray,
    sch: Scheme,
    cfg: Settings,
    n_steps: int,
    out: Output,
    acc: Any,
    cnt: Any,
    en: EnergyOps,
    ds: drop_stats.DropStats,
) -> int:
    """Advance up to ``n_steps`` steps; return a status code (the state is that of the last
    accepted step: a failed trial step is rolled back, AMB events included).

    Adaptive steps (``cfg.err_tol`` > 0), when ``cfg.shrink`` (the step is above dt): a
    step in which a contact closes or opens is rolled back (DT_EVENT: impacts and lift-offs
    at dt), one whose local error estimate exceeds the tolerance too (DT_REDUCE); after
    ``cfg.calm_steps`` consecutive calm steps (below CALM x tolerance, no contact change)
    ending at an even k, DT_GROW (when ``cfg.grow``).
    """
    for i in range(n_steps):
        k = cfg.k0 + i + 1
        t1 = cfg.t_base + k * cfg.dt
        copy_into(st, bk)
        status = implicit_step(st, wk, op, ctl, ld, sp, aux, ambs, s_dofs, sch, cfg, t1, cnt)
        if status != DONE:
            copy_into(bk, st)
            return status
        calm = False
        if cfg.err_tol > 0.0:
            event = contact_changed(wk.info, ds.touching)
            err = local_error(st, bk, s_dofs, aux, sch.beta, cfg.dt)
            if cfg.shrink and (event or err > cfg.err_tol):
                copy_into(bk, st)
                cnt.calm[0] = 0
                return DT_EVENT if event else DT_REDUCE
            calm = err < CALM * cfg.err_tol and not event
            cnt.calm[0] = cnt.calm[0] + 1 if calm else 0
        energy_step(bk, st, en, ld, aux, wk, acc)
        speed_balance(
            sp, bk.omega[0], bk.torque[0], st.omega[0], st.torque[0], cfg.dt, True,
            acc.friction_impulse, acc.drag_impulse,
        )  # fmt: skip
        stopped = abs(st.omega[0]) < cfg.stop_speed
        row = cfg.stride > 0 and (k % cfg.stride == 0 or stopped)
        if record_step(
            st, acc, cnt, out, aux, s_dofs, wk.info, wk.amb_info, cfg.dt, cfg.div, row,
            cfg.stride > 0, ds,
        ):  # fmt: skip
            return DIVERGED
        if stopped:
            return STOPPED
        w_ref = cfg.omega_ref
        if abs(st.omega[0] - w_ref) > cfg.speed_tol * max(abs(w_ref), 1.0):
            return REFACTOR
        if calm and cfg.grow and cnt.calm[0] >= cfg.calm_steps and k % 2 == 0:
            cnt.calm[0] = 0
            return DT_GROW
    return DONE
