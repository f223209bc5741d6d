"""The typed schema of a scenario: every key's type and range, checked before anything is built.

The schema checks types everywhere, and the ranges of the keys no component checks (the
timing, the plant, the sensor, the gains table); a component's own ranges (``L > 0``, ``p``
odd, ``C > 0``) stay with its constructor, whose message names the key and the value.

A table of our own rather than pydantic or msgspec (docs/reliability.md gives the reasons):
the components are pluggable, and a plugin's observer, surface, trajectory or disturbance brings
keys the schema cannot know, so the schema types the keys it knows (the built-in components,
from their own key tables) and leaves the others to the component's constructor; the messages
name the dotted key, the expected type and the value given, which is what
``supertwist: error: ...`` prints; and it adds no dependency.

Everywhere, known key or not, a boolean must be a TOML boolean: the strings ``"true"``,
``"False"``, ``"no"``, ``"off"``, ... are refused (``--set controller.compensation=False`` is a
string, because TOML spells the boolean ``false``), and so is a boolean given where a number is
expected (``duration = true``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from ..errors import ConfigError

__all__ = ["SchemaError", "Type", "validate_config"]

_STRING_BOOLEANS = {"true", "false", "yes", "no", "on", "off", "y", "n", "t", "f"}


class SchemaError(ConfigError):
    """A scenario value of the wrong type or out of range.

    Attributes:
        key: the dotted key (``controller.compensation``, ``disturbances[0].amplitude``).
        expected: what the key takes, in words.
        value: the value given.
    """

    def __init__(self, key: str, expected: str, value: Any) -> None:
        kind = "a string" if isinstance(value, str) else type(value).__name__
        hint = ""
        if isinstance(value, str) and value.strip().lower() in _STRING_BOOLEANS:
            hint = " (a boolean is written true or false, without quotes)"
        super().__init__(f"{key}: expected {expected}, got {value!r} ({kind}){hint}")
        self.key, self.expected, self.value = key, expected, value


@dataclass(frozen=True)
class Type:
    """A value type: what it is called in messages and the test a value must pass."""

    expected: str
    accept: Callable[[Any], bool]

    def __or__(self, other: Type) -> Type:
        return Type(
            f"{self.expected} or {other.expected}", lambda v: self.accept(v) or other.accept(v)
        )


def _is_num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def num(lo: float | None = None, hi: float | None = None, *, open_lo: bool = False) -> Type:
    """A finite number (not a boolean) in ``[lo, hi]`` (``(lo, hi]`` with ``open_lo``)."""
    rng = ""
    if lo is not None:
        rng = f" {'>' if open_lo else '>='} {lo:g}"
    if hi is not None:
        rng += f"{' and' if rng else ''} <= {hi:g}"

    def ok(v: Any) -> bool:
        if not _is_num(v):
            return False
        if lo is not None and (v <= lo if open_lo else v < lo):
            return False
        return hi is None or v <= hi

    return Type(f"a number{rng}", ok)


def integer(lo: int | None = None) -> Type:
    """An integer (not a boolean, not a float) >= ``lo``."""
    return Type(
        "an integer" + (f" >= {lo}" if lo is not None else ""),
        lambda v: isinstance(v, int) and not isinstance(v, bool) and (lo is None or v >= lo),
    )


def list_of(t: Type) -> Type:
    """A non-empty list whose items are all of type ``t``."""
    what = "a list of numbers" if t.expected == "a number" else f"a list, each {t.expected}"
    return Type(
        what,
        lambda v: isinstance(v, list) and len(v) > 0 and all(t.accept(x) for x in v),
    )


def literal(*words: str) -> Type:
    """One of the strings ``words``."""
    return Type(" or ".join(repr(w) for w in words), lambda v: isinstance(v, str) and v in words)


BOOL = Type("a boolean (true or false)", lambda v: isinstance(v, bool))
STR = Type(
    "a string",
    lambda v: isinstance(v, str) and v.strip().lower() not in _STRING_BOOLEANS,
)
ANY_STR = Type("a string", lambda v: isinstance(v, str))
NUM = num()
POS = num(0, open_lo=True)
NONNEG = num(0)
SEED = integer(0)
PER_JOINT = NUM | list_of(NUM)
POS_PER_JOINT = POS | list_of(POS)
NONNEG_PER_JOINT = NONNEG | list_of(NONNEG)
AUTO = literal("auto")
POS_OR_INF = Type(
    "a number > 0 (inf for none)",
    lambda v: isinstance(v, int | float) and not isinstance(v, bool) and v > 0,
)
LIMITS = POS_OR_INF | list_of(POS_OR_INF)
TABLE = Type("a table", lambda v: isinstance(v, dict))
NESTED_NUMS = list_of(NUM) | list_of(list_of(NUM))
SCALE = POS_PER_JOINT | Type(
    "a table {joint = factor > 0}",
    lambda v: isinstance(v, dict) and all(POS.accept(x) for x in v.values()),
)
PAYLOAD = NONNEG | Type(
    "[mass >= 0, [x, y, z]]",
    lambda v: (
        isinstance(v, list)
        and len(v) == 2
        and NONNEG.accept(v[0])
        and list_of(NUM).accept(v[1])
        and len(v[1]) == 3
    ),
)

#: key -> type of each table the schema owns entirely (unknown keys are refused)
TOP = {
    "name": ANY_STR, "description": ANY_STR, "duration": POS, "control_period": NUM,
    "plant_substeps": integer(1), "controller_type": STR, "record_every": integer(1),
    "robot": TABLE, "plant": TABLE, "initial": TABLE, "trajectory": TABLE,
    "disturbances": TABLE | Type("a list of tables", lambda v: isinstance(v, list)),
    "sensor": TABLE, "observer": TABLE, "surface": TABLE, "controller": TABLE, "gains": TABLE,
}  # fmt: skip
ROBOT = {
    "source": STR, "gravity": NONNEG, "lock_joints": STR | list_of(STR), "tip": STR,
}  # fmt: skip
PLANT = {
    "mass_scale": SCALE, "inertia_scale": SCALE, "payload": PAYLOAD,
    "relative": num(0, 1), "seed": SEED,
    # the plant engine (supertwist.sim.plants)
    "engine": literal("pinocchio", "mujoco"), "armature": NONNEG_PER_JOINT,
    "damping": NONNEG_PER_JOINT, "friction": NONNEG_PER_JOINT, "stops": BOOL,
    "actuator_bandwidth": POS, "actuator_delay": integer(0), "timestep": POS,
    "integrator": literal("RK4", "implicitfast", "implicit", "Euler"), "collisions": BOOL,
    "mjcf": ANY_STR, "mjcf_joints": list_of(ANY_STR), "mjcf_lock": list_of(ANY_STR),
}  # fmt: skip
INITIAL = {
    "q0": literal("reference", "trajectory") | list_of(NUM),
    "v0": literal("trajectory") | list_of(NUM),
    "q0_offset": PER_JOINT,
}
SENSOR = {"noise_std": NONNEG, "resolution": NONNEG, "seed": SEED}
GAINS = {
    "safety": num(1), "samples": integer(2), "min_bound": POS, "mass_uncertainty": NONNEG,
    "inertia_uncertainty": NONNEG, "payload": NONNEG, "derived": TABLE,
    "per_joint_observer": BOOL, "sampling_tolerance": POS,
}  # fmt: skip
#: the built-in components' keys: (table, type) -> key -> type; other types are not typed here
_DIFFERENTIATOR = {
    "type": STR, "L": PER_JOINT | AUTO, "gains": STR | list_of(NUM), "lambdas": list_of(NUM),
    "discretization": literal("explicit", "implicit"),
}  # fmt: skip
OBSERVER_TYPES = {"hosm": _DIFFERENTIATOR, "levant": _DIFFERENTIATOR}
SURFACE_TYPES = {
    "nonsingular-terminal": {"type": STR, "beta": NUM | AUTO, "p": integer(), "q": integer()},
    "linear": {"type": STR, "lam": NUM | AUTO},
    "fast-terminal": {"type": STR, "alpha": NUM, "beta": NUM, "g1": NUM, "g2": NUM},
}
_SINUSOID = {
    "amplitude": PER_JOINT,
    "frequency": PER_JOINT,
    "phase": PER_JOINT,
    "offset": PER_JOINT,
}
TRAJECTORY_TYPES = {
    "sinusoid": {"type": STR, **_SINUSOID},
    "quintic": {"type": STR, "q_start": PER_JOINT, "q_goal": PER_JOINT, "duration": POS, "t0": NUM},
    "spline": {"type": STR, "times": list_of(NUM), "waypoints": NESTED_NUMS, "bc_type": STR},
}
DISTURBANCE_TYPES = {
    "sinusoid": {"type": STR, **_SINUSOID},
    "constant": {"type": STR, "value": PER_JOINT},
    "friction": {"type": STR, "viscous": NONNEG_PER_JOINT, "coulomb": NONNEG_PER_JOINT,
                 "v_smooth": POS},
}  # fmt: skip
#: the NTSTC family's ``[controller]`` keys
NTSTC = {
    "type": STR, "C": PER_JOINT | AUTO, "k1": PER_JOINT, "k2": PER_JOINT,
    "compensation": BOOL, "saturate": BOOL, "effort_limits": LIMITS, "exponent": POS,
    "band": NONNEG, "discretization": literal("explicit", "implicit"),
}  # fmt: skip


def _check_value(key: str, value: Any, t: Type | None) -> None:
    """``value`` against ``t``; with no type, refuse string booleans only (recursively)."""
    if t is not None:
        if not t.accept(value):
            raise SchemaError(key, t.expected, value)
        return
    if isinstance(value, str) and value.strip().lower() in _STRING_BOOLEANS:
        raise SchemaError(key, "a number, a list or a string (not a quoted boolean)", value)
    if isinstance(value, dict):
        for k, v in value.items():
            _check_value(f"{key}.{k}", v, None)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            _check_value(f"{key}[{i}]", v, None)


def check_table(
    table: Any, types: Mapping[str, Type], where: str, *, closed: bool = True
) -> dict[str, Any]:
    """Check each key of ``table`` against ``types``.

    Args:
        table: the table.
        types: key -> type.
        where: the table's dotted name (``""`` for the top level).
        closed: refuse keys not in ``types`` (else leave them to the component, checking only
            that they hold no quoted booleans).

    Returns:
        ``table``.

    Raises:
        SchemaError: a value of the wrong type.
        ConfigError: an unknown key of a closed table.
    """
    name = where or "scenario"
    if not isinstance(table, dict):
        raise SchemaError(name, "a table", table)
    unknown = sorted(set(table) - set(types))
    if closed and unknown:
        raise ConfigError(
            f"[{name}] has unknown keys {unknown}; valid keys: {sorted(types)}"
            if where
            else f"unknown scenario keys {unknown}; valid keys: {sorted(types)}"
        )
    for k, v in table.items():
        _check_value(f"{where}.{k}" if where else k, v, types.get(k))
    return table


def _typed(
    table: Any, registry: Mapping[str, Mapping[str, Type]], where: str, default: str
) -> None:
    """A pluggable table: its ``type``, and the keys of a built-in type."""
    if not isinstance(table, dict):
        raise SchemaError(where, "a table", table)
    kind = table.get("type", default)
    if not STR.accept(kind):
        raise SchemaError(f"{where}.type", "a string (a registered type name)", kind)
    types = registry.get(kind)
    check_table(table, types or {}, where, closed=False)


def _controller(table: Any, ctype: Any, defaults: Mapping[str, Mapping[str, Any]]) -> None:
    """``[controller]``: the NTSTC keys, or a baseline's; ``[controller.<name>]`` sub-tables."""
    if not isinstance(table, dict):
        raise SchemaError("controller", "a table", table)
    own: dict[str, Type] = dict(NTSTC)
    if isinstance(ctype, str) and ctype in defaults:
        own.update(_baseline_types(defaults[ctype]))
    for k, v in table.items():
        if isinstance(v, dict):
            sub = _baseline_types(defaults[k]) if k in defaults else {}
            check_table(v, {**sub, "saturate": BOOL, "effort_limits": LIMITS},
                        f"controller.{k}", closed=False)  # fmt: skip
        else:
            _check_value(f"controller.{k}", v, own.get(k))


def _baseline_types(defaults: Mapping[str, Any]) -> dict[str, Type]:
    """The type of each key of a baseline, from its default value."""
    out: dict[str, Type] = {}
    for k, v in defaults.items():
        out[k] = BOOL if isinstance(v, bool) else (integer(1) if isinstance(v, int) else NUM)
    return out


def validate_config(cfg: Any, baseline_defaults: Mapping[str, Mapping[str, Any]]) -> None:
    """Check every key of a scenario configuration against the schema.

    Args:
        cfg: the configuration (the TOML tables, overrides applied).
        baseline_defaults: each baseline controller's keys with their default values
            (:data:`supertwist.control.laws.baselines.BASELINE_DEFAULTS`).

    Raises:
        SchemaError: a value of the wrong type or out of range (naming the key, the expected
            type and the value).
        ConfigError: an unknown key.
    """
    check_table(cfg, TOP, "")
    for name, types in (("robot", ROBOT), ("plant", PLANT), ("initial", INITIAL),
                        ("sensor", SENSOR), ("gains", GAINS)):  # fmt: skip
        if name in cfg:
            check_table(cfg[name], types, name)
    if "observer" in cfg:
        _typed(cfg["observer"], OBSERVER_TYPES, "observer", "hosm")
        if cfg["observer"].get("type", "hosm") in OBSERVER_TYPES:
            check_table(cfg["observer"], OBSERVER_TYPES["hosm"], "observer")
    if "surface" in cfg:
        _typed(cfg["surface"], SURFACE_TYPES, "surface", "nonsingular-terminal")
    if "trajectory" in cfg:
        _typed(cfg["trajectory"], TRAJECTORY_TYPES, "trajectory", "")
    dist = cfg.get("disturbances", [])
    for i, term in enumerate([dist] if isinstance(dist, dict) else dist):
        _typed(term, DISTURBANCE_TYPES, f"disturbances[{i}]", "")
    if "controller" in cfg:
        _controller(cfg["controller"], cfg.get("controller_type", "ntstc"), baseline_defaults)
