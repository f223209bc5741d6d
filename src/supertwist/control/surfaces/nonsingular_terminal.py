"""Non-singular terminal sliding surface (Feng, Yu & Man 2002)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..._math import sgn
from ...errors import ConfigError
from ...params import Param, Spec, num, odd_integer
from .base import SURFACES, Surface

__all__ = ["NonsingularTerminalSurface"]

SPEC = Spec(
    Param("beta", num(0, open_lo=True), "gain of the velocity term", "rad^(p/q-1) s^(-p/q)",
          2.5, auto=True),
    Param("p", odd_integer(), "numerator of the exponent p/q, with 1 < p/q < 2", "", 5),
    Param("q", odd_integer(), "denominator of the exponent p/q", "", 3),
    rows=("ratio", "beta"),
)  # fmt: skip
R = SPEC.rows


@SURFACES.register("nonsingular-terminal", "s = e + sig(ev)^(p/q) / beta (Feng, Yu & Man 2002)")
class NonsingularTerminalSurface(Surface):
    """Non-singular terminal sliding surface (Feng, Yu & Man 2002, eq. 7).

    .. code-block:: text

        s = e + (1/beta) sig(ev)^(p/q)
        ds/dev = (p/q) |ev|^(p/q - 1) / beta
        drift  = beta (q/p) sig(ev)^(2 - p/q)

    Args:
        beta: [rad^(p/q - 1) s^(-p/q)], > 0; ``"auto"`` in a scenario derives it from the
            trajectory and the initial error
            (:func:`~supertwist.control.gains.derivation.surface_beta`).
        p: positive odd integer.
        q: positive odd integer with 1 < p/q < 2.
    """

    spec = SPEC
    beta: float
    p: int
    q: int

    def validate(self) -> None:  # noqa: D102
        if not 1.0 < self.p / self.q < 2.0:
            raise ConfigError(
                f"surface exponent p/q = {self.p}/{self.q} must lie in (1, 2) (e.g. 5/3, 7/5)"
            )

    @property
    def ratio(self) -> float:
        """p/q."""
        return self.p / self.q

    def row_values(self) -> dict[str, Any]:  # noqa: D102
        return {"ratio": self.ratio, "beta": self.beta}

    @staticmethod
    def kernel(e: float, ev: float, P: np.ndarray, j: int) -> tuple[float, float, float]:
        """(s, ds/dev, drift)."""
        r = P[R.ratio, j]
        beta = P[R.beta, j]
        a = abs(ev)
        if a == 0.0:  # (1 < r < 2: the slope and the drift vanish at ev = 0)
            return e, 0.0, 0.0
        ar = a**r  # one power: |ev|^(r-1) = ar / a, |ev|^(2-r) = a^2 / ar
        s = e + sgn(ev) * ar / beta
        ds = r * (ar / a) / beta
        drift = (beta / r) * (sgn(ev) * (a * a / ar))
        return s, ds, drift

    @classmethod
    def auto(cls, name: str, table: dict[str, Any], ctx: Any) -> Any:
        """``beta = "auto"``: :func:`~supertwist.control.gains.derivation.surface_beta`.

        The ``beta`` that makes the surface's velocity term at the trajectory's peak speed
        comparable to the initial error (the derivation's docstring).
        """
        from ..gains.derivation import surface_beta

        surf = cls(**{**table, "beta": 1.0})  # validates p, q
        return surface_beta(
            ctx.trajectory, ctx.duration, surf.p, surf.q, ctx.initial_error, ctx.samples
        )
