"""Full-rate output rows around events after the output-thinning time (README "Spin-down").

With ``output_stride_after = { time, stride, event_window, ... }`` the kernel keeps storing
rows every ``output_stride`` steps for the whole run; the thinning happens here, when the
driver flushes the rows to the history. A row at grid index k (from its time,
k = round(t / dt), never from its position: rows need not be equally spaced) is kept when

* k is before the thinning time, or a multiple of ``stride`` (the thinned rows), or
* k lies in an event window [k_e - w, k_e + w] (w = ``event_window``) of an event k_e:

  - ``onset``: on a bearing the normal force rises from 0 to > 0 after more than w
    without contact (in the rows),
  - ``force``: on a bearing the normal force rises above ``event_force`` x its static
    load (the rotor resting on the backup bearings; a bearing without one has no such
    event),
  - a deck event at its (known) time: the drop, an AMB power event, a load step, a blade
    loss,
  - ``end``: the last w before the run's last row (a stop at ``stop_speed``, t_end, a
    divergence): the final state.

A pre-trigger needs the rows of the last w held back until later rows have been seen: the
held tail is decided (and written, thinned or not) once it is more than w older than the
newest row. Event windows after the thinning time total at most ``event_budget`` (the
``end`` window excepted); an event whose window does not fit is counted in
``not_kept`` and its rows are thinned. Every decision is a pure function of the rows'
arrays (:func:`detect`, :func:`add_windows`, :func:`keep_mask`): it does not depend on how
the rows are cut into flushes (so a resumed run, whose flushes differ, writes the same
rows; the held tail and this state are part of a checkpoint).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rotordrop_cli.kernels.state import AUX_N

#: reasons of a full-rate segment, as bit flags (a merged window carries several)
START, ONSET, FORCE, DROP, AMB_EVENT, LOAD_STEP, BLADE_LOSS, END = (1 << i for i in range(8))
REASONS: dict[int, str] = {
    START: "start",
    ONSET: "onset",
    FORCE: "force",
    DROP: "drop",
    AMB_EVENT: "amb_event",
    LOAD_STEP: "load_step",
    BLADE_LOSS: "blade_loss",
    END: "end",
}
NEVER = -(1 << 62)  # grid index of "no contact yet" (k - NEVER does not overflow)

Rows = tuple[np.ndarray, ...]  # (t, speed, x, v, aux, amb): the kernel's Output columns


def reason_text(flags: int) -> str:
    """'onset+force' for the flags of a window."""
    return "+".join(name for bit, name in REASONS.items() if flags & bit)


def grid_index(t: np.ndarray, dt: float, t0: float = 0.0) -> np.ndarray:
    """Grid index k = round((t - t0) / dt) of each row time."""
    return np.rint((np.asarray(t, dtype=float) - t0) / dt).astype(np.int64)


@dataclass(frozen=True)
class Settings:
    """What decides the rows, in grid steps of ``dt``."""

    dt: float
    k_switch: int  # grid index of the thinning time
    stride: int  # thinned: every stride-th grid step
    window: int  # event window half-width w
    budget: int  # grid points of event windows after k_switch, at most
    force_limit: np.ndarray  # (n_aux,) N; inf: no force events on that bearing
    scheduled_k: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    scheduled_flags: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    @classmethod
    def of(cls, opt: Any, static_load: np.ndarray, has_ambs: bool) -> Settings | None:
        """From a TransientAnalysis deck section and the bearings' static loads [N]; None
        without thinning or with ``event_window = 0`` (every row at today's strides)."""
        thin = opt.output_stride_after
        if thin is None or not thin.event_window > 0:
            return None
        dt = opt.dt
        static = np.asarray(static_load, dtype=float)
        ok = np.isfinite(static) & (static > 0)
        limit = np.where(ok, thin.event_force * np.where(ok, static, 1.0), np.inf)
        times: list[tuple[float, int]] = []
        if has_ambs and opt.drop.ambs != []:
            times.append((opt.drop.time, DROP))
        times += [(e.time, AMB_EVENT) for e in opt.amb_events]
        times += [(s.time, LOAD_STEP) for s in opt.loads]
        times += [(b.time, BLADE_LOSS) for b in opt.blade_loss]
        times.sort(key=lambda x: x[0])
        return cls(
            dt=dt,
            k_switch=int(round(thin.time / dt)),
            stride=int(thin.stride),
            window=max(1, int(round(thin.event_window / dt))),
            budget=int(round(thin.event_budget / dt)),
            force_limit=limit,
            scheduled_k=np.array([round(t / dt) for t, _ in times], dtype=np.int64),
            scheduled_flags=np.array([f for _, f in times], dtype=np.int64),
        )


# --- the decision: pure functions of arrays ------------------------------------------------
def detect(
    k: np.ndarray,
    normal: np.ndarray,
    prev_normal: np.ndarray,
    last_contact: np.ndarray,
    force_limit: np.ndarray,
    window: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Events in rows ``k`` (n,) with normal forces ``normal`` (n, n_aux).

    ``prev_normal`` (n_aux,) is the normal force of the row before, ``last_contact``
    (n_aux,) the grid index of the last row in contact before (:data:`NEVER`). Returns
    (event grid indices, their flags ONSET | FORCE, the new prev_normal, the new
    last_contact).
    """
    n = len(k)
    if n == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), prev_normal, last_contact
    normal = np.asarray(normal, dtype=float).reshape(n, -1)
    before = np.vstack([prev_normal[None, :], normal[:-1]])
    touch = normal > 0.0
    kc = np.where(touch, k[:, None], NEVER)
    last = np.maximum.accumulate(np.vstack([last_contact[None, :], kc]), axis=0)
    onset = touch & ~(before > 0.0) & (k[:, None] - last[:-1] > window)
    force = (normal > force_limit) & ~(before > force_limit)
    flags = np.where(onset.any(axis=1), ONSET, 0) | np.where(force.any(axis=1), FORCE, 0)
    at = np.flatnonzero(flags)
    return k[at], flags[at].astype(np.int64), normal[-1].copy(), last[-1].copy()


def add_windows(
    windows: np.ndarray,
    used: int,
    not_kept: int,
    event_k: np.ndarray,
    event_flags: np.ndarray,
    s: Settings,
) -> tuple[np.ndarray, int, int]:
    """Add the windows [k_e - w, k_e + w] of events (in time order, all after the existing
    ones) to the merged, sorted ``windows`` (n, 3: first, last grid index, flags).

    ``used``: grid points of event windows after ``k_switch`` so far; an event whose new
    points do not fit in the budget is counted in ``not_kept`` instead (an END event always
    fits). Windows entirely before ``k_switch`` are already full-rate and not listed.
    Returns (windows, used, not_kept). One Python iteration per event, never per row.
    """
    out = [list(map(int, r)) for r in windows]
    w = s.window
    for ke, fl in zip(event_k.tolist(), event_flags.tolist(), strict=True):
        lo, hi = max(ke - w, 0), ke + w
        if fl & END:
            hi = ke
        if hi < s.k_switch:
            continue
        last_hi = out[-1][1] if out else -1
        new = hi - max(lo, s.k_switch, last_hi + 1) + 1
        new = max(new, 0)
        if not fl & END:
            if used + new > s.budget:
                not_kept += 1
                continue
            used += new
        if out and lo <= last_hi + 1:
            out[-1][1] = max(last_hi, hi)
            out[-1][2] |= fl
        else:
            out.append([lo, hi, fl])
    return np.array(out, dtype=np.int64).reshape(-1, 3), used, not_kept


def keep_mask(k: np.ndarray, windows: np.ndarray, s: Settings) -> np.ndarray:
    """Rows kept: before the thinning time, every ``stride``-th grid step, in a window."""
    keep = (k < s.k_switch) | (k % s.stride == 0)
    if len(windows):
        i = np.searchsorted(windows[:, 0], k, side="right") - 1
        inside = (i >= 0) & (k <= windows[np.maximum(i, 0), 1])
        keep |= inside
    return keep


def merge_events(
    k1: np.ndarray, f1: np.ndarray, k2: np.ndarray, f2: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Two event lists as one in time order (flags of equal grid indices OR-ed)."""
    k = np.concatenate([k1, k2]).astype(np.int64)
    f = np.concatenate([f1, f2]).astype(np.int64)
    if len(k) == 0:
        return k, f
    u, inv = np.unique(k, return_inverse=True)
    flags = np.zeros(len(u), dtype=np.int64)
    np.bitwise_or.at(flags, inv, f)
    return u, flags


# --- the streaming state of one run --------------------------------------------------------
class EventRows:
    """Holds the tail of undecided rows and the event state between flushes."""

    def __init__(self, s: Settings, n_aux: int) -> None:
        self.s = s
        self.prev_normal = np.zeros(n_aux)
        self.last_contact = np.full(n_aux, NEVER, dtype=np.int64)
        start = [[0, s.k_switch - 1, START]] if s.k_switch > 0 else []
        self.windows = np.array(start, dtype=np.int64).reshape(-1, 3)
        self.used = 0
        self.not_kept = 0
        self.newest = -1  # grid index of the newest row seen
        self.tail: Rows | None = None

    def push(self, rows: Rows, final: bool = False) -> Rows | None:
        """Take new rows (copied); return the rows now decided and kept (time-ordered), or
        None. ``final``: the run has ended, decide everything (with the END window)."""
        s = self.s
        if len(rows[0]):
            rows = tuple(np.array(r, copy=True) for r in rows)
            k = grid_index(rows[0], s.dt)
            ek, ef, self.prev_normal, self.last_contact = detect(
                k, rows[4][:, :, AUX_N], self.prev_normal, self.last_contact,
                s.force_limit, s.window,
            )  # fmt: skip
            sk_, sf = s.scheduled_k, s.scheduled_flags
            due = (sk_ > self.newest) & (sk_ <= k[-1])
            ek, ef = merge_events(ek, ef, sk_[due], sf[due])
            self.windows, self.used, self.not_kept = add_windows(
                self.windows, self.used, self.not_kept, ek, ef, s
            )
            self.newest = int(k[-1])
            self.tail = rows if self.tail is None else _concat(self.tail, rows)
        if self.tail is None:
            return None
        k = grid_index(self.tail[0], s.dt)
        if final:
            end = np.array([self.newest], dtype=np.int64)
            self.windows, self.used, self.not_kept = add_windows(
                self.windows, self.used, self.not_kept, end, np.array([END]), s
            )
            done = np.ones(len(k), dtype=bool)
        else:
            done = k < self.newest - s.window
        keep = keep_mask(k[done], self.windows, s)
        out = tuple(r[done][keep] for r in self.tail)
        rest = tuple(r[~done] for r in self.tail)
        self.tail = rest if len(rest[0]) else None
        return out if len(out[0]) else None

    # --- what the results file says -------------------------------------------------------
    def segments(self) -> tuple[np.ndarray, tuple[str, ...]]:
        """The full-rate segments [start, end] in s (n, 2) and their reasons; windows are
        clipped to the newest row (a window's post-trigger past the end of the run)."""
        w = self.windows
        hi = np.minimum(w[:, 1], max(self.newest, 0))
        t = np.stack([w[:, 0], np.maximum(hi, w[:, 0])], axis=1) * self.s.dt
        return t.reshape(-1, 2), tuple(reason_text(int(f)) for f in w[:, 2])

    @property
    def budget_used(self) -> float:
        """Seconds of event windows after the thinning time (the budget's measure)."""
        return self.used * self.s.dt

    # --- checkpoints ------------------------------------------------------------------------
    def to_arrays(self) -> dict[str, np.ndarray]:
        """Everything that decides later rows, as arrays (a checkpoint saves them)."""
        out = {
            "prev_normal": self.prev_normal,
            "last_contact": self.last_contact,
            "windows": self.windows,
            "counters": np.array([self.used, self.not_kept, self.newest], dtype=np.int64),
        }
        if self.tail is not None:
            out.update({f"tail_{i}": r for i, r in enumerate(self.tail)})
        return out

    def load_arrays(self, a: dict[str, np.ndarray]) -> None:
        """Restore :meth:`to_arrays` (a resumed run)."""
        self.prev_normal = np.array(a["prev_normal"], dtype=float)
        self.last_contact = np.array(a["last_contact"], dtype=np.int64)
        self.windows = np.array(a["windows"], dtype=np.int64).reshape(-1, 3)
        self.used, self.not_kept, self.newest = (int(x) for x in a["counters"])
        tail = [a[f"tail_{i}"] for i in range(6) if f"tail_{i}" in a]
        self.tail = tuple(np.array(r) for r in tail) if tail else None


def _concat(a: Sequence[np.ndarray], b: Sequence[np.ndarray]) -> Rows:
    return tuple(np.concatenate([x, y]) for x, y in zip(a, b, strict=True))
