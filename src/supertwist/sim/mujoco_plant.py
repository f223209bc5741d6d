"""The true plant on MuJoCo: the same interface as :class:`~supertwist.sim.plant.Plant`.

:class:`MujocoPlant` holds the state in the same work matrix ``W`` (rows of
:mod:`supertwist.sim.rk4`), so :func:`~supertwist.simulate` drives either engine the same way.
Each plant step of ``h`` applies the torque through ``qfrc_applied`` (generalised forces, after
the :class:`~supertwist.sim.joint_model.Actuator`: delay, lag, effort limits) plus the
disturbance, and takes ``h / timestep`` MuJoCo steps. MuJoCo holds the applied force constant
over its step, so a disturbance that depends on time only enters as its mean over the step
(Simpson's rule on its samples at t, t + h/2, t + h), and any other at the start of the step.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from .._jit import kernel
from ..errors import ConfigError
from .joint_model import Actuator, LimitLog
from .mujoco_model import MujocoModel, import_mujoco
from .plant import Q_MAX, V_MAX, hold_torque
from .rk4 import D1, D4, NW, TAU, Q, V

if TYPE_CHECKING:
    from ..robot import Robot

__all__ = ["MujocoPlant"]

_INPUT_SIG = "(float64[::1], float64[:, ::1], float64[::1], boolean)"
_ACCEPT_SIG = (
    "(float64[:, ::1], float64[::1], float64[::1], float64, float64, float64[::1], float64[::1])"
)


@kernel
def applied_force(f: np.ndarray, W: np.ndarray, limits: np.ndarray, time_only: bool) -> None:
    """``f = clip(W[TAU], +-limits)``, plus the time-only disturbance's mean over the step."""
    for j in range(f.shape[0]):
        u = min(max(W[TAU, j], -limits[j]), limits[j])
        if time_only:
            u += (W[D1, j] + 4.0 * W[D1 + 1, j] + W[D4, j]) / 6.0
        f[j] = u
    return


@kernel
def accept_state(
    W: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    q_max: float,
    v_max: float,
    lo: np.ndarray,
    hi: np.ndarray,
) -> int:
    """Copy (q, v) into ``W`` unless not finite or beyond the runaway bounds (then 0).

    Returns 1 (copied, every joint within its stops) or 2 (copied, some joint beyond one).
    """
    n = q.shape[0]
    for j in range(n):
        if not (math.isfinite(q[j]) and math.isfinite(v[j])):
            return 0
        if abs(q[j]) >= q_max or abs(v[j]) >= v_max:
            return 0
    code = 1
    for j in range(n):
        W[Q, j] = q[j]
        W[V, j] = v[j]
        if q[j] < lo[j] or q[j] > hi[j]:
            code = 2
    return code


class MujocoPlant:
    """A MuJoCo model as the true plant, stepped with the held torque.

    Args:
        built: the compiled model (:func:`~supertwist.sim.mujoco_model.build_mujoco_model`).
        robot: the true plant's robot (joint names, effort limits for the actuator's default).
        disturbance: ``tau_d(t, q, v)`` [N m].
        actuator: delay, lag and torque limits (default: the robot's effort limits only).

    Attributes:
        engine: ``"mujoco"``.
        limits: the stops reached so far (MuJoCo's limited joints' ranges).
    """

    engine = "mujoco"

    def __init__(
        self,
        built: MujocoModel,
        robot: Robot,
        disturbance: Any,
        *,
        actuator: Actuator | None = None,
    ) -> None:
        mj = self._mj = import_mujoco()
        self.built, self.robot, self.disturbance = built, robot, disturbance
        m = self.model = built.model
        self.data = mj.MjData(m)
        n = robot.dof
        self.actuator = actuator or Actuator(n, limits=robot.effort_limits)
        self.time_only = bool(getattr(disturbance, "time_only", False))
        self.W = np.zeros((NW, n))
        jnt = [int(m.dof_jntid[d]) for d in built.dof]
        limited = np.array([bool(m.jnt_limited[j]) for j in jnt])
        rng = np.array([m.jnt_range[j] for j in jnt]).reshape(n, 2)
        self.lo = np.where(limited, rng[:, 0], -np.inf)
        self.hi = np.where(limited, rng[:, 1], np.inf)
        self.limits = LimitLog(robot.joint_names, self.lo, self.hi)
        self.stops = bool(limited.any())
        self._in_order = bool(
            m.nv == n
            and np.array_equal(built.dof, np.arange(n))
            and np.array_equal(built.qpos, np.arange(n))
        )
        warn = mj.mjtWarning
        #: MuJoCo's counters of the states it found unstable (and reset), live views
        self._bad = [
            self.data.warning[int(w)]
            for w in (warn.mjWARN_BADQPOS, warn.mjWARN_BADQVEL, warn.mjWARN_BADQACC)
        ]
        self._shapes = self.actuator.shapes_torque
        self._inner: tuple[float, int] = (np.nan, 1)
        self._f = np.zeros(n)
        self._input = applied_force.entry(_INPUT_SIG)
        self._accept = accept_state.entry(_ACCEPT_SIG)

    @property
    def q(self) -> np.ndarray:
        """Joint positions, a live view [rad]."""
        return self.W[Q]

    @property
    def v(self) -> np.ndarray:
        """Joint velocities, a live view [rad/s]."""
        return self.W[V]

    def set_state(self, q: np.ndarray, v: np.ndarray) -> None:
        """Set (q, v)."""
        self.W[Q] = q
        self.W[V] = v
        self._load_state()

    def _load_state(self) -> None:
        d, b = self.data, self.built
        d.qpos[b.qpos] = self.W[Q]
        d.qvel[b.dof] = self.W[V]
        self._mj.mj_forward(self.model, d)

    def hold(self, tau: np.ndarray, d: np.ndarray | None = None) -> None:
        """Hold ``tau`` over the next step; ``d`` (3, n): time-only disturbance at t, t+h/2, t+h."""
        hold_torque(self.W, tau, d)

    def stepper(self) -> Any:
        """:meth:`step` as one callable ``(t, h) -> bool``."""
        return self.step

    def meta(self) -> dict[str, Any]:
        """What a result records of the plant: ``plant_engine``, its model and the stops reached."""
        m = self.model
        return {
            "plant_engine": self.engine,
            "plant_model": self.built.source,
            "plant_timestep": float(m.opt.timestep),
            "plant_integrator": self._mj.mjtIntegrator(m.opt.integrator).name,
            "limit": self.limits.report(),
        }

    def steps_per(self, h: float) -> int:
        """MuJoCo steps per plant step of ``h`` [s] (``h`` must be a multiple of the timestep)."""
        if h != self._inner[0]:
            ts = float(self.model.opt.timestep)
            k = max(1, int(round(h / ts)))
            if abs(k * ts - h) > 1e-9 * h:
                raise ConfigError(
                    f"plant.timestep = {ts:g} s does not divide the plant step {h:g} s "
                    "(control_period / plant_substeps)"
                )
            self._inner = (h, k)
        return self._inner[1]

    def step(self, t: float, h: float) -> bool:
        """One plant step from t over h [s]; False if the state ran away (left at the last good)."""
        W, d, mj, m, f, act = self.W, self.data, self._mj, self.model, self._f, self.actuator
        if self._shapes:
            act.apply(W, h)
        self._input(f, W, act.limits, self.time_only)
        if not self.time_only:
            f += np.asarray(self.disturbance(t, W[Q].copy(), W[V].copy()), dtype=float)
        b0, b1, b2 = self._bad
        bad0 = b0.number + b1.number + b2.number
        if self._in_order:
            d.qfrc_applied[:] = f
        else:
            d.qfrc_applied[self.built.dof] = f
        for _ in range(self.steps_per(h)):
            mj.mj_step(m, d)
        if self._in_order:
            q, v = d.qpos, d.qvel
        else:
            q, v = d.qpos[self.built.qpos], d.qvel[self.built.dof]
        code = 0 if b0.number + b1.number + b2.number != bad0 else 1  # (MuJoCo reset the state)
        if code:
            code = self._accept(W, q, v, Q_MAX, V_MAX, self.lo, self.hi)
        if code == 0:
            self._load_state()
            return False
        if code == 2:
            self.limits.update(t + h, W[Q])
        return True
