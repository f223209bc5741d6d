"""Surfaces, the super-twisting law and the NTSTC: properties, not one run's numbers."""

from __future__ import annotations

import numpy as np
import pytest

import supertwist as st
from supertwist.control import SuperTwisting, stc_gains
from supertwist.robots import chain_urdf

# a point mass on a horizontal prismatic joint: M = m, C = 0, G = 0 -> a double integrator
MASS_URDF = chain_urdf(["prismatic"], axes=["x"], link_mass=2.0)


@pytest.fixture(scope="module")
def mass():
    return st.load_robot(MASS_URDF, gravity=0.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"p": 4, "q": 3}, "p: expected a positive odd integer, got 4"),
        ({"p": 5, "q": -3}, "q: expected a positive odd integer, got -3"),
        ({"p": 7, "q": 3}, "p/q = 7/3 must lie in"),
        ({"p": 3, "q": 5}, "p/q = 3/5 must lie in"),
        ({"p": 5.5, "q": 3}, "positive odd integer"),
        ({"beta": 0.0}, r"beta: expected a number > 0 .*, got 0.0"),
        ({"beta": -1.0}, r"beta: expected a number > 0 .*, got -1.0"),
        ({"pp": 3}, "has no parameter 'pp'; valid: beta, p, q"),
    ],
)
def test_nonsingular_surface_rejects_bad_parameters(kwargs, match):
    with pytest.raises(st.ConfigError, match=match):
        st.NonsingularTerminalSurface(**kwargs)


def test_fast_surface_and_linear_surface_validate():
    with pytest.raises(st.ConfigError, match="g2: expected a number > 1 and < 2"):
        st.FastNonsingularTerminalSurface(g2=2.5, g1=3.0)
    with pytest.raises(st.ConfigError, match="g1 must be > g2"):
        st.FastNonsingularTerminalSurface(g1=1.2, g2=1.5)
    with pytest.raises(st.ConfigError, match="lam"):
        st.LinearSurface(lam=0.0)


@pytest.mark.parametrize(
    "surface",
    [
        st.NonsingularTerminalSurface(2.5, 5, 3),
        st.FastNonsingularTerminalSurface(1.0, 0.4, 2.0, 1.4),
        st.LinearSurface(4.0),
    ],
)
def test_drift_makes_sdot_proportional_to_v(surface):
    """With u = ad - drift + v: s' = (ds/dev) (v + delta); check by finite differences."""
    rng = np.random.default_rng(0)
    for _ in range(50):
        e, ev, v, delta = rng.normal(size=(4, 3))
        ad = rng.normal(size=3)
        u = ad - surface.drift(e, ev) + v
        acc_err = u + delta - ad  # ev' = q'' - qd''
        h = 1e-7
        s_dot = (surface.value(e + h * ev, ev + h * acc_err) - surface.value(e, ev)) / h
        ds_dev = (surface.value(e, ev + 1e-7) - surface.value(e, ev - 1e-7)) / 2e-7
        np.testing.assert_allclose(s_dot, ds_dev * (v + delta), rtol=1e-4, atol=1e-5)


def test_super_twisting_on_a_perturbed_first_order_system():
    """s' = v + delta(t), |delta'| <= C: s -> 0 in finite time and w -> -delta (the integral)."""
    C, dt = 4.0, 1e-4
    k1, k2 = stc_gains(C)
    stc = SuperTwisting(1, k1, k2)
    s = np.array([1.0])
    t = np.arange(0.0, 6.0, dt)
    delta = 1.5 + 2.0 * np.sin(2 * t)  # |delta'| <= 4 = C, and a constant part
    S, W = np.empty(len(t)), np.empty(len(t))
    for k in range(len(t)):
        stc.advance(s, dt)
        v = stc.output(s)
        S[k], W[k] = s[0], stc.w[0]
        s = s + dt * (v + delta[k])
    late = t > 3.0
    assert np.abs(S[late]).max() < 1e-5  # O(dt^2) accuracy of the discretised STA
    assert np.abs(W[late] + delta[late]).max() < 0.05  # w compensates the perturbation
    assert np.abs(S[t < 0.1]).max() > 0.5  # it did start away from the surface


def test_ntstc_on_a_double_integrator_reaches_the_terminal_surface(mass):
    """s and then e reach ~0 in finite time; the tracking error follows s = 0's dynamics.

    C = 50 bounds |delta'| here: delta = (1/1.3 - 1) u + d / (1.3 m) with the controller's own
    u; with that bound the STC holds s at O(dt)-accuracy once reached.
    """
    dt = 1e-4
    plant = mass.perturbed(mass_scale=1.3)
    obs = st.HOSMObserver(mass, dt, L=5.0)
    ctrl = st.NTSTController(mass, dt, obs, C=50.0)
    q, v = np.array([0.2]), np.array([0.0])
    ctrl.reset(0.0, q)
    t = np.arange(0.0, 5.0, dt)
    S = np.empty(len(t))
    E = np.empty(len(t))
    for k, tk in enumerate(t):
        qd = np.array([0.1 * np.sin(tk)])
        vd = np.array([0.1 * np.cos(tk)])
        ad = np.array([-0.1 * np.sin(tk)])
        tau = ctrl.update(tk, q, qd, vd, ad)
        S[k], E[k] = ctrl.sliding_variable[0], (q - qd)[0]
        dist = 0.5 * np.sin(3 * tk)
        acc = plant.forward_dynamics(q, v, tau + dist)
        q, v = q + dt * v + 0.5 * dt**2 * acc, v + dt * acc
    assert np.abs(S[t > 1.0]).max() < 2e-4
    assert np.abs(E[t > 2.0]).max() < 2e-4
    assert np.abs(E[0]) > 0.05


def test_external_loop_equals_simulate(paper_robot):
    """The controller used from a user's loop gives the simulator's numbers to 1e-12."""
    sc = st.load_scenario("paper", ["duration=1.0"])
    ref = st.simulate(sc)
    ctrl = sc.make_controller()
    plant, dist, traj, dt = sc.plant, sc.disturbance, sc.trajectory, sc.control_period
    q, v = sc.q0.copy(), sc.v0.copy()
    ctrl.reset(0.0, q)

    def f(t, q, v, tau):
        return plant.forward_dynamics(q, v, tau + dist(t, q, v))

    taus, qs = [], []
    for k in range(len(ref.t)):
        t = k * dt
        qd, vd, ad = traj(t)
        tau = ctrl.update(t, q, qd, vd, ad)
        taus.append(tau)
        qs.append(q)
        h = dt  # RK4 with the torque held, the same arithmetic as the simulator
        a1 = f(t, q, v, tau)
        q2, v2 = q + 0.5 * h * v, v + 0.5 * h * a1
        a2 = f(t + 0.5 * h, q2, v2, tau)
        q3, v3 = q + 0.5 * h * v2, v + 0.5 * h * a2
        a3 = f(t + 0.5 * h, q3, v3, tau)
        q4, v4 = q + h * v3, v + h * a3
        a4 = f(t + h, q4, v4, tau)
        q = q + (h / 6.0) * (v + 2.0 * v2 + 2.0 * v3 + v4)
        v = v + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
    assert np.abs(np.array(taus) - ref.tau).max() <= 1e-12
    assert np.abs(np.array(qs) - ref.q).max() <= 1e-12
    q_hat, v_hat, d_hat = ctrl.estimates
    np.testing.assert_allclose(v_hat, ref.v_hat[-1], atol=1e-12)


class TestControllerErrors:
    @pytest.fixture
    def ctrl(self, paper_robot):
        c = st.NTSTController(paper_robot, 1e-3, st.HOSMObserver(paper_robot, 1e-3))
        c.reset(0.0, np.zeros(2))
        return c

    def test_nan_measurement_raises(self, ctrl):
        with pytest.raises(st.ConfigError, match="measurement y is not finite"):
            ctrl.update(0.0, [np.nan, 0.0], np.zeros(2), np.zeros(2), np.zeros(2))

    def test_wrong_shape_raises(self, ctrl):
        with pytest.raises(st.ConfigError, match=r"qd must have shape \(2,\)"):
            ctrl.update(0.0, np.zeros(2), np.zeros(3), np.zeros(2), np.zeros(2))

    def test_time_must_move_forward(self, ctrl):
        z = np.zeros(2)
        ctrl.update(0.0, z, z, z, z)
        ctrl.update(1e-3, z, z, z, z)
        with pytest.raises(st.ConfigError, match="does not move time forward"):
            ctrl.update(1e-3, z, z, z, z)

    @pytest.mark.parametrize("t", ["soon", None, [0.0]])
    def test_time_must_be_a_number(self, ctrl, t):
        z = np.zeros(2)
        with pytest.raises(st.ConfigError, match="time t must be a number"):
            ctrl.update(t, z, z, z, z)
        ctrl.update(0.0, z, z, z, z)  # the rejected call changed nothing
        with pytest.raises(st.ConfigError, match="time t must be a number"):
            ctrl.update(t, z, z, z, z)

    def test_returned_torque_is_a_new_array(self, ctrl):
        z = np.zeros(2)
        taus = [ctrl.update(k * 1e-3, np.full(2, 1e-3 * k), z, z, z) for k in range(3)]
        assert taus[1] is not taus[2] and not np.shares_memory(taus[2], ctrl.out)
        np.testing.assert_array_equal(taus[2], ctrl.torque)
        taus[2][:] = 1e9  # the caller's copy: the controller's state is untouched
        assert np.all(ctrl.torque < 1e9)

    @pytest.mark.parametrize("cls", [st.NTSTController, st.SlidingModeController])
    def test_observer_required(self, paper_robot, cls):
        with pytest.raises(st.ConfigError, match=f"{cls.__name__} needs an observer"):
            cls(paper_robot, 1e-3, None)

    def test_update_before_reset(self, paper_robot):
        c = st.NTSTController(paper_robot, 1e-3, st.HOSMObserver(paper_robot, 1e-3))
        z = np.zeros(2)
        with pytest.raises(st.ConfigError, match="reset"):
            c.update(0.0, z, z, z, z)

    @pytest.mark.parametrize(
        ("kwargs", "match"),
        [({"C": -1.0}, r"C: expected a number > 0 .*, got -1.0"), ({"k1": 1.0}, "both k1 and k2"),
         ({"k1": 1.0, "k2": 0.0}, r"k2: expected a number > 0 .*, got 0.0"),
         ({"CC": 1.0}, "has no parameter 'CC'; valid: C, k1, k2, compensation")],
    )  # fmt: skip
    def test_invalid_gains(self, paper_robot, kwargs, match):
        with pytest.raises(st.ConfigError, match=match):
            st.NTSTController(paper_robot, 1e-3, st.HOSMObserver(paper_robot, 1e-3), **kwargs)


def test_missed_sample_advances_over_the_gap(paper_robot):
    """Skipping a period integrates the observer twice with the held torque."""
    dt = 1e-3
    a = st.NTSTController(paper_robot, dt, st.HOSMObserver(paper_robot, dt))
    b = st.NTSTController(paper_robot, dt, st.HOSMObserver(paper_robot, dt))
    y0 = np.array([0.1, 0.2])
    z = np.zeros(2)
    for c in (a, b):
        c.reset(0.0, y0)
        c.update(0.0, y0, z, z, z)
    a.update(2 * dt, y0 + 0.01, z, z, z)  # the sample at dt was lost
    b.observer.update(y0 + 0.01, b.torque, steps=2)
    np.testing.assert_allclose(a.estimates[1], b.observer.z1)


def test_rejected_sample_does_not_move_the_clock(paper_robot):
    """A NaN sample raises; skipping it must equal never having passed it."""
    dt = 1e-3
    a = st.NTSTController(paper_robot, dt, st.HOSMObserver(paper_robot, dt))
    b = st.NTSTController(paper_robot, dt, st.HOSMObserver(paper_robot, dt))
    y0, z = np.array([0.1, 0.2]), np.zeros(2)
    for c in (a, b):
        c.reset(0.0, y0)
        c.update(0.0, y0, z, z, z)
    with pytest.raises(st.ConfigError, match="not finite"):
        a.update(dt, [np.nan, 0.2], z, z, z)
    np.testing.assert_array_equal(a.update(2 * dt, y0, z, z, z), b.update(2 * dt, y0, z, z, z))


def test_saturation_clips_and_holds_w(paper_robot):
    dt = 1e-3
    ctrl = st.NTSTController(paper_robot, dt, st.HOSMObserver(paper_robot, dt),
                             effort_limits=[2.0, 2.0])  # fmt: skip
    y = np.array([1.0, -1.0])  # far from the target: large torque
    z = np.zeros(2)
    ctrl.reset(0.0, y)
    tau = ctrl.update(0.0, y, z, z, z)
    assert np.all(np.abs(tau) <= 2.0) and ctrl.saturated.all()
    w_before = ctrl.stc.w.copy()
    ctrl.update(dt, y, z, z, z)
    np.testing.assert_array_equal(ctrl.stc.w, w_before)  # anti-windup: w held while saturated
