"""Small elementwise helpers shared by the observers and controllers."""

from __future__ import annotations

import numpy as np

__all__ = ["sig"]


def sig(x: np.ndarray, a: float) -> np.ndarray:
    """``sig(x)^a = |x|^a sign(x)``, elementwise."""
    return np.sign(x) * np.abs(x) ** a
