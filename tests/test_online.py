"""Setpoints that arrive online: the live source, the scenario form, the limits, a closed loop."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest

import supertwist as st
from supertwist.control.gains.derivation import surface_beta
from supertwist.errors import ConfigError
from supertwist.scenarios import build_scenario
from supertwist.sim.online import (
    MotionLimits,
    OnlineSetpoints,
    OnlineWaypoints,
    envelope_trajectory,
    setpoint_bounds,
)

DT = 1e-3
LIM = MotionLimits.of(0.6, 1.5, 5.0, 7)


@pytest.fixture(scope="module")
def panda():
    return st.load_scenario("panda-enc16")


def goals_every_half_second(offset: np.ndarray, count: int = 10, seed: int = 1):
    rng = np.random.default_rng(seed)
    return offset + rng.uniform(-0.3, 0.3, (count, offset.size)), 0.5 * np.arange(count)


def jerk(A: np.ndarray) -> np.ndarray:
    return np.diff(A, axis=0) / DT


def assert_within(V, A, lim: MotionLimits):
    tol = 1 + 1e-9
    assert np.all(np.abs(V) <= lim.velocity * tol)
    assert np.all(np.abs(A) <= lim.acceleration * tol)
    assert np.all(np.abs(jerk(A)) <= lim.jerk * tol)


def test_live_source_equals_the_scenario_form(panda):
    off = np.array(panda.config["trajectory"]["offset"])
    goals, arrivals = goals_every_half_second(off)
    form = OnlineWaypoints(off, goals, arrivals, 0.6, 1.5, 5.0)
    live = OnlineSetpoints(off, DT, LIM)
    steps = 9000
    Q, V, A = np.zeros((3, steps, 7))
    for k in range(steps):
        i = np.flatnonzero(np.isclose(arrivals, k * DT))
        if i.size:
            live.push(goals[i[0]])
        Q[k], V[k], A[k] = live.step()
    Qf, Vf, Af = form.sample(DT * np.arange(steps))
    assert np.abs(Q - Qf).max() < 1e-9 and np.abs(V - Vf).max() < 1e-9
    assert np.abs(A - Af).max() < 1e-8
    assert np.abs(Q[-1] - goals[-1]).max() < 1e-9  # the last goal is reached, at rest
    assert np.abs(V[-1]).max() < 1e-12
    assert_within(V, A, LIM)
    assert np.abs(A).max() > 0.999 * 1.5  # the limits are reached, not just respected


def test_trajectory_message_points_are_reached_in_order():
    src = OnlineSetpoints([0.0, 0.0], DT, MotionLimits.of(1.0, 2.0, 10.0, 2))
    msg = {"points": [{"positions": [0.5, -0.2]}, {"positions": [0.1, 0.3], "velocities": None}]}
    src.push_message(msg)
    Q = np.array([src.step()[0] for _ in range(6000)])
    first = np.flatnonzero(np.abs(Q - [0.5, -0.2]).max(axis=1) < 1e-9)
    assert first.size and first[0] < 3000  # the first point, then
    np.testing.assert_allclose(Q[-1], [0.1, 0.3], atol=1e-9)  # the second


def test_bounds_are_the_limits_and_the_envelope_reaches_them():
    b = setpoint_bounds(LIM)
    np.testing.assert_array_equal(b.acceleration, LIM.acceleration)
    lo, hi = -np.ones(7), np.ones(7)
    env = envelope_trajectory(LIM, lo, hi, goals=20)
    _, V, A = env.sample(DT * np.arange(10_000))
    assert_within(V, A, LIM)
    assert np.abs(A).max() > 0.999 * 1.5 and np.abs(jerk(A)).max() > 0.99 * 5.0


def test_auto_beta_takes_the_speed_scale_from_the_limits_of_an_online_source():
    """Rest-to-rest samples of a nearly still joint give a large max|a| / max|v|; the limits'
    a_max / v_max is the speed scale of a source that declares them."""
    env = envelope_trajectory(LIM, -0.01 * np.ones(7), 0.01 * np.ones(7), goals=10)
    _, V, A = env.sample(DT * np.arange(5000))
    sampled = (np.abs(A).max(axis=0) / np.abs(V).max(axis=0)).max()
    omega = (LIM.acceleration / LIM.velocity).max()
    assert sampled > 2 * omega  # (the samples alone would overstate it)
    r, e = 3 / 5, 0.05
    expected = (omega * e ** (1 - r) / (1 - r)) ** (1 / r)
    assert surface_beta(env, 5.0, 5, 3, e_ref=e) == pytest.approx(expected, rel=1e-12)
    samples_only = surface_beta(env.sample, 5.0, 5, 3, e_ref=e)  # (a bare function: samples)
    assert samples_only > 1.5 * expected


def test_scenario_form_round_trips_and_refuses_bad_tables():
    form = OnlineWaypoints([0.0], [[0.3], [0.1]], [0.0, 1.0], 1.0, 2.0, 10.0)
    cfg = form.to_config()
    assert cfg.pop("type") == "online"
    np.testing.assert_array_equal(OnlineWaypoints(**cfg).sample([0.7])[0], form.sample([0.7])[0])
    with pytest.raises(ConfigError, match="2 goals for 1 arrival"):
        OnlineWaypoints([0.0], [[0.3], [0.1]], [0.0], 1.0, 2.0, 10.0)
    with pytest.raises(ConfigError, match="strictly increasing"):
        OnlineWaypoints([0.0], [[0.3], [0.1]], [1.0, 1.0], 1.0, 2.0, 10.0)
    with pytest.raises(ConfigError, match="max_jerk must be finite and > 0"):
        OnlineWaypoints([0.0], [[0.3]], [0.0], 1.0, 2.0, 0.0)
    with pytest.raises(ConfigError, match="cannot reach the goal"):
        OnlineWaypoints([0.0], [[2.0]], [0.0], 1.0, 2.0, 10.0, min_position=-1, max_position=1)


def test_online_goals_every_half_second_on_panda_enc16(panda):
    """Gains derived from the limits (no goal known in advance): tracks within 1e-3 rad."""
    base = panda.config
    off = np.array(base["trajectory"]["offset"])
    # C and L: the derivation run on the envelope of the source's limits over the goals' range
    env = envelope_trajectory(LIM, off - 0.3, off + 0.3, goals=40)
    ecfg = copy.deepcopy(base)
    ecfg["trajectory"], ecfg["duration"] = env.to_config(), 20.0
    ecfg["observer"]["L"] = ecfg["controller"]["C"] = "auto"
    ecfg["gains"].pop("derived", None)
    derived = build_scenario(ecfg, "envelope").config
    # beta: the speed scale of the limits, max a_max / v_max
    vmax, amax = LIM.velocity, LIM.acceleration
    beta = surface_beta(
        lambda ts: (np.zeros((len(ts), 7)), np.tile(vmax, (len(ts), 1)),
                    np.tile(amax, (len(ts), 1))),
        1.0, 5, 3, e_ref=0.05,
    )  # fmt: skip
    goals, arrivals = goals_every_half_second(off)
    cfg = copy.deepcopy(base)
    cfg["trajectory"] = OnlineWaypoints(off, goals, arrivals, 0.6, 1.5, 5.0).to_config()
    cfg["observer"]["L"] = derived["observer"]["L"]
    cfg["controller"]["C"] = derived["controller"]["C"]
    cfg["surface"]["beta"] = beta
    cfg["gains"].pop("derived", None)
    sc = build_scenario(cfg, "panda-enc16-online")
    ctrl = sc.controller
    ctrl.health_config = dataclasses.replace(ctrl.health_config, reaction="raise")  # no fault
    r = st.simulate(sc)
    assert_within(r.v_des, r.a_des, LIM)
    worst = max(st.compute_metrics(r).rms_error)
    assert worst <= 1e-3, worst
    assert ctrl.health.status != "fault"


def test_the_online_type_runs_from_a_toml_file_with_the_module_as_plugin(tmp_path):
    import tomli_w

    from supertwist.cli import main

    cfg = copy.deepcopy(st.load_scenario("paper").config)
    cfg["trajectory"] = OnlineWaypoints([0.3, 0.7], [[0.5, 0.5], [0.2, 0.9]], [0.0, 0.1],
                                        1.0, 5.0, 50.0).to_config()  # fmt: skip
    cfg["duration"] = 1.0
    for table, key in (("observer", "L"), ("controller", "C"), ("surface", "beta")):
        cfg[table].pop(key, None) if cfg[table].get(key) == "auto" else None
    cfg.get("gains", {}).pop("derived", None)
    path = tmp_path / "online.toml"
    path.write_text(tomli_w.dumps({k: v for k, v in cfg.items() if v is not None}))
    out = tmp_path / "run"
    argv = ["--plugin", "supertwist.sim.online", "run", str(path), "--out", str(out)]
    assert main([*argv, "--quiet", "--no-figures"]) == 0
    assert 'type = "online"' in (out / "scenario.toml").read_text()
    r = st.SimResult.load(out)
    np.testing.assert_allclose(r.q_des[-1], [0.2, 0.9], atol=1e-6)  # the second goal, reached
