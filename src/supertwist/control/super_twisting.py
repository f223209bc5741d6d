"""The super-twisting algorithm (Levant 1993) with anti-windup."""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError

__all__ = ["SuperTwisting", "stc_gains"]


def stc_gains(C: float) -> tuple[float, float]:
    """Super-twisting gains from a bound C >= |delta'| [rad/s^3].

    ``k1 = 1.5 sqrt(C)``, ``k2 = 1.1 C`` (Levant; Seeber & Horn 2017).
    """
    if not (np.isfinite(C) and C > 0):
        raise ConfigError(f"super-twisting bound C must be finite and > 0 [rad/s^3], got {C}")
    return 1.5 * float(np.sqrt(C)), 1.1 * float(C)


class SuperTwisting:
    """``v = -k1 sig(s)^(1/2) + w``, ``w' = -k2 sign(s)``, per joint.

    Args:
        n: number of joints.
        k1: [rad^(1/2) / s^2], > 0 (scalar or per joint).
        k2: [rad / s^3], > 0 (scalar or per joint).
    """

    def __init__(self, n: int, k1: float | np.ndarray, k2: float | np.ndarray) -> None:
        self.k1 = np.broadcast_to(np.asarray(k1, dtype=float), (n,)).copy()
        self.k2 = np.broadcast_to(np.asarray(k2, dtype=float), (n,)).copy()
        for name, k in (("k1", self.k1), ("k2", self.k2)):
            if not np.all(np.isfinite(k)) or np.any(k <= 0):
                raise ConfigError(f"super-twisting gain {name} must be finite and > 0, got {k}")
        self.w = np.zeros(n)

    def reset(self) -> None:
        """w(0) = 0."""
        self.w = np.zeros_like(self.w)

    def output(self, s: np.ndarray) -> np.ndarray:
        """V = -k1 sig(s)^(1/2) + w."""
        return -self.k1 * np.sqrt(np.abs(s)) * np.sign(s) + self.w

    def advance(self, s: np.ndarray, dt: float, hold: np.ndarray | None = None) -> None:
        """Integrate w over dt (explicit Euler); joints where ``hold`` is True keep their w."""
        dw = -dt * self.k2 * np.sign(s)
        if hold is not None:
            dw = np.where(hold, 0.0, dw)
        self.w = self.w + dw
