"""The final window of a run that ends before t_end (spin-down to ``stop_speed``).

The kernel (:mod:`rotordrop_cli.kernels.drop_stats`) accumulates the final-window
statistics over a window fixed at the start, [t_end - w, t_end]; a spin-down that stops
on its stop speed never reaches it. For such a run the driver keeps the window open from
the start and, between chunks, closes a *block* every w / 4 of simulated time: the
block's accumulators are saved and reset (:meth:`EndWindow.after_chunk`). At the end
(:meth:`EndWindow.finish`) the last blocks that together span at least w are merged back
into the kernel's fields (sums, maxima, minima; the start angles of the oldest block), so
the motion classes are measured back from the actual end of the run over a window of
w to w + w / 4 + one chunk (a run shorter than w has no final window: its motion at
the end is not checked, the verdict says so). Every figure is still full rate (the
blocks are sums of per-step terms), nothing comes from the output rows.

The closed blocks are also the run's *envelope* (:meth:`EndWindow.envelope`): per block
its end time and speed, and per bearing the peak contact force, the mean normal force, the
share of the block in contact and the whirl ratio (whirl angle / spin angle over the
block, from the kernel's per-step unwrapped angles): the contact force and the whirl vs
speed over a whole spin-down at full rate, whatever the output thinning.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from rotordrop_cli.kernels.drop_stats import DropStats

SUMS = ("win_time", "win_episodes", "win_contact_time", "win_impulse", "win_moments")
MAXIMA = ("win_force_max", "win_normal_max", "win_r_max")
MINIMA = ("win_normal_min", "win_r_min")
STARTS = ("win_spin0", "win_angle0")  # the values at the window's first step
FIELDS = (*SUMS, *MAXIMA, *MINIMA, *STARTS, "win_started")
BLOCKS_PER_WINDOW = 4


@dataclass
class EndWindow:
    """Rolling final window of length ``length`` [s] for a run that may stop early."""

    length: float
    blocks: deque[dict[str, np.ndarray]] = field(default_factory=deque)
    block_start: float = 0.0
    rows: list[tuple] = field(default_factory=list)

    @classmethod
    def open(cls, ds: DropStats, length: float, t0: float) -> EndWindow:
        """Open the kernel's window from the first step on (``ds.window`` = [t0, inf))."""
        ds.window[0] = t0 - 1.0  # the kernel accumulates while t > window[0]
        ds.window[1] = np.inf
        return cls(length=length, block_start=t0)

    def after_chunk(self, ds: DropStats, t: float, omega: float) -> None:
        """Close the current block when it spans w / 4 (call between chunks)."""
        if t - self.block_start < self.length / BLOCKS_PER_WINDOW or ds.win_time[0] <= 0:
            return
        self._record(ds, t, omega)
        self.blocks.append({k: getattr(ds, k).copy() for k in FIELDS})
        span = 0.0
        keep = 0
        for b in reversed(self.blocks):  # blocks older than one full window are not needed
            keep += 1
            span += float(b["win_time"][0])
            if span >= self.length:
                break
        while len(self.blocks) > keep:
            self.blocks.popleft()
        _reset(ds)
        self.block_start = t

    def _record(self, ds: DropStats, t: float, omega: float) -> None:
        T = float(ds.win_time[0])
        dphi = float(ds.spin_prev[0] - ds.win_spin0[0])
        turns = ds.whirl_angle - ds.win_angle0
        ratio = turns / dphi if dphi != 0 else np.zeros_like(turns)
        self.rows.append(
            (t, omega, ds.win_force_max.copy(), ds.win_impulse / T, ds.win_contact_time / T,
             ratio, turns / (2.0 * np.pi))
        )  # fmt: skip

    def envelope(self) -> dict[str, np.ndarray]:
        """Block rows: time, speed (n,); force_max, normal_mean, contact, whirl_ratio,
        whirl_turns (n, nb)."""
        nb = len(self.rows[0][2]) if self.rows else 0
        cols = list(zip(*self.rows, strict=True)) if self.rows else [()] * 7
        out = {"time": np.array(cols[0], dtype=float), "speed": np.array(cols[1], dtype=float)}
        names = ("force_max", "normal_mean", "contact", "whirl_ratio", "whirl_turns")
        for k, name in enumerate(names):
            out[name] = np.array(cols[k + 2], dtype=float).reshape(len(self.rows), nb)
        return out

    def finish(self, ds: DropStats, t_end: float, omega: float) -> None:
        """Merge the newest blocks spanning >= w into the kernel's window fields (and close
        the last block of the envelope)."""
        if ds.win_time[0] > 0:
            self._record(ds, t_end, omega)
        merged = {k: getattr(ds, k).copy() for k in FIELDS}
        for b in reversed(self.blocks):
            if merged["win_time"][0] >= self.length:
                break
            if b["win_time"][0] <= 0:
                continue
            for k in SUMS:
                merged[k] = merged[k] + b[k]
            for k in MAXIMA:
                merged[k] = np.maximum(merged[k], b[k])
            for k in MINIMA:
                merged[k] = np.minimum(merged[k], b[k])
            for k in STARTS:
                merged[k] = b[k].copy()
            merged["win_started"] = np.ones(1)
        if merged["win_time"][0] < self.length * (1.0 - 1e-9):
            merged["win_time"][0] = 0.0  # shorter than one window: the motion is not checked
        for k, v in merged.items():
            getattr(ds, k)[...] = v
        ds.window[0] = t_end - float(ds.win_time[0])
        ds.window[1] = t_end

    # --- checkpoints (analyses/transient/checkpoint.py) -----------------------------------
    def to_arrays(self, ds: DropStats) -> dict[str, np.ndarray]:
        """The window's state as named arrays (closed blocks, block start, envelope rows)."""
        out = {"block_start": np.array([self.block_start])}
        for k in FIELDS:
            shape = (len(self.blocks), *getattr(ds, k).shape)
            out[f"block_{k}"] = np.array([b[k] for b in self.blocks], dtype=float).reshape(shape)
        for k, v in self.envelope().items():
            out[f"row_{k}"] = v
        return out

    def load_arrays(self, a: dict[str, np.ndarray]) -> None:
        """Restore the state written by :meth:`to_arrays` (bit for bit)."""
        self.block_start = float(a["block_start"][0])
        n = a["block_" + FIELDS[0]].shape[0]
        self.blocks = deque({k: a[f"block_{k}"][i].copy() for k in FIELDS} for i in range(n))
        names = ("force_max", "normal_mean", "contact", "whirl_ratio", "whirl_turns")
        self.rows = [
            (float(a["row_time"][i]), float(a["row_speed"][i]),
             *(a[f"row_{name}"][i].copy() for name in names))
            for i in range(a["row_time"].shape[0])
        ]  # fmt: skip


def _reset(ds: DropStats) -> None:
    """Empty the kernel's window accumulators (its next step starts a new block)."""
    for k in (*SUMS, *MAXIMA, "win_started"):
        getattr(ds, k)[...] = 0.0
    for k in MINIMA:
        getattr(ds, k)[...] = np.inf
