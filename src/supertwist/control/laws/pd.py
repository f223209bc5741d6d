"""Computed-torque PD control (inverse dynamics control)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ...errors import ConfigError
from ..computed_torque import ComputedTorqueController
from ..surfaces.base import Surface

if TYPE_CHECKING:
    from ...observers.base import Observer
    from ...robot import Robot

__all__ = ["ComputedTorquePD", "TrackingError", "gain_vector"]


def gain_vector(x: Any, n: int, name: str, unit: str, allow_zero: bool = False) -> np.ndarray:
    """A gain as n values (a number is broadcast), finite and > 0 (>= 0 with ``allow_zero``)."""
    arr = np.asarray(x, dtype=float)
    try:
        arr = np.broadcast_to(arr, (n,)).copy()
    except ValueError:
        raise ConfigError(f"gain {name} must be a number or {n} values, got {x!r}") from None
    bad = arr < 0 if allow_zero else arr <= 0
    if not np.all(np.isfinite(arr)) or np.any(bad):
        raise ConfigError(
            f"gain {name} must be finite and {'>=' if allow_zero else '>'} 0 [{unit}]"
        )
    return arr


class TrackingError(Surface):
    """The position error as the recorded "sliding variable": ``s = e`` (no slope, no drift).

    Used by controllers that have no sliding surface (computed-torque PD).
    """

    kind = "tracking-error"

    @staticmethod
    def kernel(e: float, ev: float, P: np.ndarray, j: int) -> tuple[float, float, float]:
        """(e, 0, 0)."""
        return e, 0.0, 0.0

    def params(self) -> tuple[Any, ...]:  # noqa: D102
        return ()

    def to_config(self) -> dict[str, Any]:  # noqa: D102
        return {"type": self.kind}


class ComputedTorquePD(ComputedTorqueController):
    """Computed-torque PD control (inverse dynamics control).

    .. code-block:: text

        u   = qd'' - kd (v - qd') - kp (y - qd) [- d_hat]
        tau = M0(y) u + C0(y, v) v + G0(y)

    (Spong, Hutchinson & Vidyasagar 2006, sec. 9.3). The error dynamics are
    ``e'' + kd e' + kp e = delta``: no robustness beyond the PD's stiffness; the sliding-mode laws
    exist to reject ``delta``. ``v`` is the observer's ``v_hat``, or, with ``oracle=True``, the
    plant's true velocity given before each update through :meth:`feed_oracle` (which
    :func:`~supertwist.simulate` does): an **oracle** controller, not position-only.

    Args:
        robot: nominal model.
        dt: control period [s].
        observer: velocity source (None with ``oracle=True``).
        kp: stiffness [1/s^2], scalar or per joint.
        kd: damping [1/s], scalar or per joint.
        oracle: use the true velocity fed through :meth:`feed_oracle` instead of an observer.
        compensation: subtract the observer's disturbance estimate d_hat from u (default off:
            the classical law).
        saturate: clip tau at ``effort_limits``.
        effort_limits: ``|tau|`` bounds [N m]; default the URDF's.
    """

    name = "ctc-pd"

    def __init__(
        self,
        robot: Robot,
        dt: float,
        observer: Observer | None = None,
        kp: Any = 100.0,
        kd: Any = 20.0,
        oracle: bool = False,
        compensation: bool = False,
        saturate: bool = True,
        effort_limits: Any = None,
    ) -> None:
        if bool(oracle) == (observer is not None):
            raise ConfigError(
                "ComputedTorquePD needs exactly one velocity source: an observer, or oracle=True"
            )
        self.kp = gain_vector(kp, robot.dof, "kp", "1/s^2")
        self.kd = gain_vector(kd, robot.dof, "kd", "1/s")
        super().__init__(
            robot, dt, observer, TrackingError(), compensation=compensation,
            saturate=saturate, effort_limits=effort_limits, oracle=oracle,
        )  # fmt: skip
        self.name = "ctc-pd-oracle" if self.uses_oracle else "ctc-pd-hosm"

    @staticmethod
    def law(
        X: np.ndarray,
        j: int,
        e: float,
        ev: float,
        s: float,
        ds: float,
        drift: float,
        ad: float,
        h: float,
        hold: bool,
        P: np.ndarray,
    ) -> float:
        """``u = qd'' - kd ev - kp e``; P rows kp, kd."""
        return ad - P[1, j] * ev - P[0, j] * e

    def law_params(self) -> tuple[Any, ...]:  # noqa: D102
        return (self.kp, self.kd)
