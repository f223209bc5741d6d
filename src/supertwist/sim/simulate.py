"""The closed loop: a controller on the public protocol against the RK4 plant.

Each control period ``dt``: the sensor measures the plant's q, the controller returns a torque
from the measurement and the trajectory, and the plant integrates ``plant_substeps`` RK4 steps
with that torque held, plus the disturbance. The controller is driven through
:class:`~supertwist.control.base.ControllerProtocol` (``reset``, ``update``, ``estimates``);
when it also offers the fast-step protocol (:class:`~supertwist.control.base.FastStepController`:
``advance`` and ``signals``), through that (same numbers, no input checks per period).
The trajectory, and a disturbance that depends on time only, are sampled in blocks.
"""

from __future__ import annotations

import time
import warnings
from typing import TYPE_CHECKING, Any

import numpy as np

from .._jit import kernel
from ..errors import (
    ConfigError,
    FeasibilityWarning,
    NumericalError,
    SimulationError,
)
from ..registry import replacements
from .feasibility import torque_shortfalls
from .plant import Q_MAX, V_MAX
from .plants import make_plant
from .result import SimResult
from .rk4 import D1, TAU, TAUS, Q, V
from .runaway import check_runaway

if TYPE_CHECKING:
    from .spec import SimSpec

__all__ = ["simulate"]

#: the recorded signals, in the order of the record buffer's rows
SIGNALS = (
    "q", "v", "q_des", "v_des", "a_des", "q_meas", "q_hat", "v_hat", "d_hat", "s", "tau",
    "tau_dist",
)  # fmt: skip

#: trajectory and disturbance samples are computed this many periods at a time
BLOCK = 4096

_RECORD_SIG = (
    "(float64[:, :, ::1], int64, float64[:, ::1], float64[:], float64[:, :], float64[:, :, :],"
    " int64)"
)


@kernel
def record_and_hold(
    R: np.ndarray,
    k: int,
    W: np.ndarray,
    y: np.ndarray,
    sig: np.ndarray,
    Dist: np.ndarray,
    b: int,
) -> None:
    """Record row k (plant state in W, measurement, the controller's signals); hold its torque.

    ``sig`` has rows q_hat, v_hat, d_hat, s, tau. Also the time-only disturbance of block row b
    at t, t + h/2, t + h into rows D1, D2, D4 and the first stage's input ``TAUS = tau + D1``
    (see :class:`~supertwist.sim.plant.Plant`).
    """
    for j in range(W.shape[1]):
        tau = sig[4, j]
        R[0, k, j] = W[Q, j]
        R[1, k, j] = W[V, j]
        R[5, k, j] = y[j]
        R[6, k, j] = sig[0, j]
        R[7, k, j] = sig[1, j]
        R[8, k, j] = sig[2, j]
        R[9, k, j] = sig[3, j]
        R[10, k, j] = tau
        W[TAU, j] = tau
        for m in range(3):
            W[D1 + m, j] = Dist[b, m, j]
        W[TAUS, j] = tau + Dist[b, 0, j]


class _Signals:
    """A controller's signals (q_hat, v_hat, d_hat, s, tau) as a (5, n) array per period.

    Live (the controller's own array) when it offers ``signals()``; otherwise assembled from
    ``estimates``, ``sliding_variable`` (zeros when absent) and the returned torque.
    """

    def __init__(self, ctrl: Any, n: int) -> None:
        fn = getattr(ctrl, "signals", None)
        self.live = fn() if callable(fn) else None
        self.ctrl = ctrl
        self.buf = np.zeros((5, n))

    def get(self, tau: np.ndarray) -> np.ndarray:
        if self.live is not None:
            return self.live  # type: ignore[no-any-return]
        buf = self.buf
        buf[0], buf[1], buf[2] = self.ctrl.estimates
        s = getattr(self.ctrl, "sliding_variable", None)
        buf[3] = 0.0 if s is None else s
        buf[4] = tau
        return buf


def simulate(
    scenario: SimSpec,
    *,
    progress: bool = False,
    live: Any = None,
    controller: Any = None,
    record_every: int | None = None,
    feasibility: bool = True,
    strict: bool = False,
) -> SimResult:
    """Run the closed loop of a scenario.

    Signals are recorded every ``record_every`` control periods (times ``k K dt``; default
    the scenario's ``record_every``, 1: every period). An oracle
    controller (``uses_oracle``, e.g. ``ctc-pd-oracle``) is given the plant's true state before
    each update (``controller.feed_oracle(q, v)``).

    Args:
        scenario: what to run: a :class:`~supertwist.sim.spec.SimSpec`, e.g. a scenario
            (:func:`supertwist.load_scenario`).
        progress: show a progress bar on stderr.
        live: an optional viewer with ``update(t, q, q_des)`` and ``rate_hz`` (e.g.
            :class:`supertwist.viz.LiveView`), called at that display rate.
        controller: use this controller instead of ``scenario.controller`` (any object with
            the controller protocol).
        record_every: record one period in K (K >= 1); the loop itself is unchanged.
        feasibility: warn (``FeasibilityWarning``) before the run when the trajectory needs more
            torque than the true plant's effort limits (a sweep of many draws turns it off).
        strict: raise a :class:`~supertwist.SimulationError` when the arm runs away (a joint
            more than :data:`~supertwist.sim.runaway.RUNAWAY` rad from its reference), instead of a
            :class:`~supertwist.RunawayWarning`.

    Returns:
        The recorded :class:`SimResult`.

    Raises:
        SimulationError: the state went non-finite or beyond the plant's bounds, the controller
            produced a non-finite torque, or (with ``strict``) the arm ran away. The signals
            up to the last good step are in ``exc.result``; ``exc.time`` and
            ``exc.last_state`` say where.
        KeyboardInterrupt: the run was interrupted; the signals so far are in
            ``exc.partial_result``.
    """
    every = getattr(scenario, "record_every", 1) if record_every is None else record_every
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise ConfigError(f"record_every must be an integer >= 1, got {every!r}")
    if feasibility:
        _warn_infeasible(scenario)
    ctrl = scenario.controller if controller is None else controller
    loop = _Loop(scenario, ctrl, live, every)
    bar = _progress(loop.n_steps, progress, scenario.name)
    wall0 = time.perf_counter()
    try:
        loop.run(bar)
    except SimulationError as exc:
        exc.result = loop.result(loop.done, time.perf_counter() - wall0, str(exc))
        raise
    except NumericalError as exc:
        t = float(loop.t_arr[loop.k])
        q, v = loop.last_state()
        msg = (
            f"simulation stopped at t = {t:.6g} s: {exc}. Last good state: "
            f"q = {np.array2string(q, precision=4)}, v = {np.array2string(v, precision=4)}"
        )
        res = loop.result(loop.done, time.perf_counter() - wall0, msg)
        raise SimulationError(msg, time=t, last_state=(q, v), result=res) from exc
    except KeyboardInterrupt as exc:
        msg = f"interrupted at t = {float(loop.t_arr[loop.k]):.6g} s"
        exc.partial_result = loop.result(loop.done, time.perf_counter() - wall0, msg)  # type: ignore[attr-defined]
        raise
    finally:
        if bar is not None:
            bar.close()
    result = loop.result(loop.rows, time.perf_counter() - wall0, None)
    check_runaway(result, scenario.name, strict)
    return result


def _warn_infeasible(scenario: SimSpec) -> None:
    """Warn (FeasibilityWarning) when the trajectory needs more torque than the plant has."""
    for problem in torque_shortfalls(scenario):
        warnings.warn(
            f"scenario {scenario.name!r}: the trajectory is not feasible: {problem}; the "
            "controller will saturate (slow the trajectory down or lighten the payload)",
            FeasibilityWarning,
            stacklevel=3,
        )


class _Loop:
    """The state of one :func:`simulate` run (buffers, plant, controller, blocks)."""

    def __init__(self, sc: SimSpec, ctrl: Any, live: Any, record_every: int = 1) -> None:
        self.sc, self.ctrl, self.live = sc, ctrl, live
        self.K = K = record_every
        self.dt = dt = float(sc.control_period)
        self.n_steps = int(round(sc.duration / dt))
        self.sub = int(sc.plant_substeps)
        self.h = dt / self.sub
        self.n = n = sc.robot.dof
        self.rows = self.n_steps + 1
        # one row per recorded period, plus a scratch row for the others when K > 1
        self.scratch = (self.n_steps // K + 1) if K > 1 else -1
        self.R = np.zeros((len(SIGNALS), self.n_steps // K + 1 + (K > 1), n))
        self.t_arr = dt * np.arange(self.rows)
        self.plant = make_plant(sc)  # (the engine of [plant], at (q0, v0))
        self.k = self.done = 0
        self.every = max(1, int(round(1.0 / (float(live.rate_hz) * dt)))) if live else 0
        self.offs = 0.5 * self.h * np.arange(2 * self.sub + 1)
        self.record = record_and_hold.entry(_RECORD_SIG)

    def last_state(self) -> tuple[np.ndarray, np.ndarray]:
        return self.plant.q.copy(), self.plant.v.copy()

    def _block(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Trajectory rows from period k, and the time-only disturbance at t + m h / 2."""
        tb = self.t_arr[k : k + BLOCK]
        samples = self.sc.trajectory.sample(tb)
        Qd, Vd, Ad = (np.ascontiguousarray(x, dtype=np.float64) for x in samples)
        if not (np.isfinite(Qd).all() and np.isfinite(Vd).all() and np.isfinite(Ad).all()):
            raise ConfigError(
                f"the trajectory is not finite in t = [{tb[0]:g}, {tb[-1]:g}] s; "
                "check its parameters"
            )
        R, m, K = self.R, tb.size, self.K
        r0 = -(-k // K)  # the recorded periods of this block: r0 K, (r0 + 1) K, ...
        o, c = r0 * K - k, len(range(r0 * K - k, m, K))
        R[2, r0 : r0 + c], R[3, r0 : r0 + c], R[4, r0 : r0 + c] = Qd[o::K], Vd[o::K], Ad[o::K]
        if self.plant.time_only:
            tt = (tb[:, None] + self.offs[None, :]).reshape(-1, 1)
            dist: Any = self.sc.disturbance  # (time-only terms take an array of times)
            dd = np.asarray(dist(tt, self.plant.q, self.plant.v), dtype=np.float64)
            dd = np.broadcast_to(dd, (tt.shape[0], self.n))  # (a constant sum is (n,))
            Dist = np.ascontiguousarray(dd).reshape(m, self.offs.size, self.n)
            R[11, r0 : r0 + c] = Dist[o::K, 0]
        else:
            Dist = np.zeros((m, 3, self.n))
        return Qd, Vd, Ad, Dist

    def run(self, bar: Any) -> None:
        sc, ctrl, plant, R = self.sc, self.ctrl, self.plant, self.R
        sensor = sc.sensor
        sensor.reset()
        t_list = self.t_arr.tolist()
        y = sensor(plant.q)
        ctrl.reset(0.0, y)
        advance = getattr(ctrl, "advance", None)
        fast = callable(advance) and callable(getattr(ctrl, "signals", None))
        oracle = bool(getattr(ctrl, "uses_oracle", False))
        sig = _Signals(ctrl, self.n)
        live = sig.live
        ideal, time_only, record = sensor.ideal, plant.time_only, self.record
        q, W, h, n_steps, every = plant.q, plant.W, self.h, self.n_steps, self.every
        one_step, step = self.sub == 1, plant.stepper()
        K, scratch, rows = self.K, self.scratch, self.rows
        k = done = 0
        if ideal:
            y = q  # (the measurement is the plant's live position row)
        try:
            for k0 in range(0, rows, BLOCK):
                Qb, Vb, Ab, Dist = self._block(k0)
                Qd, Vd, Ad = list(Qb), list(Vb), list(Ab)  # (the rows as views, made once)
                for b in range(Qb.shape[0]):
                    k = k0 + b
                    t = t_list[k]
                    if k and not ideal:
                        y = sensor(q)
                    if oracle:
                        ctrl.feed_oracle(q.copy(), plant.v.copy())
                    if fast:
                        tau = advance(1 if k else 0, y, Qd[b], Vd[b], Ad[b])  # type: ignore[misc]
                    else:
                        tau = np.ascontiguousarray(ctrl.update(t, y, Qd[b], Vd[b], Ad[b]), float)
                    row = k if K == 1 else (k // K if k % K == 0 else scratch)
                    record(R, row, W, y, live if live is not None else sig.get(tau), Dist, b)
                    if not time_only:
                        R[11, row] = sc.disturbance(t, q.copy(), plant.v.copy())
                    done = k + 1
                    if every and k % every == 0:
                        self.live.update(t, q.copy(), Qd[b].copy())
                    if k == n_steps:
                        break
                    if not (one_step and step(t, h)):
                        self._plant_period(t, b, Dist)
                    if bar is not None and k % 1000 == 999:
                        bar.update(1000)
        finally:  # (where the run stopped, for the partial result)
            self.k, self.done = k, done

    def _plant_period(self, t: float, b: int, Dist: np.ndarray) -> None:
        """``plant_substeps`` RK4 steps with the held torque; SimulationError on a runaway."""
        plant, h = self.plant, self.h
        if self.sub == 1:  # the one step failed (see run): the state is the last good one
            self._diverged(t, 0)
        for j in range(self.sub):
            if j and plant.time_only:
                plant.hold(plant.W[TAU].copy(), Dist[b, 2 * j : 2 * j + 3])
            if not plant.step(t + j * h, h):  # (on failure the state is the last good one)
                self._diverged(t, j)

    def _diverged(self, t: float, j: int) -> None:
        """Raise the SimulationError of a runaway in substep j of the period from t."""
        h = self.h
        q0, v0 = self.plant.q.copy(), self.plant.v.copy()
        raise SimulationError(
            f"the closed loop diverged at t = {t + (j + 1) * h:.6g} s (state non-finite "
            f"or beyond |q| < {Q_MAX:g}, |v| < {V_MAX:g}); last good state at "
            f"t = {t + j * h:.6g} s: q = {np.array2string(q0, precision=4)}, "
            f"v = {np.array2string(v0, precision=4)}. Lower the gains, check the "
            "torque limits, or shorten control_period",
            time=t + (j + 1) * h,
            last_state=(q0, v0),
        )

    def result(self, rows: int, wall: float, failure: str | None) -> SimResult:
        sc = self.sc
        meta: dict[str, Any] = {
            "scenario": sc.name,
            "robot": sc.robot_spec,
            "joint_names": sc.robot.joint_names,
            "control_period": sc.control_period,
            "plant_substeps": sc.plant_substeps,
            "wall_time_s": wall,
            "steps": max(rows - 1, 0),
            "record_every": self.K,
            **self.plant.meta(),  # (plant_engine, the stops reached: limit)
        }
        if failure:
            meta["failure"] = failure
        faults = getattr(self.ctrl, "fault_log", None)
        if faults:
            meta["faults"] = [dict(f) for f in faults]
        replaced = replacements()
        if replaced:  # (a plugin replaced a registered component: say which ran)
            meta["replaced_components"] = replaced
        kept = -(-rows // self.K)  # recorded rows among the first ``rows`` periods
        rec = {name: self.R[i, :kept].copy() for i, name in enumerate(SIGNALS)}
        return SimResult(t=self.t_arr[: kept * self.K : self.K].copy(), **rec, meta=meta)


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
