"""Three facts behind docs/robot_stack.md's real-time section, each measured on panda-enc16.

1. Warm-up: the first ``load_scenario`` of a process (the controller's kernels compiled), the
   durations of the first updates of a new controller and after a reset, against the median
   of later ones.
2. The collector: how many gc-tracked objects one update leaves allocated, net (``gc.get_count()``
   before and after 1000 updates with the collector disabled): what decides whether the
   collector ever runs in the loop.
3. A second Python thread: 5000 updates paced at 1 kHz, with and without another thread of the
   same process running pure-Python work (it holds the GIL until the interpreter's switch
   interval, ``sys.getswitchinterval()``, asks it to let go).

    .venv/bin/python benchmarks/realtime_checks.py
"""

from __future__ import annotations

import gc
import sys
import threading
import time

import numpy as np

from supertwist.latency import recording


def first_calls(sc, rows, load_s: float) -> None:
    ctrl = sc.make_controller()
    ctrl.reset(rows[0][0], rows[0][1])
    d = []
    for row in rows[:1001]:
        a = time.perf_counter_ns()
        ctrl.update(*row)
        d.append((time.perf_counter_ns() - a) / 1e3)
    ctrl.reset(rows[0][0], rows[0][1])
    e = []
    for row in rows[:5]:
        a = time.perf_counter_ns()
        ctrl.update(*row)
        e.append((time.perf_counter_ns() - a) / 1e3)
    print(f"1. the first load_scenario of the process: {load_s:.1f} s (it builds the controller: "
          "numba compiles its kernels, or loads them from its cache)")  # fmt: skip
    print("   first 5 updates of a new controller [us]:", " ".join(f"{x:.0f}" for x in d[:5]))
    print("   first 5 updates after a reset [us]:", " ".join(f"{x:.0f}" for x in e))
    print(f"   median of updates 100..1000 [us]: {np.median(d[100:]):.1f}")


def tracked_objects(sc, rows) -> None:
    ctrl = sc.make_controller()
    ctrl.reset(rows[0][0], rows[0][1])
    for row in rows[:100]:
        ctrl.update(*row)
    gc.collect()
    gc.disable()
    try:
        c0 = gc.get_count()[0]
        for row in rows[100:1100]:
            ctrl.update(*row)
        c1 = gc.get_count()[0]
    finally:
        gc.enable()
    print(f"2. gc-tracked objects left per update: {(c1 - c0) / 1000:.3f} "
          f"(generation-0 threshold {gc.get_threshold()[0]})")  # fmt: skip


def paced(sc, rows, busy: bool) -> tuple[float, float, float]:
    ctrl = sc.make_controller()
    ctrl.reset(rows[0][0], rows[0][1])
    for row in rows[:500]:
        ctrl.update(*row)
    stop = threading.Event()

    def work() -> None:
        x = 0
        while not stop.is_set():
            for i in range(10_000):
                x += i * i

    th = threading.Thread(target=work, daemon=True)
    if busy:
        th.start()
    dur, late = [], []
    period = 1_000_000
    start = time.perf_counter_ns() + period
    for i, row in enumerate(rows[500:5500]):
        deadline = start + i * period
        now = time.perf_counter_ns()
        if deadline > now:
            time.sleep((deadline - now) * 1e-9)
        a = time.perf_counter_ns()
        ctrl.update(*row)
        b = time.perf_counter_ns()
        dur.append((b - a) / 1e3)
        late.append((a - deadline) / 1e3)
    stop.set()
    if busy:
        th.join()
    return float(np.percentile(dur, 99.9)), float(max(dur)), float(np.percentile(late, 99))


def main() -> None:
    from supertwist.scenarios import load_scenario

    t0 = time.perf_counter()
    load_scenario("panda-enc16")
    load_s = time.perf_counter() - t0
    sc, rows = recording("panda-enc16", 6000)
    first_calls(sc, rows, load_s)
    tracked_objects(sc, rows)
    print(f"3. switch interval {sys.getswitchinterval() * 1e3:g} ms; 5000 updates paced at 1 kHz:")
    for busy in (False, True):
        p, m, lt = paced(sc, rows, busy)
        label = "with a busy Python thread" if busy else "alone                    "
        print(
            f"   {label}: update p99.9 {p:.0f} us, max {m:.0f} us; wake-up lateness p99 {lt:.0f} us"
        )


if __name__ == "__main__":
    main()
