"""What a controller is to ``simulate`` and to a user's loop: the protocols, without a base class.

Any object with ``reset``, ``update`` and ``estimates`` (:class:`ControllerProtocol`) can be
driven by :func:`~supertwist.simulate` or by a user's own loop; one that also has ``advance``
and ``signals`` (:class:`FastStepController`) is driven through those, without input checks.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

__all__ = ["ControllerProtocol", "FastStepController"]


@runtime_checkable
class ControllerProtocol(Protocol):
    """What :func:`~supertwist.simulate` needs of a controller.

    Optional members that ``simulate`` uses when present: ``uses_oracle`` (bool) with
    ``feed_oracle(q, v)``, ``sliding_variable`` (n,), and the :class:`FastStepController` methods.
    """

    dt: float

    def reset(self, t0: float, y0: Any, v0: Any = None) -> None:
        """Start at time t0 [s] from the measured positions y0 (n,) [rad]."""

    def update(self, t: float, y: Any, qd: Any, vd: Any, ad: Any) -> np.ndarray:
        """One control period: measurement and desired state in, joint torque (n,) [N m] out."""

    @property
    def estimates(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q_hat, v_hat, d_hat) after the last update."""


@runtime_checkable
class FastStepController(ControllerProtocol, Protocol):
    """The fast-step protocol: one period without input checks, and live views of the signals."""

    def advance(self, steps: int, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray):
        """One period on well-formed inputs, ``steps`` periods after the last; returns tau."""

    def signals(self) -> np.ndarray:
        """Rows q_hat, v_hat, d_hat, s, tau (5, n), updated in place at every period."""
