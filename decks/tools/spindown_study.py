"""What is the 30 000 rpm spin-down divergence? (decks/scenarios/nedo_spindown*.toml)

Runs the NEDO spin-down deck from a start speed for a few simulated seconds with one
change at a time (dt, method, contact ramp, race, damping) and prints, per run: status,
time and speed at the end, the onset of the final whirl, peak forces, and the whirl of
bearing 1 just before the end from the stored rows (direction, frequency of the journal's
angle about the bearing centre, slip velocity, normal force).

    python decks/tools/spindown_study.py NAME [NAME ...]      (names: see VARIANTS)

The 50000 rpm mode (names "50k_*", VARIANTS_50K): decks/scenarios/nedo_spindown_50k.toml
(rotating races) with one change at a time, and per bearing the state in the last 2 ms
before the end (penetration / clearance, normal force, slip, race speed, whirl rate).
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from rotordrop_cli.analyses.transient import driver, outcome, solve_transient
from rotordrop_cli.deck import load_deck
from rotordrop_cli.deck.loader import parse_deck
from rotordrop_cli.kernels import stepper as sk
from rotordrop_cli.model import compile_model
from rotordrop_cli.results.stream import HistoryWriter

DECK = Path(__file__).resolve().parents[1] / "scenarios" / "nedo_spindown.toml"
DECK_50K = DECK.with_name("nedo_spindown_50k.toml")
RPM = math.pi / 30
OUT = Path("/tmp/spindown_study")
RACE = {"inertia": 2e-5, "drag_torque": 0.1, "drag_viscous": 0.0}


def _deck(
    start: float, t_end: float, tr: dict[str, Any], aux: dict[str, Any], deck: Path = DECK
) -> Any:
    import tomli_w

    d = load_deck(deck).deck.model_dump(mode="json", exclude_none=True)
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
            elif isinstance(v, dict) and isinstance(a.get(k), dict):
                a[k].update(v)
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

# the 50000 rpm spin-down deck (rotating races, coast-down) with one change at a time
NM = {"method": "newmark"}
VARIANTS_50K: dict[str, tuple[float, float, dict[str, Any], dict[str, Any]]] = {
    "50k_wilson_1e-3": (50000, 1.0, {"method": "wilson", "speed_tolerance": 1e-3}, {}),
    "50k_newmark_1e-2": (50000, 1.0, {**NM, "speed_tolerance": 1e-2}, {}),
    "50k_newmark_1e-3": (50000, 1.0, {**NM, "speed_tolerance": 1e-3}, {}),
    "50k_newmark_dt5e-6": (50000, 1.0, {**NM, "speed_tolerance": 1e-2, "dt": 5e-6}, {}),
    "50k_newmark_dt2.5e-6": (50000, 1.0, {**NM, "speed_tolerance": 1e-2, "dt": 2.5e-6}, {}),
    "50k_newmark_tol0_0.3": (50000, 0.3, {**NM, "speed_tolerance": 0.0}, {}),
    "50k_newmark_1e-2_0.3": (50000, 0.3, {**NM, "speed_tolerance": 1e-2}, {}),
    "50k_newmark_1e-2_0.05": (50000, 0.05, {**NM, "speed_tolerance": 1e-2}, {}),
    "50k_vreg1e-2": (50000, 1.0, {**NM, "speed_tolerance": 1e-2}, {"friction_velocity": 1e-2}),
    "50k_dt1e-5_0.3": (50000, 0.3, {**NM, "speed_tolerance": 1e-2}, {}),
    "50k_dt5e-6_0.3": (50000, 0.3, {**NM, "speed_tolerance": 1e-2, "dt": 5e-6}, {}),
    "50k_tol1e-3_0.3": (50000, 0.3, {**NM, "speed_tolerance": 1e-3}, {}),
    "50k_dt2.5e-6_0.3": (50000, 0.3, {**NM, "speed_tolerance": 1e-2, "dt": 2.5e-6}, {}),
    "50k_0.16": (50000, 0.16, {**NM, "speed_tolerance": 1e-2}, {}),
    "50k_rtol1e-12_0.16": (
        50000,
        0.16,
        {**NM, "speed_tolerance": 1e-2, "newton_rtol": 1e-12, "newton_atol": 1e-16},
        {},
    ),
    "50k_vreg1e-2_0.16": (
        50000,
        0.16,
        {**NM, "speed_tolerance": 1e-2},
        {"friction_velocity": 1e-2},
    ),
    "50k_dt5e-6_0.16": (50000, 0.16, {**NM, "speed_tolerance": 1e-2, "dt": 5e-6}, {}),
    "50k_halv0_0.16": (50000, 0.16, {**NM, "speed_tolerance": 1e-2, "max_halvings": 0}, {}),
}


def _whirl(t: np.ndarray, x: np.ndarray, y: np.ndarray, t0: float, t1: float) -> tuple:
    m = (t >= t0) & (t <= t1)
    if m.sum() < 3:
        return math.nan, math.nan
    ang = np.unwrap(np.arctan2(y[m], x[m]))
    rate = (ang[-1] - ang[0]) / (t[m][-1] - t[m][0])  # rad/s, + forward (spin direction)
    return rate / (2 * math.pi), float(np.mean(np.hypot(x[m], y[m])))


def _end_state(h: Any, model: Any, r: Any, span: float = 2e-3) -> list[str]:
    """Per bearing, the stored rows in the last ``span`` before the end."""
    t = h["time"][:]
    m = t >= r.t_reached - span
    lines = []
    for b, a in enumerate(model.aux_bearings):
        k = model.node_of(a.station)
        x, y = h["displacement"][m, k, 0], h["displacement"][m, k, 1]
        rad = np.hypot(x, y)
        fw, _ = _whirl(t, h["displacement"][:, k, 0], h["displacement"][:, k, 1], t[m][0], t[m][-1])
        pen = h["penetration"][m, b]
        nf, vt = h["normal_force"][m, b], h["slip_velocity"][m, b]
        race = h["race_speed"][m, b] / RPM
        lines.append(
            f"  {a.name} last {span * 1e3:.0f} ms: r/c max {rad.max() / a.clearance:.2f}"
            f" (penetration max {pen.max() * 1e6:.0f} um), N max {nf.max():.0f} N,"
            f" slip {vt.min():+.1f}..{vt.max():+.1f} m/s, race {race.min():.0f}..{race.max():.0f}"
            f" rpm (shaft {h['speed'][m].mean() / RPM:.0f}), whirl {fw:+.0f} Hz"
        )
    return lines


class EnergyTrace:
    """The energy residual E(t) - E(0) - sum W after every full-step chunk (~20 ms): the
    driver's own audit (analyses/transient/outcome.py) sampled during the run, by wrapping
    the implicit chunk kernel (the kernels are untouched)."""

    def __init__(self) -> None:
        self.rows: list[tuple[float, float, float]] = []  # (t, residual J, scale J)
        self.run: Any = None

    def __enter__(self) -> EnergyTrace:
        self._energy_of, self._chunk = outcome.energy_of, sk.implicit_chunk

        def energy_of(run: Any, st: Any) -> float:
            self.run = run
            return self._energy_of(run, st)

        def chunk(st: Any, *args: Any) -> int:
            status = self._chunk(st, *args)
            cfg = args[10]
            if self.run is not None and cfg.stride > 0:  # full steps, not halved sub-steps
                e = outcome.energy_audit(self.run, st, self.run.e_start)
                scale = e["residual"] / e["residual_rel"] if e["residual_rel"] else 0.0
                self.rows.append((float(st.t[0]), e["residual"], scale))
            return status

        outcome.energy_of, sk.implicit_chunk = energy_of, chunk
        return self

    def __exit__(self, *exc: object) -> None:
        outcome.energy_of, sk.implicit_chunk = self._energy_of, self._chunk

    def summary(self, every: float = 0.05) -> str:
        out, nxt = [], 0.0
        for t, res, scale in self.rows:
            if t >= nxt:
                out.append(f"{t:.3f} {res:+.3g} J ({res / scale if scale else 0.0:+.1e})")
                nxt = t + every
        return "  energy residual: " + "; ".join(out)


def run(name: str, corrector: int | None = None) -> str:
    if name.startswith("50k"):
        start, t_end, tr, aux = VARIANTS_50K[name]
        d = _deck(start, t_end, tr, aux, DECK_50K)
    else:
        start, t_end, tr, aux = VARIANTS[name]
        d = _deck(start, t_end, tr, aux)
    model = compile_model(d)
    f = h5py.File(OUT / f"{name}.h5", "w")
    k = model.node_of(model.aux_bearings[0].station)
    hist = HistoryWriter(f.create_group("h"), model.n_stations, len(model.aux_bearings), 0)
    wall = time.perf_counter()
    keep = driver.CORRECTOR
    if corrector is not None:
        driver.CORRECTOR = corrector
    try:
        with EnergyTrace() as trace:
            r = solve_transient(model, d.analyses.transient, hist, None, d.assessment)
    finally:
        driver.CORRECTOR = keep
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
        if m.sum() < 3:  # a run shorter than the window
            continue
        lines.append(
            f"  [{a:.3f}, {b:.3f}] s: whirl {fw:+.1f} Hz"
            f" (spin {np.mean(w[m]) / 2 / math.pi:.0f} Hz),"
            f" mean r {rad * 1e6:.1f} um, slip v mean {np.mean(vt[m]):+.2f} m/s,"
            f" N max {np.max(nf[m]):.0f} N mean {np.mean(nf[m]):.0f} N"
        )
    en = dict(zip(r.energy_terms, np.round(r.energy, 4), strict=True))
    lines.append(f"  energy audit [J]: {en}; relative residual {r.energy_residual:.2e}")
    if name.startswith("50k"):
        lines += _end_state(h, model, r)
        lines.append(
            f"  newton iterations {r.newton_iterations} (max {r.newton_max_iterations}),"
            f" halvings {r.halvings}"
        )
        lines.append(trace.summary())
    # envelope of the normal force of bearing 1 per 0.1 s (growth of the vibration)
    edges = np.arange(0.0, te + 0.1, 0.1)
    env = [np.max(nf[(t >= a) & (t < a + 0.1)], initial=0.0) for a in edges]
    lines.append("  N max per 0.1 s: " + " ".join(f"{e:.0f}" for e in env))
    return "\n".join(lines)


if __name__ == "__main__":
    OUT.mkdir(exist_ok=True)
    for n in sys.argv[1:]:
        name, _, passes = n.partition("@corrector=")  # e.g. 50k_newmark_1e-2@corrector=3
        print(
            ("" if not passes else f"[corrector {passes}] ")
            + run(name, int(passes) if passes else None),
            flush=True,
        )
