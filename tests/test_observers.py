"""Observers: finite-time convergence on known signals; gains; bad parameters."""

from __future__ import annotations

import numpy as np
import pytest

import supertwist as st
from supertwist.observers import hosm_gains


def _settle(t: np.ndarray, err: np.ndarray, tol: float) -> float:
    """First time after which |err| <= tol for good (inf if never)."""
    bad = np.flatnonzero(np.abs(err).max(axis=1) > tol)
    if bad.size == 0:
        return float(t[0])
    return float(t[bad[-1] + 1]) if bad[-1] + 1 < len(t) else np.inf


def test_hosm_converges_in_finite_time_and_recovers_the_disturbance(paper_robot):
    """q(t) known; tau(t) chosen so that q'' = f0(q, q', tau) + d(t), |d'| <= 1 < L."""
    dt, L = 1e-4, 10.0
    obs = st.HOSMObserver(paper_robot, dt, L=L)
    t = np.arange(0.0, 3.0, dt)
    q = np.column_stack([np.sin(t), np.cos(t)])
    v = np.column_stack([np.cos(t), -np.sin(t)])
    a = -q
    d = 0.5 * np.column_stack([np.sin(2 * t), np.cos(2 * t)])  # |d'| <= 1
    obs.reset(q[0])
    z1 = np.empty_like(q)
    z2 = np.empty_like(q)
    z1[0], z2[0] = obs.z1, obs.z2
    for k in range(1, len(t)):
        M = paper_robot.mass_matrix(q[k])
        # the torque that makes the nominal model plus d produce a: tau = ID(q, v, a - d)
        tau = paper_robot.inverse_dynamics(q[k], v[k], a[k]) - M @ d[k]
        obs.update(q[k], tau)
        z1[k], z2[k] = obs.z1, obs.z2
    t_v = _settle(t, z1 - v, 1e-3)
    t_d = _settle(t, z2 - d, 2e-2)
    # finite time: converged well before the end and stays there
    assert t_v < 1.0, t_v
    assert t_d < 1.5, t_d
    assert np.abs(z1 - v)[t > 2].max() < 3e-4  # Euler discretisation: O(dt) accuracy
    # before convergence the error was large: the bound is not trivially met
    assert np.abs(z1 - v)[:10].max() > 0.5


def test_levant_differentiator_differentiates_a_known_signal(paper_robot):
    dt = 1e-4
    obs = st.LevantDifferentiator(paper_robot, dt, L=2.0)  # |y'''| <= 1
    t = np.arange(0.0, 4.0, dt)
    y = np.column_stack([np.sin(t), 2 + np.cos(t)])
    dy = np.column_stack([np.cos(t), -np.sin(t)])
    ddy = -np.column_stack([np.sin(t), np.cos(t)])
    obs.reset(y[0])
    err1 = np.empty_like(y)
    err2 = np.empty_like(y)
    for k in range(len(t)):
        if k:
            obs.update(y[k], np.zeros(2))
        err1[k] = obs.z1 - dy[k]
        err2[k] = obs.z2 - ddy[k]
    assert _settle(t, err1, 1e-3) < 3.0
    assert _settle(t, err2, 5e-2) < 3.5


def test_standard_and_paper_printed_gains():
    a1, a2, a3 = hosm_gains(10.0)
    assert (a1, a2, a3) == pytest.approx((2 * 10 ** (1 / 3), 2.12 * 10 ** (2 / 3), 1.1 * 10))
    p = hosm_gains(None, "paper-printed")
    assert p == pytest.approx((1.45 * 10 ** (1 / 3), 16 * 10**0.5, 20.0))
    assert hosm_gains(None, (1.0, 2.0, 3.0)) == (1.0, 2.0, 3.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"L": -1.0}, r"L: expected a number > 0 .*, got -1.0"),
        ({"L": float("nan")}, r"L: expected a number > 0 .*, got nan"),
        ({"gains": "fancy"}, r"gains: expected 'standard' or 'paper-printed' or .*'fancy'"),
        ({"gains": (1.0, -2.0, 3.0)}, r"gains: .*a list, each a number > 0 \(3 of them\)"),
        ({"gains": (1.0, 2.0)}, r"gains: .*\(3 of them\).*got \(1.0, 2.0\)"),
        ({"LL": 2.0}, "has no parameter 'LL'; valid: L, gains, lambdas, discretization"),
    ],
)
def test_bad_observer_parameters(paper_robot, kwargs, match):
    with pytest.raises(st.ConfigError, match=match):
        st.HOSMObserver(paper_robot, 1e-4, **kwargs)


def test_bad_period(paper_robot):
    with pytest.raises(st.ConfigError, match="period dt must be > 0"):
        st.HOSMObserver(paper_robot, 0.0)
