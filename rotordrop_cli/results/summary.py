"""Headline figures of a results file, as a plain dict (``rotordrop summary --json``).

Keys carry their unit in the name (``mass_kg``, ``free_free_hz``) so CI sweeps
can parse them without reading the HDF5 layout.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from rotordrop_cli.results.units_out import UnitSystem, convert_keys, fmt

RPM = 60.0 / (2.0 * np.pi)  # rad/s -> rpm
HZ = 1.0 / (2.0 * np.pi)  # rad/s -> Hz


def _clean(a: np.ndarray) -> list[float | None]:
    return [None if not np.isfinite(v) else float(v) for v in np.ravel(a)]


#: significant digits of the floats of the summary (no float noise such as 2.000000000004635)
DIGITS = 10


def tidy(x: Any, nonfinite: Any = "keep") -> Any:
    """Floats rounded to :data:`DIGITS` significant digits (non-finite ones kept, or replaced
    by ``nonfinite``)."""
    if isinstance(x, dict):
        return {k: tidy(v, nonfinite) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [tidy(v, nonfinite) for v in x]
    if isinstance(x, float | np.floating):
        if np.isfinite(x):
            return float(f"{x:.{DIGITS}g}")
        return float(x) if nonfinite == "keep" else nonfinite
    return x


def to_json(s: dict[str, Any], units: UnitSystem = "si") -> str:
    """``summarize`` output as strict JSON (NaN and inf as null); ``units='us'`` renames the
    keys with a unit suffix and converts their numbers (:func:`.units_out.convert_keys`)."""
    return json.dumps(tidy(convert_keys(s, units), None), indent=2, allow_nan=False)


def summarize(path: str | Path) -> dict[str, Any]:
    """Read the headline figures of every analysis in a results file.

    Raises :class:`~rotordrop_cli.results.errors.ResultsFileError` on a missing,
    corrupted or incomplete file.
    """
    from rotordrop_cli.results.errors import ResultsFileError
    from rotordrop_cli.results.hdf5 import open_results_file

    with open_results_file(path) as f:
        try:
            return tidy(_summarize(f, path))
        except (KeyError, OSError, ValueError, TypeError, IndexError, RuntimeError) as exc:
            raise ResultsFileError(path, f"unreadable or incomplete ({exc})") from None


def _summarize(f: h5py.File, path: str | Path) -> dict[str, Any]:
    out: dict[str, Any] = {
        "file": str(path),
        "title": str(f.attrs["title"]),
        "status": str(f.attrs["status"]),
        "message": str(f.attrs["message"]),
        "version": str(f.attrs["version"]),
        "deck_sha256": str(f.attrs["deck_sha256"]),
    }
    if "model" in f:
        mp = f["model/mass_properties"]
        out["model"] = {
            "mass_kg": float(mp["mass"][()]),
            "length_m": float(mp["length"][()]),
            "cg_m": float(mp["cg"][()]),
            "polar_inertia_kg_m2": float(mp["polar"][()]),
            "transverse_inertia_kg_m2": float(mp["transverse"][()]),
            "n_stations": int(f["model/station_z"].shape[0]),
            "n_dof": int(f["model/n_dof"][()]),
        }
    if "static" in f:
        g = f["static"]
        names = g["support_names"].asstr()[()]
        kinds = g["support_kinds"].asstr()[()]
        r = g["reactions"][()]
        out["static"] = {
            "max_deflection_m": float(g["max_deflection"][()]),
            "max_deflection_um": float(g["max_deflection"][()]) * 1e6,
            "max_deflection_station": int(g["max_deflection_station"][()]),
            "reactions": [
                {
                    "name": str(n),
                    "kind": str(k),
                    "station": int(s),
                    "fx_N": float(f_[0]),
                    "fy_N": float(f_[1]),
                    "magnitude_N": float(np.hypot(*f_)),
                }
                for n, k, s, f_ in zip(names, kinds, g["support_stations"][()], r, strict=True)
            ],
        }
    if "critical_speed_map" in f:
        g = f["critical_speed_map"]
        ff = g["free_free"][()]
        ks, cs = g["stiffness"][()], g["critical_speeds"][()]
        out["critical_speed_map"] = {
            "gyroscopics": bool(g.attrs["gyroscopics"]),
            "stations": [int(s) for s in g["stations"][()]],
            "free_free_hz": _clean(ff * HZ),
            "free_free_cpm": _clean(ff * RPM),
            "first_critical_rpm_at_k_min": _clean(cs[0] * RPM),
            "first_critical_rpm_at_k_max": _clean(cs[-1] * RPM),
            "k_range_N_per_m": [float(ks[0]), float(ks[-1])],
            "at_shape_stiffness": [
                {"stiffness_N_per_m": float(k), "critical_rpm": _clean(w * RPM)}
                for k, w in zip(g["shape_stiffness"][()], g["shape_speeds"][()], strict=True)
            ],
        }
    if "transient" in f:
        out["transient"] = _transient(f["transient"])
    _stability_sections(f, out)
    return out


def _stability_sections(f: h5py.File, out: dict[str, Any]) -> None:
    """``stability``, ``unbalance_response`` and the API 617-style ``api617`` table."""
    from rotordrop_cli.results.api617 import WHIRL, mode_table
    from rotordrop_cli.results.hdf5 import read_result

    st = read_result(f, "stability") if "stability" in f else None
    ur = read_result(f, "unbalance_response") if "unbalance_response" in f else None
    if st is not None:
        bad = np.flatnonzero(~st.stable)
        modes = []
        for k in range(st.frequencies.shape[1]):
            fr, ld = st.frequencies[:, k], st.log_dec[:, k]
            if not np.isfinite(fr).any():
                continue
            modes.append(
                {
                    "mode": k + 1,
                    "whirl": WHIRL[int(st.whirl[-1, k])],
                    "frequency_rpm_at_first_speed": _clean(fr[:1] * RPM)[0],
                    "frequency_rpm_at_last_speed": _clean(fr[-1:] * RPM)[0],
                    "min_log_dec": float(np.nanmin(ld)),
                }
            )
        out["stability"] = {
            "speeds_rpm": [float(st.speeds[0] * RPM), float(st.speeds[-1] * RPM)],
            "n_speeds": len(st.speeds),
            "n_modes": int(st.frequencies.shape[1]),
            "solver": st.solver,
            "n_states": st.n_states,
            "stable": bool(st.stable.all()),
            "first_unstable_speed_rpm": float(st.speeds[bad[0]] * RPM) if len(bad) else None,
            "max_real_part_per_s": float(np.nanmax(st.max_real_part)),
            "min_log_dec": float(np.nanmin(st.log_dec)),
            "modes": modes,
            "crossings": [
                {
                    "mode": int(m) + 1,
                    "order": int(o),
                    "speed_rpm": float(w * RPM),
                    "whirl": WHIRL[int(d)],
                    "log_dec": _clean(np.array([ld]))[0],
                }
                for w, m, o, d, ld in zip(
                    st.crossing_speed,
                    st.crossing_mode,
                    st.crossing_order,
                    st.crossing_whirl,
                    st.crossing_log_dec,
                    strict=True,
                )
            ],
        }
    if ur is not None:
        out["unbalance_response"] = {
            "speeds_rpm": [float(ur.speeds[0] * RPM), float(ur.speeds[-1] * RPM)],
            "stations": [int(s) for s in ur.stations],
            "max_major_um": {
                str(int(s)): float(ur.major[:, j].max() * 1e6) for j, s in enumerate(ur.stations)
            },
            "max_force_N": {
                n: float(ur.force_peak[:, j].max()) for j, n in enumerate(ur.force_names)
            },
            "operating_range_rpm": _clean(ur.operating_range * RPM),
            "peaks": [
                {
                    "station": int(s),
                    "speed_rpm": float(w * RPM),
                    "amplitude_um": float(a * 1e6),
                    "half_power_rpm": _clean(np.array([lo, hi]) * RPM),
                    "amplification_factor": _clean(np.array([af]))[0],
                    "required_margin_pct": _clean(np.array([rq]))[0],
                    "separation_margin_pct": _clean(np.array([sm]))[0],
                }
                for s, w, a, lo, hi, af, rq, sm in zip(
                    ur.peak_station,
                    ur.peak_speed,
                    ur.peak_amplitude,
                    ur.half_power_low,
                    ur.half_power_high,
                    ur.amplification_factor,
                    ur.required_margin,
                    ur.separation_margin,
                    strict=True,
                )
            ],
        }
    if st is not None or ur is not None:
        out["api617"] = mode_table(st, ur)


def _transient(g: h5py.Group) -> dict[str, Any]:
    names = g["aux_names"].asstr()[()]
    direction = {1: "forward", -1: "backward", 0: "none"}
    bearings = []
    for i, name in enumerate(names):
        clearance = float(g["clearance"][i])
        first = float(g["first_contact"][i])
        bearings.append(
            {
                "name": str(name),
                "station": int(g["aux_stations"][i]),
                "peak_force_N": float(g["peak_force"][i]),
                "peak_time_s": float(g["peak_time"][i]),
                "max_radius_m": float(g["max_radius"][i]),
                "max_radius_over_clearance": float(g["max_radius"][i]) / clearance,
                "max_penetration_m": float(g["max_penetration"][i]),
                "first_contact_s": None if not np.isfinite(first) else first,
                "impacts": int(g["impacts"][i]),
                "friction_energy_J": float(g["friction_energy"][i]),
                "whirl": direction[int(g["whirl_direction"][i])],
                "whirl_ratio": float(g["whirl_ratio"][i]),
                "whirl_onset_s": None
                if not np.isfinite(g["whirl_onset"][i])
                else float(g["whirl_onset"][i]),
                "final_radius_over_clearance": float(g["final_radius"][i]) / clearance,
                "contact_fraction_final": float(g["contact_fraction"][i]),
                "race_speed_max_rpm": float(g["race_speed_max"][i]) * RPM,
                "motion": str(g["motion"].asstr()[i]),
                **_severity(g, i),
            }
        )
    ambs = [
        {
            "axis": str(name),
            "capacity_N": float(g["amb_capacity"][i]),
            "bias_current_p_A": float(g["amb_bias_p"][i]),
            "bias_current_n_A": float(g["amb_bias_n"][i]),
            "ks_N_per_m": float(g["amb_ks"][i]),
            "ki_N_per_A": float(g["amb_ki"][i]),
            "peak_force_N": float(g["amb_peak_force"][i]),
        }
        for i, name in enumerate(g["amb_axes"].asstr()[()])
    ]
    steps, wall = int(g["steps"][()]), float(g["wall_time"][()])
    return {
        "status": g["status"].asstr()[()],
        "message": g["message"].asstr()[()],
        "method": g["method"].asstr()[()],
        "dt_s": float(g["dt"][()]),
        "t_reached_s": float(g["t_reached"][()]),
        "final_speed_rpm": float(g["final_speed"][()]) * RPM,
        "verdict": g["verdict"].asstr()[()],
        "verdict_reasons": [str(r) for r in g["verdict_reasons"].asstr()[()]],
        **_assessment(g),
        "aux_bearings": bearings,
        "force_current_ambs": ambs,
        "steps": steps,
        "newton_iterations": int(g["newton_iterations"][()]),
        "step_halvings": int(g["halvings"][()]),
        "factorizations": int(g["factorizations"][()]),
        **_step_sizes(g),
        "wall_time_s": wall,
        "steps_per_second": steps / wall if wall > 0 else None,
        **_energy_audit(g),
        **_event_rows(g),
        **_reduction(g),
    }


def _reduction(g: h5py.Group) -> dict:
    """The reduced model of the run and its frequency check (absent: the full model)."""
    if "reduced_dofs" not in g or int(g["reduced_dofs"][()]) == 0:
        return {}
    err = float(g["reduction_error"][()])
    return {
        "reduced_model": {
            "dofs": int(g["reduced_dofs"][()]),
            "boundary_dofs": int(g["reduction_boundary"][()]),
            "modes": int(g["reduction_modes"][()]),
            "cutoff_hz": float(g["reduction_cutoff"][()]),
            "checked_modes_hz": [float(x) for x in g["reduction_check_hz"][()]],
            "max_frequency_error": err if np.isfinite(err) else None,
            "warnings": [str(r) for r in g["reduction_warnings"].asstr()[()]],
        }
    }


def _event_rows(g: h5py.Group) -> dict:
    """Full-rate segments of a thinned history (absent in files of older versions)."""
    if "event_windows" not in g:
        return {}
    return {
        "event_windows": int(g["event_windows"][()]),
        "events_not_kept": int(g["events_not_kept"][()]),
    }


def _step_sizes(g: h5py.Group) -> dict:
    """Simulated time per step size (adaptive steps; absent in files of older versions)."""
    if "step_ratio" not in g:
        return {}
    dt = float(g["dt"][()])
    ratio, time = g["step_ratio"][()], g["step_ratio_time"][()]
    return {
        "step_changes": int(g["dt_changes"][()]),
        "time_per_step_size_s": {f"{dt * r:g}": float(x) for r, x in zip(ratio, time, strict=True)},
    }


def _energy_audit(g: h5py.Group) -> dict:
    """Energy audit of the transient (absent in files of older versions)."""
    if "energy_residual" not in g:
        return {}
    names = [str(n) for n in g["energy_terms"].asstr()[()]]
    return {
        "energy_J": dict(zip(names, (float(v) for v in g["energy"][()]), strict=True)),
        "energy_residual": float(g["energy_residual"][()]),
    }


def _num(v: float) -> float | None:
    return float(v) if np.isfinite(v) else None


def _severity(g: h5py.Group, i: int) -> dict[str, Any]:
    """Drop-assessment figures of bearing i (issue 12; absent in older files)."""
    if "episodes" not in g:
        return {}
    over = g["episodes_over"][i]
    return {
        "static_load_N": _num(g["static_load"][i]),
        "peak_over_static": _num(g["peak_over_static"][i]),
        "episodes": int(g["episodes"][i]),
        "episodes_over_2x_static": int(over[0]),
        "episodes_over_5x_static": int(over[1]),
        "episodes_over_10x_static": int(over[2]),
        "episode_peak_mean_N": float(g["episode_peak_mean"][i]),
        "impulse_Ns": float(g["impulse"][i]),
        "contact_time_s": float(g["contact_time"][i]),
        "settle_time_s": _num(g["settle_time"][i]),
        "dval": _num(g["dval"][i]),
        "vval": _num(g["vval"][i]),
        "window_episodes": int(g["window_episodes"][i]),
        "window_whirl_turns": float(g["window_whirl_turns"][i]),
        "window_force_max_N": float(g["window_force_max"][i]),
        "window_orbit_rms_over_clearance": float(g["window_orbit_rms"][i])
        / float(g["clearance"][i]),
        "temperature_max_C": _num(g["temperature_max"][i]),
        "friction_heat_lost_J": float(g["heat_lost"][i]),
    }


def _assessment(g: h5py.Group) -> dict[str, Any]:
    if "dt_warnings" not in g:
        return {}
    return {
        "verdict_checked": [str(r) for r in g["verdict_checked"].asstr()[()]],
        "dt_warnings": [str(r) for r in g["dt_warnings"].asstr()[()]],
        "window_s": [float(x) for x in g["window"][()]],
    }


def format_summary(s: dict[str, Any], units: UnitSystem = "si") -> str:
    """Human-readable text of :func:`summarize` (``s`` in SI), quantities shown in ``units``."""

    def q(v: float | None, kind: str, spec: str = ".4g") -> str:
        return fmt(v, kind, units, spec)

    lines = [f"{s['title']}  [{s['status']}]  ({s['file']})"]
    if s["message"]:
        lines.append(f"  message: {s['message']}")
    if m := s.get("model"):
        lines.append(
            f"  mass {q(m['mass_kg'], 'mass', '.3f')}, length {q(m['length_m'], 'length', '.4f')}, "
            f"CG at {q(m['cg_m'], 'length', '.4f')}, Ip {q(m['polar_inertia_kg_m2'], 'inertia')}, "
            f"It {q(m['transverse_inertia_kg_m2'], 'inertia')}, {m['n_stations']} stations, "
            f"{m['n_dof']} DOF"
        )
    if st := s.get("static"):
        lines.append(
            f"  static: max deflection {q(st['max_deflection_m'], 'displacement', '.3f')} at "
            f"station {st['max_deflection_station']}"
        )
        for r in st["reactions"]:
            lines.append(
                f"    {r['kind']:<10} {r['name']:<14} station {r['station']:>3}: "
                f"Fx {q(r['fx_N'], 'force', '10.2f')}  Fy {q(r['fy_N'], 'force', '10.2f')}"
            )
    if cs := s.get("critical_speed_map"):
        ff = ", ".join(
            f"{h:.1f} Hz ({c:.0f} cpm)"
            for h, c in zip(cs["free_free_hz"], cs["free_free_cpm"], strict=True)
            if h is not None
        )
        lines.append(f"  free-free modes: {ff}")
        for row in cs["at_shape_stiffness"]:
            speeds = ", ".join(f"{v:.0f}" for v in row["critical_rpm"] if v is not None)
            lines.append(
                f"  critical speeds at k = {q(row['stiffness_N_per_m'], 'stiffness', '.3g')}: "
                f"{speeds} rpm"
            )
    lines += _format_stability(s, units)
    if tr := s.get("transient"):
        lines += _format_transient(tr, units)
    return "\n".join(lines)


def _format_transient(tr: dict[str, Any], units: UnitSystem) -> list[str]:
    def q(v: float | None, kind: str, spec: str = ".4g") -> str:
        return fmt(v, kind, units, spec)

    lines = [
        f"  transient ({tr['method']}, dt {tr['dt_s']:.3g} s): {tr['status']} at "
        f"t = {tr['t_reached_s']:.4g} s, final speed {tr['final_speed_rpm']:.0f} rpm, "
        f"{tr['steps']} steps in {tr['wall_time_s']:.2f} s"
    ]
    if tr["message"]:
        lines.append(f"    {tr['message']}")
    if rm := tr.get("reduced_model"):
        e = rm["max_frequency_error"]
        lines.append(
            f"    reduced model (Craig-Bampton): {rm['dofs']} DOF = {rm['boundary_dofs']} "
            f"retained + {rm['modes']} modes to {rm['cutoff_hz']:g} Hz + residual vectors; "
            f"{len(rm['checked_modes_hz'])} natural frequencies below cutoff / 3 within "
            + ("(none checked)" if e is None else f"{100 * e:.2g} % of the full model")
        )
        for w in rm["warnings"]:
            lines.append(f"    warning: {w}")
    if "energy_residual" in tr:
        lines.append(f"    energy balance residual {tr['energy_residual']:.2e} of the energy moved")
    if tr.get("event_windows"):
        lost = tr.get("events_not_kept", 0)
        lines.append(
            f"    thinned history: {tr['event_windows']} full-rate segments (start, events, end)"
            + (f"; {lost} later events beyond the event budget thinned" if lost else "")
        )
    lines.append(f"    verdict: {tr['verdict'].upper()} ({'; '.join(tr['verdict_reasons'])})")
    for w in tr.get("dt_warnings", []):
        lines.append(f"    warning: {w}")
    for a in tr["force_current_ambs"]:
        lines.append(
            f"    {a['axis']:<14} capacity {q(a['capacity_N'], 'force', '8.1f')}, bias "
            f"{a['bias_current_p_A']:.3f}/{a['bias_current_n_A']:.3f} A, ks "
            f"{q(a['ks_N_per_m'], 'stiffness')}, ki {q(a['ki_N_per_A'], 'force_per_current')}, "
            f"peak {q(a['peak_force_N'], 'force', '.1f')}"
        )
    for b in tr["aux_bearings"]:
        first = "never" if b["first_contact_s"] is None else f"{b['first_contact_s']:.4g} s"
        lines.append(
            f"    {b['name']:<10} station {b['station']:>3}: peak "
            f"{q(b['peak_force_N'], 'force', '9.1f')} at {b['peak_time_s']:.4g} s, max r/c "
            f"{b['max_radius_over_clearance']:.2f} (max r {q(b['max_radius_m'], 'displacement')}"
            f"), first contact {first}, {b['impacts']} impacts, {b['motion']}, whirl "
            f"{b['whirl']} ({b['whirl_ratio']:+.2f} x spin), friction "
            f"{q(b['friction_energy_J'], 'energy', '.3g')}"
        )
        if "episodes" in b:
            lines.append("      " + _format_severity(b, units))
    return lines


def _format_stability(s: dict[str, Any], units: UnitSystem = "si") -> list[str]:
    lines: list[str] = []
    if st := s.get("stability"):
        first = st["first_unstable_speed_rpm"]
        verdict = "stable" if st["stable"] else f"UNSTABLE from {first:.0f} rpm"
        lines.append(
            f"  stability ({st['solver']}, {st['n_states']} states): {verdict} over "
            f"{st['speeds_rpm'][0]:.0f}-{st['speeds_rpm'][1]:.0f} rpm, min log dec "
            f"{st['min_log_dec']:.4g}"
        )
        crit = [c for c in st["crossings"] if c["order"] == 1 and c["whirl"] != "backward"]
        if crit:
            lines.append(
                "    1X critical speeds (forward/planar modes): "
                + ", ".join(f"{c['speed_rpm']:.0f} rpm" for c in crit)
            )
    if ur := s.get("unbalance_response"):
        lines.append(
            f"  unbalance response {ur['speeds_rpm'][0]:.0f}-{ur['speeds_rpm'][1]:.0f} rpm: "
            + ", ".join(
                f"station {k} max {fmt(v * 1e-6, 'displacement', units, '.3g')}"
                for k, v in ur["max_major_um"].items()
            )
        )
    if table := s.get("api617"):
        ref = table[0]["reference_speed_rpm"]
        at = f"at {ref:.0f} rpm" if ref is not None else "at the response peaks"
        lines.append(
            f"  API 617-style mode table (frequency, log dec and whirl {at}; Ncr = 1X "
            "crossing; AF, margins from the unbalance response):"
        )
        lines.append("    mode  whirl     freq rpm  log dec   Ncr rpm     AF   SM %  req %")
        for r in table:

            def cell(v: float | None, spec: str) -> str:
                return format(v, spec) if v is not None else "-".rjust(len(format(0.0, spec)))

            lines.append(
                f"    {str(r['mode'] or '-'):>4}  {(r['whirl'] or '-'):<8} "
                f"{cell(r['frequency_rpm'], '9.0f')} {cell(r['log_dec'], '8.3f')} "
                f"{cell(r['critical_speed_rpm'], '9.0f')} "
                f"{cell(r['amplification_factor'], '6.2f')} "
                f"{cell(r['separation_margin_pct'], '6.1f')} "
                f"{cell(r['required_margin_pct'], '6.1f')}"
            )
    return lines


def _format_severity(b: dict[str, Any], units: UnitSystem = "si") -> str:
    """One line of severity indicators of a bearing."""

    def f(v: float | None, spec: str, unit: str = "") -> str:
        return "n/a" if v is None else f"{v:{spec}}{unit}"

    settle = "not settled" if b["settle_time_s"] is None else f"settled {b['settle_time_s']:.3g} s"
    if b["motion"] == "no contact":
        settle = "no contact at the end"
    temp = b["temperature_max_C"]
    temp = "" if temp is None else f", max {fmt(temp, 'temperature', units, '.1f')}"
    return (
        f"static {fmt(b['static_load_N'], 'force', units, '.1f')}, peak/static "
        f"{f(b['peak_over_static'], '.1f')}, {b['episodes']} episodes "
        f"(>2x {b['episodes_over_2x_static']}, >5x {b['episodes_over_5x_static']}, >10x "
        f"{b['episodes_over_10x_static']}), impulse "
        f"{fmt(b['impulse_Ns'], 'impulse', units, '.3g')}, {settle}, "
        f"Dval {f(b['dval'], '.3f')}, Vval {f(b['vval'], '.3f')}{temp}"
    )
