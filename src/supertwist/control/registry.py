"""Named controller factories, used by scenarios and ``supertwist compare``.

A factory takes ``(robot, dt, config)`` where ``config`` is the scenario's resolved
``[observer]``, ``[surface]`` and ``[controller]`` tables, and returns a fresh controller.
The built-in factories are registered when :mod:`supertwist.control` is imported.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from ..params import Spec
from ..registry import Registry
from .gains.table import told_sensor

if TYPE_CHECKING:
    from ..robot import Robot
    from .base import Controller

__all__ = ["CONTROLLERS", "Factory", "controller_spec", "make_controller", "register_controller"]

#: ``factory(robot, dt, config) -> Controller``
Factory = Callable[["Robot", float, dict[str, Any]], "Controller"]

#: the registered controller factories (``controller_type = ...``, ``--controllers``)
CONTROLLERS: Registry[Factory] = Registry("controller")


def register_controller(
    name: str, description: str, spec: Spec | None = None, auto: Any = None,
    *, replace: bool = False,
) -> Callable[[Factory], Factory]:  # fmt: skip
    """Decorator that registers a controller factory under ``name`` (``CONTROLLERS.register``).

    Args:
        name: the registered name (``controller_type``, ``--controllers``).
        description: one line.
        spec: the keys of its ``[controller]`` table (the scenario schema types them, the docs
            list them); None: the table's keys are left to the factory.
        auto: the rule ``auto(name, table, ctx)`` that derives its ``"auto"`` parameters
            (e.g. ``NTSTController.auto``), if any.
        replace: replace a controller already registered under ``name`` (recorded).
    """

    def deco(fn: Factory) -> Factory:
        fn.spec = spec  # type: ignore[attr-defined]
        fn.auto = auto  # type: ignore[attr-defined]
        return CONTROLLERS.register(name, description, replace=replace)(fn)

    return deco


def controller_spec(name: str) -> Spec | None:
    """The declared ``[controller]`` keys of the registered controller ``name`` (or None)."""
    return getattr(CONTROLLERS.get(name), "spec", None)


def make_controller(name: str, robot: Robot, dt: float, config: dict[str, Any]) -> Controller:
    """Build the controller ``name`` for ``robot`` at period ``dt`` from scenario tables.

    The encoder's ``noise_std`` and ``resolution`` go into the controller's health checks (its
    innovation threshold and the stale-sample test), read at ``reset``: those the
    ``[uncertainty]`` table declares (what the controller is told), else the ``[sensor]``'s.
    The top-level ``blend_time`` [s] is the length of its reference blend from the measured
    start (:mod:`supertwist.control.reference`; not given: no blend).
    """
    ctrl = CONTROLLERS.get(name)(robot, dt, config)
    blend = getattr(ctrl, "blend", None)  # (a plugin's controller may have none)
    if blend is not None:
        blend.time = float(config.get("blend_time", 0.0) or 0.0)
    health = getattr(ctrl, "health_config", None)
    if health is not None:
        noise, resolution = told_sensor(config)
        ctrl.health_config = dataclasses.replace(  # type: ignore[attr-defined]
            health, noise=noise, resolution=resolution
        )
    return ctrl
