"""What every real joint adds to the rigid-body plant: friction, position stops, an actuator.

Both plant engines (:class:`~supertwist.sim.plant.Plant` on Pinocchio and
:class:`~supertwist.sim.mujoco_plant.MujocoPlant`) take these from the ``[plant]`` table:

* :class:`JointModel`: viscous damping ``b`` [N m s/rad], Coulomb friction ``c`` [N m]
  (smoothed, ``c tanh(v / v_s)`` with ``v_s`` = :data:`COULOMB_SMOOTHING`) and the position stops
  at the URDF limits. A stop is a one-sided spring-damper that acts only beyond the limit:
  with ``r = q - q_lim`` the penetration, ``tau_stop = -(k r + d v)``, kept pushing back
  (never pulling), ``k = I omega^2``, ``d = 2 zeta I omega``, ``omega = 1 / T``, where
  ``I = 1 / (M^-1)_jj`` is the joint's effective inertia at the state where the step starts
  (the plant's mass matrix, armature included: what the joint alone moves against, as MuJoCo's
  constraints take it), ``T = max(STOP_TIME_CONSTANT, 2 h)`` at plant step ``h`` and ``zeta`` =
  :data:`STOP_DAMPING_RATIO`. This is the Pinocchio plant's stop; MuJoCo's limited joints use
  the same time constant and damping ratio in their ``solref``.
* :class:`Actuator`: the commanded torque delayed by whole control periods, then through a
  first-order lag of bandwidth ``f`` [Hz] (``a' = 2 pi f (u - a)``, integrated exactly with
  ``u`` held), then clipped at the effort limits. Each plant step holds the lag's mean over the
  step.
* :class:`LimitLog`: which joint reached a stop, when, and how far it went past it.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .._jit import kernel
from ..errors import ConfigError
from .rk4 import D1, TAU, TAUS

if TYPE_CHECKING:
    from ..robot import Robot

__all__ = [
    "COULOMB_SMOOTHING",
    "STOP_DAMPING_RATIO",
    "STOP_TIME_CONSTANT",
    "Actuator",
    "JointModel",
    "LimitLog",
    "per_joint",
    "stop_time_constant",
]

#: time constant of a joint stop [s] (raised to twice the plant step when that is larger)
STOP_TIME_CONSTANT = 2e-3
#: damping ratio of a joint stop (1: critically damped, no bounce)
STOP_DAMPING_RATIO = 1.0
#: velocity below which Coulomb friction is smoothed, ``c tanh(v / v_s)`` [rad/s]
COULOMB_SMOOTHING = 1e-2

JOINT_TORQUES_SIG = (
    "(float64[::1], float64[:], float64[:], float64[:], float64[::1], float64[::1], float64,"
    " float64[::1], float64[::1], float64[::1], float64[::1])"
)


def stop_time_constant(h: float) -> float:
    """The stops' time constant at plant step ``h`` [s]: the larger of the constant and 2 h."""
    return max(STOP_TIME_CONSTANT, 2.0 * float(h))


def per_joint(value: Any, n: int, what: str, *, positive: bool = False) -> np.ndarray:
    """A number or one value per joint, as an array (n,), finite and >= 0 (> 0: ``positive``).

    Raises:
        ConfigError: another length, a negative or non-finite value.
    """
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ConfigError(f"{what} must be a number or {n} values (one per joint), got {value!r}")
    bad = ~np.isfinite(arr) | ((arr <= 0) if positive else (arr < 0))
    if bad.any():
        raise ConfigError(f"{what} must be finite and {'>' if positive else '>='} 0, got {value!r}")
    return arr


@kernel
def joint_torques(
    out: np.ndarray,
    tau: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    b: np.ndarray,
    c: np.ndarray,
    vs: float,
    lo: np.ndarray,
    hi: np.ndarray,
    k: np.ndarray,
    d: np.ndarray,
) -> np.ndarray:
    """``out = tau - b v - c tanh(v / vs) + tau_stop(q, v)``, per joint; returns ``out``."""
    for j in range(out.shape[0]):
        vj = v[j]
        f = tau[j] - b[j] * vj
        if c[j] > 0.0:
            f -= c[j] * math.tanh(vj / vs)
        if q[j] < lo[j]:
            f += max(0.0, -k[j] * (q[j] - lo[j]) - d[j] * vj)
        elif q[j] > hi[j]:
            f += min(0.0, -k[j] * (q[j] - hi[j]) - d[j] * vj)
        out[j] = f
    return out


@kernel
def outside_limits(q: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> bool:
    """True when some joint is beyond its stop."""
    for j in range(q.shape[0]):
        if q[j] < lo[j] or q[j] > hi[j]:
            return True
    return False


class JointModel:
    """Damping, Coulomb friction and position stops of a plant's joints.

    Args:
        robot: the true plant (its position limits and mass matrix at the reference posture).
        damping: viscous coefficient b [N m s/rad], a number or one per joint, >= 0.
        friction: Coulomb torque c [N m], a number or one per joint, >= 0.
        stops: the finite position limits act as stops.

    Attributes:
        forces: True when damping or friction is not zero (they act at every step).
        stops: True when the stops are on and some joint has a finite limit.
        lo: lower stop of each joint [rad] (-inf: none).
        hi: upper stop of each joint [rad] (inf: none).
    """

    def __init__(
        self, robot: Robot, damping: Any = 0.0, friction: Any = 0.0, stops: bool = True
    ) -> None:
        n = robot.dof
        self.n = n
        self.names = list(robot.joint_names)
        self.b = per_joint(damping, n, "plant.damping")
        self.c = per_joint(friction, n, "plant.friction")
        lim = robot.position_limits
        self.lo = np.ascontiguousarray(lim[:, 0] if stops else np.full(n, -np.inf))
        self.hi = np.ascontiguousarray(lim[:, 1] if stops else np.full(n, np.inf))
        self.forces = bool(self.b.any() or self.c.any())
        self.stops = bool(np.isfinite(self.lo).any() or np.isfinite(self.hi).any())
        self.k = np.zeros(n)
        self.d = np.zeros(n)
        self._kernel: Any = None  # (compiled on first use: most runs never need it)
        self.buf = np.zeros(n)

    def stop_constants(self, h: float, inertia: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(k [N m/rad], d [N m s/rad])`` of the stops at plant step ``h`` [s].

        Args:
            h: plant step [s].
            inertia: each joint's effective inertia ``1 / (M^-1)_jj`` [kg m^2] (n,).
        """
        w = 1.0 / stop_time_constant(h)
        self.k[:] = inertia * w * w
        self.d[:] = 2.0 * STOP_DAMPING_RATIO * inertia * w
        return self.k, self.d

    def torque(self, tau: np.ndarray, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``tau`` plus the joints' own torques at (q, v) (a buffer of this object)."""
        if self._kernel is None:
            self._kernel = joint_torques.entry(JOINT_TORQUES_SIG)
        return self._kernel(  # type: ignore[no-any-return]
            self.buf, tau, q, v, self.b, self.c, COULOMB_SMOOTHING, self.lo, self.hi, self.k, self.d
        )

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state.pop("_kernel")
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._kernel = None


class Actuator:
    """A delay of whole control periods, a first-order torque lag, the effort limits.

    Call :meth:`apply` before each plant step: at the first step of a control period it takes
    the commanded torque from row ``TAU`` of the plant's work matrix; at every step it writes
    there the torque the actuator holds over that step (the lag's mean over it, clipped), and
    the first stage's input ``TAUS = TAU + D1``.

    Args:
        n: joints.
        substeps: plant steps per control period.
        bandwidth: the lag's bandwidth f [Hz] (None or inf: no lag).
        delay: control periods between a command and its effect (0: none).
        limits: effort limits [N m] (n,) (inf: none).

    The lag and the delay line start at the first command (no start-up transient).
    """

    def __init__(
        self,
        n: int,
        substeps: int = 1,
        bandwidth: float | None = None,
        delay: int = 0,
        limits: Sequence[float] | np.ndarray | None = None,
    ) -> None:
        if bandwidth is not None and not (bandwidth > 0):
            raise ConfigError(f"plant.actuator_bandwidth must be > 0 [Hz], got {bandwidth}")
        if isinstance(delay, bool) or int(delay) != delay or delay < 0:
            raise ConfigError(f"plant.actuator_delay must be an integer >= 0, got {delay!r}")
        self.n, self.substeps = n, int(substeps)
        self.bandwidth = None if bandwidth is None or math.isinf(bandwidth) else float(bandwidth)
        self.delay = int(delay)
        lim = np.full(n, np.inf) if limits is None else np.asarray(limits, dtype=float)
        self.limits = lim.copy()
        self.count = 0
        self.u = np.zeros(n)
        self.a = np.zeros(n)
        self.line: deque[np.ndarray] = deque()

    @property
    def shapes_torque(self) -> bool:
        """True when the actuator changes the command other than by clipping it."""
        return self.bandwidth is not None or self.delay > 0

    def reset(self) -> None:
        """Forget the commands (the next :meth:`apply` starts afresh)."""
        self.count = 0
        self.line.clear()

    def apply(self, W: np.ndarray, h: float) -> None:
        """Write the torque held over the next plant step of ``h`` [s] into ``W[TAU]``."""
        if self.count % self.substeps == 0:
            cmd = W[TAU].copy()
            if self.count == 0:
                self.line.extend(cmd.copy() for _ in range(self.delay))
                self.a[:] = cmd
            self.line.append(cmd)
            self.u[:] = self.line.popleft()
        self.count += 1
        if self.bandwidth is None:
            held = self.u
        else:
            x = 2.0 * math.pi * self.bandwidth * h
            e = math.exp(-x)
            held = self.u + (self.a - self.u) * ((1.0 - e) / x)
            self.a[:] = self.u + (self.a - self.u) * e
        np.clip(held, -self.limits, self.limits, out=W[TAU])
        W[TAUS] = W[TAU] + W[D1]


class LimitLog:
    """The stops a run reached: per joint, the first contact and the deepest penetration.

    Args:
        names: joint names.
        lo: lower stops [rad].
        hi: upper stops [rad].
    """

    def __init__(self, names: Sequence[str], lo: np.ndarray, hi: np.ndarray) -> None:
        self.names = list(names)
        self.lo, self.hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
        self.events: dict[tuple[int, str], dict[str, Any]] = {}

    def update(self, t: float, q: np.ndarray) -> bool:
        """Log the joints beyond a stop at time t [s]; True when there is one."""
        below, above = q < self.lo, q > self.hi
        if not (below.any() or above.any()):
            return False
        for j in np.flatnonzero(below | above):
            side = "lower" if below[j] else "upper"
            lim = float(self.lo[j] if below[j] else self.hi[j])
            depth = abs(float(q[j]) - lim)
            ev = self.events.get((int(j), side))
            if ev is None:
                self.events[(int(j), side)] = {
                    "joint": self.names[j],
                    "side": side,
                    "time": float(t),
                    "position": lim,
                    "max_overshoot": depth,
                }
            elif depth > ev["max_overshoot"]:
                ev["max_overshoot"] = depth
        return True

    def report(self) -> list[dict[str, Any]]:
        """The stops reached, in the order of first contact.

        Each: ``joint``, ``side`` (lower/upper), ``time`` of the first contact [s], ``position``
        (the limit) [rad] and ``max_overshoot`` (the deepest penetration) [rad].
        """
        return sorted((dict(e) for e in self.events.values()), key=lambda e: e["time"])
