"""Fuzz the deck input (issue 13): bad decks mutated from every committed deck.

Each example takes a deck of ``decks/`` or ``tests/decks/`` (``extends``
resolved), changes one value, key or list somewhere in it (a wrong type, NaN,
inf, a huge number, a bad unit string, Rich markup, a deleted required key, an
unknown key, ...), writes it as TOML or YAML and runs ``rotordrop validate`` on
it, the entry the CLI uses. Either the deck is accepted (exit 0, every number
in it finite) or it is refused with exit 2 and located one-line errors; never
a traceback. The fast suite runs 500 derandomized examples; ``make test-slow``
runs 2000 random ones.
"""

from __future__ import annotations

import copy
import math
import re
import tempfile
from pathlib import Path
from typing import Any

import pytest
import tomli_w
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from rotordrop_cli.cli import app
from rotordrop_cli.deck import DeckError, load_deck
from rotordrop_cli.deck.loader import MAX_LINE, read_deck_data

ROOT = Path(__file__).parent.parent
FILES = sorted([*(ROOT / "decks").glob("*.toml"), *(ROOT / "tests" / "decks").glob("*.toml")])
BASES = {p.name: read_deck_data(p)[0] for p in FILES}
cli = CliRunner()
WORK = Path(tempfile.mkdtemp(prefix="rotordrop-fuzz-"))

Path_ = tuple[str | int, ...]


def _paths(data: Any, here: Path_ = ()) -> list[Path_]:
    """Every node of the deck data (tables, lists and values), as key/index paths."""
    out: list[Path_] = [here]
    if isinstance(data, dict):
        for k, v in data.items():
            out += _paths(v, (*here, k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out += _paths(v, (*here, i))
    return out


PATHS = {name: _paths(data)[1:] for name, data in BASES.items()}

BAD_STRINGS = [
    "4,5 mm",
    "0,15 mm",
    "[1e9, 1e10] N/m",
    "2 3 m",
    "1.5.3 m",
    "0*1e999 m",
    "10**10**10 m",
    "10**400 m",
    "1e999 m",
    "nan m",
    "inf",
    "1 furlong/fortnight",
    "5 kg",
    "",
    "   ",
    "m",
    "1 m^2^3",
    "1 (m",
    "x" * 3000,
    "1 " + "q" * 300,
    "[/]",
    "[bold]x[/bold]",
    "[link=file:///]x",
    "caf\u00e9 \u202e \x01",
    "1e-400 m",
    "-0 m",
    "5 mil",
    "1 lbf*s/in",
]
BAD_VALUES: list[Any] = [
    float("nan"),
    float("inf"),
    float("-inf"),
    1e308,
    -1e308,
    5e-324,
    10**30,
    10**400,
    -(10**19),
    0,
    -1,
    0.0,
    -0.5,
    True,
    False,
    [],
    {},
    [1, 2],
    {"a": 1},
    [float("nan")],
]


def _mutation() -> st.SearchStrategy[tuple[str, Any]]:
    return st.one_of(
        st.tuples(st.just("set"), st.sampled_from(BAD_VALUES)),
        st.tuples(st.just("set"), st.sampled_from(BAD_STRINGS)),
        st.tuples(st.just("set"), st.floats(allow_nan=True, allow_infinity=True)),
        st.tuples(st.just("set"), st.integers(min_value=-(10**40), max_value=10**40)),
        st.tuples(st.just("set"), st.text(max_size=20)),
        st.tuples(st.just("scale"), st.sampled_from([-1.0, 0.0, 1e-30, 1e30, 1e300])),
        st.tuples(st.just("delete"), st.none()),
        st.tuples(st.just("unknown_key"), st.sampled_from(["colour", "kxx", "[/]", "\u00e9"])),
        st.tuples(st.just("duplicate"), st.none()),
        st.tuples(st.just("null"), st.none()),  # YAML only (TOML has no null)
    )


#: a leading number of a string value ("12-element rotor" is 12, not "12-e")
_NUMBER = re.compile(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)(.*)", re.S)


def _apply(data: dict[str, Any], path: Path_, kind: str, arg: Any) -> dict[str, Any]:
    data = copy.deepcopy(data)
    parent: Any = data
    for key in path[:-1]:
        parent = parent[key]
    last = path[-1]
    old = parent[last]
    if kind == "set":
        parent[last] = arg
    elif kind == "null":
        parent[last] = None
    elif kind == "scale":
        if isinstance(old, int | float) and not isinstance(old, bool):
            parent[last] = old * arg
        elif isinstance(old, str) and (m := _NUMBER.match(old)):
            parent[last] = f"{float(m.group(1)) * arg!r}{m.group(2)}"
        else:
            parent[last] = arg
    elif kind == "delete":
        del parent[last]
    elif kind == "unknown_key":
        target = old if isinstance(old, dict) else parent
        if isinstance(target, dict):
            target[arg] = 1
        else:
            parent[last] = {arg: 1}
    elif kind == "duplicate":
        if isinstance(parent, list):
            parent.append(copy.deepcopy(old))
        elif isinstance(old, list) and old:
            old.append(copy.deepcopy(old[0]))
        else:
            parent[last] = [old, old]
    return data


def _finite_everywhere(x: Any) -> bool:
    if isinstance(x, float):
        return math.isfinite(x)
    if isinstance(x, dict):
        return all(_finite_everywhere(v) for v in x.values())
    if isinstance(x, list | tuple):
        return all(_finite_everywhere(v) for v in x)
    return True


def check_mutation(name: str, path: Path_, kind: str, arg: Any, fmt: str) -> None:
    if kind == "null" and fmt == "toml":
        fmt = "yaml"
    data = _apply(BASES[name], path, kind, arg)
    deck = WORK / f"fuzz.{fmt}"
    text = tomli_w.dumps(data) if fmt == "toml" else yaml.safe_dump(data, allow_unicode=True)
    deck.write_text(text, encoding="utf-8")
    res = cli.invoke(app, ["validate", str(deck)])
    assert res.exception is None or isinstance(res.exception, SystemExit), (
        f"{name} {path} {kind} {arg!r}: {res.exception!r}"
    )
    lines = res.output.splitlines()
    if res.exit_code == 0:
        assert len(lines) == 1 and lines[0].startswith(f"{deck}: ok ("), res.output
        loaded = load_deck(deck).deck
        assert _finite_everywhere(loaded.model_dump()), f"{name} {path} {kind}: non-finite"
        return
    assert res.exit_code == 2, (res.exit_code, res.output)
    assert lines, "exit 2 without a message"
    for line in lines:
        assert line.startswith(f"error: {deck}: "), line
        assert len(line) <= MAX_LINE + 10, f"{len(line)} characters"
        assert "Traceback" not in line
    try:
        load_deck(deck)
    except DeckError as exc:  # the same problems, each with its location
        assert exc.problems and all(loc for loc, _ in exc.problems), exc.problems
    else:  # refused by the CLI after loading: the model size
        assert len(lines) == 1 and ": shafts: the model has " in lines[0], lines


_SETTINGS = {
    "deadline": None,
    "database": None,
    "suppress_health_check": [HealthCheck.too_slow, HealthCheck.data_too_large],
}

_EXAMPLES = st.sampled_from(sorted(BASES)).flatmap(
    lambda name: st.tuples(
        st.just(name),
        st.sampled_from(PATHS[name]),
        _mutation(),
        st.sampled_from(["toml", "toml", "yaml"]),
    )
)


@settings(max_examples=500, derandomize=True, **_SETTINGS)
@given(_EXAMPLES)
def test_mutated_decks_are_refused_with_located_errors_or_accepted_cleanly(example: Any) -> None:
    name, path, (kind, arg), fmt = example
    check_mutation(name, path, kind, arg, fmt)


@pytest.mark.slow
@settings(max_examples=2000, **_SETTINGS)
@given(_EXAMPLES)
def test_mutated_decks_many_random_examples(example: Any) -> None:
    name, path, (kind, arg), fmt = example
    check_mutation(name, path, kind, arg, fmt)


def test_every_committed_deck_is_in_the_fuzz() -> None:
    assert len(BASES) >= 15 and all(PATHS.values())
    for name in BASES:  # the unmutated decks pass the same check
        check_mutation(name, ("meta", "title"), "set", BASES[name]["meta"]["title"], "toml")
