"""supertwist: position-only robust tracking control of serial arms.

A higher-order sliding-mode observer estimates joint velocities and the lumped disturbance from
encoder positions; a non-singular terminal super-twisting controller tracks a trajectory on
Pinocchio dynamics of any serial-arm URDF.
"""

from .errors import (
    ConfigError,
    MissingMeshWarning,
    ModelCheckError,
    SimulationError,
    SupertwistError,
    UnknownRobotError,
    URDFError,
)
from .paper_arm import PaperArm
from .robot import Robot, load_robot
from .robots import available_robots

__version__ = "0.1.0"

__all__ = [
    "ConfigError",
    "MissingMeshWarning",
    "ModelCheckError",
    "PaperArm",
    "Robot",
    "SimulationError",
    "SupertwistError",
    "URDFError",
    "UnknownRobotError",
    "__version__",
    "available_robots",
    "load_robot",
]
