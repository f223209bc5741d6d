"""The standalone encoder estimators: exact on polynomials of their order, interface, errors."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import supertwist as st
from supertwist.errors import ConfigError
from supertwist.estimation import (
    ESTIMATORS,
    BackwardDifference,
    ConstantAccelerationKalman,
    HOSMEstimator,
    LevantEstimator,
    SavitzkyGolay,
    encoder_estimator,
)

DT = 1e-3
N = 2
C = np.array([[0.1, -0.3], [0.5, -1.0], [0.7, 2.0]])  # rows: c0, c1, c2 of c0 + c1 t + c2 t^2

#: one joint turning about the vertical axis: M = 0.5 kg m^2 (about z), C = 0, G = 0
TURNTABLE = """<robot name="turntable">
  <link name="base"/>
  <link name="disc"><inertial><origin xyz="0 0 0"/><mass value="2.0"/>
    <inertia ixx="0.3" iyy="0.3" izz="0.5" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="spin" type="revolute"><parent link="base"/><child link="disc"/>
    <axis xyz="0 0 1"/><limit lower="-100" upper="100" effort="50" velocity="50"/></joint>
</robot>"""


def poly(t: float, degree: int, cols: slice = slice(None)):
    c = C[: degree + 1, cols]
    q = sum(c[i] * t**i for i in range(degree + 1))
    v = sum(i * c[i] * t ** (i - 1) for i in range(1, degree + 1))
    a = sum(i * (i - 1) * c[i] * t ** (i - 2) for i in range(2, degree + 1)) + 0.0 * q
    return q, v + 0.0 * q, a


def run(est, degree: int, steps: int = 3000, cols: slice = slice(None), tau=None):
    est.reset(0.0, poly(0.0, degree, cols)[0])
    for k in range(1, steps + 1):
        t = k * DT
        q, v, a = poly(t, degree, cols)
        out = est.update(t, q, tau)
    return out, v, a


CASES = [
    ("levant implicit", lambda: LevantEstimator(DT, N)),
    ("backward difference, no filter", lambda: BackwardDifference(DT, N)),
    ("backward difference + 50 Hz low-pass", lambda: BackwardDifference(DT, N, cutoff=50.0)),
    ("kalman", lambda: ConstantAccelerationKalman(DT, N, jerk_psd=1e3, noise_std=1e-4)),
    ("savgol order 1", lambda: SavitzkyGolay(DT, N, window=15, polyorder=1)),
    ("savgol order 2", lambda: SavitzkyGolay(DT, N, window=31, polyorder=2)),
    ("savgol order 3", lambda: SavitzkyGolay(DT, N, window=41, polyorder=3)),
]


@pytest.mark.parametrize("name,make", CASES, ids=[c[0] for c in CASES])
def test_exact_on_a_polynomial_of_its_order(name, make):
    est = make()
    degree = min(est.order, 2)
    (v_hat, a_hat), v, a = run(est, degree)
    assert np.abs(v_hat - v).max() < 1e-9 * (1 + np.abs(v).max())
    tol_a = 1e-6 if est.order >= 2 else 1e-9
    assert np.abs(a_hat - a).max() < tol_a * (1 + np.abs(a).max())


@pytest.mark.parametrize("name,make", CASES[:-1], ids=[c[0] for c in CASES[:-1]])
def test_not_exact_one_degree_above_its_order(name, make):
    """The exactness above is a property of the order: one degree more and it is lost."""
    est = make()
    C3 = np.vstack([C, [[0.9, -1.3]]])
    est.reset(0.0, C3[0])
    for k in range(1, 3001):
        t = k * DT
        q = sum(C3[i] * t**i for i in range(est.order + 2))
        v = sum(i * C3[i] * t ** (i - 1) for i in range(1, est.order + 2))
        v_hat, _ = est.update(t, q)
    assert np.abs(v_hat - v).max() > 1e-7


def test_explicit_levant_chatters_within_its_sampling_bound():
    est = LevantEstimator(DT, N, L=100.0, discretization="explicit")
    (v_hat, a_hat), v, a = run(est, 2)
    a3 = 1.1 * 100.0
    assert np.abs(a_hat - a).max() <= 2 * a3 * DT
    assert np.abs(v_hat - v).max() <= 2 * a3 * DT**2 * 10
    assert np.abs(a_hat - a).max() > 1e-6  # it does chatter: this is why implicit is default


def test_hosm_is_exact_on_a_quadratic_with_the_model():
    """Turntable (f0 = tau / J): q quadratic, constant torque and a constant disturbance."""
    robot = st.load_robot(TURNTABLE)
    J = robot.mass_matrix(np.zeros(1))[0, 0]
    est = HOSMEstimator(robot, DT, L=10.0)
    c = slice(0, 1)
    tau = np.array([0.3])  # f0 = tau / J; the rest of q'' = 2 c2 is the disturbance d
    (v_hat, a_hat), v, a = run(est, 2, cols=c, tau=tau)
    assert abs(J - 0.5) < 1e-12
    assert np.abs(v_hat - v).max() < 1e-9
    assert np.abs(a_hat - a).max() < 1e-6
    assert np.abs(est.disturbance - (a - tau / J)).max() < 1e-6


def test_hosm_needs_the_torque():
    est = encoder_estimator(DT, robot=st.load_robot(TURNTABLE))
    assert isinstance(est, HOSMEstimator)
    est.reset(0.0, [0.0])
    with pytest.raises(ConfigError, match="needs torque tau"):
        est.update(DT, [0.0])


def test_missed_samples_are_bridged_by_a_straight_line():
    """Skipping periods on a ramp changes nothing: the filled samples lie on it."""
    a, b = BackwardDifference(DT, N, cutoff=100.0), BackwardDifference(DT, N, cutoff=100.0)
    for e in (a, b):
        e.reset(0.0, C[0])
    for k in range(1, 501):
        t = k * DT
        y = C[0] + C[1] * t
        va, _ = a.update(t, y)
        if k % 3 == 0:
            vb, _ = b.update(t, y)
    np.testing.assert_allclose(va, vb, rtol=0, atol=1e-12)


def test_interface_errors_name_the_problem():
    est = LevantEstimator(DT, N)
    with pytest.raises(ConfigError, match="reset"):
        est.update(DT, [0.0, 0.0])
    est.reset(0.0, [0.0, 0.0])
    est.update(DT, [0.0, 0.0])
    with pytest.raises(ConfigError, match="does not move time forward"):
        est.update(DT, [0.0, 0.0])
    with pytest.raises(ConfigError, match=r"shape \(2,\)"):
        est.update(2 * DT, [0.0])
    with pytest.raises(ConfigError, match="not finite"):
        est.update(2 * DT, [0.0, np.nan])
    with pytest.raises(ConfigError, match="dt"):
        LevantEstimator(0.0, N)
    with pytest.raises(ConfigError, match="discretization"):
        LevantEstimator(DT, N, discretization="rk4")  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="cutoff"):
        BackwardDifference(DT, N, cutoff=-1.0)
    with pytest.raises(ConfigError, match="exceed polyorder"):
        SavitzkyGolay(DT, N, window=3, polyorder=3)
    with pytest.raises(ConfigError, match="unknown estimator 'x'; known"):
        encoder_estimator(DT, n=2, kind="x")
    with pytest.raises(ConfigError, match="needs the model"):
        encoder_estimator(DT, n=2, kind="hosm")


def test_factory_builds_every_estimator_and_config_rebuilds_it():
    robot = st.load_robot(TURNTABLE)
    for kind in ESTIMATORS:
        est = encoder_estimator(DT, robot=robot, kind=kind)
        cfg = est.to_config()
        assert cfg["type"] == kind
        again = encoder_estimator(DT, robot=robot, **{"kind": cfg.pop("type"), **cfg})
        assert again.to_config() == est.to_config()


def test_pickled_levant_estimator_continues_identically():
    est = LevantEstimator(DT, N)
    est.reset(0.0, C[0])
    for k in range(1, 50):
        est.update(k * DT, poly(k * DT, 2)[0])
    twin = pickle.loads(pickle.dumps(est))
    for k in range(50, 80):
        y = poly(k * DT, 2)[0]
        np.testing.assert_array_equal(est.update(k * DT, y).v, twin.update(k * DT, y).v)
