"""Can the true plant follow the trajectory within its effort limits? Checked before a run."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..dynamics import Dynamics

if TYPE_CHECKING:
    from .spec import SimSpec

__all__ = ["required_torque", "torque_shortfalls"]


def required_torque(scenario: SimSpec, samples: int = 100) -> np.ndarray:
    """Max over the trajectory of ``|M q_d'' + C q_d' + G - tau_d|`` on the true plant [N m].

    The inverse dynamics of the true (perturbed) plant along ``(qd, vd, ad)`` at ``samples``
    times, with the scenario's disturbance at the desired state; per joint.
    """
    sc = scenario
    ts = np.linspace(0.0, float(sc.duration), samples)
    Qd, Vd, Ad = (np.ascontiguousarray(x, dtype=float) for x in sc.trajectory.sample(ts))
    need = np.zeros(sc.plant.dof)
    dyn = Dynamics(sc.plant)
    for k in range(samples):
        tau = dyn.rnea(Qd[k], Vd[k], Ad[k])
        tau = tau - np.asarray(sc.disturbance(float(ts[k]), Qd[k], Vd[k]), dtype=float)
        need = np.maximum(need, np.abs(tau))
    return need


def torque_shortfalls(scenario: SimSpec, samples: int = 100) -> list[str]:
    """The joints whose required torque exceeds the effort limit, as sentences (empty: feasible)."""
    need = required_torque(scenario, samples)
    lim = scenario.plant.effort_limits
    names = scenario.plant.joint_names
    return [
        f"{names[j]} needs {need[j]:.3g} N m on the true plant, beyond its {lim[j]:.3g} N m limit"
        for j in range(len(need))
        if np.isfinite(lim[j]) and need[j] > lim[j]
    ]
