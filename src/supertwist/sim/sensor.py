"""Encoder model: additive Gaussian noise, then quantisation."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ConfigError
from ..params import Param, Spec, integer, num

__all__ = ["Sensor"]


class Sensor:
    """Position measurement ``y = resolution * round((q + noise) / resolution)``.

    Args:
        noise_std: standard deviation of the additive noise [rad], >= 0.
        resolution: encoder quantum [rad], >= 0 (0: no quantisation).
        seed: seed of the noise; the same seed gives the same noise sequence.
    """

    #: the ``[sensor]`` table
    spec = Spec(
        Param("noise_std", num(0), "standard deviation of the additive noise", "rad", 0.0),
        Param("resolution", num(0), "encoder quantum (0: no quantisation)", "rad", 0.0),
        Param("seed", integer(0), "seed of the noise sequence", "", 0),
        doc="The position sensor (encoder): noise, then quantisation.",
    )

    def __init__(self, noise_std: float = 0.0, resolution: float = 0.0, seed: int | None = 0):
        for name, val in (("noise_std", noise_std), ("resolution", resolution)):
            if not (np.isfinite(val) and val >= 0):
                raise ConfigError(f"sensor {name} must be finite and >= 0 [rad], got {val}")
        self.noise_std = float(noise_std)
        self.resolution = float(resolution)
        self.seed = seed
        self._rng = np.random.default_rng(seed)

    @property
    def ideal(self) -> bool:
        """True when y = q exactly."""
        return self.noise_std == 0.0 and self.resolution == 0.0

    def reset(self) -> None:
        """Restart the noise sequence from the seed."""
        self._rng = np.random.default_rng(self.seed)

    def __call__(self, q: np.ndarray) -> np.ndarray:
        """Measure q."""
        y = q
        if self.noise_std > 0:
            y = y + self._rng.normal(0.0, self.noise_std, size=q.shape)
        if self.resolution > 0:
            y = self.resolution * np.round(y / self.resolution)
        return np.array(y, dtype=float)

    def to_config(self) -> dict[str, Any]:
        """The ``[sensor]`` table."""
        return {
            "noise_std": self.noise_std,
            "resolution": self.resolution,
            "seed": self.seed if self.seed is not None else 0,
        }
