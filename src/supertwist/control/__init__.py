"""Controllers: sliding surfaces, the super-twisting law, the NTSTC."""

from .base import Controller
from .baselines import ComputedTorquePD, SlidingModeController
from .ntstc import NTSTController
from .super_twisting import SuperTwisting, stc_gains
from .surfaces import (
    FastNonsingularTerminalSurface,
    LinearSurface,
    NonsingularTerminalSurface,
    Surface,
    surface_from_config,
)

__all__ = [
    "ComputedTorquePD",
    "Controller",
    "FastNonsingularTerminalSurface",
    "LinearSurface",
    "NTSTController",
    "NonsingularTerminalSurface",
    "SlidingModeController",
    "SuperTwisting",
    "Surface",
    "stc_gains",
    "surface_from_config",
]
