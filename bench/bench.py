"""Benchmark: every figure of the README's Benchmarks section, as JSON, compared with the last.

Run with ``make bench`` (``python bench/bench.py [--repeat N] [--no-sweep] [--out FILE]``;
``--only startup`` runs one section).
Each task gives CPU seconds (``time.process_time``, BLAS single-threaded as in
runs), wall seconds, steps and microseconds per step for transients, the DOF
count and the 1-minute machine load when it ran; the numba cache load is a task
of its own (a fresh process, excluded from the transient figures). Results go
to ``bench/results-<date>-<time>.json``; the previous JSON under ``bench/`` is
read and the ratio new/old of every time printed (> 1 is slower; ``!`` marks a
ratio above 1.25). Timings are never asserted in tests.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import tomllib
from collections.abc import Callable
from datetime import datetime
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w
from threadpoolctl import threadpool_limits

from rotordrop_cli.analyses.critical_speeds import solve_critical_speed_map
from rotordrop_cli.analyses.stability import solve_stability
from rotordrop_cli.analyses.static import solve_static
from rotordrop_cli.analyses.transient import solve_transient
from rotordrop_cli.analyses.unbalance import solve_unbalance_response
from rotordrop_cli.deck.loader import load_deck
from rotordrop_cli.deck.schema import CriticalSpeedMap
from rotordrop_cli.deck.transient import Reduction
from rotordrop_cli.model.rotor import RotorModel, compile_model

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
NEDO = ROOT / "decks" / "nedo.toml"
TRAIN = ROOT / "decks" / "train6.toml"
SPINDOWN = ROOT / "decks" / "scenarios" / "nedo_spindown.toml"
SPINDOWN_FAST = ROOT / "decks" / "scenarios" / "nedo_spindown_30k_fast.toml"
REFINE_800 = 8  # NEDO refined: 804 DOF
SLOWER = 1.25  # a ratio above this is flagged
#: tasks renamed since an older JSON (old name -> new name), still compared
RENAMED = {"nedo_refined_stability": "nedo_refined_campbell"}
#: ``--only`` keys -> the start of the section titles they select
ONLY = {
    "numba": "numba cache load",
    "transients": "transients",
    "spindown": "spin-down to rest",
    "refined": "NEDO refined",
    "startup": "start-up",
    "decks": "per deck",
    "sweep": "sweep throughput",
}


def _load() -> float:
    return round(os.getloadavg()[0], 2)


def _sig(x: float | None, digits: int = 4) -> float | None:
    return None if x is None else float(f"{x:.{digits}g}")


def record(
    task: str, dof: int | None, cpu: float | None, wall: float | None, **extra: Any
) -> dict[str, Any]:
    rec: dict[str, Any] = {"task": task, "dof": dof, "cpu_s": _sig(cpu), "wall_s": _sig(wall)}
    rec.update({k: (_sig(v) if isinstance(v, float) else v) for k, v in extra.items()})
    rec["load"] = _load()
    return rec


def timed(fn: Callable[[], Any], repeat: int, warm: bool = True) -> tuple[float, float, Any]:
    """Median CPU and wall seconds of ``repeat`` calls (after one warm-up call), last value."""
    if warm:
        fn()
    cpu, wall, out = [], [], None
    for _ in range(repeat):
        c0, w0 = time.process_time(), time.perf_counter()
        out = fn()
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    return statistics.median(cpu), statistics.median(wall), out


# ------------------------------------------------------------------ transients


class _LoopTimer:
    """CPU seconds spent inside the time-loop kernels (the chunks) of the calls made
    while it is on: the rest of a run's CPU is its set-up (static equilibrium, drop
    assessment set-up, operators) and output."""

    def __init__(self) -> None:
        self.cpu = 0.0

    def __enter__(self) -> _LoopTimer:
        from rotordrop_cli.kernels import stepper

        self._mod = stepper
        self._orig = stepper.implicit_chunk

        def chunk(*a: Any) -> int:
            c = time.process_time()
            try:
                return self._orig(*a)
            finally:
                self.cpu += time.process_time() - c

        stepper.implicit_chunk = chunk
        return self

    def __exit__(self, *exc: object) -> None:
        self._mod.implicit_chunk = self._orig


def transient_task(
    task: str, model: RotorModel, opt: Any, repeat: int, note: str, full: Any = None
) -> dict[str, Any]:
    """Times of one transient; ``full``: the full-model result a reduced run is compared
    with (largest relative difference of the peak forces and of the maximum radii)."""
    cpu, wall, r = timed(lambda: solve_transient(model, opt), repeat, warm=False)
    if r.status != "ok":
        note += f" (status {r.status})"
    extra: dict[str, Any] = {}
    if full is not None:
        extra = {
            "reduced_dofs": r.reduced_dofs,
            "reduction_error": _sig(r.reduction_error),
            "peak_vs_full": _sig(float(np.max(np.abs(r.peak_force / full.peak_force - 1)))),
            "max_radius_vs_full": _sig(float(np.max(np.abs(r.max_radius / full.max_radius - 1)))),
        }
    _LAST[task] = r
    with _LoopTimer() as lt:  # one more run: the time loop's share of the CPU
        c0 = time.process_time()
        solve_transient(model, opt)
        total = time.process_time() - c0
    return record(
        task, model.n_dof, cpu, wall, steps=r.steps, us_per_step=1e6 * cpu / r.steps,
        loop_us_per_step=1e6 * lt.cpu / r.steps, setup_s=total - lt.cpu, note=note, **extra,
    )  # fmt: skip


def transients(repeat: int) -> list[dict[str, Any]]:
    nedo = load_deck(NEDO).deck
    model = compile_model(nedo)
    tr = nedo.analyses.transient
    # numba loaded (and the cache compiled if stale) before anything is timed
    solve_transient(model, tr.model_copy(update={"t_end": 20 * tr.dt}))
    out = [
        transient_task(
            "nedo_rundown_1s",
            model,
            tr.model_copy(update={"t_end": 1.0, "dt": 1e-5}),
            repeat,
            "NEDO 1 s run-down 30000 -> 20000 rpm, dt 1e-5 s, solver only",
        )
    ]
    train = load_deck(TRAIN).deck
    tt = train.analyses.transient.model_copy(update={"t_end": 1.0, "dt": 1e-5})
    out.append(
        transient_task(
            "train6_drop_1s", compile_model(train), tt, repeat, "6-bearing train, 1 s, dt 1e-5 s"
        )
    )
    fine = compile_model(nedo, refine=REFINE_800)
    out.append(
        transient_task(
            "nedo_refined_transient_0.05s",
            fine,
            tr.model_copy(update={"t_end": 0.05, "dt": 1e-5}),
            max(1, repeat // 2),
            f"NEDO --refine {REFINE_800}, 0.05 s at dt 1e-5 s",
        )
    )
    out += reduced_transients(repeat, nedo, train, fine)
    out.append(spindown_task(repeat))
    return out


_LAST: dict[str, Any] = {}  # the last result of each transient task (reduced-model comparison)
#: Craig-Bampton cut-off per reduced task [Hz] (README "Reduced model")
REDUCED_CUTOFF = {"nedo": 6000.0, "train": 2000.0}


def reduced_transients(repeat: int, nedo: Any, train: Any, fine: RotorModel) -> list[dict]:
    """The three transients above on Craig-Bampton reduced models, compared with them."""
    red = {k: {"reduction": Reduction(cutoff=c)} for k, c in REDUCED_CUTOFF.items()}
    tr = nedo.analyses.transient
    opt = tr.model_copy(update={"t_end": 1.0, "dt": 1e-5, **red["nedo"]})
    tt = train.analyses.transient.model_copy(update={"t_end": 1.0, "dt": 1e-5, **red["train"]})
    of = tr.model_copy(update={"t_end": 0.05, "dt": 1e-5, **red["nedo"]})
    return [
        transient_task(
            "nedo_rundown_1s_reduced", compile_model(nedo), opt, repeat,
            f"the NEDO run-down on a reduced model (modes to {REDUCED_CUTOFF['nedo']:g} Hz)",
            _LAST["nedo_rundown_1s"],
        ),
        transient_task(
            "train6_drop_1s_reduced", compile_model(train), tt, repeat,
            f"the train drop on a reduced model (modes to {REDUCED_CUTOFF['train']:g} Hz)",
            _LAST["train6_drop_1s"],
        ),
        transient_task(
            "nedo_refined_transient_0.05s_reduced", fine, of, max(1, repeat // 2),
            f"NEDO --refine {REFINE_800} on a reduced model (modes to "
            f"{REDUCED_CUTOFF['nedo']:g} Hz)", _LAST["nedo_refined_transient_0.05s"],
        ),
    ]  # fmt: skip


def spindown_task(repeat: int) -> dict[str, Any]:
    """The spin-down deck shortened (6000 rpm, J 5e-4 kg m^2: stops in ~0.55 s), thinned
    output into memory: wall time per simulated second (< 1: faster than real time)."""
    import h5py

    from rotordrop_cli.results.stream import HistoryWriter

    deck = load_deck(SPINDOWN).deck
    model = compile_model(deck)
    sp = deck.analyses.transient.speed.model_copy(
        update={"start": 6000 * 3.141592653589793 / 30, "polar_inertia": 5e-4}
    )
    opt = deck.analyses.transient.model_copy(
        update={"t_end": 2.0, "speed": sp, "output_stride_after": None, "speed_tolerance": 0.01}
    )  # 1 %: the deck's 1e-3 would refactor ~3000 times on this 40x lighter rotor

    def run() -> Any:
        f = h5py.File("spindown.h5", "w", driver="core", backing_store=False)
        hist = HistoryWriter(f.create_group("h"), model.n_stations, len(model.aux_bearings), 0)
        return solve_transient(model, opt, hist, None, deck.assessment)

    cpu, wall, r = timed(run, max(1, repeat // 2), warm=False)
    with _LoopTimer() as lt:
        c0 = time.process_time()
        run()
        total = time.process_time() - c0
    return record(
        "nedo_spindown_short", model.n_dof, cpu, wall, steps=r.steps,
        us_per_step=1e6 * cpu / r.steps, loop_us_per_step=1e6 * lt.cpu / r.steps,
        setup_s=total - lt.cpu, factorizations=r.factorizations, simulated_s=r.t_reached,
        wall_per_simulated_s=wall / r.t_reached,
        note=f"NEDO spin-down 6000 -> 300 rpm (J 5e-4), status {r.status}, "
        f"{r.t_reached:.3g} s simulated, history in memory",
    )  # fmt: skip


def numba_cache_load() -> dict[str, Any]:
    """CPU and wall of the first transient call in a fresh process (cache warm): the load."""
    code = (
        "import json, time\n"
        "from rotordrop_cli.deck.loader import load_deck\n"
        "from rotordrop_cli.model.rotor import compile_model\n"
        "from rotordrop_cli.analyses.transient import solve_transient\n"
        f"d = load_deck({str(NEDO)!r}).deck\n"
        "m = compile_model(d)\n"
        "tr = d.analyses.transient\n"
        "tr = tr.model_copy(update={'t_end': 20 * tr.dt})\n"
        "c, w = time.process_time(), time.perf_counter()\n"
        "solve_transient(m, tr)\n"
        "print(json.dumps([time.process_time() - c, time.perf_counter() - w]))\n"
    )
    runs = []
    for _ in range(3):  # the first one compiles a stale cache
        res = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True
        )
        runs.append(json.loads(res.stdout.strip().splitlines()[-1]))
    cpu = statistics.median(r[0] for r in runs[1:])
    wall = statistics.median(r[1] for r in runs[1:])
    return record(
        "numba_cache_load", None, cpu, wall, note="first 20-step NEDO transient, fresh process"
    )


# ------------------------------------------------------------ eigen-solvers


def eigen_tasks(repeat: int) -> list[dict[str, Any]]:
    nedo = load_deck(NEDO).deck
    fine = compile_model(nedo, refine=REFINE_800)
    csm = nedo.analyses.critical_speed_map
    st = nedo.analyses.stability
    out = []
    cpu, wall, _ = timed(lambda: solve_critical_speed_map(fine, csm), repeat)
    out.append(
        record(
            "nedo_refined_critical_speed_map",
            fine.n_dof,
            cpu,
            wall,
            note=f"{csm.n_points} points x {csm.n_modes} modes, solver {csm.solver}",
        )
    )
    cpu, wall, res = timed(lambda: solve_stability(fine, st), repeat)
    out.append(
        record(
            "nedo_refined_campbell",
            fine.n_dof,
            cpu,
            wall,
            note=f"{len(st.speed_values())} speeds x {st.n_modes} modes, {res.solver}, "
            f"{res.n_states} states",
        )
    )
    return out


# ----------------------------------------------------------------- start-up


def _cli() -> list[str]:
    """The ``rotordrop`` console script as pip writes it, for the entry point pyproject.toml
    declares now (whatever the installed script was generated from)."""
    target = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    module, func = target["rotordrop"].split(":")
    code = f"import sys; from {module} import {func}; sys.argv[0] = 'rotordrop'; sys.exit({func}())"
    return [sys.executable, "-c", code]


def _child(args: list[str], repeat: int) -> tuple[float, float]:
    """Median CPU and wall seconds of ``repeat`` runs of ``args`` after one warm-up run.

    The children may write bytecode (``PYTHONDONTWRITEBYTECODE`` is dropped), as an
    installed package has it: the warm-up run writes it, the timed runs read it.
    """
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    subprocess.run(args, capture_output=True, check=True, env=env)
    cpu, wall = [], []
    for _ in range(repeat):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        w0 = time.perf_counter()
        subprocess.run(args, capture_output=True, check=True, env=env)
        wall.append(time.perf_counter() - w0)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu.append(r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime)
    return statistics.median(cpu), statistics.median(wall)


def startup(repeat: int) -> list[dict[str, Any]]:
    out = []
    # the floor of every command: the interpreter, then pydantic building the deck models
    for task, code, note in (
        ("startup_python", "pass", "python -c pass (interpreter and site)"),
        (
            "startup_deck_models",
            "import rotordrop_cli.deck.loader",
            "import of the deck loader: pydantic and the deck model classes (built on use)",
        ),
    ):
        cpu, wall = _child([sys.executable, "-c", code], repeat)
        out.append(record(task, None, cpu, wall, note=note))
    cpu, wall = _child([*_cli(), "validate", str(NEDO)], repeat)
    out.append(record("startup_validate", None, cpu, wall, note="rotordrop validate nedo.toml"))
    data = tomllib.loads(NEDO.read_text())
    data["analyses"] = {"static": data["analyses"]["static"]}
    with tempfile.TemporaryDirectory(prefix="rotordrop-bench-") as tmp:
        deck = Path(tmp) / "nedo_static.toml"
        deck.write_text(tomli_w.dumps(data))
        for task, extra in (
            ("startup_run_static", []),
            ("startup_run_static_no_plots", ["--no-plots"]),
        ):
            args = [*_cli(), "run", str(deck), "--out", str(Path(tmp) / task), *extra]
            cpu, wall = _child(args, repeat)
            note = "rotordrop run of NEDO with [analyses.static] only" + (
                " --no-plots" if extra else " (HDF5 + plots)"
            )
            out.append(record(task, None, cpu, wall, note=note))
    return out


# ------------------------------------------------------- per deck (as before)


def per_deck(path: Path, repeat: int) -> list[dict[str, Any]]:
    loaded = load_deck(path)
    deck = loaded.deck
    model = compile_model(deck)
    name = path.stem
    rows: list[tuple[str, Callable[[], object]]] = [
        ("load_validate", lambda: load_deck(path)),
        ("compile", lambda: compile_model(deck)),
    ]
    if deck.analyses.static is not None:
        rows.append(("static", lambda: solve_static(model, deck.analyses.static)))
    csm = deck.analyses.critical_speed_map or (
        CriticalSpeedMap() if (deck.bearings or deck.ambs) else None
    )
    if csm is not None:
        fifty = csm.model_copy(update={"n_points": 50})
        rows.append(("critical_speed_map_50", lambda: solve_critical_speed_map(model, fifty)))
    st, ur = deck.analyses.stability, deck.analyses.unbalance_response
    if st is not None:
        rows.append(("campbell", lambda: solve_stability(model, st)))
    if ur is not None:
        rows.append(("unbalance_response", lambda: solve_unbalance_response(model, ur)))
    out = []
    for label, fn in rows:
        cpu, wall, _ = timed(fn, repeat)
        out.append(record(f"{name}:{label}", model.n_dof, cpu, wall))
    return out


# -------------------------------------------------------------------- sweep


def sweep(repeat: int) -> list[dict[str, Any]]:
    sys.path.insert(0, str(HERE))
    import bench_sweep  # noqa: PLC0415 (a sibling script)

    from rotordrop_cli.sweep import plan_sweep, run_sweep

    plan = plan_sweep(NEDO, ["speed.start=10000:45000:12 rpm", "transient.t_end=0.2s"])
    with tempfile.TemporaryDirectory(prefix="rotordrop-bench-") as tmp:
        warm = plan_sweep(NEDO, ["speed.start=10000rpm", "transient.t_end=0.001s"])
        run_sweep(warm, Path(tmp), workers=0)
        run_sweep(warm, Path(tmp), workers=1, force=True)
    out = []
    for workers in (1, 2):
        runs = [bench_sweep.throughput(plan, workers) for _ in range(repeat)]
        wall = min(r[2] for r in runs)
        out.append(
            record(
                f"sweep_nedo_12x0.2s_{workers}_workers",
                None,
                None,
                wall,
                cases_per_min=max(r[0] for r in runs),
                cases_per_min_steady=max(r[1] for r in runs),
            )
        )
    out.append(
        record("machine_scaling_2_vs_1", None, None, None, ratio=bench_sweep.machine_scaling())
    )
    return out


# --------------------------------------------------------------- comparison


def previous(exclude: Path) -> Path | None:
    files = sorted(p for p in HERE.glob("results-*.json") if p.resolve() != exclude.resolve())
    return files[-1] if files else None


def compare(new: dict[str, Any], old: dict[str, Any], name: str) -> None:
    before = {RENAMED.get(r["task"], r["task"]): r for r in old["records"]}
    print(f"\ncompared with {name} (ratio new/old of the time; > 1 slower, '!' above {SLOWER}):")
    for r in new["records"]:
        o = before.get(r["task"])
        if o is None:
            continue
        parts = []
        for key in ("us_per_step", "loop_us_per_step", "cpu_s", "wall_s"):
            if r.get(key) and o.get(key):
                ratio = r[key] / o[key]
                flag = "!" if ratio > SLOWER else " "
                parts.append(f"{key} {ratio:5.2f}{flag}")
        for key in ("cases_per_min",):
            if r.get(key) and o.get(key):
                ratio = o[key] / r[key]
                parts.append(f"time/case {ratio:5.2f}{'!' if ratio > SLOWER else ' '}")
        if parts:
            print(f"  {r['task']:<44} {'  '.join(parts)}   (load {o['load']} -> {r['load']})")


def _print(recs: list[dict[str, Any]]) -> None:
    for r in recs:
        bits = []
        if r.get("us_per_step") is not None:
            bits.append(f"{r['us_per_step']:8.2f} us/step ({r['steps']} steps)")
        if r.get("loop_us_per_step") is not None:
            bits.append(f"loop {r['loop_us_per_step']:7.2f} us/step, rest {r['setup_s']:.3f} s")
        if r.get("cpu_s") is not None:
            bits.append(f"CPU {r['cpu_s']:8.3f} s")
        if r.get("wall_s") is not None:
            bits.append(f"wall {r['wall_s']:8.3f} s")
        if r.get("cases_per_min") is not None:
            bits.append(
                f"{r['cases_per_min']:.0f} cases/min ({r['cases_per_min_steady']:.0f} steady)"
            )
        if r.get("ratio") is not None:
            bits.append(f"{r['ratio']:.2f} x")
        dof = f"{r['dof']} DOF" if r.get("dof") else ""
        print(f"  {r['task']:<44} {dof:>9}  {'  '.join(bits)}  load {r['load']}", flush=True)


def spindown_30k_task() -> dict[str, Any]:
    """The whole 30000 rpm spin-down to rest with adaptive steps (decks/scenarios/
    nedo_spindown_30k_fast.toml), once, history in memory: CPU and wall time per simulated
    second (< 1: faster than real time; issue 16)."""
    import h5py

    from rotordrop_cli.results.stream import HistoryWriter

    deck = load_deck(SPINDOWN_FAST).deck
    model = compile_model(deck)
    opt = deck.analyses.transient

    def run() -> Any:
        f = h5py.File("spindown30k.h5", "w", driver="core", backing_store=False)
        hist = HistoryWriter(f.create_group("h"), model.n_stations, len(model.aux_bearings), 0)
        return solve_transient(model, opt, hist, None, deck.assessment)

    cpu, wall, r = timed(run, 1, warm=False)
    return record(
        "nedo_spindown_30k_adaptive", model.n_dof, cpu, wall, steps=r.steps,
        us_per_step=1e6 * cpu / r.steps, simulated_s=r.t_reached,
        cpu_per_simulated_s=cpu / r.t_reached, wall_per_simulated_s=wall / r.t_reached,
        dt_changes=r.dt_changes,
        note=f"NEDO spin-down 30000 -> 300 rpm to rest, adaptive dt 1e-5..4e-5 s, status "
        f"{r.status}, {r.t_reached:.4g} s simulated, history in memory",
    )  # fmt: skip


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="median of N runs per task")
    ap.add_argument("--no-sweep", action="store_true", help="skip the sweep throughput")
    ap.add_argument("--no-decks", action="store_true", help="skip the per-deck analyses")
    ap.add_argument("--no-long", action="store_true", help="skip the whole 30000 rpm spin-down")
    ap.add_argument("--out", type=Path, default=None, help="JSON file to write")
    ap.add_argument(
        "--only",
        choices=ONLY,
        default=None,
        help="run one section (written to bench/only-<section>-*.json unless --out; "
        "compared with the last full results-*.json)",
    )
    args = ap.parse_args(argv)
    stamp = datetime.now().strftime("%Y-%m-%d-%H%M%S")
    default = f"only-{args.only}-{stamp}.json" if args.only else f"results-{stamp}.json"
    path = args.out or HERE / default
    records: list[dict[str, Any]] = []
    sections: list[tuple[str, Callable[[], list[dict[str, Any]]]]] = [
        ("numba cache load", lambda: [numba_cache_load()]),
        ("transients (solver only)", lambda: transients(args.repeat)),
        (
            f"NEDO refined to {REFINE_800}x ({REFINE_800 * 100 + 4} DOF)",
            lambda: eigen_tasks(args.repeat),
        ),
        ("start-up", lambda: startup(max(args.repeat, 5))),
    ]
    if not args.no_long:
        sections.insert(
            2, ("spin-down to rest (faster than real time?)", lambda: [spindown_30k_task()])
        )
    if not args.no_decks:
        decks = [*sorted((ROOT / "decks").glob("*.toml")), HERE / "amb30.toml"]
        sections.append(("per deck", lambda: [r for d in decks for r in per_deck(d, args.repeat)]))
    if not args.no_sweep:
        sections.append(("sweep throughput", lambda: sweep(max(1, args.repeat - 1))))
    if args.only:
        title = ONLY[args.only]
        sections = [s for s in sections if s[0].startswith(title)]
        if not sections:
            ap.error(f"--only {args.only}: that section is switched off by another option")
    t0 = time.perf_counter()
    with threadpool_limits(limits=1):
        for title, fn in sections:
            print(f"\n{title}:", flush=True)
            recs = fn()
            _print(recs)
            records += recs
    doc = {
        "date": datetime.now().isoformat(timespec="seconds"),
        "machine": {
            "cpus": os.cpu_count(),
            "platform": platform.platform(),
            "python": platform.python_version(),
        },
        "git": _git(),
        "bench_wall_s": round(time.perf_counter() - t0, 1),
        "records": records,
    }
    old = previous(path)
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(doc, indent=1) + "\n")
    tmp.replace(path)
    print(f"\nwrote {path} ({doc['bench_wall_s']} s)")
    if old is not None:
        compare(doc, json.loads(old.read_text()), old.name)


def _git() -> str | None:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=ROOT
        )
    except OSError:
        return None
    return out.stdout.strip() or None


if __name__ == "__main__":
    main()
