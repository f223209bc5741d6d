"""The health checks of one joint in one period: scalar functions the period kernel calls.

Per joint j, in the order :func:`~supertwist.control.period.period_kernel` calls them:

1. :func:`sample_fault`, before the observer's step: is the raw sample a sensor fault (non-finite,
   absurd, stale)? It also keeps the sample's history (the last raw sample, how many periods it
   has repeated, the reference when it last changed, the smallest step seen: the learned
   quantum), and :func:`shadow` carries the estimates of the last fresh sample on the model
   while the sample repeats;
2. the observer's step, on the sample, or on its own prediction when it rides
   (:func:`ride`; a ride that a repeated sample starts takes its estimates from the shadow
   first, :func:`rewind`);
3. :func:`accept` for a healthy sample: the innovation against its threshold
   (:func:`threshold`, learned), and the re-acquisition after a ride (stage 1: the estimate at
   the measurement; stage 2, at the next sample: the velocity from the two fresh samples, every
   other state row restarted as a reset does, the disturbance estimate kept);
4. :func:`clamps` of the velocity and disturbance estimates;
5. after the law, :func:`condition`: a plant-condition flag held for ``fault_periods`` periods
   enters a condition, as many clean periods leave it; :func:`snapshot` starts the shadow at a
   fresh healthy sample.

The rows they read and write are the health rows of the controller's output matrix
(:mod:`supertwist.control.saturation`) and the bounds of :class:`~.checks.HealthBounds`.
"""

from __future__ import annotations

import math

import numpy as np

from ..._jit import jitable
from ..saturation import (
    CAUSE,
    CBITS,
    CCOUNT,
    CSTATE,
    FLAGS,
    INNOV,
    IVAR,
    LAST_D,
    LAST_P,
    LAST_V,
    LAST_W,
    NQ,
    QEFF,
    QREF,
    RIDE,
    RSINCE,
    SH_P,
    SH_V,
    STAGE,
    TRACKED,
    VREF,
    Y_ACC,
    Y_LAST,
)
from .checks import (
    ABSURD_SAMPLE,
    D_CLAMPED,
    GUARDED,
    HB_D,
    HB_DRIFT,
    HB_GUARD,
    HB_KLEARN,
    HB_LEARN,
    HB_MSTALE,
    HB_NSTALE,
    HB_QUANT,
    HB_REJECT,
    HB_TBLEND,
    HB_THR,
    HB_V,
    HIGH_INNOVATION,
    NONFINITE_SAMPLE,
    PLANT_FLAGS,
    REACQUIRED,
    REACQUIRING,
    RESTARTED,
    RESUMED,
    SAMPLE_REPLACED,
    STALE_SAMPLE,
    V_CLAMPED,
)

__all__ = [
    "accept",
    "clamp",
    "clamps",
    "condition",
    "dropped",
    "quantum",
    "rewind",
    "ride",
    "sample_fault",
    "shadow",
    "snapshot",
    "threshold",
]


@jitable
def clamp(x: float, bound: float) -> tuple[float, bool]:
    """(x clipped to [-bound, bound], whether it was clipped)."""
    if x > bound:
        return bound, True
    if x < -bound:
        return -bound, True
    return x, False


@jitable
def threshold(out: np.ndarray, HB: np.ndarray, j: int) -> float:
    """Joint j's innovation threshold [rad]: the static one, or the learned one where larger."""
    return max(HB[HB_THR, j], HB[HB_KLEARN, j] * math.sqrt(out[IVAR, j]))


@jitable
def quantum(out: np.ndarray, HB: np.ndarray, j: int) -> float:
    """Joint j's encoder quantum [rad]: the declared one, or the smallest step seen if larger."""
    return max(HB[HB_QUANT, j], out[QEFF, j])


@jitable
def dropped(
    Z: np.ndarray, y: np.ndarray, out: np.ndarray, HB: np.ndarray, prow: int, vrow: int,
    ho: float,
) -> bool:  # fmt: skip
    """A dropped packet: every joint's sample repeats while one joint moves.

    Moves: its velocity estimate carries it by more than two quanta and its innovation
    threshold in one period (not the prediction's distance from the sample, which a model
    error makes large while a slow joint's samples legitimately repeat, e.g. at a start from
    rest). Only a joint whose quantum is known (declared, or a step seen) is judged.
    """
    n = y.shape[0]
    if n < 2:
        return False
    for j in range(n):
        if not y[j] == out[Y_LAST, j]:  # (a NaN is not a repeat)
            return False
    for j in range(n):
        q = quantum(out, HB, j)  # (0: neither declared nor seen yet; no judgement)
        if q > 0.0 and abs(ho * Z[vrow, j]) > 2.0 * q + threshold(out, HB, j):
            return True
    return False


@jitable
def sample_fault(
    out: np.ndarray, HB: np.ndarray, j: int, y: float, ref: tuple[float, float], pred: float,
    f0: float, ho: float, drop: bool,
) -> int:  # fmt: skip
    """The sensor-fault flags of joint j's raw sample y (0: healthy); keeps its history.

    Non-finite; absurd (further from the last accepted sample than ``reject`` plus ``v_max``
    times the periods ridden since); stale (a dropped packet, the same sample again during a
    ride, or repeated for ``stale_periods`` while the reference ``ref = (qd, vd)`` moved by more
    than ``stale_counts`` quanta plus the innovation threshold since it last changed and the
    joint should have left it by more than two quanta plus the threshold: at the end of the
    window and after it, by the velocity estimate of the last fresh sample, if that followed
    the reference velocity then (within half of it: the joint moved as commanded when its
    sample stopped); else by the observer's prediction ``pred`` of this sample).

    The velocity of the last fresh sample, not the prediction, decides at the window's end:
    the observer follows a repeated sample (its disturbance estimate takes up the difference),
    so the prediction saw a frozen encoder on the panda only after 0.37-1.6 s (not within 2 s
    in 5 of 14 runs), while the arm ran away under the torque the frozen sample drew; a joint
    held still (an obstacle, friction) when its quantised sample stops changing had a velocity
    estimate near 0 and is not stale;
    so is a joint that stuck (stick-slip friction) while it did not follow its reference (the
    ``cta`` baseline on the panda sweep, 0.44 rad off, its velocity estimate -0.055 rad/s against
    a true 0.003 and a reference -0.2: 13 of 1000 draws ended stopped without the gate).
    ``f0``: the nominal forward dynamics of this period, which carry the :func:`shadow`.
    """
    qd, vd = ref
    last = out[Y_LAST, j]
    out[Y_LAST, j] = y
    if not math.isfinite(y):
        return NONFINITE_SAMPLE | SAMPLE_REPLACED
    fresh = y != last
    if fresh:
        if math.isfinite(last):  # the learned quantum: the smallest step seen
            step = abs(y - last)
            if out[QEFF, j] == 0.0 or step < out[QEFF, j]:
                out[QEFF, j] = step
        out[NQ, j] = 0.0
        out[QREF, j], out[VREF, j] = qd, vd
    else:
        out[NQ, j] += 1.0
        if out[QREF, j] != out[QREF, j]:  # (NaN after a reset: the first reference)
            out[QREF, j], out[VREF, j] = qd, vd
        shadow(out, j, f0, ho)
    ridden = out[RIDE, j]
    if abs(y - out[Y_ACC, j]) > HB[HB_REJECT, j] + HB[HB_V, j] * ho * ridden:
        return ABSURD_SAMPLE | SAMPLE_REPLACED
    if drop or (ridden > 0.0 and not fresh):
        return STALE_SAMPLE | SAMPLE_REPLACED
    ns, nq = HB[HB_NSTALE, j], out[NQ, j]
    if ns > 0.0 and nq >= ns:
        q, thr = quantum(out, HB, j), threshold(out, HB, j)
        if abs(qd - out[QREF, j]) > HB[HB_MSTALE, j] * q + thr:
            away = out[LAST_P, j] + nq * ho * out[LAST_V, j] if _as_commanded(out, j) else pred
            if abs(away - y) > 2.0 * q + thr:
                return STALE_SAMPLE | SAMPLE_REPLACED
    return 0


@jitable
def _as_commanded(out: np.ndarray, j: int) -> bool:
    """Whether joint j moved as commanded when its sample last changed.

    Its velocity estimate then followed its reference velocity (within half of it).
    """
    vr = out[VREF, j]
    return abs(out[LAST_V, j] - vr) <= 0.5 * abs(vr)


@jitable
def snapshot(
    Z: np.ndarray, X: np.ndarray, out: np.ndarray, j: int, rows: tuple[int, int, int],
    nclamp: int,
) -> None:  # fmt: skip
    """A fresh healthy sample of joint j: keep its estimates and law integrator.

    The :func:`shadow` starts there.
    """
    prow, vrow, drow = rows
    out[LAST_P, j], out[LAST_V, j], out[LAST_D, j] = Z[prow, j], Z[vrow, j], Z[drow, j]
    out[LAST_W, j] = X[0, j] if nclamp > 0 else 0.0
    out[SH_P, j], out[SH_V, j] = Z[prow, j], Z[vrow, j]


@jitable
def shadow(out: np.ndarray, j: int, f0: float, ho: float) -> None:
    """Carry joint j's shadow one step on the model while its sample repeats.

    ``f0``: the nominal forward dynamics of the torque applied (0 for an observer without the
    model), plus the disturbance estimate of the last fresh sample: where the joint is if it
    moved as the model says since.
    """
    out[SH_V, j] += ho * (f0 + out[LAST_D, j])
    out[SH_P, j] += ho * out[SH_V, j]


@jitable
def rewind(
    Z: np.ndarray, X: np.ndarray, out: np.ndarray, j: int, rows: tuple[int, int, int],
    nclamp: int,
) -> None:  # fmt: skip
    """A ride's first period: joint j's estimates from its shadow (called by :func:`ride`).

    While the sample repeated, the observer followed it: its velocity estimate went to 0 and
    its disturbance estimate took up the motion the torque drew, and the law's integrator
    pushed against the error the frozen sample showed. The ride starts instead where the model
    carries the last fresh sample's estimates, with that sample's disturbance estimate and
    integrator (measured on the panda, 14 frozen encoders: the riding joint's estimate within
    0.06 rad of the arm over the first 0.5 s of the ride, median; 0.26 with the last fresh
    estimates carried at constant velocity, 2.6 rad from the observer's own state).
    A ride that starts otherwise (a dropped packet, an absurd or non-finite sample, a repeat
    seen by the prediction) keeps the estimates.
    """
    if out[NQ, j] <= 1.0 or not _as_commanded(out, j):
        return
    prow, vrow, drow = rows
    Z[prow, j], Z[vrow, j], Z[drow, j] = out[SH_P, j], out[SH_V, j], out[LAST_D, j]
    if nclamp > 0:
        X[0, j] = out[LAST_W, j]


@jitable
def ride(
    Z: np.ndarray, X: np.ndarray, j: int, y: float, flags: int, out: np.ndarray,
    rows: tuple[int, int, int], nclamp: int,
) -> float:  # fmt: skip
    """Joint j rides on the prediction this period (after the observer's step on it).

    Returns the predicted position, which the law uses; counts the ride and keeps the flags
    that started it. A ride that starts takes its estimates from the shadow first
    (:func:`rewind`).
    """
    if out[RIDE, j] == 0.0 and out[STAGE, j] == 0.0:  # (a ride starts)
        out[CAUSE, j] = float(flags)
        rewind(Z, X, out, j, rows, nclamp)
    out[RIDE, j] += 1.0
    out[STAGE, j] = 0.0
    yu = Z[rows[0], j]
    out[INNOV, j] = abs(y - yu)
    return yu


@jitable
def accept(
    Z: np.ndarray, j: int, y: float, qd: float, drift: float, out: np.ndarray, HB: np.ndarray,
    rows: tuple[int, int, int], ho: float, h: float,
) -> int:  # fmt: skip
    """A healthy sample y of joint j, after the observer's step on it: flags.

    The innovation against :func:`threshold` (hysteresis: a flag clears below half of it), the
    learned innovation scale, and the end of a ride (``drift``: the sample's distance from the
    prediction): beyond ``reacquire_drift`` the estimates restart at the measurement over the
    next two samples (re-acquisition), else the joint resumes (the observer corrects itself).
    A joint that had tracked within the windup guard and is now beyond it from its reference
    ``qd`` (held off, pushed off, dragged; :func:`_released`) restarts: its estimates
    at the measurement (the velocity from this sample and the last, the disturbance estimate
    0; in the period kernel, its integrators too), and the reference is blended back from
    there as after a re-acquisition. The innovation scale is not learned during a ride or a
    re-acquisition.
    """
    prow, vrow, drow = rows
    flags = 0
    innov = abs(y - Z[prow, j])
    out[INNOV, j] = innov
    thr = threshold(out, HB, j)
    last = int(out[FLAGS, j])
    was = (last & HIGH_INNOVATION) != 0
    alarm = innov > (0.5 * thr if was else thr)
    if alarm:
        flags |= HIGH_INNOVATION
    ridden, stage = out[RIDE, j], out[STAGE, j]
    rate = HB[HB_LEARN, j]
    if rate > 0.0 and ridden == 0.0 and stage == 0.0:
        out[IVAR, j] += (0.1 * rate if alarm else rate) * (innov * innov - out[IVAR, j])
    if ridden > 0.0:  # the first healthy sample after a ride
        out[RIDE, j] = 0.0
        if drift > HB[HB_DRIFT, j]:  # the prediction drifted off: re-acquire
            Z[prow, j] = y
            out[STAGE, j] = 1.0
            flags |= REACQUIRING
        else:  # (still close: the observer corrects itself)
            flags |= RESUMED
    elif stage > 0.0 or _released(Z, j, y, qd, alarm, out, HB, vrow):
        # the second fresh sample of a re-acquisition, or a joint beyond the windup guard
        # (held off, pushed off, dragged): the velocity from the two samples, every other row
        # restarted
        v = (y - out[Y_ACC, j]) / max(h, ho)  # (h: the time since the last period)
        d = Z[drow, j] if stage > 0.0 else 0.0  # (released: the obstacle's estimate goes)
        for r in range(Z.shape[0]):
            Z[r, j] = 0.0
        Z[prow, j], Z[vrow, j], Z[drow, j] = y, v, d
        out[STAGE, j] = 0.0
        if stage == 0.0:
            out[RSINCE, j] = 0.0
        flags |= REACQUIRED if stage > 0.0 else REACQUIRED | RESTARTED
    out[Y_ACC, j] = y
    out[RSINCE, j] += ho
    return flags


@jitable
def _released(
    Z: np.ndarray, j: int, y: float, qd: float, alarm: bool, out: np.ndarray, HB: np.ndarray,
    vrow: int,
) -> bool:  # fmt: skip
    """A joint that had tracked within the windup guard and is beyond it restarts.

    Beyond it for ``fault_periods`` (a plant condition): once, then not again within the blend
    time unless it was released (its innovation flagged, or it moves back towards its
    reference faster than the guard over the blend time).
    """
    g, e = HB[HB_GUARD, j], y - qd
    if out[TRACKED, j] == 0.0 or not 0.0 < g < abs(e):
        return False
    T, v = HB[HB_TBLEND, j], Z[vrow, j]
    back = e * v < 0.0 and abs(v) * T > g  # (moving back towards its reference, fast)
    if back and out[RSINCE, j] <= T:  # (RSINCE: inf until a first restart)
        return True  # (released after a restart: the torque built against the obstacle goes)
    if out[CSTATE, j] == 0.0 or not int(out[CBITS, j]) & GUARDED:
        return False  # (not a plant condition beyond the guard)
    return out[RSINCE, j] > T or alarm or back


@jitable
def clamps(Z: np.ndarray, j: int, vrow: int, drow: int, HB: np.ndarray) -> int:
    """Clamp joint j's velocity and disturbance estimates to their bounds: flags."""
    flags = 0
    Z[vrow, j], c = clamp(Z[vrow, j], HB[HB_V, j])
    if c:
        flags |= V_CLAMPED
    Z[drow, j], c = clamp(Z[drow, j], HB[HB_D, j])
    if c:
        flags |= D_CLAMPED
    return flags


@jitable
def condition(out: np.ndarray, j: int, flags: int, nfault: int) -> bool:
    """Joint j's plant condition after this period's flags; True when it entered or left one.

    A plant-condition flag (:data:`~.checks.PLANT_FLAGS`) in ``nfault`` consecutive periods
    enters it; ``nfault`` consecutive periods without one leave it. Row CBITS collects the
    flags seen since the streak that entered it began.
    """
    cf = flags & PLANT_FLAGS
    if out[CSTATE, j] == 0.0:
        if cf == 0:
            out[CCOUNT, j] = 0.0
            return False
        if out[CCOUNT, j] == 0.0:
            out[CBITS, j] = 0.0
        out[CCOUNT, j] += 1.0
        out[CBITS, j] = float(int(out[CBITS, j]) | cf)
        if out[CCOUNT, j] >= nfault:
            out[CSTATE, j], out[CCOUNT, j] = 1.0, 0.0
            return True
        return False
    if cf != 0:
        out[CCOUNT, j] = 0.0
        out[CBITS, j] = float(int(out[CBITS, j]) | cf)
        return False
    out[CCOUNT, j] += 1.0
    if out[CCOUNT, j] >= nfault:
        out[CSTATE, j], out[CCOUNT, j] = 0.0, 0.0
        return True
    return False
