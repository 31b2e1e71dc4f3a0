"""Start-up: what the ``validate`` and static-only ``run`` commands import (fresh interpreter).

Import cost is most of the wall time of these commands; the heavy libraries are imported
where they are needed. Checked through ``sys.modules`` after the command ran (no timing).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
import tomli_w

ROOT = Path(__file__).resolve().parents[1]
NEDO = ROOT / "decks" / "nedo.toml"
HEAVY = ["numpy", "scipy", "matplotlib", "h5py", "numba", "pint", "rich", "yaml", "dask"]


def _imported_by(args: list[str], env: dict[str, str]) -> tuple[int, list[str]]:
    """Exit code of ``rotordrop ARGS`` run in a fresh interpreter, and the HEAVY it imported."""
    code = (
        "import json, sys\n"
        "from rotordrop_cli.cli import app\n"
        "try:\n"
        f"    app({args!r}, prog_name='rotordrop')\n"
        "except SystemExit as exc:\n"
        "    rc = exc.code or 0\n"
        f"print(json.dumps([rc, [m for m in {HEAVY!r} if m in sys.modules]]))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300
    )
    assert out.returncode == 0, out.stderr
    rc, heavy = json.loads(out.stdout.strip().splitlines()[-1])
    return rc, heavy


def _env(tmp_path: Path) -> dict[str, str]:
    return {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "cache")}


def test_validate_imports_no_numerics_plots_or_rich(tmp_path: Path) -> None:
    env = _env(tmp_path)
    rc, first = _imported_by(["validate", str(NEDO)], env)
    assert rc == 0
    assert "pint" in first  # a cold unit table: pint converts the deck's strings once
    rc, heavy = _imported_by(["validate", str(NEDO)], env)
    assert rc == 0
    assert heavy == []  # the second time every string comes from the table


def test_an_invalid_deck_is_still_a_located_error_and_exit_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(NEDO.read_text().replace('title = "', 'titel = "', 1))
    out = subprocess.run(
        [sys.executable, "-m", "rotordrop_cli", "validate", str(bad)],
        capture_output=True,
        text=True,
        env=_env(tmp_path),
        timeout=300,
    )
    assert out.returncode == 2
    assert "error:" in out.stderr and "Traceback" not in out.stderr


def test_a_static_run_imports_no_scipy_plots_or_numba(tmp_path: Path) -> None:
    data = tomllib.loads(NEDO.read_text())
    data["analyses"] = {"static": data["analyses"]["static"]}
    deck = tmp_path / "static.toml"
    deck.write_text(tomli_w.dumps(data))
    env = _env(tmp_path)
    assert _imported_by(["validate", str(deck)], env)[0] == 0  # fills the unit table
    rc, heavy = _imported_by(["run", str(deck), "--out", str(tmp_path / "o"), "--no-plots"], env)
    assert rc == 0
    assert (tmp_path / "o" / "static.h5").is_file()
    # numpy and h5py are the run's own; Rich only for a live bar in a terminal
    assert heavy == ["numpy", "h5py"]


# ------------------------------------------- the console script (rotordrop_cli/entry.py)

ENTRY = (
    "import atexit, json, os, sys\n"
    "from rotordrop_cli.entry import main\n"
    "def report(rc=0):\n"
    "    mods = [m for m in {heavy!r} if m in sys.modules]\n"
    "    lazy = [m for m in {lazy!r} if m in sys.modules]\n"
    "    threads = os.environ.get('OPENBLAS_NUM_THREADS')\n"
    "    print(json.dumps([rc, mods, lazy, threads]), file=sys.stderr)\n"
    "atexit.register(report)  # validate's fast path leaves through the exit handlers\n"
    "sys.argv = ['rotordrop', *{args!r}]\n"
    "try:\n"
    "    main()\n"
    "except SystemExit as exc:\n"
    "    atexit.unregister(report)\n"
    "    report(exc.code or 0)\n"
)
#: modules a static run needs only for the transient's history
LAZY = ["typer", "rotordrop_cli.results.stream", "rotordrop_cli.results.history"]


def _entry(args: list[str], env: dict[str, str]) -> tuple[str, int, list[str], list[str], str]:
    """stdout, exit code, HEAVY and LAZY imported, OPENBLAS_NUM_THREADS of ``rotordrop ARGS``
    run by the console script's entry point in a fresh interpreter."""
    code = ENTRY.format(heavy=HEAVY, lazy=LAZY, args=args)
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300
    )
    assert out.returncode == 0, out.stderr
    rc, heavy, lazy, threads = json.loads(out.stderr.strip().splitlines()[-1])
    return out.stdout, rc, heavy, lazy, threads


def test_the_console_script_validates_a_deck_without_typer(tmp_path: Path) -> None:
    env = _env(tmp_path)
    _entry(["validate", str(NEDO)], env)  # fills the unit table and the schema cache
    stdout, rc, heavy, lazy, _ = _entry(["validate", str(NEDO)], env)
    assert rc == 0 and stdout.startswith(f"{NEDO}: ok (NEDO ISO AMB")
    assert heavy == [] and lazy == []  # no typer, Rich, numpy, pint, ...


def test_a_static_run_by_the_console_script_is_single_threaded(tmp_path: Path) -> None:
    data = tomllib.loads(NEDO.read_text())
    data["analyses"] = {"static": data["analyses"]["static"]}
    deck = tmp_path / "static.toml"
    deck.write_text(tomli_w.dumps(data))
    env = {k: v for k, v in _env(tmp_path).items() if k != "OPENBLAS_NUM_THREADS"}
    assert _entry(["validate", str(deck)], env)[1] == 0  # fills the unit table
    args = ["run", str(deck), "--out", str(tmp_path / "o"), "--no-plots"]
    _, rc, heavy, lazy, threads = _entry(args, env)
    assert rc == 0 and (tmp_path / "o" / "static.h5").is_file()
    assert heavy == ["numpy", "h5py"] and lazy == ["typer"]  # no history modules
    assert threads == "1"  # OpenBLAS told before numpy loaded
    _, rc, _, _, threads = _entry(args, {**env, "OPENBLAS_NUM_THREADS": "2"})
    assert rc == 0 and threads == "2"  # the user's setting is kept


@pytest.mark.parametrize(
    "case",
    ["valid", "invalid", "missing", "no deck", "help", "two decks", "option after"],
)
def test_the_console_script_prints_what_the_typer_app_prints(tmp_path: Path, case: str) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(NEDO.read_text().replace('title = "', 'titel = "', 1))
    args = {
        "valid": ["validate", str(NEDO)],
        "invalid": ["validate", str(bad)],
        "missing": ["validate", str(tmp_path / "nope.toml")],
        "no deck": ["validate"],
        "help": ["validate", "--help"],
        "two decks": ["validate", str(NEDO), str(NEDO)],
        "option after": ["validate", str(bad), "--help"],
    }[case]
    env = _env(tmp_path)
    by_app = "import sys\nfrom rotordrop_cli.cli import app\napp(prog_name='rotordrop')\n"
    runs = [
        subprocess.run(
            [sys.executable, *how, *args], capture_output=True, text=True, env=env, timeout=300
        )
        for how in (["-c", by_app], ["-m", "rotordrop_cli"])
    ]
    app_run, script_run = runs
    assert script_run.returncode == app_run.returncode
    assert script_run.stdout == app_run.stdout
    assert script_run.stderr == app_run.stderr
    if case in ("invalid", "missing"):
        assert app_run.returncode == 2 and "error:" in app_run.stderr
