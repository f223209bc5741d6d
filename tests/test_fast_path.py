"""The fast hot path against the plain references: same numbers.

* compiled (numba) kernels against the plain NumPy ones (same source),
* the fused HOSM + NTSTC step against the generic path through the surface's methods,
* the kernel's law against ``Surface.value``/``drift`` and ``SuperTwisting``,
* the whole loop against the hand-written NumPy loop of benchmarks/reference_loop.py,
* a user's own loop with ``update`` against ``simulate``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import supertwist as st
from supertwist.control import base
from supertwist.control.ntstc import _LAW, _surface_code

ROOT = Path(__file__).resolve().parents[1]
OVER = ["duration=0.3"]


@pytest.fixture(scope="module")
def sc():
    return st.load_scenario("paper", OVER)


def _run(sc, fast: bool, controller=None):
    old = base.use_fast_path(fast)
    try:
        ctrl = controller() if controller is not None else sc.make_controller()
        return st.simulate(sc, controller=ctrl)
    finally:
        base.use_fast_path(old)


@pytest.mark.skipif(not base.fast_path_available(), reason="numba not installed (extra 'fast')")
@pytest.mark.parametrize("name", ["ntstc", "stc-linear", "ntstc-levant", "smc-sat"])
def test_compiled_kernels_equal_plain_numpy(sc, name):
    """Same math; numba's pow/cbrt may differ from NumPy's by an ulp, and a sliding mode turns
    an ulp at a sign switch into one switch earlier or later: the state agrees to 1e-12..1e-9,
    the torque to a fraction of one switching step."""
    a = _run(sc, True, lambda: sc.make_controller(name))
    b = _run(sc, False, lambda: sc.make_controller(name))
    for k, tol in (("q", 1e-12), ("v", 1e-9), ("v_hat", 1e-9), ("s", 1e-9), ("tau", 1e-6)):
        np.testing.assert_allclose(getattr(a, k), getattr(b, k), rtol=0, atol=tol, err_msg=k)


class _SameSurface(st.NonsingularTerminalSurface):
    """Not a built-in type: forces the generic path through value()/drift()."""


def test_fused_step_equals_the_generic_path(sc):
    """Plain NumPy: the fused kernel is the observer + surface + STC arithmetic, bit for bit."""

    def generic():
        c = sc.make_controller()
        c.surface = _SameSurface(beta=2.5, p=5, q=3)
        assert _surface_code(c.surface)[0] == -1
        return c

    a = _run(sc, False)
    b = _run(sc, False, generic)
    for k in ("q", "v", "q_hat", "v_hat", "d_hat", "s", "tau"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k), err_msg=k)


@pytest.mark.parametrize(
    "surface",
    [
        st.NonsingularTerminalSurface(2.5, 5, 3),
        st.LinearSurface(4.0),
        st.FastNonsingularTerminalSurface(1.0, 0.4, 2.0, 1.4),
    ],
)
@pytest.mark.parametrize("fast", [False, True])
def test_law_kernel_matches_surface_and_stc_methods(surface, fast):
    if fast and not base.fast_path_available():
        pytest.skip("numba not installed")
    rng = np.random.default_rng(1)
    n = 5
    kind, c = _surface_code(surface)
    law = _LAW.fast if fast else _LAW.plain
    for _ in range(20):
        y, qd, vd, ad, v_hat, d = rng.normal(size=(6, n))
        hold = rng.random(n) < 0.3
        stc = st.SuperTwisting(n, 1.5, 2.0)
        stc.w = rng.normal(size=n)
        w = stc.w.copy()
        s_out, u_out = np.zeros(n), np.zeros(n)
        law(kind, *c, y, qd, vd, ad, v_hat, d, True, stc.k1, stc.k2, w, hold, 1e-3, s_out, u_out)
        e, ev = y - qd, v_hat - vd
        s = surface.value(e, ev)
        stc.advance(s, 1e-3, hold=hold)
        u = ad - surface.drift(e, ev) + stc.output(s) - d
        np.testing.assert_allclose(s_out, s, rtol=1e-14, atol=1e-15)
        np.testing.assert_allclose(w, stc.w, rtol=1e-14, atol=1e-15)
        np.testing.assert_allclose(u_out, u, rtol=1e-13, atol=1e-14)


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
    plant = st.sim.simulate.__globals__["_Plant"](sc)
    q, v = sc.q0.copy(), sc.v0.copy()
    ctrl.reset(0.0, q)
    taus = []
    for k in range(len(r.t)):
        t = k * sc.control_period
        qd, vd, ad = sc.trajectory(t)
        tau = ctrl.update(t, q.copy(), qd, vd, ad)
        taus.append(tau)
        q, v = plant.rk4(t, q, v, tau, sc.control_period)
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
    plant = st.sim.simulate.__globals__["_Plant"](sc)
    q, v = sc.q0.copy(), sc.v0.copy()
    for k in range(len(r.t) - 1):
        np.testing.assert_allclose(r.tau_dist[k], sc.disturbance(r.t[k], q, v), atol=1e-15)
        q, v = plant.rk4(r.t[k], q, v, r.tau[k], sc.control_period)
        np.testing.assert_allclose(r.q[k + 1], q, rtol=0, atol=1e-13)
