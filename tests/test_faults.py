"""Faults a robot stack meets: the controller stays finite, bounded, says so, and recovers.

Each case drives a scenario's plant (``make_plant``: its armature, damping and substeps) from a
loop of its own, measuring through the public ``update`` (the sample of the encoder possibly
faulty), and checks: every torque finite and within the limits, the controller's estimates
within their bounds, the health report, the fault and condition logs, and the tracking error
after the fault: back under 10x its value before the fault within 1.5 s of the fault's end.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

import supertwist as st
from supertwist.control.health.checks import (
    GUARDED,
    HIGH_INNOVATION,
    NONFINITE_SAMPLE,
    REACQUIRED,
    REACQUIRING,
    REACTION,
    SAMPLE_REPLACED,
    STALE_SAMPLE,
    HealthBounds,
    HealthConfig,
)
from supertwist.control.health.kernel import accept, rewind, sample_fault, snapshot
from supertwist.control.saturation import (
    FLAGS,
    NQ,
    NROWS,
    QREF,
    RIDE,
    SH_P,
    SH_V,
    STAGE,
    VREF,
    Y_ACC,
    Y_LAST,
)
from supertwist.sim.plants import make_plant

#: the fault's start [s]: after the start transient (paper: 2.7e-8 rad over [1.5, 2) s)
T0 = 2.0
#: a 16-bit-per-revolution encoder [rad]
ENC16 = 2 * math.pi / 2**16


class _Extra:
    """The scenario's disturbance plus an extra torque (an obstacle)."""

    time_only = False

    def __init__(self, base, extra):
        self.base, self.extra = base, extra

    def __call__(self, t, q, v):
        return np.asarray(self.base(t, q, v), dtype=float) + self.extra(t, q, v)


def _loop(name, T, y_fn=None, extra=None, over=(), health=None, sensor=None):
    sc = st.load_scenario(name, [*over, f"duration={T}"])
    ctrl = sc.make_controller()
    if health is not None:
        ctrl.health_config = health
    if extra is not None:
        sc.disturbance = _Extra(sc.disturbance, extra)
    plant = make_plant(sc)
    dt, sub = sc.control_period, int(sc.plant_substeps)
    ctrl.reset(0.0, plant.q.copy() if sensor is None else sensor(plant.q.copy()))
    log = {k: [] for k in ("t", "e", "ej", "qe", "tau", "status", "reaction", "v_hat", "d_hat",
                           "flags")}  # fmt: skip
    bounds = ctrl.health_bounds()
    for k in range(int(round(T / dt))):
        t = k * dt
        qd, vd, ad = sc.trajectory(t)
        y = plant.q.copy() if sensor is None else sensor(plant.q.copy())
        y = y if y_fn is None else y_fn(t, y)
        tau = ctrl.update(t, y, qd, vd, ad).copy()
        q_hat, v_hat, d_hat = ctrl.estimates
        ej = np.abs(plant.q - qd)
        for key, val in (("t", t), ("e", ej.max()), ("ej", ej), ("qe", np.abs(plant.q - q_hat)),
                         ("tau", tau), ("v_hat", v_hat),
                         ("d_hat", d_hat), ("flags", ctrl.out[FLAGS].astype(np.int64).copy()),
                         ("status", ctrl.health.status),
                         ("reaction", ctrl.health.reaction)):  # fmt: skip
            log[key].append(val)
        for i in range(sub):
            plant.hold(tau)
            assert plant.step(t + i * dt / sub, dt / sub), f"plant ran away at t = {t}"
    L = {k: np.array(v) for k, v in log.items()}
    assert np.isfinite(L["tau"]).all()
    assert (np.abs(L["tau"]) <= sc.robot.effort_limits + 1e-9).all()
    assert (np.abs(L["v_hat"]) <= bounds.v_max + 1e-9).all()
    assert (np.abs(L["d_hat"]) <= bounds.d_max + 1e-9).all()
    L["ctrl"], L["dt"] = ctrl, dt
    return L


def _back_within(L, t1, t0=T0):
    """How long after t1 [s] the error stays above 10x its max over the 0.5 s before t0."""
    t = L["t"]
    pre = L["e"][(t >= t0 - 0.5) & (t < t0)].max()
    bad = np.flatnonzero((t >= t1) & (L["e"] > 10 * pre))
    return t[bad[-1]] + L["dt"] - t1 if bad.size else 0.0


def _frozen(t0, t1, joints=None):
    held = {}

    def y_fn(t, q):
        if t0 <= t < t1:
            h = held.setdefault("y", q.copy())
            if joints is None:
                return h.copy()
            q[joints] = h[joints]
        return q

    return y_fn


def _blocked(t0, t1, j):
    held = {}

    def obstacle(t, q, v):
        out = np.zeros_like(q)
        if t0 <= t < t1:
            qb = held.setdefault("q", q[j])
            out[j] = -2e4 * (q[j] - qb) - 2e2 * v[j]
        return out

    return obstacle


@pytest.mark.parametrize(
    "name, joints",
    [("paper", None), ("paper", [0]), ("panda", [0]), ("panda", [1])],
    ids=["paper-every-encoder", "paper-joint1", "panda-joint1", "panda-joint2"],
)
def test_a_frozen_encoder_for_2_s_rides_stops_reacquires_and_tracks_again(name, joints):
    """Stale samples ride on the prediction for ride_time, then the stop reaction (feedback on
    the prediction, never gravity or hold); when the samples change the joint re-acquires and
    the error is back under 10x its value before the fault within 1.5 s. One frozen encoder is
    seen after stale_time, and its ride starts from the estimates the model carries from the
    last fresh sample: over the first 0.5 s of the ride the estimate stays within 0.15 rad of
    the arm (measured: paper 4.7e-3 and 7.8e-3, panda 0.018 and 0.099; from the observer's own
    state, seen after 50 ms and 0.7 s: 0.14 and 4.6-5.3 rad)."""
    t1 = T0 + 2.0
    L = _loop(name, t1 + 1.6, y_fn=_frozen(T0, t1, joints))
    ctrl, t, dt = L["ctrl"], L["t"], L["dt"]
    cfg = ctrl.health_config
    frozen = list(range(ctrl.n)) if joints is None else joints
    replaced = np.flatnonzero((L["flags"][:, frozen[0]] & SAMPLE_REPLACED) != 0)
    t_det = t[replaced[0]]  # (every joint: in a period; one: its sample repeated stale_time)
    assert T0 <= t_det <= T0 + (dt if joints is None else cfg.stale_time + 2 * dt)
    ride = (t >= t_det) & (t < t_det + 0.5)
    if joints is not None:
        assert L["qe"][ride][:, joints].max() <= 0.15
    log = {e["joint"]: e for e in ctrl.fault_log}
    assert set(log) == {ctrl.robot.joint_names[j] for j in frozen}
    for e in log.values():
        assert e["cause"] == "stale sample" and e["reaction"] == "stop"
        assert e["reaction_start"] == pytest.approx(e["start"] + cfg.ride_time, abs=2 * dt)
        assert e["reacquired"] is not None and t1 <= e["reacquired"] <= t1 + 3 * dt  # not latched
    assert set(L["reaction"]) <= {"none", "ride", "stop"}
    on = (t >= t_det) & (t < t1)
    assert set(L["reaction"][on]) == {"ride", "stop"}
    assert (L["reaction"][t >= t1 + 3 * dt] == "none").all()
    assert _back_within(L, t1) <= 1.5
    assert L["status"][-1] != "fault"


def test_every_panda_encoder_frozen_for_2_s_is_reacquired_and_tracks_again_within_2_5_s():
    """Without any position the panda drifts during the stop (3.0 rad here); after the samples
    return it comes back at its torque limits (1.4 s measured; 1.6 s in the fault table's
    loop), never latched. A real arm would brake instead (``reaction = "raise"``)."""
    t1 = T0 + 2.0
    L = _loop("panda", t1 + 2.6, y_fn=_frozen(T0, t1))
    ctrl = L["ctrl"]
    assert len(ctrl.fault_log) == ctrl.n and all(e["reacquired"] for e in ctrl.fault_log)
    assert _back_within(L, t1) <= 2.5


@pytest.mark.parametrize("name", ["paper", "panda"])
def test_a_joint_blocked_for_1_s_is_a_plant_condition_and_never_switches_feedback_off(name):
    """An obstacle holds joint 1 for 1 s: flagged and logged (beyond the windup guard), the
    integrator held; no sensor fault, no reaction, the measurement always used; back under 10x
    the error before within 1.5 s of the release, and no swing at the release (the joint
    restarts as it moves back: the torque built against the obstacle goes; without that
    restart the panda's joint 1 swung 2.5 rad)."""
    t1 = T0 + 1.0
    L = _loop(name, t1 + 1.6, extra=_blocked(T0, t1, 0))
    ctrl, t = L["ctrl"], L["t"]
    assert ctrl.fault_log == []
    assert (L["reaction"] == "none").all()
    assert not (L["flags"] & (SAMPLE_REPLACED | REACTION)).any()
    assert (L["flags"][(t >= T0) & (t < t1), 0] & GUARDED).any()
    blocked = [e for e in ctrl.condition_log
               if e["joint"] == ctrl.robot.joint_names[0] and e["start"] >= T0]  # fmt: skip
    assert blocked and blocked[0]["start"] < t1
    assert "tracking error beyond the windup guard (integrator held)" in blocked[0]["condition"]
    assert _back_within(L, t1) <= 1.5
    during = L["e"][(t >= T0) & (t < t1)].max()
    assert L["e"][t >= t1].max() <= 1.25 * during  # (measured: paper 1.15x, panda 0.42x)


def test_the_panda_on_a_rotor_inertia_plant_with_an_undeclared_16_bit_encoder():
    """Armature 0.1 kg m^2 and damping 1 N m s/rad on every joint, 1e-4 s substeps, a 16-bit
    encoder the controller is not told of: quantisation is not a fault (the learned innovation
    threshold); with the nominal rotor inertia declared ("auto" over [0, 0.1]) the worst-joint
    rms over the second half is <= 2e-3 rad."""
    rotor = ["plant.armature=0.1", "plant.damping=1.0", "plant_substeps=10"]
    auto = ['robot.armature="auto"', "uncertainty.armature=[0.0, 0.1]"]
    none = ["robot.armature=0", "uncertainty.armature=[0.0, 0.0]"]  # (the URDF's model)
    for sets in ([*rotor, *none], [*rotor, *auto]):
        sensor = st.Sensor(resolution=ENC16)
        L = _loop("panda", 5.0, over=sets, sensor=sensor)
        assert L["ctrl"].fault_log == []  # (no ride at all, so nothing latched)
        assert not (L["flags"] & SAMPLE_REPLACED).any()
    half = L["t"] >= 2.5
    rms = np.sqrt(np.mean(L["ej"][half] ** 2, axis=0))
    assert rms.max() <= 2e-3


def test_an_absurd_sample_is_replaced_and_does_not_poison_the_controller():
    def y_fn(t, q):
        return q + (1e300 if abs(t - 1.0) < 5e-4 else 0.0)

    L = _loop("panda", 2.0, y_fn=y_fn)
    k = int(np.argmin(np.abs(L["t"] - 1.0)))
    assert L["status"][k] == "degraded" and (L["flags"][k] & SAMPLE_REPLACED).all()
    assert L["e"][L["t"] > 1.0].max() < 1e-3
    assert L["status"][-1] == "ok" and L["ctrl"].fault_log == []


def test_a_50_ms_dropout_is_ridden_through_on_the_prediction_without_a_fault():
    L = _loop("panda", 3.0, y_fn=_frozen(T0, T0 + 0.05))
    t = L["t"]
    window = (t > T0) & (t < T0 + 0.05)  # (the sample at T0 is fresh, then repeated)
    assert (L["flags"][window] & SAMPLE_REPLACED).all()  # every joint rides, every period
    assert L["ctrl"].fault_log == []  # (shorter than fault_periods)
    assert L["e"][window].max() < 5e-3  # (the prediction's drift: 1.0e-3 rad measured)
    assert _back_within(L, T0 + 0.05) <= 0.2


def test_a_nan_sample_rides_on_the_prediction_when_allowed_and_is_rejected_otherwise():
    def y_fn(t, q):
        if T0 <= t < T0 + 0.01:
            q[0] = math.nan
        return q

    L = _loop("panda", 3.0, y_fn=y_fn, health=HealthConfig(nonfinite="ride"))
    window = (L["t"] >= T0) & (L["t"] < T0 + 0.01)
    assert (L["flags"][window, 0] & (NONFINITE_SAMPLE | SAMPLE_REPLACED)).all()
    assert not (L["flags"][window, 1:] & SAMPLE_REPLACED).any()
    assert _back_within(L, T0 + 0.01) <= 0.2
    sc = st.load_scenario("panda", ["duration=0.1"])
    ctrl = sc.make_controller()
    ctrl.reset(0.0, sc.q0)
    qd, vd, ad = sc.trajectory(0.0)
    y = np.array(sc.q0, dtype=float)
    y[0] = math.nan
    with pytest.raises(st.ConfigError, match="not finite"):
        ctrl.update(0.0, y, qd, vd, ad)


def test_model_mismatch_is_not_a_fault_and_the_adaptive_observer_carries_a_payload():
    """2 kg on the panda's flange (the gains assume 0.5 kg), both observers started from a bound
    L = 10, far below the derived one (438 for this plant): the fixed observer (``hosm``) no
    longer tracks (0.39 rad) and the innovation flags it, but no sample is replaced and nothing
    is a fault (feedback stays on); the adaptive observer raises its bound and tracks (1.1e-5).
    A 30 kg payload is beyond the shoulder's 87 N m: simulate warns before it runs, whether the
    gains are derived for it or still designed for 0.5 kg."""
    low = ["plant.payload=2.0", "observer.L=10.0"]
    fixed = _loop("panda", 1.5, over=[*low, 'observer.type="hosm"'])
    late = fixed["t"] > 1.0
    assert not (fixed["flags"] & SAMPLE_REPLACED).any() and fixed["ctrl"].fault_log == []
    assert (fixed["flags"][late] & HIGH_INNOVATION).any() and fixed["e"][late].max() > 0.1
    assert (fixed["reaction"] == "none").all()
    adaptive = _loop("panda", 1.5, over=low)
    assert (adaptive["status"][late] == "ok").all() and adaptive["e"][late].max() < 1e-4
    for box in ([], ["uncertainty.payload=0.5"]):
        sc = st.load_scenario("panda", ["plant.payload=30.0", *box, "duration=0.01"])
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
    ctrl.health_config = HealthConfig(reaction="raise", ride_time=0.02)
    ctrl.reset(0.0, sc.q0)
    y0 = np.array(sc.q0, float)
    with pytest.raises(st.FaultError, match="sensor fault") as ei:
        for k in range(2000):
            qd, vd, ad = sc.trajectory(k * sc.control_period)
            ctrl.update(k * sc.control_period, y0, qd, vd, ad)  # a frozen encoder
    assert k * sc.control_period < 0.1  # (the reference moves 3 quanta, then 0.02 s of ride)
    assert ei.value.health.status == "fault" and ei.value.health.faulty_joints
    assert len(ei.value.state) == 3
    assert ctrl.fault_log and ctrl.fault_log[0]["reaction"] == "raise"


def test_bad_health_settings_are_refused():
    sc = st.load_scenario("paper", ["duration=0.1"])
    obs = st.HOSMObserver(sc.robot, 1e-4)
    bad = [({"reaction": "panic"}, "fault reaction"), ({"max_gap": 0.0}, "max_gap"),
           ({"ride_time": 0.0}, "ride_time"), ({"nonfinite": "skip"}, "nonfinite"),
           ({"learn_factor": -1.0}, "learn_factor"), ({"windup_guard": math.nan}, "windup_guard"),
           ({"fault_periods": 0}, "fault_periods")]  # fmt: skip
    for kw, match in bad:
        with pytest.raises(st.ConfigError, match=match):
            st.NTSTController(sc.robot, 1e-4, obs, health=HealthConfig(**kw))  # type: ignore[arg-type]


def _bounds(n=2, **kw):
    z = np.zeros(n)
    return HealthBounds(v_max=np.full(n, 10.0), d_max=np.full(n, 1e3), w_max=np.full(n, 1e3),
                        innovation=np.full(n, 1e-6), reject=np.full(n, 0.5),
                        quantum=np.full(n, 1e-4), guard=z + 0.1, **kw).matrix()  # fmt: skip


def test_a_repeated_sample_is_stale_only_while_the_reference_moves():
    """A joint slowed by friction repeats its sample while its reference barely moves: not a
    fault, however long; the same repeats while the reference moves 3 quanta are stale once
    the prediction has left the sample."""
    HB = _bounds(stale_periods=50.0, stale_counts=3.0)
    out = np.zeros((NROWS, 2))
    out[Y_LAST], out[Y_ACC], out[QREF] = 0.1, 0.1, np.nan
    for k in range(1000):  # the reference creeps 2 quanta over 1000 periods
        assert sample_fault(out, HB, 0, 0.1, (2e-4 * k / 1000, 0.0), 0.1 + 1e-3, 0.0, 1e-3,
                            False) == 0  # fmt: skip
    assert out[NQ, 0] == 1000
    flags = sample_fault(out, HB, 0, 0.1, (1e-3, 0.0), 0.1 + 1e-3, 0.0, 1e-3, False)  # 10 quanta
    assert flags & STALE_SAMPLE and flags & SAMPLE_REPLACED


@pytest.mark.parametrize(
    "v, vr, stale",
    [(0.5, 0.6, True), (0.0, 0.6, False), (-0.055, -0.2, False)],
    ids=["moving", "held", "not-as-commanded"],
)
def test_a_sample_that_stops_is_stale_at_the_window_when_the_joint_was_moving(v, vr, stale):
    """At the end of the stale window the velocity estimate of the last fresh sample decides
    (the observer's prediction follows a frozen sample): a joint moving at 0.5 rad/s as its
    reference (0.6 rad/s) whose sample stops while its reference moves on is stale after
    exactly stale_periods; a joint held still (an obstacle) whose sample stops is not, nor one
    whose velocity did not follow its reference (a joint stuck by friction that was not
    tracking). The shadow carries the last fresh estimates on the model meanwhile, and the
    ride starts from it (``rewind``); the test keeps using that velocity after the window."""
    HB = _bounds(stale_periods=50.0, stale_counts=3.0)
    out, Z, X = np.zeros((NROWS, 2)), np.zeros((3, 2)), np.zeros((1, 2))
    Z[:, 0], X[0, 0] = (0.1, v, 0.2), 7.0  # the estimates at the last fresh sample
    snapshot(Z, X, out, 0, (0, 1, 2), 1)
    out[Y_LAST], out[Y_ACC], out[QREF], out[VREF] = 0.1, 0.1, 0.0, vr
    Z[:, 0], X[0, 0] = (0.1, 0.0, 5.0), -3.0  # the observer followed the repeated sample
    f0, ho = 1.0, 1e-3
    for k in range(1, 51):
        flags = sample_fault(out, HB, 0, 0.1, (1e-3 * k, vr), 0.1, f0, ho, False)  # (pred = y)
        assert bool(flags & STALE_SAMPLE) == (stale and k == 50), k
    assert out[NQ, 0] == 50
    T = 50 * ho  # the shadow: v + (f0 + d) t, its position integrated by the same steps
    assert out[SH_V, 0] == pytest.approx(v + (f0 + 0.2) * T)
    assert out[SH_P, 0] == pytest.approx(0.1 + v * T + (f0 + 0.2) * ho * ho * 50 * 51 / 2)
    rewind(Z, X, out, 0, (0, 1, 2), 1)  # (only from a shadow of a joint moving as commanded)
    want = (out[SH_P, 0], out[SH_V, 0], 0.2, 7.0) if stale else (0.1, 0.0, 5.0, -3.0)
    assert (Z[0, 0], Z[1, 0], Z[2, 0], X[0, 0]) == want


def test_reacquisition_restarts_the_estimates_at_the_measurement_over_two_samples():
    """After a ride: the first fresh sample puts q_hat at y, the second gives the velocity
    from the two samples; every other observer row restarts, the disturbance estimate kept."""
    HB = _bounds()
    out = np.zeros((NROWS, 2))
    out[RIDE, 0] = 300.0  # (joint 0 rode for 300 periods)
    Z = np.arange(1.0, 11.0).reshape(5, 2)  # five state rows (a filtering observer's count)
    rows, h = (0, 1, 2), 1e-3
    d0 = Z[2, 0]
    f1 = accept(Z, 0, 0.3, 0.3, 0.2, out, HB, rows, h, h)  # the prediction drifted 0.2 rad
    assert f1 & REACQUIRING and out[STAGE, 0] == 1.0 and out[RIDE, 0] == 0.0 and Z[0, 0] == 0.3
    f2 = accept(Z, 0, 0.302, 0.3, 0.0, out, HB, rows, h, h)
    assert f2 & REACQUIRED and out[STAGE, 0] == 0.0
    np.testing.assert_allclose(Z[:, 0], [0.302, 2.0, d0, 0.0, 0.0])
    np.testing.assert_array_equal(Z[:, 1], np.arange(2.0, 11.0, 2.0))  # the other joint kept
