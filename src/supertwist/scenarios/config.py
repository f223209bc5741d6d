"""Scenario configurations: the TOML files, ``--set`` overrides and the table checks.

A configuration is the dict of a scenario's TOML tables (the format is described in
:mod:`supertwist.scenarios`). :func:`load_config` reads one from a built-in name or a file and
applies overrides; :mod:`supertwist.scenarios.build` turns it into a
:class:`~supertwist.scenarios.Scenario`.
"""

from __future__ import annotations

import copy
import os
import sys
from importlib import resources
from pathlib import Path
from typing import Any

from ..errors import ConfigError
from ..robots import available_robots, read_regular_file

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["anchor_paths", "builtin_scenarios", "load_config", "parse_overrides"]

#: largest scenario file read [bytes]
MAX_SCENARIO_BYTES = 4 * 2**20
#: deepest nesting of tables and arrays in a scenario or a --set (the built-in ones: 3)
MAX_DEPTH = 32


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
        except RecursionError:  # (the parser recursed deeper than Python allows)
            raise _too_deep(f"--set {item[:40]!r}") from None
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
        _within_depth(out, f"--set {item[:40]!r}")
    return out


def _merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """``over`` on top of ``base``, table by table.

    A table whose ``type`` the override changes (e.g. ``surface.type = "linear"``) is replaced,
    not merged: the keys of the old type mean nothing to the new one, except the parameters
    the two types declare alike (one declaration, inherited: ``hosm`` and ``hosm-adaptive``
    share ``L``, ``gains``, ``lambdas``, ``discretization``), which are kept
    (:func:`_shared_keys`). ``controller_type`` is the ``[controller]`` table's type: changing
    it drops the table's own keys (its ``[controller.<name>]`` sub-tables, the gains of other
    controllers, stay).
    """
    out = copy.deepcopy(base)
    new_type = over.get("controller_type", base.get("controller_type", "ntstc"))
    if new_type != base.get("controller_type", "ntstc") and isinstance(out.get("controller"), dict):
        out["controller"] = {k: v for k, v in out["controller"].items() if isinstance(v, dict)}
    for k, v in over.items():
        old = out.get(k)
        if (
            isinstance(v, dict)
            and isinstance(old, dict)
            and v.get("type", old.get("type")) != old.get("type")
        ):
            kept = _shared_keys(k, old, v["type"])
            out[k] = {**copy.deepcopy(kept), **copy.deepcopy(v)}
        elif isinstance(v, dict) and isinstance(old, dict):
            out[k] = _merge(old, v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _shared_keys(table: str, old: dict[str, Any], new_type: Any) -> dict[str, Any]:
    """The keys of ``old`` (a component table) that the type ``new_type`` declares alike.

    Alike: the same parameter declaration in both types' specs (an inherited one), so that
    switching ``hosm-adaptive`` to ``hosm`` keeps the bound ``L = "auto"`` instead of falling
    back to the class default (measured: the panda with ``L = 10`` no longer tracks, 0.29 rad).
    Nothing for a table that is not a component or a type that is not registered (the schema
    names the error later).
    """
    from .schema import COMPONENTS  # (the schema imports the registries; this module not)

    if table not in COMPONENTS:
        return {}
    registry, default = COMPONENTS[table]
    try:
        a = registry.get(old.get("type", default)).spec
        b = registry.get(new_type).spec
    except ConfigError:  # (an unknown type: the schema's message)
        return {}
    pa = {p.name: p for p in a.params}
    pb = {p.name: p for p in b.params}
    return {k: v for k, v in old.items() if k in pa and pb.get(k) is pa[k]}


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
        return _within_depth(tomllib.loads(text), label), label
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{label}: invalid TOML: {exc}") from None
    except RecursionError:  # (the parser recursed deeper than Python allows)
        raise _too_deep(label) from None


def _too_deep(label: str) -> ConfigError:
    """The error of a tree nested deeper than MAX_DEPTH."""
    return ConfigError(
        f"{label}: tables and arrays nested more than {MAX_DEPTH} deep; a scenario needs 3 "
        "levels at most"
    )


def _within_depth(tree: Any, label: str) -> Any:
    """``tree`` itself; ConfigError when tables and arrays nest more than MAX_DEPTH below it."""
    stack = [(tree, 0)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise _too_deep(label)
        items = node.values() if isinstance(node, dict) else node
        stack.extend((c, depth + 1) for c in items if isinstance(c, dict | list))
    return tree


def anchor_paths(cfg: dict[str, Any], folder: Path) -> None:
    """Make the relative paths of a scenario file absolute, taken from the file's ``folder``.

    ``[robot] source`` (when it is a path, not a robot name or XML), ``[robot]
    package_dirs`` and ``[plant] mjcf``; ``--set`` overrides, applied later, stay relative to
    the current directory.
    """
    plant = cfg.get("plant")
    if isinstance(plant, dict) and isinstance(plant.get("mjcf"), str):
        if not Path(plant["mjcf"]).expanduser().is_absolute():
            plant["mjcf"] = os.path.normpath(folder / plant["mjcf"])
    robot = cfg.get("robot")
    if not isinstance(robot, dict):
        return
    src = robot.get("source")
    if isinstance(src, str) and src.strip() and not src.lstrip().startswith("<"):
        if src not in available_robots() and not Path(src).expanduser().is_absolute():
            robot["source"] = os.path.normpath(folder / src)
    dirs = robot.get("package_dirs")
    if isinstance(dirs, str):
        dirs = [dirs]
    if isinstance(dirs, list):
        robot["package_dirs"] = [
            d if not isinstance(d, str) or Path(d).expanduser().is_absolute()
            else os.path.normpath(folder / d)
            for d in dirs
        ]  # fmt: skip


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
    if not (isinstance(name_or_toml, str) and name_or_toml in builtin_scenarios()):
        anchor_paths(cfg, Path(label).resolve().parent)
    if overrides:
        over = parse_overrides(overrides) if isinstance(overrides, list) else overrides
        cfg = _merge(cfg, over)
    return cfg, label
