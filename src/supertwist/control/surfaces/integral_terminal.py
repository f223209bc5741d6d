"""Integral terminal sliding surface (Chiu 2012): a surface with state, and no reaching phase."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from ..._math import spow
from ...params import Param, Spec, num
from .base import SURFACES, Surface

__all__ = ["IntegralTerminalSurface"]

SPEC = Spec(
    Param("c1", num(0, open_lo=True), "gain of the position term", "rad^(1-a1) s^-2", 25.0,
          row=True),
    Param("c2", num(0, open_lo=True), "gain of the velocity term", "rad^(1-a2) s^(a2-2)", 10.0,
          row=True),
    Param("a2", num(0, 1, open_lo=True, open_hi=True),
          "exponent on ev, in (0, 1); the exponent on e is a1 = a2 / (2 - a2)", "", 2.0 / 3.0,
          row=True),
)  # fmt: skip
R = SPEC.rows


@SURFACES.register(
    "integral-terminal", "s = ev + integral(c2 sig(ev)^a2 + c1 sig(e)^a1) (Chiu 2012); s(0) = 0"
)
class IntegralTerminalSurface(Surface):
    """Integral terminal sliding surface (C.-S. Chiu, Automatica 48(2), 2012, sec. 3).

    .. code-block:: text

        s = ev + sigma,      sigma' = c2 sig(ev)^a2 + c1 sig(e)^a1,     a1 = a2 / (2 - a2)
        ds/dev = 1,          drift = c2 sig(ev)^a2 + c1 sig(e)^a1

    ``sigma`` (the state row) starts at ``-ev`` at the first period, so that ``s = 0`` from
    the start: no reaching phase. On ``s = 0`` the error obeys
    ``e'' = -c2 sig(e')^a2 - c1 sig(e)^a1``, which reaches ``e = e' = 0`` in finite time for
    ``0 < a2 < 1`` and ``c1, c2 > 0`` (Bhat & Bernstein 2005, homogeneity). Unlike
    ``s = e + phi(e, ev)``, ``s`` here is in rad/s and its slope is 1. The state is advanced
    by explicit Euler with the period's (e, ev).

    Args:
        c1: gain of the position term [rad^(1-a1)/s^2], > 0.
        c2: gain of the velocity term [rad^(1-a2) s^(a2-2)], > 0.
        a2: exponent on ev, in (0, 1).
    """

    spec = SPEC
    state: ClassVar[tuple[str, ...]] = ("sigma",)
    c1: float
    c2: float
    a2: float

    @staticmethod
    def kernel(  # type: ignore[override]
        e: float, ev: float, P: np.ndarray, j: int, S: np.ndarray
    ) -> tuple[float, float, float]:
        """(s, ds/dev, drift) with the state row sigma."""
        a2 = P[R.a2, j]
        drift = P[R.c2, j] * spow(ev, a2) + P[R.c1, j] * spow(e, a2 / (2.0 - a2))
        return ev + S[0, j], 1.0, drift

    @staticmethod
    def advance(e: float, ev: float, P: np.ndarray, j: int, S: np.ndarray, h: float) -> None:
        """Sigma <- -ev at the first period (s = 0), else sigma + h sigma'(e, ev)."""
        if h == 0.0:
            S[0, j] = -ev
            return
        a2 = P[R.a2, j]
        S[0, j] += h * (P[R.c2, j] * spow(ev, a2) + P[R.c1, j] * spow(e, a2 / (2.0 - a2)))
