"""Per-component profile of the implicit drop-transient step (``python bench/profile_step.py``).

For each task (the transients of ``bench/bench.py``) it runs the transient once with the
chunk kernel, the operator builds and the drop-assessment set-up timed from outside
(CPU seconds), keeps the kernels' operands of the last chunk, and then times every
component of a step on that end state in compiled loops (microseconds per call, CPU
time): the whole chunk, the step alone, the state backup, the energy audit, the per-step
record (statistics, peaks, divergence) and, inside the step, the load response, the
fused sparse product, the banded solve, the dense Newton-DOF update, the contact forces
(as many evaluations as the run made per step) and the controller products. "newton + rest"
is the step minus the parts timed inside it; "corrector pass" is the step minus the same
step without the fixed-point pass of the speed/support correction (``Settings.corrector``
= 0; zero while the speed is constant).
Timings are never asserted in tests; the machine is shared, read the load printed.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit
from threadpoolctl import threadpool_limits

from rotordrop_cli.analyses.transient import driver, drop_setup, solve_transient
from rotordrop_cli.deck.loader import load_deck
from rotordrop_cli.deck.transient import Reduction
from rotordrop_cli.kernels import drop_stats as dsk
from rotordrop_cli.kernels import stepper as sk
from rotordrop_cli.kernels.auxiliary import aux_forces
from rotordrop_cli.kernels.energy import energy_step
from rotordrop_cli.kernels.forcing import load_response
from rotordrop_cli.kernels.linalg import (
    band3_matvec_add,
    band_solve_ordered,
    dense3_matvec_add,
    dense_solve_ordered,
)
from rotordrop_cli.kernels.newmark import implicit_chunk, implicit_step
from rotordrop_cli.kernels.state import (
    AUX_FX,
    AUX_FY,
    AUX_N,
    AUX_RACE,
    AUX_T,
    AUX_VT,
    copy_into,
    record_step,
)
from rotordrop_cli.model.rotor import compile_model

ROOT = Path(__file__).resolve().parent.parent
NEDO = ROOT / "decks" / "nedo.toml"
TRAIN = ROOT / "decks" / "train6.toml"
SPINDOWN = ROOT / "decks" / "scenarios" / "nedo_spindown.toml"


# ---------------------------------------------------------------- compiled timing loops
@njit
def _loop_chunk(st, bk, wk, op, ctl, ld, sp, aux, ambs, s, sch, cfg, n, out, acc, cnt, en, ds):  # noqa: ANN001, ANN202
    return implicit_chunk(
        st, bk, wk, op, ctl, ld, sp, aux, ambs, s, sch, cfg, n, out, acc, cnt, en, ds
    )


@njit
def _loop_step(st, wk, op, ctl, ld, sp, aux, ambs, s, sch, cfg, n, cnt):  # noqa: ANN001, ANN202
    for _ in range(n):
        implicit_step(st, wk, op, ctl, ld, sp, aux, ambs, s, sch, cfg, st.t[0] + cfg.dt, cnt)


@njit
def _loop_copy(st, bk, n):  # noqa: ANN001, ANN202
    for _ in range(n):
        copy_into(st, bk)


@njit
def _loop_energy(bk, st, en, ld, aux, wk, acc, n):  # noqa: ANN001, ANN202
    for _ in range(n):
        energy_step(bk, st, en, ld, aux, wk, acc)


@njit
def _loop_record(st, acc, cnt, out, aux, s, info, amb_info, dt, div, ds, n):  # noqa: ANN001, ANN202
    for _ in range(n):
        record_step(st, acc, cnt, out, aux, s, info, amb_info, dt, div, False, True, ds)


@njit
def _loop_stats(ds, st, s, aux, info, dt, n):  # noqa: ANN001, ANN202
    for _ in range(n):
        dsk.update(
            ds, st.t[0], st.phi[0], st.omega[0], st.q, st.v, s, aux, info[:, AUX_FX],
            info[:, AUX_FY], info[:, AUX_N], info[:, AUX_T], info[:, AUX_VT], info[:, AUX_RACE],
            dt,
        )  # fmt: skip


@njit
def _loop_loads(ld, t, w, wd, phi, out, n):  # noqa: ANN001, ANN202
    for _ in range(n):
        load_response(ld, t, w, wd, phi, out)


@njit
def _loop_fused(A, x, y, z, out, n):  # noqa: ANN001, ANN202
    for _ in range(n):
        band3_matvec_add(A, x, y, z, True, out)


@njit
def _loop_band(band, rhs, x, work, n):  # noqa: ANN001, ANN202
    for _ in range(n):
        for i in range(rhs.shape[0]):
            work[i] = rhs[i]
        band_solve_ordered(band, work, x)


@njit
def _loop_dense_fused(Dt, x, y, z, out, n):  # noqa: ANN001, ANN202
    for _ in range(n):
        dense3_matvec_add(Dt, x, y, z, True, out)


@njit
def _loop_dense_solve(inv_t, perm, rhs, x, work, n):  # noqa: ANN001, ANN202
    for _ in range(n):
        dense_solve_ordered(inv_t, perm, rhs, x, work, False)


@njit
def _loop_aux(aux, s, st, wk, n):  # noqa: ANN001, ANN202
    u, vs, fs = wk.u, wk.vs, wk.fs
    for i in range(s.shape[0]):
        u[i] = st.q[s[i]]
        vs[i] = st.v[s[i]]
    for _ in range(n):
        aux_forces(
            aux, u, vs, st.omega[0], st.race_w, fs, wk.jq, wk.jv, wk.jr, wk.dtf, wk.info,
            wk.jac24,
        )  # fmt: skip


@njit
def _loop_dense(A, x, out, n):  # noqa: ANN001, ANN202
    """out += A^T x over its rows (the Newton-DOF update q += sum_j f_j HsT[j])."""
    for _ in range(n):
        for j in range(A.shape[0]):
            fj = x[j]
            for i in range(A.shape[1]):
                out[i] += fj * A[j, i]


@njit
def _loop_matvec(A, x, out, n):  # noqa: ANN001, ANN202
    for _ in range(n):
        for i in range(A.shape[0]):
            s = 0.0
            for j in range(A.shape[1]):
                s += A[i, j] * x[j]
            out[i] += s


def _clone(rec: Any) -> Any:
    """A deep copy of a layout record (one flat buffer, named views)."""
    buf = rec.buf.copy()
    views, start = [], 0
    for f in rec._fields[1:]:
        a = getattr(rec, f)
        views.append(buf[start : start + a.size].reshape(a.shape))
        start += a.size
    return type(rec)(buf, *views)


def _clone_tuple(t: Any) -> Any:
    return type(t)(*[a.copy() if isinstance(a, np.ndarray) else a for a in t])


def _us(fn: Callable[[int], Any], n: int) -> float:
    fn(1)  # compile
    best = math.inf
    for _ in range(5):
        c = time.process_time()
        fn(n)
        best = min(best, time.process_time() - c)
    return 1e6 * best / n


# ---------------------------------------------------------------- one task
def profile(name: str, model: Any, opt: Any, hist: Any = None, asmt: Any = None) -> dict:
    """Run the task with the outside timers on, then time the components on its end state."""
    timers = {"chunk": 0.0, "operators": 0.0, "drop_setup": 0.0, "flush": 0.0}
    captured: dict[str, Any] = {}
    chunk0, ops0, prep0, flush0 = sk.implicit_chunk, driver._operators, drop_setup.prepare, None

    def chunk(*a: Any) -> int:
        captured["args"] = a
        c = time.process_time()
        r = chunk0(*a)
        timers["chunk"] += time.process_time() - c
        return r

    def timed(key: str, fn: Callable) -> Callable:
        def wrap(*a: Any, **k: Any) -> Any:
            c = time.process_time()
            r = fn(*a, **k)
            timers[key] += time.process_time() - c
            return r

        return wrap

    flush0 = driver._Run.flush
    sk.implicit_chunk = chunk
    driver._operators = timed("operators", ops0)
    drop_setup.prepare = timed("drop_setup", prep0)
    driver._Run.flush = timed("flush", flush0)
    try:
        c = time.process_time()
        r = solve_transient(model, opt, hist, None, asmt)
        total = time.process_time() - c
    finally:
        sk.implicit_chunk, driver._operators, drop_setup.prepare = chunk0, ops0, prep0
        driver._Run.flush = flush0
    (st, bk, wk, op, ctl, ld, sp, aux, ambs, s, sch, cfg, _, out, acc, cnt, en, ds) = captured[
        "args"
    ]
    cfg = cfg._replace(speed_tol=1e30, stride=0, k0=0, t_base=float(st.t[0]), stop_speed=0.0)
    n = 2000 if model.n_dof < 400 else 500
    # contact forces per step: one per Newton iterate (all passes); Newmark keeps the
    # converged iterate's forces, Wilson evaluates them once more at t + dt
    again = 0.0 if sch.theta == 1.0 else 1.0
    per_step = r.newton_iterations / max(r.steps, 1) + again if len(s) else 0.0
    res: dict[str, float] = {}
    dense = op.inv_t.shape[0] > 0
    rows = [
        ("chunk (steps + audit + record)", lambda k: _loop_chunk(
            _clone(st), _clone(bk), wk, op, ctl, ld, sp, aux.copy(), ambs, s, sch, cfg, k, out,
            _clone(acc), _clone(cnt), en, _clone_tuple(ds))),
        ("  implicit_step", lambda k: _loop_step(
            _clone(st), wk, op, ctl, ld, sp, aux.copy(), ambs, s, sch, cfg, k, _clone(cnt))),
        ("  implicit_step without the corrector pass", lambda k: _loop_step(
            _clone(st), wk, op, ctl, ld, sp, aux.copy(), ambs, s, sch,
            cfg._replace(corrector=0), k, _clone(cnt))),
        ("  state backup copy_into", lambda k: _loop_copy(st, _clone(bk), k)),
        ("  energy_step", lambda k: _loop_energy(bk, _clone(st), en, ld, aux, wk, _clone(acc), k)),
        ("  record_step (row off)", lambda k: _loop_record(
            _clone(st), _clone(acc), _clone(cnt), out, aux.copy(), s, wk.info, wk.amb_info,
            cfg.dt, cfg.div, _clone_tuple(ds), k)),
        ("    drop_stats.update", lambda k: _loop_stats(
            _clone_tuple(ds), st, s, aux.copy(), wk.info, cfg.dt, k)),
        ("  step: load_response", lambda k: _loop_loads(
            ld, float(st.t[0]), float(st.omega[0]), 0.0, float(st.phi[0]), wk.rhs.copy(), k)),
        ("  step: fused M/C/G product", lambda k: _loop_fused(
            op.MCG, st.q, st.v, st.a, wk.rhs.copy(), k)) if not dense else
        ("  step: dense M/C/G product", lambda k: _loop_dense_fused(
            op.Dt, st.q, st.v, st.a, wk.rhs.copy(), k)),
        ("  step: band_solve", lambda k: _loop_band(
            op.band, wk.rhs.copy(), wk.ql.copy(), wk.band.copy(), k)) if not dense else
        ("  step: dense solve (inverse)", lambda k: _loop_dense_solve(
            op.inv_t, op.band.perm, wk.rhs.copy(), wk.ql.copy(), wk.band.copy(), k)),
        ("  step: Newton-DOF update (HsT)", lambda k: _loop_dense(
            op.HsT, st.f, wk.tmp.copy(), k)),
        (f"  step: aux_forces (x{per_step:.2f} per step)", lambda k: _loop_aux(
            aux.copy(), s, st, wk, max(1, round(per_step * k)))),
    ]  # fmt: skip
    if op.Zq.shape[0]:
        rows.append(("  step: controller Zq, Ev, Eq, A", lambda k: (
            _loop_matvec(op.Zq, st.q, wk.z0.copy(), 2 * k),
            _loop_matvec(ctl.Ev, st.q, wk.z0.copy(), 2 * k),
            _loop_matvec(ctl.Eq, st.q, wk.z0.copy(), k))))  # fmt: skip
    for label, fn in rows:
        res[label] = _us(fn, n)
    inside = sum(v for k, v in res.items() if k.startswith("  step:"))
    res["  step: newton + rest (difference)"] = res["  implicit_step"] - inside
    res["  corrector pass (difference)"] = (
        res["  implicit_step"] - res["  implicit_step without the corrector pass"]
    )
    band_w = (op.band.lu.shape[1] - 1) // 2
    print(
        f"\n{name}: {model.n_dof} DOF, {r.steps} steps, status {r.status}, "
        f"{r.factorizations} factorizations, {r.newton_iterations / max(r.steps, 1):.2f} Newton "
        f"it./step, band half-width {band_w}, diagonals used {op.MCG.diags.shape[0]}, "
        f"m {len(s)}, nz {op.Zq.shape[0]}"
    )
    print(
        f"  run: total CPU {total:.3f} s = {1e6 * total / r.steps:.2f} us/step; chunks "
        f"{timers['chunk']:.3f} s ({1e6 * timers['chunk'] / r.steps:.2f} us/step), operators "
        f"{timers['operators']:.3f} s, drop set-up {timers['drop_setup']:.3f} s, output flush "
        f"{timers['flush']:.3f} s, rest {total - sum(timers.values()):.3f} s"
    )
    for label, us in res.items():
        print(f"  {label:<40} {us:9.2f} us")
    return {"total": total, **timers, **res}


def tasks(which: set[str]) -> None:
    nedo = load_deck(NEDO).deck
    model = compile_model(nedo)
    tr = nedo.analyses.transient
    solve_transient(model, tr.model_copy(update={"t_end": 20 * tr.dt}))  # numba loaded
    if "nedo" in which:
        profile("nedo_rundown_1s", model, tr.model_copy(update={"t_end": 1.0, "dt": 1e-5}))
    from bench import REDUCED_CUTOFF  # the cut-offs of make bench's reduced tasks

    red = {"reduction": Reduction(cutoff=REDUCED_CUTOFF["nedo"])}  # README "Reduced model"
    if "nedo_reduced" in which:
        opt = tr.model_copy(update={"t_end": 1.0, "dt": 1e-5, **red})
        profile("nedo_rundown_1s_reduced", model, opt)
    if "train_reduced" in which:
        train = load_deck(TRAIN).deck
        cut = {"reduction": Reduction(cutoff=REDUCED_CUTOFF["train"])}
        tt = train.analyses.transient.model_copy(update={"t_end": 1.0, "dt": 1e-5, **cut})
        profile("train6_drop_1s_reduced", compile_model(train), tt)
    if "refined_reduced" in which:
        opt = tr.model_copy(update={"t_end": 0.05, "dt": 1e-5, **red})
        profile("nedo_refined_transient_0.05s_reduced", compile_model(nedo, refine=8), opt)
    if "train" in which:
        train = load_deck(TRAIN).deck
        tt = train.analyses.transient.model_copy(update={"t_end": 1.0, "dt": 1e-5})
        profile("train6_drop_1s", compile_model(train), tt)
    if "refined" in which:
        fine = compile_model(nedo, refine=8)
        opt = tr.model_copy(update={"t_end": 0.05, "dt": 1e-5})
        profile("nedo_refined_transient_0.05s", fine, opt)
    if "spindown" in which:
        import h5py

        from rotordrop_cli.results.stream import HistoryWriter

        deck = load_deck(SPINDOWN).deck
        m2 = compile_model(deck)
        sp = deck.analyses.transient.speed.model_copy(
            update={"start": 6000 * math.pi / 30, "polar_inertia": 5e-4}
        )
        opt = deck.analyses.transient.model_copy(
            update={"t_end": 2.0, "speed": sp, "output_stride_after": None}
        )
        f = h5py.File("spindown.h5", "w", driver="core", backing_store=False)
        hist = HistoryWriter(f.create_group("h"), m2.n_stations, len(m2.aux_bearings), 0)
        profile("nedo_spindown_short", m2, opt, hist, deck.assessment)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("tasks", nargs="*", default=["nedo", "train", "refined", "spindown"])
    args = ap.parse_args(argv)
    print(f"load {os.getloadavg()[0]:.2f} (1 min), CPU times, best of 5", flush=True)
    with threadpool_limits(limits=1):
        tasks(set(args.tasks))
    print(f"load {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    sys.exit(main())
