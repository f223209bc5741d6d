"""The typed schema of a scenario: every key's type and range, checked before anything is built.

Nothing is declared here: each table's keys come from their one declaration, a
:class:`~supertwist.params.Spec` (the fixed tables in :mod:`supertwist.scenarios.tables`,
``[sensor]`` from :class:`~supertwist.sim.sensor.Sensor`, ``[gains]`` from
:data:`~supertwist.control.gains.auto.GAINS_SPEC`, ``[uncertainty]`` from
:data:`~supertwist.control.gains.table.UNCERTAINTY_SPEC`, and each component table from the spec of
the component its ``type`` names, a plugin's as a built-in's). A table of our own rather than
pydantic or msgspec (docs/reliability.md gives the reasons): the components are pluggable, and
the messages name the dotted key, the expected type and the value given, which is what
``supertwist: error: ...`` prints; and it adds no dependency.

Everywhere, known key or not, a boolean must be a TOML boolean: the strings ``"true"``,
``"False"``, ``"no"``, ``"off"``, ... are refused (``--set controller.compensation=False`` is a
string, because TOML spells the boolean ``false``), and so is a boolean given where a number is
expected (``duration = true``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..control.gains.auto import GAINS_SPEC
from ..control.gains.table import UNCERTAINTY_SPEC, check_moved_keys
from ..control.registry import CONTROLLERS, controller_spec
from ..control.surfaces import SURFACES
from ..errors import ConfigError
from ..observers import OBSERVERS
from ..params import STR, STRING_BOOLEANS, SchemaError, Spec, Type
from ..sim.disturbances import disturbance_class
from ..sim.sensor import Sensor
from ..sim.trajectories import TRAJECTORIES
from .tables import INITIAL, PLANT, ROBOT, SCENARIO

__all__ = ["SchemaError", "Type", "table_specs", "validate_config"]

_TYPE = {"type": STR}


def table_specs() -> dict[str, Spec]:
    """The fixed tables' specs by table name (``""``: the top level)."""
    return {"": SCENARIO, "robot": ROBOT, "plant": PLANT, "initial": INITIAL,
            "sensor": Sensor.spec, "gains": GAINS_SPEC,
            "uncertainty": UNCERTAINTY_SPEC}  # fmt: skip


def _no_quoted_booleans(key: str, value: Any) -> None:
    """Refuse string booleans anywhere in an untyped value (recursively)."""
    if isinstance(value, str) and value.strip().lower() in STRING_BOOLEANS:
        raise SchemaError(key, "a number, a list or a string (not a quoted boolean)", value)
    if isinstance(value, dict):
        for k, v in value.items():
            _no_quoted_booleans(f"{key}.{k}", v)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            _no_quoted_booleans(f"{key}[{i}]", v)


#: the component tables: their registry and the type of a table without ``type``
COMPONENTS: dict[str, tuple[Any, str | None]] = {
    "observer": (OBSERVERS, "hosm"),
    "surface": (SURFACES, "nonsingular-terminal"),
    "trajectory": (TRAJECTORIES, None),
}


def _component(table: Any, registry: Any, where: str, default: str | None) -> None:
    """A component table: its ``type`` names a registered class, whose spec types the rest."""
    if not isinstance(table, dict):
        raise SchemaError(where, "a table", table)
    kind = table.get("type", default)
    if kind is not None and not STR.accept(kind):
        raise SchemaError(f"{where}.type", "a string (a registered type name)", kind)
    registry.get(kind).spec.check_table(table, where, extra=_TYPE)


def _controller(table: Any, ctype: Any) -> None:
    """``[controller]``: the scenario's controller's keys, and ``[controller.<name>]`` tables.

    The sub-tables hold the other controllers' keys (for ``supertwist compare``).
    """
    if not isinstance(table, dict):
        raise SchemaError("controller", "a table", table)
    own = controller_spec(ctype) if isinstance(ctype, str) and ctype in CONTROLLERS else None
    top = {k: v for k, v in table.items() if not (isinstance(v, dict) and k in CONTROLLERS)}
    if own is None:  # (an unknown controller_type is refused when the controller is built)
        _no_quoted_booleans("controller", top)
    else:
        own.check_table(top, "controller", extra=_TYPE)
    for name, sub in table.items():
        if isinstance(sub, dict) and name in CONTROLLERS:
            spec = controller_spec(name)
            if spec is None:
                _no_quoted_booleans(f"controller.{name}", sub)
            else:
                spec.check_table(sub, f"controller.{name}")


def validate_config(cfg: Any) -> None:
    """Check every key of a scenario configuration against the specs, once.

    Args:
        cfg: the configuration (the TOML tables, overrides applied).

    Raises:
        SchemaError: a value of the wrong type or out of range (naming the key, the expected
            type and the value).
        ConfigError: an unknown key (listing the valid ones), an unknown component type.
    """
    if not isinstance(cfg, Mapping):
        raise SchemaError("scenario", "a table", cfg)
    unknown = sorted(set(cfg) - set(SCENARIO.names))
    if unknown:
        raise ConfigError(f"unknown scenario keys {unknown}; valid keys: {sorted(SCENARIO.names)}")
    SCENARIO.check_table(dict(cfg), "")
    check_moved_keys(cfg.get("gains"))
    for name, spec in table_specs().items():
        if name and name in cfg:
            spec.check_table(cfg[name], name)
    for name, (registry, default) in COMPONENTS.items():
        if name in cfg:
            _component(cfg[name], registry, name, default)
    dist = cfg.get("disturbances", [])
    for i, term in enumerate([dist] if isinstance(dist, dict) else dist):
        where = f"disturbances[{i}]"
        disturbance_class(term, where).spec.check_table(term, where, extra=_TYPE)
    if "controller" in cfg:
        _controller(cfg["controller"], cfg.get("controller_type", "ntstc"))
