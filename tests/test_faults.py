"""Faults a robot stack meets: the controller stays finite, bounded, says so, and recovers.

Each case drives a scenario's plant from a loop of its own (``st.Plant``, the sample of the
encoder possibly faulty) and checks: every torque finite and within the limits, the
controller's estimates within their bounds, the health report's status, and the tracking
error after the fault.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

import supertwist as st
from supertwist.control.health.checks import HealthConfig


def _loop(name, T, y_fn=None, extra=None, over=(), health=None):
    sc = st.load_scenario(name, [*over, f"duration={T}"])
    ctrl = sc.make_controller()
    if health is not None:
        ctrl.health_config = health
    dist = sc.disturbance
    if extra is not None:
        base = dist

        def dist(t, q, v):
            return base(t, q, v) + extra(t, q, v)

    plant = st.Plant(sc.plant, dist)
    plant.set_state(np.array(sc.q0, float), np.array(sc.v0, float))
    dt = sc.control_period
    ctrl.reset(0.0, plant.q.copy())
    log = {k: [] for k in ("t", "e", "tau", "status", "reaction", "v_hat", "d_hat")}
    bounds = ctrl.health_bounds()
    for k in range(int(round(T / dt))):
        t = k * dt
        qd, vd, ad = sc.trajectory(t)
        y = plant.q.copy() if y_fn is None else y_fn(t, plant.q.copy())
        tau = ctrl.update(t, y, qd, vd, ad)
        _, v_hat, d_hat = ctrl.estimates
        log["t"].append(t)
        log["e"].append(np.abs(plant.q - qd).max())
        log["tau"].append(tau)
        health = ctrl.health
        log["status"].append(health.status)
        log["reaction"].append(health.reaction)
        log["v_hat"].append(v_hat)
        log["d_hat"].append(d_hat)
        plant.hold(tau)
        assert plant.step(t, dt), f"plant ran away at t = {t}"
    L = {k: np.array(v) for k, v in log.items()}
    assert np.isfinite(L["tau"]).all()
    assert (np.abs(L["tau"]) <= sc.robot.effort_limits + 1e-9).all()
    assert (np.abs(L["v_hat"]) <= bounds.v_max + 1e-9).all()
    assert (np.abs(L["d_hat"]) <= bounds.d_max + 1e-9).all()
    return L


def _first(L, status):
    idx = [i for i, s in enumerate(L["status"]) if s == status]
    return L["t"][idx[0]] if idx else None


def _frozen(t0, t1):
    held = {}

    def y_fn(t, q):
        if t0 <= t < t1:
            return held.setdefault("y", q.copy()).copy()
        return q

    return y_fn


def test_stuck_encoder_mid_run_is_a_fault_within_10_ms_and_tracking_recovers():
    """Paper arm at 10 kHz: the encoder repeats one sample for 0.2 s, then works again."""
    L = _loop("paper", 3.0, y_fn=_frozen(1.0, 1.2))
    t_fault = _first(L, "fault")
    assert t_fault is not None and 1.0 < t_fault <= 1.0 + 0.011  # 100 periods of 1e-4 s
    in_fault = L["status"] == "fault"
    assert (L["reaction"][in_fault] == "gravity").all()  # the default reaction
    assert (L["reaction"][~in_fault] == "none").all()
    late = L["t"] > 2.2
    assert L["e"][late].max() < 5e-3  # within 1 s of the fault's end
    assert L["status"][-1] == "ok"


def test_stuck_encoder_from_t0_panda_is_a_fault_within_0_11_s_and_the_state_stays_bounded():
    """Panda at 1 kHz, the encoder frozen from the start: no estimate runs away (bounded)."""
    L = _loop("panda", 1.5, y_fn=_frozen(0.0, 99.0))
    t_fault = _first(L, "fault")
    assert t_fault is not None and t_fault <= 0.11
    assert set(L["status"][L["t"] > t_fault + 0.01]) == {"fault"}  # it latches


def test_brakes_on_for_one_second_then_released_recovers_within_two_seconds():
    """The arm held still (brakes), the encoder reads it truly, the controller pushes."""

    def brakes(t, q, v):
        return -5e3 * v if 1.0 <= t < 2.0 else np.zeros_like(q)

    L = _loop("paper", 4.5, extra=brakes)
    assert _first(L, "fault") is not None
    assert L["e"][L["t"] > 4.0].max() < 5e-3  # 1 rad off when released; back within 2 s


def test_joint_blocked_for_one_second_recovers_within_one_second_of_release():
    """An obstacle holds joint 1 of the paper arm for 1 s; the windup guard stops w growing."""
    qb = {}

    def obstacle(t, q, v):
        out = np.zeros_like(q)
        if 1.0 <= t < 2.0:
            qb.setdefault("q", q[0])
            out[0] = -2e4 * (q[0] - qb["q"]) - 2e2 * v[0]
        return out

    L = _loop("paper", 3.5, extra=obstacle)
    assert L["e"][L["t"] > 3.0].max() < 1e-4
    # without the guard the integrator winds up and the arm is still 0.4 rad off 1 s later
    no_guard = _loop("paper", 3.5, extra=obstacle, health=HealthConfig(windup_guard=0.0))
    assert no_guard["e"][no_guard["t"] > 3.0].max() > 0.1


def test_one_absurd_sample_is_replaced_and_does_not_poison_the_controller():
    def y_fn(t, q):
        return q + (1e300 if abs(t - 1.0) < 5e-4 else 0.0)

    L = _loop("panda", 2.0, y_fn=y_fn)
    k = int(np.argmin(np.abs(L["t"] - 1.0)))
    assert L["status"][k] == "degraded"
    assert L["e"][L["t"] > 1.0].max() < 1e-3
    assert L["status"][-1] == "ok"


def test_a_50_ms_dropout_of_stale_samples_is_ridden_through_on_the_prediction():
    L = _loop("panda", 2.0, y_fn=_frozen(1.0, 1.05))
    window = (L["t"] >= 1.0) & (L["t"] < 1.2)
    assert L["e"][window].max() < 1e-3  # (the first release: a 0.22 rad excursion)
    assert "degraded" in set(L["status"][window]) and _first(L, "fault") is None


def test_a_payload_beyond_the_design_is_reported_and_an_infeasible_one_warned():
    """2 kg on the panda's flange (the gains assume 0.5 kg): joint 5 no longer tracks; the
    report says degraded (innovation above threshold) for as long as it lasts. A 30 kg payload
    is beyond the wrist's 12 N m: simulate warns before it runs (the gains still designed for
    0.5 kg: derived for 30 kg they are not valid at 1 kHz, and building the scenario says so)."""
    L = _loop("panda", 1.5, over=["plant.payload=2.0"])
    late = L["t"] > 1.0
    assert (L["status"][late] != "ok").mean() > 0.9
    with pytest.raises(st.ConfigError, match="largest usable period"):
        st.load_scenario("panda", ["plant.payload=30.0", "duration=0.01"])
    sc = st.load_scenario(
        "panda", ["plant.payload=30.0", "uncertainty.payload=0.5", "duration=0.01"]
    )
    with pytest.warns(st.FeasibilityWarning, match=r"panda_joint\d needs .* N m .* limit"):
        st.simulate(sc)


def test_a_long_gap_costs_one_update_and_restarts_the_observer():
    sc = st.load_scenario("panda", ["duration=0.1"])
    ctrl = sc.make_controller()
    qd, vd, ad = sc.trajectory(0.0)
    ctrl.reset(0.0, sc.q0)
    ctrl.update(0.0, sc.q0, qd, vd, ad)
    t0 = time.perf_counter()
    tau = ctrl.update(100.0, sc.q0, qd, vd, ad)  # 100 s later
    tau2 = ctrl.update(1.7e9, sc.q0, qd, vd, ad)  # epoch seconds after reset(0.0)
    assert time.perf_counter() - t0 < 1.0  # (before: 2.6 s, and forever)
    assert np.isfinite(tau).all() and np.isfinite(tau2).all()
    np.testing.assert_array_equal(ctrl.estimates[1], 0.0)  # the observer restarted at y
    strict = sc.make_controller()
    strict.health_config = HealthConfig(gap_policy="raise")
    strict.reset(0.0, sc.q0)
    strict.update(0.0, sc.q0, qd, vd, ad)
    with pytest.raises(st.FaultError, match="more than max_gap"):
        strict.update(100.0, sc.q0, qd, vd, ad)


def test_raise_reaction_carries_the_health_report_and_the_state():
    sc = st.load_scenario("paper", ["duration=0.5"])
    ctrl = sc.make_controller()
    ctrl.health_config = HealthConfig(reaction="raise")
    ctrl.reset(0.0, sc.q0)
    y0 = np.array(sc.q0, float)
    with pytest.raises(st.FaultError) as ei:
        for k in range(2000):
            qd, vd, ad = sc.trajectory(k * sc.control_period)
            ctrl.update(k * sc.control_period, y0, qd, vd, ad)  # a frozen encoder
    assert ei.value.health.status == "fault" and ei.value.health.faulty_joints
    assert len(ei.value.state) == 3


def test_bad_health_settings_are_refused():
    sc = st.load_scenario("paper", ["duration=0.1"])
    obs = st.HOSMObserver(sc.robot, 1e-4)
    with pytest.raises(st.ConfigError, match="fault reaction"):
        st.NTSTController(sc.robot, 1e-4, obs, health=HealthConfig(reaction="panic"))  # type: ignore[arg-type]
    with pytest.raises(st.ConfigError, match="max_gap"):
        st.NTSTController(sc.robot, 1e-4, obs, health=HealthConfig(max_gap=0.0))


def test_a_joint_leaving_a_fault_restarts_every_estimate_row():
    """As a reset does: every state row of the joint 0 (a filter's too), q_hat = y."""
    from supertwist.control.period import _count_faults
    from supertwist.control.saturation import FCOUNT, NROWS, Y_LAST

    out = np.zeros((NROWS, 2))
    out[FCOUNT, 0] = 5.0  # joint 0 in fault (nfault = 5)
    out[Y_LAST, 0] = 0.1
    Z = np.arange(1.0, 11.0).reshape(5, 2)  # five state rows (the filtering observer's count)
    y_prev = np.array([0.1, 0.2])
    in_fault = _count_faults(out, 0, 0.3, 0, 5, Z, 0, y_prev)  # a clean period, a new sample
    assert not in_fault and out[FCOUNT, 0] == 4.0
    np.testing.assert_array_equal(Z[:, 0], [0.3, 0.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(Z[:, 1], np.arange(2.0, 11.0, 2.0))  # the other joint kept
    assert y_prev[0] == 0.3
