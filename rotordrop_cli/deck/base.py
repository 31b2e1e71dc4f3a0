"""Base model of every deck section and the plain (unit-less) value types.

Every float of a deck is finite: the base config refuses NaN and infinity in
every float field, and :data:`Real` also refuses booleans and strings. Integers
and booleans are strict: ``station = true`` or ``rigid = 1`` are errors, not 1
and True. Quantities with units are in :mod:`rotordrop_cli.deck.units`.

Start-up (README "Performance"): the models are built on first use
(``defer_build``), from the schema kept by :mod:`rotordrop_cli.deck.schema_cache`
when it is current. The section modules do without ``from __future__ import
annotations`` (pydantic reads evaluated annotations faster than strings; a model's
own name in a validator's return type is quoted), a default that is a model is made
with ``model_construct()`` (nothing built at import) and validators and default
factories are module functions or partials, not closures or lambdas (the schema
is pickled).
"""

import re
from typing import Annotated

from pydantic import AfterValidator, BaseModel, ConfigDict, Field
from pydantic import Strict as _StrictInput

#: a finite float (an int is taken as a float; a bool, a string, NaN or inf is an error)
Real = Annotated[float, _StrictInput(), Field(allow_inf_nan=False)]
#: an integer (a bool or a float is an error)
Int = Annotated[int, _StrictInput()]
#: true or false (1, 0, "yes" are errors)
Bool = Annotated[bool, _StrictInput()]

_CONTROL = re.compile(r"[\x00-\x1f\x7f]")


def _printable(text: str) -> str:
    """Titles and names are printed on terminals and in logs: plain text only."""
    if _CONTROL.search(text):
        raise ValueError("control characters (escape sequences, tabs, newlines) are not allowed")
    if "[/" in text:
        raise ValueError(
            "'[/' is a terminal markup closing tag, not a name: write it without '[/' "
            "(other square brackets, e.g. 'rotor [rev B]', are fine)"
        )
    return text


#: a title or name: one line of printable text, at most 300 characters
Text = Annotated[str, _StrictInput(), Field(max_length=300), AfterValidator(_printable)]


class Strict(BaseModel):
    """Base of every deck section: unknown keys are errors, values are frozen and finite."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, defer_build=True)
