"""The paper's closed loop, end to end: metrics within their documented bounds, files, failures."""

from __future__ import annotations

import json

import numpy as np
import pytest

import supertwist as st
from supertwist.analysis.figures import FIGURE_NAMES
from supertwist.analysis.metrics import settling_time
from supertwist.cli import main
from supertwist.run import run_scenario

FIGURES = sorted(FIGURE_NAMES)  # the names themselves are pinned in tests/test_figures.py


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    assert main(["run", "paper", "--out", str(out), "--quiet"]) == 0
    return out


def test_paper_run_writes_every_file(paper_run):
    for name in ["result.npz", "metrics.json", "scenario.toml", "meta.json"]:
        assert (paper_run / name).is_file(), name
    figs = sorted(p.name for p in (paper_run / "figures").glob("*.png"))
    assert figs == FIGURES
    with np.load(paper_run / "result.npz") as data:
        assert set(st.sim.SIGNALS) <= set(data.files)
        assert data["q"].shape == (100001, 2)
    metrics = json.loads((paper_run / "metrics.json").read_text())
    for key in ["rms_error", "max_error", "rms_velocity_error", "rms_velocity_estimation_error",
                "convergence_time", "control_tv", "max_torque", "steps", "wall_time_s",
                "steps_per_s"]:  # fmt: skip
        assert key in metrics, key


def test_paper_metrics_within_bounds(paper_run):
    m = st.Metrics.load(paper_run)
    assert m.window == [5.0, 10.0]
    assert max(m.rms_error) <= 1e-3, m.rms_error
    assert max(m.rms_velocity_estimation_error) <= 1e-3, m.rms_velocity_estimation_error
    assert m.steps == 100000


def test_observer_converges_before_tracking(paper_run):
    r = st.SimResult.load(paper_run)
    tol = 1e-3
    obs = settling_time(r.t, np.maximum(np.abs(r.v_hat - r.v), np.abs(r.q_hat - r.q)), tol)
    trk = settling_time(r.t, r.error, tol)
    assert all(x is not None for x in obs + trk), (obs, trk)
    assert max(obs) < min(trk), (obs, trk)  # type: ignore[type-var]


def test_paper_torque_is_finite_and_continuous(paper_run):
    r = st.SimResult.load(paper_run)
    assert np.isfinite(r.tau).all()
    # no switching term in tau: after the reaching phase (converged by 0.8 s) no per-period
    # jump beyond 0.5 % of the torque range (measured 0.16 %; a sign-switching SMC jumps by
    # twice its gain times M, about 36 N m here); during reaching, below 5 % (measured 3.4 %,
    # where sig(s)^(1/3) is steep as s crosses 0)
    jump = np.abs(np.diff(r.tau, axis=0))
    span = np.ptp(r.tau, axis=0)
    late = r.t[1:] >= 1.0
    assert np.all(jump[late].max(axis=0) < 0.005 * span), (jump[late].max(axis=0), span)
    assert np.all(jump.max(axis=0) < 0.05 * span), (jump.max(axis=0), span)


def test_resolved_scenario_reruns_identically(paper_run, tmp_path):
    sc = st.load_scenario(paper_run / "scenario.toml", ["duration=0.2"])
    ref = st.simulate(st.load_scenario("paper", ["duration=0.2"]))
    again = st.simulate(sc)
    np.testing.assert_array_equal(again.tau, ref.tau)


def test_paper_tuned_keeps_the_accuracy_at_less_chattering(paper_run):
    """paper-tuned (C = 2): the observer-limited error of `paper` at about half its TV."""
    tuned = st.compute_metrics(st.simulate(st.load_scenario("paper-tuned")))
    paper = st.compute_metrics(st.SimResult.load(paper_run))
    assert max(tuned.rms_error) <= 5e-5, tuned.rms_error
    assert max(tuned.rms_error) <= 1.5 * max(paper.rms_error)
    assert sum(tuned.control_tv) <= 0.6 * sum(paper.control_tv)
    sc = st.load_scenario("paper-tuned")
    assert (sc.config["surface"]["p"], sc.config["surface"]["q"]) == (5, 3)
    assert sc.config["controller"]["C"] == 2.0


def test_divergence_raises_with_time_and_saves_partial(tmp_path):
    # a 50 ms period with a huge super-twisting gain and no torque limit cannot be stable (with
    # the limit, the saturation and the bounded integrator keep it from running away)
    over = ["control_period=0.05", "controller.C=1e7", "controller.saturate=false"]
    with pytest.raises(st.SimulationError) as ei:
        run_scenario("paper", tmp_path, over, progress=False, figures=False)
    msg = str(ei.value)
    assert ("diverged at t =" in msg or "stopped at t =" in msg) and "ast good state" in msg
    assert 0 < ei.value.time < 10
    saved = st.SimResult.load(tmp_path)
    assert "failure" in saved.meta and 1 <= len(saved.t) <= ei.value.time / 0.05 + 1
    assert np.isfinite(saved.q).all()
    args = ["run", "paper", "--out", str(tmp_path / "cli"), "--quiet", "--no-figures"]
    assert main(args + [x for o in over for x in ("--set", o)]) == 2


@pytest.mark.parametrize(
    ("over", "match"),
    [
        (["surface.p=4"], "surface.p: expected a positive odd integer, got 4"),
        (["observer.L=-1"], r"observer.L: expected a number > 0 .* got -1"),
        (["controller.C=0"], r"controller.C: expected a number > 0 .* got 0"),
        (["controller.gain=3"], r"\[controller\] has unknown keys \['gain'\]"),
        (["initial.q0=[1.0]"], "initial.q0 must be 2 finite values"),
        (["control_period=0"], r"control_period: expected a number > 0 \[s\], got 0"),
    ],
)
def test_bad_scenario_values(over, match):
    with pytest.raises(st.ConfigError, match=match):
        st.load_scenario("paper", over)


def test_unknown_scenario():
    with pytest.raises(st.ConfigError, match="unknown scenario 'papr'.*paper"):
        st.load_scenario("papr")


def test_sensor_noise_is_seeded():
    over = ["duration=0.05", "sensor.noise_std=1e-4", "sensor.resolution=1e-5"]
    a = st.simulate(st.load_scenario("paper", over))
    b = st.simulate(st.load_scenario("paper", over))
    np.testing.assert_array_equal(a.q_meas, b.q_meas)
    assert np.abs(a.q_meas - a.q).max() > 0
    k = np.round(a.q_meas / 1e-5)
    np.testing.assert_allclose(a.q_meas, k * 1e-5, atol=1e-15)
