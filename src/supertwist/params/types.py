"""Value types of parameters and scenario keys (TOML's types, with ranges) and their errors."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ConfigError

__all__ = [
    "ANY",
    "AUTO",
    "BOOL",
    "NO_DEFAULT",
    "STR",
    "STRING_BOOLEANS",
    "TABLE",
    "KernelLayoutError",
    "SchemaError",
    "Type",
    "integer",
    "list_of",
    "literal",
    "num",
    "odd_integer",
    "plain",
]

#: the value that asks for a derived parameter (``L = "auto"``)
AUTO = "auto"

#: strings that look like booleans: refused wherever a value is typed (``"false"`` is a string)
STRING_BOOLEANS = {"true", "false", "yes", "no", "on", "off", "y", "n", "t", "f"}


class SchemaError(ConfigError):
    """A value of the wrong type or out of range.

    Attributes:
        key: the dotted key (``controller.compensation``, ``disturbances[0].amplitude``).
        expected: what the key takes, in words.
        value: the value given.
    """

    def __init__(self, key: str, expected: str, value: Any) -> None:
        kind = "a string" if isinstance(value, str) else type(value).__name__
        hint = ""
        if isinstance(value, str) and value.strip().lower() in STRING_BOOLEANS:
            hint = " (a boolean is written true or false, without quotes)"
        super().__init__(f"{key}: expected {expected}, got {value!r} ({kind}){hint}")
        self.key, self.expected, self.value = key, expected, value


class KernelLayoutError(ConfigError):
    """A component's kernel reads constant rows its spec does not declare (or not those it does)."""


class _Missing:
    def __repr__(self) -> str:
        return "NO_DEFAULT"


#: a parameter without a default must be given
NO_DEFAULT: Any = _Missing()


# ---------------------------------------------------------------------------- value types
@dataclass(frozen=True)
class Type:
    """A value type: what it is called in messages and the test a value must pass.

    A number type also records its range (``lo``, ``hi``; ``open_lo``/``open_hi`` exclude
    the ends), which the conformance tests sample at its edges.
    """

    expected: str
    accept: Callable[[Any], bool]
    lo: float | None = None
    hi: float | None = None
    open_lo: bool = False
    open_hi: bool = False

    def __or__(self, other: Type) -> Type:
        return Type(
            f"{self.expected} or {other.expected}", lambda v: self.accept(v) or other.accept(v)
        )


def _is_num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def num(
    lo: float | None = None,
    hi: float | None = None,
    *,
    open_lo: bool = False,
    open_hi: bool = False,
    inf: bool = False,
) -> Type:
    """A number (not a boolean) in ``[lo, hi]``; ``open_lo``/``open_hi`` exclude the ends.

    With ``inf``, ``+inf`` is accepted too (an absent limit), else the number must be finite.
    """
    rng = ""
    if lo is not None:
        rng = f" {'>' if open_lo else '>='} {lo:g}"
    if hi is not None:
        rng += f"{' and' if rng else ''} {'<' if open_hi else '<='} {hi:g}"
    if inf:
        rng += " (inf for none)"

    def ok(v: Any) -> bool:
        if not (_is_num(v) or (inf and isinstance(v, float) and v == math.inf)):
            return False
        if lo is not None and (v <= lo if open_lo else v < lo):
            return False
        return hi is None or (v < hi if open_hi else v <= hi)

    return Type(f"a number{rng}", ok, lo, hi, open_lo, open_hi)


def integer(lo: int | None = None, hi: int | None = None) -> Type:
    """An integer (not a boolean, not a float) in ``[lo, hi]``."""
    rng = f" >= {lo}" if lo is not None else ""
    rng += f"{' and' if rng else ''} <= {hi}" if hi is not None else ""
    return Type(
        "an integer" + rng,
        lambda v: (
            isinstance(v, int)
            and not isinstance(v, bool)
            and (lo is None or v >= lo)
            and (hi is None or v <= hi)
        ),
    )


def odd_integer() -> Type:
    """A positive odd integer."""
    return Type(
        "a positive odd integer",
        lambda v: isinstance(v, int) and not isinstance(v, bool) and v > 0 and v % 2 == 1,
    )


def list_of(t: Type, length: int | None = None) -> Type:
    """A non-empty list whose items are all of type ``t`` (of ``length`` items if given)."""
    what = "a list of numbers" if t.expected == "a number" else f"a list, each {t.expected}"
    if length is not None:
        what = f"{what} ({length} of them)"
    return Type(
        what,
        lambda v: (
            isinstance(v, list)
            and len(v) > 0
            and (length is None or len(v) == length)
            and all(t.accept(x) for x in v)
        ),
    )


def literal(*words: str) -> Type:
    """One of the strings ``words``."""
    return Type(" or ".join(repr(w) for w in words), lambda v: isinstance(v, str) and v in words)


BOOL = Type("a boolean (true or false)", lambda v: isinstance(v, bool))
STR = Type("a string", lambda v: isinstance(v, str) and v.strip().lower() not in STRING_BOOLEANS)
ANY = Type("any value", lambda v: True)
TABLE = Type("a table", lambda v: isinstance(v, dict))


def plain(x: Any) -> Any:
    """``x`` with NumPy arrays and scalars, and tuples, as the TOML values they stand for."""
    if isinstance(x, np.ndarray):
        return plain(x.tolist())
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, list | tuple):
        return [plain(v) for v in x]
    if isinstance(x, Mapping):
        return {k: plain(v) for k, v in x.items()}
    return x
