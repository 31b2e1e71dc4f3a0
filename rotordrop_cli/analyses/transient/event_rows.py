"""Full-rate output rows around events after the output-thinning time (README "Spin-down").

With ``output_stride_after = { time, stride, event_window, ... }`` the kernel keeps storing
rows every ``output_stride`` steps for the whole run; the thinning happens here, when the
driver flushes the rows to the history. A row at grid index k (from its time,
k = round(t / dt), never from its position: rows need not be equally spaced) is kept when

* k is before the thinning time, or a multiple of ``stride`` (the thinned rows), or
* k lies in an event window [k_e - w, k_e + w] (w = ``event_window``) of an event k_e:

  - ``onset``: on a bearing the normal force rises from 0 to > 0 after more than w
    without contact (in the rows),
  - ``force``: on a bearing the normal force rises above F_e = ``event_force`` x its
    static load (the rotor resting on the backup bearings; a bearing without one has no
    such event) after more than w below it (a force oscillating about F_e is one event),
  - ``peak``: a normal force above F_e and above every earlier row's on that bearing (the
    largest impacts so far, the drop's included),
  - a deck event at its (known) time: the drop, an AMB power event, a load step, a blade
    loss,
  - ``end``: the last w before the run's last row (a stop at ``stop_speed``, t_end, a
    divergence): the final state.

A pre-trigger needs the rows of the last w held back until later rows have been seen: the
held tail is decided (and written, thinned or not) once it is more than w older than the
newest row. Event windows after the thinning time total at most ``event_budget`` (the
``end`` window excepted); an event whose window does not fit is counted in
``not_kept`` and its rows are thinned. Only ``peak`` events may use the last
:data:`PEAK_RESERVE` of the budget (a long rattling phase spends the rest on its first
impacts; its largest ones still get their windows). Every decision is a pure function of the rows'
arrays (:func:`detect`, :func:`add_windows`, :func:`keep_mask`): it does not depend on how
the rows are cut into flushes (so a resumed run, whose flushes differ, writes the same
rows; the held tail and this state are part of a checkpoint).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from rotordrop_cli.kernels.state import AUX_N

#: reasons of a full-rate segment, as bit flags (a merged window carries several)
START, ONSET, FORCE, PEAK, DROP, AMB_EVENT, LOAD_STEP, BLADE_LOSS, END = (1 << i for i in range(9))
REASONS: dict[int, str] = {
    START: "start",
    ONSET: "onset",
    FORCE: "force",
    PEAK: "peak",
    DROP: "drop",
    AMB_EVENT: "amb_event",
    LOAD_STEP: "load_step",
    BLADE_LOSS: "blade_loss",
    END: "end",
}
#: share of event_budget kept for ``peak`` events (the other events stop before it)
PEAK_RESERVE = 0.5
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
class Trackers(NamedTuple):
    """Per bearing, what the rows so far leave for the next one (all (n_aux,))."""

    normal: np.ndarray  # normal force of the last row [N]
    last_contact: np.ndarray  # grid index of the last row in contact (NEVER: none)
    last_above: np.ndarray  # grid index of the last row above the force limit (NEVER)
    peak: np.ndarray  # largest normal force of any row so far [N]

    @classmethod
    def start(cls, n_aux: int) -> Trackers:
        never = np.full(n_aux, NEVER, dtype=np.int64)
        return cls(np.zeros(n_aux), never, never.copy(), np.zeros(n_aux))


def _rises_after_quiet(
    k: np.ndarray, on: np.ndarray, on_before: np.ndarray, last: np.ndarray, window: int
) -> tuple[np.ndarray, np.ndarray]:
    """Rows where ``on`` (n, n_aux) switches on after more than ``window`` grid steps off
    (``last``: grid index of the last row on before these); returns (rises, new last)."""
    kon = np.where(on, k[:, None], NEVER)
    seen = np.maximum.accumulate(np.vstack([last[None, :], kon]), axis=0)
    return on & ~on_before & (k[:, None] - seen[:-1] > window), seen[-1].copy()


def detect(
    k: np.ndarray, normal: np.ndarray, tr: Trackers, force_limit: np.ndarray, window: int
) -> tuple[np.ndarray, np.ndarray, Trackers]:
    """Events in rows ``k`` (n,) with normal forces ``normal`` (n, n_aux), after the rows
    summarized by ``tr``: ONSET (contact after more than ``window`` without), FORCE (above
    ``force_limit`` after more than ``window`` below it: a force oscillating about the
    limit is one event, not one per crossing), PEAK (above the limit and above every
    earlier row's force on that bearing: the largest impacts so far). Returns (event grid
    indices, their flags, the trackers after these rows).
    """
    n = len(k)
    if n == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), tr
    normal = np.asarray(normal, dtype=float).reshape(n, len(tr.normal))
    before = np.vstack([tr.normal[None, :], normal[:-1]])
    onset, last_contact = _rises_after_quiet(k, normal > 0.0, before > 0.0, tr.last_contact, window)
    above = normal > force_limit
    force, last_above = _rises_after_quiet(k, above, before > force_limit, tr.last_above, window)
    best = np.maximum.accumulate(np.vstack([tr.peak[None, :], normal]), axis=0)
    peak = above & (normal > best[:-1])
    flags = (
        np.where(onset.any(axis=1), ONSET, 0)
        | np.where(force.any(axis=1), FORCE, 0)
        | np.where(peak.any(axis=1), PEAK, 0)
    )
    at = np.flatnonzero(flags)
    out = Trackers(normal[-1].copy(), last_contact, last_above, best[-1].copy())
    return k[at], flags[at].astype(np.int64), out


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
    fits; events without PEAK fit only below (1 - PEAK_RESERVE) x budget). Windows entirely
    before ``k_switch`` are already full-rate and not listed. Returns (windows, used,
    not_kept). One Python iteration per event, never per row.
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
            limit = s.budget if fl & PEAK else int((1.0 - PEAK_RESERVE) * s.budget)
            if used + new > limit:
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
        self.tr = Trackers.start(n_aux)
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
            ek, ef, self.tr = detect(k, rows[4][:, :, AUX_N], self.tr, s.force_limit, s.window)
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
            **{f"tracker_{name}": v for name, v in self.tr._asdict().items()},
            "windows": self.windows,
            "counters": np.array([self.used, self.not_kept, self.newest], dtype=np.int64),
        }
        if self.tail is not None:
            out.update({f"tail_{i}": r for i, r in enumerate(self.tail)})
        return out

    def load_arrays(self, a: dict[str, np.ndarray]) -> None:
        """Restore :meth:`to_arrays` (a resumed run)."""
        self.tr = Trackers(*(np.array(a[f"tracker_{name}"]) for name in Trackers._fields))
        self.windows = np.array(a["windows"], dtype=np.int64).reshape(-1, 3)
        self.used, self.not_kept, self.newest = (int(x) for x in a["counters"])
        tail = [a[f"tail_{i}"] for i in range(6) if f"tail_{i}" in a]
        self.tail = tuple(np.array(r) for r in tail) if tail else None


def _concat(a: Sequence[np.ndarray], b: Sequence[np.ndarray]) -> Rows:
    return tuple(np.concatenate([x, y]) for x, y in zip(a, b, strict=True))
