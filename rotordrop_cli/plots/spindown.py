"""Spin-down plots (a coast-down to ``stop_speed``): speeds with the critical speeds,
contact force envelope and whirl class vs speed, backup-bearing temperatures.

The critical speeds marked are the undamped synchronous critical speeds of the rotor on
its auxiliary bearings, read off the deck's critical speed map
(:class:`~rotordrop_cli.results.types.CriticalSpeedMapResult`, log-interpolated at the
retainer stiffness, the first contact layer's k): the rotor resting on the backup
bearings, AMBs off. The envelope is the full-rate block statistics of the run
(``TransientResult.envelope_*``, analyses/transient/end_window.py), never the thinned rows.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.transforms import blended_transform_factory

from rotordrop_cli.model.rotor import RotorModel
from rotordrop_cli.plots._common import AUX, RAD_S_TO_RPM, grid, new_axes, save, set_title
from rotordrop_cli.plots._drop import aux_of, envelope_indices, join, run_note, sec
from rotordrop_cli.results.history import TransientHistory
from rotordrop_cli.results.transient import TransientResult

#: whirl classes of a block of the envelope, with their colours
CLASSES = (
    ("no contact", "0.6"),
    ("in contact, no whirl", "C2"),
    ("forward whirl", "C1"),
    ("backward whirl", "C3"),
)


def retainer_stiffness(model: RotorModel, index: int) -> float:
    """First-layer contact stiffness of auxiliary bearing ``index`` [N/m] (NaN for a power
    law: no single stiffness)."""
    con = aux_of(model, index).contact
    return float(con.layers[0].k) if hasattr(con, "layers") else float("nan")


def critical_speeds_on_contact(cmap: Any, k: float) -> np.ndarray:
    """Critical speeds [rad/s] of every mode of the map at support stiffness ``k`` (log
    interpolation; modes whose curve does not cover k are left out)."""
    if not np.isfinite(k) or k <= 0:
        return np.zeros(0)
    ks = np.log(np.asarray(cmap.stiffness, dtype=float))
    w = np.asarray(cmap.critical_speeds, dtype=float)
    out = []
    for m in range(w.shape[1]):
        ok = np.isfinite(w[:, m])
        if ok.sum() >= 2 and ks[ok][0] <= np.log(k) <= ks[ok][-1]:
            out.append(float(np.exp(np.interp(np.log(k), ks[ok], np.log(w[ok, m])))))
    return np.array(out)


def _mark_criticals(ax: Axes, criticals: np.ndarray, top: float, vertical: bool) -> None:
    trans = (
        blended_transform_factory(ax.transData, ax.transAxes)
        if vertical
        else blended_transform_factory(ax.transAxes, ax.transData)
    )
    for i, w in enumerate(criticals):
        rpm = w * RAD_S_TO_RPM
        if rpm > top:
            continue
        label = "critical speeds on the retainer (critical speed map)" if i == 0 else None
        if vertical:
            ax.axvline(rpm, color="0.3", ls=":", lw=1.0, label=label)
            ax.text(rpm, 0.98, f" {rpm:.0f}", transform=trans, fontsize=7, va="top", rotation=90)
        else:
            ax.axhline(rpm, color="0.3", ls=":", lw=1.0, label=label)
            ax.text(0.005, rpm, f"{rpm:.0f} rpm", transform=trans, fontsize=7, va="bottom")


def plot_spindown_speed(
    model: RotorModel,
    hist: TransientHistory,
    criticals: np.ndarray | None = None,
    ax: Axes | None = None,
) -> Figure:
    """Shaft speed and inner-race speeds [rpm] vs time over the whole run, with the
    critical speeds [rad/s] marked and the times the shaft passes them."""
    fig, ax = new_axes(ax, (11.0, 5.0))
    t = hist.time
    rpm = np.asarray(hist.speed, dtype=float) * RAD_S_TO_RPM
    idx = envelope_indices(rpm)
    ax.plot(t[idx], rpm[idx], "-", color="C0", lw=1.6, label="shaft \u03a9")
    for k, a in enumerate(model.aux_bearings):
        if a.race is None:
            continue
        race = hist.race_speed[:, k] * RAD_S_TO_RPM
        i = envelope_indices(race)
        ax.plot(t[i], race[i], "-", lw=1.1, color=AUX if k == 0 else "C4", label=f"race, {a.name}")
    top = 1.1 * max(float(rpm.max()) if len(rpm) else 1.0, 1.0)
    passes = []
    if criticals is not None and len(criticals):
        _mark_criticals(ax, np.asarray(criticals), top, vertical=False)
        for w in criticals:
            below = np.flatnonzero(rpm <= w * RAD_S_TO_RPM)
            if len(below) and below[0] > 0:
                passes.append(f"{w * RAD_S_TO_RPM:.0f} rpm at {sec(float(t[below[0]]))}")
    ax.set_ylim(0.0, top)
    if len(t):
        ax.set_xlim(0.0, 1.01 * float(t[-1]))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("speed [rpm]")
    grid(ax)
    detail = ""
    if len(t):
        detail = f"{rpm[0]:.0f} rpm to {rpm[-1]:.0f} rpm in {sec(float(t[-1]))}"
    detail = join(detail, "passes " + ", ".join(passes) if passes else "", run_note(hist))
    set_title(ax, model.title, "spin-down: shaft and inner-race speed", detail)
    ax.legend(loc="upper right", fontsize=8, framealpha=0.9)
    return fig


def whirl_classes(result: TransientResult, index: int) -> np.ndarray:
    """Class index (into :data:`CLASSES`) of each envelope block of bearing ``index``: no
    contact; backward / forward whirl with at least one whole turn in the block; else in
    contact without whirl."""
    contact = np.asarray(result.envelope_contact)[:, index]
    turns = np.asarray(result.envelope_whirl_turns)[:, index]
    cls = np.ones(len(contact), dtype=int)
    cls[turns >= 1.0] = 2
    cls[turns <= -1.0] = 3
    cls[contact <= 0.0] = 0
    return cls


def plot_spindown_envelope(
    model: RotorModel,
    result: TransientResult,
    index: int,
    criticals: np.ndarray | None = None,
    static_load: float | None = None,
) -> Figure:
    """Peak and mean contact force per block and the whirl ratio (coloured by class) vs
    speed at auxiliary bearing ``index``; speed axis from high (start) to low (end)."""
    a = aux_of(model, index)
    fig, (top, bot) = _two_panels()
    w = np.asarray(result.envelope_speed, dtype=float) * RAD_S_TO_RPM
    fmax = np.asarray(result.envelope_force_max)[:, index]
    nmean = np.asarray(result.envelope_normal_mean)[:, index]
    ratio = np.asarray(result.envelope_whirl_ratio)[:, index]
    top.semilogy(w, np.maximum(fmax, 1e-3), "-", color=AUX, lw=1.2, label="peak |F| per block")
    top.semilogy(w, np.maximum(nmean, 1e-3), "-", color="C0", lw=1.0, label="mean normal force")
    if static_load is not None and np.isfinite(static_load):
        top.axhline(static_load, color="k", ls="--", lw=0.8, label=f"static {static_load:.0f} N")
    cls = whirl_classes(result, index)
    for c, (name, color) in enumerate(CLASSES):
        m = cls == c
        if m.any():
            bot.plot(w[m], ratio[m], ".", ms=3, color=color, label=f"{name} ({m.sum()} blocks)")
    hi = 1.02 * max(float(w.max()) if len(w) else 1.0, 1.0)
    for ax in (top, bot):
        if criticals is not None and len(criticals):
            _mark_criticals(ax, np.asarray(criticals), hi, vertical=True)
        ax.set_xlim(hi, 0.0)
        grid(ax)
    top.set_ylabel("contact force [N]")
    bot.set_ylabel("whirl / spin per block")
    bot.set_xlabel("shaft speed [rpm] (the run goes left to right)")
    top.legend(loc="upper right", fontsize=8, framealpha=0.9)
    bot.legend(loc="lower right", fontsize=8, framealpha=0.9)
    dur = np.diff(np.concatenate([[0.0], np.asarray(result.envelope_time)]))
    detail = join(
        f"{len(w)} blocks of ~{sec(float(np.median(dur))) if len(dur) else '-'} at full rate",
        f"peak {float(fmax.max()) if len(fmax) else 0.0:.4g} N",
        f"verdict {result.verdict}",
        run_note(result),
    )
    set_title(top, model.title, f"spin-down envelope at {a.name} (station {a.station})", detail)
    return fig


def _two_panels() -> tuple[Figure, tuple[Axes, Axes]]:
    from matplotlib import pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(11.0, 7.5), sharex=True, layout="constrained")
    return fig, (axes[0], axes[1])


def plot_spindown_temperature(
    model: RotorModel,
    result: TransientResult,
    hist: TransientHistory | None = None,
    limit: float | None = None,
    ax: Axes | None = None,
) -> Figure:
    """Hottest node of each backup bearing's thermal network vs time [degC] over the whole
    spin-down, with the limit and (right axis) the shaft speed."""
    fig, ax = new_axes(ax, (11.0, 5.0))
    t = np.asarray(result.temperature_time, dtype=float)
    temp = np.asarray(result.temperature, dtype=float)
    for b, name in enumerate(result.aux_names):
        if temp.size:
            color = f"C{b}"
            ax.plot(
                t, temp[:, b].max(axis=1), "-", lw=1.5, color=color, label=f"{name}: hottest node"
            )
            ax.plot(t, temp[:, b, 1], ":", lw=1.2, color=color, label=f"{name}: inner race")
    peak = float(temp.max()) if temp.size else float("nan")
    low = float(temp.min()) if temp.size else float("nan")
    if limit is not None and limit < peak + 3.0 * max(peak - low, 1.0):  # else only named
        ax.axhline(limit, color="#b22222", ls="--", lw=1.0, label=f"limit {limit:g} \u00b0C")
    if hist is not None and hist.n:
        right = ax.twinx()
        rpm = np.asarray(hist.speed, dtype=float) * RAD_S_TO_RPM
        i = envelope_indices(rpm)
        right.plot(hist.time[i], rpm[i], "-", color="0.6", lw=1.0)
        right.set_ylabel("shaft speed [rpm] (grey)")
        right.set_ylim(0.0, 1.1 * max(float(rpm.max()), 1.0))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("temperature [\u00b0C]")
    grid(ax)
    over = ""
    if limit is not None and temp.size and peak > limit:
        k = int(np.argmax(temp.max(axis=(1, 2)) > limit))
        over = f"ABOVE THE LIMIT from t = {sec(float(t[k]))}"
    lim = f"limit {limit:g} \u00b0C" if limit is not None else ""
    detail = join(f"max {peak:.1f} \u00b0C", lim, over, run_note(result))
    set_title(ax, model.title, "spin-down: backup-bearing temperature", detail)
    ax.legend(loc="upper left", fontsize=8, framealpha=0.9)
    return fig


def write_spindown_plots(
    model: RotorModel,
    result: TransientResult,
    history: TransientHistory | None,
    out_dir: Path,
    stem: str,
    *,
    critical_map: Any = None,
    static_loads: list[float | None] | None = None,
    limit: float | None = None,
) -> list[Path]:
    """``{stem}_spindown_speed.png``, ``{stem}_aux{k}_spindown.png`` (envelope and whirl),
    ``{stem}_spindown_temperature.png`` (with a thermal network); none for a run without
    an envelope (not a spin-down)."""
    out_dir = Path(out_dir)
    if np.asarray(result.envelope_time).size == 0:
        return []
    paths = []
    crit = None
    if critical_map is not None and model.aux_bearings:
        crit = critical_speeds_on_contact(critical_map, retainer_stiffness(model, 0))
    if history is not None and history.n:
        fig = plot_spindown_speed(model, history, crit)
        paths.append(save(fig, out_dir / f"{stem}_spindown_speed.png"))
    loads = static_loads or [None] * len(model.aux_bearings)
    for k in range(len(model.aux_bearings)):
        fig = plot_spindown_envelope(model, result, k, crit, loads[k])
        paths.append(save(fig, out_dir / f"{stem}_aux{k + 1}_spindown.png"))
    if np.asarray(result.temperature_time).size >= 2:
        fig = plot_spindown_temperature(model, result, history, limit)
        paths.append(save(fig, out_dir / f"{stem}_spindown_temperature.png"))
    return paths
