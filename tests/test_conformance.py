"""Conformance of every registered component, and of the closed loop against references.

Runs over what the registries hold (qpsolvers-style): a new surface, observer or controller is
picked up here as soon as it is registered. For each: shapes, reset/update determinism, finite
outputs on the paper scenario, the compiled kernels against the plain Python ones (the same
source) to 1e-9, and pickling (parallel runs send components to worker processes). The
components of the worked example in examples/extending/ are loaded as plugins and checked too.
"""

from __future__ import annotations

import pickle
import sys
from pathlib import Path

import numpy as np
import pytest

import supertwist as st
from supertwist.control.registry import CONTROLLERS
from supertwist.plugins import load_plugin

from . import conformance

ROOT = Path(__file__).resolve().parents[1]
OVER = ["duration=0.3"]

# the worked example's components (examples/extending/) are registered like any plugin's: the
# suite below runs over them too
for _plugin in sorted((ROOT / "examples" / "extending").glob("*.py")):
    load_plugin(str(_plugin))


@pytest.fixture(scope="module")
def sc():
    return st.load_scenario("paper", OVER)


def _compiled(flag: bool):
    class _Mode:
        def __enter__(self):
            self.old = st.use_compiled(flag)

        def __exit__(self, *exc):
            st.use_compiled(self.old)

    return _Mode()


def _run(sc, compiled: bool, name: str | None = None):
    with _compiled(compiled):
        return st.simulate(sc, controller=sc.make_controller(name))


# --------------------------------------------------------------------------- surfaces
SURFACE_NAMES = st.SURFACES.names()


@pytest.mark.parametrize("name", SURFACE_NAMES)
def test_surface_shapes_slope_and_sliding_flow(name):
    """(s, ds/dev, drift) per joint; ds/dev is the derivative of s; s is constant along the
    sliding flow ``ev' = -drift`` (what makes ``s' = (ds/dev) (v + delta)`` under
    ``u = qd'' - drift + v``; for a surface without state, ``(ds/de) ev = (ds/dev) drift``)."""
    surf = st.SURFACES.get(name)()
    rng = np.random.default_rng(3)
    e, ev = rng.uniform(-0.5, 0.5, 6), rng.uniform(-2.0, 2.0, 6)
    out = surf.evaluate(e, ev)
    assert out.shape == (3, 6) and np.isfinite(out).all()
    h = 1e-6
    ds_dev = (surf.value(e, ev + h) - surf.value(e, ev - h)) / (2 * h)
    np.testing.assert_allclose(surf.slope(e, ev), ds_dev, rtol=1e-6, atol=1e-8)
    assert (surf.slope(e, ev) >= 0).all()
    conformance.check_surface_flow(surf)
    again = st.control.surface_from_config(surf.to_config())
    np.testing.assert_array_equal(again.evaluate(e, ev), out)


@pytest.mark.parametrize("name", SURFACE_NAMES)
def test_surface_is_finite_at_zero_errors_and_at_its_parameters_edges(name):
    """e = 0, ev = 0 (a start on the trajectory) and the ends of every parameter's range."""
    cls = st.SURFACES.get(name)
    conformance.check_surface_finite(cls())
    edges = list(conformance.at_edges(cls))
    assert edges or not [p for p in cls.spec if p.type.lo is not None], name
    for pname, value, surf in edges:
        assert getattr(surf, pname) == value
        conformance.check_surface_finite(surf)


@pytest.mark.parametrize("name", SURFACE_NAMES)
def test_surface_kernel_compiled_equals_plain(name):
    surf = st.SURFACES.get(name)()
    rng = np.random.default_rng(4)
    e, ev = rng.uniform(-0.5, 0.5, 50), rng.uniform(-2.0, 2.0, 50)
    P = surf.param_matrix(50)
    S = surf.initial_state(50) + rng.uniform(-0.1, 0.1, (max(1, len(surf.state)), 50))
    kernel = surf.kernel_function()
    from numba import njit

    compiled = njit(kernel)
    for j in range(50):
        a = kernel(e[j], ev[j], P, j, S)
        b = compiled(e[j], ev[j], P, j, S)
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-14)


# --------------------------------------------------------------------------- observers
OBSERVER_NAMES = st.OBSERVERS.names()


def _observer_run(sc, name: str, compiled: bool, steps: int = 300):
    with _compiled(compiled):
        obs = st.OBSERVERS.get(name)(sc.robot, sc.control_period)
    r = st.simulate(sc)  # a real closed-loop measurement and torque sequence
    obs.reset(r.q_meas[0])
    out = []
    for k in range(1, steps):
        obs.advance(r.q_meas[k], r.tau[k - 1])
        out.append(np.concatenate(obs.estimates))
    return obs, np.array(out)


@pytest.mark.parametrize("name", OBSERVER_NAMES)
def test_observer_shapes_determinism_and_finite(sc, name):
    obs, a = _observer_run(sc, name, True)
    _, b = _observer_run(sc, name, True)
    assert obs.Z.shape == (len(obs.state), sc.robot.dof)
    assert all(x.shape == (sc.robot.dof,) for x in obs.estimates)
    assert np.isfinite(a).all()
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("name", OBSERVER_NAMES)
def test_observer_compiled_equals_plain(sc, name):
    _, a = _observer_run(sc, name, True)
    _, b = _observer_run(sc, name, False)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", OBSERVER_NAMES)
def test_observer_pickles_mid_run(sc, name):
    obs = st.OBSERVERS.get(name)(sc.robot, sc.control_period)
    obs.reset(sc.q0)
    tau = np.array([1.0, -0.5])
    for k in range(5):
        obs.advance(sc.q0 + 1e-3 * k, tau)
    copy = pickle.loads(pickle.dumps(obs))
    for o in (obs, copy):
        o.advance(sc.q0 + 0.01, tau, steps=3)
    np.testing.assert_array_equal(np.concatenate(obs.estimates), np.concatenate(copy.estimates))


# --------------------------------------------------------------------------- controllers
CONTROLLER_NAMES = CONTROLLERS.names()


@pytest.mark.parametrize("name", CONTROLLER_NAMES)
def test_controller_finite_deterministic_and_in_limits(sc, name):
    a = _run(sc, True, name)
    b = _run(sc, True, name)
    for k in ("q", "v", "q_hat", "v_hat", "d_hat", "s", "tau"):
        x = getattr(a, k)
        assert x.shape == (len(a.t), sc.robot.dof), k
        assert np.isfinite(x).all(), k
        np.testing.assert_array_equal(x, getattr(b, k), err_msg=k)
    assert (np.abs(a.tau) <= sc.robot.effort_limits + 1e-9).all()


@pytest.mark.parametrize("name", CONTROLLER_NAMES)
def test_controller_compiled_equals_plain(sc, name):
    """The same source, compiled and plain: the state to 1e-9.

    numba's pow/cbrt may differ from Python's by an ulp; a sliding mode can turn an ulp at a
    sign switch into a switch one period earlier or later, so the torque is compared through
    the state it produces.
    """
    a = _run(sc, True, name)
    b = _run(sc, False, name)
    for k in ("q", "v", "q_hat", "v_hat", "s"):
        np.testing.assert_allclose(getattr(a, k), getattr(b, k), rtol=0, atol=1e-9, err_msg=k)


@pytest.mark.parametrize("name", CONTROLLER_NAMES)
def test_controller_pickles_mid_run(sc, name):
    ctrl = sc.make_controller(name)
    qd, vd, ad = sc.trajectory(0.0)
    ctrl.reset(0.0, sc.q0)
    if ctrl.uses_oracle:
        ctrl.feed_oracle(sc.q0, sc.v0)
    ctrl.update(0.0, sc.q0, qd, vd, ad)
    copy = pickle.loads(pickle.dumps(ctrl))
    taus = []
    for c in (ctrl, copy):
        if c.uses_oracle:
            c.feed_oracle(sc.q0, sc.v0 + 0.1)
        taus.append(c.update(sc.control_period, sc.q0 + 1e-3, qd, vd, ad))
        taus.append(c.advance(1, sc.q0 + 2e-3, qd, vd, ad).copy())  # the fast-step buffers too
        taus.append(c.advance(1, sc.q0 + 3e-3, qd, vd, ad).copy())
    np.testing.assert_array_equal(np.array(taus[:3]), np.array(taus[3:]))
    np.testing.assert_array_equal(ctrl.signals(), copy.signals())


@pytest.mark.parametrize("name", CONTROLLER_NAMES)
def test_update_equals_advance(sc, name):
    """The checked ``update`` and the fast-step ``advance`` give the same numbers."""
    a, b = sc.make_controller(name), sc.make_controller(name)
    for c in (a, b):
        c.reset(0.0, sc.q0)
    rng = np.random.default_rng(5)
    for k in range(50):
        t = k * sc.control_period
        qd, vd, ad = sc.trajectory(t)
        y = sc.q0 + 1e-3 * rng.normal(size=2)
        if a.uses_oracle:
            a.feed_oracle(y, vd)
            b.feed_oracle(y, vd)
        np.testing.assert_array_equal(
            a.update(t, y, qd, vd, ad), b.advance(1 if k else 0, y, qd, vd, ad)
        )


def test_a_minimal_duck_typed_controller_runs_in_simulate(sc):
    """simulate needs only reset / update / estimates."""

    class Hold:
        dt = sc.control_period

        def reset(self, t0, y0, v0=None):
            self.y = np.asarray(y0, float)

        def update(self, t, y, qd, vd, ad):
            self.y = np.asarray(y, float)
            return 50.0 * (np.asarray(qd) - self.y) - 5.0 * np.zeros(2)

        @property
        def estimates(self):
            return self.y.copy(), np.zeros(2), np.zeros(2)

    short = st.load_scenario("paper", ["duration=0.05"])
    r = st.simulate(short, controller=Hold())
    assert np.isfinite(r.q).all() and r.q.shape == (len(r.t), 2)
    np.testing.assert_array_equal(r.q_hat, r.q_meas)


# --------------------------------------------------------------------------- references
def test_simulate_equals_the_hand_written_numpy_loop(sc):
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        from reference_loop import reference_loop
    finally:
        sys.path.pop(0)
    ref = reference_loop(sc)
    r = st.simulate(sc)
    # the math differs only by solve(M, .) against ABA and M a + C v + G against RNEA
    for k in ("q", "v", "q_hat", "v_hat"):
        np.testing.assert_allclose(getattr(r, k), ref[k], rtol=0, atol=1e-9, err_msg=k)


def test_own_loop_with_update_equals_simulate(sc):
    r = st.simulate(sc)
    ctrl = sc.make_controller()
    q, v = sc.q0.copy(), sc.v0.copy()
    ctrl.reset(0.0, q)
    taus = []
    dt = sc.control_period
    for k in range(len(r.t)):
        t = k * dt
        qd, vd, ad = sc.trajectory(t)
        tau = ctrl.update(t, q.copy(), qd, vd, ad)
        taus.append(tau)

        def acc(tt, qq, vv, tau=tau):
            return sc.plant.forward_dynamics(qq, vv, tau + sc.disturbance(tt, qq, vv))

        q, v = st.rk4_step(acc, t, q, v, dt)
    np.testing.assert_allclose(np.array(taus), r.tau, rtol=0, atol=1e-12)


def test_nan_measurement_still_raises_a_clear_error(sc):
    ctrl = sc.make_controller()
    ctrl.reset(0.0, sc.q0)
    qd, vd, ad = sc.trajectory(0.0)
    ctrl.update(0.0, sc.q0, qd, vd, ad)
    with pytest.raises(st.ConfigError, match="measurement y is not finite"):
        ctrl.update(sc.control_period, [np.nan, 0.7], qd, vd, ad)
    with pytest.raises(st.ConfigError, match=r"qd must have shape \(2,\)"):
        ctrl.update(2 * sc.control_period, sc.q0, [0.0], vd, ad)
    # the rejected samples changed nothing: the next period is accepted
    ctrl.update(sc.control_period, sc.q0, qd, vd, ad)


@pytest.mark.parametrize(
    "dist",
    [
        "disturbances=[]",
        'disturbances=[{type = "constant", value = [0.3, -0.2]}]',
        'disturbances=[{type = "friction", viscous = 0.5, coulomb = 0.1}]',
    ],
)
def test_blocked_disturbance_samples_equal_per_stage_calls(dist):
    """Time-only disturbances are sampled in blocks; the result equals calling tau_d per stage."""
    sc = st.load_scenario("paper", ["duration=0.05", dist])
    r = st.simulate(sc)
    q, v = sc.q0.copy(), sc.v0.copy()
    for k in range(len(r.t) - 1):
        np.testing.assert_allclose(r.tau_dist[k], sc.disturbance(r.t[k], q, v), atol=1e-15)

        def acc(tt, qq, vv, tau=r.tau[k]):
            return sc.plant.forward_dynamics(qq, vv, tau + sc.disturbance(tt, qq, vv))

        q, v = st.rk4_step(acc, r.t[k], q, v, sc.control_period)
        np.testing.assert_allclose(r.q[k + 1], q, rtol=0, atol=1e-13)
