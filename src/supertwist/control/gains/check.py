"""``supertwist check-gains``: each stability condition of a scenario's gains, with PASS/FAIL.

The conditions, for the gains the scenario builds and the bounds its design assumes
(:func:`~supertwist.control.gains.derivation.derive_gains` with safety 1: ``|d'|`` along the
trajectory over the uncertainty box, divided by the smallest input gain ``b_min``):

* the observer's bound covers the disturbance: ``L_j >= |d_j'| / b_min``;
* the observer's sampling error at the period: ``a3_j dt^2 <= sampling_tolerance``;
* the observer is faster than the controller: ``L_j >= C_j`` (``C_j = k2_j / 1.1``);
* the super-twisting gains: ``k2_j >= 1.1 |d_j'| / b_min`` and ``k1_j >= 1.5 sqrt(|d_j'| /
  b_min)`` (Levant's choice for the bound ``|d'| / b_min``);
* the controller's sampling error at the period: ``k2_j dt^2 <= sampling_tolerance``;
* torque feasibility: the torque the trajectory needs over the uncertainty box, with the
  disturbance at its bound, within the effort limits.

Each row reports the worst joint. Conditions that do not apply to the scenario's observer or
law (not a second-order differentiator, not super-twisting) are left out, and the report says so.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from .auto import design_bounds
from .derivation import (
    SAMPLING_TOLERANCE,
    Uncertainty,
    box_torque,
)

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
    """

    name: str
    value: float
    relation: str
    bound: float
    unit: str
    joint: str
    passed: bool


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
         joints: list[str]) -> GainCondition:  # fmt: skip
    """The condition at the joint where ``value`` is furthest from ``bound``."""
    value, bound = np.broadcast_arrays(np.asarray(value, float), np.asarray(bound, float))
    margin = value - bound if relation == ">=" else bound - value
    scale = np.maximum(np.abs(bound), 1e-300)
    j = int(np.argmin(margin / scale))
    return GainCondition(
        name, float(value[j]), relation, float(bound[j]), unit,
        joints[j] if len(joints) > 1 else "", bool(np.all(margin >= 0)),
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
    cfg["gains"] = {**{k: v for k, v in gains.items() if k != "derived"}, "safety": 1.0}
    need, _, mags = design_bounds(cfg, sc.robot, sc.trajectory, sc.duration, cfg["disturbances"])
    c_req = need.C  # |d'| / b_min per joint (safety 1, floored at min_bound)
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
            _row("observer bound L >= |d'|/b_min", L, ">=", c_req, "rad/s^3", joints),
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
                "super-twisting k2 >= 1.1 |d'|/b_min", k2, ">=", 1.1 * c_req, "rad/s^3", joints
            ),  # fmt: skip
            _row(
                "super-twisting k1 >= 1.5 sqrt(|d'|/b_min)",
                k1,
                ">=",
                1.5 * np.sqrt(c_req),
                "rad/s^2",
                joints,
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
    rep.conditions += _plant_rows(sc, mags, need.extra, samples)
    return rep


def _plant_rows(
    sc: Scenario, mags: dict[str, float], extra: dict[str, Any], samples: int
) -> list[GainCondition]:
    """The torque-feasibility condition over the uncertainty box."""
    unc = Uncertainty(
        mass_uncertainty=mags["mass_uncertainty"],
        inertia_uncertainty=mags["inertia_uncertainty"],
        payload=mags["payload"],
        torque_bound=np.asarray(extra["torque_bound"], float),
    )
    ts = np.linspace(0.0, float(sc.duration), samples)
    Q, V, A = (np.ascontiguousarray(x, dtype=float) for x in sc.trajectory.sample(ts))
    joints = sc.robot.joint_names
    torque = box_torque(sc.robot, unc, Q, V, A).max(axis=0)
    lim = np.where(np.isfinite(sc.robot.effort_limits), sc.robot.effort_limits, np.inf)
    return [
        _row("torque over the box <= effort limit", torque, "<=", lim, "N m", joints),
    ]
