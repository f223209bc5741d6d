"""The paper's control law, eq. (35), as printed except for its proven typos."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ..._math import spow
from ...errors import ConfigError
from ..super_twisting import stc_implicit_step, stc_step
from .ntstc import NTSTController

if TYPE_CHECKING:
    from ...observers.base import Observer
    from ...robot import Robot
    from ..surfaces import Surface

__all__ = ["PaperNTSTController"]


class PaperNTSTController(NTSTController):
    """NTSTC with the paper's eq. (35): the super-twisting term scaled by the inverse slope.

    .. code-block:: text

        s = e + (1/beta) sig(ev)^(p/q)
        v = -k1 sig(s)^(1/2) + w,      w' = -k2 sign(s)
        u = qd'' - beta (q/p) sig(ev)^(2 - p/q) + (beta q/p) max(|ev|, eps)^(1 - p/q) v
              - alpha2 sig(e)^(1/3) [- d_hat]

    so that ``s' = v + delta`` outside ``|ev| < eps``: the super-twisting algorithm acts on
    ``s`` with unit input gain. Two typos of the printed equation are corrected: the sign of
    the k1 and k2 terms (as printed the loop runs away), and the factor
    ``|ev|^(1 - p/q)``, unbounded at ``ev = 0``, is regularised as ``max(|ev|, eps)^(1 - p/q)``
    (``eps`` [rad/s] documented, not in the paper). For a surface other than the non-singular
    terminal one the factor is ``1 / max(ds/dev, ds/dev at eps)``.

    Args:
        robot, dt, observer, surface, C, k1, k2, compensation, saturate, effort_limits: as for
            :class:`~supertwist.NTSTController`.
        eps: regularisation of the singular factor [rad/s], > 0.
        alpha2: gain of the term ``-alpha2 sig(e)^(1/3)`` of eq. (35) [rad^(2/3)/s^2], >= 0.
        discretization: ``"explicit"`` or ``"implicit"`` as for the NTSTC; the implicit step's
            input gain is ``g = ds/dev / max(ds/dev, ds/dev at eps)`` and its prediction
            ``s + h (g w - ds/dev alpha2 sig(e)^(1/3))``.
    """

    name = "ntstc-paper"

    def __init__(
        self,
        robot: Robot,
        dt: float,
        observer: Observer,
        surface: Surface | None = None,
        C: float | None = 5.0,
        k1: Any = None,
        k2: Any = None,
        compensation: bool = True,
        saturate: bool = True,
        effort_limits: Any = None,
        eps: float = 1e-3,
        alpha2: float = 0.0,
        discretization: str = "explicit",
    ) -> None:
        self.eps, self.alpha2 = float(eps), float(alpha2)
        if not (math.isfinite(self.eps) and self.eps > 0):
            raise ConfigError(f"ntstc-paper eps must be finite and > 0 [rad/s], got {eps}")
        if not (math.isfinite(self.alpha2) and self.alpha2 >= 0):
            raise ConfigError(f"ntstc-paper alpha2 must be finite and >= 0, got {alpha2}")
        super().__init__(
            robot, dt, observer, surface, C=C, k1=k1, k2=k2, compensation=compensation,
            saturate=saturate, effort_limits=effort_limits, exponent=0.5, band=0.0,
            discretization=discretization,
        )  # fmt: skip

    @staticmethod
    def law(
        X: np.ndarray,
        j: int,
        e: float,
        ev: float,
        s: float,
        ds: float,
        drift: float,
        ad: float,
        h: float,
        hold: bool,
        P: np.ndarray,
    ) -> float:
        """Eq. (35), corrected; P rows k1, k2, rho, ds/dev at eps, alpha2, scheme; X row w."""
        scale, a2 = max(ds, P[3, j]), P[4, j] * spow(e, 1.0 / 3.0)
        if P[5, j] == 0.0:
            v, w = stc_step(s, X[0, j], P[0, j], P[1, j], P[2, j], h, hold)
        else:
            g, w = max(ds, 0.0) / scale, X[0, j]
            r = s + h * (g * w - max(ds, 0.0) * a2)
            v, w = stc_implicit_step(r, w, P[0, j], P[1, j], P[2, j], h, g, hold)
        X[0, j] = w
        return ad - drift + v / scale - a2

    def law_params(self) -> tuple[Any, ...]:  # noqa: D102
        n = self.n
        slope_eps = self.surface.slope(np.zeros(n), np.full(n, self.eps))
        scheme = 1.0 if self.discretization == "implicit" else 0.0
        return (self.stc.k1, self.stc.k2, self.stc.rho, slope_eps, self.alpha2, scheme)
