"""Simulation: trajectories, disturbances, sensor model, RK4 plant, closed loop, results."""

from . import online  # noqa: F401  (registers the 'online' trajectory; ruckig on first use)
from .disturbances import (
    DISTURBANCES,
    ConstantTorque,
    Disturbance,
    Friction,
    SinusoidTorque,
    SumDisturbance,
)
from .plant import Plant
from .result import SIGNALS, SimResult
from .rk4 import rk4_step
from .sensor import Sensor
from .simulate import simulate
from .spec import SimSpec
from .spline import Spline
from .trajectories import TRAJECTORIES, Quintic, Sinusoid, Trajectory
from .trajectory_limits import check_limits
from .urdf_friction import URDFFriction

__all__ = [
    "DISTURBANCES",
    "SIGNALS",
    "TRAJECTORIES",
    "ConstantTorque",
    "Disturbance",
    "Friction",
    "Plant",
    "Quintic",
    "Sensor",
    "SimResult",
    "SimSpec",
    "Sinusoid",
    "SinusoidTorque",
    "Spline",
    "SumDisturbance",
    "Trajectory",
    "URDFFriction",
    "check_limits",
    "rk4_step",
    "simulate",
]
