"""Check a trajectory against a robot's position and velocity limits."""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

from ..errors import ConfigError
from .spline import Spline
from .trajectories import Quintic, Trajectory, positive_value

__all__ = ["check_limits"]


class HasLimits(Protocol):
    """What :func:`check_limits` needs from a robot."""

    @property
    def position_limits(self) -> np.ndarray: ...  # noqa: D102

    @property
    def velocity_limits(self) -> np.ndarray: ...  # noqa: D102


def check_limits(
    traj: Trajectory,
    robot: HasLimits,
    duration: float,
    samples: int = 2000,
    margin: float = 0.0,
) -> None:
    """Check that a trajectory respects a robot's position and velocity limits.

    The trajectory is sampled at ``samples`` evenly spaced times on ``[0, duration]`` (knot
    times of a :class:`Spline` and the ends of a :class:`Quintic` are added so their extremes
    are not missed between samples).

    Args:
        traj: the trajectory.
        robot: a :class:`~supertwist.Robot` or any object with ``position_limits`` (n, 2)
            [rad or m] (``inf`` for continuous joints) and ``velocity_limits`` (n,) [rad/s or m/s].
        duration: time span to check [s], > 0.
        samples: number of sample times, >= 2.
        margin: distance [rad or m] to keep from each position limit, >= 0.

    Raises:
        ConfigError: the earliest violation, naming the joint, the time, the value and the limit;
            or a trajectory whose joint count differs from the robot's.
    """
    duration = positive_value(duration, "duration", "check_limits")
    if isinstance(samples, bool) or not isinstance(samples, int | np.integer) or samples < 2:
        raise ConfigError(f"check_limits: samples must be an integer >= 2, got {samples!r}")
    margin = float(margin)
    if not math.isfinite(margin) or margin < 0:
        raise ConfigError(f"check_limits: margin must be finite and >= 0 [rad], got {margin!r}")
    plim = np.asarray(robot.position_limits, dtype=float)
    vlim = np.asarray(robot.velocity_limits, dtype=float)
    n = traj.dof
    if plim.shape != (n, 2) or vlim.shape != (n,):
        raise ConfigError(
            f"check_limits: the trajectory has {n} joints but the robot's limits have shapes "
            f"{plim.shape} and {vlim.shape}; build the trajectory for this robot"
        )
    names = list(getattr(robot, "joint_names", None) or [f"joint{i + 1}" for i in range(n)])
    ts = np.linspace(0.0, duration, int(samples))
    extra: list[np.ndarray] = []
    if isinstance(traj, Spline):
        extra.append(traj.times)
    elif isinstance(traj, Quintic):
        extra.append(np.array([traj.t0, traj.t0 + traj.duration / 2, traj.t0 + traj.duration]))
    if extra:
        more = np.concatenate(extra)
        ts = np.unique(np.concatenate([ts, more[(more >= 0) & (more <= duration)]]))
    q, v, _ = traj.sample(ts)
    lower = plim[:, 0] + margin
    upper = plim[:, 1] - margin
    bad_p = (q < lower) | (q > upper)
    bad_v = np.abs(v) > vlim
    candidates: list[tuple[int, int, str]] = []
    for kind, bad in (("position", bad_p), ("velocity", bad_v)):
        if bad.any():
            rows, cols = np.nonzero(bad)
            k = int(np.argmin(rows))  # np.nonzero is row-major: the first is the earliest
            candidates.append((int(rows[k]), int(cols[k]), kind))
    if not candidates:
        return None
    i, j, kind = min(candidates)
    t = ts[i]
    if kind == "position":
        val = q[i, j]
        lim = f"[{plim[j, 0]:.4g}, {plim[j, 1]:.4g}]"
        if margin > 0:
            lim += f" less a margin of {margin:g}"
        raise ConfigError(
            f"trajectory leaves the position limits of joint {names[j]!r} at t = {t:.4g} s: "
            f"position {val:.4g} outside {lim} [rad or m]; reduce the amplitude or move the "
            "offset/waypoints inside the limits"
        )
    raise ConfigError(
        f"trajectory exceeds the velocity limit of joint {names[j]!r} at t = {t:.4g} s: "
        f"|velocity| = {abs(v[i, j]):.4g} > {vlim[j]:.4g} [rad/s or m/s]; slow it down "
        "(lower frequency, longer duration or more widely spaced knots)"
    )
