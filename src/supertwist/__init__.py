"""supertwist: position-only robust tracking control of serial arms.

A higher-order sliding-mode observer estimates joint velocities and the lumped disturbance from
encoder positions; a non-singular terminal super-twisting controller tracks a trajectory on
Pinocchio dynamics of any serial-arm URDF.
"""

from ._jit import compiled_enabled, use_compiled
from .analysis.metrics import Metrics, compute_metrics
from .control import (
    CONTROLLERS,
    SURFACES,
    AdaptiveNTSTController,
    ComputedTorqueController,
    ComputedTorquePD,
    Controller,
    ControllerProtocol,
    FastNonsingularTerminalSurface,
    LinearSurface,
    NonsingularTerminalSurface,
    NTSTController,
    SlidingModeController,
    SuperTwisting,
    Surface,
)
from .control.design import design_controller
from .control.gains.derivation import DerivedGains, Uncertainty, derive_gains
from .errors import (
    ConfigError,
    FaultError,
    FeasibilityWarning,
    MissingMeshWarning,
    ModelCheckError,
    NumericalError,
    RunawayWarning,
    SimulationError,
    SupertwistError,
    UnknownRobotError,
    URDFError,
)
from .observers import (
    OBSERVERS,
    AdaptiveHOSMObserver,
    HOSMObserver,
    LevantDifferentiator,
    Observer,
)
from .paper_arm import PaperArm
from .registry import Registry
from .robot import Robot, load_robot
from .robots import available_robots
from .scenarios import Scenario, load_scenario
from .sim import (
    DISTURBANCES,
    TRAJECTORIES,
    Plant,
    Quintic,
    Sensor,
    SimResult,
    Sinusoid,
    Spline,
    rk4_step,
    simulate,
)
from .sweeps import SweepResult, sweep

__version__ = "0.1.0"

__all__ = [
    "CONTROLLERS",
    "DISTURBANCES",
    "OBSERVERS",
    "SURFACES",
    "TRAJECTORIES",
    "AdaptiveHOSMObserver",
    "AdaptiveNTSTController",
    "ComputedTorqueController",
    "ComputedTorquePD",
    "ConfigError",
    "Controller",
    "ControllerProtocol",
    "DerivedGains",
    "FastNonsingularTerminalSurface",
    "FaultError",
    "FeasibilityWarning",
    "HOSMObserver",
    "LevantDifferentiator",
    "LinearSurface",
    "Metrics",
    "MissingMeshWarning",
    "ModelCheckError",
    "NTSTController",
    "NonsingularTerminalSurface",
    "NumericalError",
    "Observer",
    "PaperArm",
    "Plant",
    "Quintic",
    "Registry",
    "Robot",
    "RunawayWarning",
    "Scenario",
    "Sensor",
    "SimResult",
    "SimulationError",
    "Sinusoid",
    "SlidingModeController",
    "Spline",
    "SuperTwisting",
    "SupertwistError",
    "Surface",
    "SweepResult",
    "URDFError",
    "Uncertainty",
    "UnknownRobotError",
    "__version__",
    "available_robots",
    "compiled_enabled",
    "compute_metrics",
    "derive_gains",
    "design_controller",
    "load_robot",
    "load_scenario",
    "rk4_step",
    "simulate",
    "sweep",
    "use_compiled",
]
