"""Levant & Livne's filtering differentiator: exact without noise, a filter with noise."""

from __future__ import annotations

import numpy as np
import pytest

import supertwist as st
from supertwist.dynamics import Dynamics
from supertwist.observers.differentiator import SecondOrderDifferentiator
from supertwist.observers.filtering import FilteringDifferentiator, filtering_gains
from supertwist.observers.gains import hosm_gains


@pytest.mark.parametrize("nf", [1, 2])
def test_filtering_differentiator_is_exact_without_noise(nf):
    """On the paper arm with the model injected (tau from inverse dynamics), h = 1 ms, L = 10:
    |z1 - q'| <= 2e-4 rad/s and |z0 - q| <= 3e-7 rad over [2, 4] s (measured 7e-5 / 1e-7 for
    nf = 1, 5e-5 / 8e-8 for nf = 2; the HOSM observer: 1e-3 rad/s, 3e-8 rad)."""
    robot = st.load_robot("paper_2dof")
    dyn, h = Dynamics(robot), 1e-3
    t = np.arange(4001) * h
    q = np.stack([np.sin(t), 0.5 * np.cos(2 * t)], 1)
    v = np.stack([np.cos(t), -np.sin(2 * t)], 1)
    a = np.stack([-np.sin(t), -2 * np.cos(2 * t)], 1)
    obs = st.OBSERVERS.get("filtering")(robot, h, L=10.0, filtering=nf)
    obs.reset(q[0], v[0])
    ev, eq = [], []
    for k in range(1, len(t)):
        obs.advance(q[k], dyn.rnea(q[k - 1].copy(), v[k - 1].copy(), a[k - 1].copy()))
        if t[k] >= 2.0:
            ev.append(obs.z1 - v[k])
            eq.append(obs.z0 - q[k])
    assert np.abs(ev).max() < 2e-4
    assert np.abs(eq).max() < 3e-7


def _velocity_rms(kernel, P, rows, sig, h, df):
    Z = np.zeros((rows, 1))
    Z[0, 0], Z[1, 0] = sig[0], df[0]
    z1 = np.empty(sig.size)
    z1[0] = Z[1, 0]
    for i in range(sig.size - 1):
        kernel(Z, 0, sig[i], sig[i + 1], 0.0, P, h)
        z1[i + 1] = Z[1, 0]
    half = sig.size // 2
    return float(np.sqrt(np.mean((z1[half:] - df[half:]) ** 2)))


def test_filtering_beats_the_differentiator_with_noise_at_the_signals_own_bound():
    """f = sin t (|f'''| <= 1 = L), h = 1 ms, Gaussian noise 1e-3, model-free (f0 = 0): the
    velocity rms over [5, 10] s is 8.3e-3 (nf = 1) against 1.8e-2 rad/s for the
    second-order differentiator (at L = 10, ten times the signal's bound, the order reverses:
    9.9e-3 against 5.8e-3; docs/robot_stack.md)."""
    h, L = 1e-3, 1.0
    t = np.arange(10001) * h
    sig = np.sin(t) + 1e-3 * np.random.default_rng(0).normal(size=t.size)
    P_h = np.array(hosm_gains(L)).reshape(3, 1)
    P_f = np.array(filtering_gains(L, 1)).reshape(5, 1)
    hosm = _velocity_rms(SecondOrderDifferentiator.kernel, P_h, 3, sig, h, np.cos(t))
    filt = _velocity_rms(FilteringDifferentiator.kernel, P_f, 5, sig, h, np.cos(t))
    assert filt < 0.6 * hosm


def test_filtering_is_a_scenario_observer_and_bad_options_are_refused():
    sc = st.load_scenario(
        "paper", ["duration=0.01", "observer.type='filtering'", "observer.filtering=2"]
    )
    assert isinstance(sc.controller.observer, FilteringDifferentiator)
    assert sc.controller.observer.to_config() == {"type": "filtering", "L": 10.0, "filtering": 2}
    robot = sc.robot
    with pytest.raises(st.ConfigError, match="filtering: expected an integer >= 1 and <= 2, got 3"):
        FilteringDifferentiator(robot, 1e-3, filtering=3)
    with pytest.raises(st.ConfigError, match="needs 4 positive lambdas"):
        FilteringDifferentiator(robot, 1e-3, lambdas=(1.1, 2.0))
    with pytest.raises(st.ConfigError, match="L has 3 values"):
        FilteringDifferentiator(robot, 1e-3, L=[1.0, 2.0, 3.0])
    per_joint = FilteringDifferentiator(robot, 1e-3, L=[10.0, 40.0])
    assert per_joint.P[4].tolist() == pytest.approx([11.0, 44.0])
