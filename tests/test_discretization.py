"""The observer's implicit discretisation: the step solves its implicit equations exactly."""

from __future__ import annotations

import numpy as np
import pytest

import supertwist as st
from supertwist.observers.differentiator import SecondOrderDifferentiator


def _sig(x, a):
    return np.sign(x) * np.abs(x) ** a


@pytest.mark.parametrize("h", [1e-4, 1e-3])
def test_implicit_step_satisfies_the_implicit_euler_equations(h):
    a1, a2, a3 = 4.3, 9.8, 11.0
    P = np.array([[a1], [a2], [a3]])
    rng = np.random.default_rng(7)
    step = SecondOrderDifferentiator.kernel_implicit
    for _ in range(300):
        Z = rng.normal(0, 1, (3, 1)) * np.array([[1e-2], [0.5], [5.0]])
        z0, z1, z2 = Z[:, 0].copy()
        y1 = z0 + rng.normal(0, 1e-3) * rng.choice([1e-6, 1.0])
        f0 = rng.normal()
        step(Z, 0, y1, y1, f0, P, h)
        n0, n1, n2 = Z[:, 0]
        e1 = y1 - n0
        sg = (n2 - z2) / (h * a3)  # the selected sign, in [-1, 1]
        assert -1 - 1e-9 <= sg <= 1 + 1e-9
        if abs(e1) > 1e-14:
            assert sg == pytest.approx(np.sign(e1))
        # z1+ = z1 + h (z2+ + a2 |e1|^(1/3) sg + f0), z0+ = z0 + h (z1+ + a1 |e1|^(2/3) sg)
        assert n1 == pytest.approx(z1 + h * (n2 + a2 * abs(e1) ** (1 / 3) * sg + f0), abs=1e-12)
        assert n0 == pytest.approx(z0 + h * (n1 + a1 * abs(e1) ** (2 / 3) * sg), abs=1e-12)


def test_implicit_observer_reaches_a_constant_exactly_and_stays_there():
    """No numerical chattering: the explicit scheme keeps switching, the implicit one stops."""
    robot = st.load_robot("paper_2dof")
    out = {}
    for disc in ("explicit", "implicit"):
        obs = st.LevantDifferentiator(robot, 1e-3, L=10.0, discretization=disc)
        y = np.array([0.3, -0.2])
        obs.reset(y + 0.01)
        for _ in range(5000):
            obs.advance(y, np.zeros(2))
        z2 = []
        for _ in range(200):
            obs.advance(y, np.zeros(2))
            z2.append(obs.z2.copy())
        out[disc] = (np.abs(obs.z0 - y).max(), np.ptp(np.array(z2), axis=0).max())
    assert out["implicit"][0] < 1e-12 and out["implicit"][1] < 1e-12
    assert out["explicit"][1] > 1e-3  # a3 h per period of sign switching


def test_discretization_is_a_scenario_key_and_a_bad_one_is_refused():
    sc = st.load_scenario("paper", ["duration=0.01", "observer.discretization='implicit'"])
    assert sc.controller.observer.discretization == "implicit"
    assert sc.controller.observer.to_config()["discretization"] == "implicit"
    with pytest.raises(st.ConfigError, match="discretization.*'explicit' or 'implicit'"):
        st.load_scenario("paper", ["observer.discretization='trapezoidal'"])
