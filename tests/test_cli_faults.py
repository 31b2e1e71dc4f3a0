"""CLI faults (issue 13): unwritable outputs, disk full, Ctrl-C, markup in user text."""

from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path

import h5py
import pytest
from typer.testing import CliRunner

from rotordrop_cli import cli as cli_module
from rotordrop_cli.cli import app

DECKS = Path(__file__).parent / "decks"
cli = CliRunner()


def _run(*args: str) -> tuple[int, str]:
    res = cli.invoke(app, list(args))
    assert res.exception is None or isinstance(res.exception, SystemExit), res.exception
    return res.exit_code, res.output


def _one_line_error(output: str, words: str) -> None:
    lines = [x for x in output.splitlines() if x.startswith("error: ")]
    assert len(lines) == 1 and words in lines[0], output


def test_out_is_an_existing_file(tmp_path: Path) -> None:
    target = tmp_path / "f"
    target.write_text("x")
    code, output = _run("run", str(DECKS / "small.toml"), "--out", str(target), "--no-plots")
    assert code == 2
    _one_line_error(output, f"--out {target}: exists and is not a folder")


def test_out_under_a_file(tmp_path: Path) -> None:
    (tmp_path / "f").write_text("x")
    target = tmp_path / "f" / "sub"
    code, output = _run("run", str(DECKS / "small.toml"), "--out", str(target), "--no-plots")
    assert code == 2
    _one_line_error(output, f"--out {target}: cannot write there (Not a directory)")


def test_out_read_only(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def read_only(*args: object, **kwargs: object) -> None:
        raise OSError(errno.EROFS, "Read-only file system")

    monkeypatch.setattr(cli_module.tempfile, "mkstemp", read_only)
    for args in (["run"], ["sweep", "--set", "imbalance.angle=0,90 deg"]):
        code, output = _run(*args, str(DECKS / "small.toml"), "--out", str(tmp_path / "o"))
        assert code == 2
        _one_line_error(output, "cannot write there (Read-only file system)")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_out_read_only_folder_for_real(tmp_path: Path) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        code, output = _run("run", str(DECKS / "small.toml"), "--out", str(ro), "--no-plots")
    finally:
        ro.chmod(0o700)
    assert code == 2
    _one_line_error(output, "cannot write there (Permission denied)")


@pytest.mark.parametrize("where", ["results", "plots"])
def test_disk_full_is_a_clear_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, where: str
) -> None:
    def full(*args: object, **kwargs: object) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    if where == "results":
        from rotordrop_cli import runner

        monkeypatch.setattr(runner, "run", full)
    else:
        monkeypatch.setattr(cli_module, "_plots", full)
    code, output = _run("run", str(DECKS / "small.toml"), "--out", str(tmp_path))
    assert code == 2
    _one_line_error(output, "cannot write the outputs: No space left on device (ENOSPC)")
    assert "Traceback" not in output


def test_ctrl_c_outside_the_transient(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def interrupted(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt

    from rotordrop_cli import runner

    monkeypatch.setattr(runner, "run", interrupted)
    code, output = _run("run", str(DECKS / "small.toml"), "--out", str(tmp_path))
    assert code == 130
    assert "interrupted (Ctrl-C)" in output
    assert not list(tmp_path.iterdir())


def test_markup_in_title_and_out_folder(tmp_path: Path) -> None:
    deck = tmp_path / "m.toml"
    deck.write_text((DECKS / "small.toml").read_text().replace("small test rotor", "[red] [bold]x"))
    out = tmp_path / "o[/]"
    code, output = _run("run", str(deck), "--out", str(out), "--no-plots")
    assert code == 0, output
    assert "[red] [bold]x" in output and f"wrote {out / 'm.h5'}" in output
    code, output = _run("summary", str(out / "m.h5"))
    assert code == 0 and "[red] [bold]x  [ok]" in output, output


def test_ctrl_c_during_a_transient_keeps_the_results_skips_plots_exit_130(tmp_path: Path) -> None:
    deck = tmp_path / "long.toml"
    text = (DECKS / "tr_drop.toml").read_text().replace('t_end = "30 ms"', 't_end = "60 s"')
    # no friction: the deck's mu 0.2 whirl diverges at ~0.09 s, and on a loaded machine the
    # run could end (exit 0) before the first progress line brings the Ctrl-C
    deck.write_text(text.replace("mu = 0.2", "mu = 0.0"))
    out = tmp_path / "o"
    env = {**os.environ, "ROTORDROP_PROGRESS_INTERVAL": "0.2"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "rotordrop_cli.cli", "run", str(deck), "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        # Ctrl-C as from a terminal: a suite started as a background job of a
        # non-interactive shell has SIGINT ignored, and the child would inherit that
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    timer = threading.Timer(300, proc.kill)  # a hang fails the test instead of blocking it
    timer.start()
    seen = []
    try:
        assert proc.stderr is not None
        for line in proc.stderr:
            seen.append(line)
            if "transient: t = " in line:  # plain progress lines: stderr is a pipe
                proc.send_signal(signal.SIGINT)
                break
        stdout, rest = proc.communicate(timeout=240)
    finally:
        timer.cancel()
        proc.kill()
    stderr = "".join(seen) + rest
    assert proc.returncode == 130, stderr
    assert "interrupted (Ctrl-C): results up to then kept" in stderr
    assert "Traceback" not in stderr
    with h5py.File(out / "long.h5", "r") as f:
        assert f.attrs["status"] == "interrupted"
        assert 0 < f["transient/history/time"][-1] < 60
    assert not list(out.glob("*.png"))
    assert not list(out.glob(".*tmp*"))
    assert "wall time: model" in stdout and "transient" in stdout.splitlines()[-1]


def test_summary_of_a_junk_or_truncated_file_is_exit_2(tmp_path: Path) -> None:
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"\x89HDF\r\n\x1a\n" + b"\0" * 200)
    code, output = _run("summary", str(junk))
    assert code == 2
    _one_line_error(output, "not a readable HDF5 file")
    assert _run("run", str(DECKS / "small.toml"), "-o", str(tmp_path), "--no-plots")[0] == 0
    data = (tmp_path / "small.h5").read_bytes()
    cut = tmp_path / "cut.h5"
    cut.write_bytes(data[: len(data) // 2])
    code, output = _run("summary", str(cut), "--json")
    assert code == 2
    _one_line_error(output, "truncated or extended")
