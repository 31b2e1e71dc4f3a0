"""Full-rate output rows around events in a thinned history (analyses/transient/event_rows.py).

Independent answers: the same run at the full output rate (``stride`` = ``output_stride``):
the thinned run's rows must be exactly its rows (same times, same values, bit for bit) at
every kept grid index, the kept set exactly "before the thinning time, every stride-th, in
a window"; the events are found again from the full-rate rows by a plain per-row loop (not
the module's vectorized code) and every one must lie inside a written window with its pre-
and post-trigger. The window logic is checked on synthetic arrays, including its
independence of how the rows are cut into flushes (what makes a resumed run identical).
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest

import rotordrop_cli as rd
from rotordrop_cli.analyses.transient import checkpoint
from rotordrop_cli.analyses.transient import event_rows as er
from rotordrop_cli.results.summary import format_summary, summarize
from tests.test_checkpoint import _datasets

DECKS = Path(__file__).resolve().parent / "decks"
DECK = DECKS / "event_rows.toml"
DT, OS, STRIDE = 1e-5, 5, 50  # the fixture deck's dt, output_stride, thinned stride
K_SWITCH, W = 800, 100  # thinning time 8 ms, event window 1 ms (grid steps)
CHANNELS = ("time", "speed", "displacement", "velocity", "normal_force", "force_x",
            "penetration", "contact", "race_speed")  # fmt: skip


def _deck(tmp_path: Path, name: str, extra: str = "", thin: str = "") -> Path:
    p = tmp_path / f"{name}.toml"
    table = f"output_stride_after = {{ {thin} }}\n" if thin else ""
    p.write_text(f'extends = "{DECK}"\n[analyses.transient]\n{table}{extra}')
    return p


def _run(tmp_path: Path, name: str, extra: str = "", thin: str = "", **kw: object):  # noqa: ANN202
    out = tmp_path / name / f"{name}.h5"
    res = rd.run(_deck(tmp_path, name, extra, thin), out, **kw)  # type: ignore[arg-type]
    return res, out


def _history(path: Path) -> dict[str, np.ndarray]:
    with h5py.File(path, "r") as f:
        g = f["transient/history"]
        h = {c: g[c][()] for c in CHANNELS}
        if "event_windows" in g:
            h["windows"] = g["event_windows"][()]
            h["reasons"] = g["event_window_reason"].asstr()[()]
            h["not_kept"] = int(g["event_windows"].attrs["events_not_kept"])
            h["budget_used"] = float(g["event_windows"].attrs["budget_used"])
    return h


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict:
    """The fixture deck thinned with event rows, and at the full output rate."""
    tmp = tmp_path_factory.mktemp("events")
    thin, p_thin = _run(tmp, "thin")
    full, p_full = _run(tmp, "full", thin=f'stride = {OS}, event_window = 0, time = "8 ms"')
    assert thin.transient.status == "ok" and "stopped" in thin.transient.message
    return {"thin": thin, "full": full, "h_thin": _history(p_thin), "h_full": _history(p_full)}


def _in_windows(t: np.ndarray, windows: np.ndarray) -> np.ndarray:
    k = np.rint(t / DT).astype(np.int64)
    kw = np.rint(windows / DT).astype(np.int64)
    return ((k[:, None] >= kw[None, :, 0]) & (k[:, None] <= kw[None, :, 1])).any(axis=1)


def _events_by_loop(h: dict, static: np.ndarray, force: float = 2.0) -> list[tuple[int, str]]:
    """Row by row: onsets after more than W of no contact, rises above force x static after
    more than W below it, forces above it and above every earlier one (peaks)."""
    t, n = h["time"], h["normal_force"]
    events = []
    for b in range(n.shape[1]):
        lim = force * static[b]
        last_contact = last_above = None
        prev = best = 0.0
        for i in range(len(t)):
            k, f = int(round(t[i] / DT)), float(n[i, b])
            if f > 0 and prev <= 0 and (last_contact is None or k - last_contact > W):
                events.append((k, "onset"))
            if f > lim and prev <= lim and (last_above is None or k - last_above > W):
                events.append((k, "force"))
            if f > lim and f > best:
                events.append((k, "peak"))
            last_contact = k if f > 0 else last_contact
            last_above = k if f > lim else last_above
            best, prev = max(best, f), f
    return sorted(events)


# ------------------------------------------------------------------------- the real run
def test_rows_are_the_full_rate_rows_in_windows_and_every_stride_th_outside(runs: dict) -> None:
    ht, hf = runs["h_thin"], runs["h_full"]
    t = ht["time"]
    assert np.all(np.diff(t) > 0)  # strictly time-ordered
    idx = np.searchsorted(hf["time"], t)
    np.testing.assert_array_equal(hf["time"][idx], t)  # a subset of the full-rate rows ...
    for c in CHANNELS:  # ... with the same values, bit for bit
        a, b = hf[c][idx], ht[c]
        assert a.dtype == b.dtype and np.array_equal(a, b), c
    # the kept set is exactly: before the thinning time, every stride-th, inside a window
    k = np.rint(hf["time"] / DT).astype(np.int64)
    expect = (k < K_SWITCH) | (k % STRIDE == 0) | _in_windows(hf["time"], ht["windows"])
    np.testing.assert_array_equal(hf["time"][expect], t)
    # outside the windows after the switch: exactly every stride-th step
    out = ~_in_windows(t, ht["windows"]) & (t >= K_SWITCH * DT)
    assert out.sum() > 10
    assert np.all(np.rint(t[out] / DT).astype(np.int64) % STRIDE == 0)
    after = K_SWITCH * DT - 1e-12
    assert (t > after).sum() < 0.7 * (hf["time"] > after).sum()  # it thins (the events are dense)


def test_windows_cover_every_event_with_pre_and_post_trigger(runs: dict) -> None:
    ht, hf = runs["h_thin"], runs["h_full"]
    r = runs["thin"].transient
    assert r.events_not_kept == 0 and ht["not_kept"] == 0
    events = [(k, why) for k, why in _events_by_loop(hf, r.static_load) if k + W >= K_SWITCH]
    assert {"onset", "force", "peak"} <= {why for _, why in events}  # every kind
    t_end = hf["time"][-1]
    kw = np.rint(ht["windows"] / DT).astype(np.int64)
    for k, why in events:
        lo, hi = max(k - W, K_SWITCH), min(k + W, int(round(t_end / DT)))
        inside = (kw[:, 0] <= lo) & (kw[:, 1] >= hi)
        assert inside.any(), (k * DT, why)
        assert why in ht["reasons"][np.flatnonzero(inside)[0]]
    # the start segment, the end of the run (the stop) at full rate
    assert ht["reasons"][0].startswith("start") and ht["windows"][0, 0] == 0.0
    assert "end" in ht["reasons"][-1]
    assert ht["windows"][-1, 1] == pytest.approx(r.t_reached, abs=1e-12)
    assert ht["windows"][-1, 0] <= r.t_reached - W * DT + 1e-12
    # the result record and the summary count them
    assert r.event_windows == len(ht["windows"]) >= 3
    s = rd.summarize(Path(runs["thin"].path))["transient"]
    assert s["event_windows"] == r.event_windows and s["events_not_kept"] == 0


def test_full_rate_statistics_do_not_change(runs: dict) -> None:
    a, b = runs["thin"].transient, runs["full"].transient
    for name in (
        "t_reached", "peak_force", "peak_time", "impulse", "episodes", "energy", "steps",
        "window_force_max", "envelope_force_max", "friction_impulse",
    ):  # fmt: skip
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_results_file_describes_the_segments(runs: dict) -> None:
    with h5py.File(runs["thin"].path, "r") as f:
        g = f["transient/history"]
        d = g["event_windows"]
        assert d.attrs["units"] == "s" and d.shape[1] == 2
        assert [str(x) for x in g["window_edge"].asstr()[()]] == ["start", "end"]
        assert len(g["event_window_reason"]) == d.shape[0]
        assert np.all(d[:, 1] >= d[:, 0]) and np.all(d[1:, 0] > d[:-1, 1])  # sorted, disjoint
        assert f["transient/event_windows"].attrs["units"] == "1"


def test_budget_limits_the_windows_and_counts_the_rest(tmp_path: Path) -> None:
    budget = 2e-3
    res, path = _run(tmp_path, "budget", thin='event_budget = "2 ms"')
    h, r = _history(path), res.transient
    assert r.events_not_kept > 0 and h["not_kept"] == r.events_not_kept
    assert h["budget_used"] <= budget + 1e-12
    # full-rate time after the switch in event windows (the final window is not budgeted)
    w = h["windows"]
    lo = np.maximum(w[:, 0], K_SWITCH * DT)
    ends = np.array(["end" in x for x in h["reasons"]])
    span = np.clip(w[:, 1] - lo, 0, None)
    span[ends] = np.clip(span[ends] - W * DT, 0, None)
    assert span.sum() <= budget + len(w) * DT
    text = format_summary(summarize(path))
    assert f"{r.events_not_kept} later events beyond the event budget thinned" in text


def test_a_scheduled_deck_event_gets_its_window(tmp_path: Path) -> None:
    """A load step at 15 ms (a known time, snapped to the grid) opens a window there."""
    step = 'loads = [{ station = 3, fy = "-50 N", time = "15.003 ms" }]\n'
    _, path = _run(tmp_path, "load", step)
    h = _history(path)
    kw = np.rint(h["windows"] / DT).astype(np.int64)
    at = np.flatnonzero((kw[:, 0] <= 1500 - W) & (kw[:, 1] >= 1500 + W))
    assert len(at) == 1 and "load_step" in h["reasons"][at[0]]
    assert sum("load_step" in r for r in h["reasons"]) == 1


def test_off_switch_gives_the_stride_rule_alone(runs: dict, tmp_path: Path) -> None:
    res, path = _run(tmp_path, "off", thin="event_window = 0")
    h, hf = _history(path), runs["h_full"]
    assert "windows" not in h and res.transient.event_windows == 0
    k = np.rint(hf["time"] / DT).astype(np.int64)
    expect = (k < K_SWITCH) | (k % STRIDE == 0)
    expect[-1] = True  # the stop row
    np.testing.assert_array_equal(h["time"], hf["time"][expect])
    np.testing.assert_array_equal(h["displacement"], hf["displacement"][expect])


def test_resumed_run_is_bit_identical(runs: dict, tmp_path: Path) -> None:
    """Checkpoints every 4 ms (refactorizations cut the coast-down into short chunks); Ctrl-C
    after 22 ms, resume: the same file as the uninterrupted run, and the same rows as the
    run without checkpoints (the held tail is saved in the checkpoint, not written early)."""
    deck = _deck(tmp_path, "ck", 'checkpoint_every = "4 ms"\n')
    ref, out = tmp_path / "ref" / "ck.h5", tmp_path / "int" / "ck.h5"
    r = rd.run(deck, ref)
    assert r.transient.factorizations > 5
    tails = []

    def stop(name: str, t: float, total: float) -> None:
        ck = checkpoint.checkpoint_paths(out)[0]
        if ck.exists():
            with h5py.File(ck, "r") as f:
                tails.append(len(f["event_rows"].get("tail_0", ())))
        if t > 0.022:
            raise KeyboardInterrupt

    first = rd.run(deck, out, on_progress=stop)
    assert first.transient.status == "interrupted"
    assert tails and max(tails) > 0  # a checkpoint held undecided rows
    assert rd.run(deck, out, resume=True).transient.status == "ok"
    da, db = _datasets(ref), _datasets(out)
    assert set(da) == set(db) and "transient/history/event_windows" in da
    for name in sorted(set(da) - {"transient/wall_time"}):
        x, y = da[name], db[name]
        assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), name
    h_ref, h_thin = _history(ref), runs["h_thin"]
    for c in (*CHANNELS, "windows", "reasons"):
        np.testing.assert_array_equal(h_ref[c], h_thin[c], err_msg=c)


# ---------------------------------------------------------------- the logic, synthetic
def _settings(**kw: object) -> er.Settings:
    base = dict(dt=1.0, k_switch=100, stride=50, window=10, budget=1000,
                force_limit=np.array([10.0, np.inf]))  # fmt: skip
    base.update(kw)
    return er.Settings(**base)  # type: ignore[arg-type]


def test_detect_onsets_force_rises_and_peaks() -> None:
    k = np.arange(0, 200, 5, dtype=np.int64)
    n = np.zeros((len(k), 2))
    n[4:6, 0] = 3.0  # contact at k 20-25: an onset (quiet since the start)
    n[8, 0] = 20.0  # k 40: 15 steps after the last contact (> 10): onset, force, peak
    n[9, 0] = 30.0  # k 45: still above: no new force event, but a new peak
    n[11, 0] = 1.0  # k 55: 10 steps after the last contact (not > 10): no onset
    n[12, 0] = 12.0  # k 60: above 10 again, 15 steps after the last row above: force
    n[13, 0] = 5.0
    n[14, 0] = 25.0  # k 70: above again only 10 steps after: no force (one oscillation)
    n[15, 0] = 40.0  # k 75: a new peak
    n[30:, 1] = 1e6  # bearing 2 has no force limit: only its onset
    ek, ef, tr = er.detect(k, n, er.Trackers.start(2), np.array([10.0, np.inf]), 10)
    assert ek.tolist() == [20, 40, 45, 60, 75, 150]
    assert ef.tolist() == [
        er.ONSET, er.ONSET | er.FORCE | er.PEAK, er.PEAK, er.FORCE, er.PEAK, er.ONSET,
    ]  # fmt: skip
    assert tr.normal.tolist() == [0.0, 1e6] and tr.last_contact.tolist() == [75, 195]
    assert tr.last_above.tolist() == [75, er.NEVER] and tr.peak.tolist() == [40.0, 1e6]


def test_detect_is_the_same_in_pieces() -> None:
    rng = np.random.default_rng(1)
    k = np.cumsum(rng.choice([1, 2, 4, 8], 400)).astype(np.int64)  # rows 1-8 steps apart
    n = np.where(rng.random((400, 2)) < 0.3, rng.random((400, 2)) * 30, 0.0)
    lim = np.array([10.0, 20.0])
    whole = er.detect(k, n, er.Trackers.start(2), lim, 6)
    every = int(np.bitwise_or.reduce(whole[1]))
    assert every & er.ONSET and every & er.FORCE and every & er.PEAK
    tr, ks, fs = er.Trackers.start(2), [], []
    for a, b in ((0, 1), (1, 57), (57, 58), (58, 300), (300, 400)):
        ek, ef, tr = er.detect(k[a:b], n[a:b], tr, lim, 6)
        ks.append(ek)
        fs.append(ef)
    np.testing.assert_array_equal(np.concatenate(ks), whole[0])
    np.testing.assert_array_equal(np.concatenate(fs), whole[1])
    for x, y in zip(tr, whole[2], strict=True):
        np.testing.assert_array_equal(x, y)


def test_windows_merge_and_skip_the_start() -> None:
    s = _settings()
    start = np.array([[0, 99, er.START]], dtype=np.int64)
    ev = np.array([50, 95, 200, 205, 400, 600], dtype=np.int64)
    fl = np.array([er.ONSET, er.FORCE, er.ONSET, er.FORCE, er.ONSET, er.END])
    w, used, lost = er.add_windows(start, 0, 0, ev, fl, s)
    # 50: inside the start (not listed); 95: merges with it (points 100-105); 200 and 205:
    # one window 190-215; 400: 390-410; the END window is the last w only: 590-600
    assert w.tolist() == [
        [0, 105, er.START | er.FORCE],
        [190, 215, er.ONSET | er.FORCE],
        [390, 410, er.ONSET],
        [590, 600, er.END],
    ]
    assert used == 6 + 26 + 21 and lost == 0  # the END window is not budgeted


def test_budget_is_never_exceeded_and_peaks_have_a_reserve() -> None:
    s = _settings(budget=60)  # other events stop at 30 points, peaks may use all 60
    start = np.array([[0, 99, er.START]], dtype=np.int64)
    ev = np.array([95, 200, 205, 300, 400, 500, 600], dtype=np.int64)
    fl = np.array([er.FORCE, er.ONSET, er.FORCE, er.FORCE, er.PEAK, er.PEAK, er.END])
    w, used, lost = er.add_windows(start, 0, 0, ev, fl, s)
    # 95: points 100-105 (6); 200: 190-210 (21, 27 in all); 205 would add 211-215 (32 > 30)
    # and 300 21 more: both counted, not kept; the peak at 400 fits in the reserve (48), the
    # one at 500 not (69 > 60); the END window 590-600 is outside the budget
    assert w.tolist() == [
        [0, 105, er.START | er.FORCE],
        [190, 210, er.ONSET],
        [390, 410, er.PEAK],
        [590, 600, er.END],
    ]
    assert used == 48 and lost == 3 and er.PEAK_RESERVE == 0.5


def test_keep_mask_uses_the_grid_index() -> None:
    s = _settings()
    w = np.array([[0, 99, er.START], [190, 215, er.ONSET]], dtype=np.int64)
    k = np.array([40, 99, 100, 150, 189, 190, 215, 216, 250, 251], dtype=np.int64)
    assert er.keep_mask(k, w, s).tolist() == [1, 1, 1, 1, 0, 1, 1, 0, 1, 0]


def _synthetic_rows(n: int, seed: int = 2) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    k = 3 * np.arange(n) + np.cumsum(rng.choice([0, 1], n))  # uneven spacing
    t = k * 1e-5
    aux = np.zeros((n, 2, 8))
    bursts = rng.random(n) < 0.05
    aux[:, 0, er.AUX_N] = np.where(np.convolve(bursts, np.ones(4), "same") > 0, 50.0, 0.0)
    return (t, t * 7.0, rng.random((n, 3, 2)), rng.random((n, 3, 2)), aux, np.zeros((n, 0, 5)))


@pytest.mark.parametrize("cuts", [(), (1, 2, 3, 500, 501), tuple(range(7, 2000, 97))])
def test_streaming_is_independent_of_the_flushes_and_checkpoints(cuts: tuple) -> None:
    s = _settings(dt=1e-5, k_switch=300, stride=40, window=25, budget=400,
                  force_limit=np.array([40.0, np.inf]))  # fmt: skip
    rows = _synthetic_rows(2000)
    ref = er.EventRows(s, 2)
    whole = ref.push(rows, final=True)
    ev, out = er.EventRows(s, 2), []
    for i, (a, b) in enumerate(zip((0, *cuts), (*cuts, 2000), strict=True)):
        got = ev.push(tuple(r[a:b] for r in rows), final=b == 2000)
        out += [] if got is None else [got]
        if i % 2:  # a checkpoint: the state and held tail to arrays and into a new object
            saved = {k: v.copy() for k, v in ev.to_arrays().items()}
            ev = er.EventRows(s, 2)
            ev.load_arrays(saved)
    got_all = tuple(np.concatenate(c) for c in zip(*out, strict=True))
    assert whole is not None
    for a, b in zip(whole, got_all, strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(ref.windows, ev.windows)
    assert np.all(np.diff(got_all[0]) > 0)
    # the kept rows are the rule's, computed once on all the rows
    k = er.grid_index(rows[0], s.dt)
    np.testing.assert_array_equal(got_all[0], rows[0][er.keep_mask(k, ref.windows, s)])
    assert ref.not_kept > 0 and ref.used <= s.budget
