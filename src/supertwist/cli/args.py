"""argparse types shared by the subcommands (a bad value is a usage error, exit 2)."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable

__all__ = ["bounded_int", "non_negative_int", "positive_float", "positive_int"]


def _integer(text: str, low: int, high: int | None = None) -> int:
    try:
        value: int | None = int(text)
    except ValueError:
        value = None
    if value is None or value < low or (high is not None and value > high):
        want = f">= {low}" if high is None else f"in {low}..{high}"
        raise argparse.ArgumentTypeError(f"expected an integer {want}, got {text!r}")
    return value


def positive_int(text: str) -> int:
    """An argparse type: an integer >= 1."""
    return _integer(text, 1)


def non_negative_int(text: str) -> int:
    """An argparse type: an integer >= 0 (a seed)."""
    return _integer(text, 0)


def bounded_int(low: int, high: int) -> Callable[[str], int]:
    """An argparse type: an integer in ``low..high``."""

    def parse(text: str) -> int:
        return _integer(text, low, high)

    parse.__name__ = f"integer in {low}..{high}"
    return parse


def positive_float(text: str) -> float:
    """An argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return value
