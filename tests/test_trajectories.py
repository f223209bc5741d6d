from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hst

import supertwist as st
from supertwist.sim.spline import Spline
from supertwist.sim.trajectories import (
    Quintic,
    Sinusoid,
    Trajectory,
    trajectory_from_config,
)
from supertwist.sim.trajectory_limits import check_limits

RNG = np.random.default_rng(0)


def _sinusoid3() -> Sinusoid:
    return Sinusoid([0.5, 1.0, 0.2], [1.0, 2.0, 3.5], phase=[0.1, -1.0, 2.0], offset=[0, 1, -1])


def _quintic3() -> Quintic:
    return Quintic([0.0, 1.0, -0.5], [1.0, -1.0, 0.5], duration=2.0, t0=0.5)


def _spline(bc: str = "clamped") -> Spline:
    w = [[0.0, 0.0], [1.0, -0.5], [0.3, 0.8], [-0.2, 0.1], [0.0, 0.0]]
    return Spline([0.0, 0.7, 1.5, 2.6, 3.0], w, bc_type=bc)  # type: ignore[arg-type]


ALL = {
    "sinusoid": _sinusoid3,
    "quintic": _quintic3,
    "spline-clamped": lambda: _spline("clamped"),
    "spline-natural": lambda: _spline("natural"),
    "spline-not-a-knot": lambda: _spline("not-a-knot"),
    "spline-periodic": lambda: _spline("periodic"),
}


def _central(traj: Trajectory, t: np.ndarray, h: float = 1e-5) -> tuple[np.ndarray, np.ndarray]:
    qp, vp, _ = traj.sample(t + h)
    qm, vm, _ = traj.sample(t - h)
    return (qp - qm) / (2 * h), (vp - vm) / (2 * h)


def _away_from(t: np.ndarray, knots: np.ndarray, h: float) -> np.ndarray:
    """Drop times within h of a point where the second derivative may jump."""
    return t[np.min(np.abs(t[:, None] - knots[None, :]), axis=1) > 10 * h]


# ------------------------------------------------------------------ the paper's reference
def test_paper_reference_is_sin_cos() -> None:
    traj = Sinusoid(amplitude=[1, 1], frequency=[1, 1], phase=[0, math.pi / 2])
    ts = np.linspace(-3.0, 20.0, 501)
    q, v, a = traj.sample(ts)
    np.testing.assert_allclose(q, np.column_stack([np.sin(ts), np.cos(ts)]), atol=1e-15)
    np.testing.assert_allclose(v, np.column_stack([np.cos(ts), -np.sin(ts)]), atol=1e-15)
    np.testing.assert_allclose(a, np.column_stack([-np.sin(ts), -np.cos(ts)]), atol=1e-15)
    for t in (0.0, 1.3, 9.99):
        qd, vd, ad = traj(t)
        np.testing.assert_allclose(qd, [math.sin(t), math.cos(t)], atol=1e-15)
        np.testing.assert_allclose(vd, [math.cos(t), -math.sin(t)], atol=1e-15)
        np.testing.assert_allclose(ad, [-math.sin(t), -math.cos(t)], atol=1e-15)


# ------------------------------------------------------------------ generic properties
@pytest.mark.parametrize("name", list(ALL))
def test_call_matches_sample_and_returns_fresh_arrays(name: str) -> None:
    traj = ALL[name]()
    ts = RNG.uniform(-1.0, 4.0, 25)
    Q, V, A = traj.sample(ts)
    assert Q.shape == V.shape == A.shape == (25, traj.dof)
    for k, t in enumerate(ts):
        out = traj(float(t))
        for x, ref in zip(out, (Q[k], V[k], A[k]), strict=True):
            assert x.shape == (traj.dof,) and x.dtype == np.float64
            np.testing.assert_allclose(x, ref, rtol=1e-12, atol=1e-12)
    q1, _, _ = traj(0.3)
    q1[:] = 99.0
    q2, _, _ = traj(0.3)
    assert not np.any(q2 == 99.0)


@pytest.mark.parametrize("name", list(ALL))
def test_derivatives_match_central_differences(name: str) -> None:
    traj = ALL[name]()
    h = 1e-5
    ts = RNG.uniform(-1.0, 4.0, 400)
    if isinstance(traj, Spline):
        ts = _away_from(ts, traj.times, h)
    elif isinstance(traj, Quintic):
        ts = _away_from(ts, np.array([traj.t0, traj.t0 + traj.duration]), h)
    _, V, A = traj.sample(ts)
    dq, dv = _central(traj, ts, h)
    np.testing.assert_allclose(V, dq, atol=1e-7)
    np.testing.assert_allclose(A, dv, atol=1e-5)


@settings(max_examples=60, deadline=None)
@given(
    amp=hst.lists(hst.floats(-3, 3), min_size=1, max_size=7),
    freq=hst.floats(0.0, 5.0),
    phase=hst.floats(-math.pi, math.pi),
    t=hst.floats(-10.0, 10.0),
)
def test_sinusoid_derivatives_property(
    amp: list[float], freq: float, phase: float, t: float
) -> None:
    traj = Sinusoid(amp, freq, phase=phase, offset=0.2)
    assert traj.dof == len(amp)
    ts = np.array([t])
    _, V, A = traj.sample(ts)
    dq, dv = _central(traj, ts, 1e-5)
    np.testing.assert_allclose(V, dq, atol=1e-7)
    np.testing.assert_allclose(A, dv, atol=1e-5)


@settings(max_examples=60, deadline=None)
@given(
    qs=hst.lists(hst.floats(-3, 3), min_size=1, max_size=7),
    dq=hst.floats(-2, 2),
    duration=hst.floats(0.2, 10.0),
    t0=hst.floats(-1.0, 1.0),
    frac=hst.floats(0.01, 0.99),
)
def test_quintic_derivatives_property(
    qs: list[float], dq: float, duration: float, t0: float, frac: float
) -> None:
    traj = Quintic(qs, np.asarray(qs) + dq, duration=duration, t0=t0)
    ts = np.array([t0 + frac * duration])
    _, V, A = traj.sample(ts)
    h = 1e-6 * duration
    dqf, dvf = _central(traj, ts, h)
    np.testing.assert_allclose(V, dqf, atol=1e-6)
    np.testing.assert_allclose(A, dvf, atol=1e-4)


# ------------------------------------------------------------------ quintic
def test_quintic_endpoints_and_continuity() -> None:
    traj = _quintic3()
    start, end = traj.t0, traj.t0 + traj.duration
    for t in (start - 5.0, start - 1e-9, start):
        q, v, a = traj(t)
        np.testing.assert_allclose(q, traj.q_start, atol=1e-12)
        np.testing.assert_allclose(v, 0.0, atol=1e-8)
        np.testing.assert_allclose(a, 0.0, atol=1e-7)
    for t in (end, end + 1e-9, end + 5.0):
        q, v, a = traj(t)
        np.testing.assert_allclose(q, traj.q_goal, atol=1e-12)
        np.testing.assert_allclose(v, 0.0, atol=1e-8)
        np.testing.assert_allclose(a, 0.0, atol=1e-7)
    # continuity just inside the ends: everything tends to the held values
    for t, ref in ((start + 1e-6, traj.q_start), (end - 1e-6, traj.q_goal)):
        q, v, a = traj(t)
        np.testing.assert_allclose(q, ref, atol=1e-12)
        np.testing.assert_allclose(v, 0.0, atol=1e-9)
        np.testing.assert_allclose(a, 0.0, atol=1e-4)
    # halfway: midpoint position, peak speed 15/8 dq/T, zero acceleration
    q, v, a = traj(start + traj.duration / 2)
    dq = traj.q_goal - traj.q_start
    np.testing.assert_allclose(q, traj.q_start + dq / 2, atol=1e-12)
    np.testing.assert_allclose(v, 15 / 8 * dq / traj.duration, atol=1e-12)
    np.testing.assert_allclose(a, 0.0, atol=1e-12)


def test_quintic_scalar_broadcast() -> None:
    traj = Quintic(0.0, [1.0, 2.0, 3.0], duration=1.0)
    assert traj.dof == 3
    assert Quintic(0.0, 1.0, 1.0, dof=4).dof == 4


# ------------------------------------------------------------------ spline
@pytest.mark.parametrize("bc", ["clamped", "natural", "not-a-knot", "periodic"])
def test_spline_passes_through_waypoints(bc: str) -> None:
    traj = _spline(bc)
    q, _, _ = traj.sample(traj.times)
    np.testing.assert_allclose(q, traj.waypoints, atol=1e-12)


def test_clamped_spline_holds_endpoints_with_zero_velocity() -> None:
    traj = _spline("clamped")
    for t in (-2.0, traj.times[0], traj.times[-1], traj.times[-1] + 3.0):
        q, v, a = traj(t)
        ref = traj.waypoints[0] if t <= traj.times[0] else traj.waypoints[-1]
        np.testing.assert_allclose(q, ref, atol=1e-12)
        np.testing.assert_allclose(v, 0.0, atol=1e-12)
        if t < traj.times[0] or t > traj.times[-1]:
            np.testing.assert_allclose(a, 0.0, atol=0)


def test_periodic_spline_repeats() -> None:
    traj = _spline("periodic")
    period = traj.times[-1] - traj.times[0]
    ts = np.linspace(0.0, period, 37)
    for x, y in zip(traj.sample(ts), traj.sample(ts + 2 * period), strict=True):
        np.testing.assert_allclose(x, y, atol=1e-10)


def test_single_joint_spline_from_1d_waypoints() -> None:
    traj = Spline([0, 1, 2], [0.0, 1.0, 0.0])
    assert traj.dof == 1
    assert traj(1.0)[0].shape == (1,)


# ------------------------------------------------------------------ invalid input
@pytest.mark.parametrize(
    ("build", "match"),
    [
        (lambda: Sinusoid([1, float("nan")], 1.0), "amplitude must be finite"),
        (lambda: Sinusoid([1, 1], [1, 1, 1]), "disagree on the number of joints"),
        (lambda: Sinusoid([[1, 1]], 1.0), "amplitude must be a scalar or a 1-D list"),  # type: ignore[list-item]
        (lambda: Sinusoid(1.0, 1.0, dof=0), "dof must be a positive integer"),
        (lambda: Sinusoid("abc", 1.0), "amplitude must be a number"),  # type: ignore[arg-type]
        (lambda: Quintic([0, 0], [1, 1], duration=0.0), "duration must be a finite number > 0"),
        (lambda: Quintic([0, 0], [1, 1], duration=-1.0), "duration"),
        (lambda: Quintic([0, 0], [1, 1], duration=float("nan")), "duration"),
        (lambda: Quintic([0, 0], [1, 1], duration=1.0, t0=math.inf), "t0 must be finite"),
        (lambda: Quintic([0, 0], [1, 1, 1], duration=1.0), "q_start has 2, q_goal has 3"),
        (lambda: Spline([0, 1, 1], [[0], [1], [2]]), "strictly increasing.*times\\[1\\]"),
        (lambda: Spline([0, 2, 1], [[0], [1], [2]]), "strictly increasing"),
        (lambda: Spline([0], [[0]]), "at least 2"),
        (lambda: Spline([0, 1], [[0, 1], [1, 2], [3, 4]]), "shape \\(k, n\\) = \\(2, n\\)"),  # type: ignore[list-item]
        (lambda: Spline([0.0, 1.0], [[0.0, math.nan], [1.0, 2.0]]), "waypoints must be finite"),
        (lambda: Spline([0, 1], [[0], [1]], bc_type="cubic"), "clamped, natural"),  # type: ignore[arg-type]
        (lambda: Spline([0, 1], [[0], [1]], bc_type="periodic"), "first and last waypoints"),
    ],
)
def test_invalid_input_raises_config_error(build: object, match: str) -> None:
    with pytest.raises(st.ConfigError, match=match):
        build()  # type: ignore[operator]


# ------------------------------------------------------------------ limits
def _fake_robot(lower: list[float], upper: list[float], vel: list[float]) -> SimpleNamespace:
    return SimpleNamespace(
        position_limits=np.column_stack([lower, upper]),
        velocity_limits=np.asarray(vel, dtype=float),
        joint_names=[f"j{i}" for i in range(len(lower))],
    )


def test_check_limits_passes_for_the_paper_reference() -> None:
    robot = st.load_robot("paper_2dof", gravity=9.8)
    traj = Sinusoid([1, 1], [1, 1], phase=[0, math.pi / 2])
    check_limits(traj, robot, duration=10.0)  # returns None: no error


def test_check_limits_position_error_names_joint_time_value() -> None:
    robot = st.load_robot("paper_2dof", gravity=9.8)
    traj = Sinusoid([1.0, 4.0], [1.0, 1.0])  # joint2 exceeds pi first near asin(pi/4)
    with pytest.raises(st.ConfigError) as info:
        check_limits(traj, robot, duration=10.0, samples=100001)
    msg = str(info.value)
    assert "'joint2'" in msg and "position" in msg
    t_cross = math.asin(math.pi / 4)
    t_msg = float(msg.split("t = ")[1].split(" s")[0])
    assert abs(t_msg - t_cross) < 1e-3
    assert "3.14" in msg  # the value just beyond the limit


def test_check_limits_velocity_error() -> None:
    robot = _fake_robot([-10, -10, -10], [10, 10, 10], [5.0, 5.0, 1.0])
    traj = Sinusoid([1.0, 1.0, 0.5], [1.0, 1.0, 3.0])  # |v3| peaks at 1.5 > 1 at t = 0
    with pytest.raises(st.ConfigError, match="velocity limit of joint 'j2' at t = 0 s") as info:
        check_limits(traj, robot, duration=2.0)
    assert "1.5 > 1" in str(info.value)


def test_check_limits_margin() -> None:
    robot = _fake_robot([-1.0], [1.0], [math.inf])
    traj = Quintic(0.0, 0.95, duration=1.0)
    check_limits(traj, robot, duration=2.0)  # returns None: no error
    with pytest.raises(st.ConfigError, match="margin of 0.1"):
        check_limits(traj, robot, duration=2.0, margin=0.1)


def test_check_limits_continuous_joints_are_unbounded() -> None:
    robot = _fake_robot([-math.inf], [math.inf], [math.inf])
    check_limits(Quintic(0.0, 100.0, 1.0), robot, duration=2.0)  # returns None: no error


def test_check_limits_dof_mismatch() -> None:
    robot = _fake_robot([-1.0, -1.0], [1.0, 1.0], [1.0, 1.0])
    with pytest.raises(st.ConfigError, match="3 joints"):
        check_limits(_sinusoid3(), robot, duration=1.0)


# ------------------------------------------------------------------ config
@pytest.mark.parametrize("name", list(ALL))
def test_config_round_trip(name: str) -> None:
    traj = ALL[name]()
    cfg = traj.to_config()
    again = trajectory_from_config(cfg, traj.dof)
    assert type(again) is type(traj)
    assert again.to_config() == cfg
    ts = np.linspace(-1.0, 4.0, 101)
    for x, y in zip(traj.sample(ts), again.sample(ts), strict=True):
        np.testing.assert_array_equal(x, y)


def test_config_round_trip_through_toml() -> None:
    import tomli_w

    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib  # type: ignore[no-redef]
    for make in ALL.values():
        traj = make()
        text = tomli_w.dumps({"trajectory": traj.to_config()})
        back = trajectory_from_config(tomllib.loads(text)["trajectory"], traj.dof)
        assert back.to_config() == traj.to_config()


def test_config_broadcasts_scalars_to_dof() -> None:
    traj = trajectory_from_config({"type": "sinusoid", "amplitude": 0.5, "frequency": 1.0}, 7)
    assert traj.dof == 7
    assert isinstance(traj, Sinusoid)
    np.testing.assert_array_equal(traj.phase, np.zeros(7))


@pytest.mark.parametrize(
    ("cfg", "match"),
    [
        ({"type": "circle"}, "valid types: (online, )?quintic, sinusoid, spline"),
        ({"amplitude": 1}, "unknown trajectory type None"),
        (
            {"type": "sinusoid", "amplitude": 1, "frequency": 1, "freq": 2},
            "unknown keys \\['freq'\\]; valid keys: \\['amplitude', 'frequency', 'offset', 'phase'",
        ),
        ({"type": "quintic", "q_start": 0, "q_goal": 1}, "lacks the key\\(s\\) duration"),
        ({"type": "spline", "times": [0, 1], "waypoints": [[0], [1]]}, "robot has 2"),
        (
            {"type": "sinusoid", "amplitude": [1, 1, 1], "frequency": 1},
            "trajectory.amplitude has 3 values; the robot has 2 joints",
        ),
    ],
)
def test_config_errors(cfg: dict[str, object], match: str) -> None:
    with pytest.raises(st.ConfigError, match=match):
        trajectory_from_config(cfg, 2)


def test_config_must_be_a_table() -> None:
    with pytest.raises(st.ConfigError, match="must be a table"):
        trajectory_from_config([1, 2], 2)  # type: ignore[arg-type]
