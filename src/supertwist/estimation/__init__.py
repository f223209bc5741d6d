"""Velocity and acceleration from encoder positions, standalone (no controller needed).

``est = encoder_estimator(dt, n=7)`` (Levant's differentiator) or
``encoder_estimator(dt, robot=robot)`` (the HOSM observer with the model); then
``est.reset(t0, y0)`` and ``v, a = est.update(t, y)`` once per sample (with ``tau=`` the applied
torque when a model is used). The estimators people use today (backward difference with a
low-pass filter, a constant-acceleration Kalman filter, a causal Savitzky-Golay filter) have the
same interface; docs/estimation.md compares them on recorded arm trajectories.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ..errors import ConfigError
from .base import Estimate, VelocityEstimator
from .baselines import BackwardDifference, ConstantAccelerationKalman, SavitzkyGolay
from .sliding import DEFAULT_L, HOSMEstimator, LevantEstimator, SlidingModeEstimator

if TYPE_CHECKING:
    from ..robot import Robot

__all__ = [
    "DEFAULT_L",
    "ESTIMATORS",
    "BackwardDifference",
    "ConstantAccelerationKalman",
    "Estimate",
    "HOSMEstimator",
    "LevantEstimator",
    "SavitzkyGolay",
    "SlidingModeEstimator",
    "VelocityEstimator",
    "encoder_estimator",
]

#: the estimators by name
ESTIMATORS: dict[str, type[VelocityEstimator]] = {
    cls.kind: cls
    for cls in (
        LevantEstimator,
        HOSMEstimator,
        BackwardDifference,
        ConstantAccelerationKalman,
        SavitzkyGolay,
    )
}


def encoder_estimator(
    dt: float,
    n: int | None = None,
    robot: Robot | None = None,
    kind: str | None = None,
    **options: Any,
) -> VelocityEstimator:
    """An estimator by name; by default the HOSM observer with a model, Levant's without.

    Args:
        dt: sampling period [s].
        n: number of joints (default ``robot.dof``).
        robot: the nominal model (the ``"hosm"`` estimator needs it).
        kind: a name of :data:`ESTIMATORS`; default ``"hosm"`` when a robot is given, else
            ``"levant"``.
        options: the estimator's keyword arguments (e.g. ``L``, ``cutoff``, ``window``).

    Raises:
        ConfigError: an unknown name, a missing model or joint count, a joint count that
            disagrees with the model.
    """
    kind = kind or ("hosm" if robot is not None else "levant")
    if kind not in ESTIMATORS:
        raise ConfigError(f"unknown estimator {kind!r}; known: {', '.join(sorted(ESTIMATORS))}")
    if kind == "hosm":
        if robot is None:
            raise ConfigError("the 'hosm' estimator needs the model: pass robot=load_robot(...)")
        if n is not None and n != robot.dof:
            raise ConfigError(f"n = {n} but the robot has {robot.dof} joints")
        return HOSMEstimator(robot, dt, **options)
    if n is None:
        if robot is None:
            raise ConfigError(f"the {kind!r} estimator needs the joint count n (or a robot)")
        n = robot.dof
    return ESTIMATORS[kind](dt, n, **options)  # type: ignore[call-arg]
