"""The super-twisting algorithm (Levant 1993) with anti-windup: one step, written once.

Two discretisations of ``v = -k1 sig(s)^rho + w``, ``w' = -k2 sign(s)`` over a period h:

* :func:`stc_step`, explicit (semi-implicit Euler): ``w`` integrated with the current
  ``sign(s)``, ``v`` from the current ``s``;
* :func:`stc_implicit_step`, implicit Euler (Brogliato, Polyakov & Efimov 2020): ``s`` at the
  period's end is predicted from the current ``s`` and its slope, and the set-valued sign is
  solved there exactly (one scalar monotone equation), which removes the numerical chattering
  of the unperturbed loop.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._jit import jitable, kernel
from .._math import sgn
from ..errors import ConfigError

__all__ = [
    "SuperTwisting",
    "stc_explicit",
    "stc_gains",
    "stc_implicit",
    "stc_implicit_step",
    "stc_step",
]


def stc_gains(C: float) -> tuple[float, float]:
    """Super-twisting gains from a bound C >= ``|delta'|`` [rad/s^3].

    ``k1 = 1.5 sqrt(C)``, ``k2 = 1.1 C`` (Levant; Seeber & Horn 2017).
    """
    if not (np.isfinite(C) and C > 0):
        raise ConfigError(f"super-twisting bound C must be finite and > 0 [rad/s^3], got {C}")
    return 1.5 * float(np.sqrt(C)), 1.1 * float(C)


@jitable
def stc_step(
    s: float, w: float, k1: float, k2: float, rho: float, h: float, hold: bool
) -> tuple[float, float]:
    """One period of ``v = -k1 sig(s)^rho + w``, ``w' = -k2 sign(s)`` for one joint.

    ``rho = 1/2`` is Levant's super-twisting algorithm; a smaller exponent (1/3) gives the
    generalised form whose homogeneity matches a terminal surface (docs/math.md). ``w`` is
    integrated over ``h`` [s] with the current ``sign(s)`` (semi-implicit Euler) and kept when
    ``hold`` (anti-windup) or ``h = 0``.

    Returns:
        (v, the new w).
    """
    sg = sgn(s)
    if h > 0.0 and not hold:
        w = w - h * k2 * sg
    return -k1 * _abs_pow(abs(s), rho) * sg + w, w


@jitable
def _abs_pow(a: float, rho: float) -> float:
    """``a^rho`` for ``a >= 0``; the exponents 1/2 and 1/3 by sqrt and cbrt (faster than pow)."""
    if rho == 0.5:
        return math.sqrt(a)
    if rho == 1.0 / 3.0:
        return float(np.cbrt(a))
    return float(a**rho)


@jitable
def _stc_root(b: float, a: float, rho: float) -> float:
    """The root ``m >= 0`` of ``m + a m^rho = b`` (``b > 0``, ``a >= 0``, ``0 < rho < 1``).

    Solved for ``x = m^rho``: ``x^(1/rho) + a x = b``, convex and increasing in x, by Newton
    from ``min(b^rho, b / a)``, above the root (so the iterates decrease monotonically to it);
    ``rho = 1/2`` in closed form.
    """
    if rho == 0.5:
        x = 2.0 * b / (a + math.sqrt(a * a + 4.0 * b))
        return x * x
    x = np.cbrt(b) if rho == 1.0 / 3.0 else b**rho
    if a > 0.0:
        x = min(x, b / a)
    q = 1.0 / rho
    for _ in range(60):
        xq = x * x * x if rho == 1.0 / 3.0 else x**q
        step = (xq + a * x - b) / (q * xq / x + a) if x > 0.0 else 0.0
        x -= step
        if abs(step) <= 1e-15 * x:
            break
    return x * x * x if rho == 1.0 / 3.0 else x**q


@jitable
def stc_implicit_step(
    r: float, w: float, k1: float, k2: float, rho: float, h: float, g: float, hold: bool
) -> tuple[float, float]:
    """One implicit-Euler period of the super-twisting law for one joint.

    The sliding variable moves as ``s' = g (v + delta)`` (``g = ds/dev >= 0``, the law's
    input gain; ``delta`` unknown, taken 0). With ``r`` the prediction of ``s`` at the period's
    end under ``v = w`` (``r = s + h g w`` plus the caller's known drift), the end value
    ``s+`` and the selected sign ``sigma`` solve

    .. code-block:: text

        s+ + h g k1 sig(s+)^rho + h^2 g k2 sigma = r,     sigma in Sign(s+)   (set-valued)
        w+ = w - h k2 sigma,        v = -k1 sig(s+)^rho + w+

    (so that ``s+ = r + h g (v - w)``): ``s+ = 0`` and ``sigma = r / (h^2 g k2)`` when
    ``|r| <= h^2 g k2``; else ``sigma = sign(r)`` and ``|s+|`` is the root of the monotone
    ``m + h g k1 m^rho = |r| - h^2 g k2`` (:func:`_stc_root`). When ``hold`` (anti-windup) or
    ``h = 0``, ``w+ = w`` and the k2 term drops out (``s+ + h g k1 sig(s+)^rho = r``); with
    ``h = 0`` or ``g = 0`` this is ``s+ = r``.

    Returns:
        (v, the new w).
    """
    integrate = h > 0.0 and not hold
    c3 = h * h * g * k2 if integrate else 0.0
    ar = abs(r)
    if c3 > 0.0 and ar <= c3:
        m = 0.0
        sg = r / c3
    else:
        b = ar - c3
        m = _stc_root(b, h * g * k1, rho) if b > 0.0 else 0.0
        sg = sgn(r)
    if integrate:
        w = w - h * k2 * sg
    if m == 0.0:
        return w, w
    return -k1 * _abs_pow(m, rho) * sgn(r) + w, w


@jitable
def stc_explicit(
    s: float, r: float, w: float, k1: float, k2: float, rho: float, h: float, g: float, hold: bool
) -> tuple[float, float]:
    """The super-twisting step a law composes, explicit: :func:`stc_step` on ``s``.

    ``r`` (the prediction of ``s`` at the period's end) and ``g`` (the input gain) are the
    implicit step's; the explicit one ignores them. A law is written once around this
    signature and composed with :func:`stc_explicit` or :func:`stc_implicit` at compile time.

    Returns:
        (v, the new w).
    """
    return stc_step(s, w, k1, k2, rho, h, hold)


@jitable
def stc_implicit(
    s: float, r: float, w: float, k1: float, k2: float, rho: float, h: float, g: float, hold: bool
) -> tuple[float, float]:
    """The super-twisting step a law composes, implicit: :func:`stc_implicit_step` on ``r``.

    Returns:
        (v, the new w).
    """
    return stc_implicit_step(r, w, k1, k2, rho, h, g, hold)


@kernel
def _stc_array(
    s: np.ndarray,
    w: np.ndarray,
    k1: np.ndarray,
    k2: np.ndarray,
    rho: float,
    h: float,
    hold: np.ndarray,
    out: np.ndarray,
) -> None:
    """:func:`stc_step` for every joint, in place (w, out)."""
    for j in range(s.shape[0]):
        out[j], w[j] = stc_step(s[j], w[j], k1[j], k2[j], rho, h, hold[j])


class SuperTwisting:
    """``v = -k1 sig(s)^rho + w``, ``w' = -k2 sign(s)``, per joint (array interface).

    Controllers compile :func:`stc_step` into their period; this class evaluates the same step
    on arrays.

    Args:
        n: number of joints.
        k1: [rad^(1/2) / s^2], > 0 (scalar or per joint).
        k2: [rad / s^3], > 0 (scalar or per joint).
        rho: the exponent of the proportional term, in (0, 1) (1/2: Levant's algorithm).
    """

    def __init__(self, n: int, k1: Any, k2: Any, rho: float = 0.5) -> None:
        self.rho = float(rho)
        if not 0.0 < self.rho < 1.0:
            raise ConfigError(f"super-twisting exponent rho must lie in (0, 1), got {rho}")
        self.k1 = np.broadcast_to(np.asarray(k1, dtype=float), (n,)).copy()
        self.k2 = np.broadcast_to(np.asarray(k2, dtype=float), (n,)).copy()
        for name, k in (("k1", self.k1), ("k2", self.k2)):
            if not np.all(np.isfinite(k)) or np.any(k <= 0):
                raise ConfigError(f"super-twisting gain {name} must be finite and > 0, got {k}")
        self.w = np.zeros(n)

    def reset(self) -> None:
        """w(0) = 0."""
        self.w[:] = 0.0

    def output(self, s: Any) -> np.ndarray:
        """V = -k1 sig(s)^rho + w (w unchanged)."""
        s = np.asarray(s, dtype=np.float64)
        out = np.empty_like(self.w)
        hold = np.zeros(s.shape, bool)
        _stc_array(s, self.w.copy(), self.k1, self.k2, self.rho, 0.0, hold, out)
        return out

    def advance(self, s: Any, dt: float, hold: Any = None) -> None:
        """Integrate w over dt; joints where ``hold`` is True keep their w."""
        s = np.asarray(s, dtype=np.float64)
        hold = np.zeros(s.shape, bool) if hold is None else np.asarray(hold, dtype=bool)
        _stc_array(s, self.w, self.k1, self.k2, self.rho, float(dt), hold, np.empty_like(self.w))
