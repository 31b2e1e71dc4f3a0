"""Read a deck file (TOML or YAML) into a validated :class:`Deck`."""

from __future__ import annotations

import datetime
import hashlib
import re
import tomllib
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from rotordrop_cli.deck.schema import Deck

#: limits on what a deck may be (a real deck is far below each; beyond is an error, not work)
MAX_DECK_BYTES = 5_000_000
MAX_DEPTH = 24  # nesting of tables and lists
MAX_VALUES = 200_000  # values in a deck, YAML aliases counted each time they are used
MAX_EXTENDS = 16  # length of an ``extends`` chain
MAX_LINE = 300  # characters of one error line (input echoed in it is cut)
MAX_PROBLEMS = 20


def _cut(text: str, limit: int) -> str:
    text = " ".join(text.split())  # one line
    return text if len(text) <= limit else f"{text[: limit - 30]}... ({len(text)} characters)"


class DeckError(Exception):
    """A deck that cannot be read or is invalid. ``str()`` is one line per problem.

    Each line is ``source: location: message`` (location: a deck key path such as
    ``shafts[0].elements[2].od``, or ``line N``), cut to :data:`MAX_LINE` characters.
    """

    def __init__(self, source: str, problems: list[tuple[str, str]]):
        self.source = source
        self.problems = problems
        src = _cut(source, 120)
        lines = [
            _cut(f"{src}: {loc}: {msg}" if loc else f"{src}: {msg}", MAX_LINE)
            for loc, msg in problems[:MAX_PROBLEMS]
        ]
        if len(problems) > MAX_PROBLEMS:
            lines.append(f"{src}: ... and {len(problems) - MAX_PROBLEMS} more problems")
        super().__init__("\n".join(lines))


# keys holding a tagged union: pydantic puts the tag value (e.g. "pid") in the error path
_TAGGED = ("controller", "contact", "speed")


# pydantic's internal parts of an error path, e.g. "function-after[_check(), Material]"
_INTERNAL = re.compile(r"^[a-z][a-z-]*\[.*\]$", re.S)


def _format_loc(loc: tuple[int | str, ...]) -> str:
    """Deck location of a pydantic error path, as the user wrote it (no union tags)."""
    out = ""
    prev: int | str | None = None
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif part in ("function-after", "function-before") or _INTERNAL.match(str(part)):
            continue  # pydantic's internal tags (unions, validators)
        elif prev in _TAGGED:
            prev = part
            continue  # the discriminator value of a tagged union, not a deck key
        else:
            out += ("." if out else "") + str(part)
        prev = part
    return out


# a deck path at the start of a message raised by a cross-section check
_LOC_PREFIX = re.compile(r"^([A-Za-z_]\w*(?:\[\d+\])*(?:\.[A-Za-z_]\w*(?:\[\d+\])*)*): (.+)$", re.S)


def _problems(exc: ValidationError) -> list[tuple[str, str]]:
    out = []
    for err in exc.errors(include_url=False):
        loc = _cut(_format_loc(tuple(err["loc"])), 120)
        msg = err["msg"]
        if not loc and (m := _LOC_PREFIX.match(msg.removeprefix("Value error, "))):
            loc, msg = m.group(1), m.group(2)
        for prefix in ("Value error, ", "Assertion failed, "):
            msg = msg.removeprefix(prefix)
        if err["type"] == "extra_forbidden":
            msg = "unknown key (remove it or check its spelling against schemas/deck.schema.json)"
        elif err["type"] == "missing":
            msg = "required key is missing"
        out.append((loc, msg))
    return out


@dataclass(frozen=True)
class LoadedDeck:
    """A validated deck with the text it came from (stored in results)."""

    deck: Deck
    text: str
    source: str
    sha256: str


@cache
def _yaml_loader() -> type:
    """Safe YAML (no Python tags) that refuses duplicate keys instead of keeping the last.

    Made on first use: PyYAML is imported only for YAML decks (start-up of TOML runs).
    """
    import yaml

    class _YamlLoader(yaml.SafeLoader):
        def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
            seen: set[str] = set()
            for key_node, _ in node.value:
                if (
                    isinstance(key_node, yaml.ScalarNode)
                    and key_node.tag != "tag:yaml.org,2002:merge"
                ):
                    if key_node.value in seen:
                        raise yaml.constructor.ConstructorError(
                            "while reading a table",
                            node.start_mark,
                            f"duplicate key {_cut(repr(key_node.value), 60)}",
                            key_node.start_mark,
                        )
                    seen.add(key_node.value)
            return super().construct_mapping(node, deep=deep)

    return _YamlLoader


_PLAIN = (str, int, float, bool, datetime.date, datetime.time)  # datetime is a date


def _check_data(data: dict[str, Any], source: str) -> None:
    """Deck data is tables of string keys, lists and plain values, of bounded depth and size.

    Walks without recursion and stops at :data:`MAX_VALUES` visits, so a deep or
    YAML-alias-expanded deck is an error in bounded time.
    """
    stack: list[tuple[Any, str, int]] = [(data, "", 0)]
    visits = 0
    while stack:
        obj, loc, depth = stack.pop()
        visits += 1
        if visits > MAX_VALUES:
            raise DeckError(
                source,
                [
                    (
                        "",
                        f"the deck holds more than {MAX_VALUES} values (YAML aliases counted "
                        "each time they are used); a deck is far smaller",
                    )
                ],
            )
        if depth > MAX_DEPTH:
            raise DeckError(source, [(loc, f"nested more than {MAX_DEPTH} levels deep")])
        if isinstance(obj, dict):
            for key, value in obj.items():
                if not isinstance(key, str):
                    raise DeckError(
                        source,
                        [(loc, f"key {_cut(repr(key), 40)} is not a string; keys are names")],
                    )
                stack.append((value, f"{loc}.{key}" if loc else key, depth + 1))
        elif isinstance(obj, list):
            stack.extend((v, f"{loc}[{i}]", depth + 1) for i, v in enumerate(obj))
        elif obj is not None and not isinstance(obj, _PLAIN):
            raise DeckError(
                source,
                [
                    (
                        loc,
                        f"a value of type {type(obj).__name__} (YAML tag?) is not allowed here; "
                        "use numbers, strings, booleans, lists and tables",
                    )
                ],
            )


def _decode(raw: bytes, source: str) -> str:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        col = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        raise DeckError(
            source,
            [
                (
                    f"line {line}",
                    f"not UTF-8 text (byte 0x{raw[exc.start]:02x} at column {col}); "
                    "save the deck as UTF-8",
                )
            ],
        ) from None


def _parse_text(text: str, fmt: str, source: str) -> dict[str, Any]:
    if len(text) > MAX_DECK_BYTES:
        raise DeckError(source, [("", f"the deck is larger than {MAX_DECK_BYTES} bytes")])
    if fmt == "toml":
        syntax_error: type[Exception] = tomllib.TOMLDecodeError
    else:
        import yaml

        syntax_error = yaml.YAMLError
    try:
        data: Any = tomllib.loads(text) if fmt == "toml" else yaml.load(text, _yaml_loader())
    except syntax_error as exc:
        kind = "TOML" if fmt == "toml" else "YAML"
        raise DeckError(source, [("", f"{kind} syntax error: {exc}")]) from None
    except RecursionError:
        raise DeckError(source, [("", f"nested more than {MAX_DEPTH} levels deep")]) from None
    except ValueError as exc:  # e.g. integers over 4300 digits
        raise DeckError(source, [("", f"cannot read a value: {exc}")]) from None
    if not isinstance(data, dict):
        raise DeckError(source, [("", "the deck must be a table of sections at top level")])
    _check_data(data, source)
    return data


def validate_deck(data: dict[str, Any], source: str = "<deck>") -> Deck:
    """Validate deck data (a dict as read from TOML/YAML); raise :class:`DeckError`."""
    try:
        return Deck.model_validate(data)
    except ValidationError as exc:
        raise DeckError(source, _problems(exc)) from exc


def parse_deck(text: str, fmt: str = "toml", source: str = "<deck>") -> Deck:
    """Parse and validate deck text; raise :class:`DeckError` on any problem."""
    return validate_deck(_parse_text(text, fmt, source), source)


class PatchError(ValueError):
    """A list-item patch of ``extends`` that does not apply; ``loc`` is its deck path."""

    def __init__(self, loc: str, msg: str):
        super().__init__(msg)
        self.loc = loc


def _is_patch(item: Any) -> bool:
    return isinstance(item, dict) and "patch" in item


def _patch_list(base: list[Any], patches: list[Any], loc: str) -> list[Any]:
    """Apply ``patch = true`` items to the base list's items of the same ``name``."""
    if not all(_is_patch(item) for item in patches):
        raise PatchError(
            loc,
            "give 'patch = true' on every item of this list (patch the base's items by name) "
            "or on none (replace the base's list)",
        )
    out = list(base)
    names = [b.get("name") if isinstance(b, dict) else None for b in base]
    for i, item in enumerate(patches):
        here = f"{loc}[{i}]"
        if item["patch"] is not True:
            raise PatchError(f"{here}.patch", "patch must be true (omit the item to keep it)")
        name = item.get("name")
        if not isinstance(name, str):
            raise PatchError(f"{here}.name", "a patch item needs the name of the base's item")
        known = [n for n in names if isinstance(n, str)]
        if names.count(name) != 1:
            why = "more than one item" if names.count(name) > 1 else "no item"
            raise PatchError(
                f"{here}.name",
                f"the base deck has {why} named {_cut(repr(name), 60)} in {loc} "
                f"(names: {', '.join(map(repr, known)) or 'none'})",
            )
        j = names.index(name)
        changes = {k: v for k, v in item.items() if k not in ("patch", "name")}
        out[j] = merge(out[j], changes, here)
    return out


def merge(base: dict[str, Any], override: dict[str, Any], loc: str = "") -> dict[str, Any]:
    """Deep merge for ``extends``: tables merge key by key, anything else is replaced.

    A table that names a different ``kind`` or ``model`` than the base (a speed
    profile, a contact law, an AMB controller) replaces the base table whole. A
    list whose items say ``patch = true`` patches the base list's items by
    ``name`` instead (only the keys given change); an unknown name raises
    :class:`PatchError`.
    """
    out = dict(base)
    for key, value in override.items():
        old = out.get(key)
        here = f"{loc}.{key}" if loc else key
        if (
            isinstance(value, dict)
            and isinstance(old, dict)
            and not any(tag in value and value[tag] != old.get(tag) for tag in ("kind", "model"))
        ):
            out[key] = merge(out[key], value, here)
        elif isinstance(value, list) and any(_is_patch(item) for item in value):
            if not isinstance(old, list):
                raise PatchError(here, "the base deck has no list here to patch")
            out[key] = _patch_list(old, value, here)
        else:
            out[key] = value
    return out


def _fmt(p: Path) -> str:
    suffix = p.suffix.lower()
    if suffix not in (".toml", ".yaml", ".yml"):
        raise DeckError(str(p), [("", "deck files end in .toml, .yaml or .yml")])
    return "toml" if suffix == ".toml" else "yaml"


def _base_path(p: Path, base_name: object, depth: int) -> Path:
    """The file named by ``extends`` in deck ``p`` (checked: a string, a short name, a file)."""
    if not isinstance(base_name, str):
        raise DeckError(str(p), [("extends", "give the base deck as a path string")])
    if depth >= MAX_EXTENDS:
        raise DeckError(str(p), [("extends", f"a chain of more than {MAX_EXTENDS} extends")])
    shown = _cut(repr(base_name), 60)
    if "\x00" in base_name or len(base_name) > 1024 or not base_name.strip():
        raise DeckError(str(p), [("extends", f"{shown} is not a file name")])
    try:
        base_path = (p.parent / base_name).resolve()
        found = base_path.is_file()
    except (OSError, ValueError, RuntimeError) as exc:
        raise DeckError(str(p), [("extends", f"cannot open {shown} ({exc})")]) from None
    if not found:
        raise DeckError(str(p), [("extends", f"base deck {shown} not found next to {p}")])
    return base_path


def read_deck_data(path: str | Path, _seen: tuple[Path, ...] = ()) -> tuple[dict[str, Any], str]:
    """Deck data of a file with ``extends`` resolved, and the file's own text.

    ``extends = "base.toml"`` (relative to the deck's folder) takes every
    section of the base deck and lets this deck override it: tables merge
    key by key, lists and values are replaced, except that list items with
    ``patch = true`` change only the given keys of the base's item of the same
    ``name``. Chains (up to
    :data:`MAX_EXTENDS`) are allowed, cycles not.
    """
    data, text, _ = _read(path, _seen)
    return data, text


def _read(path: str | Path, _seen: tuple[Path, ...]) -> tuple[dict[str, Any], str, Any]:
    """:func:`read_deck_data`, and the value of the file's own ``extends`` (None without)."""
    p = Path(path)
    fmt = _fmt(p)
    try:
        with open(p, "rb") as fh:
            raw = fh.read(MAX_DECK_BYTES + 1)
    except (OSError, ValueError) as exc:
        why = getattr(exc, "strerror", None) or str(exc)
        raise DeckError(str(p), [("", f"cannot read the deck: {why}")]) from None
    text = _decode(raw, str(p))
    data = _parse_text(text, fmt, str(p))
    base_name = data.pop("extends", None)
    if base_name is None:
        return data, text, None
    base_path = _base_path(p, base_name, len(_seen))
    if base_path in _seen or base_path == p.resolve():
        shown = _cut(repr(base_name), 60)
        raise DeckError(
            str(p), [("extends", f"{shown} is already in the chain of extends (a cycle)")]
        )
    base, _, _ = _read(base_path, (*_seen, p.resolve()))
    try:
        return merge(base, data), text, base_name
    except PatchError as exc:
        raise DeckError(str(p), [(exc.loc, str(exc))]) from None


def _drop_none(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _drop_none(v) for k, v in x.items() if v is not None}
    if isinstance(x, list):
        return [_drop_none(v) for v in x]
    return x


def load_deck(path: str | Path) -> LoadedDeck:
    """Load a ``.toml``, ``.yaml`` or ``.yml`` deck file (``extends`` resolved).

    The text kept for the results file is the file itself when it extends
    nothing, else the resolved deck written out as TOML (after validation), so
    every results file holds a complete, self-contained deck.
    """
    p = Path(path)
    data, text, base = _read(p, ())
    deck = validate_deck(data, str(p))
    if base is not None:
        import tomli_w  # only to write out a resolved deck

        try:
            resolved = tomli_w.dumps(_drop_none(data))
        except (TypeError, ValueError) as exc:
            raise DeckError(
                str(p), [("", f"the resolved deck cannot be written as TOML: {exc}")]
            ) from None
        text = f"# {p.name} with extends = {base!r} resolved\n" + resolved
    return LoadedDeck(deck, text, str(p), hashlib.sha256(text.encode()).hexdigest())
