"""The continuous twisting algorithm (Torres-Gonzalez, Sanchez, Fridman & Moreno 2017)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..._math import sgn, spow
from ...errors import ConfigError
from ...params import Param, list_of, num
from ..computed_torque import BASE_SPEC, ComputedTorqueController

if TYPE_CHECKING:
    from ...robot import Robot

__all__ = ["ContinuousTwisting", "cta_gains"]

SPEC = BASE_SPEC.extend(
    Param("L", num(0, open_lo=True), "bound on |delta'| for the gains cta_gains(L)", "rad/s^3",
          1.0),
    Param("gains", list_of(num(0, open_lo=True), 4), "explicit (k1, k2, k3, k4) instead of L",
          "", None),
    rows=("k1", "k2", "k3", "k4"),
)  # fmt: skip
R = SPEC.rows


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
    spec = SPEC
    L: float
    gains: list[float] | None

    def setup(self, robot: Robot) -> None:  # noqa: D102
        self.k = cta_gains(self.L) if self.gains is None else tuple(self.gains)

    def row_values(self) -> dict[str, Any]:  # noqa: D102
        return dict(zip(self.spec.row_names, self.k, strict=True))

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
    ) -> tuple[float, float]:
        """The CTA; X row w; reports s = e (it has no surface)."""
        w = X[0, j]
        if h > 0.0 and not hold:
            w = w - h * (P[R.k3, j] * sgn(e) + P[R.k4, j] * sgn(ev))
            X[0, j] = w
        return ad - P[R.k1, j] * spow(e, 1.0 / 3.0) - P[R.k2, j] * spow(ev, 0.5) + w, s
