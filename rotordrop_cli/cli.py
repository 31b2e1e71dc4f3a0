"""The ``rotordrop`` command line. Only this module touches typer and paths given by users."""

import errno
import os
import sys
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from rotordrop_cli import __version__
from rotordrop_cli.analyses import AnalysisError
from rotordrop_cli.deck.loader import DeckError, load_deck

if TYPE_CHECKING:
    from rich.console import Console

app = typer.Typer(
    help="rotordrop: rotordynamics and auxiliary-bearing drop simulation for AMB machinery.\n\n"
    "Example: rotordrop run decks/nedo.toml",
    no_args_is_help=True,
    add_completion=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # plain click help: flags shown as flags, no boxes to wrap
)


class _Stream:
    """stdout or stderr; its Rich console is made on first use (``validate`` never loads Rich)."""

    def __init__(self, stderr: bool = False):
        self.stderr = stderr
        self._rich: Console | None = None

    @property
    def rich(self) -> "Console":
        if self._rich is None:
            from rich.console import Console

            self._rich = Console(stderr=self.stderr, soft_wrap=True)
        return self._rich

    def print(self, *objects: Any, **options: Any) -> None:
        self.rich.print(*objects, **options)


err = _Stream(stderr=True)
out = _Stream()

EXIT_INPUT = 2


def _show_version(value: bool) -> None:
    if value:
        print(f"rotordrop {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_show_version, is_eager=True, help="Print the version and exit"
        ),
    ] = False,
) -> None:
    """rotordrop: rotordynamics and auxiliary-bearing drop simulation for AMB machinery.

    Example: rotordrop run decks/nedo.toml
    """


def _fail(message: str) -> typer.Exit:
    """Print ``error: <line>`` for each line (user text never read as markup); exit 2."""
    from rich.text import Text

    for line in message.splitlines():
        text = Text.assemble(("error:", "bold red"), " ", line)
        err.print(text, highlight=False, soft_wrap=True)
    return typer.Exit(EXIT_INPUT)


def _say(stream: _Stream, text: str) -> None:
    """Print user-derived text as it is (no Rich markup, emoji codes, highlighting or wrap).

    Plain ``print`` unless the stream's Rich console exists (a progress display may be
    live on it: Rich prints above it).
    """
    if stream._rich is None:
        print(text, file=sys.stderr if stream.stderr else sys.stdout, flush=True)
    else:
        stream.rich.print(text, markup=False, emoji=False, highlight=False, soft_wrap=True)


def _writable_folder(folder: Path, option: str = "--out") -> None:
    """Make ``folder`` (if missing) and check a file can be created in it; else exit 2."""
    try:
        if folder.exists() and not folder.is_dir():
            raise _fail(f"{option} {folder}: exists and is not a folder")
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".rotordrop-write-test-", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except (OSError, ValueError) as exc:
        why = getattr(exc, "strerror", None) or str(exc)
        raise _fail(f"{option} {folder}: cannot write there ({why})") from None


def _write_failure(exc: OSError, where: Path) -> typer.Exit:
    """A clear one-line error for an OSError while writing outputs (disk full, read-only)."""
    name = errno.errorcode.get(exc.errno or 0, "")
    why = exc.strerror or str(exc) or type(exc).__name__
    hint = {
        "ENOSPC": "; free some space or write elsewhere with --out",
        "EDQUOT": "; the disk quota is exhausted: free some space or use --out",
        "EROFS": "; the file system is read-only: write elsewhere with --out",
    }.get(name, "")
    return _fail(f"{where}: cannot write the outputs: {why}{f' ({name})' if name else ''}{hint}")


UNITS_HELP = (
    "Units of the printed summary and the plot axes: si (N, um, m, kg) or us (lbf, mil, in, "
    "lb); speeds in rpm either way; the HDF5 file stays SI"
)


def _units(text: str) -> Any:
    """The --units value as 'si' / 'us', or a located error (exit 2)."""
    from rotordrop_cli.results.units_out import parse_units

    try:
        return parse_units(text)
    except ValueError as exc:
        raise _fail(f"--units: {exc}") from None


def _interrupted(result: object) -> bool:
    tr = getattr(result, "results", {}).get("transient")
    return getattr(tr, "status", None) == "interrupted"


@app.command()
def run(
    deck: Annotated[Path, typer.Argument(help="Deck file (.toml, .yaml)")],
    out_dir: Annotated[
        Path | None, typer.Option("--out", "-o", help="Output folder (default out/<deck name>)")
    ] = None,
    plots: Annotated[
        bool, typer.Option("--plots/--no-plots", help="Write PNG plots (--no-plots: HDF5 only)")
    ] = True,
    refine: Annotated[int, typer.Option(help="Split every deck element into N elements")] = 1,
    sets: Annotated[
        list[str] | None,
        typer.Option(
            "--set",
            metavar="PATH=VALUE",
            help="PATH=VALUE, repeatable: change one deck value for this run, with the syntax "
            "and aliases of 'rotordrop sweep --set' (speed.start=30000rpm, aux.mu=0.1, "
            "analyses.transient.t_end=0.1s)",
        ),
    ] = None,
    units: Annotated[str, typer.Option("--units", metavar="si|us", help=UNITS_HELP)] = "si",
    resume: Annotated[
        bool,
        typer.Option(
            "--resume",
            help="Continue the transient from <out>/<deck>.checkpoint.h5 (deck option "
            "checkpoint_every), bit-identical to an uninterrupted run; starts from the "
            "beginning when there is no checkpoint",
        ),
    ] = False,
) -> None:
    """Run the analyses of a deck; write <out>/<deck>.h5 and PNG plots.

    Ctrl-C stops the run: what was computed is kept (status "interrupted"),
    plots are skipped, exit code 130. With checkpoint_every in the deck a killed
    or interrupted run continues from its last checkpoint with --resume.

    Example: rotordrop run decks/nedo.toml --out out/nedo --set speed.start=40000rpm
    """
    from rotordrop_cli import runner
    from rotordrop_cli.cli_progress import RunProgress, is_terminal
    from rotordrop_cli.deck.size import size_problem
    from rotordrop_cli.results.errors import ResultsWriteError

    no_plots = not plots
    system = _units(units)
    try:
        if sets:  # the sweep package is imported only for --set
            from rotordrop_cli.sweep.params import SweepError
            from rotordrop_cli.sweep.plan import load_with_sets

            try:
                loaded = load_with_sets(deck, sets)
            except SweepError as exc:  # a bad --set
                raise _fail(f"{deck}: {exc}") from None
        else:
            loaded = load_deck(deck)
    except DeckError as exc:
        raise _fail(str(exc)) from None
    if refine < 1:
        raise _fail("--refine must be >= 1")
    if (why := size_problem(loaded.deck, refine)) is not None:
        raise _fail(f"{deck}: {why}")
    folder = out_dir or Path("out") / deck.stem
    _writable_folder(folder)
    path = folder / f"{deck.stem}.h5"
    steps = runner.planned_analyses(loaded)
    written = [path]
    try:
        # a Rich bar in a terminal; plain lines (and no Rich import) elsewhere
        console = err.rich if is_terminal(sys.stderr) else None
        with RunProgress(console, 1 + len(steps) + (0 if no_plots else 1)) as progress:
            progress.step("model")
            try:
                result = runner.run(
                    loaded,
                    path,
                    refine=refine,
                    on_step=progress.step,
                    on_progress=progress.progress,
                    resume=resume,
                    on_message=lambda text: _say(err, text),
                )
            except AnalysisError as exc:
                raise _fail(f"{deck}: {exc}") from None
            except ResultsWriteError as exc:  # disk full, read-only: nothing left behind
                raise _fail(str(exc)) from None
            for p in result.stale_removed:
                _say(err, f"removed {p} (temporary of a killed run)")
            interrupted = _interrupted(result)
            if not no_plots and not interrupted:
                progress.step("plots")
                written += _plots(result, loaded, path, folder, deck.stem, system)
    except KeyboardInterrupt:
        _say(err, f"interrupted (Ctrl-C) before {path} was written; no outputs")
        raise typer.Exit(130) from None
    except OSError as exc:
        raise _write_failure(exc, folder) from None
    except MemoryError:
        _say(err, f"error: {deck}: out of memory; use a smaller model (--refine) or fewer speeds")
        raise typer.Exit(1) from None
    from rotordrop_cli.results.summary import format_summary, summarize

    _say(out, format_summary(summarize(path), system))
    for p in written:
        _say(out, f"wrote {p}")
    _say(out, progress.wall_line())
    if interrupted:
        ckpt = path.with_name(f"{path.stem}.checkpoint.h5")
        more = f"; --resume continues from {ckpt}" if ckpt.exists() else ""
        _say(err, f"interrupted (Ctrl-C): results up to then kept in {path}; plots skipped{more}")
        raise typer.Exit(130)


def _plots(
    result: Any, loaded: Any, path: Path, folder: Path, stem: str, units: Any = "si"
) -> list[Path]:
    """Every plot of a finished run (PNG files in ``folder``), axes in ``units``."""
    from rotordrop_cli.plots import write_foundation_plots

    written = write_foundation_plots(
        result.model,
        result.results.get("static"),
        result.results.get("critical_speed_map"),
        folder,
        stem,
        units=units,
    )
    if "stability" in result.results or "unbalance_response" in result.results:
        from rotordrop_cli.plots import write_stability_plots

        st_opt = loaded.deck.analyses.stability
        written += write_stability_plots(
            result.model,
            result.results.get("stability"),
            result.results.get("unbalance_response"),
            folder,
            stem,
            plot_modes=st_opt.plot_modes if st_opt is not None else 0,
        )
    if "transient" in result.results:  # reads the history from the finished file
        from rotordrop_cli.plots import write_transient_plots

        written += write_transient_plots(
            result.model,
            result.transient,
            result.history,
            folder,
            stem,
            static=result.static,
            units=units,
            critical_map=result.results.get("critical_speed_map"),
            temperature_limit=loaded.deck.assessment.max_temperature,
        )
        from rotordrop_cli.plots.thermal import write_thermal_plots

        written += write_thermal_plots(
            result.transient,
            folder,
            stem,
            limit=loaded.deck.assessment.max_temperature,
            title=loaded.deck.meta.title,
        )
    return written


@app.command()
def validate(deck: Annotated[Path, typer.Argument(help="Deck file (.toml, .yaml)")]) -> None:
    """Check a deck against the schema and its cross-references; exit 2 if it is invalid.

    Example: rotordrop validate decks/nedo.toml
    """
    from rotordrop_cli.entry import DeckTooLarge, validation_line

    try:
        line = validation_line(deck)
    except (DeckError, DeckTooLarge) as exc:
        raise _fail(str(exc)) from None
    _say(out, line)


@app.command()
def schema(
    out_dir: Annotated[Path, typer.Option("--out", "-o", help="Folder for the JSON Schema")] = Path(
        "schemas"
    ),
) -> None:
    """Write the deck JSON Schema (schemas/deck.schema.json).

    Example: rotordrop schema --out schemas
    """
    from rotordrop_cli.deck.json_schema import write_schemas

    try:
        paths = write_schemas(out_dir)
    except OSError as exc:
        raise _write_failure(exc, out_dir) from None
    for p in paths:
        _say(out, f"wrote {p}")


@app.command()
def summary(
    results: Annotated[
        Path, typer.Argument(help="Results file written by 'rotordrop run', or a sweep folder")
    ],
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON for scripts and CI")] = False,
    fail_on: Annotated[
        str | None,
        typer.Option(
            "--fail-on",
            help="Exit 1 when the drop verdict is 'fail' (--fail-on fail) or is not 'pass' "
            "(--fail-on inconclusive)",
        ),
    ] = None,
    units: Annotated[
        str,
        typer.Option(
            "--units",
            metavar="si|us",
            help="Units of the text and the JSON numbers: si or us (JSON keys name the unit: "
            "peak_force_N / peak_force_lbf, max_radius_m / max_radius_mil); speeds in rpm either "
            "way",
        ),
    ] = "si",
) -> None:
    """Print the headline figures of a results file (or the case table of a sweep folder).

    Example: rotordrop summary out/nedo/nedo.h5 --json --fail-on inconclusive
    """
    if fail_on not in (None, "fail", "inconclusive"):
        raise _fail(f"--fail-on: give 'fail' or 'inconclusive' (got '{fail_on}')")
    system = _units(units)
    from rotordrop_cli.results.errors import ResultsFileError
    from rotordrop_cli.results.summary import format_summary, summarize, to_json

    if results.is_dir():
        if system != "si":
            raise _fail(f"{results}: --units {system}: a sweep folder's table is in SI only")
        _sweep_summary(results, as_json)
        return
    if not results.is_file():
        raise _fail(f"{results}: no such results file")
    try:
        s = summarize(results)
    except ResultsFileError as exc:
        raise _fail(str(exc)) from None
    if as_json:
        print(to_json(s, system))
    else:
        _say(out, format_summary(s, system))
    verdict = s.get("transient", {}).get("verdict")  # drop verdict gate for CI
    if fail_on is not None and verdict is not None:
        if verdict == "fail" or (fail_on == "inconclusive" and verdict != "pass"):
            raise typer.Exit(1)


def _sweep_summary(folder: Path, as_json: bool) -> None:
    from rotordrop_cli.sweep import SweepError, format_sweep_summary, sweep_summary

    try:
        s = sweep_summary(folder)
    except (OSError, ValueError, KeyError, SweepError) as exc:
        raise _fail(f"{folder}: not a rotordrop sweep folder ({exc})") from None
    if as_json:
        from rotordrop_cli.results.summary import to_json

        print(to_json(s))
    else:
        _say(out, format_sweep_summary(s))


@app.command()
def sweep(
    deck: Annotated[Path, typer.Argument(help="Base deck (.toml, .yaml); may hold a sweep table")],
    sets: Annotated[
        list[str] | None,
        typer.Option(
            "--set",
            metavar="PATH=VALUES",
            help="PATH=VALUES, repeatable. VALUES: START:STOP:N [UNIT] (N values, ends "
            "included), V1,V2,... [UNIT], or START:STOP [UNIT] with --sample. PATH: a deck path "
            "(analyses.transient.speed.start, aux_bearings[0].contact.layers[0].mu, "
            "imbalances[*].angle) or an alias: speed.start (drop speed), speed.KEY, drop.KEY, "
            "transient.KEY, aux.mu (every friction coefficient), aux.KEY, imbalance.KEY",
        ),
    ] = None,
    out_dir: Annotated[
        Path | None, typer.Option("--out", "-o", help="Sweep folder (default out/<deck>-sweep)")
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option(help="Local worker processes (default: every core; 0: in this process)"),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(
            help="Dask scheduler address, e.g. tcp://head:8786: run the cases on that cluster "
            "(the sweep folder must be on a file system every worker sees)",
            envvar="ROTORDROP_SCHEDULER",
        ),
    ] = None,
    sample: Annotated[
        str | None,
        typer.Option(help="grid (default: every combination), lhs (Latin hypercube) or random"),
    ] = None,
    samples: Annotated[int | None, typer.Option(help="Number of cases for --sample")] = None,
    seed: Annotated[int | None, typer.Option(help="Random seed for --sample (default 0)")] = None,
    force: Annotated[bool, typer.Option("--force", help="Rerun cases that have results")] = False,
    plots: Annotated[
        bool, typer.Option("--plots/--no-plots", help="Write the sweep plots (PNG)")
    ] = True,
    dry_run: Annotated[
        bool, typer.Option("--dry-run", help="List the cases and stop (nothing written)")
    ] = False,
) -> None:
    """Run a deck over a grid or a sample of drop conditions; resume where it stopped.

    Each case is a complete deck in <out>/cases/<id>/ with its result.h5 and log.txt;
    <out>/summary.csv, summary.h5 and the plots cover every case. Rerunning skips the
    cases whose results match their deck.

    Example: rotordrop sweep decks/nedo.toml --set speed.start=10000:50000:21rpm --workers 2
    """
    from rich.markup import escape
    from rich.progress import (
        BarColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from rotordrop_cli.sweep import (
        SweepError,
        build_table,
        format_sweep_summary,
        plan_sweep,
        run_sweep,
        sweep_summary,
        write_csv,
        write_hdf5,
    )
    from rotordrop_cli.sweep.execute import stop_process_helpers

    try:
        plan = plan_sweep(deck, sets or [], sample, samples, seed)
    except (DeckError, SweepError) as exc:
        raise _fail(str(exc)) from None
    labels = [p.label for p in plan.parameters]
    if dry_run:
        for case in plan.cases:
            where = ", ".join(f"{n} = {v}" for n, v in zip(labels, case.values, strict=True))
            out.print(f"{case.id}  {where}", highlight=False, markup=False)
        out.print(f"{len(plan.cases)} cases ({plan.method})", highlight=False)
        return
    folder = out_dir or Path("out") / f"{deck.stem}-sweep"
    _writable_folder(folder)
    counts: dict[str, int] = {}
    with Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total} cases"),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        console=err.rich,
        transient=True,
    ) as progress:
        task = progress.add_task("starting", total=None)

        def on_start(n_run: int, n_skipped: int) -> None:
            if n_skipped:
                err.print(
                    f"{n_skipped} of {n_run + n_skipped} cases have results: skipped "
                    "(--force reruns them)",
                    highlight=False,
                )
            progress.update(task, total=n_run, description="sweep")

        def on_case(rec: dict) -> None:
            counts[rec["status"]] = counts.get(rec["status"], 0) + 1
            text = ", ".join(f"{n} {k}" for k, n in sorted(counts.items()))
            progress.update(task, advance=1, description=f"sweep ({text})")

        try:
            outcome = run_sweep(
                plan,
                folder,
                workers=workers,
                scheduler=scheduler,
                force=force,
                on_start=on_start,
                on_case=on_case,
            )
        except SweepError as exc:
            raise _fail(str(exc)) from None
        except OSError as exc:
            raise _write_failure(exc, folder) from None
        finally:
            stop_process_helpers()  # no fork server or resource tracker outlives the sweep
    table = build_table(folder)
    written = [write_csv(table), write_hdf5(table)]
    if plots:
        from rotordrop_cli.plots.sweep import write_sweep_plots

        written += write_sweep_plots(table)
    out.print(
        format_sweep_summary(sweep_summary(folder, table)),
        highlight=False,
        markup=False,
        soft_wrap=True,
    )
    for p in written:
        out.print(f"wrote {p}", highlight=False, markup=False)
    _say(
        out,
        f"{len(outcome.ran)} cases ran, {len(outcome.skipped)} skipped"
        + (f", {len(outcome.reused)} reused" if outcome.reused else "")
        + f" ({outcome.executor}); case logs in {folder / 'cases'}/<id>/log.txt",
    )
    if outcome.interrupted:
        err.print("[bold yellow]interrupted:[/] rerun the same command to run the missing cases")
        raise typer.Exit(130)
    if outcome.failed:
        err.print(
            f"[bold red]{len(outcome.failed)} case(s) failed:[/] "
            f"{escape(', '.join(outcome.failed))} (status and error in the table, traceback in "
            "their log.txt)"
        )
        raise typer.Exit(1)


@app.command()
def index(
    folder: Annotated[Path, typer.Argument(help="Reports folder with one sub-folder per run")],
) -> None:
    """Write <folder>/index.md over the runs <folder>/<name>/<name>.h5.

    Runs of the paper decks get the paper comparison; other runs a list of their headline
    numbers and plots. Unreadable .h5 files are skipped with a warning.

    Example: rotordrop index reports
    """
    import warnings

    from rotordrop_cli.report import UnreadableRun, write_index

    if not folder.is_dir():
        raise _fail(f"{folder}: no such folder")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UnreadableRun)
        path = write_index(folder)
    for w in caught:
        err.print(f"warning: {w.message}", highlight=False, markup=False, soft_wrap=True)
    _say(out, f"wrote {path}")


@app.command()
def new(
    deck: Annotated[Path, typer.Argument(help="Deck file to write (.toml)")] = Path("rotor.toml"),
    title: Annotated[str, typer.Option(help="meta.title of the deck")] = "my rotor",
    force: Annotated[bool, typer.Option("--force", help="Overwrite an existing file")] = False,
) -> None:
    """Write a commented starter deck (a rotor on two AMBs dropped onto two aux bearings).

    Example: rotordrop new my_rotor.toml --title "compressor rotor"
    """
    from rotordrop_cli.deck.schema import Meta
    from rotordrop_cli.deck.starter import starter_deck

    if deck.suffix.lower() != ".toml":
        raise _fail(f"{deck}: the starter deck is TOML: give a name ending in .toml")
    try:
        Meta(title=title)
    except ValueError as exc:  # pydantic's ValidationError: the title's own rule
        why = exc.errors()[0]["msg"] if hasattr(exc, "errors") else str(exc)
        why = why.removeprefix("Value error, ")
        raise _fail(f"--title: {why}") from None
    if deck.exists() and not force:
        raise _fail(f"{deck}: exists; give another name or --force to overwrite it")
    text = starter_deck(deck.name, title)
    tmp = deck.with_name(f".{deck.name}.tmp-{os.getpid()}")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, deck)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise _write_failure(exc, deck) from None
    _say(
        out,
        f"wrote {deck}: check it with 'rotordrop validate {deck}', run it with "
        f"'rotordrop run {deck}'",
    )


@app.command()
def version() -> None:
    """Print the program version.

    Example: rotordrop version
    """
    out.print(f"rotordrop {__version__}")


if __name__ == "__main__":
    app()
