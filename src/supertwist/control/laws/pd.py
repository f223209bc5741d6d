"""Computed-torque PD control (inverse dynamics control)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ...params import Param, num
from ..computed_torque import BASE_SPEC, ComputedTorqueController
from ..surfaces.tracking_error import TrackingError

if TYPE_CHECKING:
    from ...robot import Robot

__all__ = ["ComputedTorquePD", "TrackingError"]

SPEC = BASE_SPEC.extend(
    Param("kp", num(0, open_lo=True), "stiffness", "1/s^2", 100.0, per_joint=True, row=True),
    Param("kd", num(0, open_lo=True), "damping", "1/s", 20.0, per_joint=True, row=True),
    Param("compensation", BASE_SPEC["compensation"].type,
          "subtract the observer's disturbance estimate d_hat from u (off: the classical law)",
          "", False),
)  # fmt: skip
R = SPEC.rows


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
        compensation: subtract the observer's disturbance estimate d_hat from u (default off:
            the classical law).
        saturate: clip tau at ``effort_limits``.
        effort_limits: ``|tau|`` bounds [N m]; default the URDF's.
        oracle: use the true velocity fed through :meth:`feed_oracle` instead of an observer.
    """

    name = "ctc-pd"
    spec = SPEC
    kp: Any
    kd: Any

    def setup(self, robot: Robot) -> None:  # noqa: D102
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
    ) -> tuple[float, float]:
        """``u = qd'' - kd ev - kp e``."""
        return ad - P[R.kd, j] * ev - P[R.kp, j] * e, s
