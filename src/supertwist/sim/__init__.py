"""Simulation: trajectories, disturbances, sensor model, fixed-step closed loop, results."""

from .result import SIGNALS, SimResult

__all__ = ["SIGNALS", "SimResult"]
