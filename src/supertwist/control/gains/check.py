"""``supertwist check-gains``: each stability condition of a scenario's gains, with PASS/FAIL.

The conditions, for the gains the scenario builds and the bounds its design assumes
(:func:`~supertwist.control.gains.derivation.derive_gains` with margin 1: ``|d'|`` over the
``[uncertainty]`` box along the trajectory, and along the start blend from the offset's
corners when the controller blends, divided by the smallest input gain ``b_min``):

* the observer's bound covers the disturbance: ``L_j >= |d_j'| / b_min``;
* the observer's sampling error at the period: ``a3_j dt^2 <= sampling_tolerance``;
* the observer is faster than the controller: ``L_j >= C_j`` (``C_j = k2_j / 1.1``);
* the super-twisting gains: ``k2_j >= 1.1 |d_j'| / b_min`` and ``k1_j >= 1.5 sqrt(|d_j'| /
  b_min)`` (Levant's choice for the bound ``|d'| / b_min``);
* the controller's sampling error at the period: ``k2_j dt^2 <= sampling_tolerance``;
* torque feasibility: the torque the trajectory (and the start blend) needs over the box,
  friction and the disturbance at their bounds, within the effort limits.

Each row reports the worst joint and, for a bound of the box, the corner that binds there:
the phase (trajectory or blend, and the blend's start offset), the time and each uncertain
parameter's value (the bounds are exact at that corner: docs/gains.md). Conditions that do not
apply to the scenario's observer or law (not a second-order differentiator, not
super-twisting) are left out, and the report says so.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from ..reference import BlendedReference
from .auto import blend_time, design_bounds
from .bounds import offset_corners
from .derivation import SAMPLING_TOLERANCE, Uncertainty, torque_over_box

if TYPE_CHECKING:
    from ...robot import Robot


class Scenario(Protocol):
    """What the check reads of a built scenario (a :class:`~supertwist.Scenario` has it)."""

    name: str
    config: dict[str, Any]
    robot: Robot
    trajectory: Any
    duration: float
    control_period: float
    controller: Any


__all__ = ["GainCondition", "GainReport", "check_gains"]


@dataclass(frozen=True)
class GainCondition:
    """One condition: ``value relation bound`` at the worst joint.

    Attributes:
        name: what is checked.
        value: its value at the worst joint.
        relation: ``">="`` or ``"<="``.
        bound: what it must reach.
        unit: the unit of value and bound.
        joint: the worst joint's name ("" for the whole arm).
        passed: whether it holds at every joint.
        corner: where the bound binds at the worst joint (phase, time [s], start offset of a
            blend, the box's corner), or None.
    """

    name: str
    value: float
    relation: str
    bound: float
    unit: str
    joint: str
    passed: bool
    corner: dict[str, Any] | None = None


@dataclass
class GainReport:
    """The result of :func:`check_gains`."""

    scenario: str
    control_period: float
    conditions: list[GainCondition]
    notes: list[str] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        """Every condition holds."""
        return all(c.passed for c in self.conditions)

    def lines(self) -> list[str]:
        """The report as text lines (one per condition)."""
        out = [f"gains of {self.scenario} at control period {self.control_period:g} s:"]
        for c in self.conditions:
            where = f" ({c.joint})" if c.joint else ""
            out.append(
                f"  [{'PASS' if c.passed else 'FAIL'}] {c.name:52s} {c.value:10.3e} {c.relation} "
                f"{c.bound:.3e} {c.unit}{where}"
            )
            if c.corner:
                out.append(f"         binding corner: {_corner_text(c.corner)}")
        out += [f"  note: {n}" for n in self.notes]
        out.append("all conditions hold" if self.passed else "SOME CONDITIONS FAIL")
        return out

    def to_dict(self) -> dict[str, Any]:
        """Plain data (for JSON)."""
        return {
            "scenario": self.scenario,
            "control_period": self.control_period,
            "passed": self.passed,
            "conditions": [c.__dict__.copy() for c in self.conditions],
            "notes": list(self.notes),
        }


def _row(name: str, value: np.ndarray, relation: str, bound: np.ndarray, unit: str,
         joints: list[str], corners: list[Any] | None = None) -> GainCondition:  # fmt: skip
    """The condition at the joint where ``value`` is furthest from ``bound`` (and its corner)."""
    value, bound = np.broadcast_arrays(np.asarray(value, float), np.asarray(bound, float))
    margin = value - bound if relation == ">=" else bound - value
    scale = np.maximum(np.abs(bound), 1e-300)
    j = int(np.argmin(margin / scale))
    return GainCondition(
        name, float(value[j]), relation, float(bound[j]), unit,
        joints[j] if len(joints) > 1 else "", bool(np.all(margin >= 0)),
        None if corners is None else corners[j],
    )  # fmt: skip


def check_gains(scenario: Scenario, samples: int = 200) -> GainReport:
    """Check the stability conditions of a scenario's gains (module docstring).

    Args:
        scenario: a built scenario (its controller as it would run).
        samples: trajectory samples for the coupling and the torque conditions.
    """
    sc = scenario
    cfg = copy.deepcopy(sc.config)
    gains = dict(cfg.get("gains", {}))
    tol = float(gains.get("sampling_tolerance", SAMPLING_TOLERANCE))
    cfg["gains"] = {**{k: v for k, v in gains.items() if k != "derived"}, "margin": 1.0}
    need, _, box = design_bounds(cfg, sc.robot, sc.trajectory, sc.duration, cfg["disturbances"])
    c_req = need.C  # |d'| / b_min per joint (margin 1, floored at min_bound)
    dd_corner = need.corners.get("d_dot")
    h, joints, n = sc.control_period, sc.robot.joint_names, sc.robot.dof
    rep = GainReport(sc.name, h, [])
    ctrl = sc.controller
    obs: Any = getattr(ctrl, "observer", None)
    stc = getattr(ctrl, "stc", None)
    C = None if stc is None else np.asarray(stc.k2, float) / 1.1
    a3 = getattr(obs, "a3", None)
    if a3 is not None:
        l3 = float(obs.lambdas[2]) if getattr(obs, "gains", "") == "standard" else 1.1
        a3 = np.broadcast_to(np.asarray(a3, float), (n,))
        L = a3 / l3
        rep.conditions += [
            _row("observer bound L >= |d'|/b_min", L, ">=", c_req, "rad/s^3", joints, dd_corner),
            _row(
                "observer sampling error a3 dt^2 <= tolerance",
                a3 * h * h,
                "<=",
                np.full(n, tol),
                "rad",
                joints,
            ),  # fmt: skip
        ]
        if C is not None:
            rep.conditions.append(
                _row("observer faster than controller: L >= C", L, ">=", C, "rad/s^3", joints)
            )
    else:
        rep.notes.append(f"observer {type(obs).__name__}: its conditions are not checked here")
    if stc is not None:
        k1, k2 = np.asarray(stc.k1, float), np.asarray(stc.k2, float)
        rep.conditions += [
            _row(
                "super-twisting k2 >= 1.1 |d'|/b_min",
                k2,
                ">=",
                1.1 * c_req,
                "rad/s^3",
                joints,
                dd_corner,
            ),
            _row(
                "super-twisting k1 >= 1.5 sqrt(|d'|/b_min)",
                k1,
                ">=",
                1.5 * np.sqrt(c_req),
                "rad/s^2",
                joints,
                dd_corner,
            ),  # fmt: skip
            _row(
                "controller sampling error k2 dt^2 <= tolerance",
                k2 * h * h,
                "<=",
                np.full(n, tol),
                "rad",
                joints,
            ),  # fmt: skip
        ]
    else:
        rep.notes.append(
            f"{type(ctrl).__name__} is not a super-twisting law: its gains are not checked"
        )
    rep.conditions += _plant_rows(sc, box, cfg, samples)
    rep.notes += _box_notes(sc, cfg, need, box, stc)
    return rep


def _plant_rows(
    sc: Scenario, box: Uncertainty, cfg: dict[str, Any], samples: int
) -> list[GainCondition]:
    """The torque-feasibility condition over the box, along the trajectory and the blends."""
    ts = np.linspace(0.0, float(sc.duration), samples)
    refs: list[tuple[Any, np.ndarray, dict[str, Any]]] = [(sc.trajectory, ts, {})]
    T = blend_time(cfg)
    span = min(T, float(sc.duration))  # (a blend longer than the run: its part in the run)
    if T > 0 and box.q0_offset is not None and np.any(box.q0_offset > 0):
        qd0 = sc.trajectory.sample(np.zeros(1))[0][0]
        tb = np.linspace(0.0, span, max(20, int(np.ceil(samples * span / float(sc.duration)))))
        how = str(cfg["gains"].get("offset_corners", "patterns"))
        for o in offset_corners(box.q0_offset, how):
            refs.append((BlendedReference(sc.trajectory, qd0 + o, T), tb,
                         {"phase": "blend", "offset": [float(x) for x in o]}))  # fmt: skip
    joints, n = sc.robot.joint_names, sc.robot.dof
    torque = np.full(n, -1.0)
    corners: list[Any] = [None] * n
    for ref, times, phase in refs:
        Q, V, A = (np.ascontiguousarray(x, dtype=float) for x in ref.sample(times))
        worst, cs = torque_over_box(sc.robot, box, Q, V, A)
        for j in range(n):
            k = cs[j]["sample"]
            if worst[k, j] > torque[j]:
                torque[j] = worst[k, j]
                corners[j] = {"phase": phase.get("phase", "trajectory"), "t": float(times[k]),
                              "box": cs[j]["box"], **{k: v for k, v in phase.items()
                                                      if k == "offset"}}  # fmt: skip
    lim = np.where(np.isfinite(sc.robot.effort_limits), sc.robot.effort_limits, np.inf)
    return [
        _row("torque over the box <= effort limit", torque, "<=", lim, "N m", joints, corners),
    ]


def _box_notes(sc: Scenario, cfg: dict[str, Any], need: Any, box: Uncertainty,
               stc: Any) -> list[str]:  # fmt: skip
    """What the box's bounds do not cover, and the input gain and the reach they imply."""
    notes = [f"b_min = {need.input_gain_min:.3g} at the heaviest corner of the box (every mass, "
             "inertia, payload and rotor inertia at its upper end)"]  # fmt: skip
    if blend_time(cfg) <= 0:
        notes.append("no reference blend (blend_time = 0): the reaching "
                     "phase from the start offset is not covered by these bounds")  # fmt: skip
    friction = any(np.any(np.asarray(x) > 0) for x in (box.viscous, box.coulomb) if x is not None)
    if friction and not bool(cfg["gains"].get("friction_rate", False)):
        notes.append("the friction's derivative is not in |d'| ([gains] friction_rate = false): "
                     "its |d| is in the torque row and in the reach below")  # fmt: skip
    if stc is not None:
        k2 = np.broadcast_to(np.asarray(stc.k2, float), (sc.robot.dof,))
        reach = need.d_max / (need.input_gain_min * k2)
        j = int(np.argmax(reach))
        notes.append(
            f"the super-twisting integrator reaches |d|/b_min in {reach[j]:.3g} s at "
            f"most ({sc.robot.joint_names[j]}: |d| <= {need.d_max[j]:.3g} rad/s^2)"
        )
    return notes


def _corner_text(c: dict[str, Any] | None) -> str:
    """One line of a binding corner (the phase, the time, the box's values)."""
    if not c:
        return ""
    units = {"payload": "kg", "armature": "kg m^2", "viscous": "N m s/rad", "coulomb": "N m"}
    parts = [f"{c.get('phase', 'trajectory')} t = {c['t']:.3g} s" if "t" in c else
             str(c.get("phase", "trajectory"))]  # fmt: skip
    if "offset" in c:
        parts.append("start offset [" + ", ".join(f"{x:+.3g}" for x in c["offset"]) + "] rad")
    for group, val in c.get("box", {}).items():
        unit = f" {units[group]}" if group in units else ""
        if isinstance(val, list):
            parts.append(f"{group} [" + ", ".join(f"{x:.3g}" for x in val) + f"]{unit}")
        else:
            parts.append(f"{group} {val:.3g}{unit}")
    return "; ".join(parts)
