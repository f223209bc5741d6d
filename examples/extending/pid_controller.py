"""A new controller in one file: computed-torque PID, a law with its own state.

.. code-block:: text

    u   = qd'' - kd ev - kp e - ki xi,      xi' = e   (held while the torque saturates)
    tau = M0(y) u + C0(y, v) v + G0(y)

It reuses everything else: the observer, the saturation, the compiled period. Registered as the
controller ``ctc-pid`` (``controller_type = "ctc-pid"`` or ``--controllers ctc-pid``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from supertwist import CONTROLLERS, ComputedTorqueController
from supertwist.control import build_observer
from supertwist.control.laws.pd import TrackingError, gain_vector

if TYPE_CHECKING:
    from supertwist import Observer, Robot


class ComputedTorquePID(ComputedTorqueController):
    """Computed-torque PID (see the module docstring).

    Args:
        robot: nominal model.
        dt: control period [s].
        observer: velocity source.
        kp: [1/s^2]; kd: [1/s]; ki: [1/s^3] (scalars or per joint).
    """

    name = "ctc-pid"
    requires_observer = True
    law_state = ("xi",)

    def __init__(
        self, robot: Robot, dt: float, observer: Observer, kp: Any = 400.0, kd: Any = 40.0,
        ki: Any = 1000.0, **kw: Any,
    ) -> None:  # fmt: skip
        n = robot.dof
        self.kp, self.kd = gain_vector(kp, n, "kp", "1/s^2"), gain_vector(kd, n, "kd", "1/s")
        self.ki = gain_vector(ki, n, "ki", "1/s^3", allow_zero=True)
        super().__init__(robot, dt, observer, TrackingError(), compensation=False, **kw)

    @staticmethod
    def law(
        X: np.ndarray, j: int, e: float, ev: float, s: float, ds: float, drift: float,
        ad: float, h: float, hold: bool, P: np.ndarray,
    ) -> float:  # fmt: skip
        """``u = qd'' - kd ev - kp e - ki xi``; P rows kp, kd, ki; X row xi."""
        if not hold:
            X[0, j] += h * e
        return ad - P[1, j] * ev - P[0, j] * e - P[2, j] * X[0, j]

    def law_params(self) -> tuple[Any, ...]:
        return (self.kp, self.kd, self.ki)


@CONTROLLERS.register("ctc-pid", "computed-torque PID on the scenario's observer (an example)")
def ctc_pid(robot: Robot, dt: float, config: dict[str, Any]) -> ComputedTorquePID:
    """The factory: the scenario's [observer], gains from [controller.ctc-pid]."""
    gains = dict(config.get("controller", {}).get("ctc-pid", {}))
    return ComputedTorquePID(
        robot, dt, build_observer(robot, dt, config.get("observer", {})), **gains
    )
