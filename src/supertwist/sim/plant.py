"""The true plant: Pinocchio's forward dynamics plus the disturbance, integrated by RK4.

The joints' own torques (damping, Coulomb friction, the position stops) and the actuator model
come from :mod:`supertwist.sim.joint_model`; Pinocchio's ``model.armature`` (rotor inertia,
added to the mass matrix's diagonal by CRBA and ABA) is the plant robot's own.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..dynamics import Dynamics
from .joint_model import Actuator, JointModel, LimitLog, outside_limits
from .rk4 import (
    D1,
    D4,
    FINAL_SIG,
    FINAL_STOPS_SIG,
    NW,
    Q2,
    Q3,
    Q4,
    STAGE_SIG,
    TAU,
    TAUS,
    V2,
    V3,
    V4,
    Q,
    V,
    rk4_final,
    rk4_final_stops,
    rk4_stage,
    rk4_stages,
)

if TYPE_CHECKING:
    from ..robot import Robot

__all__ = ["Q_MAX", "V_MAX", "Plant", "hold_torque"]

#: the state counts as runaway beyond these magnitudes [rad], [rad/s]
Q_MAX = 1e4
V_MAX = 1e5


def hold_torque(W: np.ndarray, tau: np.ndarray, d: np.ndarray | None = None) -> None:
    """Write the torque (and the time-only disturbance's samples ``d`` (3, n)) into ``W``.

    Without ``d`` the disturbance rows and the first stage's input are left as they are: for a
    time-only disturbance, pass its samples at every step.
    """
    W[TAU] = tau
    if d is not None:
        W[D1 : D4 + 1] = d
        W[TAUS] = W[TAU] + W[D1]


class Plant:
    """``M(q) q'' + C(q, q') q' + G(q) = tau + tau_d(t, q, q') + tau_j(q, q')``, by RK4 steps.

    ``M`` includes the plant model's ``armature``; ``tau_j`` is the joints' damping, friction
    and position stops (:class:`~supertwist.sim.joint_model.JointModel`). The state and the
    stage points are rows of :attr:`W` (layout in :mod:`supertwist.sim.rk4`).
    Before :meth:`step`, row ``TAU`` holds the torque (held over the step); for a disturbance
    that depends on time only (``disturbance.time_only``), rows ``D1, D2, D4`` hold its values
    at t, t + h/2 and t + h and row ``TAUS`` the first stage's input ``TAU + D1``; any other
    disturbance is evaluated at each stage. With an :class:`~supertwist.sim.joint_model.Actuator`,
    ``TAU`` holds the command, and each step applies what the actuator makes of it.

    Args:
        robot: the true plant's model.
        disturbance: ``tau_d(t, q, v)`` [N m].
        joints: the joints' damping, friction and stops (default: the stops at the robot's
            finite position limits, no damping or friction).
        actuator: delay, lag and torque limits between the command and the joint (default:
            none, the command acts as it is).

    Attributes:
        engine: ``"pinocchio"``.
        limits: the stops reached so far (:class:`~supertwist.sim.joint_model.LimitLog`).
    """

    engine = "pinocchio"

    def __init__(
        self,
        robot: Robot,
        disturbance: Any,
        *,
        joints: JointModel | None = None,
        actuator: Actuator | None = None,
    ) -> None:
        self.robot = robot
        self.dynamics = Dynamics(robot)
        self.disturbance = disturbance
        self.joints = JointModel(robot) if joints is None else joints
        self.actuator = actuator
        self.limits = LimitLog(robot.joint_names, self.joints.lo, self.joints.hi)
        self.time_only = bool(getattr(disturbance, "time_only", False))
        self.W = np.zeros((NW, robot.dof))
        W = self.W
        self._rows = (W[Q], W[V], W[Q2], W[V2], W[Q3], W[V3], W[Q4], W[V4], W[TAUS])
        self._stage = rk4_stage.entry(STAGE_SIG)
        self._final: Any = None  # (the kernels a path needs are compiled when it is taken)
        self._outside: Any = None
        #: some joint is beyond its stop (the stop's torque must be integrated)
        self.in_contact = False
        dyn = self.dynamics
        fast_ok = self.time_only and dyn.angles_are_configuration and not self.joints.forces
        #: one step with everything bound (None: the general path)
        self._fast = self._time_only_step() if fast_ok else None

    def _time_only_step(self) -> Any:
        """:meth:`step` of a time-only disturbance on angle joints, its arguments bound once."""
        W, dyn, stage, aba = self.W, self.dynamics, self._stage, pin.aba
        m, d = dyn.model, dyn.data
        q, v, q2, v2, q3, v3, q4, v4, taus = self._rows
        if not self.joints.stops:
            final = rk4_final.entry(FINAL_SIG)

            def step(t: float, h: float) -> bool:
                hh = 0.5 * h
                stage(W, aba(m, d, q, v, taus), 1, hh)
                stage(W, aba(m, d, q2, v2, taus), 2, hh)
                stage(W, aba(m, d, q3, v3, taus), 3, h)
                return final(W, aba(m, d, q4, v4, taus), h / 6.0, Q_MAX, V_MAX)  # type: ignore[no-any-return]

            return step
        final_stops = rk4_final_stops.entry(FINAL_STOPS_SIG)
        lo, hi, general = self.joints.lo, self.joints.hi, None

        def step_stops(t: float, h: float) -> bool:
            if self.in_contact:
                return general(t, h)  # type: ignore[misc, no-any-return]
            hh = 0.5 * h
            stage(W, aba(m, d, q, v, taus), 1, hh)
            stage(W, aba(m, d, q2, v2, taus), 2, hh)
            stage(W, aba(m, d, q3, v3, taus), 3, h)
            code = final_stops(W, aba(m, d, q4, v4, taus), h / 6.0, Q_MAX, V_MAX, lo, hi)
            if code == 2:
                self.in_contact = self.limits.update(t + h, q)
            return code != 0  # type: ignore[no-any-return]

        general = self._step_general
        return step_stops

    def stepper(self) -> Any:
        """:meth:`step` as one callable ``(t, h) -> bool`` (bound once: for a loop)."""
        if self.actuator is None:
            return self._fast if self._fast is not None else self._step_general
        return self.step

    def meta(self) -> dict[str, Any]:
        """What a result records of the plant: ``plant_engine`` and the stops reached."""
        return {"plant_engine": self.engine, "limit": self.limits.report()}

    @property
    def q(self) -> np.ndarray:
        """Joint positions, a live view [rad]."""
        return self._rows[0]

    @property
    def v(self) -> np.ndarray:
        """Joint velocities, a live view [rad/s]."""
        return self._rows[1]

    def set_state(self, q: np.ndarray, v: np.ndarray) -> None:
        """Set (q, v)."""
        self.W[Q] = q
        self.W[V] = v

    def hold(self, tau: np.ndarray, d: np.ndarray | None = None) -> None:
        """Hold ``tau`` over the next step; ``d`` (3, n): time-only disturbance at t, t+h/2, t+h."""
        hold_torque(self.W, tau, d)

    def step(self, t: float, h: float) -> bool:
        """One RK4 step from t over h [s] with the held torque; False if the state ran away.

        On False the state is the last good one.
        """
        if self.actuator is not None:
            self.actuator.apply(self.W, h)
        fast = self._fast
        if fast is None:
            return self._step_general(t, h)
        return bool(fast(t, h))

    def _step_general(self, t: float, h: float) -> bool:
        """:meth:`step` for any disturbance, continuous joints, joint torques (the same kernels)."""
        W, dyn, joints = self.W, self.dynamics, self.joints
        dist = None if self.time_only else self.disturbance
        own = joints.forces or (joints.stops and self.in_contact)
        if joints.stops and self.in_contact:
            joints.stop_constants(h, self.effective_inertia())

        def acc(ti: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
            if dist is not None:
                W[TAUS] = W[TAU] + dist(ti, q.copy(), v.copy())
            return dyn.aba(q, v, joints.torque(W[TAUS], q, v) if own else W[TAUS])

        if self._final is None:
            self._final = rk4_final.entry(FINAL_SIG)
            self._outside = outside_limits.entry("(float64[:], float64[::1], float64[::1])")
        ok = rk4_stages(W, acc, t, h, self._stage, self._final, Q_MAX, V_MAX)
        if ok and joints.stops:
            q = W[Q]
            self.in_contact = bool(self._outside(q, joints.lo, joints.hi)) and self.limits.update(
                t + h, q
            )
        return ok

    def effective_inertia(self) -> np.ndarray:
        """Each joint's effective inertia ``1 / (M^-1)_jj`` at the current state [kg m^2]."""
        dyn = self.dynamics
        Minv = pin.computeMinverse(dyn.model, dyn.data, dyn.configuration(self.W[Q]))
        return 1.0 / np.diag(Minv)  # type: ignore[no-any-return]

    def __getstate__(self) -> dict[str, Any]:
        return {
            "robot": self.robot,
            "disturbance": self.disturbance,
            "joints": self.joints,
            "actuator": self.actuator,
            "W": self.W,
        }

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(  # type: ignore[misc]
            state["robot"], state["disturbance"], joints=state["joints"], actuator=state["actuator"]
        )
        self.W[:] = state["W"]
