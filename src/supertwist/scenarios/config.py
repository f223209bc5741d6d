"""Scenario configurations: the TOML files, ``--set`` overrides and the table checks.

A configuration is the dict of a scenario's TOML tables (the format is described in
:mod:`supertwist.scenarios`). :func:`load_config` reads one from a built-in name or a file and
applies overrides; :mod:`supertwist.scenarios.build` turns it into a
:class:`~supertwist.scenarios.Scenario`.
"""

from __future__ import annotations

import copy
import sys
from importlib import resources
from pathlib import Path
from typing import Any

from ..errors import ConfigError
from ..robots import read_regular_file
from ..sim.plants import PLANT_ENGINE_KEYS

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["builtin_scenarios", "load_config", "parse_overrides"]

TOP_KEYS = {
    "name",
    "description",
    "duration",
    "control_period",
    "plant_substeps",
    "record_every",
    "controller_type",
    "robot",
    "plant",
    "initial",
    "trajectory",
    "disturbances",
    "sensor",
    "observer",
    "surface",
    "controller",
    "gains",
}
#: largest scenario file read [bytes]
MAX_SCENARIO_BYTES = 4 * 2**20
ROBOT_KEYS = {"source", "gravity", "lock_joints", "tip"}
PLANT_KEYS = {"mass_scale", "inertia_scale", "payload", "relative", "seed", *PLANT_ENGINE_KEYS}
INITIAL_KEYS = {"q0", "v0", "q0_offset"}


def builtin_scenarios() -> list[str]:
    """Names of the scenarios shipped with the package."""
    files = resources.files("supertwist.scenarios")
    return sorted(p.name[: -len(".toml")] for p in files.iterdir() if p.name.endswith(".toml"))


def parse_overrides(items: list[str]) -> dict[str, Any]:
    """``["surface.p=7", "duration=2"]`` -> nested dict (values parsed as TOML, else strings)."""
    out: dict[str, Any] = {}
    for item in items:
        if "=" not in item:
            raise ConfigError(f"--set expects key=value (e.g. surface.p=7), got {item!r}")
        key, raw = item.split("=", 1)
        key = key.strip()
        try:
            value = tomllib.loads(f"v = {raw}")["v"]
        except tomllib.TOMLDecodeError:
            value = raw
        node = out
        parts = key.split(".")
        if not all(parts):
            raise ConfigError(f"--set {item!r}: the key {key!r} has an empty part")
        for i, part in enumerate(parts[:-1]):
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ConfigError(
                    f"--set {item!r}: {'.'.join(parts[: i + 1])} was set to a value, "
                    "it cannot also be a table"
                )
        node[parts[-1]] = value
    return out


def _merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """``over`` on top of ``base``, table by table.

    A table whose ``type`` the override changes (e.g. ``surface.type = "linear"``) is replaced,
    not merged: the keys of the old type mean nothing to the new one.
    """
    out = copy.deepcopy(base)
    for k, v in over.items():
        old = out.get(k)
        if (
            isinstance(v, dict)
            and isinstance(old, dict)
            and v.get("type", old.get("type")) != old.get("type")
        ):
            out[k] = copy.deepcopy(v)
        elif isinstance(v, dict) and isinstance(old, dict):
            out[k] = _merge(old, v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _read(name_or_path: str | Path) -> tuple[dict[str, Any], str]:
    text: str
    p = Path(name_or_path)
    if isinstance(name_or_path, str) and name_or_path in builtin_scenarios():
        text = (resources.files("supertwist.scenarios") / f"{name_or_path}.toml").read_text()
        label = name_or_path
    elif p.suffix == ".toml" or p.exists():
        try:
            text = read_regular_file(p, MAX_SCENARIO_BYTES, "scenario TOML").decode("utf-8")
        except FileNotFoundError:
            raise ConfigError(f"scenario file {p} not found") from None
        except (ValueError, OSError) as exc:  # (UnicodeDecodeError is a ValueError)
            raise ConfigError(f"scenario file {p}: {exc}") from None
        label = str(p)
    else:
        raise ConfigError(
            f"unknown scenario {name_or_path!r}: not a built-in name "
            f"({', '.join(builtin_scenarios())}) and not a .toml file"
        )
    try:
        return tomllib.loads(text), label
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{label}: invalid TOML: {exc}") from None


def check_table(table: Any, valid: set[str], where: str) -> dict[str, Any]:
    if not isinstance(table, dict):
        raise ConfigError(f"[{where}] must be a table, got {table!r}")
    unknown = sorted(set(table) - valid)
    if unknown:
        raise ConfigError(f"[{where}] has unknown keys {unknown}; valid keys: {sorted(valid)}")
    return table


def load_config(
    name_or_toml: str | Path, overrides: dict[str, Any] | list[str] | None = None
) -> tuple[dict[str, Any], str]:
    """The configuration of a built-in name or a TOML file, with ``overrides`` applied on top.

    Args:
        name_or_toml: built-in name (see :func:`builtin_scenarios`) or path to a ``.toml``.
        overrides: nested dict or ``["table.key=value", ...]``.

    Returns:
        ``(config, label)``: the tables, and the built-in name or the path (for messages).

    Raises:
        ConfigError: unknown name, missing file, invalid TOML, malformed override.
    """
    cfg, label = _read(name_or_toml)
    if overrides:
        over = parse_overrides(overrides) if isinstance(overrides, list) else overrides
        cfg = _merge(cfg, over)
    return cfg, label
