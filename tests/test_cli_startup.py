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
