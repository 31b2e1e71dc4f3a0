"""Full-rate drop statistics of every auxiliary bearing (numba, one call per accepted step).

Everything the verdict uses is accumulated here at every time step, never from the
decimated output (README "Reading the verdict"):

* contact episodes: an episode starts when the normal force rises from zero after at
  least one step of separation *and* a lift-off of the journal below r0 - hysteresis
  since the previous episode (chatter at the bottom is one episode); peak force per
  episode, episodes whose peak exceeds 2x, 5x and 10x the bearing's static load;
* impulse (integral of N dt), time in contact, friction work (integral of T v_slip dt);
* the whirl angle of the journal centre about the bearing centre, unwrapped each step
  (tracked while r >= ``angle_radius``), the spin angle, and the onset of the final
  whirl in each direction (first full turn past the angle's running extreme);
* the final-window statistics (window known from the start);
* Dval/Vval-like severity integrals after the first contact (README);
* the lumped thermal network per bearing (:mod:`rotordrop_cli.kernels.thermal`) fed
  by the friction power, with optional thermal closure of the clearance.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from rotordrop_cli.kernels.contact import KIND, NLAY, OX, OY, PIECEWISE, R0, RACE_R, RS0
from rotordrop_cli.kernels.jit import kernel
from rotordrop_cli.kernels.thermal import advance

TWO_PI = 2.0 * math.pi
OVER_LEVELS = (2.0, 5.0, 10.0)  # episode peaks counted above these multiples of static
FORWARD, BACKWARD = 0, 1  # columns of the per-direction whirl trackers


class DropStats(NamedTuple):
    """Settings and accumulators, arrays over the auxiliary bearings (nb,) unless noted."""

    # settings (filled once, by analyses/transient/drop_setup.py)
    static_load: np.ndarray  # N, rotor resting on the aux bearings (AMBs off)
    clearance: np.ndarray  # m, cold radial clearance
    hysteresis: np.ndarray  # m, lift-off that re-arms a new episode
    angle_radius: np.ndarray  # m, whirl angle tracked while r >= this
    band_lo: np.ndarray  # N, resting force band
    band_hi: np.ndarray  # N
    over_force: np.ndarray  # (nb, 3) N, 2x / 5x / 10x static (inf when no static load)
    window: np.ndarray  # (2,) start and end of the final window, s
    t_drop: np.ndarray  # (1,) s
    omega_floor: np.ndarray  # rad/s, sqrt(g / c): velocity scale c max(|Omega|, this) of Vval
    # episodes and severity
    touching: np.ndarray
    armed: np.ndarray
    episodes: np.ndarray
    episode_peak: np.ndarray  # of the current episode
    episode_peak_sum: np.ndarray  # of the closed episodes
    over_count: np.ndarray  # (nb, 3)
    peak: np.ndarray
    t_peak: np.ndarray
    first_contact: np.ndarray  # -1: never
    r_max: np.ndarray
    impulse: np.ndarray  # N s
    contact_time: np.ndarray  # s
    friction_work: np.ndarray  # J
    race_prev: np.ndarray  # rad/s, race speed at the previous step
    t_unsettled: np.ndarray  # last time of an episode start, a lift-off or a force above band
    d_integral: np.ndarray  # integral of r / c dt after the first contact
    v_integral: np.ndarray  # integral of |v| / (c max(|Omega|, omega_floor)) dt after it
    t_after: np.ndarray  # time since the first contact
    # whirl
    whirl_angle: np.ndarray  # rad, unwrapped, about the bearing centre
    angle_prev: np.ndarray  # rad, last tracked atan2 (NaN: none yet)
    angle_tracked: np.ndarray  # 1 while r >= angle_radius
    extreme: np.ndarray  # (nb, 2) running min (forward) / max (backward) of whirl_angle
    onset: np.ndarray  # (nb, 2) s, first full turn past the extreme (-1: none)
    angle_at_onset: np.ndarray  # (nb, 2)
    spin_at_onset: np.ndarray  # (nb, 2) spin angle then
    spin_prev: np.ndarray  # (1,) spin angle at the previous step
    # final window
    win_started: np.ndarray  # (1,)
    win_time: np.ndarray  # (1,) s elapsed in the window
    win_spin0: np.ndarray  # (1,) spin angle at the window start
    win_angle0: np.ndarray  # whirl angle at the window start
    win_episodes: np.ndarray
    win_contact_time: np.ndarray
    win_impulse: np.ndarray  # integral of N dt over the window
    win_force_max: np.ndarray
    win_normal_min: np.ndarray
    win_normal_max: np.ndarray
    win_r_min: np.ndarray
    win_r_max: np.ndarray
    win_moments: np.ndarray  # (nb, 5) integrals of r, x, y, x^2, y^2 dt
    # thermal network (kernels/thermal.py), temperatures as rises over ambient
    thermal_on: np.ndarray  # (1,)
    dt0: np.ndarray  # (1,) the run's dt: level k of the operators is for dt0 / 2^k
    theta: np.ndarray  # (nb, 5) K
    scratch: np.ndarray  # (5,)
    op_phi: np.ndarray  # (levels, nb, 5, 5)
    op_gam: np.ndarray  # (levels, nb, 5)
    op_psi: np.ndarray  # (levels, nb, 5, 5)
    op_lam: np.ndarray  # (levels, nb, 5)
    to_ambient: np.ndarray  # (nb, 5) W/K
    heat_lost: np.ndarray  # J
    theta_max: np.ndarray  # K, max over nodes and time
    growth: np.ndarray  # (nb, 5) m/K clearance closure per kelvin of each node (0: off)
    closure: np.ndarray  # m, closure applied to the contact table now
    sample_every: np.ndarray  # (1,) s between temperature samples
    sample_n: np.ndarray  # (1,) samples stored
    sample_t: np.ndarray  # (n_samples,) s
    sample_theta: np.ndarray  # (n_samples, nb, 5) K


@kernel
def _wrap(d: float) -> float:
    if d > math.pi:
        return d - TWO_PI
    if d < -math.pi:
        return d + TWO_PI
    return d


@kernel
def update(
    ds: DropStats,
    t: float,
    spin_angle: float,
    omega: float,
    q: np.ndarray,
    v: np.ndarray,
    s_dofs: np.ndarray,
    aux: np.ndarray,
    force_x: np.ndarray,
    force_y: np.ndarray,
    normal: np.ndarray,
    friction: np.ndarray,
    slip: np.ndarray,
    race_speed: np.ndarray,
    dt: float,
) -> None:
    """Accumulate one accepted step of length ``dt`` ending at ``t`` (state at t).

    ``force_x .. race_speed`` are the per-bearing contact outputs at t; ``aux`` is the
    contact table (its clearance is closed in place when thermal growth is on).
    """
    nb = aux.shape[0]
    in_win = t > ds.window[0]
    if in_win:
        if ds.win_started[0] == 0.0:
            ds.win_started[0] = 1.0
            ds.win_spin0[0] = ds.spin_prev[0]
            for b in range(nb):
                ds.win_angle0[b] = ds.whirl_angle[b]
        ds.win_time[0] += dt
    level = 0
    if ds.thermal_on[0] > 0.0:
        level = int(round(math.log2(ds.dt0[0] / dt)))
        level = min(max(level, 0), ds.op_phi.shape[0] - 1)
    for b in range(nb):
        c = ds.clearance[b]
        x = q[s_dofs[2 * b]] - aux[b, OX]
        y = q[s_dofs[2 * b + 1]] - aux[b, OY]
        r = math.hypot(x, y)
        vx = v[s_dofs[2 * b]]
        vy = v[s_dofs[2 * b + 1]]
        nf = normal[b]
        fmag = math.hypot(force_x[b], force_y[b])
        touching = nf > 0.0
        # ---- episodes
        if r < aux[b, R0] - ds.hysteresis[b]:
            ds.armed[b] = 1.0
            ds.t_unsettled[b] = t
        if touching and ds.touching[b] == 0.0 and ds.armed[b] > 0.0:
            if ds.episodes[b] > 0.0:
                ds.episode_peak_sum[b] += ds.episode_peak[b]
            ds.episodes[b] += 1.0
            ds.episode_peak[b] = 0.0
            ds.armed[b] = 0.0
            ds.t_unsettled[b] = t
            if ds.first_contact[b] < 0.0:
                ds.first_contact[b] = t
            if in_win:
                ds.win_episodes[b] += 1.0
        if touching:
            old = ds.episode_peak[b]
            if fmag > old:
                for k in range(ds.over_force.shape[1]):
                    lvl = ds.over_force[b, k]
                    if old < lvl <= fmag:
                        ds.over_count[b, k] += 1.0
                ds.episode_peak[b] = fmag
            if nf > ds.band_hi[b]:
                ds.t_unsettled[b] = t
            ds.impulse[b] += nf * dt
            ds.contact_time[b] += dt
        ds.touching[b] = 1.0 if touching else 0.0
        if fmag > ds.peak[b]:
            ds.peak[b] = fmag
            ds.t_peak[b] = t
        if r > ds.r_max[b]:
            ds.r_max[b] = r
        # ---- friction power (race speed by backward Euler: mean slip over the step)
        power = friction[b] * (slip[b] + 0.5 * aux[b, RACE_R] * (race_speed[b] - ds.race_prev[b]))
        ds.race_prev[b] = race_speed[b]
        ds.friction_work[b] += power * dt
        # ---- whirl angle about the bearing centre, unwrapped every step
        if r >= ds.angle_radius[b]:
            a = math.atan2(y, x)
            if not math.isnan(ds.angle_prev[b]):
                d = _wrap(a - ds.angle_prev[b])
                # re-entering the tracked annulus across the centre: no turn to count
                if ds.angle_tracked[b] > 0.0 or abs(d) <= 0.5 * math.pi:
                    ds.whirl_angle[b] += d
            ds.angle_prev[b] = a
            ds.angle_tracked[b] = 1.0
        else:
            ds.angle_tracked[b] = 0.0
        th = ds.whirl_angle[b]
        if th < ds.extreme[b, FORWARD]:
            ds.extreme[b, FORWARD] = th
            ds.onset[b, FORWARD] = -1.0
        elif ds.onset[b, FORWARD] < 0.0 and th - ds.extreme[b, FORWARD] >= TWO_PI:
            ds.onset[b, FORWARD] = t
            ds.angle_at_onset[b, FORWARD] = th
            ds.spin_at_onset[b, FORWARD] = spin_angle
        if th > ds.extreme[b, BACKWARD]:
            ds.extreme[b, BACKWARD] = th
            ds.onset[b, BACKWARD] = -1.0
        elif ds.onset[b, BACKWARD] < 0.0 and ds.extreme[b, BACKWARD] - th >= TWO_PI:
            ds.onset[b, BACKWARD] = t
            ds.angle_at_onset[b, BACKWARD] = th
            ds.spin_at_onset[b, BACKWARD] = spin_angle
        # ---- delevitation-severity integrals after the first contact
        if ds.first_contact[b] >= 0.0:
            ds.d_integral[b] += r / c * dt
            ds.v_integral[b] += math.hypot(vx, vy) / (c * max(abs(omega), ds.omega_floor[b])) * dt
            ds.t_after[b] += dt
        # ---- final window
        if in_win:
            if fmag > ds.win_force_max[b]:
                ds.win_force_max[b] = fmag
            if touching:
                ds.win_contact_time[b] += dt
                ds.win_impulse[b] += nf * dt
            ds.win_normal_min[b] = min(ds.win_normal_min[b], nf)
            ds.win_normal_max[b] = max(ds.win_normal_max[b], nf)
            ds.win_r_min[b] = min(ds.win_r_min[b], r)
            ds.win_r_max[b] = max(ds.win_r_max[b], r)
            m = ds.win_moments
            m[b, 0] += r * dt
            m[b, 1] += x * dt
            m[b, 2] += y * dt
            m[b, 3] += x * x * dt
            m[b, 4] += y * y * dt
        # ---- thermal network
        if ds.thermal_on[0] > 0.0:
            ds.heat_lost[b] += advance(
                ds.theta[b],
                ds.scratch,
                ds.op_phi[level, b],
                ds.op_gam[level, b],
                ds.op_psi[level, b],
                ds.op_lam[level, b],
                ds.to_ambient[b],
                power,
            )
            closure = 0.0
            for i in range(ds.theta.shape[1]):
                ds.theta_max[b] = max(ds.theta_max[b], ds.theta[b, i])
                closure += ds.growth[b, i] * ds.theta[b, i]
            shift = closure - ds.closure[b]
            if shift != 0.0:  # thermal growth closes the clearance: the contact curve moves in
                aux[b, R0] -= shift
                if int(aux[b, KIND]) == PIECEWISE:
                    for j in range(int(aux[b, NLAY])):
                        aux[b, RS0 + j] -= shift
                ds.closure[b] = closure
    ds.spin_prev[0] = spin_angle
    if ds.thermal_on[0] > 0.0:
        k = int(ds.sample_n[0])
        if k < ds.sample_t.shape[0] and t >= k * ds.sample_every[0] - 1e-9 * dt:
            ds.sample_t[k] = t
            for b in range(ds.theta.shape[0]):  # explicit loops: no allocation (no NRT)
                for i in range(ds.theta.shape[1]):
                    ds.sample_theta[k, b, i] = ds.theta[b, i]
            ds.sample_n[0] = k + 1
