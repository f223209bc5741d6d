"""The continuous twisting algorithm (Torres-Gonzalez, Sanchez, Fridman & Moreno 2017)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..._math import sgn, spow
from ...errors import ConfigError
from ..computed_torque import ComputedTorqueController
from .pd import TrackingError

if TYPE_CHECKING:
    from ...observers.base import Observer
    from ...robot import Robot

__all__ = ["ContinuousTwisting", "cta_gains"]


def cta_gains(L: float) -> tuple[float, float, float, float]:
    """CTA gains for ``|delta'| <= L`` [rad/s^3]: (7 L^(2/3), 5 L^(1/2), 2.3 L, 1.1 L).

    The gain set of Torres-Gonzalez et al. 2017 for L = 1, scaled by the homogeneity weights of
    e, ev and the integral state.
    """
    if not (np.isfinite(L) and L > 0):
        raise ConfigError(f"CTA bound L must be finite and > 0 [rad/s^3], got {L}")
    return 7.0 * L ** (2 / 3), 5.0 * L**0.5, 2.3 * L, 1.1 * L


class ContinuousTwisting(ComputedTorqueController):
    """Continuous twisting on computed torque, velocity from the observer.

    .. code-block:: text

        u  = qd'' - k1 sig(e)^(1/3) - k2 sig(ev)^(1/2) + w [- d_hat]
        w' = -k3 sign(e) - k4 sign(ev)

    A continuous control for relative degree two that reaches ``e = ev = 0`` in finite time
    against a Lipschitz perturbation (Torres-Gonzalez, Sanchez, Fridman & Moreno 2017). ``w``
    is held on joints whose torque was saturated (anti-windup).

    Args:
        robot: nominal model.
        dt: control period [s].
        observer: gives v_hat (and d_hat).
        L: bound on ``|delta'|`` [rad/s^3] for the gains :func:`cta_gains`.
        gains: explicit (k1, k2, k3, k4) instead of L.
        compensation: subtract d_hat from u.
        saturate: clip tau at ``effort_limits``.
        effort_limits: ``|tau|`` bounds [N m]; default the URDF's.
    """

    name = "cta"
    requires_observer = True
    law_state = ("w",)
    integrator_rows = 1

    def __init__(
        self,
        robot: Robot,
        dt: float,
        observer: Observer,
        L: float = 1.0,
        gains: Any = None,
        compensation: bool = True,
        saturate: bool = True,
        effort_limits: Any = None,
    ) -> None:
        g = cta_gains(L) if gains is None else tuple(float(x) for x in gains)
        if len(g) != 4 or not all(np.isfinite(x) and x > 0 for x in g):
            raise ConfigError(f"CTA gains must be four finite numbers > 0, got {gains}")
        self.L = float(L)
        self.gains = g
        super().__init__(
            robot, dt, observer, TrackingError(), compensation=compensation,
            saturate=saturate, effort_limits=effort_limits,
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
        """The CTA; P rows k1, k2, k3, k4; X row w."""
        w = X[0, j]
        if h > 0.0 and not hold:
            w = w - h * (P[2, j] * sgn(e) + P[3, j] * sgn(ev))
            X[0, j] = w
        return ad - P[0, j] * spow(e, 1.0 / 3.0) - P[1, j] * spow(ev, 0.5) + w

    def law_params(self) -> tuple[Any, ...]:  # noqa: D102
        return self.gains
