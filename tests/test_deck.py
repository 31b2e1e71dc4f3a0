"""Deck loading: units, unknown keys, cross-references, and the error messages users see."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from rotordrop_cli.deck import DeckError, load_deck, parse_deck
from rotordrop_cli.deck.json_schema import deck_schema_text
from rotordrop_cli.deck.units import to_si

DECKS = Path(__file__).parent / "decks"
SMALL = (DECKS / "small.toml").read_text()


def test_units_convert_once_to_si() -> None:
    # exact conversion factors (NIST): 1 in = 0.0254 m, 1 lb = 0.45359237 kg, 1 oz = lb/16
    assert to_si("3.527 in", "m") == pytest.approx(3.527 * 0.0254, rel=1e-12)
    assert to_si("310 lb", "kg") == pytest.approx(310 * 0.45359237, rel=1e-12)
    assert to_si("1.0 oz*in", "kg*m") == pytest.approx(0.45359237 / 16 * 0.0254, rel=1e-12)
    assert to_si("30000 rpm", "rad/s") == pytest.approx(30000 * 2 * 3.141592653589793 / 60)
    assert to_si(5, "m") == 5.0


def test_units_wrong_dimension_is_named() -> None:
    with pytest.raises(ValueError, match="needs units of m"):
        to_si("3 kg", "m")


def test_small_deck_loads_in_si() -> None:
    deck = load_deck(DECKS / "small.toml").deck
    assert deck.shafts[0].elements[0].length == pytest.approx(0.05)
    assert deck.materials[0].E == pytest.approx(207e9)
    assert deck.imbalances[0].amount == pytest.approx(7.200778873750002e-4, rel=1e-12)
    assert deck.n_stations == 7


def test_yaml_and_toml_give_the_same_deck(tmp_path: Path) -> None:
    import tomllib

    import yaml

    data = tomllib.loads(SMALL)
    p = tmp_path / "small.yaml"
    p.write_text(yaml.safe_dump(data))
    assert load_deck(p).deck == load_deck(DECKS / "small.toml").deck


def _error(text: str) -> DeckError:
    with pytest.raises(DeckError) as exc:
        parse_deck(text, "toml", "bad.toml")
    return exc.value


@pytest.mark.parametrize(
    ("old", "new", "location", "words"),
    [
        (
            'material = "steel"\n[[shafts.elements]]\nlength = "50 mm"\nod = "50 mm"',
            'material = "steal"\n[[shafts.elements]]\nlength = "50 mm"\nod = "50 mm"',
            "shafts[0].elements[0].material",
            "not defined",
        ),
        (
            'length = "50 mm"\nod = "40 mm"',
            'length = "0 mm"\nod = "40 mm"',
            "shafts[0].elements[0]",
            "length must be positive",
        ),
        (
            'id = "10 mm"\nmaterial = "steel"\nmass_od',
            'id = "60 mm"\nmaterial = "steel"\nmass_od',
            "shafts[0].elements[2]",
            "inner diameter",
        ),
        ("station = 6", "station = 60", "bearings[1].station", "does not exist"),
        ('mass = "5 kg"', 'mass = "-5 kg"', "disks[0]", ">= 0"),
        ('mass = "5 kg"', 'mass = "5 furlongs_per_fortnight"', "disks[0].mass", "unknown unit"),
        ('mass = "5 kg"', 'mass = "5 kg"\ncolour = "red"', "disks[0].colour", "unknown key"),
        ('clearance = "100 um"', 'clearance = "0 um"', "aux_bearings[0]", "clearance must be > 0"),
        ('until = "170 um"', 'until = "50 um"', "aux_bearings[0]", "must exceed the clearance"),
    ],
)
def test_bad_deck_names_the_location(old: str, new: str, location: str, words: str) -> None:
    assert old in SMALL, old
    e = _error(SMALL.replace(old, new, 1))
    text = str(e)
    assert location in text and words in text, text
    assert all(line.startswith("bad.toml: ") for line in text.splitlines())


#: output thinning with event rows (analyses/transient/event_rows.py, tests/test_event_rows.py)
TR_DROP = (DECKS / "tr_drop.toml").read_text()


@pytest.mark.parametrize(
    ("thin", "words"),
    [
        ('event_window = "-1 ms"', "greater than or equal to 0"),
        ("event_force = 0", "greater than 0"),
        ("event_force = nan", "finite"),
        ('event_budget = "0 s"', "greater than 0"),
        ("event_budget = inf", "finite"),
        ('event_window = "1 us"', "shorter than one output row interval"),
        ("stride = 12", "must be a multiple of output_stride"),
    ],
)
def test_bad_event_keys_are_located_errors(thin: str, words: str) -> None:
    base = 'output_stride_after = { time = "8 ms", stride = 50, ' + thin.split(" = ")[0]
    text = TR_DROP + f"{base} = {thin.split(' = ', 1)[1]} }}\n"
    if thin.startswith("stride"):
        text = TR_DROP + f'output_stride_after = {{ time = "8 ms", {thin} }}\n'
    with pytest.raises(DeckError) as exc:
        parse_deck(text, "toml", "bad.toml")
    msg = str(exc.value)
    assert "analyses.transient" in msg and words in msg, msg
    assert len(msg.splitlines()) == 1


def test_missing_material_section() -> None:
    start = SMALL.index("[[materials]]")
    end = SMALL.index("[[shafts]]")
    e = _error(SMALL[:start] + SMALL[end:])
    assert "materials: required key is missing" in str(e)


def test_toml_syntax_error() -> None:
    e = _error(SMALL.replace('title = "small test rotor"', "title = small test rotor"))
    assert "TOML syntax error" in str(e)


def test_yaml_syntax_error(tmp_path: Path) -> None:
    p = tmp_path / "bad.yaml"
    p.write_text("meta:\n  title: [unclosed\n")
    with pytest.raises(DeckError, match="YAML syntax error"):
        load_deck(p)


def test_committed_schema_is_current() -> None:
    committed = (Path(__file__).parents[1] / "schemas" / "deck.schema.json").read_text()
    assert committed == deck_schema_text(), "schemas/ is stale: run `make schemas`"
    schema = json.loads(committed)
    assert schema["additionalProperties"] is False


def test_error_location_has_no_union_tag() -> None:
    """A key inside a tagged union (controller, contact, speed) is located as written."""
    text = SMALL.replace(
        '{ k = "1e7 N/m", until = "170 um", mu = 0.1 }',
        '{ k = "1e7 N/m", until = "170 um", mu = 0.1, muu = 1 }',
    )
    e = _error(text)
    assert "aux_bearings[0].contact.layers[0].muu: unknown key" in str(e), str(e)
