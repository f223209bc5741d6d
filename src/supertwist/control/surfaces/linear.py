"""The linear sliding surface of classical sliding-mode control."""

from __future__ import annotations

import numpy as np

from ...params import Param, Spec, num
from .base import SURFACES, Surface

__all__ = ["LinearSurface"]

SPEC = Spec(Param("lam", num(0, open_lo=True), "bandwidth of the surface", "1/s", 5.0, row=True,
                  auto=False))  # fmt: skip
R = SPEC.rows


@SURFACES.register("linear", "s = e + ev / lam (classical sliding mode)")
class LinearSurface(Surface):
    """Linear surface ``s = e + ev / lam`` (i.e. ``lam s = ev + lam e``).

    ``ds/dev = 1 / lam``, ``drift = lam ev``.

    Args:
        lam: bandwidth [1/s], > 0.
    """

    spec = SPEC
    lam: float

    @staticmethod
    def kernel(e: float, ev: float, P: np.ndarray, j: int) -> tuple[float, float, float]:
        """(s, ds/dev, drift)."""
        lam = P[R.lam, j]
        return e + ev / lam, 1.0 / lam, lam * ev
