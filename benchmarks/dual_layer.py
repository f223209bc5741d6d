"""A dual-layer adaptive HOSM observer (Edwards & Shtessel 2016), for the comparison only.

A plugin (``supertwist --plugin benchmarks/dual_layer.py``, or ``load_plugin``) registering the
observer ``hosm-dual-layer``, measured against the shipped ``hosm-adaptive`` by
benchmarks/adaptive_sweep.py (docs/adaptive.md says why it is not shipped). Per joint j, per
period h, with the innovation ``eps = y - z0``:

.. code-block:: text

    ubar <- ubar + (h / tau) (l3 L sign(eps) - ubar)       the equivalent injection (-> d' in
                                                           the sliding mode)
    delta = L - (|ubar| / alpha + margin) / l3             L should sit above |ubar| / alpha
    L    <- clip(L - h rho sign(delta), L0, cap L0)        first layer
    rho  <- clip(rho + h gamma |delta|, rho0, rho_max)     second layer (gamma = 0: constant)
    a1 = l1 L^(1/3),  a2 = l2 L^(2/3),  a3 = l3 L,  then the explicit observer step

State rows: z0, z1, z2, then L, rho, ubar (a reset zeroes them: L = L0, rho = rho0).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from supertwist import OBSERVERS, HOSMObserver
from supertwist._math import sgn
from supertwist.observers.differentiator import SPEC as DIFFERENTIATOR_SPEC
from supertwist.observers.differentiator import explicit_step
from supertwist.params import Param, num

SPEC = DIFFERENTIATOR_SPEC.without("discretization").extend(
    Param("tau", num(0, open_lo=True), "time constant of the equivalent injection's filter",
          "s", 0.02),
    Param("alpha", num(0, 1, open_lo=True), "L tracks |ubar| / alpha", "", 0.5),
    Param("margin", num(0), "margin over |ubar| / alpha", "rad/s^3", 1.0),
    Param("rate", num(0, open_lo=True), "the first layer's rate rho0, per unit of L0", "1/s",
          10.0),
    Param("rate_cap", num(0, open_lo=True), "the largest rho, per unit of L0", "1/s", 100.0),
    Param("gamma", num(0), "the second layer's gain", "1/s^2", 0.0),
    Param("cap", num(1), "the largest L / L0", "", 10.0),
    rows=("l1", "l2", "l3", "L0", "L_max", "tau", "alpha", "margin", "rho0", "rho_max", "gamma"),
)  # fmt: skip
R = SPEC.rows


@OBSERVERS.register("hosm-dual-layer", "HOSM observer, dual-layer adaptive bound (comparison)")
class DualLayerHOSMObserver(HOSMObserver):
    """The HOSM observer with a dual-layer adaptive bound L per joint (module docstring)."""

    spec = SPEC
    state: ClassVar[tuple[str, ...]] = ("z0", "z1", "z2", "bound", "rate", "injection")
    discretization = "explicit"

    @staticmethod
    def kernel(
        Z: np.ndarray, j: int, y: float, y1: float, f0: float, P: np.ndarray, h: float
    ) -> None:
        """The two layers on ``y - z0``, then one explicit step with the gains of L."""
        eps = y - Z[0, j]
        L0, rho0 = P[R.L0, j], P[R.rho0, j]
        L = max(Z[3, j], L0)
        rho = max(Z[4, j], rho0)
        l3 = P[R.l3, j]
        ub = Z[5, j] + (h / P[R.tau, j]) * (l3 * L * sgn(eps) - Z[5, j])
        delta = L - (abs(ub) / P[R.alpha, j] + P[R.margin, j]) / l3
        L = min(max(L - h * rho * sgn(delta), L0), P[R.L_max, j])
        rho = min(max(rho + h * P[R.gamma, j] * abs(delta), rho0), P[R.rho_max, j])
        Z[3, j], Z[4, j], Z[5, j] = L, rho, ub
        c = np.cbrt(L)
        explicit_step(Z, j, y, f0, P[R.l1, j] * c, P[R.l2, j] * c * c, l3 * L, h)

    def step_kernel(self) -> Any:  # noqa: D102
        return type(self).kernel

    def row_values(self) -> dict[str, Any]:  # noqa: D102
        L0 = np.broadcast_to(np.asarray(self.L, dtype=float), (self.n,))
        l1, l2, l3 = self.lambdas
        return {"l1": l1, "l2": l2, "l3": l3, "L0": L0, "L_max": self.cap * L0,
                "tau": self.tau, "alpha": self.alpha, "margin": self.margin,
                "rho0": self.rate * L0, "rho_max": self.rate_cap * L0,
                "gamma": self.gamma}  # fmt: skip

    def bound(self) -> np.ndarray:
        """The bound in force per joint [rad/s^3]."""
        L0 = np.broadcast_to(np.asarray(self.L, dtype=float), (self.n,))
        return np.maximum(self.Z[3], L0)
