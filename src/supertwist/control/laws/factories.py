"""Built-in controller factories (see :mod:`supertwist.control.registry`)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ...errors import ConfigError
from ...observers.base import OBSERVERS, Observer
from ...observers.differentiator import SPEC as DIFFERENTIATOR_SPEC
from ...params import STR
from ..registry import CONTROLLERS, register_controller
from ..surfaces import surface_from_config
from .ntstc import NTSTController
from .ntstc_adaptive import AdaptiveNTSTController

if TYPE_CHECKING:
    from ...robot import Robot

__all__ = [
    "DEFAULT_L",
    "build_observer",
    "controller_table",
    "ntstc_adaptive_factory",
    "ntstc_factory",
]

#: the observer bound [rad/s^3] of an ``[observer]`` table without ``L`` (hosm, levant)
DEFAULT_L = float(DIFFERENTIATOR_SPEC["L"].default)


def build_observer(robot: Robot, dt: float, cfg: dict[str, Any]) -> Observer:
    """The observer of an ``[observer]`` table: ``type`` is a name in :data:`OBSERVERS`.

    The default type is ``"hosm"``; the other keys are the observer's parameters (its
    ``spec``).
    """
    cfg = dict(cfg)
    kind = cfg.pop("type", "hosm")
    if not STR.accept(kind):
        raise ConfigError(f"observer.type: expected a registered type name, got {kind!r}")
    cls = OBSERVERS.get(kind)
    cls.spec.check_table(cfg, "observer", n=robot.dof)
    return cls(robot, dt, **cfg)


def controller_table(config: dict[str, Any]) -> dict[str, Any]:
    """The ``[controller]`` keys of the controller itself (no ``[controller.<name>]`` tables).

    The sub-tables
    hold the other controllers' gains (``supertwist compare``).
    """
    ctrl = dict(config.get("controller", {}))
    return {k: v for k, v in ctrl.items() if not (isinstance(v, dict) and k in CONTROLLERS)}


@register_controller(
    "ntstc",
    "non-singular terminal super-twisting (converging law) + HOSM observer (default)",
    spec=NTSTController.spec,
    auto=NTSTController.auto,
)
def ntstc_factory(robot: Robot, dt: float, config: dict[str, Any]) -> NTSTController:
    """The scenario's NTSTC: ``[observer]``, ``[surface]`` and ``[controller]`` tables."""
    return _from_tables(NTSTController, robot, dt, config)


@register_controller(
    "ntstc-adaptive",
    "the NTSTC with its super-twisting bound C adapted per joint from |e| (or |s|)",
    spec=AdaptiveNTSTController.spec,
    auto=AdaptiveNTSTController.auto,
)
def ntstc_adaptive_factory(robot: Robot, dt: float, config: dict[str, Any]) -> NTSTController:
    """The adaptive NTSTC: the same tables, the adaptation's keys in ``[controller]``."""
    return _from_tables(AdaptiveNTSTController, robot, dt, config)


def _from_tables(
    cls: type[NTSTController], robot: Robot, dt: float, config: dict[str, Any]
) -> NTSTController:
    ctrl = controller_table(config)
    ctrl.pop("type", None)
    cls.spec.check_table(ctrl, "controller", n=robot.dof)
    return cls(
        robot,
        dt,
        observer=build_observer(robot, dt, dict(config.get("observer", {}))),
        surface=surface_from_config(dict(config.get("surface", {}))),
        **ctrl,
    )
