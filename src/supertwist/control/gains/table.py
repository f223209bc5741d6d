"""The ``[uncertainty]`` table: the box the ``"auto"`` gains and ``check-gains`` cover.

Every key is optional; what is not set defaults to what the scenario's own tables say of the
true plant (the design covers the plant it runs on), so a scenario without the table keeps
its design. :func:`uncertainty_from_config` turns the table into an
:class:`~supertwist.control.gains.derivation.Uncertainty` and :func:`resolved_table` into the
numbers the resolved ``scenario.toml`` records.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ...errors import ConfigError
from ...params import Param, Spec, Type, list_of, num
from .derivation import Uncertainty

if TYPE_CHECKING:
    from ...robot import Robot

__all__ = [
    "MOVED_KEYS",
    "PLANT_V_SMOOTH",
    "UNCERTAINTY_SPEC",
    "check_moved_keys",
    "resolved_table",
    "uncertainty_from_config",
]

#: the Coulomb smoothing of the Pinocchio plant's ``[plant] friction`` (``c tanh(v / v_s)``)
#: [rad/s], the default ``v_smooth`` of the box when the friction comes from there
PLANT_V_SMOOTH = 1e-2

_PAIR = Type(
    "[lo, hi] with 0 <= lo <= hi",
    lambda v: isinstance(v, list) and len(v) == 2 and all(num(0).accept(x) for x in v)
    and v[0] <= v[1],
)  # fmt: skip
_FACTOR_PAIR = Type(
    "[lo, hi] with 0 < lo <= hi",
    lambda v: isinstance(v, list) and len(v) == 2 and all(num(0, open_lo=True).accept(x)
                                                          for x in v) and v[0] <= v[1],
)  # fmt: skip
_REL = num(0, 1, open_hi=True)

#: ``[uncertainty]``: the box the derived gains and the gain check cover
UNCERTAINTY_SPEC = Spec(
    Param("mass", _REL | _FACTOR_PAIR, "each moving link's mass factor: e for [1 - e, 1 + e], "
          "or [lo, hi] (not set: what [plant] perturbs, max |mass_scale - 1| or relative)", "",
          None),
    Param("inertia", _REL | _FACTOR_PAIR, "each moving link's rotational-inertia factor, as "
          "mass (not set: max |inertia_scale - 1| or relative)", "", None),
    Param("payload", num(0) | _PAIR, "payload mass at the tool: m for [0, m], or [lo, hi] (not "
          "set: the [plant] payload's mass)", "kg", None),
    Param("armature", _PAIR | list_of(_PAIR), "rotor inertia of each joint: [lo, hi] for every "
          "joint or one pair per joint (not set: the [robot] armature, exactly)", "kg m^2",
          None),
    Param("viscous", num(0), "viscous friction of each joint, in [0, viscous] (not set: "
          "[plant] damping plus the friction disturbances')", "N m s/rad", None,
          per_joint=True),
    Param("coulomb", num(0), "Coulomb friction of each joint, in [0, coulomb] (not set: "
          "[plant] friction plus the friction disturbances')", "N m", None, per_joint=True),
    Param("v_smooth", num(0, open_lo=True), "speed scale of the Coulomb friction's tanh "
          "(not set: the friction disturbances' smallest, else the plant's 0.01)", "rad/s",
          None),
    Param("resolution", num(0), "the encoder quantum the controller is told (its health "
          "checks; not set: [sensor] resolution)", "rad", None),
    Param("noise_std", num(0), "the measurement noise the controller is told (not set: "
          "[sensor] noise_std)", "rad", None),
    Param("q0_offset", num(0), "the largest start offset |q0 - qd(0)| of each joint: beta and "
          "the start blend's bounds (not set: the scenario's own)", "rad", None,
          per_joint=True),
    doc="The uncertainty box that 'auto' gains and check-gains cover (docs/gains.md).",
)  # fmt: skip

#: keys of ``[gains]`` that moved, and where to
MOVED_KEYS = {
    "safety": "renamed to [gains] margin (the factor on the derived bounds, default 1.5)",
    "mass_uncertainty": "moved to [uncertainty] mass (e for [1 - e, 1 + e], or [lo, hi])",
    "inertia_uncertainty": "moved to [uncertainty] inertia (e for [1 - e, 1 + e], or [lo, hi])",
    "payload": "moved to [uncertainty] payload (m for [0, m], or [lo, hi] [kg])",
}


def check_moved_keys(gains: Any) -> None:
    """ConfigError naming the new place of a ``[gains]`` key that moved (:data:`MOVED_KEYS`)."""
    if not isinstance(gains, Mapping):
        return
    for key, where in MOVED_KEYS.items():
        if key in gains:
            raise ConfigError(f"gains.{key} was {where}: write it there")


def _spread(x: Any) -> float:
    if x is None:
        return 0.0
    vals = list(x.values()) if isinstance(x, Mapping) else np.atleast_1d(x).tolist()
    return float(max(abs(float(v) - 1.0) for v in vals)) if vals else 0.0


def _factor_range(value: Any, plant_scale: Any, relative: float) -> tuple[float, float]:
    if value is None:
        e = round(max(_spread(plant_scale), relative), 12)
        return 1.0 - e, 1.0 + e
    if isinstance(value, list):
        return float(value[0]), float(value[1])
    return 1.0 - float(value), 1.0 + float(value)


def _armature(value: Any, robot: Robot) -> np.ndarray | None:
    if value is None:
        return None
    n = robot.dof
    pairs = value if isinstance(value[0], list) else [value] * n
    if len(pairs) != n:
        raise ConfigError(
            f"uncertainty.armature has {len(pairs)} pairs; the robot has {n} joints (give one "
            "[lo, hi] for every joint, or one per joint)"
        )
    return np.array([[float(lo), float(hi)] for lo, hi in pairs])


def _friction(
    key: str, table: Mapping[str, Any], plant: Mapping[str, Any], terms: Sequence[Any], n: int
) -> np.ndarray:
    """``[uncertainty] viscous``/``coulomb``, or the plant's and the disturbances' sum."""

    def vec(x: Any) -> np.ndarray:
        return np.abs(np.broadcast_to(np.asarray(x, dtype=float), (n,))).copy()

    if table.get(key) is not None:
        return vec(table[key])
    out = vec(plant.get("damping" if key == "viscous" else "friction") or 0.0)
    for t in terms:
        if t.get("type") == "friction":
            out += vec(t.get(key, 0.0))
    return out


def uncertainty_from_config(
    cfg: Mapping[str, Any],
    robot: Robot,
    disturbances: Sequence[Mapping[str, Any]],
    torque_bound: np.ndarray,
    torque_rate_bound: np.ndarray,
    offset: np.ndarray,
) -> Uncertainty:
    """The box of a scenario: ``[uncertainty]``, its defaults from ``[plant]`` and the rest.

    Args:
        cfg: the scenario configuration.
        robot: the nominal robot (its joints).
        disturbances: the resolved ``[[disturbances]]`` tables (their friction terms).
        torque_bound: the other disturbances' ``|tau_d|`` bound [N m] (n,).
        torque_rate_bound: their ``|tau_d'|`` bound [N m/s] (n,).
        offset: the scenario's own start offset ``|q0 - qd(0)|`` [rad] (n,).

    Raises:
        ConfigError: an armature list of the wrong length.
    """
    n = robot.dof
    tab = dict(cfg.get("uncertainty") or {})
    plant = dict(cfg.get("plant") or {})
    rel = float(plant.get("relative") or 0.0)
    pay = tab.get("payload")
    if pay is None:
        p = plant.get("payload") or 0.0
        pay = [0.0, float(p[0] if isinstance(p, list | tuple) else p)]
    elif not isinstance(pay, list):
        pay = [0.0, float(pay)]
    fr = [t for t in disturbances if t.get("type") == "friction"]
    vs = tab.get("v_smooth")
    if vs is None:
        vs = min([float(t.get("v_smooth", 1e-3)) for t in fr] or [PLANT_V_SMOOTH])
    off = tab.get("q0_offset")
    return Uncertainty(
        torque_bound=torque_bound,
        torque_rate_bound=torque_rate_bound,
        mass_range=_factor_range(tab.get("mass"), plant.get("mass_scale"), rel),
        inertia_range=_factor_range(tab.get("inertia"), plant.get("inertia_scale"), rel),
        payload_range=(float(pay[0]), float(pay[1])),
        armature=_armature(tab.get("armature"), robot),
        viscous=_friction("viscous", tab, plant, fr, n),
        coulomb=_friction("coulomb", tab, plant, fr, n),
        v_smooth=float(vs),
        q0_offset=np.abs(
            np.broadcast_to(np.asarray(offset if off is None else off, float), (n,))
        ).copy(),  # fmt: skip
    )


def told_sensor(cfg: Mapping[str, Any]) -> tuple[float, float]:
    """(noise_std, resolution) [rad] of the sensor the controller is told of.

    Those of ``[uncertainty]`` where it sets them, else the ``[sensor]`` table's (0 when absent).
    """
    told = dict(cfg.get("sensor") or {})
    unc = cfg.get("uncertainty") or {}
    told.update({k: unc[k] for k in ("noise_std", "resolution") if unc.get(k) is not None})
    return float(told.get("noise_std", 0.0) or 0.0), float(told.get("resolution", 0.0) or 0.0)


def resolved_table(u: Uncertainty, cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The ``[uncertainty]`` table with every default written as the number it resolved to."""
    m, i, p = u.ranges()
    tab = dict(cfg.get("uncertainty") or {})
    out: dict[str, Any] = {"mass": list(m), "inertia": list(i), "payload": list(p)}
    if u.armature is not None:
        out["armature"] = [list(map(float, r)) for r in u.armature]
    out["viscous"] = [float(x) for x in np.atleast_1d(u.viscous if u.viscous is not None else 0)]
    out["coulomb"] = [float(x) for x in np.atleast_1d(u.coulomb if u.coulomb is not None else 0)]
    out["v_smooth"] = float(u.v_smooth)
    for key in ("resolution", "noise_std"):  # (not set: the [sensor]'s, whatever it is)
        if tab.get(key) is not None:
            out[key] = float(tab[key])
    if u.q0_offset is not None:
        out["q0_offset"] = [round(float(x), 12) for x in u.q0_offset]
    return out
