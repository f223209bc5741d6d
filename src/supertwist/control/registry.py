"""Named controller factories, used by scenarios and ``supertwist compare``.

A factory takes ``(robot, dt, config)`` where ``config`` is the scenario's resolved
``[observer]``, ``[surface]`` and ``[controller]`` tables, and returns a fresh controller.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from ..errors import ConfigError

if TYPE_CHECKING:
    from ..robot import Robot
    from .base import Controller

__all__ = ["CONTROLLERS", "make_controller", "register_controller"]

Factory = Callable[["Robot", float, dict[str, Any]], "Controller"]

#: name -> (factory, one-line description)
CONTROLLERS: dict[str, tuple[Factory, str]] = {}


def register_controller(name: str, description: str) -> Callable[[Factory], Factory]:
    """Decorator that registers a controller factory under ``name``."""

    def deco(fn: Factory) -> Factory:
        CONTROLLERS[name] = (fn, description)
        return fn

    return deco


def make_controller(name: str, robot: Robot, dt: float, config: dict[str, Any]) -> Controller:
    """Build the controller ``name`` for ``robot`` at period ``dt`` from scenario tables."""
    _load_builtin()
    if name not in CONTROLLERS:
        raise ConfigError(f"unknown controller {name!r}; valid: {', '.join(sorted(CONTROLLERS))}")
    return CONTROLLERS[name][0](robot, dt, config)


def _load_builtin() -> None:
    from . import baselines, factories  # noqa: F401  (register the built-in controllers)
