"""Robot: dynamics identities, the angle interface, loading of named robots."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hst

import supertwist as st
from supertwist.analysis.model_check import check_model, sample_states

from .conftest import cached_robot

NAMED = ["panda", "ur3", "ur5", "ur10", "kinova", "z1", "xarm7", "so100", "double_pendulum"]


@pytest.mark.parametrize("name", NAMED)
def test_named_robots_load_as_serial_arms(name):
    r = cached_robot(name)
    assert r.dof == len(r.joint_names) >= 2
    assert r.position_limits.shape == (r.dof, 2)
    assert np.all(r.position_limits[:, 0] <= r.position_limits[:, 1])
    assert r.total_mass > 0
    assert not any(st.robots.GRIPPER_PATTERN.search(j) for j in r.joint_names)


def test_panda_fingers_locked_by_default_and_unlockable(panda):
    assert panda.dof == 7
    assert set(panda.locked_joints) == {"panda_finger_joint1", "panda_finger_joint2"}
    r = st.load_robot("panda", lock_joints=[])
    # finger_joint2 is a <mimic> joint: always locked
    assert r.dof == 8 and r.locked_joints == ("panda_finger_joint2",)


@pytest.mark.parametrize("name", ["panda", "ur5", "kinova"])
def test_check_model_passes(name):
    rep = check_model(cached_robot(name), samples=50)
    assert rep.passed, [c for c in rep.checks if not c.passed]


def test_dynamics_identities_panda(panda):
    q, v, a = (x[0] for x in sample_states(panda, 1, seed=3))
    M = panda.mass_matrix(q)
    C = panda.coriolis_matrix(q, v)
    G = panda.gravity_vector(q)
    np.testing.assert_allclose(M, M.T, atol=0)
    assert np.linalg.eigvalsh(M).min() > 0
    np.testing.assert_allclose(panda.inverse_dynamics(q, v, a), M @ a + C @ v + G, atol=1e-10)
    np.testing.assert_allclose(panda.bias_forces(q, v), C @ v + G, atol=1e-10)
    tau = panda.inverse_dynamics(q, v, a)
    np.testing.assert_allclose(panda.forward_dynamics(q, v, tau), a, atol=1e-8)


def test_methods_are_pure_no_stale_buffers(panda):
    q1, q2 = panda.reference_posture, panda.reference_posture + 0.3
    M1 = panda.mass_matrix(q1)
    M2 = panda.mass_matrix(q2)
    assert not np.allclose(M1, M2)
    np.testing.assert_array_equal(panda.mass_matrix(q1), M1)
    M1[0, 0] = 1e9  # a returned array is the caller's
    assert panda.mass_matrix(q1)[0, 0] != 1e9


def test_coriolis_skew_property_by_finite_differences(kinova):
    q, v, _ = (x[0] for x in sample_states(kinova, 1, seed=1))
    h = 1e-6
    Mdot = (kinova.mass_matrix(q + h * v) - kinova.mass_matrix(q - h * v)) / (2 * h)
    N = Mdot - 2 * kinova.coriolis_matrix(q, v)
    assert np.abs(N + N.T).max() < 1e-6 * max(1.0, np.abs(Mdot).max())


class TestContinuousJoints:
    def test_kinova_has_continuous_joints(self, kinova):
        assert kinova.joint_types.count("continuous") == 3
        assert kinova.model.nq == 9 and kinova.dof == 6
        lim = kinova.position_limits
        assert np.all(np.isinf(lim[kinova.continuous_mask]))

    @settings(max_examples=25, deadline=None)
    @given(
        q=hst.lists(hst.floats(-3, 3), min_size=6, max_size=6),
        k=hst.integers(-3, 3),
    )
    def test_plus_two_pi_gives_same_dynamics(self, kinova, q, k):
        q = np.array(q)
        shifted = q.copy()
        shifted[kinova.continuous_mask] += 2 * np.pi * k
        np.testing.assert_allclose(kinova.mass_matrix(shifted), kinova.mass_matrix(q), atol=1e-10)
        np.testing.assert_allclose(
            kinova.gravity_vector(shifted), kinova.gravity_vector(q), atol=1e-10
        )

    def test_unwrapped_angles_in_and_out(self, kinova):
        q = kinova.reference_posture.copy()
        q[0] = 7.0  # beyond pi: an unwrapped angle is accepted as is
        qp = kinova.to_pinocchio(q)
        assert qp.shape == (9,)
        back = kinova.from_pinocchio(qp, near=q)
        np.testing.assert_allclose(back, q, atol=1e-12)
        # without a hint the angle comes back wrapped
        assert -np.pi < kinova.from_pinocchio(qp)[0] <= np.pi
        assert kinova.reference_posture.shape == (6,)


def test_reference_posture_within_limits():
    for name in NAMED:
        r = cached_robot(name)
        lim = r.position_limits
        ref = r.reference_posture
        assert np.all((lim[:, 0] <= ref) & (ref <= lim[:, 1])), name


@pytest.mark.parametrize(
    ("method", "args"),
    [
        ("mass_matrix", ([0.0] * 6,)),
        ("gravity_vector", (np.zeros(8),)),
        ("coriolis_matrix", (np.zeros(7), np.zeros(3))),
    ],
)
def test_wrong_shape_raises(panda, method, args):
    with pytest.raises(st.ConfigError, match=r"shape \(7,\)"):
        getattr(panda, method)(*args)


def test_nan_raises_and_names_the_joint(panda):
    q = panda.reference_posture
    q[3] = np.nan
    with pytest.raises(st.ConfigError, match="non-finite.*panda_joint4"):
        panda.mass_matrix(q)
    with pytest.raises(st.ConfigError, match="non-finite"):
        panda.inverse_dynamics(panda.reference_posture, np.zeros(7), np.full(7, np.inf))


def test_public_names_import():
    for name in st.__all__:
        assert getattr(st, name) is not None
