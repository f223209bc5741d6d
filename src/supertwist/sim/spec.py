"""What one closed-loop run needs, as plain data: the input type of :func:`~supertwist.simulate`.

A :class:`SimSpec` holds built objects (models, trajectory, disturbance, sensor, controller) and
the timing; :class:`~supertwist.Scenario` is one, built from a TOML file, and any code may build
one directly.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ..robot import Robot

__all__ = ["SimSpec"]


@dataclass(kw_only=True)
class SimSpec:
    """A closed-loop run: models, reference, disturbance, sensor, controller and timing.

    Attributes:
        name: what the run is called (in messages, meta.json).
        robot: nominal model, used by the controller and the observer.
        plant: the true (perturbed) plant.
        trajectory: ``trajectory(t) -> (qd, vd, ad)``, with ``sample(ts)``.
        disturbance: ``disturbance(t, q, v) -> tau_d`` [N m]; any callable may replace it.
        sensor: the position sensor model.
        q0: initial joint positions [rad].
        v0: initial joint velocities [rad/s].
        duration: run length [s].
        control_period: controller and observer period [s].
        plant_substeps: RK4 steps of the plant per control period.
        controller: the controller (with its observer) that :func:`~supertwist.simulate` runs.
        robot_spec: how to rebuild :attr:`robot` (recorded in the result's meta.json).
        record_every: :func:`~supertwist.simulate` records one period in this many.
        plant_config: the plant engine and its joint model (the ``[plant]`` keys of
            :mod:`supertwist.sim.plants`: ``engine``, ``damping``, ``stops``, ...; empty: the
            Pinocchio RK4 plant with stops).
    """

    name: str
    robot: Robot
    plant: Robot
    trajectory: Any
    disturbance: Any
    sensor: Any
    q0: np.ndarray
    v0: np.ndarray
    duration: float
    control_period: float
    plant_substeps: int = 1
    controller: Any = None
    robot_spec: dict[str, Any] = field(default_factory=dict)
    record_every: int = 1
    plant_config: dict[str, Any] = field(default_factory=dict)
