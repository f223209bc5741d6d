"""Robot.perturbed: an independent plant with physically valid inertial parameters."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import supertwist as st


def _physically_valid(model: pin.Model) -> bool:
    for j in range(1, model.njoints):
        Y = model.inertias[j]
        ev = np.linalg.eigvalsh(Y.inertia)
        if Y.mass <= 0 or ev.min() < -1e-12:
            return False
        a, b, c = sorted(ev)
        if a + b < c - 1e-12:
            return False
    return True


def test_mass_scale_on_paper_arm_matches_closed_form(paper_robot):
    plant = paper_robot.perturbed(mass_scale=1.2)
    arm = st.PaperArm(m1=1.2, m2=1.2)
    q = np.array([0.4, -1.1])
    np.testing.assert_allclose(plant.mass_matrix(q), arm.mass_matrix(q), atol=1e-12)
    np.testing.assert_allclose(plant.gravity_vector(q), arm.gravity_vector(q), atol=1e-12)
    # the nominal robot is untouched
    np.testing.assert_allclose(paper_robot.mass_matrix(q), st.PaperArm().mass_matrix(q), atol=1e-12)


def test_per_joint_mapping_and_inertia_scale(paper_robot):
    plant = paper_robot.perturbed(mass_scale={"joint2": 2.0}, inertia_scale=[1.0, 0.5])
    arm = st.PaperArm(m2=2.0, J2=2.5)
    q = np.array([0.1, 0.7])
    np.testing.assert_allclose(plant.mass_matrix(q), arm.mass_matrix(q), atol=1e-12)


def test_payload_adds_mass_at_tool(paper_robot):
    plant = paper_robot.perturbed(payload=0.5)
    assert plant.total_mass == pytest.approx(paper_robot.total_mass + 0.5)
    g_extra = plant.gravity_vector([0.0, 0.0]) - paper_robot.gravity_vector([0.0, 0.0])
    # 0.5 kg at 2 m from joint 1 and 1 m from joint 2, arm horizontal
    np.testing.assert_allclose(g_extra, [0.5 * 9.8 * 2.0, 0.5 * 9.8 * 1.0], atol=1e-12)


def test_relative_is_seeded_and_physically_valid(panda):
    a = panda.perturbed(relative=0.3, seed=7)
    b = panda.perturbed(relative=0.3, seed=7)
    c = panda.perturbed(relative=0.3, seed=8)
    q = panda.reference_posture
    np.testing.assert_array_equal(a.mass_matrix(q), b.mass_matrix(q))
    assert not np.allclose(a.mass_matrix(q), c.mass_matrix(q))
    assert not np.allclose(a.mass_matrix(q), panda.mass_matrix(q))
    for r in (a, c):
        assert _physically_valid(r.model)
        assert np.linalg.eigvalsh(r.mass_matrix(q)).min() > 0


@pytest.mark.parametrize(
    "kwargs",
    [
        {"mass_scale": -1.0},
        {"mass_scale": [1.0, 2.0, 3.0]},
        {"relative": 1.5},
        {"mass_scale": {"nope": 1.0}},
        {"payload": -2.0},
    ],
)
def test_invalid_perturbations_raise(paper_robot, kwargs):
    with pytest.raises(st.ConfigError):
        paper_robot.perturbed(**kwargs)
