"""Baseline controllers: registered, documented, the laws they claim, oracle labelled."""

from __future__ import annotations

import numpy as np
import pytest

import supertwist as st
from supertwist.control.laws.baselines import (
    BASELINE_DEFAULTS,
    ComputedTorquePD,
    SlidingModeController,
)
from supertwist.control.registry import CONTROLLERS

BASELINES = sorted(BASELINE_DEFAULTS)


@pytest.fixture(scope="module")
def short():
    return st.load_scenario("paper", ["duration=0.3"])


def test_every_baseline_is_registered_with_a_docstring():
    for name in [*BASELINES, "ntstc"]:
        assert name in CONTROLLERS, name
    for cls in (ComputedTorquePD, SlidingModeController):
        assert "tau" in (cls.__doc__ or "") and "u " in (cls.__doc__ or "")


@pytest.mark.parametrize("name", BASELINES)
def test_baselines_run_the_same_interface(short, name):
    ctrl = short.make_controller(name)
    r = st.simulate(short, controller=ctrl)
    assert np.isfinite(r.tau).all()
    assert ctrl.name == name
    assert ctrl.uses_oracle == (name == "ctc-pd-oracle")


def test_ctc_pd_law_on_a_double_integrator():
    """tau = M0 (qd'' - kd ev - kp e) + C0 v + G0: a unit point mass without gravity -> tau = u."""
    robot = st.load_robot(
        st.robots.chain_urdf(["prismatic"], axes=["x"], link_mass=2.0), gravity=0.0
    )
    c = ComputedTorquePD(robot, 0.01, None, kp=4.0, kd=3.0, oracle=True)
    c.reset(0.0, [0.5])
    c.feed_oracle([0.5], [0.2])
    tau = c.update(0.0, [0.5], [0.1], [-0.1], [1.0])
    u = 1.0 - 3.0 * (0.2 + 0.1) - 4.0 * (0.5 - 0.1)
    np.testing.assert_allclose(tau, 2.0 * u, rtol=1e-12)


def test_oracle_without_feed_raises(short):
    ctrl = short.make_controller("ctc-pd-oracle")
    ctrl.reset(0.0, short.q0)
    qd, vd, ad = short.trajectory(0.0)
    with pytest.raises(st.ConfigError, match="oracle"):
        ctrl.update(0.0, short.q0, qd, vd, ad)


def test_sign_and_sat_switching(short):
    """With |s| < phi the boundary layer is linear in s, sign is not."""
    sat = short.make_controller("smc-sat", controller={"smc-sat": {"phi": 1e3, "K": 2.0}})
    sgn = short.make_controller("smc-sign", controller={"smc-sign": {"K": 2.0}})
    assert isinstance(sat, SlidingModeController) and sat.switching == "sat"
    assert sgn.switching == "sign"
    qd, vd, ad = short.trajectory(0.0)
    a = []
    for c in (sat, sgn):
        c.reset(0.0, short.q0)
        a.append(c.update(0.0, short.q0, qd, vd, ad))
    assert not np.allclose(a[0], a[1])


def test_gains_override_from_sub_table_and_unknown_keys(short):
    c = short.make_controller("smc-sign", controller={"smc-sign": {"K": 7.0, "lam": 3.0}})
    np.testing.assert_array_equal(c.K, 7.0)
    assert c.surface.lam == 3.0
    with pytest.raises(st.ConfigError, match=r"valid keys: \['K', "):
        short.make_controller("smc-sign", controller={"smc-sign": {"gain": 1.0}})


def test_ntstc_levant_uses_the_levant_differentiator(short):
    c = short.make_controller("ntstc-levant")
    assert isinstance(c.observer, st.LevantDifferentiator)
    assert isinstance(c.surface, st.NonsingularTerminalSurface)
    lin = short.make_controller("stc-linear")
    assert isinstance(lin.surface, st.LinearSurface)
    assert isinstance(lin.observer, st.HOSMObserver)


def test_scenario_with_subtables_still_loads():
    sc = st.load_scenario("paper", ["duration=0.1", "controller.smc-sign.K=3.0"])
    assert sc.make_controller("smc-sign").K[0] == 3.0
    assert sc.controller.name == "ntstc"
