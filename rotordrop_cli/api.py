"""The Python API for notebooks and scripts: load a deck, run it, get result objects.

>>> import rotordrop_cli as rd
>>> deck = rd.load_deck("decks/nedo.toml", set={"speed.start": "40000 rpm"})
>>> out = rd.run(deck, "out/nedo_40k.h5")
>>> out.transient.peak_force, out.history.time, out.history.force_x
>>> rd.plots.plot_bearing_force(out.model, out.history, out.transient, 0)

``--set`` paths and values are those of ``rotordrop run --set`` / ``rotordrop sweep
--set`` (README "Sweeps"), one value per path.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Mapping
from pathlib import Path

from rotordrop_cli.deck.loader import DeckError, LoadedDeck, parse_deck
from rotordrop_cli.deck.loader import load_deck as _load_file
from rotordrop_cli.runner import RunOutput
from rotordrop_cli.runner import run as _run


def load_deck(path: str | Path, set: Mapping[str, object] | None = None) -> LoadedDeck:  # noqa: A002
    """Load and validate a deck file, with ``set`` overrides ``{"path": value}`` applied.

    Raises :class:`~rotordrop_cli.deck.loader.DeckError` (one line per problem) for an
    invalid deck or override.
    """
    if not set:
        return _load_file(path)
    from rotordrop_cli.sweep.params import SweepError
    from rotordrop_cli.sweep.plan import plan_sweep

    items = [f"{k}={v}" for k, v in set.items()]
    try:
        plan = plan_sweep(path, items)
    except SweepError as exc:
        raise DeckError(str(path), [("set", str(exc))]) from None
    if len(plan.cases) != 1:
        raise DeckError(
            str(path),
            [("set", f"one value per path (these give {len(plan.cases)} cases: use a sweep)")],
        )
    text = plan.cases[0].deck_text
    deck = parse_deck(text, "toml", str(path))
    return LoadedDeck(deck, text, str(path), hashlib.sha256(text.encode()).hexdigest())


def run(
    deck: LoadedDeck | str | Path,
    path: str | Path,
    *,
    refine: int = 1,
    on_progress: Callable[[str, float, float], None] | None = None,
    resume: bool = False,
) -> RunOutput:
    """Run every analysis of ``deck`` (a loaded deck or a deck file) and write ``path``.

    Returns the :class:`~rotordrop_cli.runner.RunOutput`: ``out.model``, one result object
    per analysis (``out.static``, ``out.critical_speed_map``, ``out.stability``,
    ``out.unbalance_response``, ``out.transient``; None when not run), ``out.history``
    (the transient time history as arrays, read on first use) and ``out.path``.
    ``resume``: continue from the checkpoint next to ``path`` (README "Checkpoints and
    resume"; the deck's ``checkpoint_every`` writes them).
    """
    loaded = deck if isinstance(deck, LoadedDeck) else _load_file(deck)
    return _run(loaded, Path(path), refine=refine, on_progress=on_progress, resume=resume)
