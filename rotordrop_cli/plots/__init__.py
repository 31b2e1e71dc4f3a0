"""Plots of models and results (matplotlib, Agg backend, PNG).

The only package of rotordrop that imports matplotlib; numerics never import it.
Every plot function takes model/result objects and an optional ``ax`` and
returns the :class:`~matplotlib.figure.Figure`; :func:`save` writes a PNG.
"""

import importlib
from typing import Any

import matplotlib

matplotlib.use("Agg")

from matplotlib import pyplot as _pyplot  # noqa: E402, F401  (imported after the backend is set)

#: public name -> the module defining it; each is imported on first use (start-up: a
#: static run's plots do not load the transient plots or mplot3d)
_WHERE = {
    "plot_amb_currents": "drop_amb",
    "plot_amb_force": "drop_amb",
    "plot_bearing_force": "drop_contact",
    "plot_bearing_forces": "stability",
    "plot_bearing_orbit": "drop_orbits",
    "plot_bearing_response": "drop_contact",
    "plot_campbell": "stability",
    "plot_critical_speed_map": "critical_speeds",
    "plot_free_free_modes": "critical_speeds",
    "plot_log_dec": "stability",
    "plot_mode_shapes": "critical_speeds",
    "plot_precessional_mode": "stability",
    "plot_race_speed": "drop_speeds",
    "plot_rotor": "geometry",
    "plot_spectrum": "drop_spectrum",
    "plot_speed": "drop_speeds",
    "plot_static_deflection": "static",
    "plot_station_orbits_3d": "drop_orbits",
    "plot_unbalance_bode": "stability",
    "plot_whirl_ratio": "drop_whirl",
    "save": "_common",
    "support_stiffness": "foundation",
    "write_foundation_plots": "foundation",
    "write_stability_plots": "stability",
    "write_transient_plots": "transient",
}

__all__ = [
    "plot_amb_currents",
    "plot_amb_force",
    "plot_race_speed",
    "plot_whirl_ratio",
    "plot_bearing_force",
    "plot_bearing_forces",
    "plot_campbell",
    "plot_log_dec",
    "plot_precessional_mode",
    "plot_unbalance_bode",
    "plot_bearing_orbit",
    "plot_bearing_response",
    "plot_critical_speed_map",
    "plot_free_free_modes",
    "plot_mode_shapes",
    "plot_rotor",
    "plot_spectrum",
    "plot_speed",
    "plot_static_deflection",
    "plot_station_orbits_3d",
    "save",
    "support_stiffness",
    "write_foundation_plots",
    "write_stability_plots",
    "write_transient_plots",
]


def __getattr__(name: str) -> Any:
    where = _WHERE.get(name)
    if where is None:
        raise AttributeError(f"module 'rotordrop_cli.plots' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"rotordrop_cli.plots.{where}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
