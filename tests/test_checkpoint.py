"""Checkpoints and resume (analyses/transient/checkpoint.py, README "Checkpoints and resume").

The independent answer is the uninterrupted run: a run stopped after a checkpoint (Ctrl-C
in-process, SIGKILL of the CLI) and resumed must give the same results file bit for bit
(every dataset: history, summary, verdict, energy audit), except the wall time and the
creation date.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

import rotordrop_cli as rd
from rotordrop_cli.analyses.transient import checkpoint, driver
from rotordrop_cli.analyses.transient.checkpoint import CheckpointError
from rotordrop_cli.cli import app
from rotordrop_cli.deck import DeckError, load_deck
from rotordrop_cli.kernels import stepper as sk
from rotordrop_cli.results.stream import HistoryWriter

ROOT = Path(__file__).resolve().parent.parent
NEDO = ROOT / "decks" / "nedo.toml"
TR_DROP = ROOT / "tests" / "decks" / "tr_drop.toml"
#: a short NEDO drop: the 30000 -> 10000 rpm run-down refactorizes every ~0.03 s, the
#: thermal network runs, the output stride changes at 0.08 s; checkpoints every 0.04 s
NEDO_SHORT = f"""extends = "{NEDO}"
[analyses.transient]
t_end = "0.15 s"
checkpoint_every = "0.04 s"
output_stride_after = {{ time = "0.08 s", stride = 50 }}
"""
#: not compared: the wall time of the solver and the file's creation date
VOLATILE = {"transient/wall_time"}
cli = CliRunner()


def _datasets(path: Path) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}

    def keep(name: str, obj: object) -> None:
        if isinstance(obj, h5py.Dataset):
            out[name] = np.asarray(obj[()])

    with h5py.File(path, "r") as f:
        f.visititems(keep)
        attrs = {k: v for k, v in f.attrs.items() if k != "created"}
    out.update({f"@{k}": np.asarray(v) for k, v in attrs.items()})
    return out


def assert_same_results(a: Path, b: Path) -> None:
    """Every dataset and root attribute of two results files equal bit for bit."""
    da, db = _datasets(a), _datasets(b)
    assert set(da) == set(db), set(da) ^ set(db)
    assert "transient/history/time" in da and len(da["transient/history/time"]) > 100
    for name in sorted(set(da) - VOLATILE):
        x, y = da[name], db[name]
        nan = x.dtype.kind == "f"
        assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=nan), name


def _stop_after(t_stop: float):  # noqa: ANN202
    """A progress callback that presses Ctrl-C once the run passes t_stop."""

    def progress(name: str, t: float, total: float) -> None:
        if t > t_stop:
            raise KeyboardInterrupt

    return progress


def _saved(results: Path) -> dict[str, float]:
    with h5py.File(checkpoint.checkpoint_paths(results)[0], "r") as f:
        return {k: float(f.attrs[k]) for k in checkpoint.BOOKKEEPING}


def _interrupt_and_resume(deck: Path, out: Path, t_stop: float, **sets: str) -> dict:
    loaded = rd.load_deck(deck, set=sets or None)
    first = rd.run(loaded, out, on_progress=_stop_after(t_stop))
    assert first.transient.status == "interrupted"
    saved = _saved(out)
    assert 0 < saved["t"] <= t_stop
    rd.run(loaded, out, resume=True)
    assert sorted(p.name for p in out.parent.iterdir()) == [out.name]  # checkpoint removed
    return saved


@pytest.fixture(scope="module")
def nedo(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """(deck, results of the uninterrupted run)."""
    folder = tmp_path_factory.mktemp("nedo")
    deck = folder / "nedo_short.toml"
    deck.write_text(NEDO_SHORT)
    ref = folder / "ref" / "nedo_short.h5"
    res = rd.run(deck, ref)
    assert res.transient.status == "ok" and res.transient.factorizations > 3
    assert not checkpoint.checkpoint_paths(ref)[0].exists()  # removed when the run ended
    return deck, ref


# --------------------------------------------------------------------------- (a) in-process
def test_nedo_drop_interrupted_and_resumed_is_bit_identical(
    nedo: tuple[Path, Path], tmp_path: Path
) -> None:
    deck, ref = nedo
    out = tmp_path / "nedo_short.h5"
    saved = _interrupt_and_resume(deck, out, 0.07)
    assert saved["t"] == pytest.approx(0.04, abs=0.021)  # the first checkpoint, a chunk later
    assert saved["factorizations"] >= 2
    assert_same_results(ref, out)


@pytest.mark.parametrize(
    ("t_stop", "phase", "extra"),
    [
        (0.01, 0, {}),  # the checkpoint at the end of the pre-drop phase (AMBs powered)
        (0.03, 1, {"analyses.transient.t_end": "60 ms"}),  # inside the drop phase
        (0.03, 1, {"analyses.transient.t_end": "60 ms", "analyses.transient.method": "rk4"}),
    ],
    ids=["phase-boundary", "after-drop", "rk4"],
)
def test_small_drop_resumed_in_either_phase(
    tmp_path: Path, t_stop: float, phase: int, extra: dict
) -> None:
    every = {"analyses.transient.checkpoint_every": "1 ms" if phase == 0 else "10 ms"}
    sets = {**every, **extra}
    ref = tmp_path / "ref" / "tr.h5"
    assert rd.run(rd.load_deck(TR_DROP, set=sets), ref).transient.status == "ok"
    out = tmp_path / "run" / "tr.h5"
    saved = _interrupt_and_resume(TR_DROP, out, t_stop, **sets)
    assert saved["phase"] == phase
    assert_same_results(ref, out)


SPEED_TABLE_BEARING = """
[[bearings]]
name = "squeeze film"
station = 3
speeds = ["0 rpm", "20000 rpm"]
kxx = ["1e5 N/m", "1e6 N/m"]
kyy = ["1e5 N/m", "1e6 N/m"]
cxx = 200.0
cyy = 200.0
"""


def test_speed_dependent_bearing_on_a_fast_rundown(tmp_path: Path) -> None:
    """A bearing with a speed table on a 19000 -> 9000 rpm ramp over 60 ms: the linear
    system is rebuilt at every refactorization (dozens), resumed after the drop."""
    text = TR_DROP.read_text().replace('t_end = "30 ms"', 't_end = "60 ms"')
    text = text.replace(
        'speed = { kind = "constant", speed = "19000 rpm" }',
        'speed = { kind = "linear", start = "19000 rpm", end = "9000 rpm", duration = "60 ms" }',
    )
    deck = tmp_path / "tab.toml"
    deck.write_text(text + 'checkpoint_every = "10 ms"\n' + SPEED_TABLE_BEARING)
    ref = tmp_path / "ref" / "tab.h5"
    assert rd.run(deck, ref).transient.factorizations > 20
    out = tmp_path / "run" / "tab.h5"
    saved = _interrupt_and_resume(deck, out, 0.03)
    assert saved["phase"] == 1 and saved["factorizations"] > 10
    assert_same_results(ref, out)


def test_force_current_ambs_with_power_events_around_the_checkpoint(tmp_path: Path) -> None:
    """Coil currents, the AMB event index and the controller states: one axis loses power
    before the checkpoint (30 ms), a whole AMB after it (60 ms), a load step at 50 ms."""
    fc = ROOT / "tests" / "decks" / "fc_rotor.toml"
    text = fc.read_text().replace('t_end = "0.2 s"', 't_end = "80 ms"')
    events = (
        'amb_events = [{ time = "30 ms", amb = "A", action = "power_off", axis = "x" }, '
        '{ time = "60 ms", amb = "B", action = "power_off" }]\n'
    )
    deck = tmp_path / "fc.toml"
    deck.write_text(text + events + 'checkpoint_every = "20 ms"\n')
    ref = tmp_path / "ref" / "fc.h5"
    assert rd.run(deck, ref).transient.status == "ok"
    out = tmp_path / "run" / "fc.h5"
    saved = _interrupt_and_resume(deck, out, 0.05)
    assert saved["t"] == pytest.approx(0.04)
    assert_same_results(ref, out)
    with h5py.File(out, "r") as f:  # the AMB channels were among the compared datasets
        assert "amb_current_1" in f["transient/history"]


def test_resumed_run_interrupted_again_and_resumed(tmp_path: Path) -> None:
    """Two interruptions: the second checkpoint is written by the resumed run (its own
    history segment after the first run's), the second resume continues from it."""
    sets = {"analyses.transient.checkpoint_every": "10 ms", "analyses.transient.t_end": "60 ms"}
    loaded = rd.load_deck(TR_DROP, set=sets)
    ref = tmp_path / "ref" / "tr.h5"
    assert rd.run(loaded, ref).transient.status == "ok"
    out = tmp_path / "run" / "tr.h5"
    assert rd.run(loaded, out, on_progress=_stop_after(0.03)).transient.status == "interrupted"
    assert _saved(out)["t"] == pytest.approx(0.022)
    again = rd.run(loaded, out, on_progress=_stop_after(0.045), resume=True)
    assert again.transient.status == "interrupted"
    assert _saved(out)["t"] == pytest.approx(0.042)
    segments = sorted((out.parent / "tr.checkpoint-history").iterdir())
    assert len(segments) == 2 and segments[0].name.split("-")[2] != segments[1].name.split("-")[2]
    assert rd.run(loaded, out, resume=True).transient.status == "ok"
    assert_same_results(ref, out)


def test_halved_steps_before_and_after_the_checkpoint(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Steps forced to fail (Newton gets no iteration) are halved before and after the
    checkpoint: the halvings, the half-step factorizations in the cache and the counters
    continue exactly."""
    real = sk.implicit_chunk
    forced: set[int] = set()

    def chunk(*args):  # noqa: ANN002, ANN202
        cfg = args[11]
        if cfg.stride > 0 and cfg.k0 in forced:
            forced.discard(cfg.k0)
            return real(*args[:11], cfg._replace(max_iter=0), *args[12:])
        return real(*args)

    monkeypatch.setattr(sk, "implicit_chunk", chunk)
    monkeypatch.setattr(driver, "CHUNK", 100)
    sets = {"analyses.transient.checkpoint_every": "2 ms", "analyses.transient.t_end": "12 ms"}
    loaded = rd.load_deck(TR_DROP, set=sets)
    forced |= {300, 901}
    ref = tmp_path / "ref" / "tr.h5"
    r = rd.run(loaded, ref).transient
    assert r.status == "ok" and r.halvings == 2
    forced |= {300, 901}
    out = tmp_path / "run" / "tr.h5"
    assert rd.run(loaded, out, on_progress=_stop_after(0.0065)).transient.status == "interrupted"
    assert 0.0031 < _saved(out)["t"] < 0.009  # between the two forced failures
    assert _saved(out)["halvings"] == 1
    forced |= {901}
    assert rd.run(loaded, out, resume=True).transient.halvings == 2
    assert_same_results(ref, out)


# --------------------------------------------------------------------------- (b) SIGKILL
def test_cli_run_killed_then_resumed_is_bit_identical(tmp_path: Path) -> None:
    """``rotordrop run`` killed (SIGKILL) after its first checkpoint, then ``--resume``."""
    deck = tmp_path / "long.toml"
    # no friction: the deck's mu 0.2 whirl diverges at ~0.09 s; 0.1 s leave the killer time
    text = TR_DROP.read_text().replace('t_end = "30 ms"', 't_end = "0.1 s"')
    deck.write_text(text.replace("mu = 0.2", "mu = 0.0") + 'checkpoint_every = "10 ms"\n')
    ref = tmp_path / "ref" / "long.h5"
    assert rd.run(deck, ref).transient.status == "ok"
    out = tmp_path / "o"
    ckpt = out / "long.checkpoint.h5"
    cmd = [sys.executable, "-m", "rotordrop_cli.cli", "run", str(deck), "--out", str(out)]
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    proc = subprocess.Popen([*cmd, "--no-plots"], **quiet)  # type: ignore[call-overload]
    try:
        deadline = time.monotonic() + 240
        while not ckpt.exists() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.005)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == -signal.SIGKILL  # killed mid-run, not finished
    assert ckpt.exists() and not (out / "long.h5").exists()
    assert list(out.glob(".long.h5.tmp-*"))  # the killed run's temporary
    res = subprocess.run([*cmd, "--no-plots", "--resume"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert f"resuming from {ckpt} at t = " in res.stderr
    assert sorted(p.name for p in out.iterdir()) == ["long.h5"]  # nothing else left
    assert_same_results(ref, out / "long.h5")


# --------------------------------------------------------------------------- (c), (d) errors
@pytest.fixture
def small_checkpoint(tmp_path: Path) -> tuple[Path, Path]:
    """(deck, output folder) of a small drop interrupted after its first checkpoint."""
    deck = tmp_path / "tr.toml"
    deck.write_text(TR_DROP.read_text() + 'checkpoint_every = "1 ms"\n')
    out = tmp_path / "o"
    rd.run(deck, out / "tr.h5", on_progress=_stop_after(0.01))
    assert (out / "tr.checkpoint.h5").exists()
    return deck, out


def _cli(*args: str) -> tuple[int, str]:
    res = cli.invoke(app, list(args))
    assert res.exception is None or isinstance(res.exception, SystemExit), res.exception
    return res.exit_code, res.output


def _one_line_error(output: str, *words: str) -> None:
    lines = [x for x in output.splitlines() if x.startswith("error: ")]
    assert len(lines) == 1 and all(w in lines[0] for w in words), output
    assert "Traceback" not in output


def test_resume_with_another_deck_is_exit_2(small_checkpoint: tuple[Path, Path]) -> None:
    deck, out = small_checkpoint
    args = ("run", str(deck), "--out", str(out), "--no-plots", "--resume")
    code, output = _cli(*args, "--set", "analyses.transient.t_end=40ms")
    assert code == 2
    _one_line_error(output, str(out / "tr.checkpoint.h5"), "written for a different deck")
    code, output = _cli(*args, "--refine", "2")
    assert code == 2
    _one_line_error(output, "different deck")
    assert (out / "tr.checkpoint.h5").exists()  # left for a resume with the right deck


def test_resume_with_the_same_values_written_otherwise(small_checkpoint: tuple[Path, Path]) -> None:
    """The identity is the resolved deck: other units and comments still resume."""
    deck, out = small_checkpoint
    text = deck.read_text().replace('t_end = "30 ms"', 't_end = "0.03 s"  # the same')
    deck.write_text("# a comment\n" + text)
    code, output = _cli("run", str(deck), "--out", str(out), "--no-plots", "--resume")
    assert code == 0, output
    assert f"resuming from {out / 'tr.checkpoint.h5'} at t = 0.002 s" in output


def test_resume_with_another_code_version_is_exit_2(
    small_checkpoint: tuple[Path, Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    deck, out = small_checkpoint
    monkeypatch.setattr(checkpoint, "code_version", lambda: "0.0.0+other")
    code, output = _cli("run", str(deck), "--out", str(out), "--no-plots", "--resume")
    assert code == 2
    _one_line_error(output, "tr.checkpoint.h5: written by rotordrop", "this is 0.0.0+other")
    with pytest.raises(CheckpointError, match="same code"):  # the Python API
        rd.run(deck, out / "tr.h5", resume=True)


@pytest.mark.parametrize(
    ("damage", "words"),
    [
        ("flip", "corrupted: the SHA-256 checksum does not match"),
        ("truncate", "truncated or extended"),
        ("junk", "not a rotordrop checkpoint (no checksum record)"),
        ("segment", "history segment"),
    ],
)
def test_damaged_checkpoint_is_a_located_error(
    small_checkpoint: tuple[Path, Path], damage: str, words: str
) -> None:
    deck, out = small_checkpoint
    path = out / "tr.checkpoint.h5"
    data = bytearray(path.read_bytes())
    if damage == "flip":
        data[len(data) // 2] ^= 0xFF
        path.write_bytes(bytes(data))
    elif damage == "truncate":
        path.write_bytes(bytes(data[: len(data) // 2]))
    elif damage == "junk":
        path.write_bytes(b"not a checkpoint\n" * 40)
    else:
        for seg in (out / "tr.checkpoint-history").glob("history-*.h5"):
            seg.unlink()
    code, output = _cli("run", str(deck), "--out", str(out), "--no-plots", "--resume")
    assert code == 2
    _one_line_error(output, str(path), words)


def test_orphan_segment_and_stale_temporary_of_a_killed_write_are_ignored(
    small_checkpoint: tuple[Path, Path],
) -> None:
    """A kill between a segment's rename and its checkpoint's leaves an unlisted segment
    (and maybe a temporary of the dead writer): the resume ignores and removes them."""
    deck, out = small_checkpoint
    folder = out / "tr.checkpoint-history"
    (seg,) = folder.iterdir()
    (folder / "history-00002-deadbeef.h5").write_bytes(seg.read_bytes()[:1000])
    (folder / ".history-00003-deadbeef.h5.tmp-999999999").write_bytes(b"partial")
    code, output = _cli("run", str(deck), "--out", str(out), "--no-plots", "--resume")
    assert code == 0, output
    assert "resuming from" in output
    assert sorted(p.name for p in out.iterdir()) == ["tr.h5"]


def test_history_rows_round_trip() -> None:
    """HistoryWriter.rows / append_rows (results/stream.py) copy every channel exactly."""
    with h5py.File("mem.h5", "w", driver="core", backing_store=False) as f:
        a = HistoryWriter(f.create_group("a"), 2, 1, 2)
        rng = np.random.default_rng(1)
        a.append(
            rng.random(5), rng.random(5), rng.random((5, 2, 2)), rng.random((5, 2, 2)),
            rng.random((5, 1, 8)), rng.random((5, 2, 5)),
        )  # fmt: skip
        b = HistoryWriter(f.create_group("b"), 2, 1, 2)
        b.append_rows(a.rows(0, 2))
        b.append_rows(a.rows(2, 5))
        assert b.n == 5
        for name, d in a.channels().items():
            assert np.array_equal(d[()], b.channels()[name][()]), name
        with pytest.raises(ValueError, match="differ"):
            b.append_rows({"time": np.zeros(1)})


def test_resume_without_a_checkpoint_starts_from_the_beginning(tmp_path: Path) -> None:
    code, output = _cli("run", str(TR_DROP), "--out", str(tmp_path), "--no-plots", "--resume")
    assert code == 0, output
    assert f"no checkpoint {tmp_path / 'tr_drop.checkpoint.h5'}; starting from the beginning" in (
        output
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tr_drop.h5"]


def test_a_fresh_run_replaces_an_earlier_checkpoint(small_checkpoint: tuple[Path, Path]) -> None:
    deck, out = small_checkpoint
    code, output = _cli("run", str(deck), "--out", str(out), "--no-plots")
    assert code == 0, output
    assert "checkpoint of an earlier run" in output
    assert sorted(p.name for p in out.iterdir()) == ["tr.h5"]  # finished: checkpoint removed


def test_checkpoint_every_is_validated(tmp_path: Path) -> None:
    deck = tmp_path / "bad.toml"
    deck.write_text(TR_DROP.read_text() + 'checkpoint_every = "0 s"\n')
    with pytest.raises(DeckError, match="checkpoint_every must be > 0"):
        load_deck(deck)


# ------------------------------------------------- a spin-down to stop_speed (end window)
SPINDOWN = ROOT / "decks" / "scenarios" / "nedo_spindown.toml"


def test_spindown_to_stop_speed_resumes_with_its_final_window_and_envelope(
    tmp_path: Path,
) -> None:
    """A stop_speed run keeps rolling final-window blocks and envelope rows in the driver
    (analyses/transient/end_window.py): they are part of the checkpoint, so the verdict's
    motion at the end and the envelope of the resumed run are the uninterrupted run's."""
    deck = tmp_path / "sd.toml"
    deck.write_text(
        f'extends = "{SPINDOWN}"\n[analyses.transient]\nt_end = "2 s"\n'
        'speed_tolerance = 0.01\ncheckpoint_every = "0.1 s"\noutput_stride = 20\n'
        'output_stride_after = { time = "0.2 s", stride = 200 }\n'
        'speed = { kind = "coastdown", start = "6000 rpm", drag_constant = "0.02 N*m", '
        'drag_quadratic = 1e-7, polar_inertia = "5e-4 kg*m^2" }\n'
    )
    ref = tmp_path / "ref" / "sd.h5"
    r = rd.run(deck, ref).transient
    assert "stopped" in r.message and len(r.envelope_time) > 4
    out = tmp_path / "resumed" / "sd.h5"
    saved = _interrupt_and_resume(deck, out, 0.3)
    assert saved["t"] >= 0.1
    assert_same_results(ref, out)
