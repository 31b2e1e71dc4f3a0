"""The drop verdict: motion class per bearing over the final window, severity, pass/fail.

All inputs are the full-rate statistics of :mod:`rotordrop_cli.kernels.drop_stats`
(never the decimated output). Motion classes, first rule that applies (README
"Reading the verdict"; c clearance, W static load, window = final window):

1. ``diverged``: the run stopped on the divergence limit (the reason says "in backward
   whirl" when a backward whirl was under way);
2. ``no contact``: no contact in the window;
3. ``backward whirl``: the journal turned at least once about the bearing centre
   against the spin over the window;
4. forward: at least one forward turn; ``full-clearance forward whirl`` when the mean
   radius is >= 0.75 c, else ``rub with forward whirl``;
5. ``rattling/bouncing``: a new contact episode started in the window, or the normal
   force rose above hi W, or its mean over the window is outside [lo W, hi W]
   (``assessment.force_band``: the load is not the static one);
6. in contact with no new episode and the force within the band: ``rolling/settled``
   when the rms orbit of the journal about its mean position is below
   ``settle_radius`` x c, else ``resting`` (riding the bearing with a larger orbit).

The verdict is ``fail`` with every reason, ``pass`` only when every criterion was
checked, else ``inconclusive`` naming what was missing (never pass by default).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rotordrop_cli.deck.assessment import Assessment, Rating
from rotordrop_cli.kernels.drop_stats import BACKWARD, FORWARD, DropStats

FULL_CLEARANCE = 0.75  # mean radius / c of a full-clearance whirl
SETTLED = ("no contact", "resting", "rolling/settled")
#: energy created by the integration, relative to the energy moved, beyond which the run's
#: motion is not trusted (average-acceleration Newmark closes the audit to < 1e-5 through
#: impacts; a speed_tolerance too coarse for the run shows here first, README "Spin-down")
ENERGY_LIMIT = 1e-3
RPM = 30.0 / math.pi


@dataclass(frozen=True)
class Window:
    """Final-window figures per bearing."""

    duration: float
    episodes: np.ndarray
    contact_fraction: np.ndarray
    turns: np.ndarray  # whirl turns about the bearing centre (+ forward)
    mean_radius: np.ndarray
    orbit_rms: np.ndarray  # rms distance from the mean position
    force_max: np.ndarray
    normal_min: np.ndarray
    normal_max: np.ndarray
    normal_mean: np.ndarray  # mean normal force over the window
    whirl_ratio: np.ndarray  # whirl angle / spin angle travelled in the window


def final_window(ds: DropStats) -> Window:
    """Window figures from the accumulated integrals."""
    T = float(ds.win_time[0])
    nb = len(ds.clearance)
    if T <= 0:
        z = np.zeros(nb)
        return Window(0.0, z, z, z, z, z, z, z, z, z, z)
    m = ds.win_moments / T
    var = np.clip(m[:, 3] - m[:, 1] ** 2, 0, None) + np.clip(m[:, 4] - m[:, 2] ** 2, 0, None)
    dth = ds.whirl_angle - ds.win_angle0
    dphi = float(ds.spin_prev[0] - ds.win_spin0[0])
    return Window(
        duration=T,
        episodes=ds.win_episodes.copy(),
        contact_fraction=ds.win_contact_time / T,
        turns=dth / (2 * np.pi),
        mean_radius=m[:, 0].copy(),
        orbit_rms=np.sqrt(var),
        force_max=ds.win_force_max.copy(),
        normal_min=np.where(np.isfinite(ds.win_normal_min), ds.win_normal_min, 0.0),
        normal_max=ds.win_normal_max.copy(),
        normal_mean=ds.win_impulse / T,
        whirl_ratio=dth / dphi if dphi != 0 else np.zeros(nb),
    )


def classify(status: str, w: Window, b: int, ds: DropStats, asmt: Assessment) -> str:
    """Motion class of bearing ``b`` (rules in the module docstring)."""
    c = float(ds.clearance[b])
    if status == "diverged":
        return "diverged"
    if w.duration <= 0 or w.contact_fraction[b] <= 0.0:
        return "no contact"
    if w.turns[b] <= -1.0:
        return "backward whirl"
    if w.turns[b] >= 1.0:
        if w.mean_radius[b] >= FULL_CLEARANCE * c:
            return "full-clearance forward whirl"
        return "rub with forward whirl"
    if w.episodes[b] >= 1 or w.normal_max[b] > ds.band_hi[b]:
        return "rattling/bouncing"
    if not ds.band_lo[b] <= w.normal_mean[b] <= ds.band_hi[b]:
        return "rattling/bouncing"
    if w.orbit_rms[b] <= asmt.settle_radius * c:
        return "rolling/settled"
    return "resting"


@dataclass(frozen=True)
class Severity:
    """Severity indicators per bearing (README "Reading the verdict")."""

    static_load: np.ndarray  # N (NaN: no static load)
    peak_over_static: np.ndarray
    episodes: np.ndarray
    episode_peak_mean: np.ndarray  # N
    episodes_over: np.ndarray  # (nb, 3) episodes peaking above 2x, 5x, 10x static
    impulse: np.ndarray  # N s
    contact_time: np.ndarray  # s
    friction_work: np.ndarray  # J
    settle_time: np.ndarray  # s after the drop (NaN: not settled / never touched)
    dval: np.ndarray  # mean r / c after the first contact
    vval: np.ndarray  # mean |v| / (c Omega) after the first contact
    whirl_direction: np.ndarray
    whirl_ratio: np.ndarray
    whirl_onset: np.ndarray  # s (NaN: none)


def severity(
    ds: DropStats, static_load: np.ndarray, w: Window, motion: tuple[str, ...]
) -> Severity:
    """Severity figures from the statistics and the motion classes."""
    nb = len(ds.clearance)
    ok = np.isfinite(static_load) & (static_load > 0)
    ratio = np.where(ok, ds.peak / np.where(ok, static_load, 1.0), np.nan)
    n = ds.episodes
    mean_peak = np.where(n > 0, (ds.episode_peak_sum + ds.episode_peak) / np.maximum(n, 1), 0.0)
    settle = np.full(nb, np.nan)
    direction = np.zeros(nb, dtype=int)
    ratio_w = np.zeros(nb)
    onset = np.full(nb, np.nan)
    for b in range(nb):
        if motion[b] in ("resting", "rolling/settled") and ds.first_contact[b] >= 0:
            settle[b] = max(float(ds.t_unsettled[b] - ds.t_drop[0]), 0.0)
        fwd, bwd = ds.onset[b, FORWARD] >= 0, ds.onset[b, BACKWARD] >= 0
        if w.turns[b] >= 1.0 or w.turns[b] <= -1.0:
            direction[b] = 1 if w.turns[b] > 0 else -1
        elif w.duration <= 0 and fwd != bwd:  # stopped before the window: the whirl under way
            direction[b] = 1 if fwd else -1
        if direction[b]:
            k = FORWARD if direction[b] > 0 else BACKWARD
            ratio_w[b] = w.whirl_ratio[b]
            if ds.onset[b, k] >= 0:
                onset[b] = ds.onset[b, k]
                dphi = float(ds.spin_prev[0] - ds.spin_at_onset[b, k])
                if dphi != 0:  # whirl ratio: whirl angle / spin angle since the onset
                    ratio_w[b] = (ds.whirl_angle[b] - ds.angle_at_onset[b, k]) / dphi
    t_after = np.where(ds.t_after > 0, ds.t_after, np.nan)
    return Severity(
        static_load=np.where(ok, static_load, np.nan),
        peak_over_static=ratio,
        episodes=n.astype(int),
        episode_peak_mean=mean_peak,
        episodes_over=ds.over_count.astype(int),
        impulse=ds.impulse.copy(),
        contact_time=ds.contact_time.copy(),
        friction_work=ds.friction_work.copy(),
        settle_time=settle,
        dval=ds.d_integral / t_after,
        vval=ds.v_integral / t_after,
        whirl_direction=direction,
        whirl_ratio=ratio_w,
        whirl_onset=onset,
    )


@dataclass(frozen=True)
class Verdict:
    motion: tuple[str, ...]
    verdict: str
    reasons: tuple[str, ...]
    checked: tuple[str, ...]  # criteria checked (for the record)


def _force_check(
    name: str, peak: float, static: float, r: Rating | None, asmt: Assessment
) -> tuple[str | None, str | None, str | None]:
    """(fail, missing, note) of the peak-force criterion of one bearing."""
    note = None
    if r is not None and r.dynamic_load is not None and peak > r.dynamic_load:
        note = (
            f"{name}: peak force {peak:.0f} N above the dynamic load rating C = "
            f"{r.dynamic_load:.0f} N (shortens bearing life)"
        )
    if r is not None and r.static_load is not None:
        if peak > r.static_load:
            return (
                f"{name}: peak force {peak:.0f} N above the static load rating C0 = "
                f"{r.static_load:.0f} N",
                None,
                note,
            )
        return None, None, note
    lim = asmt.peak_static_limit
    if lim is not None and np.isfinite(static) and static > 0:
        if peak > lim * static:
            return (
                f"{name}: peak force {peak:.0f} N = {peak / static:.1f} x the static load "
                f"{static:.0f} N, above the limit {lim:g} x (assessment.peak_static_limit)",
                None,
                note,
            )
        return None, None, note
    why = "no static load on this bearing" if lim is not None else "no assessment.peak_static_limit"
    return (
        None,
        f"{name}: peak force not checked (no static load rating C0 and {why})",
        note,
    )


def drop_verdict(
    status: str,
    names: tuple[str, ...],
    motion: tuple[str, ...],
    sev: Severity,
    w: Window,
    ratings: list[Rating | None],
    asmt: Assessment,
    peak: np.ndarray,
    race_speed_max: np.ndarray,
    free_race: np.ndarray,
    temperature_max: np.ndarray,
    energy_residual: float = 0.0,
) -> Verdict:
    """Pass / fail / inconclusive with every reason (module docstring). An energy-audit
    residual above :data:`ENERGY_LIMIT` (energy created by the numerics) never passes: it
    is a missing check of an "ok" run and a note on a failed one."""
    fails: list[str] = []
    missing: list[str] = [] if names else ["no auxiliary bearing to assess"]
    notes: list[str] = []
    checked: set[str] = set()
    finished = status in ("ok", "diverged")
    allowed = ", ".join(asmt.allowed_motion)
    for b, name in enumerate(names):
        r = ratings[b]
        fail, miss, note = _force_check(name, float(peak[b]), float(sev.static_load[b]), r, asmt)
        fails += [fail] if fail else []
        missing += [miss] if miss else []
        notes += [note] if note else []
        if not miss:
            checked.add("peak force")
        if r is not None and r.limiting_speed is not None:
            checked.add("race speed")
            if race_speed_max[b] > r.limiting_speed:
                fails.append(
                    f"{name}: race speed {race_speed_max[b] * RPM:.0f} rpm above the limiting "
                    f"speed {r.limiting_speed * RPM:.0f} rpm"
                )
        elif free_race[b]:
            missing.append(f"{name}: race speed not checked (no limiting_speed rating)")
        if asmt.max_temperature is not None:
            checked.add("temperature")
            if temperature_max[b] > asmt.max_temperature:
                fails.append(
                    f"{name}: temperature {temperature_max[b]:.1f} degC above the limit "
                    f"{asmt.max_temperature:g} degC (assessment.max_temperature)"
                )
        if not finished:
            continue
        if w.duration <= 0 and status == "ok":  # stopped before the final window: no pass
            missing.append(
                f"{name}: motion at the end not checked (the run reached its stop speed "
                "before one full final window, assessment.window, had passed)"
            )
            continue
        checked.add("motion at the end")
        mot = motion[b]
        if mot not in asmt.allowed_motion:
            if mot == "diverged":
                how = " in backward whirl" if sev.whirl_direction[b] < 0 else ""
                fails.append(f"{name}: diverged{how}")
            elif mot not in SETTLED:
                extra = ""
                if mot == "rattling/bouncing":
                    extra = (
                        f": {int(w.episodes[b])} new contact episodes, peak "
                        f"{w.force_max[b]:.0f} N in the final {w.duration:.3g} s"
                    )
                fails.append(f"{name}: not settled, {mot} at the end of the run{extra}")
            else:
                fails.append(f"{name}: {mot} at the end of the run (allowed: {allowed})")
        if asmt.max_settle_time is not None:
            checked.add("settle time")
            st = sev.settle_time[b]
            if mot == "no contact":
                pass
            elif not np.isfinite(st):
                if mot in asmt.allowed_motion:  # otherwise already a reason above
                    fails.append(f"{name}: not settled by the end of the run ({mot})")
            elif st > asmt.max_settle_time:
                fails.append(
                    f"{name}: settled {st:.3g} s after the drop, later than "
                    f"assessment.max_settle_time = {asmt.max_settle_time:g} s"
                )
    if not finished:  # only what the run did reach counts, plus why the rest is missing
        missing = [f"the run did not finish ({status})"]
    if energy_residual > ENERGY_LIMIT:
        why = (
            f"energy audit: the integration created {energy_residual:.2g} of the energy "
            f"moved (above {ENERGY_LIMIT:g}): the motion may be numerical (reduce "
            "analyses.transient.speed_tolerance or dt)"
        )
        (missing if status == "ok" else notes).append(why)
    if fails:
        return Verdict(motion, "fail", tuple(fails + missing + notes), tuple(sorted(checked)))
    if missing:
        return Verdict(motion, "inconclusive", tuple(missing + notes), tuple(sorted(checked)))
    what = ", ".join(sorted(checked))
    return Verdict(
        motion,
        "pass",
        (f"every criterion checked and met ({what})", *notes),
        tuple(sorted(checked)),
    )
