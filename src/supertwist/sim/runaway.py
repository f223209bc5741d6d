"""A run in which the arm ran away from its reference: warned, or raised with ``strict``."""

from __future__ import annotations

import warnings

import numpy as np

from ..errors import RunawayWarning, SimulationError
from .result import SimResult

__all__ = ["RUNAWAY", "check_runaway"]

#: |q - q_des| beyond this on any joint is a runaway [rad]
RUNAWAY = 1.0


def check_runaway(result: SimResult, name: str, strict: bool) -> None:
    """Warn (or raise, with ``strict``) when a joint went more than RUNAWAY from its reference.

    Raises:
        SimulationError: with ``strict``; the whole result in ``exc.result``.
    """
    err = np.abs(result.error)
    if err.size == 0 or float(err.max()) <= RUNAWAY:
        return
    k, j = np.unravel_index(int(np.argmax(err >= RUNAWAY)), err.shape)
    names = result.meta.get("joint_names") or [str(i) for i in range(err.shape[1])]
    msg = (
        f"scenario {name!r}: the arm ran away: {names[j]} was {float(err[k, j]):.3g} rad from "
        f"its reference at t = {float(result.t[k]):.4g} s (max {float(err.max()):.3g} rad); "
        "the controller does not hold this plant: check its gains (supertwist check-gains) "
        "and the torque limits"
    )
    if strict:
        raise SimulationError(msg, time=float(result.t[k]), result=result)
    warnings.warn(msg, RunawayWarning, stacklevel=4)
