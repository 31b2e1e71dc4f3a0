"""The ``rotordrop`` console script: ``rotordrop validate DECK`` of a valid deck without typer.

``validate`` is the command run most often (editors, hooks, CI) and the one whose time
is nearly all start-up; importing typer and building its parser is a sixth of it. A
valid deck given alone (``rotordrop validate DECK``) is checked and reported here;
anything else (an invalid deck, a deck too large, options, help, more arguments,
shell completion) goes to the typer app :data:`rotordrop_cli.cli.app`, which checks
it again and prints what it always printed. Both print :func:`validation_line`.

The garbage collector is off while the modules load (they allocate much and free
nothing: its passes there are pure cost) and on again before any command runs; when
the command ends, what is alive is frozen (:func:`gc.freeze`), so that the
interpreter's tear-down does not walk it all again.
``rotordrop run`` does its algebra on one BLAS thread (:func:`rotordrop_cli.runner.run`);
it says so to OpenBLAS and MKL before numpy loads (``OPENBLAS_NUM_THREADS=1``,
``MKL_NUM_THREADS=1`` unless set), so that they do not start a thread per core at
import, only to leave them idle: on a busy machine that cost a tenth of a static run.
"""

from __future__ import annotations

import gc
import os
import sys
from pathlib import Path


class DeckTooLarge(Exception):
    """A valid deck whose model would not fit (``str()`` is the one-line message)."""


def validation_line(deck: Path) -> str:
    """What ``rotordrop validate DECK`` prints for a valid deck.

    Raises :class:`~rotordrop_cli.deck.loader.DeckError` for an invalid deck and
    :class:`DeckTooLarge` for one too large to build.
    """
    from rotordrop_cli.deck.loader import load_deck
    from rotordrop_cli.deck.size import size_problem

    d = load_deck(deck).deck
    if (why := size_problem(d)) is not None:
        raise DeckTooLarge(f"{deck}: shafts: {why}")
    return (
        f"{deck}: ok ({d.meta.title}: {d.n_stations} stations, {len(d.bearings)} bearings, "
        f"{len(d.ambs)} AMBs, {len(d.aux_bearings)} auxiliary bearings)"
    )


def _fast_validate(args: list[str]) -> bool:
    """Check and report ``validate DECK`` here; False: leave it to the typer app."""
    if len(args) != 2 or args[0] != "validate" or args[1].startswith("-"):
        return False
    if any(k.startswith("_ROTORDROP") and k.endswith("_COMPLETE") for k in os.environ):
        return False  # shell completion is the typer app's
    try:
        line = validation_line(Path(args[1]))
    except KeyboardInterrupt:  # Ctrl-C: exit 130 without a word, as the typer app
        raise SystemExit(130) from None
    except Exception:  # invalid (or unreadable, too large): the app reports it
        return False
    try:
        print(line, flush=True)
    except BrokenPipeError:  # stdout closed early (| head -0): exit 1, as the typer app
        _exit_now(1)
    _exit_now(0)
    return True  # not reached


def _exit_now(code: int) -> None:
    """Exit at once: the exit handlers run (the unit table is saved), the tear-down of the
    interpreter (a tenth of ``validate``; nothing is open, nothing left to write) not."""
    import atexit

    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except OSError:
            pass
    os._exit(code)


#: commands whose numerics run on one BLAS thread
_SINGLE_THREADED = ("run",)


def main(prog_name: str | None = None) -> int:
    """Run ``rotordrop`` with ``sys.argv``; the exit code (the typer app exits itself)."""
    args = sys.argv[1:]
    if args and args[0] in _SINGLE_THREADED and "numpy" not in sys.modules:
        for var in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
            os.environ.setdefault(var, "1")
    gc.disable()
    try:
        if _fast_validate(args):
            return 0
        from rotordrop_cli.cli import app

        gc.enable()
        app(prog_name=prog_name)
    finally:
        # what is alive now lives until the exit: the tear-down's collections skip it
        # (they were a tenth of a static run; finalizers and exit handlers still run)
        gc.freeze()
    return 0
