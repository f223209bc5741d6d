"""The closed loop: fixed-step RK4 plant, torque held over each control period.

The loop is written for speed (see docs/benchmarks.md): the trajectory is sampled in blocks
(:meth:`Trajectory.sample`), a disturbance that depends on time only (sums of sinusoids and
constants) is sampled in blocks too, a :class:`~supertwist.Controller` is stepped through its
unchecked ``_step`` (the inputs are known to be well formed; ``update`` validates the same
values for a user's own loop and gives the same numbers), and the RK4 stage arithmetic runs in
small kernels (compiled by numba with the ``fast`` extra, NumPy otherwise). With numba, NTSTC + HOSM
with an ideal sensor, a time-only disturbance and one RK4 step per period runs in a fused loop
(:func:`_run_fused`: 5 kernels and the 6 Pinocchio calls a period, the records written by the
kernels); the same numbers as the general loop.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..control.base import Controller, _entry, kernel
from ..control.ntstc import _HI as _C_HI
from ..control.ntstc import _HOLD as _C_HOLD
from ..control.ntstc import _LO as _C_LO
from ..control.ntstc import _PACKED, NTSTController
from ..control.ntstc import _S as _C_S
from ..control.ntstc import _TAU as _C_TAU
from ..errors import ConfigError, SimulationError
from .disturbances import ConstantTorque, SinusoidTorque, SumDisturbance
from .result import SimResult

if TYPE_CHECKING:
    from ..scenarios import Scenario

__all__ = ["simulate"]

#: the state counts as runaway beyond these magnitudes [rad], [rad/s]
Q_MAX = 1e4
V_MAX = 1e5

#: trajectory and disturbance samples are computed this many periods at a time
_BLOCK = 4096


class _Plant:
    """The true plant's forward dynamics on angles, with a private Pinocchio Data."""

    def __init__(self, scenario: Scenario) -> None:
        self.robot = scenario.plant
        self.model = self.robot.model
        self.data = self.model.createData()
        self.dist = scenario.disturbance

    def acc(self, t: float, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        return pin.aba(self.model, self.data, self.robot._to_pin(q), v, tau + self.dist(t, q, v))

    def rk4(self, t: float, q: np.ndarray, v: np.ndarray, tau: np.ndarray, h: float):
        """One classical RK4 step (the reference form of what :func:`simulate` computes)."""
        a1 = self.acc(t, q, v, tau)
        q2, v2 = q + 0.5 * h * v, v + 0.5 * h * a1
        a2 = self.acc(t + 0.5 * h, q2, v2, tau)
        q3, v3 = q + 0.5 * h * v2, v + 0.5 * h * a2
        a3 = self.acc(t + 0.5 * h, q3, v3, tau)
        q4, v4 = q + h * v3, v + h * a3
        a4 = self.acc(t + h, q4, v4, tau)
        q_new = q + (h / 6.0) * (v + 2.0 * v2 + 2.0 * v3 + v4)
        v_new = v + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        return q_new, v_new


#: the recorded signals, in the order of the fused loop's record buffer
_SIGNALS = (
    "q", "v", "q_des", "v_des", "a_des", "q_meas", "q_hat", "v_hat", "d_hat", "s", "tau",
    "tau_dist",
)  # fmt: skip

# rows of the RK4 work matrix W (n columns): state, stage points, accelerations, disturbances
_Q, _V, _Q2, _V2, _Q3, _V3, _Q4, _V4, _A1, _A2, _A3, _A4, _D1, _D2, _D4, _TAU, _TAUS = range(17)


def _stage(W: np.ndarray, a: np.ndarray, i: int, c: float) -> None:
    """RK4 stage ``i`` (1, 2, 3) after the acceleration ``a`` of the previous stage, in place.

    Stores a as A_i, then the next stage point ``q_(i+1) = q + c dq_i``, ``v_(i+1) = v + c a``
    (``dq_1 = v``, ``dq_2 = v2``, ``dq_3 = v3``) and its torque ``tau + d``.
    """
    W[_A1 + i - 1] = a
    dq = W[_V] if i == 1 else W[_V2] if i == 2 else W[_V3]
    W[_Q2 + 2 * (i - 1)] = W[_Q] + c * dq
    W[_V2 + 2 * (i - 1)] = W[_V] + c * a
    W[_TAUS] = W[_TAU] + (W[_D4] if i == 3 else W[_D2])


def _final(W: np.ndarray, a: np.ndarray, c: float, q_max: float, v_max: float) -> bool:
    """The RK4 update of (q, v) in place; returns whether the new state is finite and bounded."""
    W[_A4] = a
    W[_Q] = W[_Q] + c * (W[_V] + 2.0 * W[_V2] + 2.0 * W[_V3] + W[_V4])
    W[_V] = W[_V] + c * (W[_A1] + 2.0 * W[_A2] + 2.0 * W[_A3] + W[_A4])
    q, v = W[_Q], W[_V]
    return bool(
        np.isfinite(q).all()
        and np.isfinite(v).all()
        and np.abs(q).max() < q_max
        and np.abs(v).max() < v_max
    )


def _stage_fast(W: np.ndarray, a: np.ndarray, i: int, c: float) -> None:  # pragma: no cover
    """:func:`_stage` per element (compiled: no temporaries)."""
    # rows by number: _Q = 0, _V = 1, (_Q2, _V2) = (2, 3), (4, 5), (6, 7), _A1 = 8, _D2 = 13, ...
    dq = 1 if i == 1 else 3 if i == 2 else 5  # _V, _V2, _V3
    dr = 14 if i == 3 else 13  # _D4, _D2
    for j in range(W.shape[1]):
        aj = a[j]
        W[7 + i, j] = aj  # _A1 + i - 1
        W[2 * i, j] = W[0, j] + c * W[dq, j]  # _Q2 = 2, _Q3 = 4, _Q4 = 6
        W[2 * i + 1, j] = W[1, j] + c * aj  # _V2 = 3, _V3 = 5, _V4 = 7
        W[16, j] = W[15, j] + W[dr, j]  # _TAUS = _TAU + d


_STAGE = kernel(_stage, fast=_stage_fast)
_FINAL = kernel(_final)
_STAGE_SIG = "(float64[:, ::1], float64[:], int64, float64)"


def _final_law(
    W: np.ndarray,
    a4: np.ndarray,
    c: float,
    q_max: float,
    v_max: float,
    R: np.ndarray,
    k: int,
    b: int,
    Z: np.ndarray,
    CW: np.ndarray,
    P: np.ndarray,
    Qd: np.ndarray,
    Vd: np.ndarray,
    Ad: np.ndarray,
    f0: np.ndarray,
) -> bool:  # pragma: no cover - compiled (the fused loop runs with numba only)
    """The RK4 update of :func:`_final`, the records q, v, y = q of row k, the NTSTC law.

    Returns False, with the state untouched, when the new state is not finite or bounded.
    The law is the fused kernel of :class:`~supertwist.NTSTController` with y = the new q.
    """
    n = W.shape[1]
    for j in range(n):
        qn = W[0, j] + c * (W[1, j] + 2.0 * W[3, j] + 2.0 * W[5, j] + W[7, j])
        vn = W[1, j] + c * (W[8, j] + 2.0 * W[9, j] + 2.0 * W[10, j] + a4[j])
        if not (math.isfinite(qn) and math.isfinite(vn) and abs(qn) < q_max and abs(vn) < v_max):
            return False
    for j in range(n):
        W[11, j] = a4[j]  # _A4
        qn = W[0, j] + c * (W[1, j] + 2.0 * W[3, j] + 2.0 * W[5, j] + W[7, j])
        vn = W[1, j] + c * (W[8, j] + 2.0 * W[9, j] + 2.0 * W[10, j] + a4[j])
        W[0, j] = qn
        W[1, j] = vn
        R[0, k, j] = qn  # q
        R[1, k, j] = vn  # v
        R[5, k, j] = qn  # q_meas (ideal sensor)
    _packed_nb(Z, CW, P, W[0], Qd[b], Vd[b], Ad[b], f0)
    return True


def _sat_begin(
    CW: np.ndarray,
    tau: np.ndarray,
    sat: np.ndarray,
    W: np.ndarray,
    R: np.ndarray,
    k: int,
    b: int,
    Z: np.ndarray,
    Dist: np.ndarray,
) -> bool:  # pragma: no cover - compiled
    """Saturate as :class:`~supertwist.NTSTController` does, record row k, start the RK4 step.

    Returns False when the saturated torque is not finite (the caller raises).
    """
    ok = True
    for i in range(tau.shape[0]):
        t = tau[i]
        x = min(max(t, CW[_C_LO, i]), CW[_C_HI, i]) if t == t else t
        CW[_C_TAU, i] = x
        sb = x != t
        sat[i] = sb
        CW[_C_HOLD, i] = 1.0 if sb else 0.0
        if not math.isfinite(x):
            ok = False
    if not ok:
        return False
    _begin_nb(W, R, k, b, Z, CW, Dist)
    return True


def _begin(
    W: np.ndarray, R: np.ndarray, k: int, b: int, Z: np.ndarray, CW: np.ndarray, Dist: np.ndarray
) -> None:  # pragma: no cover - compiled
    """Record the estimates, s and tau of row k; torque and disturbances of the RK4 step."""
    for j in range(W.shape[1]):
        R[6, k, j] = Z[0, j]  # q_hat
        R[7, k, j] = Z[1, j]  # v_hat
        R[8, k, j] = Z[2, j]  # d_hat
        R[9, k, j] = CW[_C_S, j]  # s
        tau = CW[_C_TAU, j]
        R[10, k, j] = tau  # tau
        W[15, j] = tau  # _TAU
        W[12, j] = Dist[b, 0, j]  # _D1
        W[13, j] = Dist[b, 1, j]  # _D2
        W[14, j] = Dist[b, 2, j]  # _D4
        W[16, j] = tau + W[12, j]  # _TAUS


_BEGIN = kernel(_begin)
_begin_nb = _BEGIN.fast
_packed_nb = _PACKED.fast
_SAT_BEGIN = kernel(_sat_begin)
_FINAL_LAW = kernel(_final_law)
_BEGIN_SIG = (
    "(float64[:, ::1], float64[:, :, ::1], int64, int64, float64[:, ::1], float64[:, ::1],"
    " float64[:, :, :])"
)
_SAT_BEGIN_SIG = (
    "(float64[:, ::1], float64[:], boolean[:], float64[:, ::1], float64[:, :, ::1], int64, int64,"
    " float64[:, ::1], float64[:, :, :])"
)
_FINAL_LAW_SIG = (
    "(float64[:, ::1], float64[:], float64, float64, float64, float64[:, :, ::1], int64, int64,"
    " float64[:, ::1], float64[:, ::1], float64[::1], float64[:, :], float64[:, :], float64[:, :],"
    " float64[:])"
)


def _time_only(dist: Any) -> bool:
    """True for the built-in disturbances that do not read (q, v): sampled ahead in blocks."""
    return type(dist) is SumDisturbance and all(
        type(t) in (SinusoidTorque, ConstantTorque) for t in dist.terms
    )


def simulate(
    scenario: Scenario,
    *,
    progress: bool = False,
    live: Any = None,
    controller: Any = None,
) -> SimResult:
    """Run the closed loop of a scenario.

    Each control period ``dt``: the sensor measures the plant's q, the controller returns a torque
    from the measurement and the trajectory, and the plant integrates ``plant_substeps`` RK4 steps
    with that torque held, plus the disturbance ``tau_d(t, q, v)``. Signals are recorded at every
    control period (times ``k dt``, k = 0..N). An oracle controller (``uses_oracle``, e.g.
    ``ctc-pd-oracle``) is given the plant's true state before each update
    (``controller.feed_oracle(q, v)``).

    Args:
        scenario: what to run (see :func:`supertwist.load_scenario`).
        progress: show a progress bar on stderr.
        live: an optional viewer with ``update(t, q, q_des)`` and ``rate_hz`` (e.g.
            :class:`supertwist.viz.LiveView`), called at that display rate.
        controller: use this controller instead of ``scenario.controller`` (same interface).

    Returns:
        The recorded :class:`SimResult`.

    Raises:
        SimulationError: the state went non-finite or ran away. The signals up to the last
            good step are in ``exc.result``; ``exc.time`` and ``exc.last_state`` say where.
    """
    sc = scenario
    ctrl = sc.controller if controller is None else controller
    dt = float(sc.control_period)
    n_steps = int(round(sc.duration / dt))
    sub = int(sc.plant_substeps)
    h = dt / sub
    n = sc.robot.dof
    plant = _Plant(sc)
    sensor = sc.sensor
    sensor.reset()
    traj = sc.trajectory
    dist = plant.dist

    rows = n_steps + 1
    # every signal is a (rows, n) slice of one buffer (the fused loop records by index)
    R = np.empty((len(_SIGNALS), rows, n))
    rec = dict(zip(_SIGNALS, R, strict=True))
    r_q, r_v, r_qd, r_vd, r_ad = rec["q"], rec["v"], rec["q_des"], rec["v_des"], rec["a_des"]
    r_y, r_qh, r_vh, r_dh, r_s, r_tau = (
        rec["q_meas"], rec["q_hat"], rec["v_hat"], rec["d_hat"], rec["s"], rec["tau"],
    )  # fmt: skip
    r_td = rec["tau_dist"]
    t_arr = dt * np.arange(rows)
    q = np.array(sc.q0, dtype=float)
    v = np.array(sc.v0, dtype=float)
    y = sensor(q)
    ctrl.reset(0.0, y)
    every = max(1, int(round(1.0 / (float(live.rate_hz) * dt)))) if live is not None else 0
    bar = _progress(n_steps, progress, sc.name)
    obs = ctrl.observer
    own = isinstance(ctrl, Controller)
    oracle = bool(getattr(ctrl, "uses_oracle", False))
    ideal = sensor.ideal
    time_only = _time_only(dist)
    # plant: model, data, angle -> pin map; stage buffers
    pm, pdata, to_pin = plant.model, plant.data, plant.robot._to_pin
    plain_q = not plant.robot._has_cont
    aba = pin.aba
    stage, final = _STAGE.pick(), _FINAL.pick()
    W = np.zeros((17, n))
    qw, vw, q2, v2, q3, v3, q4, v4 = (W[i] for i in range(_Q, _V4 + 1))
    d1w, d124, tau_w, tau_s = W[_D1], W[_D1 : _D4 + 1], W[_TAU], W[_TAUS]
    t_list = t_arr.tolist()
    hh, h6 = 0.5 * h, h / 6.0
    # per block: trajectory rows and the disturbance at t + m h / 2, m = 0 .. 2 sub
    offs = hh * np.arange(2 * sub + 1)
    blk_start = -1
    Qd = Vd = Ad = np.empty((0, n))
    Dist: Any = None
    # the fused loop: NTSTC + HOSM with a built-in surface, compiled kernels, ideal sensor,
    # time-only disturbance, one RK4 step per period (the paper's setting); same numbers
    fused = (
        own
        and type(ctrl) is NTSTController
        and stage is not _STAGE.plain
        and ideal
        and time_only
        and plain_q
        and sub == 1
        and not oracle
        and ctrl._plain_q
        and ctrl._fused_params() is not None
    )
    wall0 = time.perf_counter()
    k = done = 0
    try:
        if fused:
            prog = [0, 0]  # the period k being done, rows recorded
            qw[:] = q
            vw[:] = v
            try:
                _run_fused(
                    ctrl, pm, pdata, W, R, t_list, t_arr, offs, traj, dist, n, h, every, live,
                    bar, prog,
                )  # fmt: skip
            finally:  # for the error handlers below
                k, done = prog
                q, v = qw.copy(), vw.copy()
            return _result(sc, t_arr, rec, rows, time.perf_counter() - wall0, None)
        for k in range(rows):
            t = t_list[k]
            b = k - blk_start
            if blk_start < 0 or b >= Qd.shape[0]:
                blk_start, b = k, 0
                tb = t_arr[k : k + _BLOCK]
                Qd, Vd, Ad = traj.sample(tb)
                if not (np.isfinite(Qd).all() and np.isfinite(Vd).all() and np.isfinite(Ad).all()):
                    raise ConfigError(
                        f"the trajectory is not finite in t = [{tb[0]:g}, {tb[-1]:g}] s; "
                        "check its parameters"
                    )
                r_qd[k : k + tb.size] = Qd
                r_vd[k : k + tb.size] = Vd
                r_ad[k : k + tb.size] = Ad
                if time_only:
                    tt = (tb[:, None] + offs[None, :]).reshape(-1, 1)
                    dd: Any = dist(tt, q, v)  # type: ignore[arg-type]
                    # (an empty or constant-only sum is (n,): broadcast over the times)
                    dd = np.broadcast_to(np.asarray(dd, dtype=np.float64), (tt.shape[0], n))
                    Dist = dd.reshape(tb.size, offs.size, n)
                    r_td[k : k + tb.size] = Dist[:, 0]
            qd, vd, ad = Qd[b], Vd[b], Ad[b]
            if k:
                y = q if ideal else sensor(q)
            if oracle:
                ctrl.feed_oracle(q, v)
            if own:
                tau = ctrl._step(ctrl._steps(t), y, qd, vd, ad)
            else:
                tau = np.asarray(ctrl.update(t, y, qd, vd, ad), dtype=float)
            r_q[k] = q
            r_v[k] = v
            r_y[k] = y
            if obs is not None:
                r_qh[k] = obs.z0
                r_vh[k] = obs.z1
                r_dh[k] = obs._disturbance_view() if own else obs.disturbance()
            else:
                r_qh[k] = y
                r_vh[k] = v
                r_dh[k] = 0.0
            r_s[k] = ctrl._s
            r_tau[k] = tau
            if not time_only:
                r_td[k] = dist(t, q, v)
            done = k + 1
            if every and k % every == 0:
                live.update(t, q.copy(), qd.copy())
            if k == n_steps:
                break
            tau_w[:] = tau
            qw[:] = q
            vw[:] = v
            for j in range(sub):
                tj = t + j * h
                if time_only:
                    d124[:] = Dist[b, 2 * j : 2 * j + 3]
                else:
                    d1w[:] = dist(tj, qw, vw)
                np.add(tau_w, d1w, out=tau_s)
                a1 = aba(pm, pdata, qw if plain_q else to_pin(qw), vw, tau_s)
                stage(W, a1, 1, hh)
                if not time_only:
                    np.add(tau_w, dist(tj + hh, q2, v2), out=tau_s)
                a2 = aba(pm, pdata, q2 if plain_q else to_pin(q2), v2, tau_s)
                stage(W, a2, 2, hh)
                if not time_only:
                    np.add(tau_w, dist(tj + hh, q3, v3), out=tau_s)
                a3 = aba(pm, pdata, q3 if plain_q else to_pin(q3), v3, tau_s)
                stage(W, a3, 3, h)
                if not time_only:
                    np.add(tau_w, dist(tj + h, q4, v4), out=tau_s)
                a4 = aba(pm, pdata, q4 if plain_q else to_pin(q4), v4, tau_s)
                ok = final(W, a4, h6, Q_MAX, V_MAX)
            if not ok:
                raise SimulationError(
                    f"the closed loop diverged at t = {t + dt:.6g} s (state non-finite or beyond "
                    f"|q| < {Q_MAX:g}, |v| < {V_MAX:g}); last good state at t = {t:.6g} s: "
                    f"q = {np.array2string(q, precision=4)}, v = {np.array2string(v, precision=4)}."
                    " Lower the gains, check the torque limits, or shorten control_period",
                    time=t + dt,
                    last_state=(q.copy(), v.copy()),
                )
            q, v = qw.copy(), vw.copy()
            if bar is not None and k % 1000 == 999:
                bar.update(1000)
    except SimulationError as exc:
        exc.result = _result(sc, t_arr, rec, done, time.perf_counter() - wall0, str(exc))  # type: ignore[attr-defined]
        raise
    except Exception as exc:
        err = SimulationError(
            f"simulation stopped at t = {t_arr[k]:.6g} s: {exc}. Last good state: "
            f"q = {np.array2string(q, precision=4)}, v = {np.array2string(v, precision=4)}",
            time=float(t_arr[k]),
            last_state=(q.copy(), v.copy()),
        )
        err.result = _result(sc, t_arr, rec, done, time.perf_counter() - wall0, str(err))  # type: ignore[attr-defined]
        raise err from exc
    finally:
        if bar is not None:
            bar.close()
    return _result(sc, t_arr, rec, rows, time.perf_counter() - wall0, None)


def _sample_block(
    traj: Any, dist: Any, tb: np.ndarray, offs: np.ndarray, q: np.ndarray, v: np.ndarray, n: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Trajectory rows at the times tb and the time-only disturbance at tb + offs (float64)."""
    Qd, Vd, Ad = (np.asarray(x, dtype=np.float64) for x in traj.sample(tb))
    if not (np.isfinite(Qd).all() and np.isfinite(Vd).all() and np.isfinite(Ad).all()):
        raise ConfigError(
            f"the trajectory is not finite in t = [{tb[0]:g}, {tb[-1]:g}] s; check its parameters"
        )
    tt = (tb[:, None] + offs[None, :]).reshape(-1, 1)
    dd = np.broadcast_to(np.asarray(dist(tt, q, v), dtype=np.float64), (tt.shape[0], n))
    return Qd, Vd, Ad, np.ascontiguousarray(dd).reshape(tb.size, offs.size, n)


def _run_fused(
    ctrl: Any,
    pm: Any,
    pdata: Any,
    W: np.ndarray,
    R: np.ndarray,
    t_list: list[float],
    t_arr: np.ndarray,
    offs: np.ndarray,
    traj: Any,
    dist: Any,
    n: int,
    h: float,
    every: int,
    live: Any,
    bar: Any,
    prog: list[int],
) -> None:
    """The loop of :func:`simulate` for NTSTC + HOSM (see its ``fused``), 5 kernels a period.

    Per period: the observer's ABA, one kernel (RK4 update of the previous step, its records,
    observer + law), the controller's RNEA, one kernel (saturation, records, RK4 start), then
    the 4 ABA of RK4 with a stage kernel between them. ``prog`` gets (k, rows recorded).
    """
    obs = ctrl.observer
    assert obs is not None
    Z, CW, P, sat = obs._Z, ctrl._W, ctrl._P, ctrl._sat  # type: ignore[attr-defined]
    cm, odata, cdata = ctrl._model, obs._data, ctrl._data
    z1, y_prev, ctau, cu = obs.z1, obs._y, ctrl._tau, ctrl._u
    stage = _entry(_STAGE, _STAGE_SIG)
    begin = _entry(_BEGIN, _BEGIN_SIG)
    sat_begin = _entry(_SAT_BEGIN, _SAT_BEGIN_SIG)
    final_law = _entry(_FINAL_LAW, _FINAL_LAW_SIG)
    aba, rnea = pin.aba, pin.rnea
    qw, vw, q2, v2, q3, v3, q4, v4 = (W[i] for i in range(_Q, _V4 + 1))
    tau_s = W[_TAUS]
    hh, h6 = 0.5 * h, h / 6.0
    n_steps = len(t_list) - 1
    blk_start = nb = 0
    Qd = Vd = Ad = Dist = np.empty((0, n))
    a4 = np.zeros(n)
    for k in range(n_steps + 1):
        prog[0] = k
        t = t_list[k]
        b = k - blk_start
        if k == 0 or b >= nb:
            blk_start, b = k, 0
            Qd, Vd, Ad, Dist = _sample_block(traj, dist, t_arr[k : k + _BLOCK], offs, qw, vw, n)
            nb = Qd.shape[0]
            R[2, k : k + nb] = Qd
            R[3, k : k + nb] = Vd
            R[4, k : k + nb] = Ad
            R[11, k : k + nb] = Dist[:, 0]
        if k == 0:
            y = qw.copy()
            ctrl._step(ctrl._steps(t), y, Qd[0], Vd[0], Ad[0])  # the first update: steps = 0
            R[0, 0], R[1, 0], R[5, 0] = qw, vw, y
            begin(W, R, 0, 0, Z, CW, Dist)
        else:
            f0 = aba(cm, odata, y_prev, z1, ctau)
            if not final_law(W, a4, h6, Q_MAX, V_MAX, R, k, b, Z, CW, P, Qd, Vd, Ad, f0):
                tp = t_list[k - 1]
                raise SimulationError(
                    f"the closed loop diverged at t = {tp + h:.6g} s (state non-finite or beyond "
                    f"|q| < {Q_MAX:g}, |v| < {V_MAX:g}); last good state at t = {tp:.6g} s: "
                    f"q = {np.array2string(qw, precision=4)}, "
                    f"v = {np.array2string(vw, precision=4)}. Lower the gains, check the torque "
                    "limits, or shorten control_period",
                    time=tp + h,
                    last_state=(qw.copy(), vw.copy()),
                )
            ctrl._t_last = t  # what _steps(t) does for the next period
            ctrl._k_last = k
            tau = rnea(cm, cdata, qw, z1, cu)
            if not sat_begin(CW, tau, sat, W, R, k, b, Z, Dist):
                ctrl._finish_w(tau)  # raises the controller's non-finite torque error
        prog[1] = k + 1
        if every and k % every == 0:
            live.update(t, qw.copy(), Qd[b].copy())
        if k == n_steps:
            break
        a1 = aba(pm, pdata, qw, vw, tau_s)
        stage(W, a1, 1, hh)
        a2 = aba(pm, pdata, q2, v2, tau_s)
        stage(W, a2, 2, hh)
        a3 = aba(pm, pdata, q3, v3, tau_s)
        stage(W, a3, 3, h)
        a4 = aba(pm, pdata, q4, v4, tau_s)
        if bar is not None and k % 1000 == 999:
            bar.update(1000)


def _result(
    sc: Scenario,
    t_arr: np.ndarray,
    rec: dict[str, np.ndarray],
    rows: int,
    wall: float,
    failure: str | None,
) -> SimResult:
    meta: dict[str, Any] = {
        "scenario": sc.name,
        "robot": sc.robot_spec,
        "joint_names": sc.robot.joint_names,
        "control_period": sc.control_period,
        "plant_substeps": sc.plant_substeps,
        "wall_time_s": wall,
        "steps": rows - 1,
    }
    if failure:
        meta["failure"] = failure
    return SimResult(
        t=t_arr[:rows].copy(), **{k: a[:rows].copy() for k, a in rec.items()}, meta=meta
    )


def _progress(total: int, enabled: bool, name: str) -> Any:
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(
        total=total,
        desc=f"simulate {name}",
        unit="step",
        unit_scale=True,
        mininterval=0.5,
        leave=False,
    )
