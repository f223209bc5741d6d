"""Honest status: a run is "ok" only when it tracked; the reference starts where the arm is.

The status words come from ``supertwist.analysis.status.classify``: diverged, fault,
not-converged, saturated, ok. A run that spins the arm warns (or raises, with ``strict``).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import supertwist as st
from supertwist.analysis.status import classify
from supertwist.cli import main
from supertwist.control.reference import BlendedReference, blend_shapes


def test_blend_shapes_start_at_the_arm_and_end_on_the_trajectory():
    a, da, dda, b, db, ddb = blend_shapes(0.0)
    assert (a, da, dda, b, db, ddb) == (1.0, 0.0, 0.0, 0.0, 1.0, 0.0)
    assert np.allclose(blend_shapes(1.0), 0.0, atol=1e-15)
    h = 1e-6  # the derivatives are the shapes' own
    for tau in (0.2, 0.5, 0.9):
        lo, hi = blend_shapes(tau - h), blend_shapes(tau + h)
        mid = blend_shapes(tau)
        for f, df in ((0, 1), (1, 2), (3, 4), (4, 5)):
            assert (hi[f] - lo[f]) / (2 * h) == pytest.approx(mid[df], rel=1e-6, abs=1e-8)


def test_the_blended_reference_is_continuous_and_starts_at_the_measured_state():
    sc = st.load_scenario("paper", ["duration=0.01"])
    q0, v0 = np.array([0.3, 0.7]), np.array([0.2, -0.1])
    ref = BlendedReference(sc.trajectory, q0, 1.0, v0)
    q, v, a = ref(0.0)
    np.testing.assert_allclose(q, q0, atol=1e-15)
    np.testing.assert_allclose(v, v0, atol=1e-15)
    for t in (1.0, 1.5):
        for x, y in zip(ref(t), sc.trajectory(t), strict=True):
            np.testing.assert_allclose(x, y, atol=1e-12)
    ts = np.linspace(0.0, 1.2, 12001)
    Q, V, A = ref.sample(ts)
    dt = ts[1] - ts[0]
    inner = (np.abs(ts - 1.0) > 0.01)[5:-5]  # (the jerk steps at the blend's end)
    dQ, dV = np.gradient(Q, dt, axis=0)[5:-5], np.gradient(V, dt, axis=0)[5:-5]
    np.testing.assert_allclose(dQ, V[5:-5], atol=1e-5)
    np.testing.assert_allclose(dV[inner], A[5:-5][inner], atol=1e-4)


def test_a_blended_start_has_no_step_and_the_same_accuracy_at_less_effort():
    """The paper arm starts 0.3 rad off its reference: with a 1 s blend the controller's
    reference starts at the arm, the torque's total variation over the run halves, and the
    second-half error is the same."""
    out = {}
    for T in (0.0, 1.0):
        sc = st.load_scenario("paper", ["duration=3"])
        sc.controller.blend.time = T
        r = st.simulate(sc)
        late = r.t > 1.5
        out[T] = (np.abs(np.diff(r.tau, axis=0)).sum(), np.abs(r.error[late]).max())
    assert out[1.0][0] < 0.6 * out[0.0][0]
    assert out[1.0][1] < 1e-6 and out[0.0][1] < 1e-6


def test_statuses_of_an_ok_a_short_and_a_pinned_run(tmp_path):
    sc = st.load_scenario("paper", ["duration=2"])
    r = st.simulate(sc)
    s = classify(r, sc.plant.effort_limits)
    assert s.status == "ok" and s.converged and s.converged_rms and s.tolerance == 5e-3
    short = st.load_scenario("paper", ["duration=0.2"])
    s = classify(st.simulate(short), short.plant.effort_limits)
    assert s.status == "not-converged" and "tolerance 0.005 rad" in s.reason
    # torque limits the reaching phase hits: still ok, the saturation reported
    capped = st.load_scenario("paper", ["duration=4", "controller.effort_limits=[28.0, 12.0]"])
    r = st.simulate(capped)
    s = classify(r, capped.controller.effort_limits)
    assert s.status == "ok" and 0.05 < s.saturated["joint1"] < 0.3 and not s.saturated_in_window
    # lower: joint 1 pinned at its limit for about 40 % of the run no longer tracks
    pinned = st.load_scenario("paper", ["duration=4", "controller.effort_limits=[26.0, 10.0]"])
    r = st.simulate(pinned)
    s = classify(r, pinned.controller.effort_limits)
    assert s.status == "not-converged" and s.saturated["joint1"] > 0.3
    # converged, but at the limit through the window: "saturated", not "ok"
    ok = st.simulate(sc)
    late = ok.t >= 0.5 * ok.t[-1]
    s = classify(ok, 0.9 * np.abs(ok.tau[late]).max(axis=0))
    assert s.converged and s.status == "saturated" and "torque at its limit" in s.reason


def test_the_tolerance_is_stated_in_encoder_counts(tmp_path):
    out = tmp_path / "run"
    assert main(["run", "panda-enc16", "--set", "duration=0.5", "--quiet", "--no-figures",
                 "--out", str(out)]) == 0  # fmt: skip
    status = json.loads((out / "metrics.json").read_text())["status"]
    res = 2 * np.pi / 2**16
    assert status["tolerance_counts"] == pytest.approx(5e-3 / res)
    assert status["status"] in ("ok", "not-converged")


def test_a_runaway_warns_and_strict_raises():
    """Gains far too small for the panda's 2 kg payload: the arm falls away from its
    reference; simulate says so."""
    sc = st.load_scenario("panda", ["duration=1.0", "plant.payload=2.0", "uncertainty.payload=0.5"])
    obs = st.HOSMObserver(sc.robot, 1e-3, L=0.1)
    lim = sc.robot.effort_limits * 0.05
    ctrl = st.NTSTController(sc.robot, 1e-3, obs, C=0.01, compensation=False, effort_limits=lim)
    with pytest.warns(st.RunawayWarning, match="ran away"):
        r = st.simulate(sc, controller=ctrl, feasibility=False)
    assert np.abs(r.error).max() > 1.0
    with pytest.raises(st.SimulationError, match="ran away") as ei:
        st.simulate(sc, controller=ctrl, feasibility=False, strict=True)
    assert ei.value.result is not None
