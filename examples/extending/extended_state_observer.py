"""A new observer in one file: the linear extended-state observer (ESO) with the model injected.

.. code-block:: text

    eps = y - z0
    z0' = z1 + 3 w0 eps
    z1' = z2 + 3 w0^2 eps + M0^-1 (tau - C0 z1 - G0)
    z2' = w0^3 eps                      (z2 -> the lumped disturbance d)

Gains by bandwidth parametrisation (Gao 2003): all observer poles at -w0. Asymptotic, not finite
time: a linear baseline for the HOSM observer. Registered as ``[observer] type = "eso"``. Its
parameter ``w0`` is declared in ``SPEC``; the kernel's rows (the gains 3 w0, 3 w0^2, w0^3) are
derived from it in ``row_values``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from supertwist import OBSERVERS, Observer
from supertwist.params import Param, Spec, num

SPEC = Spec(
    Param("w0", num(0, open_lo=True), "observer bandwidth (w0 dt well below 1)", "rad/s", 200.0),
    rows=("g0", "g1", "g2"),
)
R = SPEC.rows


@OBSERVERS.register("eso", "linear extended-state observer, bandwidth w0, model injected")
class ExtendedStateObserver(Observer):
    """Linear extended-state observer (see the module docstring).

    Args:
        robot: nominal model.
        dt: update period [s].
        w0: observer bandwidth [rad/s], > 0 (w0 dt well below 1 for explicit Euler).
    """

    spec = SPEC
    w0: float

    @staticmethod
    def kernel(
        Z: np.ndarray, j: int, y: float, y1: float, f0: float, P: np.ndarray, h: float
    ) -> None:
        """One explicit Euler step of joint j from the sample y."""
        eps = y - Z[0, j]
        z1, z2 = Z[1, j], Z[2, j]
        Z[0, j] += h * (z1 + P[R.g0, j] * eps)
        Z[1, j] = z1 + h * (z2 + P[R.g1, j] * eps + f0)
        Z[2, j] = z2 + h * (P[R.g2, j] * eps)

    def row_values(self) -> dict[str, Any]:
        w = self.w0
        return {"g0": 3.0 * w, "g1": 3.0 * w * w, "g2": w**3}
