"""The built-in n-DOF scenarios meet their documented bounds over their full duration."""

from __future__ import annotations

import numpy as np
import pytest

import supertwist as st


@pytest.mark.parametrize("name", ["panda", "ur5", "kinova", "z1"])
def test_ndof_scenario_tracks_within_limits(name):
    sc = st.load_scenario(name)
    r = st.simulate(sc)
    m = st.compute_metrics(r)
    assert r.dof == sc.robot.dof >= 6
    assert max(m.rms_error) <= 1e-2, m.rms_error
    assert all(t is not None for t in m.convergence_time), m.convergence_time
    limits = sc.robot.effort_limits
    assert np.all(np.isfinite(limits))
    assert np.all(np.abs(r.tau) <= limits + 1e-9), np.abs(r.tau).max(axis=0) / limits
    # the plant differs from the nominal model (the test is not of a perfect model)
    q = sc.robot.reference_posture
    assert not np.allclose(sc.plant.mass_matrix(q), sc.robot.mass_matrix(q))


#: worst-joint rms bound of each 1 kHz, 16-bit scenario [rad] (measured: docs/robot_stack.md)
ENC16 = {
    "panda-enc16": 1e-3,  # 3.4e-4
    "ur5-enc16": 1e-3,  # 1.9e-4
    "ur3-enc16": 1e-3,  # 7.7e-4
    "ur10-enc16": 3e-3,  # 1.7e-3: above the 1e-3 goal (the wrists; docs/robot_stack.md)
    "kinova-enc16": 1e-3,  # 8.0e-4 (8.0-9.3e-4 over noise seeds 0-2)
    "z1-enc16": 1e-3,  # 1.5e-4
    "xarm7-enc16": 1e-3,  # 4.6e-4
    "so100-enc16": 1e-3,  # 2.2e-4
}


@pytest.mark.parametrize("name", sorted(ENC16))
def test_one_khz_scenarios_with_16_bit_encoders_track_to_1e_3(name):
    """1 kHz, positions quantised to 2 pi / 2^16 rad plus a quarter count of noise."""
    sc = st.load_scenario(name)
    assert sc.control_period == 1e-3
    assert sc.sensor.resolution == pytest.approx(2 * np.pi / 2**16)
    assert sc.sensor.noise_std > 0
    r = st.simulate(sc)
    m = st.compute_metrics(r)
    assert max(m.rms_error) <= ENC16[name], m.rms_error
    assert np.all(np.abs(r.tau) <= sc.robot.effort_limits + 1e-9)
    # the quantised samples did not trip the health checks into a fault
    assert sc.controller.health.status != "fault"


def test_every_named_arm_has_a_one_khz_encoder_scenario():
    from supertwist.robots import ENTRIES

    arms = {e.name for e in ENTRIES} - {"double_pendulum", "paper_2dof"}  # (not arms)
    assert len(arms) == 8
    assert {f"{a}-enc16" for a in arms} <= set(ENC16)


def _worst_rms(name, sets):
    sc = st.load_scenario(name, sets)
    try:
        r = st.simulate(sc)
    except st.SimulationError as exc:  # a run that lost control may end early
        r = exc.result  # type: ignore[attr-defined]
    return max(st.compute_metrics(r).rms_error)


def test_so100_needs_its_margin_for_the_reaching_transient_on_a_mismatched_plant():
    """docs/robot_stack.md: at margin 1.5 (no blend) so100-enc16 loses control from its 0.05 rad
    offset, and tracks when either the offset or the model mismatch is removed."""
    low = ["gains.margin=1.5", "blend_time=0"]
    with pytest.warns(st.RunawayWarning, match="wrist_roll"):  # (simulate says it, too)
        assert _worst_rms("so100-enc16", low) > 0.1
    assert _worst_rms("so100-enc16", [*low, "initial.q0_offset=[0, 0, 0, 0, 0]"]) < 1e-3
    assert _worst_rms("so100-enc16", [*low, "plant.mass_scale=1.0", "plant.payload=0"]) < 1e-3


def test_so100_tracks_at_the_default_margin_with_the_blend_and_its_bounds():
    """docs/gains.md: the start blend (1 s) with the bounds along it from the offset's corners
    makes so100-enc16 track from its 0.05 rad offset at the default margin; the blend with the
    bounds along the trajectory alone does not."""
    sets = ["gains.margin=1.5", "blend_time=1.0"]

    def run(extra):
        sc = st.load_scenario("so100-enc16", [*sets, *extra])
        assert sc.controller.blend.time == 1.0
        try:
            r = st.simulate(sc)
        except st.SimulationError as exc:
            r = exc.result  # type: ignore[attr-defined]
        return max(st.compute_metrics(r).rms_error)

    assert run([]) < 1e-3
    with pytest.warns(st.RunawayWarning):
        assert run(["gains.blend_time=0"]) > 0.1


@pytest.mark.slow
@pytest.mark.parametrize("name", ["so100-enc16", "kinova-enc16"])
def test_light_arms_track_at_the_default_margin_from_their_offset_over_three_noise_seeds(name):
    """The default margin (1.5, no hand-set factor), the start 0.05 rad off the trajectory on
    every joint, the start blend: rms <= 1e-3 rad for each of three noise seeds."""
    sc = st.load_scenario(name)
    gains = sc.config["gains"]
    assert gains["margin"] == 1.5
    offset = np.asarray(sc.q0) - sc.trajectory.sample(np.zeros(1))[0][0]
    np.testing.assert_allclose(np.abs(offset), 0.05, atol=1e-12)
    for seed in (0, 1, 2):
        assert _worst_rms(name, [f"sensor.seed={seed}"]) <= 1e-3, seed
