"""Fast non-singular terminal sliding surface (Yang & Yang 2011)."""

from __future__ import annotations

import numpy as np

from ..._math import sgn
from ...errors import ConfigError
from ...params import Param, Spec, num
from .base import SURFACES, Surface

__all__ = ["FastNonsingularTerminalSurface"]

SPEC = Spec(
    Param("alpha", num(0, open_lo=True), "gain of the position term", "rad^(1-g1)", 1.0,
          row=True),
    Param("beta", num(0, open_lo=True), "gain of the velocity term", "rad^(1-g2) s^g2", 0.4,
          row=True),
    Param("g1", num(1, open_lo=True), "exponent on e, > g2", "", 2.0, row=True),
    Param("g2", num(1, 2, open_lo=True, open_hi=True), "exponent on ev, in (1, 2)", "", 1.4,
          row=True),
)  # fmt: skip
R = SPEC.rows


@SURFACES.register(
    "fast-nonsingular-terminal", "s = e + alpha sig(e)^g1 + beta sig(ev)^g2 (Yang & Yang 2011)"
)
class FastNonsingularTerminalSurface(Surface):
    """Fast non-singular terminal surface (Yang & Yang 2011).

    .. code-block:: text

        s = e + alpha sig(e)^g1 + beta sig(ev)^g2          (g1 > g2, 1 < g2 < 2)
        ds/dev = beta g2 |ev|^(g2 - 1)
        drift  = (1 + alpha g1 |e|^(g1 - 1)) sig(ev)^(2 - g2) / (beta g2)

    Args:
        alpha: [rad^(1 - g1)], > 0.
        beta: [rad^(1 - g2) s^g2], > 0.
        g1: exponent on e, > g2.
        g2: exponent on ev, in (1, 2).
    """

    spec = SPEC
    alpha: float
    beta: float
    g1: float
    g2: float

    def validate(self) -> None:  # noqa: D102
        if not self.g1 > self.g2:
            raise ConfigError(f"surface g1 must be > g2 = {self.g2}, got {self.g1}")

    @staticmethod
    def kernel(e: float, ev: float, P: np.ndarray, j: int) -> tuple[float, float, float]:
        """(s, ds/dev, drift)."""
        alpha, beta, g1, g2 = P[R.alpha, j], P[R.beta, j], P[R.g1, j], P[R.g2, j]
        ae, av = abs(e), abs(ev)
        s = e + alpha * (sgn(e) * ae**g1) + beta * (sgn(ev) * av**g2)
        ds = beta * g2 * av ** (g2 - 1.0)
        scale = 1.0 + alpha * g1 * ae ** (g1 - 1.0)
        drift = scale * (sgn(ev) * av ** (2.0 - g2)) / (beta * g2)
        return s, ds, drift
