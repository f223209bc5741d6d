"""Hostile times given to a controller's clock: bad values, any gap, epoch seconds.

Every time given to ``reset`` or ``update`` that is not a finite number of seconds moving
forward is refused with a ``ConfigError`` that changes nothing. No ``update`` does more than
``max_catch_up`` observer steps, whatever the gap (also the first update after ``reset``, and
epoch seconds after ``reset(0.0)``): the work is counted, not timed.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

import supertwist as st
from supertwist.control.health.checks import HealthConfig

BAD_TIMES = {
    "nan": float("nan"),
    "inf": float("inf"),
    "-inf": float("-inf"),
    "string": "0.0004",  # (the next period's time, as text)
    "bytes": b"0.0004",
    "bool": True,
    "numpy-bool": np.True_,
    "none": None,
    "list": [0.0002],
    "object": object(),
}


@pytest.fixture(scope="module")
def paper():
    return st.load_scenario("paper", ["duration=0.1"])


def _inputs(sc):
    y = np.array(sc.q0, dtype=float)
    z = np.zeros_like(y)
    return y, y.copy(), z, z.copy()


def _started(sc, k: int = 3):
    """A controller reset at 0 and updated at periods 0..k."""
    ctrl = sc.make_controller()
    y, qd, vd, ad = _inputs(sc)
    ctrl.reset(0.0, y)
    for i in range(k + 1):
        ctrl.update(i * ctrl.dt, y, qd, vd, ad)
    return ctrl


@pytest.mark.parametrize("name", sorted(BAD_TIMES))
def test_reset_refuses_a_time_that_is_not_a_finite_number(name, paper):
    ctrl = _started(paper)
    twin = _started(paper)
    y, qd, vd, ad = _inputs(paper)
    with pytest.raises(st.ConfigError, match="reset time t0"):
        ctrl.reset(BAD_TIMES[name], y)
    # nothing changed: the next period gives the twin's torque
    t = 4 * ctrl.dt
    np.testing.assert_array_equal(ctrl.update(t, y, qd, vd, ad), twin.update(t, y, qd, vd, ad))


@pytest.mark.parametrize("name", sorted(BAD_TIMES))
def test_update_refuses_a_time_that_is_not_a_finite_number(name, paper):
    """Also on the next-period path ("0.0004" is the next period's time as a string)."""
    ctrl = _started(paper)
    twin = _started(paper)
    y, qd, vd, ad = _inputs(paper)
    with pytest.raises(st.ConfigError, match="time t"):
        ctrl.update(BAD_TIMES[name], y, qd, vd, ad)
    t = 4 * ctrl.dt
    np.testing.assert_array_equal(ctrl.update(t, y, qd, vd, ad), twin.update(t, y, qd, vd, ad))


@pytest.mark.parametrize("dk", [0, -1, -1000])
def test_update_refuses_a_time_that_does_not_move_forward(dk, paper):
    ctrl = _started(paper)
    y, qd, vd, ad = _inputs(paper)
    with pytest.raises(st.ConfigError, match="does not move time forward"):
        ctrl.update((3 + dk) * ctrl.dt, y, qd, vd, ad)


def test_a_first_update_before_the_reset_time_is_refused(paper):
    ctrl = paper.make_controller()
    y, qd, vd, ad = _inputs(paper)
    ctrl.reset(1.0, y)
    with pytest.raises(st.ConfigError, match="before reset time"):
        ctrl.update(0.5, y, qd, vd, ad)


@pytest.mark.parametrize("t", [1e300, 1.7e308, 1e12])
def test_a_time_too_large_to_resolve_a_period_is_refused(t, paper):
    """1e12 s moves in steps of 1.2e-4 s, more than a tenth of the 1e-4 s period."""
    ctrl = _started(paper)
    y, qd, vd, ad = _inputs(paper)
    with pytest.raises(st.ConfigError, match="fine enough to tell periods"):
        ctrl.update(t, y, qd, vd, ad)
    with pytest.raises(st.ConfigError, match="fine enough to tell periods"):
        ctrl.reset(t, y)


def _counting(ctrl) -> dict[str, int]:
    """Count the observer's explicit steps (its update kernel) from now on."""
    obs = ctrl.observer
    calls = {"n": 0}
    real = obs._kn_update

    def update(*args):
        calls["n"] += 1
        return real(*args)

    obs._kn_update = update
    return calls


#: (control period [s], whether the gap is the first update after reset, the gap: periods or
#: a time "t=..." [s])
GAPS = [
    (dt, first, gap)
    for dt in (1e-4, 1e-3)
    for first in (True, False)
    for gap in (2, 50, 100, 101, 999, 1000, 1001, 10**6, "t=100", "t=epoch", "t=1e9")
]


def _gap_time(ctrl, first: bool, gap) -> float:
    base = 0.0 if first else 3 * ctrl.dt
    if gap == "t=epoch":
        return time.time()
    if isinstance(gap, str):
        return float(gap[2:])
    return base + gap * ctrl.dt


@pytest.mark.parametrize(("dt", "first", "gap"), GAPS)
def test_no_update_does_more_than_max_catch_up_observer_steps(dt, first, gap, paper):
    """Within max_gap and max_catch_up a gap is caught up step by step; beyond, reset, O(1)."""
    sc = (
        paper if dt == 1e-4 else st.load_scenario("paper", ["duration=0.1", f"control_period={dt}"])
    )
    ctrl = sc.make_controller()
    y, qd, vd, ad = _inputs(sc)
    ctrl.reset(0.0, y)
    if not first:
        for i in range(4):
            ctrl.update(i * ctrl.dt, y, qd, vd, ad)
    calls = _counting(ctrl)
    t = _gap_time(ctrl, first, gap)
    periods = round((t - (0.0 if first else 3 * ctrl.dt)) / ctrl.dt)
    limit = min(ctrl.max_catch_up, round(ctrl.max_gap / ctrl.dt))
    tau = ctrl.update(t, y + 1e-3, qd, vd, ad)
    assert np.isfinite(tau).all()
    assert calls["n"] <= ctrl.max_catch_up
    if periods <= limit:  # caught up: periods - 1 held steps, the last one in the period kernel
        assert calls["n"] == periods - 1
    else:  # the gap policy: the observer restarted at the measurement, nothing integrated
        assert calls["n"] == 0
        np.testing.assert_array_equal(ctrl.estimates[0], y + 1e-3)
        np.testing.assert_array_equal(ctrl.estimates[1], 0.0)
    # the clock goes on from there: the next period is an ordinary one
    calls["n"] = 0
    ctrl.update(t + ctrl.dt, y + 1e-3, qd, vd, ad)
    assert calls["n"] == 0


@pytest.mark.parametrize("first", [True, False])
def test_a_gap_beyond_the_limits_raises_with_gap_policy_raise(first, paper):
    ctrl = paper.make_controller()
    ctrl.health_config = HealthConfig(gap_policy="raise")
    y, qd, vd, ad = _inputs(paper)
    ctrl.reset(0.0, y)
    if not first:
        ctrl.update(0.0, y, qd, vd, ad)
    ctrl.update(100 * ctrl.dt, y, qd, vd, ad)  # 100 periods: caught up
    with pytest.raises(st.FaultError, match="max_catch_up = 100 periods"):
        ctrl.update(201 * ctrl.dt, y, qd, vd, ad)
    ctrl.reset(0.0, y)
    with pytest.raises(st.FaultError, match="epoch seconds after reset"):
        ctrl.update(time.time(), y, qd, vd, ad)


def test_the_worst_update_after_any_gap_is_fast(paper):
    """The work bound above, seen on the clock: a generous bound (measured: 0.15-0.3 ms)."""
    ctrl = paper.make_controller()
    y, qd, vd, ad = _inputs(paper)
    worst = 0.0
    for gap in (100, 101, 10**4, 10**9):
        best = float("inf")
        for _ in range(3):
            ctrl.reset(0.0, y)
            ctrl.update(0.0, y, qd, vd, ad)
            t0 = time.perf_counter()
            ctrl.update(gap * ctrl.dt, y, qd, vd, ad)
            best = min(best, time.perf_counter() - t0)
        worst = max(worst, best)
    assert worst < 0.05  # (before: 2 ms at 1000 periods, 2 s at 100 s, and forever at epochs)
