"""A persistent copy of the deck's core schema, so that start-up skips building it.

pydantic builds the validator of :class:`~rotordrop_cli.deck.schema.Deck` from a
*core schema* that it generates from the model classes the first time a deck is
validated: ~0.06 s of every ``rotordrop`` command, for a result that depends only
on the deck modules' source and on the installed pydantic. The finished schema is
kept in the user cache folder (``$XDG_CACHE_HOME/rotordrop``, default
``~/.cache/rotordrop``) as a pickle whose name hashes the Python, pydantic and
pydantic-core versions and the source of every module of :mod:`rotordrop_cli.deck`:
a change of any of them starts a new file, so a stale schema is never read. The
file holds data and references (by module and name) to the deck's classes and
validator functions, resolved against the code that runs: it is read with an
unpickler that resolves only the deck modules' own classes and functions and a
short list of pydantic's constraint checks. A missing, unreadable or foreign file
(one naming anything else) is ignored: the schema is generated as without the
cache and the file rewritten, atomically.
``ROTORDROP_NO_SCHEMA_CACHE=1`` turns the cache off.

The schema is handed to pydantic through the documented hook
``__get_pydantic_core_schema__`` of the Deck model; pydantic finishes the class
(validator, serializer, JSON Schema) from it exactly as from a generated one.
"""

from __future__ import annotations

import hashlib
import io
import os
import pickle
import sys
from pathlib import Path
from types import FunctionType
from typing import Any

#: where the schema in use came from: "cache", "built" (and saved when possible) or None
source: str | None = None

_DECK = "rotordrop_cli.deck."
_CHECKS = ("greater_than", "greater_than_or_equal", "less_than", "less_than_or_equal")
#: the names outside the deck modules that a deck schema refers to
_NAMES = {
    ("functools", "partial"),
    ("pydantic.json_schema", "WithJsonSchema"),
    ("pydantic._internal._validators", "forbid_inf_nan_check"),
    *(("pydantic._internal._validators", f"{c}_validator") for c in _CHECKS),
    *(("pydantic._internal._validators", f"{c}_length_validator") for c in ("min", "max")),
    *(("builtins", n) for n in ("dict", "list", "tuple", "set", "frozenset", "float", "int")),
    *(("builtins", n) for n in ("str", "bytes", "bool")),
}
#: the one attribute read on an object that is not a deck class
_HOOK = "__get_pydantic_json_schema__"


def _enabled() -> bool:
    return not os.environ.get("ROTORDROP_NO_SCHEMA_CACHE")


def _folder() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "rotordrop"


def _file() -> Path:
    import pydantic
    import pydantic_core

    h = hashlib.sha256()
    h.update(f"{sys.version}|{pydantic.VERSION}|{pydantic_core.__version__}|".encode())
    here = Path(__file__).parent
    for path in sorted(here.glob("*.py")):
        h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return _folder() / f"deck-schema-{h.hexdigest()[:20]}.pickle"


def _own(obj: Any, module: str) -> bool:
    """``obj`` is a class or function defined in the deck module ``module``."""
    return isinstance(obj, type | FunctionType) and obj.__module__ == module


def _method(owner: Any, name: str) -> Any:
    """``getattr`` as pickle uses it for methods: an attribute a deck class defines itself
    (its validators), or pydantic's JSON Schema hook; nothing else."""
    if isinstance(owner, type) and owner.__module__.startswith(_DECK) and name != _HOOK:
        ours = [c for c in owner.__mro__ if c.__module__.startswith(_DECK)]
        if not any(name in vars(c) for c in ours):
            raise pickle.UnpicklingError(f"{owner.__qualname__}.{name} in a deck schema")
    elif name != _HOOK:
        raise pickle.UnpicklingError(f"{type(owner).__qualname__}.{name} in a deck schema")
    return getattr(owner, name)


class _Unpickler(pickle.Unpickler):
    """Resolves the deck modules' own classes and functions and the few names of
    :data:`_NAMES`; anything else in the file is an error (the file is then ignored)."""

    def find_class(self, module: str, name: str) -> Any:
        if (module, name) == ("builtins", "getattr"):
            return _method
        if (module, name) in _NAMES:
            return super().find_class(module, name)
        if module.startswith(_DECK):
            obj = super().find_class(module, name)
            if _own(obj, module):
                return obj
        raise pickle.UnpicklingError(f"{module}.{name} is not allowed in a deck schema")


def load() -> Any | None:
    """The cached core schema of the Deck model, or None (no cache, stale or unreadable)."""
    global source
    if not _enabled():
        return None
    try:
        data = _file().read_bytes()
        schema = _Unpickler(io.BytesIO(data)).load()
    except Exception:  # missing, truncated, foreign or unreadable: generate it instead
        return None
    if not isinstance(schema, dict) or "type" not in schema:
        return None
    source = "cache"
    return schema


def save(schema: Any) -> None:
    """Keep ``schema`` (the finished core schema of the Deck model) for the next processes."""
    global source
    if source == "cache":
        return
    source = "built"
    if not _enabled():
        return
    try:
        data = pickle.dumps(schema, protocol=pickle.HIGHEST_PROTOCOL)
        path = _file()  # (re)written: a file that could not be read is replaced
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_bytes(data)
        tmp.replace(path)
    except Exception:  # an unpicklable schema or an unwritable folder: no cache, as before
        pass
