"""The sweep's base for its ``--vary`` keys: the start offset as drawn, gains for the drawn box.

Two things a sweep's base (the resolved scenario) cannot do by itself:

* ``initial.q0_offset``: the resolved ``[initial] q0`` already holds the scenario's own offset,
  so a drawn offset would add to it. When the sweep varies it, the base keeps the scenario's
  symbolic start (``q0 = "trajectory"``, say) and the drawn value replaces the scenario's
  ``q0_offset`` (:func:`symbolic_start`).
* ``--derive-gains``: the ``--vary`` ranges become the ``[uncertainty]`` box
  (:func:`box_from_vary`) and the ``"auto"`` gains are derived for it once; every draw runs
  with those gains. Without it the scenario's own design is kept.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any

from ..control.gains.auto import needs_auto
from ..errors import ConfigError
from ..scenarios.build import Scenario, build_scenario
from ..scenarios.config import load_config
from .draws import VarySpec

__all__ = ["box_from_vary", "derive_base", "symbolic_start"]

#: ``[plant]`` keys and the ``[uncertainty]`` key their range becomes
_PLANT = {"mass_scale": "mass", "inertia_scale": "inertia", "payload": "payload",
          "armature": "armature", "damping": "viscous", "friction": "coulomb"}  # fmt: skip


def symbolic_start(base: dict[str, Any], raw: dict[str, Any], specs: Sequence[VarySpec]) -> None:
    """With ``initial.q0_offset`` varied: the base's start as the scenario wrote it (in place).

    Args:
        base: the resolved base configuration.
        raw: the scenario's configuration as written (its ``[initial]`` table).
        specs: the ``--vary`` specifications.
    """
    if not any(s.key == "initial.q0_offset" for s in specs):
        return
    init = dict(raw.get("initial") or {})
    out = {"q0": init.get("q0", "reference"), "v0": base["initial"]["v0"]}
    if "q0_offset" in init:
        out["q0_offset"] = init["q0_offset"]
    base["initial"] = out


def _friction_term(base: dict[str, Any], index: str, spec: VarySpec) -> dict[str, Any]:
    dist = base.get("disturbances") or []
    dist = [dist] if isinstance(dist, dict) else dist
    if not index.isdigit() or int(index) >= len(dist) or dist[int(index)].get("type") != "friction":
        raise ConfigError(
            f"--derive-gains: --vary {spec.text()} is not a friction term's key, so the box "
            "cannot cover it: vary the friction terms, [plant] or [initial] keys, or drop "
            "--derive-gains"
        )
    return dist[int(index)]


def box_from_vary(
    base: dict[str, Any], specs: Sequence[VarySpec], check: bool = True
) -> tuple[dict[str, Any], list[str]]:
    """The ``[uncertainty]`` entries the ``--vary`` ranges give, and the keys it cannot cover.

    ``base`` is the resolved base configuration (its ``[[disturbances]]`` friction terms;
    ``check`` False: not looked at).

    ``plant.mass_scale``/``inertia_scale`` -> ``mass``/``inertia`` ``[LOW, HIGH]``;
    ``plant.payload`` -> ``payload``; ``plant.armature`` -> ``armature`` (per joint);
    ``plant.damping``/``friction`` and a friction term's ``viscous``/``coulomb`` ->
    ``viscous``/``coulomb`` (the sum of the terms' upper ends); ``initial.q0_offset`` ->
    ``q0_offset`` ``max(|LOW|, |HIGH|)``. Sensor keys are the draw's own (the controller is
    told the drawn sensor).

    Raises:
        ConfigError: a factor range (``xLOW:HIGH``) of a key the box takes, or a friction key
            that is not a friction term's.
    """
    box: dict[str, Any] = {}
    uncovered: list[str] = []
    friction: dict[str, dict[str, float]] = {"viscous": {}, "coulomb": {}}
    for s in specs:
        path = s.path
        if path[0] == "plant" and len(path) == 2 and path[1] in _PLANT:
            key = _PLANT[path[1]]
        elif path[:2] == ["initial", "q0_offset"]:
            key = "q0_offset"
        elif path[0] == "disturbances" and len(path) == 3 and path[2] in friction:
            if check:
                _friction_term(base, path[1], s)
            key = path[2]
        else:
            if not path[0] == "sensor":
                uncovered.append(s.text())
            continue
        if s.factor:
            raise ConfigError(
                f"--derive-gains maps --vary {s.text()} onto [uncertainty] {key} only as an "
                "absolute range LOW:HIGH (not a factor xLOW:HIGH)"
            )
        if key == "q0_offset":
            box[key] = max(abs(s.low), abs(s.high))
        elif key in ("viscous", "coulomb"):
            friction[key][s.key] = max(s.high, 0.0)
        else:
            box[key] = [s.low, s.high]
    for key, terms in friction.items():
        if terms:
            box[key] = box.get(key, 0.0) + sum(terms.values())
    return box, uncovered


def _friction_base(base: dict[str, Any], specs: Sequence[VarySpec], key: str) -> float:
    """The friction the base keeps on the terms the sweep does not vary (their upper bound)."""
    varied = {s.key for s in specs}
    total = 0.0
    dist = base.get("disturbances") or []
    for i, t in enumerate([dist] if isinstance(dist, dict) else dist):
        if t.get("type") == "friction" and f"disturbances.{i}.{key}" not in varied:
            v = t.get(key, 0.0)
            total += float(max(v) if isinstance(v, list) else v)
    return total


def derive_base(
    scenario: Any, overrides: Any, specs: Sequence[VarySpec]
) -> tuple[Scenario, dict[str, Any]]:
    """The scenario built with the drawn box as its ``[uncertainty]`` table.

    Its ``"auto"`` gains (and a ``[robot] armature = "auto"``) are derived for the box. The
    friction the base keeps on the terms the sweep does not vary is read from the resolved
    ``[[disturbances]]`` of a first build (a ``urdf-friction`` term's values come from the
    URDF), then added.

    Args:
        scenario: built-in name or TOML path.
        overrides: the sweep's ``--set`` overrides.
        specs: the ``--vary`` specifications.

    Returns:
        ``(scenario, record)``: the built scenario, and what ``sweep.json`` records (the box,
        the keys it does not cover).

    Raises:
        ConfigError: the scenario has no ``"auto"`` gains, or a range cannot be mapped.
    """
    raw, label = load_config(scenario, overrides)
    if not needs_auto(raw):
        raise ConfigError(
            f"--derive-gains: {scenario} has no 'auto' gains ([observer] L, [controller] C, "
            '[surface] beta) to derive for the drawn box; set them to "auto" (--set '
            "'controller.C=\"auto\"') or drop --derive-gains"
        )
    cfg = copy.deepcopy(raw)
    box, uncovered = box_from_vary({}, specs, check=False)
    cfg["uncertainty"] = {**dict(cfg.get("uncertainty") or {}), **box}
    sc = build_scenario(cfg, label)
    box, uncovered = box_from_vary(sc.config, specs)
    if any(k in box for k in ("viscous", "coulomb")):
        for key in ("viscous", "coulomb"):
            if key in box:
                box[key] += _friction_base(sc.config, specs, key)
        cfg["uncertainty"] = {**dict(raw.get("uncertainty") or {}), **box}
        sc = build_scenario(cfg, label)
    return sc, {"derive": True, "uncertainty": cfg["uncertainty"], "uncovered": uncovered}
