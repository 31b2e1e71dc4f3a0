"""The persistent deck core schema (deck/schema_cache.py): same validation as without it.

The cold/warm checks run fresh interpreters with their own cache folder (XDG_CACHE_HOME):
the first builds the schema and writes it, the second reads it. Every deck, valid or
not, must give the same result both ways (values, error lines) and the same JSON Schema.
"""

from __future__ import annotations

import json
import os
import pickle
import subprocess
import sys
from pathlib import Path

import pytest

from rotordrop_cli.deck import schema_cache

ROOT = Path(__file__).resolve().parents[1]
NEDO = ROOT / "decks" / "nedo.toml"

#: deck edits that each make one kind of error (unknown key, units, bounds, a model
#: validator, a cross-reference, a union of models, a strict integer)
BAD = {
    "unknown key": ('title = "', 'titel = "'),
    "wrong unit": ('clearance = "100 um"', 'clearance = "100 kg"'),
    "bad quantity": ('density = "7850 kg/m^3"', 'density = "heavy"'),
    "cross-reference": ("station = 7\n", "station = 700\n"),
    "strict integer": ("station = 7\n", "station = 7.5\n"),
    "not finite": ('clearance = "100 um"', "clearance = nan"),
}

PROBE = (
    "import json, sys\n"
    "from rotordrop_cli.deck import schema_cache\n"
    "from rotordrop_cli.deck.loader import DeckError, load_deck\n"
    "from rotordrop_cli.deck.json_schema import deck_schema_text\n"
    "out = {}\n"
    "for path in sys.argv[1:]:\n"
    "    try:\n"
    "        out[path] = load_deck(path).deck.model_dump(mode='json')\n"
    "    except DeckError as exc:\n"
    "        out[path] = str(exc)\n"
    "print(json.dumps([schema_cache.source, out, deck_schema_text()]))\n"
)


def _probe(cache: Path, decks: list[Path], **env: str) -> tuple[str, dict, str]:
    full = {k: v for k, v in os.environ.items() if k != "ROTORDROP_NO_SCHEMA_CACHE"}
    full.update(XDG_CACHE_HOME=str(cache), **env)
    out = subprocess.run(
        [sys.executable, "-c", PROBE, *map(str, decks)],
        capture_output=True,
        text=True,
        env=full,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    source, results, js = json.loads(out.stdout.strip().splitlines()[-1])
    return source, results, js


def _decks(tmp_path: Path) -> list[Path]:
    text = NEDO.read_text()
    paths = [NEDO]
    for i, (old, new) in enumerate(BAD.values()):
        assert old in text, old
        p = tmp_path / f"bad{i}.toml"
        p.write_text(text.replace(old, new, 1))
        paths.append(p)
    return paths


def _schema_files(cache: Path) -> list[Path]:
    return sorted((cache / "rotordrop").glob("deck-schema-*.pickle"))


def test_a_warm_cache_validates_every_deck_as_a_cold_build(tmp_path: Path) -> None:
    decks = _decks(tmp_path)
    cache = tmp_path / "cache"
    cold_source, cold, cold_js = _probe(cache, decks)
    assert cold_source == "built" and len(_schema_files(cache)) == 1
    warm_source, warm, warm_js = _probe(cache, decks)
    assert warm_source == "cache"
    assert warm == cold  # the valid deck's values and every error line, identical
    assert isinstance(cold[str(NEDO)], dict)
    errors = [cold[str(p)] for p in decks[1:]]
    assert all(isinstance(e, str) for e in errors) and len(set(errors)) == len(errors)
    assert warm_js == cold_js
    assert warm_js == (ROOT / "schemas" / "deck.schema.json").read_text()  # byte-identical


def test_without_the_cache_nothing_is_written(tmp_path: Path) -> None:
    cache = tmp_path / "cache"
    source, _, _ = _probe(cache, [NEDO], ROTORDROP_NO_SCHEMA_CACHE="1")
    assert source == "built" and _schema_files(cache) == []


def test_a_corrupt_or_foreign_file_is_rebuilt_and_replaced(tmp_path: Path) -> None:
    cache = tmp_path / "cache"
    _, good, _ = _probe(cache, [NEDO])
    (path,) = _schema_files(cache)
    for junk in (b"not a pickle", pickle.dumps(os.system), path.read_bytes()[:1000]):
        path.write_bytes(junk)
        source, again, _ = _probe(cache, [NEDO])
        assert source == "built" and again == good
        assert _probe(cache, [NEDO])[0] == "cache"  # the rebuilt schema replaced the junk


@pytest.mark.parametrize(
    ("module", "name"),
    [
        ("os", "system"),
        ("builtins", "eval"),
        ("pydantic._internal._validators", "import_string"),
        ("rotordrop_cli.deck.units", "re"),  # imported there, not defined there
        ("rotordrop_cli.deck.unit_cache", "os"),
    ],
)
def test_the_unpickler_refuses_names_outside_the_deck_schema(module: str, name: str) -> None:
    import io

    payload = f"c{module}\n{name}\n.".encode()  # protocol 0 GLOBAL opcode
    with pytest.raises(pickle.UnpicklingError):
        schema_cache._Unpickler(io.BytesIO(payload)).load()


def test_getattr_reads_only_what_a_deck_class_defines() -> None:
    from rotordrop_cli.deck.schema import Deck, Material

    assert schema_cache._method(Material, "_check") == Material._check
    assert schema_cache._method(Deck, "__get_pydantic_json_schema__")
    for name in ("parse_file", "model_validate", "__init__", "__class__"):
        with pytest.raises(pickle.UnpicklingError):
            schema_cache._method(Deck, name)
    with pytest.raises(pickle.UnpicklingError):
        schema_cache._method(os, "system")


def test_the_file_name_follows_every_deck_module(monkeypatch: pytest.MonkeyPatch) -> None:
    before = schema_cache._file()
    read = Path.read_bytes

    def edited(self: Path) -> bytes:
        data = read(self)
        return data + b"# edited\n" if self.name == "shaft.py" else data

    monkeypatch.setattr(Path, "read_bytes", edited)
    assert schema_cache._file() != before


def test_the_deck_schema_pickles_and_reads_back_with_the_restricted_unpickler() -> None:
    """A lambda, closure or unlisted pydantic function in a deck model would silently turn
    the cache off (every command builds the schema again): this names the culprit."""
    import io

    from rotordrop_cli.deck.loader import load_deck
    from rotordrop_cli.deck.schema import Deck

    load_deck(NEDO)  # the schema is built (or read) on first use
    schema = Deck.__pydantic_core_schema__
    back = schema_cache._Unpickler(io.BytesIO(pickle.dumps(schema))).load()
    assert repr(back) == repr(schema)  # the same classes, functions and values
