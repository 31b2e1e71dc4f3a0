"""Assemble the assessment part of a :class:`~rotordrop_cli.results.transient.TransientResult`.

From the full-rate statistics of a finished (or stopped) run: motion classes, severity,
thermal load and the verdict (:mod:`rotordrop_cli.analyses.transient.verdict`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rotordrop_cli.analyses.transient.drop_setup import Prepared
from rotordrop_cli.analyses.transient.verdict import classify, drop_verdict, final_window, severity
from rotordrop_cli.deck.assessment import Assessment
from rotordrop_cli.kernels import contact as ck
from rotordrop_cli.model.rotor import RotorModel


def assessment_fields(
    prep: Prepared,
    status: str,
    model: RotorModel,
    asmt: Assessment,
    aux: np.ndarray,
    race_speed_max: np.ndarray,
    energy_residual: float = 0.0,
) -> dict[str, Any]:
    """TransientResult fields of the assessment (motion, verdict, severity, thermal);
    ``energy_residual``: the run's relative energy-audit residual (kernels/energy.py)."""
    ds = prep.stats
    names = tuple(a.name for a in model.aux_bearings)
    w = final_window(ds)
    motion = tuple(classify(status, w, b, ds, asmt) for b in range(len(names)))
    sev = severity(ds, prep.static_load, w, motion)
    thermal = asmt.thermal is not None
    ambient = asmt.thermal.ambient if asmt.thermal is not None else 0.0
    t_max = ambient + ds.theta_max if thermal else np.full(len(names), np.nan)
    v = drop_verdict(
        status,
        names,
        motion,
        sev,
        w,
        prep.ratings,
        asmt,
        ds.peak,
        race_speed_max,
        aux[:, ck.RACE_J] > 0 if len(aux) else np.zeros(0, dtype=bool),
        t_max,
        energy_residual,
    )
    n_t = int(ds.sample_n[0]) if thermal else 0
    return {
        "whirl_direction": sev.whirl_direction,
        "whirl_ratio": sev.whirl_ratio,
        "whirl_onset": sev.whirl_onset,
        "final_radius": w.mean_radius,
        "contact_fraction": w.contact_fraction,
        "motion": v.motion,
        "verdict": v.verdict,
        "verdict_reasons": v.reasons,
        "static_load": sev.static_load,
        "peak_over_static": sev.peak_over_static,
        "episodes": sev.episodes,
        "episode_peak_mean": sev.episode_peak_mean,
        "episodes_over": sev.episodes_over,
        "impulse": sev.impulse,
        "contact_time": sev.contact_time,
        "settle_time": sev.settle_time,
        "dval": sev.dval,
        "vval": sev.vval,
        "window": ds.window.copy(),
        "window_episodes": w.episodes.astype(int),
        "window_whirl_turns": w.turns,
        "window_force_max": w.force_max,
        "window_orbit_rms": w.orbit_rms,
        "temperature_time": ds.sample_t[:n_t].copy(),
        "temperature": ambient + ds.sample_theta[:n_t],
        "temperature_max": t_max,
        "heat_stored": (prep.capacity * ds.theta).sum(axis=1) if thermal else np.zeros(len(names)),
        "heat_lost": ds.heat_lost.copy(),
        "clearance_closure": ds.closure.copy(),
        "dt_warnings": prep.warnings,
        "verdict_checked": v.checked,
    }
