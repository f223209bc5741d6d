"""Built-in controller factories (see :mod:`supertwist.control.registry`)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ...errors import ConfigError
from ...observers.base import OBSERVERS, Observer
from ..registry import CONTROLLERS, register_controller
from ..super_twisting import stc_gains
from ..surfaces import surface_from_config
from .ntstc import NTSTController

if TYPE_CHECKING:
    from ...robot import Robot

__all__ = [
    "DEFAULT_L", "NTSTC_KEYS", "OBSERVER_KEYS", "build_observer", "check_keys", "ntstc_factory",
]  # fmt: skip

#: the observer bound [rad/s^3] of an ``[observer]`` table without ``L`` (hosm, levant)
DEFAULT_L = 10.0
OBSERVER_KEYS = {"type", "L", "gains", "lambdas", "discretization"}
NTSTC_KEYS = {
    "type", "C", "k1", "k2", "compensation", "saturate", "effort_limits", "exponent", "band",
    "discretization",
}  # fmt: skip


def check_keys(table: dict[str, Any], valid: set[str], where: str) -> None:
    """Raise a ConfigError naming the unknown keys of a TOML table, and the valid ones."""
    unknown = sorted(set(table) - valid)
    if unknown:
        raise ConfigError(f"[{where}] has unknown keys {unknown}; valid keys: {sorted(valid)}")


def build_observer(robot: Robot, dt: float, cfg: dict[str, Any]) -> Observer:
    """The observer of an ``[observer]`` table: ``type`` is a name in :data:`OBSERVERS`.

    The default type is ``"hosm"``; the other keys are the observer's constructor arguments
    (``L``, ``gains``, ``lambdas`` for the built-in ones).
    """
    cfg = dict(cfg)
    kind = cfg.pop("type", "hosm")
    cls = OBSERVERS.get(kind)
    if kind in ("hosm", "levant"):
        check_keys(cfg, OBSERVER_KEYS - {"type"}, "observer")
        cfg.setdefault("L", DEFAULT_L)
    try:
        return cls(robot, dt, **cfg)
    except TypeError as exc:
        raise ConfigError(f"observer {kind!r}: {exc}") from None


@register_controller(
    "ntstc", "non-singular terminal super-twisting (converging law) + HOSM observer (default)"
)
def ntstc_factory(robot: Robot, dt: float, config: dict[str, Any]) -> NTSTController:
    """The scenario's NTSTC: ``[observer]``, ``[surface]`` and ``[controller]`` tables."""
    ctrl, k1, k2, C = _ntstc_table(robot, config)
    return NTSTController(
        robot,
        dt,
        observer=build_observer(robot, dt, dict(config.get("observer", {}))),
        surface=surface_from_config(dict(config.get("surface", {}))),
        C=C if k1 is None else None,
        k1=k1,
        k2=k2,
        compensation=bool(ctrl.get("compensation", True)),
        saturate=bool(ctrl.get("saturate", True)),
        effort_limits=ctrl.get("effort_limits"),
        exponent=float(ctrl.get("exponent", 1.0 / 3.0)),
        band=float(ctrl.get("band", 1e-2)),
        discretization=ctrl.get("discretization", "explicit"),
    )


def _ntstc_table(robot: Robot, config: dict[str, Any]) -> tuple[dict[str, Any], Any, Any, Any]:
    """The ``[controller]`` table of an NTSTC, checked: (table, k1, k2, C)."""
    ctrl = dict(config.get("controller", {}))
    # [controller.<name>] sub-tables hold the other controllers' gains (supertwist compare)
    ctrl = {k: v for k, v in ctrl.items() if not (isinstance(v, dict) and k in CONTROLLERS)}
    check_keys(ctrl, NTSTC_KEYS, "controller")
    k1, k2 = ctrl.get("k1"), ctrl.get("k2")
    C = ctrl.get("C", 5.0)
    if isinstance(C, str):
        raise ConfigError(
            f"[controller] C = {C!r} is not a number; 'auto' is resolved by load_scenario / "
            "build_scenario (supertwist.control.gains), give a number or a list per joint here"
        )
    if k1 is None and isinstance(C, list | tuple):
        # one bound per joint: k1 = 1.5 sqrt(C_j), k2 = 1.1 C_j
        if len(C) != robot.dof:
            raise ConfigError(f"[controller] C has {len(C)} values; the robot has {robot.dof}")
        per_joint = [stc_gains(float(c)) for c in C]
        k1, k2 = [g[0] for g in per_joint], [g[1] for g in per_joint]
    if isinstance(config.get("observer", {}).get("L"), str):
        raise ConfigError(
            "[observer] L = 'auto' is resolved by load_scenario / build_scenario; give a number"
        )
    return ctrl, k1, k2, C
