"""A controller designed for a robot, a trajectory and what is known of the true arm.

:func:`design_controller` is the library form of a scenario's ``"auto"`` gains: the NTSTC with
its HOSM observer, the bounds ``C`` (per joint) and ``L`` derived over the uncertainty box along
the trajectory (and along the reference blend from the start offset's corners), ``beta`` from
the trajectory's speed scale, the gains checked against the control period, and the reference
blend on. It refuses, with the reason, gains that the period cannot carry.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ConfigError
from ..observers.hosm import HOSMObserver
from .gains.derivation import (
    MARGIN,
    SAMPLING_TOLERANCE,
    Uncertainty,
    derive_gains,
    largest_period,
    sampling_error,
    surface_beta,
)
from .laws.ntstc import NTSTController
from .surfaces import NonsingularTerminalSurface

if TYPE_CHECKING:
    from ..robot import Robot

__all__ = ["design_controller"]


def design_controller(
    robot: Robot,
    dt: float,
    trajectory: Any,
    uncertainty: Uncertainty | None = None,
    *,
    duration: float,
    margin: float = MARGIN,
    blend_time: float = 1.0,
    p: int = 5,
    q: int = 3,
    sampling_tolerance: float = SAMPLING_TOLERANCE,
) -> NTSTController:
    """The NTSTC and its HOSM observer, with gains derived for ``robot`` over a box.

    Args:
        robot: the nominal model (with its nominal rotor inertia: :meth:`Robot.with_armature`).
        dt: the control period [s].
        trajectory: the reference (``sample(ts) -> (Q, V, A)``, e.g. :class:`~supertwist.Sinusoid`).
        uncertainty: what is known of the true arm and the disturbance (default: the nominal
            model exactly, no disturbance; the gains then only have their floor).
        duration: the time span of the trajectory to design for [s].
        margin: factor on the derived bounds (>= 1).
        blend_time: the controller's reference blend from the measured start [s] (0: none);
            the bounds follow it from the corners of ``uncertainty.q0_offset``.
        p: surface exponent numerator (odd).
        q: surface exponent denominator (odd), 1 < p/q < 2.
        sampling_tolerance: the largest sampling error ``1.1 max(C, L) dt^2`` accepted [rad].

    Returns:
        The controller (one observer bound per joint, no disturbance compensation, torques
        saturated at the URDF's effort limits); call ``reset`` before its first ``update``.

    Raises:
        ConfigError: invalid arguments, or gains whose sampling error at ``dt`` exceeds the
            tolerance (the message names the joint and the largest usable period).
    """
    dt, blend_time = float(dt), float(blend_time)
    if not (np.isfinite(dt) and dt > 0):
        raise ConfigError(f"dt must be a finite period > 0 [s], got {dt}")
    if not (np.isfinite(blend_time) and blend_time >= 0):
        raise ConfigError(f"blend_time must be finite and >= 0 [s], got {blend_time}")
    box = Uncertainty() if uncertainty is None else uncertainty
    g = derive_gains(robot, trajectory, duration, box, margin=margin, blend_time=blend_time)
    C = np.asarray(g.C, dtype=float)
    err = sampling_error(C, C, dt)
    if float(err.max()) > sampling_tolerance:
        j = int(np.argmax(err))
        raise ConfigError(
            f"the derived gains are not valid at dt = {dt:g} s: the sampling error 1.1 C dt^2 "
            f"reaches {err[j]:.3g} rad on {robot.joint_names[j]} (C = {C[j]:.4g} rad/s^3), "
            f"beyond sampling_tolerance = {sampling_tolerance:g} rad. The largest usable period "
            f"is {largest_period(C, C, sampling_tolerance):.3g} s: shorten dt, or assume less "
            "uncertainty"
        )
    offset = 0.0 if box.q0_offset is None else float(np.max(np.abs(box.q0_offset)))
    beta = surface_beta(trajectory, duration, p, q, e_ref=offset)
    obs = HOSMObserver(robot, dt=dt, L=C)
    surface = NonsingularTerminalSurface(beta=beta, p=p, q=q)
    ctrl = NTSTController(robot, dt, obs, surface, C=C, compensation=False)
    ctrl.blend.time = blend_time
    return ctrl
