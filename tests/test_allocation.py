"""What one ``update`` allocates after warm-up, measured with tracemalloc snapshots.

A 1 kHz loop in Python should allocate nothing per period: every allocation feeds the
allocator and, for container objects, the garbage collector's counters. The measurement keeps
every returned torque alive, so the snapshots count what the calls allocate and keep (the
returned arrays included), and the traced peak of each call counts what it allocates and frees
again.
"""

from __future__ import annotations

import tracemalloc
import warnings

import numpy as np
import pytest

import supertwist as st

CALLS = 300


def _rows(name: str):
    dt = st.load_scenario(name).control_period
    sc = st.load_scenario(name, [f"duration={(210 + 2 * CALLS) * dt!r}"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = st.simulate(sc)
    rows = [
        (float(r.t[k]), r.q_meas[k].copy(), r.q_des[k].copy(), r.v_des[k].copy(),
         r.a_des[k].copy())
        for k in range(len(r.t))
    ]  # fmt: skip
    assert len(rows) >= 200 + 2 * CALLS, "the recording is too short for the measurement"
    return sc, rows


def measure(name: str) -> tuple[float, float, list[str]]:
    """(bytes kept per call, largest transient bytes of a call, the allocating source lines)."""
    sc, rows = _rows(name)
    ctrl = sc.make_controller()
    ctrl.reset(rows[0][0], rows[0][1])
    for row in rows[:200]:  # warm-up: compilation, first-call paths, buffers
        ctrl.update(*row)
    keep: list[np.ndarray] = []
    timed = rows[200 : 200 + CALLS]
    ignore = [tracemalloc.Filter(False, __file__), tracemalloc.Filter(False, tracemalloc.__file__)]
    tracemalloc.start(1)
    try:
        before = tracemalloc.take_snapshot().filter_traces(ignore)
        for row in timed:
            keep.append(ctrl.update(*row))
        after = tracemalloc.take_snapshot().filter_traces(ignore)
        diff = [d for d in after.compare_to(before, "lineno") if d.size_diff > 0]
        peaks = []
        for row in rows[200 + CALLS : 200 + 2 * CALLS]:
            cur, _ = tracemalloc.get_traced_memory()
            tracemalloc.reset_peak()
            out = ctrl.update(*row)
            peaks.append(tracemalloc.get_traced_memory()[1] - cur)
            del out
    finally:
        tracemalloc.stop()
    kept = sum(d.size_diff for d in diff) / CALLS
    where = [
        f"{d.traceback[0].filename.split('/src/')[-1]}:{d.traceback[0].lineno} "
        f"{d.size_diff / CALLS:.0f} B"
        for d in diff
    ]
    return kept, float(max(peaks)), where


@pytest.mark.parametrize("name", ["paper", "panda"])
@pytest.mark.xfail(
    strict=True,
    reason="update allocates today (measured per call: paper 128 B kept and an 864 B peak, "
    "panda 168 B kept and a 904 B peak): the returned torque is the new array pinocchio.rnea "
    "returns in the period of control/computed_torque.py (112 B paper, 152 B panda, line "
    "'t = rnea(...)'); the peak is temporaries freed within the call, among them "
    "pinocchio.aba's result (a new array each call) passed to the period kernel",
)
def test_update_allocates_nothing_after_warm_up(name):
    kept, peak, where = measure(name)
    assert kept == 0 and peak == 0, f"{kept:.0f} B kept, {peak:.0f} B peak per call at {where}"


def test_the_measurement_sees_an_allocation():
    """The measuring code itself can fail: a call that allocates a (7,) array is counted."""
    import supertwist.sim.trajectories as trj

    traj = trj.Sinusoid(0.3, 1.0, dof=7)
    traj(0.0)
    tracemalloc.start(1)
    try:
        before = tracemalloc.take_snapshot()
        keep = [traj(k * 1e-3) for k in range(100)]
        after = tracemalloc.take_snapshot()
    finally:
        tracemalloc.stop()
    grew = sum(d.size_diff for d in after.compare_to(before, "lineno") if d.size_diff > 0)
    assert len(keep) == 100 and grew >= 100 * 3 * 7 * 8
