"""Torque saturation at the effort limits, with the flags that drive anti-windup.

Also the layout of a controller's output matrix ``out`` (rows :data:`Q_HAT` .. :data:`HI`,
one column per joint), which the period and saturation kernels write. Its first
:data:`NSIGNALS` rows (q_hat, v_hat, d_hat, s, tau) are what :meth:`Controller.signals`
returns.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import jitable, kernel

__all__ = [
    "CBITS",
    "CCOUNT",
    "CSTATE",
    "CAUSE",
    "D_HAT",
    "FCOUNT",
    "FLAGS",
    "HI",
    "HOLD",
    "INNOV",
    "IVAR",
    "LAST_D",
    "LAST_P",
    "LAST_V",
    "LAST_W",
    "LO",
    "NROWS",
    "NQ",
    "NSIGNALS",
    "QEFF",
    "QREF",
    "Q_HAT",
    "RIDE",
    "RSINCE",
    "S",
    "SH_P",
    "SH_V",
    "STAGE",
    "TAU",
    "TRACKED",
    "U",
    "VREF",
    "V_HAT",
    "Y_ACC",
    "Y_LAST",
    "Y_USED",
    "clip_torque",
    "saturate",
]

#: rows of a controller's output matrix: the estimates (q_hat, v_hat, d_hat), the sliding
#: variable, the torque, the acceleration u, the hold (saturated) flag, the torque limits, and
#: the health rows (supertwist.control.health): the measurement the law used, the innovation
#: |y - q_hat|, the flags, the periods riding on the prediction (RIDE, also FCOUNT), the last
#: raw sample, the last accepted one, the periods it has repeated, the reference when it last
#: changed, the learned quantum and innovation variance, the re-acquisition stage, the flags
#: that started the ride, the plant condition's count, state (1: in it) and flags, 1 once the
#: joint has tracked within the windup guard since the reset, the time since its last
#: restart beyond the guard [s]; the estimates (position, velocity, disturbance) and the law's
#: integrator at the last fresh sample, and the shadow: that position and velocity carried on
#: the model while the sample repeats (supertwist.control.health.kernel.rewind), and the
#: reference velocity when the sample last changed
Q_HAT, V_HAT, D_HAT, S, TAU, U, HOLD, LO, HI, Y_USED, INNOV, FLAGS, RIDE, Y_LAST = range(14)
Y_ACC, NQ, QREF, QEFF, IVAR, STAGE, CAUSE, CCOUNT, CSTATE, CBITS, TRACKED = range(14, 25)
RSINCE = 25
LAST_P, LAST_V, LAST_D, LAST_W, SH_P, SH_V, VREF = range(26, 33)
#: the ride's length (the name of earlier releases: consecutive faulty periods)
FCOUNT = RIDE
NROWS = 33
#: the first rows, the signals a simulation records: q_hat, v_hat, d_hat, s, tau
NSIGNALS = 5


@jitable
def clip_torque(x: float, lo: float, hi: float) -> tuple[float, bool]:
    """(x clipped to [lo, hi], whether it was clipped); NaN passes through."""
    y = min(max(x, lo), hi) if x == x else x
    return y, y != x


@kernel
def saturate(tau: np.ndarray, out: np.ndarray) -> bool:
    """Clip ``tau`` (in place) into row TAU of ``out`` with rows LO, HI; flags in row HOLD.

    Returns:
        Whether every saturated torque is finite.
    """
    ok = True
    for j in range(tau.shape[0]):
        y, sat = clip_torque(tau[j], out[LO, j], out[HI, j])
        tau[j] = y
        out[TAU, j] = y
        out[HOLD, j] = 1.0 if sat else 0.0
        if not math.isfinite(y):
            ok = False
    return ok


#: the argument types of :func:`saturate` (called through its compiled entry point)
SATURATE_SIG = "(float64[:], float64[:, ::1])"
