"""The standard set of drop-transient plots, written from result objects.

One module per figure family: :mod:`.drop_orbits` (3D station orbits, bearing orbit),
:mod:`.drop_contact` (contact force, response), :mod:`.drop_spectrum`,
:mod:`.drop_speeds` (spin and race speed), :mod:`.drop_whirl` (whirl ratio),
:mod:`.drop_amb` (force-current AMB currents and force); shared helpers in
:mod:`._drop`. This module only chooses and names the files.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rotordrop_cli.model.rotor import RotorModel
from rotordrop_cli.plots._common import save
from rotordrop_cli.plots.drop_amb import force_current_axes, plot_amb_currents, plot_amb_force
from rotordrop_cli.plots.drop_contact import plot_bearing_force, plot_bearing_response
from rotordrop_cli.plots.drop_orbits import plot_bearing_orbit, plot_station_orbits_3d
from rotordrop_cli.plots.drop_spectrum import plot_spectrum
from rotordrop_cli.plots.drop_speeds import plot_race_speed, plot_speed, race_bearings
from rotordrop_cli.plots.drop_whirl import plot_whirl_ratio
from rotordrop_cli.plots.spindown import write_spindown_plots
from rotordrop_cli.results.history import TransientHistory
from rotordrop_cli.results.transient import TransientResult
from rotordrop_cli.results.types import StaticResult
from rotordrop_cli.results.units_out import UnitSystem


def static_loads(static: StaticResult | None, model: RotorModel) -> list[float | None]:
    """Static load [N] per aux bearing from the static result when its supports are the aux
    stations (one each), else None per bearing."""
    none: list[float | None] = [None] * len(model.aux_bearings)
    if static is None:
        return none
    st = [int(s) for s in static.support_stations]
    aux = [a.station for a in model.aux_bearings]
    if sorted(st) != sorted(aux) or len(set(st)) != len(st):
        return none
    reactions = np.asarray(static.reactions, dtype=float)
    return [float(np.hypot(*reactions[st.index(s)])) for s in aux]


def write_transient_plots(
    model: RotorModel,
    result: TransientResult,
    history: TransientHistory | None,
    out_dir: Path,
    stem: str,
    *,
    static: StaticResult | None = None,
    units: UnitSystem = "si",
    critical_map: object = None,
    temperature_limit: float | None = None,
) -> list[Path]:
    """Write the drop-transient PNGs; return the paths (none without a history).

    ``{stem}_orbits_3d.png``, per auxiliary bearing k (1-based) ``{stem}_aux{k}_orbit.png``,
    ``_force.png``, ``_response.png``, ``_spectrum.png``, ``_whirl.png`` and (rotating race
    only) ``_race.png``; ``{stem}_speed.png``; per force-current AMB axis j (1-based, the
    order of ``amb_axes``) ``{stem}_amb{j}_currents.png`` and ``_force.png``.
    ``units``: the force and displacement axes of the orbit, force and response plots (the
    others are SI). A spin-down (a run with an envelope, deck ``stop_speed``) adds the plots
    of :func:`~rotordrop_cli.plots.spindown.write_spindown_plots`, with the critical speeds
    of ``critical_map`` (the deck's critical speed map result) marked.
    """
    out_dir = Path(out_dir)
    paths: list[Path] = []
    if history is None or history.n == 0:
        return paths
    hist = history
    fig = plot_station_orbits_3d(model, hist, units=units)
    paths.append(save(fig, out_dir / f"{stem}_orbits_3d.png"))
    races = set(race_bearings(model))
    for k, load in enumerate(static_loads(static, model)):
        base = out_dir / f"{stem}_aux{k + 1}"
        fig = plot_bearing_orbit(model, hist, result, k, units=units)
        paths.append(save(fig, f"{base}_orbit.png"))
        fig = plot_bearing_force(model, hist, result, k, static_load=load, units=units)
        paths.append(save(fig, f"{base}_force.png"))
        fig = plot_bearing_response(model, hist, k, units=units)
        paths.append(save(fig, f"{base}_response.png"))
        paths.append(save(plot_spectrum(model, hist, k), f"{base}_spectrum.png"))
        if k in races:
            paths.append(save(plot_race_speed(model, hist, k), f"{base}_race.png"))
        fig = plot_whirl_ratio(model, hist, k, summary=result)
        paths.append(save(fig, f"{base}_whirl.png"))
    paths.append(save(plot_speed(hist, model=model), out_dir / f"{stem}_speed.png"))
    if hist.amb_axes:
        for j in range(len(force_current_axes(model))):
            base = out_dir / f"{stem}_amb{j + 1}"
            fig = plot_amb_currents(model, hist, j, summary=result)
            paths.append(save(fig, f"{base}_currents.png"))
            paths.append(save(plot_amb_force(model, hist, j, summary=result), f"{base}_force.png"))
    paths += write_spindown_plots(
        model,
        result,
        hist,
        out_dir,
        stem,
        critical_map=critical_map,
        static_loads=static_loads(static, model),
        limit=temperature_limit,
    )
    return paths
