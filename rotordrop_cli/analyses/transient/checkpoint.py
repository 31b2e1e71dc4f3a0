"""Resumable checkpoints of the drop transient: the run's state <-> files (README
"Checkpoints and resume").

Files next to the results ``<out>/<deck>.h5``:

``<deck>.checkpoint.h5``
    the checkpoint: the run's identity (hash of the resolved deck and ``--refine``, code
    version), the driver's bookkeeping (grid index k, phase, the factorization reference
    speeds and the cache keys, halvings / factorizations / RK4 sub-step counts, energy at
    the start), every record of :mod:`rotordrop_cli.kernels.state` as its flat buffer
    (state incl. the AMB event index, its rollback copy, work buffers, accumulators,
    counters), every array of the drop statistics
    (:class:`~rotordrop_cli.kernels.drop_stats.DropStats`: settings, episodes, whirl,
    thermal network, temperature samples), the contact table (thermal growth closes its
    clearance), the event-row state with its held tail of undecided rows
    (:mod:`.event_rows`, thinned runs) and the list of history segments;
``<deck>.checkpoint-history/history-<i>-<token>.h5``
    the history rows streamed since the previous checkpoint: one immutable segment per
    checkpoint.

Each file is written under a temporary name, sealed with a SHA-256
(:mod:`rotordrop_cli.results.integrity`) and renamed when complete, the segment before
the checkpoint that lists it: a kill leaves the previous checkpoint or the new one, never
a broken one. The results file itself is written as always, atomically at the end; on
resume the history is rebuilt from the segments (the rows after the checkpoint are
dropped with the killed run's temporary) and the run continues from the checkpoint's
grid point, bit-identical to an uninterrupted run.
"""

from __future__ import annotations

import hashlib
import json
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from rotordrop_cli.analyses import AnalysisError
from rotordrop_cli.results import integrity
from rotordrop_cli.results.atomic import atomic_output, remove_stale_temporaries
from rotordrop_cli.results.errors import ResultsFileError
from rotordrop_cli.results.stream import HistoryWriter
from rotordrop_cli.version import code_version

PROGRAM = "rotordrop checkpoint"
FORMAT = 1
#: driver records saved as their flat buffers (name in the file -> attribute of the run)
RECORDS = ("state", "backup", "work", "accumulators", "counters")
#: bookkeeping scalars of the driver (attributes of the checkpoint file)
BOOKKEEPING = (
    "phase", "k", "w_ref", "wd_ref", "phase_omega", "e_start", "rk4_substeps",
    "halvings", "factorizations", "rows", "t", "ratio", "dt_changes",
) + tuple(f"ratio_steps_{1 << j}" for j in range(7))  # fmt: skip
_BLOCK_ROWS = 1 << 16  # history rows copied at a time (memory flat in run length)


class CheckpointError(AnalysisError):
    """A checkpoint that cannot be used: one line naming the file and what is wrong."""


@dataclass(frozen=True)
class Identity:
    """What a checkpoint belongs to: the resolved deck (and refinement) and the code."""

    deck_sha256: str
    code_version: str


def identity(deck: Any, refine: int = 1) -> Identity:
    """The identity of a run of the validated ``deck`` (a :class:`Deck`) at ``refine``."""
    text = deck.model_dump_json() + f"\nrefine = {int(refine)}\n"
    return Identity(hashlib.sha256(text.encode()).hexdigest(), code_version())


def checkpoint_paths(results: str | Path) -> tuple[Path, Path]:
    """(checkpoint file, history-segment folder) of the results file ``results``."""
    results = Path(results)
    return (
        results.with_name(f"{results.stem}.checkpoint.h5"),
        results.with_name(f"{results.stem}.checkpoint-history"),
    )


@dataclass(frozen=True)
class Segment:
    """History rows ``start:stop`` in the file ``name`` (sealed with ``digest``)."""

    name: str
    start: int
    stop: int
    digest: str


@dataclass
class Saved:
    """A loaded checkpoint: bookkeeping, record buffers, statistics, segments."""

    path: Path
    values: dict[str, float]  # BOOKKEEPING
    records: dict[str, np.ndarray]
    stats: dict[str, np.ndarray]
    aux: np.ndarray
    cache_keys: list[tuple[float, float, float]]
    segments: list[Segment]
    end_window: dict[str, np.ndarray] | None = None  # stop_speed runs (end_window.py)
    event_rows: dict[str, np.ndarray] | None = None  # thinned runs: held tail (event_rows.py)

    @property
    def phase(self) -> int:
        return int(self.values["phase"])

    @property
    def k(self) -> int:
        return int(self.values["k"])

    @property
    def t(self) -> float:
        return float(self.values["t"])


def _digest_of(path: Path) -> str:
    """The SHA-256 recorded in a sealed file's user block."""
    with open(path, "rb") as fh:
        head = fh.read(integrity.USERBLOCK)
    for line in head[len(integrity.MAGIC) :].split(b"\n"):
        if line.startswith(b"sha256 "):
            return line[7:].decode("ascii", "replace")
    return ""


def _sealed_h5(path: Path, write: Callable[[h5py.File], None]) -> str:
    """Write an HDF5 file atomically through ``write``, sealed; return its digest."""
    with atomic_output(path) as tmp:
        with h5py.File(
            tmp, "w", libver=("v110", "latest"), userblock_size=integrity.USERBLOCK
        ) as f:
            write(f)
        integrity.seal(tmp)
    return _digest_of(path)


def _bad(path: Path, what: str) -> CheckpointError:
    return CheckpointError(
        f"{path}: {' '.join(what.split())[:300]}; delete it (and {path.stem}-history/) or run "
        "without --resume to start again"
    )


def load(path: Path, folder: Path, ident: Identity) -> Saved:
    """Read and check the checkpoint ``path`` and its segments (in ``folder``) for a run
    of ``ident``.

    Raises :class:`CheckpointError` (one line) for a corrupted, truncated or foreign file,
    a missing or altered segment, a different deck or a different code version.
    """
    try:
        if not integrity.verify(path):
            raise _bad(path, "not a sealed rotordrop checkpoint")
    except ResultsFileError as exc:
        what = exc.what.replace("not a rotordrop results file", "not a rotordrop checkpoint")
        raise _bad(path, what) from None
    try:
        with h5py.File(path, "r") as f:
            a = f.attrs
            if a.get("program") != PROGRAM or int(a.get("format", -1)) != FORMAT:
                raise _bad(path, f"not a rotordrop checkpoint of format {FORMAT}")
            if a["code_version"] != ident.code_version:
                raise CheckpointError(
                    f"{path}: written by rotordrop {a['code_version']}, this is "
                    f"{ident.code_version}; a checkpoint resumes only with the same code "
                    "(run without --resume to start again)"
                )
            if a["deck_sha256"] != ident.deck_sha256:
                raise CheckpointError(
                    f"{path}: written for a different deck (resolved deck and --refine hash "
                    f"{str(a['deck_sha256'])[:12]}, this run {ident.deck_sha256[:12]}); "
                    "resume with the same deck, --set values and --refine, or run without "
                    "--resume to start again"
                )
            values = {name: float(a[name]) for name in BOOKKEEPING}
            records = {name: f["records"][name][()] for name in RECORDS}
            stats = {name: d[()] for name, d in f["drop_stats"].items()}
            keys = [tuple(float(x) for x in row) for row in f["cache_keys"][()]]
            seg = f["segments"]
            segments = [
                Segment(n, int(s0), int(s1), d)
                for n, s0, s1, d in zip(
                    seg["name"].asstr()[()],
                    seg["start"][()],
                    seg["stop"][()],
                    seg["digest"].asstr()[()],
                    strict=True,
                )  # fmt: skip
            ]
            ew = {k: d[()] for k, d in f["end_window"].items()} if "end_window" in f else None
            er = {k: d[()] for k, d in f["event_rows"].items()} if "event_rows" in f else None
            saved = Saved(path, values, records, stats, f["aux"][()], keys, segments, ew, er)  # type: ignore[arg-type]
    except CheckpointError:
        raise
    except (KeyError, OSError, ValueError, TypeError, RuntimeError, IndexError) as exc:
        raise _bad(path, f"unreadable or incomplete checkpoint ({exc})") from None
    stop = 0
    for s in saved.segments:
        p = folder / s.name
        try:
            integrity.verify(p)
        except ResultsFileError as exc:
            raise _bad(path, f"history segment {exc}") from None
        if _digest_of(p) != s.digest or s.start != stop:
            raise _bad(path, f"history segment {p} is not the one this checkpoint wrote")
        stop = s.stop
    if stop != int(values["rows"]):
        raise _bad(
            path, f"the history segments hold {stop} rows, the checkpoint {values['rows']:g}"
        )
    return saved


@dataclass
class Checkpointer:
    """Writes a run's checkpoints every ``every_k`` grid steps; restores one on resume.

    The driver calls :meth:`after_chunk` at every chunk boundary on the grid (never inside
    a halved step) and :meth:`restore` when it reaches the saved phase of a resumed run;
    the runner calls :meth:`restore_history` before the transient and :meth:`finish` after.
    """

    path: Path
    folder: Path
    ident: Identity
    every_k: int  # 0: no checkpoints (a resume of a deck without them)
    saved: Saved | None = None
    segments: list[Segment] = field(default_factory=list)
    next_k: int = 0
    token: str = field(default_factory=lambda: uuid.uuid4().hex[:8])
    written: int = 0  # checkpoints written by this process

    @classmethod
    def for_run(
        cls,
        results: str | Path,
        ident: Identity,
        opt: Any,
        resume: bool,
        say: Callable[[str], None] = lambda s: None,
    ) -> Checkpointer | None:
        """The checkpointer of a transient run (``opt``: its TransientAnalysis) writing
        ``results``; None when it neither writes nor resumes checkpoints. With ``resume``
        the checkpoint is loaded and checked (:func:`load`); without one the run starts
        from the beginning (``say`` tells)."""
        path, folder = checkpoint_paths(results)
        saved = None
        if resume:
            if path.exists():
                saved = load(path, folder, ident)
                say(f"resuming from {path} at t = {saved.t:.6g} s")
            else:
                say(f"--resume: no checkpoint {path}; starting from the beginning")
        elif path.exists() and opt.checkpoint_every is not None:
            say(
                f"{path}: checkpoint of an earlier run, replaced at this run's first "
                "checkpoint (use --resume to continue it instead)"
            )
        if opt.checkpoint_every is None and saved is None:
            return None
        every = 0 if opt.checkpoint_every is None else max(1, round(opt.checkpoint_every / opt.dt))
        ck = cls(path, folder, ident, every, saved)
        if saved is not None:
            ck.segments = list(saved.segments)
        ck.next_k = ck._after(saved.k if saved is not None else 0)
        remove_stale_temporaries(folder)
        return ck

    def _after(self, k: int) -> int:
        return (k // self.every_k + 1) * self.every_k if self.every_k else -1

    # --- history --------------------------------------------------------------------------
    def restore_history(self, hist: HistoryWriter | None) -> None:
        """Append the saved history rows to a fresh writer (resume)."""
        if self.saved is None or hist is None:
            return
        for s in self.segments:
            p = self.folder / s.name
            try:
                with h5py.File(p, "r") as f:
                    for a in range(0, s.stop - s.start, _BLOCK_ROWS):
                        b = min(a + _BLOCK_ROWS, s.stop - s.start)
                        hist.append_rows({name: d[a:b] for name, d in f.items()})
            except (KeyError, OSError, ValueError, TypeError) as exc:
                raise _bad(self.path, f"history segment {p}: {exc}") from None

    def _write_segment(self, hist: HistoryWriter, start: int, stop: int) -> Segment:
        name = f"history-{len(self.segments) + 1:05d}-{self.token}.h5"

        def write(f: h5py.File) -> None:
            f.attrs["program"] = PROGRAM
            f.attrs["start"], f.attrs["stop"] = start, stop
            for ch, d in hist.channels().items():
                out = f.create_dataset(ch, shape=(stop - start, *d.shape[1:]), dtype=d.dtype)
                for a in range(start, stop, _BLOCK_ROWS):
                    b = min(a + _BLOCK_ROWS, stop)
                    out[a - start : b - start] = d[a:b]

        self.folder.mkdir(parents=True, exist_ok=True)
        return Segment(name, start, stop, _sealed_h5(self.folder / name, write))

    # --- state ----------------------------------------------------------------------------
    def after_chunk(self, run: Any, st: Any, k: int, w_ref: float, wd_ref: float) -> None:
        """Write a checkpoint if one is due at grid index ``k`` (a chunk boundary)."""
        if self.every_k and k >= self.next_k:
            self.save(run, st, k, w_ref, wd_ref)
            self.next_k = self._after(k)

    def save(self, run: Any, st: Any, k: int, w_ref: float, wd_ref: float) -> None:
        """Write the checkpoint of the run at grid index ``k`` (state on the grid)."""
        run.flush()  # rows kept across refactorizations go to the history first
        hist = run.history
        rows = hist.n if hist is not None else 0
        start = self.segments[-1].stop if self.segments else 0
        segments = list(self.segments)
        if rows > start:
            segments.append(self._write_segment(hist, start, rows))
        values = {
            "phase": run.phase_index, "k": k, "w_ref": w_ref, "wd_ref": wd_ref,
            "phase_omega": run.phase_omega, "e_start": run.e_start,
            "rk4_substeps": run.rk4_substeps, "halvings": run.halvings,
            "factorizations": run.factorizations, "rows": rows, "t": float(st.t[0]),
            "ratio": run.ratio, "dt_changes": run.dt_changes,
        }  # fmt: skip
        for j in range(7):  # grid steps taken at each step ratio (adaptive steps)
            values[f"ratio_steps_{1 << j}"] = run.ratio_steps.get(1 << j, 0)
        records = _records(run, st)
        stats = run.drop.stats
        events = run.event_rows()  # the held tail of undecided rows is saved, not written

        def write(f: h5py.File) -> None:
            a = f.attrs
            a["program"], a["format"] = PROGRAM, FORMAT
            a["created"] = datetime.now(UTC).isoformat(timespec="seconds")
            a["deck_sha256"], a["code_version"] = self.ident.deck_sha256, self.ident.code_version
            for name in BOOKKEEPING:
                a[name] = float(values[name])
            g = f.create_group("records")
            for name, rec in records.items():
                d = g.create_dataset(name, data=rec.buf)
                d.attrs["fields"] = json.dumps(list(rec._fields[1:]))
            g = f.create_group("drop_stats")
            for name in stats._fields:
                g.create_dataset(name, data=getattr(stats, name))
            f.create_dataset("aux", data=run.aux)
            if run.end_window is not None:
                g = f.create_group("end_window")
                for name, arr in run.end_window.to_arrays(stats).items():
                    g.create_dataset(name, data=arr)
            if events is not None:
                g = f.create_group("event_rows")
                for name, arr in events.to_arrays().items():
                    g.create_dataset(name, data=arr)
            keys = np.array(list(run.cache), dtype=float).reshape(-1, 3)
            f.create_dataset("cache_keys", data=keys)
            s = f.create_group("segments")
            s.create_dataset("name", data=[x.name for x in segments], dtype=h5py.string_dtype())
            s.create_dataset("start", data=np.array([x.start for x in segments], dtype=np.int64))
            s.create_dataset("stop", data=np.array([x.stop for x in segments], dtype=np.int64))
            s.create_dataset("digest", data=[x.digest for x in segments], dtype=h5py.string_dtype())

        _sealed_h5(self.path, write)
        self.segments = segments
        self.written += 1
        self._collect_garbage()

    def _collect_garbage(self) -> None:
        """Remove the segments no checkpoint refers to (an earlier run's, a killed write's)."""
        keep = {s.name for s in self.segments}
        for p in self.folder.glob("history-*.h5"):
            if p.name not in keep:
                p.unlink(missing_ok=True)

    def restore(self, run: Any, st: Any, build: Callable[..., object]) -> tuple:
        """Overwrite the run's records, statistics and contact table with the saved ones,
        rebuild the factorization cache (``build(*key)``, deterministic) and the counters;
        return (e_start, k, (w_ref, wd_ref)) to continue from."""
        s = self.saved
        assert s is not None
        for name, rec in _records(run, st).items():
            _put(s, f"record '{name}'", rec.buf, s.records[name])
        stats = run.drop.stats
        if set(s.stats) != set(stats._fields):
            raise _bad(s.path, "its drop statistics have other fields than this code's")
        for name in stats._fields:
            _put(s, f"drop statistic '{name}'", getattr(stats, name), s.stats[name])
        _put(s, "contact table", run.aux, s.aux)
        if (run.end_window is None) != (s.end_window is None):
            raise _bad(s.path, "its final-window blocks do not match this run's stop_speed")
        if run.end_window is not None:
            run.end_window.load_arrays(s.end_window)  # type: ignore[arg-type]
        events = run.event_rows()
        if (events is None) != (s.event_rows is None):
            raise _bad(s.path, "its event-row state does not match this run's output thinning")
        if events is not None:
            events.load_arrays(s.event_rows)  # type: ignore[arg-type]
        run.cache.clear()
        for key in s.cache_keys:
            build(*key)
        v = s.values
        run.rk4_substeps = int(v["rk4_substeps"])
        run.halvings = int(v["halvings"])
        run.factorizations = int(v["factorizations"])
        run.ratio, run.dt_changes = int(v["ratio"]), int(v["dt_changes"])
        run.ratio_steps = {
            1 << j: int(v[f"ratio_steps_{1 << j}"])
            for j in range(7)
            if v[f"ratio_steps_{1 << j}"] > 0
        }
        self.saved = None
        return v["e_start"], int(v["k"]), (v["w_ref"], v["wd_ref"])

    def finish(self, status: str) -> None:
        """After the results file is written: remove the checkpoint of a finished run (an
        interrupted one keeps it for ``--resume``)."""
        if status == "interrupted":
            return
        self.path.unlink(missing_ok=True)
        self.segments = []
        if self.folder.is_dir():
            self._collect_garbage()
            try:
                self.folder.rmdir()
            except OSError:  # a live writer's temporary or a user's file: leave the folder
                pass


def _records(run: Any, st: Any) -> dict[str, Any]:
    return dict(zip(RECORDS, (st, run.bk, run.wk, run.acc, run.cnt), strict=True))


def _put(s: Saved, what: str, dst: np.ndarray, src: np.ndarray) -> None:
    if dst.shape != src.shape or dst.dtype != src.dtype:
        raise _bad(
            s.path,
            f"{what} is {src.dtype}{list(src.shape)}, this run's {dst.dtype}{list(dst.shape)}",
        )
    dst[...] = src
