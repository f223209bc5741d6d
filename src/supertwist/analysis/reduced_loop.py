"""A control law on the scalar reduced loop: phase portraits, convergence, limit cycles.

Computed torque with the exact nominal model reduces each joint to a double integrator,

.. code-block:: text

    e'' = u + delta(t),     delta = A sin(w t)

with the control ``u`` held over each period ``dt`` (zero-order hold) and the true velocity.
:func:`reduced_loop` integrates it exactly between samples (no integration error) with the
surface and law kernels of a :class:`~supertwist.ComputedTorqueController`, the same compiled
source as the controller's own period, for many starts ``(e0, ev0)`` at once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .._jit import compose
from ..errors import ConfigError
from ..sim.result import available_memory

if TYPE_CHECKING:
    from ..control.computed_torque import ComputedTorqueController

__all__ = ["ReducedLoopResult", "reduced_loop", "start_grid"]

_SIG = (
    "(float64[::1], float64[::1], float64[:, ::1], float64[:, ::1], float64[:, ::1],"
    " float64[:, ::1], float64, int64, float64, float64, int64, int64, float64[:, ::1],"
    " float64[:, ::1], float64[::1], float64[::1])"
)


def _build(surface: Any, advance: Any, law: Any) -> Any:
    def run(
        E: np.ndarray,
        EV: np.ndarray,
        X: np.ndarray,
        XS: np.ndarray,
        PS: np.ndarray,
        PL: np.ndarray,
        dt: float,
        steps: int,
        A: float,
        w: float,
        every: int,
        k_late: int,
        TE: np.ndarray,
        TV_: np.ndarray,
        tv: np.ndarray,
        emax: np.ndarray,
    ) -> None:
        m = E.shape[0]
        u_prev = np.zeros(m)
        for k in range(steps + 1):
            t = k * dt
            h = dt if k > 0 else 0.0
            c1 = (math.cos(w * t) - math.cos(w * (t + dt))) / w
            c2 = dt * math.cos(w * t) / w + (math.sin(w * t) - math.sin(w * (t + dt))) / (w * w)
            for j in range(m):
                e, ev = E[j], EV[j]
                advance(e, ev, PS, j, XS, h)
                s, ds, drift = surface(e, ev, PS, j, XS)
                u, _ = law(X, j, e, ev, s, ds, drift, 0.0, h, False, PL)
                if k >= k_late:
                    if k > k_late:
                        tv[j] += abs(u - u_prev[j])
                    emax[j] = max(emax[j], abs(e))
                u_prev[j] = u
                if k % every == 0:
                    TE[k // every, j] = e
                    TV_[k // every, j] = ev
                E[j] = e + ev * dt + 0.5 * u * dt * dt + A * c2
                EV[j] = ev + u * dt + A * c1

    return run


@dataclass
class ReducedLoopResult:
    """The runs of :func:`reduced_loop`, one column per start.

    Attributes:
        starts: (m, 2) initial (e0, ev0) [rad, rad/s].
        t: record times [s].
        e: (len(t), m) position errors [rad].
        ev: (len(t), m) velocity errors [rad/s].
        max_error_late: ``max |e|`` over the second half of the run, per start [rad].
        control_tv: total variation of u over the second half, per start [rad/s^2].
        amplitude_last: ``max |e|`` over the last ``window`` seconds [rad].
        amplitude_before: ``max |e|`` over the ``window`` seconds before those [rad].
        limit_cycle: per start, True when the motion neither decays nor stays below ``tol``
            (``amplitude_last > tol`` and ``> 0.5 amplitude_before``).
        label: what ran (law and parameters).
    """

    starts: np.ndarray
    t: np.ndarray
    e: np.ndarray
    ev: np.ndarray
    max_error_late: np.ndarray
    control_tv: np.ndarray
    amplitude_last: np.ndarray
    amplitude_before: np.ndarray
    limit_cycle: np.ndarray
    label: str = ""


def start_grid(
    e_range: tuple[float, float] = (-0.5, 0.5),
    ev_range: tuple[float, float] = (-2.0, 2.0),
    shape: tuple[int, int] = (11, 11),
) -> np.ndarray:
    """A grid of starts (e0, ev0), shape (shape[0] * shape[1], 2)."""
    e0 = np.linspace(*e_range, shape[0])
    ev0 = np.linspace(*ev_range, shape[1])
    E, EV = np.meshgrid(e0, ev0, indexing="ij")
    return np.column_stack([E.ravel(), EV.ravel()])


def _column(P: np.ndarray, m: int, joint: int = 0) -> np.ndarray:
    """Joint ``joint``'s constants for m starts."""
    return np.ascontiguousarray(np.repeat(P[:, joint : joint + 1], m, axis=1))


def reduced_loop(
    controller: ComputedTorqueController,
    starts: Any,
    *,
    dt: float = 1e-4,
    duration: float = 10.0,
    amplitude: float = 0.5,
    frequency: float = 2.0,
    record_dt: float = 1e-3,
    window: float = 2.0,
    tol: float = 1e-6,
    joint: int = 0,
) -> ReducedLoopResult:
    """Run the controller's law (one joint's constants) on ``e'' = u + A sin(w t)`` from each start.

    Args:
        controller: a computed-torque controller (its surface and law; not its observer).
        starts: (m, 2) initial (e0 [rad], ev0 [rad/s]).
        dt: control period [s] (the zero-order hold).
        duration: run length [s].
        amplitude: A [rad/s^2] of the disturbance.
        frequency: w [rad/s] of the disturbance (> 0).
        record_dt: spacing of the recorded trajectories [s].
        window: the window [s] of the limit-cycle test.
        tol: below this ``max |e|`` [rad] a start counts as converged.
        joint: whose constants (gains, surface) the law uses.

    Returns:
        A :class:`ReducedLoopResult`.

    Raises:
        ConfigError: a time or rate that is not a finite number > 0, ``duration < dt``, or a
            recording larger than 80 % of the available memory.
    """
    times = {"dt": dt, "duration": duration, "record_dt": record_dt, "window": window,
             "frequency": frequency}  # fmt: skip
    for name, value in times.items():
        if isinstance(value, bool) or not (isinstance(value, int | float) and value > 0
                                           and math.isfinite(value)):  # fmt: skip
            raise ConfigError(f"reduced loop: {name} must be a finite number > 0, got {value!r}")
    if duration < dt:
        raise ConfigError(f"reduced loop: duration {duration} s is shorter than dt {dt} s")
    S = np.ascontiguousarray(np.asarray(starts, dtype=float).reshape(-1, 2))
    m = S.shape[0]
    steps = int(round(duration / dt))
    every = max(1, int(round(record_dt / dt)))
    need = 2 * 8 * (steps // every + 1) * m
    if need > 0.8 * available_memory():
        raise ConfigError(
            f"reduced loop: recording {m} starts over {duration:g} s needs {need / 2**30:.3g} "
            "GiB, more than 80 % of the available memory: shorten the duration or take fewer "
            "starts"
        )
    E, EV = S[:, 0].copy(), S[:, 1].copy()
    X = np.zeros((controller.X.shape[0], m))
    XS = controller.surface.initial_state(m)
    PS = _column(controller.PS, m, joint)
    PL = _column(controller.PL, m, joint)
    rows = steps // every + 1
    TE, TEV = np.zeros((rows, m)), np.zeros((rows, m))
    tv, emax = np.zeros(m), np.zeros(m)
    surf = controller.surface
    kern = compose(
        _build, surf.kernel_function(), surf.advance_function(), controller.law_kernel()
    ).entry(_SIG)
    kern(E, EV, X, XS, PS, PL, float(dt), steps, float(amplitude), float(frequency), every,
         steps // 2, TE, TEV, tv, emax)  # fmt: skip
    t = np.arange(rows) * every * dt
    last = t >= t[-1] - window
    before = (t >= t[-1] - 2 * window) & ~last
    a_last = np.abs(TE[last]).max(axis=0)
    a_before = np.abs(TE[before]).max(axis=0) if before.any() else a_last
    cycle = (a_last > tol) & (a_last > 0.5 * a_before)
    return ReducedLoopResult(
        starts=S, t=t, e=TE, ev=TEV, max_error_late=emax, control_tv=tv,
        amplitude_last=a_last, amplitude_before=a_before, limit_cycle=cycle,
        label=getattr(controller, "name", type(controller).__name__),
    )  # fmt: skip
