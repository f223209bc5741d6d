"""Gains of the second-order sliding-mode differentiator (Levant 2003), and their adaptation."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np

from .._jit import jitable
from ..errors import ConfigError

__all__ = ["STANDARD_LAMBDAS", "adapt_scale", "hosm_gains"]

#: Levant's gains of the non-recursive second-order differentiator: (l1, l2, l3).
STANDARD_LAMBDAS = (2.0, 2.12, 1.1)


def hosm_gains(
    L: float | None = None,
    gains: Literal["standard", "paper-printed"] | Sequence[float] = "standard",
    lambdas: Sequence[float] = STANDARD_LAMBDAS,
) -> tuple[float, float, float]:
    """Observer gains (a1, a2, a3).

    Args:
        L: bound on ``|d'|`` (HOSM) or ``|q'''|`` (differentiator) [rad/s^3]; needed unless
            ``gains`` is explicit.
        gains: ``"standard"``: a1 = l1 L^(1/3), a2 = l2 L^(2/3), a3 = l3 L with ``lambdas``;
            ``"paper-printed"``: the values the paper prints, a1 = 1.45 * 10^(1/3),
            a2 = 16 * 10^(1/2), a3 = 2 * 10 (L = 10); or an explicit (a1, a2, a3).
        lambdas: (l1, l2, l3) for ``"standard"``.

    Returns:
        (a1, a2, a3), all > 0.
    """
    if isinstance(gains, str):
        if gains == "paper-printed":
            a = (1.45 * 10 ** (1 / 3), 16 * 10**0.5, 2.0 * 10)
        elif gains == "standard":
            if L is None or not np.isfinite(L) or L <= 0:
                raise ConfigError(f"observer bound L must be finite and > 0 [rad/s^3], got {L}")
            lam = tuple(float(x) for x in lambdas)
            if len(lam) != 3 or not all(np.isfinite(x) and x > 0 for x in lam):
                raise ConfigError(f"observer lambdas must be three positive numbers, got {lambdas}")
            a = (lam[0] * L ** (1 / 3), lam[1] * L ** (2 / 3), lam[2] * L)
        else:
            raise ConfigError(
                f"unknown observer gains {gains!r}: use 'standard', 'paper-printed' or (a1, a2, a3)"
            )
    else:
        a = tuple(float(x) for x in gains)  # type: ignore[assignment]
        if len(a) != 3:
            raise ConfigError(f"explicit observer gains must be (a1, a2, a3), got {gains}")
    if not all(np.isfinite(x) and x > 0 for x in a):
        raise ConfigError(f"observer gains must be finite and > 0, got {a}")
    return (float(a[0]), float(a[1]), float(a[2]))


@jitable
def adapt_scale(
    x: float, rise: bool, hold: bool, up: float, down: float, x_max: float, h: float
) -> float:
    """One period of a bound's adaptation, on its scale ``x = (bound / bound0)^(1/k)``.

    .. code-block:: text

        x <- x (1 + h up)     if rise and not hold
        x <- x                if rise and hold           (no rise while the joint is held)
        x <- x (1 - h down)   otherwise
        x <- clip(x, 1, x_max)

    With ``up = r_up / k`` and ``down = r_down / k`` the bound ``bound0 x^k`` moves at
    ``d ln(bound) / dt = +r_up`` or ``-r_down`` [1/s] to first order in h: no root or
    exponential per period. A row below 1 (0 after a reset or a restart) counts as 1, the
    floor.

    Args:
        x: the scale before the period (>= 1, or 0 after a reset).
        rise: the adapting signal is above its threshold this period.
        hold: the joint is held (saturated, guarded, in fault): no rise.
        up: ``r_up / k`` [1/s].
        down: ``r_down / k`` [1/s].
        x_max: the largest scale, ``cap^(1/k)``.
        h: the period [s].

    Returns:
        The new scale, in ``[1, x_max]``.
    """
    if x < 1.0:
        x = 1.0
    if rise:
        if not hold:
            x *= 1.0 + h * up
    else:
        x *= 1.0 - h * down
    return min(max(x, 1.0), x_max)
