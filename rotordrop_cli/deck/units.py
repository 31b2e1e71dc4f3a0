"""Quantities with units at the edge of the program.

Every physical field of a deck accepts a plain number (taken as SI) or a
string with units ("3.527 in", "310 lb", "1.0 oz*in", "30000 rpm"). The
string is parsed once, by pint, checked for the right dimension and stored as
a float in SI base units. Nothing past the deck ever sees a unit.
"""

from __future__ import annotations

import math
import re
import sys
from functools import cache, lru_cache, partial
from typing import TYPE_CHECKING, Annotated

from pydantic import BeforeValidator, WithJsonSchema

from rotordrop_cli.deck import unit_cache

if TYPE_CHECKING:
    import pint


@cache
def _registry() -> pint.UnitRegistry:
    """pint's registry, built on first use (not at import: plain SI numbers never need it).

    pint imports dask when it is installed (for dask-array quantities, which we never
    make); hiding it while pint loads saves that import. The parsed unit definitions
    are cached on disk by pint (``cache_folder=":auto:"``, the user cache directory),
    which makes the registry ~10x cheaper to build; without a usable cache folder the
    registry is built from the definitions as before.
    """
    hide = "dask" not in sys.modules
    if hide:
        sys.modules["dask"] = None  # type: ignore[assignment]  # find_spec("dask") -> None
    try:
        import pint
    finally:
        if hide:
            del sys.modules["dask"]
    try:
        ureg = pint.UnitRegistry(cache_folder=":auto:")
    except Exception:  # an unwritable or broken cache folder
        ureg = pint.UnitRegistry()
    ureg.define("cpm = revolution / minute")  # cycles per minute, as in critical speed maps
    return ureg


#: longest quantity string read (a number and a unit; longer input is an error, not work)
MAX_QUANTITY_CHARS = 100
#: unit names that pint reads otherwise: US clearances are in mils (0.001 in), not angular mils
_ALIASES = {"mil": "milliinch", "mils": "milliinch", "thou": "milliinch"}
_NUMBER = re.compile(r"\s*([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)")
_TOKEN = re.compile(
    r"\s*(?:(?P<exp>(?:\^|\*\*)\s*(?:[+-]?\d{1,2}(?:\.\d{1,3})?|\(\s*[+-]?\d{1,2}"
    r"(?:\.\d{1,3})?\s*\)))|(?P<name>[^\W\d]\w{0,31}|[°%])|(?P<op>\*|/|·)|(?P<paren>[()]))"
)


def show(value: object, limit: int = 40) -> str:
    """``repr`` of user input for an error message, cut to ``limit`` characters."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def _hint(text: str) -> str:
    """Why a quantity string cannot be read, with what to write instead."""
    if re.search(r"\d,\d", text) and "[" not in text:
        return "a decimal comma: write a point, e.g. '4.5 mm'"
    if "," in text or "[" in text or "]" in text:
        return "one quantity per field: write a list as a TOML array, e.g. ['1e9 N/m', '1e10 N/m']"
    if re.match(r"\s*[+-]?\d*\.\d*\.", text):
        return "a number has one decimal point, e.g. '1.53 m'"
    if re.match(r"\s*[+-]?[\d.]+\s*(\*\*|\^)", text):
        return "no exponent on the number: write e-notation, e.g. '1e10 N/m'"
    if not _NUMBER.match(text):
        return "start with a number, then the unit, e.g. '3.527 in'"
    return "one number, then one unit, e.g. '3.527 in' or '1e8 N/m'"


def _unit_expression(text: str, whole: str) -> str:
    """The unit part of a quantity string checked token by token and made safe for pint.

    Numbers appear only as small exponents of a unit (``m^2``, ``s**-1``): no exponent
    towers, no numbers to multiply, nothing pint would evaluate at length.
    """
    out: list[str] = []
    prev = ""  # kind of the previous token
    pos, depth = 0, 0
    while pos < len(text):
        if text[pos:].strip() == "":
            break
        m = _TOKEN.match(text, pos)
        if m is None:
            raise ValueError(f"cannot read {show(whole)} as a quantity: {_hint(whole)}")
        kind = m.lastgroup or ""
        tok = m.group(kind).strip()
        if kind == "exp" and prev not in ("name", ")"):
            raise ValueError(f"cannot read {show(whole)} as a quantity: {_hint(whole)}")
        if kind == "op" and prev not in ("name", "exp", ")") and not (tok == "/" and not out):
            raise ValueError(f"cannot read {show(whole)} as a quantity: {_hint(whole)}")
        if kind == "name":
            tok = _ALIASES.get(tok, tok)
            if prev in ("name", "exp", ")"):
                out.append("*")
        if kind == "paren":
            depth += 1 if tok == "(" else -1
            if depth < 0 or depth > 3:
                raise ValueError(f"cannot read {show(whole)}: unbalanced parentheses")
            kind = tok
            if tok == "(" and prev in ("name", "exp", ")"):
                out.append("*")
        out.append("**" + tok.lstrip("^*").strip() if kind == "exp" else tok)
        prev = kind
        pos = m.end()
    if depth != 0 or prev in ("op", "("):
        raise ValueError(f"cannot read {show(whole)} as a quantity: {_hint(whole)}")
    expr = "".join(out)
    return "1" + expr if expr.startswith("/") else expr


def _parse_quantity(text: str) -> tuple[float, str]:
    """Magnitude and checked unit expression of a quantity string such as ``'3.527 in'``."""
    if len(text) > MAX_QUANTITY_CHARS:
        raise ValueError(
            f"quantity string of {len(text)} characters (at most {MAX_QUANTITY_CHARS}): "
            "write a number and a unit, e.g. '3.527 in'"
        )
    if re.search(r"[,\[\]]", text):
        raise ValueError(f"cannot read {show(text)} as a quantity: {_hint(text)}")
    m = _NUMBER.match(text)
    if m is None:
        raise ValueError(f"cannot read {show(text)} as a quantity: {_hint(text)}")
    magnitude = float(m.group(1))
    if not math.isfinite(magnitude):
        raise ValueError(f"{show(text)} is not a finite number")
    return magnitude, _unit_expression(text[m.end() :], text)


def _finite(x: float, value: object) -> float:
    if not math.isfinite(x):
        raise ValueError(f"{show(value)} is not a finite number (NaN and infinity are not allowed)")
    return x


def to_si(value: object, dimension: str) -> float:
    """Convert ``value`` (number or string with units) to SI for ``dimension``.

    ``dimension`` is a pint unit expression naming the SI unit wanted, e.g.
    ``"m"``, ``"kg*m**2"`` or ``"rad/s"``. Plain numbers are taken as SI.
    The result is always finite: NaN, infinity and overflow are errors.
    """
    if isinstance(value, bool):
        raise ValueError(
            f"expected a number or a string with units of {dimension}, got {show(value)}"
        )
    if isinstance(value, int):
        try:
            return _finite(float(value), value)
        except OverflowError:
            raise ValueError(f"the integer {show(value)} is too large") from None
    if isinstance(value, float):
        return _finite(value, value)
    if not isinstance(value, str):
        raise ValueError(
            f"expected a number or a string with units of {dimension}, got {show(value)}"
        )
    magnitude, unit = _parse_quantity(value.strip())
    try:
        factor = _unit_factor(unit, dimension) if unit else 1.0
    except _UnitProblem as exc:
        raise ValueError(exc.message(show(value))) from None
    if unit == "" and not _dimensionless(dimension):
        raise ValueError(
            f"{show(value)} has no unit; this field needs units of {dimension}: write "
            f"'{value.strip()} {dimension}' or the plain number {value.strip()} (taken as SI)"
        )
    return _finite(magnitude * factor, value)


class _UnitProblem(Exception):
    def __init__(self, template: str):
        self.template = template

    def message(self, shown: str) -> str:
        return self.template.replace("{value}", shown)


@cache
def _dimensionless(dimension: str) -> bool:
    return bool(_registry().Quantity(1.0, dimension).dimensionless)


@lru_cache(maxsize=4096)
def _unit_factor(unit: str, dimension: str) -> float:
    """SI value of one ``unit`` in a field of ``dimension`` (checked; cached: units are few)."""
    ureg = _registry()
    import pint

    try:
        q = 1.0 * ureg.parse_expression(unit)
        target = ureg.Quantity(1.0, dimension)
    except (pint.errors.UndefinedUnitError, pint.errors.DefinitionSyntaxError) as exc:
        raise _UnitProblem(
            f"unknown unit in {{value}} ({show(str(exc), 60)}); write e.g. '3.527 in' "
            "or a number in SI"
        ) from None
    except Exception:  # pint raises assorted tokenizer errors
        raise _UnitProblem("cannot read {value} as a quantity; write e.g. '3.527 in'") from None
    if not isinstance(q, pint.Quantity):
        return float(q)
    if not (q.dimensionless and target.dimensionless) and q.dimensionality != target.dimensionality:
        raise _UnitProblem(
            f"{{value}} has units of {q.units:~} but this field needs units of {dimension} "
            f"(dimension {target.dimensionality})"
        )
    return float(q.to(dimension).magnitude)


def _to_si_cached(value: object, dimension: str) -> float:
    """:func:`to_si`, with strings looked up in the persistent table first (start-up)."""
    if isinstance(value, str):
        return unit_cache.cached(value, dimension, to_si)
    return to_si(value, dimension)


def _quantity(dimension: str, label: str) -> object:
    # a partial of a module function, not a closure: the deck's core schema can be pickled
    # (rotordrop_cli.deck.schema_cache)
    return Annotated[
        float,
        BeforeValidator(partial(_to_si_cached, dimension=dimension)),
        WithJsonSchema(
            {
                "anyOf": [{"type": "number"}, {"type": "string"}],
                "description": f"{label}: a number in SI ({dimension}) or a string with units",
            }
        ),
    ]


MAX_TABLE = 100_000


def _table_to_si(v: object, dimension: str) -> object:
    """One quantity, or each of a list of them, to SI."""
    if isinstance(v, list):
        if len(v) > MAX_TABLE:
            raise ValueError(f"a table of {len(v)} values (at most {MAX_TABLE})")
        return [_to_si_cached(x, dimension) for x in v]
    return _to_si_cached(v, dimension)


def _quantity_or_table(dimension: str, label: str) -> object:
    """A quantity, or a list of them (a table over the ``speeds`` of the same section)."""
    return Annotated[
        float | list[float],
        BeforeValidator(partial(_table_to_si, dimension=dimension)),
        WithJsonSchema(
            {
                "anyOf": [
                    {"type": "number"},
                    {"type": "string"},
                    {"type": "array", "items": {"anyOf": [{"type": "number"}, {"type": "string"}]}},
                ],
                "description": f"{label}: a number in SI ({dimension}), a string with units, "
                "or a list of either over the section's speeds",
            }
        ),
    ]


Length = _quantity("m", "length")
Mass = _quantity("kg", "mass")
Inertia = _quantity("kg*m**2", "mass moment of inertia")
Pressure = _quantity("Pa", "modulus")
Density = _quantity("kg/m**3", "density")
Stiffness = _quantity("N/m", "stiffness")
Damping = _quantity("N*s/m", "damping")
AngularStiffness = _quantity("N*m/rad", "angular stiffness")
AngularDamping = _quantity("N*m*s/rad", "angular damping")
AngularSpeed = _quantity("rad/s", "spin speed")
Acceleration = _quantity("m/s**2", "acceleration")
Angle = _quantity("rad", "angle")
Unbalance = _quantity("kg*m", "unbalance (mass times eccentricity)")
Time = _quantity("s", "time")
Force = _quantity("N", "force")
Current = _quantity("A", "current")
CurrentGain = _quantity("N/A", "current gain")
Frequency = _quantity("Hz", "frequency")
Velocity = _quantity("m/s", "velocity")
AngularAcceleration = _quantity("rad/s**2", "angular acceleration")
Torque = _quantity("N*m", "torque")
StiffnessTable = _quantity_or_table("N/m", "stiffness")
DampingTable = _quantity_or_table("N*s/m", "damping")
