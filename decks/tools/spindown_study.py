"""What is the 30 000 rpm spin-down divergence? (decks/scenarios/nedo_spindown*.toml)

Runs the NEDO spin-down deck from a start speed for a few simulated seconds with one
change at a time (dt, method, contact ramp, race, damping) and prints, per run: status,
time and speed at the end, the onset of the final whirl, peak forces, and the whirl of
bearing 1 just before the end from the stored rows (direction, frequency of the journal's
angle about the bearing centre, slip velocity, normal force).

    python decks/tools/spindown_study.py NAME [NAME ...]      (names: see VARIANTS)
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from rotordrop_cli.analyses.transient import solve_transient
from rotordrop_cli.deck import load_deck
from rotordrop_cli.deck.loader import parse_deck
from rotordrop_cli.model import compile_model
from rotordrop_cli.results.stream import HistoryWriter

DECK = Path(__file__).resolve().parents[1] / "scenarios" / "nedo_spindown.toml"
RPM = math.pi / 30
OUT = Path("/tmp/spindown_study")
RACE = {"inertia": 2e-5, "drag_torque": 0.1, "drag_viscous": 0.0}


def _deck(start: float, t_end: float, tr: dict[str, Any], aux: dict[str, Any]) -> Any:
    import tomli_w

    d = load_deck(DECK).deck.model_dump(mode="json", exclude_none=True)
    for name in list(d["analyses"]):
        if name not in ("static", "transient"):
            del d["analyses"][name]
    t = d["analyses"]["transient"]
    t["speed"]["start"] = start * RPM
    t["t_end"] = t_end
    t["output_stride"] = 10
    t.pop("output_stride_after", None)
    t.update(tr)
    for a in d["aux_bearings"]:
        for k, v in aux.items():
            if k == "mu":
                for layer in a["contact"]["layers"]:
                    layer["mu"] = v
            else:
                a[k] = v
    return parse_deck(tomli_w.dumps(d), "toml", "study")


# name: (start rpm, t_end s, transient overrides, aux-bearing overrides)
VARIANTS: dict[str, tuple[float, float, dict[str, Any], dict[str, Any]]] = {
    "base": (30000, 3.0, {}, {}),
    "dt5e-6": (30000, 3.0, {"dt": 5e-6}, {}),
    "dt2e-5": (30000, 3.0, {"dt": 2e-5}, {}),
    "dt2.5e-6": (30000, 3.0, {"dt": 2.5e-6}, {}),
    "wilson": (30000, 3.0, {"method": "wilson"}, {}),
    "rk4": (30000, 3.0, {"method": "rk4"}, {}),
    "ramp10um": (30000, 3.0, {"contact_ramp": 1e-5}, {}),
    "vreg1cm": (30000, 3.0, {}, {"friction_velocity": 1e-2}),
    "race": (30000, 3.0, {}, {"race": RACE}),
    "race_dt5e-6": (30000, 3.0, {"dt": 5e-6}, {"race": RACE}),
    "mu0": (30000, 3.0, {}, {"mu": 0.0}),
    "c1000": (30000, 3.0, {}, {"damping": 1000.0}),
    "c3000": (30000, 3.0, {}, {"damping": 3000.0}),
    "race_c1000": (30000, 3.0, {}, {"race": RACE, "damping": 1000.0}),
    "race_c3000": (30000, 3.0, {}, {"race": RACE, "damping": 3000.0}),
    "const30k": (30000, 3.0, {"speed": {"kind": "constant", "speed": 30000 * RPM}}, {}),
    "const15k": (15000, 3.0, {"speed": {"kind": "constant", "speed": 15000 * RPM}}, {}),
    "const5k": (5000, 3.0, {"speed": {"kind": "constant", "speed": 5000 * RPM}}, {}),
    "race_wilson": (30000, 3.0, {"method": "wilson"}, {"race": RACE}),
    "wilson_coast": (30000, 30.0, {"method": "wilson"}, {}),
    "tol0": (30000, 3.0, {"speed_tolerance": 0.0}, {}),
    "tol1e-3": (30000, 3.0, {"speed_tolerance": 1e-3}, {}),
    "race_tol0": (30000, 3.0, {"speed_tolerance": 0.0}, {"race": RACE}),
    "race_dt2.5e-6": (30000, 3.0, {"dt": 2.5e-6}, {"race": RACE}),
    "base_2.19": (30000, 2.19, {}, {}),
    "wilson_2.19": (30000, 2.19, {"method": "wilson"}, {}),
    "race_tol1e-3": (30000, 4.0, {"speed_tolerance": 1e-3}, {"race": RACE}),
    "dt5e-6_tol1e-3": (30000, 3.0, {"dt": 5e-6, "speed_tolerance": 1e-3}, {}),
    "base_1.8": (30000, 1.8, {}, {}),
    "wilson6": (30000, 6.0, {"method": "wilson"}, {}),
    "const15k_wilson": (
        15000,
        1.0,
        {"method": "wilson", "speed": {"kind": "constant", "speed": 15000 * RPM}},
        {},
    ),
    "const15k_dt5e-6": (
        15000,
        1.0,
        {"dt": 5e-6, "speed": {"kind": "constant", "speed": 15000 * RPM}},
        {},
    ),
    "const15k_race": (
        15000,
        1.0,
        {"speed": {"kind": "constant", "speed": 15000 * RPM}},
        {"race": RACE},
    ),
    "const27k": (27000, 2.0, {"speed": {"kind": "constant", "speed": 27000 * RPM}}, {}),
    "const25k": (25000, 2.0, {"speed": {"kind": "constant", "speed": 25000 * RPM}}, {}),
    "const20k": (20000, 2.0, {"speed": {"kind": "constant", "speed": 20000 * RPM}}, {}),
    "const10k": (10000, 2.0, {"speed": {"kind": "constant", "speed": 10000 * RPM}}, {}),
    "const7k": (7000, 2.0, {"speed": {"kind": "constant", "speed": 7000 * RPM}}, {}),
}


def _whirl(t: np.ndarray, x: np.ndarray, y: np.ndarray, t0: float, t1: float) -> tuple:
    m = (t >= t0) & (t <= t1)
    if m.sum() < 3:
        return math.nan, math.nan
    ang = np.unwrap(np.arctan2(y[m], x[m]))
    rate = (ang[-1] - ang[0]) / (t[m][-1] - t[m][0])  # rad/s, + forward (spin direction)
    return rate / (2 * math.pi), float(np.mean(np.hypot(x[m], y[m])))


def run(name: str) -> str:
    start, t_end, tr, aux = VARIANTS[name]
    d = _deck(start, t_end, tr, aux)
    model = compile_model(d)
    f = h5py.File(OUT / f"{name}.h5", "w")
    k = model.node_of(model.aux_bearings[0].station)
    hist = HistoryWriter(f.create_group("h"), model.n_stations, len(model.aux_bearings), 0)
    wall = time.perf_counter()
    r = solve_transient(model, d.analyses.transient, hist, None, d.assessment)
    wall = time.perf_counter() - wall
    h = f["h"]
    t = h["time"][:]
    w = h["speed"][:]
    xs = h["displacement"][:, k, :]
    vt = h["slip_velocity"][:, 0]
    nf = h["normal_force"][:, 0]
    te = r.t_reached
    lines = [
        f"{name}: {r.status} at t = {te:.4f} s, {r.final_speed / RPM:.0f} rpm, wall {wall:.0f} s "
        f"({r.steps} steps); {r.message}",
        f"  peak {np.round(r.peak_force, 0)} N at {np.round(r.peak_time, 4)} s; whirl onset "
        f"{np.round(r.whirl_onset, 3)} s; whirl ratio {np.round(r.whirl_ratio, 3)}; "
        f"max r/c {np.round(r.max_radius / r.clearance, 2)}",
    ]
    for a, b in ((te - 0.3, te - 0.2), (te - 0.1, te - 0.05), (te - 0.02, te)):
        fw, rad = _whirl(t, xs[:, 0], xs[:, 1], a, b)
        m = (t >= a) & (t <= b)
        lines.append(
            f"  [{a:.3f}, {b:.3f}] s: whirl {fw:+.1f} Hz"
            f" (spin {np.mean(w[m]) / 2 / math.pi:.0f} Hz),"
            f" mean r {rad * 1e6:.1f} um, slip v mean {np.mean(vt[m]):+.2f} m/s,"
            f" N max {np.max(nf[m]):.0f} N mean {np.mean(nf[m]):.0f} N"
        )
    en = dict(zip(r.energy_terms, np.round(r.energy, 4), strict=True))
    lines.append(f"  energy audit [J]: {en}; relative residual {r.energy_residual:.2e}")
    # envelope of the normal force of bearing 1 per 0.1 s (growth of the vibration)
    edges = np.arange(0.0, te + 0.1, 0.1)
    env = [np.max(nf[(t >= a) & (t < a + 0.1)], initial=0.0) for a in edges]
    lines.append("  N max per 0.1 s: " + " ".join(f"{e:.0f}" for e in env))
    return "\n".join(lines)


if __name__ == "__main__":
    OUT.mkdir(exist_ok=True)
    for n in sys.argv[1:]:
        print(run(n), flush=True)
