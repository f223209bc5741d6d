"""Scenarios: everything one closed-loop run needs, from a TOML file or a built-in name.

A scenario file has these tables (every key optional except ``[robot] source``; the defaults are
the paper's values)::

    name = "paper"                  duration = 10.0   control_period = 1e-4   plant_substeps = 1
    controller_type = "ntstc"
    [robot]        source = "paper_2dof"  gravity = 9.8  lock_joints = [..]  tip = ".."
    [plant]        mass_scale = 1.2  inertia_scale = ..  payload = 0.5  relative = 0.1  seed = 0
    [initial]      q0 = [0.3, 0.7]  v0 = [0, 0]  q0_offset = 0.05
                   (q0 may be "reference": the robot's posture, or "trajectory": qd(0); v0 may be
                   "trajectory": qd'(0); q0_offset [rad] is added to q0, scalar or per joint)
    [trajectory]   type = "sinusoid" ...  (see supertwist.sim.trajectories)
    [[disturbances]] type = "sinusoid" | "constant" | "friction" ...
    [sensor]       noise_std = 0  resolution = 0  seed = 0
    [observer]     type = "hosm"  L = 10  gains = "standard"
    [surface]      type = "nonsingular-terminal"  p = 5  q = 3  beta = 2.5
    [controller]   C = 5  compensation = true  saturate = true   (C may be a list, one per joint)
    [gains]        margin = 1.5  samples = 1000  per_joint_observer = false  ...
    [uncertainty]  mass = 0.2  payload = [0, 0.5]  armature = [0, 0.1]  coulomb = 0.5  ...
                   (the box "auto" gains cover; docs/gains.md)

``L = "auto"``, ``C = "auto"`` and ``beta = "auto"`` are derived from the model at build time
(:mod:`supertwist.control.gains`); the resolved configuration holds the numbers and
``[gains] derived`` the bounds they come from.

``--set table.key=value`` overrides any key (the value is parsed as TOML).
"""

from __future__ import annotations

# the logic lives in .config (TOML files, overrides, table checks) and .build (the Scenario)
from .build import Scenario, load_scenario
from .build import build_scenario as build_scenario
from .config import builtin_scenarios, parse_overrides

__all__ = ["Scenario", "builtin_scenarios", "load_scenario", "parse_overrides"]
