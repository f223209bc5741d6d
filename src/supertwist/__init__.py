"""supertwist: position-only robust tracking control of serial arms.

A higher-order sliding-mode observer estimates joint velocities and the lumped disturbance from
encoder positions; a non-singular terminal super-twisting controller tracks a trajectory on
Pinocchio dynamics of any serial-arm URDF.
"""

from .analysis.metrics import Metrics, compute_metrics
from .control import (
    ComputedTorquePD,
    Controller,
    FastNonsingularTerminalSurface,
    LinearSurface,
    NonsingularTerminalSurface,
    NTSTController,
    SlidingModeController,
    SuperTwisting,
)
from .errors import (
    ConfigError,
    MissingMeshWarning,
    ModelCheckError,
    SimulationError,
    SupertwistError,
    UnknownRobotError,
    URDFError,
)
from .observers import HOSMObserver, LevantDifferentiator
from .paper_arm import PaperArm
from .robot import Robot, load_robot
from .robots import available_robots
from .scenarios import Scenario, load_scenario
from .sim import Quintic, Sensor, SimResult, Sinusoid, Spline, simulate

__version__ = "0.1.0"

__all__ = [
    "ComputedTorquePD",
    "ConfigError",
    "Controller",
    "FastNonsingularTerminalSurface",
    "HOSMObserver",
    "LevantDifferentiator",
    "LinearSurface",
    "Metrics",
    "MissingMeshWarning",
    "ModelCheckError",
    "NTSTController",
    "NonsingularTerminalSurface",
    "PaperArm",
    "Quintic",
    "Robot",
    "Scenario",
    "Sensor",
    "SimResult",
    "SimulationError",
    "Sinusoid",
    "SlidingModeController",
    "Spline",
    "SuperTwisting",
    "SupertwistError",
    "URDFError",
    "UnknownRobotError",
    "__version__",
    "available_robots",
    "compute_metrics",
    "load_robot",
    "load_scenario",
    "simulate",
]
