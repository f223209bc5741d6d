"""The closed loop: fixed-step RK4 plant, torque held over each control period."""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..errors import SimulationError
from .result import SimResult

if TYPE_CHECKING:
    from ..scenarios import Scenario

__all__ = ["simulate"]

#: the state counts as runaway beyond these magnitudes [rad], [rad/s]
Q_MAX = 1e4
V_MAX = 1e5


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
    control period (times ``k dt``, k = 0..N).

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

    rows = n_steps + 1
    rec = {
        k: np.empty((rows, n))
        for k in (
            "q",
            "v",
            "q_des",
            "v_des",
            "a_des",
            "q_meas",
            "q_hat",
            "v_hat",
            "d_hat",
            "s",
            "tau",
            "tau_dist",
        )
    }
    t_arr = dt * np.arange(rows)
    q = np.array(sc.q0, dtype=float)
    v = np.array(sc.v0, dtype=float)
    y = sensor(q)
    ctrl.reset(0.0, y)
    every = max(1, int(round(1.0 / (float(live.rate_hz) * dt)))) if live is not None else 0
    bar = _progress(n_steps, progress, sc.name)
    obs = ctrl.observer
    wall0 = time.perf_counter()
    k = done = 0
    try:
        for k in range(rows):
            t = t_arr[k]
            qd, vd, ad = traj(t)
            if k:
                y = sensor(q)
            tau = ctrl.update(t, y, qd, vd, ad)
            rec["q"][k] = q
            rec["v"][k] = v
            rec["q_des"][k] = qd
            rec["v_des"][k] = vd
            rec["a_des"][k] = ad
            rec["q_meas"][k] = y
            if obs is not None:
                rec["q_hat"][k] = obs.z0
                rec["v_hat"][k] = obs.z1
                rec["d_hat"][k] = obs.disturbance()
            else:
                rec["q_hat"][k] = y
                rec["v_hat"][k] = v
                rec["d_hat"][k] = 0.0
            rec["s"][k] = ctrl._s
            rec["tau"][k] = tau
            rec["tau_dist"][k] = plant.dist(t, q, v)
            done = k + 1
            if every and k % every == 0:
                live.update(t, q, qd)
            if k == n_steps:
                break
            qn, vn = q, v
            for j in range(sub):
                qn, vn = plant.rk4(t + j * h, qn, vn, tau, h)
            if not (
                np.isfinite(qn).all()
                and np.isfinite(vn).all()
                and np.abs(qn).max() < Q_MAX
                and np.abs(vn).max() < V_MAX
            ):
                raise SimulationError(
                    f"the closed loop diverged at t = {t + dt:.6g} s (state non-finite or beyond "
                    f"|q| < {Q_MAX:g}, |v| < {V_MAX:g}); last good state at t = {t:.6g} s: "
                    f"q = {np.array2string(q, precision=4)}, v = {np.array2string(v, precision=4)}."
                    " Lower the gains, check the torque limits, or shorten control_period",
                    time=t + dt,
                    last_state=(q.copy(), v.copy()),
                )
            q, v = qn, vn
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
