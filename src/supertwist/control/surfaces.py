"""Sliding surfaces ``s(e, ev)`` and the drift term that makes the control law non-singular.

Each surface has the form ``s = e + phi(e, ev)`` per joint, with ``e = y - qd`` and
``ev = v_hat - qd'``. With ``u = qd'' - drift(e, ev) + v`` in the acceleration channel,

.. code-block:: text

    s' = (d phi / d ev) (v + delta)

so the super-twisting term ``v`` acts on ``s`` directly, scaled by a non-negative gain that is
bounded where the drift is (no ``|ev|^(1 - p/q)`` factor, which the paper's eq. (18)/(35) has and
which is unbounded at ev = 0).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from .._math import sig
from ..errors import ConfigError

__all__ = [
    "FastNonsingularTerminalSurface",
    "LinearSurface",
    "NonsingularTerminalSurface",
    "Surface",
    "surface_from_config",
]


class Surface(ABC):
    """A sliding variable s(e, ev) and its non-singular drift term."""

    kind: str = ""

    @abstractmethod
    def value(self, e: np.ndarray, ev: np.ndarray) -> np.ndarray:
        """Sliding variable s [rad]."""

    @abstractmethod
    def drift(self, e: np.ndarray, ev: np.ndarray) -> np.ndarray:
        """The term subtracted from qd'' so that s' = phi'(ev) (v + delta) [rad/s^2]."""

    @abstractmethod
    def to_config(self) -> dict[str, Any]:
        """The TOML table that rebuilds this surface."""


def _odd_positive(x: Any, name: str) -> int:
    if isinstance(x, bool) or not float(x).is_integer():
        raise ConfigError(f"surface {name} must be a positive odd integer, got {x}")
    i = int(x)
    if i <= 0 or i % 2 == 0:
        raise ConfigError(f"surface {name} must be a positive odd integer, got {x}")
    return i


def _positive(x: Any, name: str, unit: str) -> float:
    v = float(x)
    if not np.isfinite(v) or v <= 0:
        raise ConfigError(f"surface {name} must be finite and > 0 [{unit}], got {x}")
    return v


class NonsingularTerminalSurface(Surface):
    """Non-singular terminal sliding surface (Feng, Yu & Man 2002, eq. 7).

    ``s = e + (1/beta) sig(ev)^(p/q)``, drift ``beta (q/p) sig(ev)^(2 - p/q)``.

    Args:
        beta: [rad^(p/q - 1) s^(-p/q)], > 0.
        p: positive odd integer.
        q: positive odd integer with 1 < p/q < 2.
    """

    kind = "nonsingular-terminal"

    def __init__(self, beta: float = 2.5, p: int = 5, q: int = 3) -> None:
        self.p = _odd_positive(p, "p")
        self.q = _odd_positive(q, "q")
        if not 1.0 < self.p / self.q < 2.0:
            raise ConfigError(
                f"surface exponent p/q = {self.p}/{self.q} must lie in (1, 2) (e.g. 5/3, 7/5)"
            )
        self.beta = _positive(beta, "beta", "rad^(p/q-1) s^(-p/q)")
        self._r = self.p / self.q

    def value(self, e: np.ndarray, ev: np.ndarray) -> np.ndarray:  # noqa: D102
        return e + sig(ev, self._r) / self.beta

    def drift(self, e: np.ndarray, ev: np.ndarray) -> np.ndarray:  # noqa: D102
        return (self.beta / self._r) * sig(ev, 2.0 - self._r)

    def to_config(self) -> dict[str, Any]:  # noqa: D102
        return {"type": self.kind, "beta": self.beta, "p": self.p, "q": self.q}


class FastNonsingularTerminalSurface(Surface):
    """Fast non-singular terminal surface (Yang & Yang 2011).

    ``s = e + alpha sig(e)^g1 + beta sig(ev)^g2`` with g1 > g2 and 1 < g2 < 2; drift
    ``(1 + alpha g1 |e|^(g1 - 1)) sig(ev)^(2 - g2) / (beta g2)``.

    Args:
        alpha: [rad^(1 - g1)], > 0.
        beta: [rad^(1 - g2) s^g2], > 0.
        g1: exponent on e, > g2.
        g2: exponent on ev, in (1, 2).
    """

    kind = "fast-nonsingular-terminal"

    def __init__(self, alpha: float = 1.0, beta: float = 0.4, g1: float = 2.0, g2: float = 1.4):
        self.alpha = _positive(alpha, "alpha", "rad^(1-g1)")
        self.beta = _positive(beta, "beta", "rad^(1-g2) s^g2")
        self.g1, self.g2 = float(g1), float(g2)
        if not 1.0 < self.g2 < 2.0:
            raise ConfigError(f"surface g2 must lie in (1, 2), got {g2}")
        if not self.g1 > self.g2:
            raise ConfigError(f"surface g1 must be > g2 = {self.g2}, got {g1}")

    def value(self, e: np.ndarray, ev: np.ndarray) -> np.ndarray:  # noqa: D102
        return e + self.alpha * sig(e, self.g1) + self.beta * sig(ev, self.g2)

    def drift(self, e: np.ndarray, ev: np.ndarray) -> np.ndarray:  # noqa: D102
        scale = 1.0 + self.alpha * self.g1 * np.abs(e) ** (self.g1 - 1.0)
        return scale * sig(ev, 2.0 - self.g2) / (self.beta * self.g2)

    def to_config(self) -> dict[str, Any]:  # noqa: D102
        return {
            "type": self.kind,
            "alpha": self.alpha,
            "beta": self.beta,
            "g1": self.g1,
            "g2": self.g2,
        }


class LinearSurface(Surface):
    """Linear surface ``s = e + ev / lam`` (i.e. ``lam s = ev + lam e``), drift ``lam ev``.

    Args:
        lam: bandwidth [1/s], > 0.
    """

    kind = "linear"

    def __init__(self, lam: float = 5.0) -> None:
        self.lam = _positive(lam, "lam", "1/s")

    def value(self, e: np.ndarray, ev: np.ndarray) -> np.ndarray:  # noqa: D102
        return e + ev / self.lam

    def drift(self, e: np.ndarray, ev: np.ndarray) -> np.ndarray:  # noqa: D102
        return self.lam * ev

    def to_config(self) -> dict[str, Any]:  # noqa: D102
        return {"type": self.kind, "lam": self.lam}


_SURFACES: dict[str, type[Surface]] = {
    c.kind: c for c in (NonsingularTerminalSurface, FastNonsingularTerminalSurface, LinearSurface)
}


def surface_from_config(cfg: dict[str, Any]) -> Surface:
    """Build a surface from its TOML table (``type`` plus the constructor's arguments)."""
    cfg = dict(cfg)
    kind = cfg.pop("type", NonsingularTerminalSurface.kind)
    if kind not in _SURFACES:
        raise ConfigError(f"unknown surface type {kind!r}; valid: {sorted(_SURFACES)}")
    try:
        return _SURFACES[kind](**cfg)
    except TypeError as exc:
        raise ConfigError(f"surface {kind!r}: {exc}") from None
