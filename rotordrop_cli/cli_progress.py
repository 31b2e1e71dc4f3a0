"""Progress of ``rotordrop run`` on stderr: a Rich bar in a terminal, plain lines elsewhere.

In CI, under ``make`` or ``nohup`` (stderr not a terminal) a line is printed as
each analysis starts and then at a fixed interval (``ROTORDROP_PROGRESS_INTERVAL``
seconds, default 10) with the analysis, simulated time, wall time and ETA.
Both keep the wall time of each analysis for the final line of ``run``.
"""

from __future__ import annotations

import os
import sys
import time
from types import TracebackType
from typing import TYPE_CHECKING, Any, TextIO

if TYPE_CHECKING:  # Rich is imported only for a live bar (start-up of runs in CI and scripts)
    from rich.console import Console

INTERVAL_ENV = "ROTORDROP_PROGRESS_INTERVAL"
DEFAULT_INTERVAL = 10.0


def progress_interval() -> float:
    """Seconds between plain progress lines (``ROTORDROP_PROGRESS_INTERVAL``, default 10)."""
    try:
        value = float(os.environ.get(INTERVAL_ENV, DEFAULT_INTERVAL))
    except ValueError:
        return DEFAULT_INTERVAL
    return value if value > 0 and value == value else DEFAULT_INTERVAL


def is_terminal(stream: TextIO) -> bool:
    """Rich's ``Console.is_terminal`` without importing Rich.

    ``TTY_COMPATIBLE`` = 0 / 1 decides, then ``FORCE_COLOR`` (set and not empty: a
    terminal), then ``stream.isatty()``.
    """
    tty = os.environ.get("TTY_COMPATIBLE", "")
    if tty in ("0", "1"):
        return tty == "1"
    force = os.environ.get("FORCE_COLOR")
    if force is not None:
        return force != ""
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # no isatty, or a closed file
        return False


def _duration(seconds: float) -> str:
    if seconds < 60:
        return f"{seconds:.1f} s"
    minutes, sec = divmod(int(round(seconds)), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{sec:02d}" if hours else f"{minutes}:{sec:02d}"


class RunProgress:
    """Steps (analyses, plots) and the simulated-time progress of long ones.

    ``console`` None: plain lines on stderr (a Rich bar needs a console).
    """

    def __init__(self, console: Console | None, n_steps: int, plain: bool | None = None):
        self.console = console
        if plain is None:
            plain = console is None or not console.is_terminal
        self.plain = plain or console is None
        self.n_steps = n_steps
        self.interval = progress_interval()
        self.t0 = time.monotonic()
        self.walls: dict[str, float] = {}
        self._current: str | None = None
        self._started = self.t0
        self._last_line = 0.0
        self._rich: Any = None
        self._task: Any = None
        self._sub: dict[str, Any] = {}

    def __enter__(self) -> RunProgress:
        if not self.plain:
            from rich.progress import (
                BarColumn,
                Progress,
                TaskProgressColumn,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._rich = Progress(
                TextColumn("[bold]{task.description}", markup=False),
                BarColumn(),
                TaskProgressColumn(),
                TimeElapsedColumn(),
                TimeRemainingColumn(),
                console=self.console,
                transient=True,
            )
            self._rich.__enter__()
            self._task = self._rich.add_task("compiling model", total=self.n_steps)
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self._close_step()
        if self._rich is not None:
            self._rich.__exit__(exc_type, exc, tb)

    def _line(self, text: str) -> None:
        line = f"[{_duration(time.monotonic() - self.t0):>8}] {text}"
        if self.console is None:
            print(line, file=sys.stderr, flush=True)
        else:
            self.console.print(line, markup=False, emoji=False, highlight=False, soft_wrap=True)

    def _close_step(self) -> None:
        if self._current is not None:
            self.walls[self._current] = time.monotonic() - self._started
            self._current = None

    def step(self, name: str) -> None:
        """``name`` (an analysis, or "plots") starts; the previous step ends."""
        self._close_step()
        self._current, self._started = name, time.monotonic()
        label = name.replace("_", " ")
        if self._rich is not None:
            if self.walls:
                self._rich.advance(self._task)
            self._rich.update(self._task, description=label)
        else:
            self._line(f"{label} ...")
            self._last_line = time.monotonic()

    def progress(self, name: str, done: float, total: float) -> None:
        """Simulated time ``done`` of ``total`` seconds in analysis ``name``."""
        if self._rich is not None:
            if name not in self._sub:
                label = f"  {name} (simulated time, s)"
                self._sub[name] = self._rich.add_task(label, total=total)
            self._rich.update(self._sub[name], completed=done)
            return
        now = time.monotonic()
        if now - self._last_line < self.interval:
            return
        self._last_line = now
        wall = now - self._started
        frac = done / total if total > 0 else 1.0
        eta = f", ETA {_duration(wall * (1 - frac) / frac)}" if frac > 0 else ""
        self._line(
            f"{name.replace('_', ' ')}: t = {done:.6g} s of {total:.6g} s ({100 * frac:.0f}%), "
            f"wall {_duration(wall)}{eta}"
        )

    def wall_line(self) -> str:
        """``wall time: static 0.1 s, transient 12.3 s, plots 4.0 s (total 16.5 s)``."""
        self._close_step()
        parts = ", ".join(f"{k.replace('_', ' ')} {_duration(v)}" for k, v in self.walls.items())
        total = _duration(time.monotonic() - self.t0)
        return f"wall time: {parts} (total {total})" if parts else f"wall time: {total}"
