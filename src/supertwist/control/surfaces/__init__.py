"""Sliding surfaces: the interface, the registry and the built-in surfaces.

A new surface is one module with a :class:`Surface` subclass registered in :data:`SURFACES`
(see docs/architecture.md); importing the module makes it available from TOML and the CLI.
"""

from .base import SURFACES, Surface, surface_from_config
from .fast_terminal import FastNonsingularTerminalSurface
from .integral_terminal import IntegralTerminalSurface
from .linear import LinearSurface
from .nonsingular_terminal import NonsingularTerminalSurface

__all__ = [
    "SURFACES",
    "FastNonsingularTerminalSurface",
    "IntegralTerminalSurface",
    "LinearSurface",
    "NonsingularTerminalSurface",
    "Surface",
    "surface_from_config",
]
