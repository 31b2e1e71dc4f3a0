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
unpickler that imports nothing outside :mod:`rotordrop_cli.deck`, pydantic and a
few standard modules. A missing, unreadable or foreign file is ignored (the
schema is generated as without the cache and the file rewritten, atomically).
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
from typing import Any

#: where the schema in use came from: "cache", "built" (and saved when possible) or None
source: str | None = None

#: modules whose names the cached schema may reference (prefixes end with ".")
_ALLOWED = ("rotordrop_cli.deck.", "pydantic.", "pydantic_core.", "annotated_types")
_ALLOWED_EXACT = {"pydantic", "pydantic_core", "functools"}
_BUILTINS = {"dict", "list", "tuple", "set", "frozenset", "float", "int", "str", "bytes"}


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


def _method(owner: Any, name: str) -> Any:
    """``getattr`` as pickle uses it for bound methods, on deck classes and pydantic's
    schema annotations only, and never for a private (dunder) name but pydantic's hook."""
    kind = owner if isinstance(owner, type) else type(owner)
    if not (kind.__module__.startswith(_ALLOWED) or kind.__module__ in _ALLOWED_EXACT):
        raise pickle.UnpicklingError(f"getattr on {kind.__qualname__} in a deck schema")
    if name.startswith("__") and name != "__get_pydantic_json_schema__":
        raise pickle.UnpicklingError(f"getattr of {name} in a deck schema")
    return getattr(owner, name)


class _Unpickler(pickle.Unpickler):
    """Resolves only names of the deck modules, pydantic and a few standard modules."""

    def find_class(self, module: str, name: str) -> Any:
        if module == "builtins" and name == "getattr":
            return _method
        allowed = (
            module in _ALLOWED_EXACT
            or module.startswith(_ALLOWED)
            or (module == "builtins" and name in _BUILTINS)
        )
        if not allowed:
            raise pickle.UnpicklingError(f"{module}.{name} is not allowed in a deck schema")
        return super().find_class(module, name)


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
        path = _file()
        if path.exists():
            return
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_bytes(data)
        tmp.replace(path)
    except Exception:  # an unpicklable schema or an unwritable folder: no cache, as before
        pass
