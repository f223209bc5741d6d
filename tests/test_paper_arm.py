"""The Pinocchio path on urdf/paper_2dof.urdf equals the paper's closed form (eqs. 3-5)."""

from __future__ import annotations

import numpy as np
import pytest

import supertwist as st

N = 1000
RTOL = 1e-10


def _close(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max() / max(1.0, float(np.abs(b).max())))


@pytest.fixture(scope="module")
def states():
    rng = np.random.default_rng(42)
    return (
        rng.uniform(-np.pi, np.pi, (N, 2)),
        rng.uniform(-5, 5, (N, 2)),
        rng.uniform(-10, 10, (N, 2)),
        rng.uniform(-50, 50, (N, 2)),
    )


def test_pinocchio_matches_closed_form_on_random_states(paper_robot, states):
    arm = st.PaperArm()
    worst = dict.fromkeys(["M", "C", "Cv", "G", "ID", "FD"], 0.0)
    for q, v, a, tau in zip(*states, strict=True):
        C = paper_robot.coriolis_matrix(q, v)
        worst["M"] = max(worst["M"], _close(paper_robot.mass_matrix(q), arm.mass_matrix(q)))
        worst["C"] = max(worst["C"], _close(C, arm.coriolis_matrix(q, v)))
        worst["Cv"] = max(worst["Cv"], _close(C @ v, arm.coriolis_matrix(q, v) @ v))
        worst["G"] = max(worst["G"], _close(paper_robot.gravity_vector(q), arm.gravity_vector(q)))
        worst["ID"] = max(
            worst["ID"],
            _close(paper_robot.inverse_dynamics(q, v, a), arm.inverse_dynamics(q, v, a)),
        )
        worst["FD"] = max(
            worst["FD"],
            _close(paper_robot.forward_dynamics(q, v, tau), arm.forward_dynamics(q, v, tau)),
        )
    assert all(w <= RTOL for w in worst.values()), worst


def test_paper_printed_coriolis_row2_has_a_sign_typo():
    """The paper prints -m2 l1 r2 sin(q2) q1'^2 in row 2 of C0 q'; eq. (5) gives +."""
    arm = st.PaperArm()
    q, v = np.array([0.3, 0.9]), np.array([1.5, -0.4])
    cv = arm.coriolis_matrix(q, v) @ v
    h = arm.m2 * arm.l1 * arm.r2 * np.sin(q[1])
    assert cv[1] == pytest.approx(h * v[0] ** 2)
    assert cv[1] != pytest.approx(-h * v[0] ** 2)


def test_zero_is_horizontal_and_positive_angles_raise_the_arm(paper_robot):
    tool0 = paper_robot.frame_position([0.0, 0.0])
    assert tool0 == pytest.approx([2.0, 0.0, 0.0], abs=1e-12)
    assert paper_robot.frame_position([0.3, 0.0])[2] > 0
    # gravity pulls the horizontal arm down: G > 0 holds it
    assert np.all(paper_robot.gravity_vector([0.0, 0.0]) > 0)


@pytest.mark.parametrize("bad", [{"m1": -1.0}, {"J2": 0.0}, {"l1": np.nan}])
def test_paper_arm_rejects_invalid_parameters(bad):
    with pytest.raises(st.ConfigError, match=next(iter(bad))):
        st.PaperArm(**bad)
