"""Turn pydantic validation errors into sbwopt's one-line messages.

A pydantic ``ValidationError`` lists every broken rule; the user gets the first
one, phrased as ``<key> must be <rule>, got <value>``.  Models of sbwopt's
files derive from :class:`StrictModel` (unknown keys are errors, instances are
immutable), and their number fields use the aliases :data:`FiniteFloat`,
:data:`PositiveFloat` and :data:`NonNegativeFloat` (narrowed further with
``Annotated[PositiveFloat, Field(le=...)]`` where a field has an upper bound).
"""

from __future__ import annotations

import math
import re
import reprlib
from collections.abc import Mapping
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError
from pydantic_core import PydanticCustomError

__all__ = [
    "StrictModel",
    "FiniteFloat",
    "PositiveFloat",
    "NonNegativeFloat",
    "describe_validation_error",
    "describe_error",
    "reported_error",
    "not_a_mapping",
    "first_error_loc",
    "excerpt",
    "plain_number",
    "out_of_range",
    "shorten",
    "EXCERPT_CHARS",
]

#: longest excerpt of a user's value quoted in a message, characters
EXCERPT_CHARS = 60

#: a finite float (NaN and infinities are refused)
FiniteFloat = Annotated[float, Field(allow_inf_nan=False)]
#: a finite float > 0
PositiveFloat = Annotated[float, Field(gt=0.0, allow_inf_nan=False)]
#: a finite float >= 0
NonNegativeFloat = Annotated[float, Field(ge=0.0, allow_inf_nan=False)]

_REPR = reprlib.Repr()
_REPR.maxlevel = 2
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = _REPR.maxset = 4
_REPR.maxstring = EXCERPT_CHARS
_REPR.maxother = EXCERPT_CHARS


def plain_number(value: Any) -> Any:
    """A numpy scalar as the Python number it holds (``np.float64(0.02)`` -> ``0.02``).

    Other values are returned unchanged.
    """
    if getattr(value, "shape", None) == () and hasattr(value, "item"):
        try:
            return value.item()
        except (TypeError, ValueError):
            return value
    return value


def out_of_range(value: float, lo: float, hi: float, unit: str) -> PydanticCustomError:
    """The validation error of a number outside the physical range [lo, hi] of its field.

    Parameters
    ----------
    value : float
        The number given.
    lo, hi : float
        The range, in ``unit``.
    unit : str
        The field's unit, for the message (``"must be within 0.0001..100 N*m/A"``).
    """
    span = f"{lo:g}..{hi:g} {unit}".rstrip()
    return PydanticCustomError(
        "out_of_range", "must be within {range}, got {got}", {"range": span, "got": excerpt(value)}
    )


def shorten(text: str, limit: int = EXCERPT_CHARS) -> str:
    """``text`` cut to at most ``limit`` characters (``...`` marks the cut), unquoted."""
    text = str(text)
    return text if len(text) <= limit else text[: max(limit - 3, 1)] + "..."


def excerpt(value: Any, limit: int = EXCERPT_CHARS) -> str:
    """A short ``repr`` of a user's value for a message: at most ``limit`` characters.

    Containers are shown with their first few items only and never expanded
    whole, numpy scalars as plain numbers, floats with ``repr`` (``0.1``,
    ``1e-300``), long strings cut with ``...``.

    Parameters
    ----------
    value : object
        What the user gave.
    limit : int
        Longest result, characters.
    """
    value = plain_number(value)
    if isinstance(value, float) and math.isfinite(value):
        text = repr(value)
    elif isinstance(value, str):
        text = repr(value[: limit + 1])
    else:
        try:
            text = _REPR.repr(value)
        except Exception:  # a hostile __repr__: name the type only
            text = f"<{type(value).__name__}>"
    if len(text) > limit:
        keep = max(limit - 4, 1)
        text = text[:keep] + "..." + (text[-1] if text[-1] in "'\"])}" else "")
    return text


class StrictModel(BaseModel):
    """Base of every file schema: unknown keys forbidden, frozen, validated defaults."""

    model_config = ConfigDict(
        extra="forbid", frozen=True, validate_default=True, str_strip_whitespace=True
    )


_RULES = {
    "greater_than": "must be > {gt}",
    "greater_than_equal": "must be >= {ge}",
    "less_than": "must be < {lt}",
    "less_than_equal": "must be <= {le}",
    "finite_number": "must be a finite number",
    "float_parsing": "must be a number",
    "float_type": "must be a number",
    "int_parsing": "must be a whole number",
    "int_type": "must be a whole number",
    "string_type": "must be a string",
    "list_type": "must be a list",
    "dict_type": "must be a mapping of keys to values",  # the text of not_a_mapping
    "bool_type": "must be true or false",
    "bool_parsing": "must be true or false",
    "literal_error": "must be one of {expected}",
    "too_short": "must have at least {min_length} items",
    "too_long": "must have at most {max_length} items",
    "string_too_short": "must not be empty",
    "string_too_long": "must have at most {max_length} characters",
    "string_pattern_mismatch": "must match {pattern}",
    "out_of_range": "must be within {range}",
    "invalid_id": "{rule}",
    "quantity_parsing": "must be a number or a quantity string such as '1.5 {unit}'",
}


def _loc_str(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + shorten(str(part))
    return out


def first_error_loc(exc: ValidationError) -> tuple[Any, ...]:
    """Location tuple of the first error (e.g. ``("curve", "torque_nm", 2)``)."""
    errs = exc.errors()
    return tuple(errs[0]["loc"]) if errs else ()


def reported_error(exc: ValidationError, unknown_depth: int | None = None) -> dict[str, Any]:
    """The error of ``exc`` a one-line message reports.

    That is the first unknown key if there is one, else the first error: a
    misspelt key is both unknown and (under its right name) missing, and
    naming the unknown one lets the fix suggest the right spelling.

    Parameters
    ----------
    exc : pydantic.ValidationError
        The error raised by a model.
    unknown_depth : int, optional
        Count only unknown keys this deep (1: keys of the model itself, not of
        its nested mappings); any depth when not given.

    Returns
    -------
    dict
        pydantic's details of the error (``type``, ``loc``, ``input``, ``ctx``,
        ``msg``); empty when ``exc`` lists none.
    """
    errors = exc.errors(include_url=False)
    for err in errors:
        depth_ok = unknown_depth is None or len(err.get("loc", ())) == unknown_depth
        if err.get("type") == "extra_forbidden" and depth_ok:
            return dict(err)
    return dict(errors[0]) if errors else {}


def not_a_mapping(value: Any) -> str:
    """The rule broken by a value given where a mapping of keys belongs, with an excerpt."""
    return f"must be a mapping of keys to values, got {excerpt(value)}"


def describe_error(err: Mapping[str, Any], prefix: tuple[Any, ...] = ()) -> str:
    """One line for one error of a ``ValidationError``: ``key must be > 0, got -0.1``.

    Parameters
    ----------
    err : mapping
        One entry of ``ValidationError.errors()``.
    prefix : tuple
        Location parts to drop from the front of the key (already named by the caller).
    """
    loc = tuple(err.get("loc", ()))
    if prefix and loc[: len(prefix)] == prefix:
        loc = loc[len(prefix) :]
    key = _loc_str(loc)
    etype = err.get("type", "")
    ctx = err.get("ctx") or {}
    got = ctx["got"] if "got" in ctx else excerpt(err.get("input"))
    if etype == "extra_forbidden":
        return f"unknown key {excerpt(key)} (remove it or check its spelling)"
    if etype == "missing":
        return f"missing required key {excerpt(key)}"
    if etype in _RULES:
        try:
            rule = _RULES[etype].format(**ctx)
        except (KeyError, IndexError, ValueError):
            rule = err.get("msg", etype)
        return f"{key} {rule}, got {got}" if key else f"{rule}, got {got}"
    msg = err.get("msg", etype)
    # pydantic prefixes messages raised in validators with "Value error, "
    for lead in ("Value error, ", "Assertion failed, "):
        if msg.startswith(lead):
            msg = msg[len(lead) :]
    return f"{key}: {msg}" if key else msg


def describe_validation_error(exc: ValidationError, prefix: tuple[Any, ...] = ()) -> str:
    """One line for the first error of ``exc``: ``key must be > 0, got -0.1``.

    Parameters
    ----------
    exc : pydantic.ValidationError
        The error raised by a model.
    prefix : tuple
        Location parts to drop from the front of the key (already named by the caller).

    See Also
    --------
    describe_error : the same for one error of the list.
    """
    errs = exc.errors(include_url=False)
    return describe_error(errs[0], prefix) if errs else str(exc)


#: a Dask scheduler address: tcp:// or tls://, a host, a port
_SCHEDULER_ADDRESS = re.compile(r"^(tcp|tls)://[^\s/:]+:(\d{1,5})$")


def is_scheduler_address(text: str) -> bool:
    """Whether ``text`` is a Dask scheduler address ``tcp://host:port`` (or ``tls://``)."""
    match = _SCHEDULER_ADDRESS.match(text)
    return match is not None and 1 <= int(match.group(2)) <= 65535
