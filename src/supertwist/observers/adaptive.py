"""The HOSM observer with its bound L adapted per joint from the innovation.

The fixed observer (:class:`~supertwist.HOSMObserver`) needs a bound ``L >= |d'|`` known in
advance; a joint that friction, a payload or a light plant pushes beyond it lags (its
estimates fall behind the measurement) and the controller tracks the lag. This observer raises
each joint's bound while that joint's innovation says it lags and lets it decay back to the
designed one otherwise (per joint j, per period h):

.. code-block:: text

    eps = y - z0                      the innovation: the sample against the estimate of the
                                      same instant, before the step
    c  <- c (1 + h r_up / 3)          if |eps| > thr              (c = (L / L0)^(1/3))
    c  <- c (1 - h r_down / 3)        otherwise
                                      thr = max(threshold, 30 a3_0 h^3)
    c  <- clip(c, 1, cap^(1/3))
    a1 = a1_0 c,  a2 = a2_0 c^2,  a3 = a3_0 c^3,  then the observer's step with these gains

so that ``d ln L / dt = +r_up`` or ``-r_down`` [1/s] (to first order in h) and
``L0 <= L <= cap L0``. ``30 a3_0 h^3`` is 30 times the innovation the observer shows by itself
at its period (its precision, as the health checks count it): a threshold below it would keep
L at its cap on an exact sensor. The gains keep Levant's scaling ``a_i ~ L^(i/3)`` (the standard
``a1 = l1 L^(1/3)``, ``a2 = l2 L^(2/3)``, ``a3 = l3 L``). One state row (``scale``, c) per
joint; a reset or a fault restart zeroes it, which counts as ``c = 1`` (the designed bound).
docs/adaptive.md has the measurements behind the defaults.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from .._jit import jitable
from ..params import Param, num
from .base import OBSERVERS
from .differentiator import SPEC as DIFFERENTIATOR_SPEC
from .differentiator import explicit_step, implicit_step
from .gains import adapt_scale
from .hosm import HOSMObserver

__all__ = ["PRECISION_FACTOR", "SCALE", "AdaptiveHOSMObserver", "innovation_threshold"]

#: the row of Z holding c = (L / L0)^(1/3)
SCALE = 3

#: the threshold is never below this many times the observer's precision ``a3 dt^3`` (the
#: innovation it shows by itself at its period; the health checks' factor)
PRECISION_FACTOR = 30.0

#: the parameters of ``hosm-adaptive``: the fixed observer's, then the adaptation's
SPEC = DIFFERENTIATOR_SPEC.extend(
    Param("threshold", num(0), "innovation |y - q_hat| above which the bound rises, at "
          "least 30 a3 dt^3 ('auto': 3 counts + 3 noise standard deviations of the [sensor])",
          "rad", 3e-4, per_joint=True, auto=True),
    Param("rise", num(0), "rate at which ln L rises while the innovation is above the "
          "threshold", "1/s", 50.0),
    Param("decay", num(0), "rate at which ln L falls back while it is below", "1/s", 0.5),
    Param("cap", num(1), "the largest L / L0", "", 10.0),
    rows=("a1", "a2", "a3", "threshold", "up", "down", "c_max"),
)  # fmt: skip
R = SPEC.rows


def innovation_threshold(resolution: float, noise: float) -> float:
    """The threshold of the adaptation for a sensor (``threshold = "auto"``) [rad].

    ``3 resolution + 3 noise``: three encoder counts and three standard deviations, above the
    innovation an observer that does not lag shows on that sensor (a 16-bit-per-revolution
    encoder without noise: 2.9e-4 rad). 0 for an exact sensor: the observer's own floor
    ``30 a3 dt^3`` applies.

    Args:
        resolution: the encoder's quantum [rad] (0: none).
        noise: the measurement noise's standard deviation [rad].
    """
    return 3.0 * float(resolution) + 3.0 * float(noise)


@jitable
def adapted_gains(
    Z: np.ndarray, j: int, y: float, P: np.ndarray, h: float
) -> tuple[float, float, float]:
    """Joint j's scale adapted on the innovation ``y - z0`` (stored), and the gains at it."""
    c = adapt_scale(Z[SCALE, j], abs(y - Z[0, j]) > P[R.threshold, j], False,
                    P[R.up, j], P[R.down, j], P[R.c_max, j], h)  # fmt: skip
    Z[SCALE, j] = c
    c2 = c * c
    return P[R.a1, j] * c, P[R.a2, j] * c2, P[R.a3, j] * c2 * c


@OBSERVERS.register(
    "hosm-adaptive", "HOSM observer whose bound L rises per joint while the innovation is large"
)
class AdaptiveHOSMObserver(HOSMObserver):
    """The HOSM observer (model injected) with its bound L adapted per joint (module docstring).

    Args:
        robot: nominal model M0, C0, G0.
        dt: update period [s].
        L: the designed bound L0 on ``|d'|`` [rad/s^3], the adaptation's floor (one for all
            joints or one per joint).
        gains: ``"standard"``, ``"paper-printed"`` or explicit (a1, a2, a3): the gains at L0.
        lambdas: (l1, l2, l3) of the standard gains.
        discretization: ``"explicit"`` or ``"implicit"`` Euler (as the fixed observer's).
        threshold: innovation ``|y - q_hat|`` above which L rises [rad], >= 0, one or per
            joint; the kernel uses at least ``30 a3 dt^3`` (the innovation the observer shows
            by itself at its period). ``"auto"`` in a scenario: :func:`innovation_threshold`
            of its ``[sensor]``. The default, 3e-4 rad, is three counts of a
            16-bit-per-revolution encoder.
        rise: ``d ln L / dt`` while above [1/s], >= 0.
        decay: ``-d ln L / dt`` while below [1/s], >= 0.
        cap: the largest ``L / L0``, >= 1 (1: fixed gains).
    """

    spec = SPEC
    state: ClassVar[tuple[str, ...]] = ("z0", "z1", "z2", "scale")
    threshold: Any
    rise: float
    decay: float
    cap: float

    @staticmethod
    def kernel(
        Z: np.ndarray, j: int, y: float, y1: float, f0: float, P: np.ndarray, h: float
    ) -> None:
        """The adaptation on ``y - z0``, then one explicit Euler step from the sample y."""
        a1, a2, a3 = adapted_gains(Z, j, y, P, h)
        explicit_step(Z, j, y, f0, a1, a2, a3, h)

    @staticmethod
    def kernel_implicit(
        Z: np.ndarray, j: int, y: float, y1: float, f0: float, P: np.ndarray, h: float
    ) -> None:
        """The adaptation on ``y - z0``, then one implicit Euler step at the new sample y1."""
        a1, a2, a3 = adapted_gains(Z, j, y, P, h)
        implicit_step(Z, j, y1, f0, a1, a2, a3, h)

    def row_values(self) -> dict[str, Any]:
        """The gains at L0, the threshold (at least ``30 a3 dt^3``) and the rates per period."""
        floor = PRECISION_FACTOR * np.asarray(self.a3, dtype=float) * self.dt**3
        thr = np.maximum(np.asarray(self.threshold, dtype=float), floor)
        return {"a1": self.a1, "a2": self.a2, "a3": self.a3, "threshold": thr,
                "up": self.rise / 3.0, "down": self.decay / 3.0,
                "c_max": float(self.cap) ** (1.0 / 3.0)}  # fmt: skip

    def bound(self) -> np.ndarray:
        """The bound in force per joint, ``L0 c^3`` [rad/s^3] (a copy)."""
        L0 = np.broadcast_to(np.asarray(self.L, dtype=float), (self.n,))
        return L0 * np.maximum(self.Z[SCALE], 1.0) ** 3

    @classmethod
    def auto(cls, name: str, table: dict[str, Any], ctx: Any) -> Any:
        """``L = "auto"``: the derived bound (as ``hosm``); ``threshold = "auto"``: the sensor's.

        The threshold comes from the scenario's ``[sensor]`` (:func:`innovation_threshold`).
        """
        if name == "threshold":
            return innovation_threshold(ctx.resolution, ctx.noise)
        return super().auto(name, table, ctx)
