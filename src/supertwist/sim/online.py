"""Setpoints that arrive while the loop runs: jerk-limited motion to each new goal (Ruckig).

A robot stack sends goals (or ROS ``trajectory_msgs/JointTrajectory``-like messages) while the
arm moves; the controller needs ``(qd, qd', qd'')`` every period. :class:`OnlineSetpoints` is
that source: each new goal re-plans, from the current desired state (position, velocity and
acceleration: no jump), the time-optimal motion to the goal within the velocity, acceleration
and jerk limits (Ruckig: L. Berscheid and T. Kröger, "Jerk-limited Real-time Trajectory
Generation with Arbitrary Target States", RSS 2021), and :meth:`OnlineSetpoints.step` gives the
desired state one period at a time.

:class:`OnlineWaypoints` is the scenario form (``[trajectory] type = "online"``): goals with the
times they arrive. It computes the same motion (each goal re-planned from the state at its
arrival) and evaluates it at any time, so :func:`~supertwist.simulate` and the gain derivation
sample it like any trajectory; the live source fed the same goals at the same times gives the
same samples (tests/test_online.py).

For goals not known in advance, the limits are what bounds the reference:
:func:`setpoint_bounds` gives ``|qd'|, |qd''|, |qd'''|`` per joint, and
:func:`envelope_trajectory` a motion of this source between goals spread over the joints'
range, at those limits, that the gain derivation can sample in place of the unknown one.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from ..errors import ConfigError
from ..params import Param, Spec, list_of, num
from .trajectories import TRAJECTORIES, Trajectory

__all__ = [
    "MotionLimits",
    "OnlineSetpoints",
    "OnlineWaypoints",
    "SetpointBounds",
    "envelope_trajectory",
    "setpoint_bounds",
]


def _ruckig() -> Any:
    try:
        import ruckig
    except ImportError:  # pragma: no cover - the extra is in dev
        raise ConfigError(
            "online setpoints need ruckig: pip install 'supertwist[online]'"
        ) from None
    return ruckig


def _vec(x: Any, name: str, n: int | None, positive: bool = False) -> np.ndarray:
    try:
        arr = np.array(x, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"online trajectory: {name} must be numbers, got {x!r}") from None
    if arr.ndim > 1:
        raise ConfigError(f"online trajectory: {name} must be a scalar or one value per joint")
    if n is not None:
        if arr.ndim == 0:
            arr = np.full(n, float(arr))
        elif arr.size != n:
            raise ConfigError(f"online trajectory: {name} has {arr.size} values, not {n}")
    if not np.all(np.isfinite(arr)) or (positive and np.any(arr <= 0)):
        need = "finite and > 0" if positive else "finite"
        raise ConfigError(f"online trajectory: {name} must be {need}, got {arr.tolist()}")
    return arr


@dataclass(frozen=True)
class MotionLimits:
    """Per-joint limits of the generated motion.

    Attributes:
        velocity: ``|qd'|`` bound [rad/s], (n,).
        acceleration: ``|qd''|`` bound [rad/s^2], (n,).
        jerk: ``|qd'''|`` bound [rad/s^3], (n,).
    """

    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray

    @staticmethod
    def of(velocity: Any, acceleration: Any, jerk: Any, n: int) -> MotionLimits:
        """Validated limits for n joints (scalars broadcast)."""
        return MotionLimits(
            _vec(velocity, "max_velocity", n, True),
            _vec(acceleration, "max_acceleration", n, True),
            _vec(jerk, "max_jerk", n, True),
        )


class SetpointBounds(NamedTuple):
    """What a source with given limits can command, per joint (a bound, not a sample).

    Attributes:
        velocity: ``max |qd'|`` [rad/s].
        acceleration: ``max |qd''|`` [rad/s^2].
        jerk: ``max |qd'''|`` [rad/s^3].
    """

    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray


def setpoint_bounds(limits: MotionLimits) -> SetpointBounds:
    """The bounds of the reference's derivatives that the limits guarantee.

    Every motion :class:`OnlineSetpoints` generates stays within them, whatever goals arrive
    and whenever (Ruckig keeps ``|qd'|, |qd''|, |qd'''|`` within the limits from any state
    inside them, and each re-plan starts from the current desired state). They bound the
    lumped disturbance's derivative through ``d' = dd/dq qd' + dd/dq' qd'' + dd/dq'' qd'''``
    along the reference, which is what the "auto" gains need.
    """
    return SetpointBounds(limits.velocity.copy(), limits.acceleration.copy(), limits.jerk.copy())


class _Planner:
    """One Ruckig instance and its input, for n joints (rest-to-rest or to a moving target)."""

    def __init__(self, n: int, limits: MotionLimits, dt: float | None, bounds: Any) -> None:
        rk = _ruckig()
        self.rk = rk
        self.otg = rk.Ruckig(n) if dt is None else rk.Ruckig(n, dt)
        self.inp = rk.InputParameter(n)
        self.inp.max_velocity = limits.velocity.tolist()
        self.inp.max_acceleration = limits.acceleration.tolist()
        self.inp.max_jerk = limits.jerk.tolist()
        if bounds is not None:
            self.inp.min_position = bounds[0].tolist()
            self.inp.max_position = bounds[1].tolist()

    def set_state(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> None:
        self.inp.current_position = q.tolist()
        self.inp.current_velocity = v.tolist()
        self.inp.current_acceleration = a.tolist()

    def set_target(self, q: np.ndarray, v: np.ndarray | None = None) -> None:
        self.inp.target_position = q.tolist()
        self.inp.target_velocity = [0.0] * q.size if v is None else v.tolist()
        self.inp.target_acceleration = [0.0] * q.size

    def check(self, res: Any) -> None:
        if res not in (self.rk.Result.Working, self.rk.Result.Finished):
            raise ConfigError(
                f"the online trajectory cannot reach the goal {self.inp.target_position} "
                f"({res}): a goal outside the position bounds, or a target velocity above the "
                "limits"
            )


class OnlineSetpoints:
    """The live source: goals in at any time, ``(qd, qd', qd'')`` out once per period.

    Args:
        q0: the start posture, at rest [rad], (n,).
        dt: the control period [s].
        limits: the motion's limits.
        position_bounds: optional ``(lower, upper)`` joint bounds [rad] the motion must keep.

    Attributes:
        t: the time of the next :meth:`step` [s] (0 at the start).
    """

    def __init__(
        self,
        q0: Any,
        dt: float,
        limits: MotionLimits,
        position_bounds: tuple[Any, Any] | None = None,
    ) -> None:
        if not (np.isfinite(dt) and dt > 0):
            raise ConfigError(f"online setpoints: dt must be finite and > 0 [s], got {dt}")
        self.q = _vec(q0, "q0", None).reshape(-1)
        self.n = self.q.size
        self.dt = float(dt)
        self.limits = limits
        bounds = _bounds(position_bounds, self.n)
        self._plan = _Planner(self.n, limits, self.dt, bounds)
        self._out = self._plan.rk.OutputParameter(self.n)
        self.v = np.zeros(self.n)
        self.a = np.zeros(self.n)
        self._plan.set_state(self.q, self.v, self.a)
        self._plan.set_target(self.q)
        self._bounds = bounds
        self._queue: deque[tuple[np.ndarray, np.ndarray | None]] = deque()
        self._moving = False
        self.t = 0.0
        self._k = 0

    def push(self, positions: Any, velocities: Any = None) -> None:
        """A new goal, now: re-plan from the current desired state (replaces any queue)."""
        self._queue.clear()
        vel = None if velocities is None else _vec(velocities, "goal velocities", self.n)
        self._go(self._goal(positions), vel)

    def push_message(self, msg: Any) -> None:
        """A JointTrajectory-like message: its points become the goals, in order (a new queue).

        ``msg`` has ``points`` (each with ``positions`` and optionally ``velocities``), as an
        object with attributes or a mapping (``{"points": [{"positions": [...]}, ...]}``). The
        first point is the goal now; each next one when the previous is reached.
        """
        points = _get(msg, "points")
        if not points:
            raise ConfigError("a trajectory message needs at least one point")
        goals = []
        for p in points:
            vel = _get(p, "velocities", None)
            v = None if vel is None or len(vel) == 0 else _vec(vel, "velocities", self.n)
            goals.append((self._goal(_get(p, "positions")), v))
        self._queue = deque(goals[1:])
        self._go(*goals[0])

    def step(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The desired state at :attr:`t` (copies), then advance one period."""
        out = (self.q.copy(), self.v.copy(), self.a.copy())
        plan, o = self._plan, self._out
        res = plan.otg.update(plan.inp, o)
        plan.check(res)
        o.pass_to_input(plan.inp)
        self.q[:], self.v[:], self.a[:] = o.new_position, o.new_velocity, o.new_acceleration
        if res == plan.rk.Result.Finished and self._queue:
            self._go(*self._queue.popleft())
        self._k += 1
        self.t = self._k * self.dt
        return out

    def _go(self, q: np.ndarray, v: np.ndarray | None) -> None:
        self._plan.set_target(q, v)

    def _goal(self, x: Any) -> np.ndarray:
        g = _vec(x, "goal", self.n)
        if self._bounds is not None:
            _inside(g, *self._bounds)
        return g


def _get(obj: Any, key: str, default: Any = ...) -> Any:
    if isinstance(obj, Mapping):
        if default is ... and key not in obj:
            raise ConfigError(f"a trajectory message needs {key!r}")
        return obj.get(key, default)
    if default is ... and not hasattr(obj, key):
        raise ConfigError(f"a trajectory message needs {key!r}")
    return getattr(obj, key, default)


def _bounds(position_bounds: Any, n: int) -> tuple[np.ndarray, np.ndarray] | None:
    if position_bounds is None:
        return None
    lo, hi = (_vec(x, "position bounds", n) for x in position_bounds)
    if np.any(lo >= hi):
        raise ConfigError("online trajectory: each lower position bound must be below the upper")
    return lo, hi


def _inside(q: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> None:
    bad = np.flatnonzero((q < lo) | (q > hi))
    if bad.size:
        j = int(bad[0])
        raise ConfigError(
            f"the online trajectory cannot reach the goal: joint {j} would be at {q[j]:.6g} rad, "
            f"outside its position bounds [{lo[j]:.6g}, {hi[j]:.6g}]; move the goal inside them"
        )


@TRAJECTORIES.register("online", "jerk-limited motion to goals that arrive at given times")
class OnlineWaypoints(Trajectory):
    """Goals that arrive at given times, each reached by jerk-limited motion (module docstring).

    Before the first arrival the start posture is held; at each arrival the motion re-plans from
    the current desired state to the new goal (at rest there), time-optimal within the limits.

    Args:
        q_start: the start posture, at rest [rad], (n,).
        goals: the goals [rad], (k, n).
        arrivals: when each goal arrives [s], (k,), strictly increasing, >= 0.
        max_velocity: [rad/s], scalar or (n,).
        max_acceleration: [rad/s^2], scalar or (n,).
        max_jerk: [rad/s^3], scalar or (n,).
        min_position: optional lower joint bounds the motion keeps [rad].
        max_position: optional upper joint bounds [rad].
        dof: the joint count (checked against ``q_start``).
    """

    spec = Spec(
        Param("q_start", num(), "the start posture, at rest", "rad", per_joint=True),
        Param("goals", list_of(list_of(num())), "the goals, one row of n values per arrival",
              "rad"),
        Param("arrivals", list_of(num(0)), "when each goal arrives, strictly increasing", "s"),
        Param("max_velocity", num(0, open_lo=True), "velocity limit", "rad/s", per_joint=True),
        Param("max_acceleration", num(0, open_lo=True), "acceleration limit", "rad/s^2",
              per_joint=True),
        Param("max_jerk", num(0, open_lo=True), "jerk limit", "rad/s^3", per_joint=True),
        Param("min_position", num(), "lower joint bounds the motion keeps (not set: none)",
              "rad", None, per_joint=True),
        Param("max_position", num(), "upper joint bounds (with min_position)", "rad", None,
              per_joint=True),
    )  # fmt: skip

    def __init__(
        self,
        q_start: Any,
        goals: Any,
        arrivals: Any,
        max_velocity: Any,
        max_acceleration: Any,
        max_jerk: Any,
        min_position: Any = None,
        max_position: Any = None,
        *,
        dof: int | None = None,
    ) -> None:
        self.q_start = _vec(q_start, "q_start", dof)
        n = self._n = self.q_start.size
        try:
            self.goals = np.array(goals, dtype=float).reshape(-1, n)
            self.arrivals = np.array(arrivals, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ConfigError(
                f"online trajectory: goals must have shape (k, {n}) and arrivals (k,)"
            ) from None
        k = self.arrivals.size
        if k == 0 or self.goals.shape[0] != k or not np.all(np.isfinite(self.goals)):
            raise ConfigError(
                f"online trajectory: {self.goals.shape[0]} goals for {k} arrival times; give "
                "one finite goal (n values) per arrival"
            )
        if not np.all(np.isfinite(self.arrivals)) or self.arrivals[0] < 0:
            raise ConfigError("online trajectory: arrivals must be finite times >= 0 [s]")
        if np.any(np.diff(self.arrivals) <= 0):
            raise ConfigError("online trajectory: arrivals must be strictly increasing [s]")
        self.limits = MotionLimits.of(max_velocity, max_acceleration, max_jerk, n)
        both = (min_position is None) == (max_position is None)
        if not both:
            raise ConfigError("online trajectory: give both min_position and max_position")
        self.position_bounds = (
            None if min_position is None else _bounds((min_position, max_position), n)
        )
        if self.position_bounds is not None:
            lo, hi = self.position_bounds
            for g in (self.q_start, *self.goals):
                _inside(g, lo, hi)
        self._segments = self._plan_segments()

    def _plan_segments(self) -> list[Any]:
        """The motion after each arrival, from the state the previous motion reached then."""
        n = self._n
        plan = _Planner(n, self.limits, None, self.position_bounds)
        rk = plan.rk
        q, v, a = self.q_start, np.zeros(n), np.zeros(n)
        segs: list[Any] = []
        for i, t0 in enumerate(self.arrivals):
            if segs:
                q, v, a = (np.array(x) for x in segs[-1].at_time(t0 - self.arrivals[i - 1]))
            plan.set_state(q, v, a)
            plan.set_target(self.goals[i])
            traj = rk.Trajectory(n)
            plan.check(plan.otg.calculate(plan.inp, traj))
            if self.position_bounds is not None:
                ext = traj.position_extrema
                span = self.arrivals[i + 1] - t0 if i + 1 < len(self.arrivals) else np.inf
                if traj.duration <= span:  # (the whole motion is used: its extrema count)
                    lo_, hi_ = [e.min for e in ext], [e.max for e in ext]
                    _inside(np.array(lo_), *self.position_bounds)
                    _inside(np.array(hi_), *self.position_bounds)
            segs.append(traj)
        return segs

    @property
    def dof(self) -> int:
        """Number of joints n."""
        return self._n

    @property
    def bounds(self) -> SetpointBounds:
        """:func:`setpoint_bounds` of this trajectory's limits."""
        return setpoint_bounds(self.limits)

    def sample(self, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Evaluate at many times; see :meth:`Trajectory.sample`."""
        t = np.asarray(ts, dtype=float).reshape(-1)
        out = np.zeros((3, t.size, self._n))
        which = np.searchsorted(self.arrivals, t, side="right") - 1
        out[0, which < 0] = self.q_start
        segs, arr = self._segments, self.arrivals
        for i in np.flatnonzero(which >= 0):
            w = which[i]
            q, v, a = segs[w].at_time(float(t[i] - arr[w]))
            out[0, i], out[1, i], out[2, i] = q, v, a
        return out[0], out[1], out[2]

    def to_config(self) -> dict[str, Any]:
        """The ``{"type": "online", ...}`` table of this trajectory."""
        cfg: dict[str, Any] = {
            "type": "online",
            "q_start": self.q_start.tolist(),
            "goals": self.goals.tolist(),
            "arrivals": self.arrivals.tolist(),
            "max_velocity": self.limits.velocity.tolist(),
            "max_acceleration": self.limits.acceleration.tolist(),
            "max_jerk": self.limits.jerk.tolist(),
        }
        if self.position_bounds is not None:
            cfg["min_position"] = self.position_bounds[0].tolist()
            cfg["max_position"] = self.position_bounds[1].tolist()
        return cfg


def envelope_trajectory(
    limits: MotionLimits,
    lower: Sequence[float] | np.ndarray,
    upper: Sequence[float] | np.ndarray,
    goals: int = 40,
    every: float = 0.5,
    seed: int = 0,
) -> OnlineWaypoints:
    """A motion of the online source at its limits, between goals spread over a range.

    For gains that must hold for goals not known in advance: the gain derivation samples this
    in place of the unknown reference. Each goal is drawn uniformly in ``[lower, upper]``
    (e.g. the joints' working range) and arrives ``every`` seconds, mostly before the previous
    is reached, so the motion re-plans while moving and reaches the velocity, acceleration and
    jerk limits (where the range allows) in every combination of signs that a source with these
    limits produces.

    Args:
        limits: the source's limits.
        lower: the range's lower bound per joint [rad].
        upper: the range's upper bound per joint [rad].
        goals: the number of goals.
        every: the time between goals [s].
        seed: the draw.
    """
    lo, hi = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    if lo.shape != hi.shape or np.any(lo > hi):
        raise ConfigError("envelope_trajectory: lower and upper must be (n,) with lower <= upper")
    rng = np.random.default_rng(seed)
    g = lo + (hi - lo) * rng.random((goals, lo.size))
    start = 0.5 * (lo + hi)
    arrivals = every * np.arange(goals)
    return OnlineWaypoints(start, g, arrivals, limits.velocity, limits.acceleration, limits.jerk)
