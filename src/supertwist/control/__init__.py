"""Controllers: the interface, sliding surfaces, the super-twisting law, the NTSTC, baselines.

Importing this package registers the built-in controllers in
:data:`~supertwist.control.registry.CONTROLLERS`.
"""

from .base import Controller, ControllerProtocol, FastStepController
from .computed_torque import ComputedTorqueController
from .laws import baselines  # noqa: F401  (registers the baseline factories)
from .laws.cta import ContinuousTwisting
from .laws.factories import build_observer
from .laws.ntstc import NTSTController
from .laws.ntstc_adaptive import AdaptiveNTSTController
from .laws.ntstc_paper import PaperNTSTController
from .laws.pd import ComputedTorquePD
from .laws.smc import SlidingModeController
from .registry import CONTROLLERS, make_controller, register_controller
from .super_twisting import SuperTwisting, stc_gains
from .surfaces import (
    SURFACES,
    FastNonsingularTerminalSurface,
    LinearSurface,
    NonsingularTerminalSurface,
    Surface,
    surface_from_config,
)

__all__ = [
    "CONTROLLERS",
    "SURFACES",
    "AdaptiveNTSTController",
    "ComputedTorquePD",
    "ComputedTorqueController",
    "ContinuousTwisting",
    "Controller",
    "ControllerProtocol",
    "FastNonsingularTerminalSurface",
    "FastStepController",
    "LinearSurface",
    "NTSTController",
    "NonsingularTerminalSurface",
    "PaperNTSTController",
    "SlidingModeController",
    "SuperTwisting",
    "Surface",
    "build_observer",
    "make_controller",
    "register_controller",
    "stc_gains",
    "surface_from_config",
]
