"""Disturbances, sensor, results, metrics, scenario overrides."""

from __future__ import annotations

import numpy as np
import pytest

import supertwist as st
from supertwist.analysis.metrics import settling_time
from supertwist.scenarios import builtin_scenarios, parse_overrides
from supertwist.sim.disturbances import disturbance_from_config


def test_disturbance_terms_sum():
    d = disturbance_from_config(
        [
            {"type": "sinusoid", "amplitude": 0.5, "frequency": 2.0, "phase": [0.0, np.pi / 2]},
            {"type": "constant", "value": [1.0, -1.0]},
            {"type": "friction", "viscous": 0.2, "coulomb": 0.3, "v_smooth": 1e-6},
        ],
        2,
    )
    t, q, v = 0.7, np.zeros(2), np.array([2.0, -1.0])
    expect = (
        0.5 * np.sin(2 * t + np.array([0.0, np.pi / 2]))
        + np.array([1.0, -1.0])
        - (0.2 * v + 0.3 * np.sign(v))
    )
    np.testing.assert_allclose(d(t, q, v), expect, atol=1e-12)
    again = disturbance_from_config(d.to_config()["terms"], 2)
    np.testing.assert_allclose(again(t, q, v), d(t, q, v))


@pytest.mark.parametrize(
    ("cfg", "match"),
    [
        ([{"type": "gust"}], "unknown type 'gust'"),
        ([{"type": "constant", "value": [1.0, 2.0, 3.0]}], "value has 3 values; the robot has 2"),
        ([{"type": "friction", "viscous": -1.0}], r"viscous: expected a number >= 0"),
        ([{"type": "friction", "visc": 1.0}], r"unknown keys \['visc'\]; valid keys: \["),
        ([{"type": "sinusoid", "amplitude": 1.0}], "frequency"),
    ],
)
def test_bad_disturbances(cfg, match):
    with pytest.raises(st.ConfigError, match=match):
        disturbance_from_config(cfg, 2)


def test_callable_disturbance_reaches_the_plant():
    sc = st.load_scenario("paper", ["duration=0.01"])
    sc.disturbance = lambda t, q, v: np.array([3.0, -2.0])
    r = st.simulate(sc)
    np.testing.assert_array_equal(r.tau_dist[-1], [3.0, -2.0])


def test_sensor_validation():
    with pytest.raises(st.ConfigError, match="noise_std"):
        st.Sensor(noise_std=-1.0)
    with pytest.raises(st.ConfigError, match="resolution"):
        st.Sensor(resolution=float("nan"))


def test_result_roundtrip_and_missing(tmp_path):
    r = st.simulate(st.load_scenario("paper", ["duration=0.01"]))
    r.save(tmp_path)
    back = st.SimResult.load(tmp_path)
    for k in st.sim.SIGNALS:
        np.testing.assert_array_equal(getattr(back, k), getattr(r, k))
    assert back.meta["robot"]["source"] == "paper_2dof"
    assert back.load_robot().dof == 2
    with pytest.raises(st.ConfigError, match="no result at"):
        st.SimResult.load(tmp_path / "nothing")


def test_settling_time():
    t = np.linspace(0, 1, 11)
    err = np.column_stack([np.r_[np.ones(5), np.zeros(6)], np.ones(11), np.zeros(11)])
    assert settling_time(t, err, 0.5) == [pytest.approx(0.5), None, 0.0]


def test_parse_overrides():
    got = parse_overrides(["surface.p=7", "duration=2", "robot.source=panda", "a.b.c=[1, 2]"])
    assert got == {"surface": {"p": 7}, "duration": 2, "robot": {"source": "panda"},
                   "a": {"b": {"c": [1, 2]}}}  # fmt: skip
    with pytest.raises(st.ConfigError, match="key=value"):
        parse_overrides(["surface.p"])


def test_builtin_scenarios_listed():
    names = builtin_scenarios()
    assert {"paper", "paper-tuned"} <= set(names)


def test_levant_observer_from_scenario():
    sc = st.load_scenario("paper", ["duration=0.01", "observer.type='levant'"])
    assert isinstance(sc.controller.observer, st.LevantDifferentiator)
    with pytest.raises(st.ConfigError, match="unknown observer type"):
        st.load_scenario("paper", ["observer.type='kalman'"])
    # "auto" derives the model error's bound, which Levant's differentiator does not see (with
    # it: 1.2 rad on both arms); refused by name, also when a type switch carries it over
    for name, sets in (("paper", ["observer.L='auto'"]), ("panda", [])):
        with pytest.raises(st.ConfigError, match=r"levant has no model .* give \[observer\] L"):
            st.load_scenario(name, ["duration=0.01", "observer.type='levant'", *sets])
