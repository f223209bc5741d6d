"""Simulation: trajectories, disturbances, sensor model, fixed-step closed loop, results."""

from .disturbances import ConstantTorque, Disturbance, Friction, SinusoidTorque, SumDisturbance
from .result import SIGNALS, SimResult
from .sensor import Sensor
from .simulate import simulate
from .trajectories import Quintic, Sinusoid, Spline, Trajectory, check_limits

__all__ = [
    "SIGNALS",
    "ConstantTorque",
    "Disturbance",
    "Friction",
    "Quintic",
    "Sensor",
    "SimResult",
    "Sinusoid",
    "SinusoidTorque",
    "Spline",
    "SumDisturbance",
    "Trajectory",
    "check_limits",
    "simulate",
]
