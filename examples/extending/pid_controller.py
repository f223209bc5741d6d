"""A new controller in one file: computed-torque PID, a law with its own state.

.. code-block:: text

    u   = qd'' - kd ev - kp e - ki xi,      xi' = e   (held while the torque saturates)
    tau = M0(y) u + C0(y, v) v + G0(y)

It reuses everything else: the observer, the saturation, the compiled period. Registered as the
controller ``ctc-pid`` (``controller_type = "ctc-pid"`` or ``--controllers ctc-pid``); its gains
are declared in ``SPEC`` (the base parameters ``compensation``, ``saturate``, ``effort_limits``
come with ``BASE_SPEC``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from supertwist import ComputedTorqueController
from supertwist.control import build_observer, register_controller
from supertwist.control.computed_torque import BASE_SPEC
from supertwist.params import Param, num

if TYPE_CHECKING:
    from supertwist import Robot

SPEC = BASE_SPEC.with_defaults(compensation=False).extend(
    Param("kp", num(0, open_lo=True), "stiffness", "1/s^2", 400.0, per_joint=True, row=True),
    Param("kd", num(0, open_lo=True), "damping", "1/s", 40.0, per_joint=True, row=True),
    Param("ki", num(0), "integral gain", "1/s^3", 1000.0, per_joint=True, row=True),
)
R = SPEC.rows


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
    spec = SPEC

    @staticmethod
    def law(
        X: np.ndarray, j: int, e: float, ev: float, s: float, ds: float, drift: float,
        ad: float, h: float, hold: bool, P: np.ndarray,
    ) -> tuple[float, float]:  # fmt: skip
        """``u = qd'' - kd ev - kp e - ki xi``; X row xi."""
        if not hold:
            X[0, j] += h * e
        return ad - P[R.kd, j] * ev - P[R.kp, j] * e - P[R.ki, j] * X[0, j], s


@register_controller(
    "ctc-pid", "computed-torque PID on the scenario's observer (an example)", spec=SPEC
)
def ctc_pid(robot: Robot, dt: float, config: dict[str, Any]) -> ComputedTorquePID:
    """The factory: the scenario's [observer], gains from [controller.ctc-pid]."""
    gains = dict(config.get("controller", {}).get("ctc-pid", {}))
    return ComputedTorquePID(
        robot, dt, build_observer(robot, dt, config.get("observer", {})), **gains
    )
