"""The position error as the recorded sliding variable, for laws without a surface."""

from __future__ import annotations

import numpy as np

from .base import Surface

__all__ = ["TrackingError"]


class TrackingError(Surface):
    """The position error as the recorded "sliding variable": ``s = e`` (no slope, no drift).

    Used by controllers that have no sliding surface (computed-torque PD, continuous twisting).
    Not registered: it is no surface to choose in a scenario.
    """

    kind = "tracking-error"

    @staticmethod
    def kernel(e: float, ev: float, P: np.ndarray, j: int) -> tuple[float, float, float]:
        """(e, 0, 0)."""
        return e, 0.0, 0.0
