"""Controllers: sliding surfaces, the super-twisting law, the NTSTC."""

from .base import Controller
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
    "Controller",
    "FastNonsingularTerminalSurface",
    "LinearSurface",
    "NTSTController",
    "NonsingularTerminalSurface",
    "SuperTwisting",
    "Surface",
    "stc_gains",
    "surface_from_config",
]
