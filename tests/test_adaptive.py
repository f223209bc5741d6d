"""Adaptive gains: the observer's bound from the innovation, the law's from |e| or |s|.

Identities (cap 1 is the fixed component, the step is the fixed step with the scaled gains),
the adaptation's rates, floor and cap, no rise while a joint is held, the threshold's floor
and its "auto" rule, both discretisations, and closed loops: a disturbance beyond the
observer's bound, and the paper scenario (rms and control total variation kept).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import supertwist as st
from supertwist.control.laws.ntstc_adaptive import AdaptiveNTSTController
from supertwist.observers import AdaptiveHOSMObserver
from supertwist.observers.adaptive import PRECISION_FACTOR, SCALE, innovation_threshold
from supertwist.observers.differentiator import explicit_step, implicit_step
from supertwist.observers.gains import adapt_scale
from supertwist.params import KernelLayoutError

ADAPTIVE_OBSERVER = ['observer.type="hosm-adaptive"', "observer.L=10.0"]


@pytest.fixture(scope="module")
def arm():
    return st.load_robot("paper_2dof")


# --------------------------------------------------------------------------- the adaptation
def test_adapt_scale_rises_decays_and_stays_within_its_floor_and_cap():
    h, up, down, top = 1e-3, 50.0 / 3, 0.5 / 3, 10.0 ** (1 / 3)
    assert adapt_scale(1.0, True, False, up, down, top, h) == pytest.approx(1 + h * up)
    assert adapt_scale(2.0, False, False, up, down, top, h) == pytest.approx(2 * (1 - h * down))
    assert adapt_scale(2.0, True, True, up, down, top, h) == 2.0  # held: no rise
    assert adapt_scale(2.0, False, True, up, down, top, h) < 2.0  # held: it still decays
    assert adapt_scale(0.0, False, False, up, down, top, h) == 1.0  # a zeroed row is the floor
    assert adapt_scale(top, True, False, up, down, top, h) == top  # the cap
    # d ln(x^3) / dt = r_up to first order: 100 periods at 50/s raise the bound by e^5 (5 %)
    x = 1.0
    for _ in range(100):
        x = adapt_scale(x, True, False, up, down, 1e9, h)
    assert math.log(x**3) == pytest.approx(50.0 * 100 * h, rel=0.05)
    for _ in range(100000):  # a huge decay rate never goes below the floor
        x = adapt_scale(x, False, False, up, 1e6, 1e9, h)
    assert x == 1.0


@pytest.mark.parametrize("implicit", [False, True])
def test_observer_step_is_the_fixed_step_with_the_scaled_gains(arm, implicit):
    obs = AdaptiveHOSMObserver(arm, 1e-3, L=[10.0, 40.0], threshold=1e-3,
                               discretization="implicit" if implicit else "explicit")  # fmt: skip
    kernel = obs.step_kernel()
    assert kernel is (obs.kernel_implicit if implicit else obs.kernel)
    P, h = obs.P, obs.dt
    Z = np.array([[0.1, -0.2], [0.5, 0.3], [1.0, -1.0], [1.5, 1.2]])
    for j, y in ((0, 0.1 + 5e-3), (1, -0.2 + 1e-4)):  # innovation above / below the threshold
        z, ref = Z.copy(), Z.copy()
        kernel(z, j, y, y + 1e-5, 0.7, P, h)
        up = abs(y - Z[0, j]) > P[3, j]
        c = Z[SCALE, j] * (1 + h * obs.rise / 3 if up else 1 - h * obs.decay / 3)
        assert z[SCALE, j] == pytest.approx(c, rel=1e-14)
        step = implicit_step if implicit else explicit_step
        step(ref, j, y + 1e-5 if implicit else y, 0.7, obs.a1[j] * c, obs.a2[j] * c**2,
             obs.a3[j] * c**3, h)  # fmt: skip
        np.testing.assert_allclose(z[:3, j], ref[:3, j], rtol=1e-14, atol=0)


@pytest.mark.parametrize("discretization", ["explicit", "implicit"])
def test_cap_one_is_the_fixed_observer(discretization):
    scheme = f"observer.discretization='{discretization}'"
    a = st.simulate(st.load_scenario("paper", ["duration=0.5", scheme]))
    sc = st.load_scenario("paper", ["duration=0.5", *ADAPTIVE_OBSERVER, scheme,
                                    "observer.threshold=0.0", "observer.cap=1.0"])  # fmt: skip
    b = st.simulate(sc)
    for k in ("q", "q_hat", "v_hat", "d_hat", "tau"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k), err_msg=k)
    assert (sc.controller.observer.bound() == 10.0).all()


def test_the_bound_rises_on_a_lag_and_returns_to_the_design(arm):
    """A jump of the measurement keeps the innovation above the threshold: L rises at
    d ln L / dt = r_up up to the cap; once the observer has caught up, L decays at r_down."""
    obs = AdaptiveHOSMObserver(arm, 1e-3, L=10.0, threshold=1e-4, rise=50.0, decay=5.0)
    obs.reset(np.zeros(2))
    tau = np.zeros(2)
    y = np.array([0.5, -0.5])
    bounds = []
    for _ in range(2000):
        obs.advance(y, tau)
        bounds.append(obs.bound().copy())
    b = np.array(bounds)
    assert (b >= 10.0 - 1e-12).all() and (b <= 100.0 + 1e-9).all()
    assert b.max() == pytest.approx(100.0)
    k = int(np.argmax(b[:, 0] >= 100.0 - 1e-9))  # the cap is reached at about ln(10) / 50 s
    assert k * 1e-3 == pytest.approx(math.log(10.0) / 50.0, rel=0.1)
    assert b[-1, 0] < 50.0  # it decays once the innovation is small
    obs.reset(np.zeros(2))
    assert (obs.bound() == 10.0).all()  # a reset returns to the design


def test_threshold_floor_and_the_sensor_rule(arm):
    obs = AdaptiveHOSMObserver(arm, 1e-3, L=100.0, threshold=0.0)
    floor = PRECISION_FACTOR * 1.1 * 100.0 * 1e-9
    np.testing.assert_allclose(obs.P[3], floor, rtol=1e-12)
    assert AdaptiveHOSMObserver(arm, 1e-3, L=100.0, threshold=3e-4).P[3, 0] == 3e-4
    assert innovation_threshold(2 * math.pi / 2**16, 0.0) == pytest.approx(2.876e-4, rel=1e-3)
    q, s = 9.587379924285257e-05, 2.3968449810713143e-05
    sc = st.load_scenario(
        "panda-enc16", ["duration=0.01", 'observer.type="hosm-adaptive"', 'observer.L="auto"',
                        'observer.threshold="auto"'],
    )  # fmt: skip
    assert sc.config["observer"]["threshold"] == pytest.approx(3 * q + 3 * s)
    assert sc.config["observer"]["L"] == pytest.approx(st.load_scenario(
        "panda-enc16", ["duration=0.01"]).config["observer"]["L"])  # fmt: skip


def test_bad_adaptation_parameters_are_refused_by_name(arm):
    with pytest.raises(st.ConfigError, match=r"cap: expected a number >= 1"):
        AdaptiveHOSMObserver(arm, 1e-3, cap=0.5)
    with pytest.raises(st.ConfigError, match=r"rise: expected a number >= 0"):
        AdaptiveHOSMObserver(arm, 1e-3, rise=-1.0)
    with pytest.raises(st.ConfigError, match=r"threshold = 'auto' is derived when a scenario"):
        AdaptiveHOSMObserver(arm, 1e-3, threshold="auto")
    with pytest.raises(st.ConfigError, match=r"adapt_on: expected 'e' or 's'"):
        st.load_scenario("paper", ['controller_type="ntstc-adaptive"', 'controller.adapt_on="v"'])
    with pytest.raises(st.ConfigError, match=r"controller.threshold: expected a number > 0"):
        st.load_scenario("paper", ['controller_type="ntstc-adaptive"', "controller.threshold=0"])


# --------------------------------------------------------------------------- the law
def _law_controller(arm, **kw):
    obs = st.HOSMObserver(arm, 1e-3, L=10.0)
    return AdaptiveNTSTController(arm, 1e-3, obs, C=2.0, compensation=False, **kw)


@pytest.mark.parametrize("on", ["e", "s"])
@pytest.mark.parametrize("discretization", ["explicit", "implicit"])
def test_law_rises_only_above_threshold_and_when_not_held(arm, on, discretization):
    ctrl = _law_controller(arm, adapt_on=on, threshold=1e-2, discretization=discretization)
    law, P, h = ctrl.law_kernel(), ctrl.PL, 1e-3
    name = ("law_implicit" if discretization == "implicit" else "law") + (
        "_on_s" if on == "s" else "")  # fmt: skip
    assert law is getattr(AdaptiveNTSTController, name)
    X = np.zeros((2, 2))
    big, small = (0.05, 0.0) if on == "e" else (0.0, 0.0)
    s_big = 0.05 if on == "s" else 0.0
    for _ in range(10):  # above the threshold, not held: k = sqrt(C / C0) rises
        law(X, 0, big, 0.0, s_big, 0.3, 0.0, 0.0, h, False, P)
    k10 = (1 + h * 50.0 / 2) ** 10
    assert X[1, 0] == pytest.approx(k10, rel=1e-12)
    for _ in range(10):  # held (saturated, guarded, in fault): no rise
        law(X, 0, big, 0.0, s_big, 0.3, 0.0, 0.0, h, True, P)
    assert X[1, 0] == pytest.approx(k10, rel=1e-12)
    law(X, 0, small, 0.0, 0.0, 0.3, 0.0, 0.0, h, False, P)  # below: it decays
    assert X[1, 0] == pytest.approx(k10 * (1 - h * 0.5 / 2), rel=1e-12)
    ctrl.X[:] = X
    assert ctrl.bound()[0] == pytest.approx(2.0 * X[1, 0] ** 2)
    assert ctrl.bound()[1] == pytest.approx(2.0)  # joint 1 never adapted (the floor)


@pytest.mark.parametrize("discretization", ["explicit", "implicit"])
def test_law_with_cap_one_is_the_ntstc(discretization):
    over = ["duration=0.5", f"controller.discretization='{discretization}'"]
    a = st.simulate(st.load_scenario("paper", over))
    sc = st.load_scenario("paper", [
        *over, 'controller_type="ntstc-adaptive"', "controller.C=5.0",
        "controller.compensation=false", f"controller.discretization='{discretization}'",
        "controller.cap=1.0", "controller.threshold=1e-9",
    ])  # fmt: skip
    b = st.simulate(sc)
    for k in ("q", "q_hat", "v_hat", "s", "tau"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k), err_msg=k)


def test_a_saturated_joint_never_raises_its_bound():
    """Torque limits far below what the arm needs: every joint saturated and far off; the
    anti-windup holds the law, and the bound stays at its design (no rise while held)."""
    sc = st.load_scenario("paper", [
        "duration=0.5", 'controller_type="ntstc-adaptive"', "controller.C=5.0",
        "controller.compensation=false", "controller.effort_limits=[1.0, 1.0]",
        "controller.threshold=1e-4",
    ])  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", st.RunawayWarning)
        r = st.simulate(sc)
    assert (np.abs(r.tau) >= 1.0 - 1e-12).mean() > 0.9  # saturated nearly throughout
    assert ((np.abs(r.q - r.q_des) > 1e-4).mean(axis=0) > 0.9).all()  # above the threshold
    np.testing.assert_array_equal(sc.controller.bound(), [5.0, 5.0])


# --------------------------------------------------------------------------- closed loops
def test_compiled_equals_plain_with_both_adaptations_active():
    over = ["duration=0.3", *ADAPTIVE_OBSERVER, "observer.threshold=1e-9",
            'controller_type="ntstc-adaptive"', "controller.C=5.0",
            "controller.compensation=false", "controller.threshold=1e-4"]  # fmt: skip
    runs = []
    for compiled in (True, False):
        old = st.use_compiled(compiled)
        try:
            sc = st.load_scenario("paper", over)
            runs.append((st.simulate(sc), sc.controller))
        finally:
            st.use_compiled(old)
    (a, ca), (b, cb) = runs
    assert ca.observer.bound().max() > 10.0 or ca.bound().max() > 5.0  # (it adapted)
    for k in ("q", "v", "q_hat", "v_hat", "s"):
        np.testing.assert_allclose(getattr(a, k), getattr(b, k), rtol=0, atol=1e-9, err_msg=k)
    np.testing.assert_allclose(ca.observer.Z, cb.observer.Z, rtol=0, atol=1e-9)


def test_adaptive_observer_follows_a_disturbance_beyond_its_bound():
    """tau_d = 5 sin(30 t) N m: |d'| is about 19 rad/s^3 on the paper arm, beyond L = 10. The
    fixed observer lags; the adaptive one raises L (to its cap) and the tracking error falls."""
    dist = ('disturbances=[{type="sinusoid", amplitude=[5.0, 5.0], frequency=[30.0, 30.0], '
            "phase=[0.0, 1.5707963267948966]}]")  # fmt: skip
    over = ["duration=2.0", dist]
    fixed = st.compute_metrics(st.simulate(st.load_scenario("paper", over)))
    sc = st.load_scenario("paper", [*over, *ADAPTIVE_OBSERVER, "observer.threshold=0.0"])
    adaptive = st.compute_metrics(st.simulate(sc))
    assert max(adaptive.rms_error) < 0.75 * max(fixed.rms_error)
    assert max(adaptive.rms_velocity_estimation_error) < max(fixed.rms_velocity_estimation_error)


def test_paper_scenario_with_adaptive_gains_keeps_its_accuracy_and_effort():
    """The paper scenario with both adaptations (threshold from its exact sensor): rms within
    5e-8 rad and the control total variation within 1.2x of the fixed gains'."""
    fixed = st.compute_metrics(st.simulate(st.load_scenario("paper")))
    sc = st.load_scenario("paper", [
        *ADAPTIVE_OBSERVER, 'observer.threshold="auto"', 'controller_type="ntstc-adaptive"',
        "controller.C=5.0", "controller.compensation=false",
    ])  # fmt: skip
    m = st.compute_metrics(st.simulate(sc))
    assert max(m.rms_error) <= 5e-8
    assert (np.asarray(m.control_tv) <= 1.2 * np.asarray(fixed.control_tv)).all()


# --------------------------------------------------------------------------- layout audits
def test_an_adaptive_variant_reading_an_undeclared_state_row_fails_at_its_definition():
    with pytest.raises(KernelLayoutError, match=r"beyond its declared state"):

        class TwoScales(AdaptiveHOSMObserver):
            @staticmethod
            def kernel(Z, j, y, y1, f0, P, h):
                AdaptiveHOSMObserver.kernel(Z, j, y, y1, f0, P, h)
                Z[4, j] = Z[3, j]  # a second scale row, not declared

    with pytest.raises(KernelLayoutError, match=r"beyond its law_state"):

        class TwoLawScales(AdaptiveNTSTController):
            @staticmethod
            def law(X, j, e, ev, s, ds, drift, ad, h, hold, P):
                X[2, j] = 1.0  # not declared in law_state
                return ad, s


def test_fixed_gains_by_name_keep_the_derived_bound():
    """``--set observer.type="hosm"`` on the panda (whose observer is ``hosm-adaptive``) keeps
    the parameters both types declare alike (``L = "auto"``, the gains, the discretization) and
    drops the adaptation's own keys; the fixed observer then tracks (before, the table was
    replaced and L fell back to the class default of 10: 0.29 rad). A type that declares them
    otherwise (a surface) takes nothing over."""
    base = st.load_scenario("panda", ["duration=1.5"])
    sc = st.load_scenario("panda", ["duration=1.5", 'observer.type="hosm"'])
    obs = sc.config["observer"]
    assert obs["type"] == "hosm" and obs["L"] == pytest.approx(base.config["observer"]["L"])
    assert set(obs) == {"type", "L", "gains", "lambdas", "discretization"}
    r = st.simulate(sc)
    assert np.abs(r.error)[r.t > 1.0].max() < 1e-4  # (measured 1.5e-5)
    lin = st.load_scenario("panda", ["duration=0.1", 'surface.type="linear"']).config["surface"]
    assert set(lin) == {"type", "lam"}
