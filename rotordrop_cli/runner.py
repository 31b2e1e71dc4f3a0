"""Run the analyses a deck asks for and write one results file.

This is the pipeline in one place: deck -> model -> analyses -> HDF5. It
knows nothing of the command line or of plots.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

from threadpoolctl import threadpool_limits

from rotordrop_cli.analyses import AnalysisError
from rotordrop_cli.deck.loader import LoadedDeck
from rotordrop_cli.deck.size import size_problem
from rotordrop_cli.model.rotor import RotorModel, compile_model
from rotordrop_cli.results.hdf5 import open_results, write_model, write_result
from rotordrop_cli.results.sink import check as check_written
from rotordrop_cli.version import code_version

if TYPE_CHECKING:  # the history modules are imported by transient runs only (start-up)
    from rotordrop_cli.results.history import TransientHistory

#: analyses in run order (deck key under [analyses])
ORDER = ("static", "critical_speed_map", "stability", "unbalance_response", "transient")


@dataclass
class RunOutput:
    """What :func:`run` computed: the model, result objects by analysis name, the file.

    ``history`` (the transient time history as arrays) is read from the file on first use.
    """

    model: RotorModel
    results: dict[str, Any]
    path: Path
    stale_removed: tuple[Path, ...] = ()

    def __getattr__(self, name: str) -> Any:
        """``out.static``, ``out.transient`` ...: the result of that analysis (or None)."""
        if name in ORDER:
            return self.results.get(name)
        raise AttributeError(name)

    @cached_property
    def history(self) -> TransientHistory | None:
        from rotordrop_cli.results.history import read_history

        return read_history(self.path) if "transient" in self.results else None


# Each analysis module is imported when a deck asks for it (start-up: the transient
# pulls in numba, the others scipy's solvers); the names stay module attributes.


def solve_static(model: RotorModel, options: Any) -> Any:
    from rotordrop_cli.analyses.static import solve_static as solve

    return solve(model, options)


def solve_critical_speed_map(model: RotorModel, options: Any) -> Any:
    from rotordrop_cli.analyses.critical_speeds import solve_critical_speed_map as solve

    return solve(model, options)


def solve_stability(model: RotorModel, options: Any) -> Any:
    from rotordrop_cli.analyses.stability import solve_stability as solve

    return solve(model, options)


def solve_unbalance_response(model: RotorModel, options: Any) -> Any:
    from rotordrop_cli.analyses.unbalance import solve_unbalance_response as solve

    return solve(model, options)


def solve_transient(
    model: RotorModel,
    options: Any,
    history: Any,
    progress: Any,
    assessment: Any = None,
    checkpoint: Any = None,
) -> Any:
    from rotordrop_cli.analyses.transient import solve_transient as solve

    return solve(model, options, history, progress, assessment, checkpoint)


def checkpointer(
    loaded: LoadedDeck, path: Path, refine: int, resume: bool, say: Callable[[str], None]
) -> Any:
    """The transient's checkpointer (README "Checkpoints and resume"), None without one;
    on ``resume`` the checkpoint is loaded and checked here, before any output is written."""
    opt = loaded.deck.analyses.transient
    if opt is None or (opt.checkpoint_every is None and not resume):
        return None
    from rotordrop_cli.analyses.transient.checkpoint import Checkpointer, identity

    return Checkpointer.for_run(path, identity(loaded.deck, refine), opt, resume, say)


def planned_analyses(loaded: LoadedDeck) -> list[str]:
    """Names of the analyses the deck asks for, in run order."""
    a = loaded.deck.analyses
    return [name for name in ORDER if getattr(a, name) is not None]


def run(
    loaded: LoadedDeck,
    path: Path,
    refine: int = 1,
    on_step: Callable[[str], None] | None = None,
    on_progress: Callable[[str, float, float], None] | None = None,
    resume: bool = False,
    on_message: Callable[[str], None] | None = None,
) -> RunOutput:
    """Compile the model, run every requested analysis, write ``path`` atomically.

    ``on_step(name)`` is called as each analysis starts; ``on_progress(name,
    done, total)`` while a long one (the transient) runs. A transient that
    stops early (diverged, Ctrl-C) sets the file status and keeps its data.
    A model too large for the memory (:func:`~rotordrop_cli.deck.size.size_problem`)
    raises :class:`AnalysisError` before anything is allocated.

    A transient with ``checkpoint_every`` writes checkpoints next to ``path``; ``resume``
    continues from the last one (a checkpoint of another deck or code version raises
    :class:`~rotordrop_cli.analyses.transient.checkpoint.CheckpointError`; without one the
    run starts from the beginning); ``on_message(text)`` tells which.
    """
    deck = loaded.deck
    if (too_large := size_problem(deck, refine)) is not None:
        raise AnalysisError(too_large)
    model = compile_model(deck, refine=refine)
    ckpt = checkpointer(loaded, Path(path), refine, resume, on_message or (lambda s: None))
    results: dict[str, Any] = {}
    stale: list[Path] = []

    solvers: dict[str, Callable[[], Any]] = {
        "static": lambda: solve_static(model, deck.analyses.static),
        "critical_speed_map": lambda: solve_critical_speed_map(
            model, deck.analyses.critical_speed_map
        ),
        "stability": lambda: solve_stability(model, deck.analyses.stability),
        "unbalance_response": lambda: solve_unbalance_response(
            model, deck.analyses.unbalance_response
        ),
    }

    def transient(f: Any) -> Any:
        from rotordrop_cli.results.stream import HistoryWriter

        opt = deck.analyses.transient
        n_axes = 2 * sum(a.controller.model == "force_current" for a in model.ambs)
        hist = HistoryWriter(
            f.create_group("transient").create_group("history"),
            model.n_stations,
            len(model.aux_bearings),
            n_axes,
            aux_names=[a.name for a in model.aux_bearings],
            amb_axes=[
                f"{a.name} {axis}"
                for a in model.ambs
                if a.controller.model == "force_current"
                for axis in "xy"
            ],
            station_z=model.station_z,
            check=lambda: check_written(f),
        )
        if ckpt is not None:
            ckpt.restore_history(hist)
        progress = None
        if on_progress is not None:

            def progress(t: float) -> None:
                on_progress("transient", t, opt.t_end)

        extra = {"checkpoint": ckpt} if ckpt is not None else {}
        r = solve_transient(model, opt, hist, progress, deck.assessment, **extra)
        if r.status != "ok":
            f.attrs["status"] = r.status
            f.attrs["message"] = r.message
        return r

    # single-threaded BLAS: faster on these matrix sizes and bit-reproducible (a run gives
    # the same numbers alone, in a sweep worker or on a Dask cluster)
    with (
        threadpool_limits(limits=1),
        open_results(
            path,
            deck_text=loaded.text,
            deck_source=loaded.source,
            deck_sha256=loaded.sha256,
            title=deck.meta.title,
            on_stale=stale.append,
        ) as f,
    ):
        f.attrs["code_version"] = code_version()
        write_model(f, model)
        for name in planned_analyses(loaded):
            if on_step:
                on_step(name)
            results[name] = transient(f) if name == "transient" else solvers[name]()
            write_result(f, name, results[name])
            check_written(f)
            if f.attrs["status"] != "running":
                break
    if ckpt is not None and "transient" in results:
        ckpt.finish(results["transient"].status)
    return RunOutput(model, results, Path(path), tuple(stale))
