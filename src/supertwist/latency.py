"""``supertwist latency``: a scenario's ``update`` paced at its control period, timed call by call.

The loop replays the measurements of a closed-loop run of the scenario (recorded first, as a
healthy loop sees them: a fresh controller then computes exactly the torques that produced
them; made-up samples would look like a faulty encoder to the health checks), one call per
control period at absolute deadlines ``t_start + k dt``. Each call of ``update`` is timed with
``time.perf_counter_ns``; the loop also records how late it woke up for each deadline and the
periods it overran (woke late + update longer than the period). The recording is replayed in
cycles; between two cycles (outside every timed call) the controller is reset.

Options measured by it (docs/benchmarks.md, docs/robot_stack.md):

* ``gc``: ``"default"`` (Python's collector as it is), ``"freeze"`` (``gc.collect(); gc.freeze()``
  after warm-up: every object alive then is moved to a permanent generation that collections
  skip), ``"disable"`` (``gc.disable()`` after warm-up); the collections that ran during the
  timed loop are counted (``gc.callbacks``).
* ``pacing``: ``"sleep"`` (``time.sleep`` to the deadline) or ``"spin"`` (busy-wait: wakes on
  time, costs a whole core).
* ``cpu``: pin the process to one CPU (``os.sched_setaffinity``); ``fifo``: run it under
  ``SCHED_FIFO`` at that priority (needs the privilege; refused otherwise).
* ``load``: start that many load processes (:func:`load_worker`) for the measurement, stopped
  at its end.
"""

from __future__ import annotations

import gc
import math
import multiprocessing as mp
import os
import time
import warnings
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from .errors import ConfigError, SupertwistError

__all__ = ["LatencyReport", "format_report", "load_worker", "measure_latency", "recording"]

GcMode = Literal["default", "freeze", "disable"]
Pacing = Literal["sleep", "spin"]

#: periods of the closed-loop recording replayed in cycles
RECORD_PERIODS = 20_000
#: updates before the timed loop (compilation, caches, the first-call paths)
WARMUP = 2_000
#: the histogram's bin edges [us]
EDGES_US = (0, 5, 10, 15, 20, 25, 30, 40, 50, 75, 100, 150, 200, 300, 500, 1000, 2000, 5000)


@dataclass
class LatencyReport:
    """What :func:`measure_latency` measured (times in microseconds).

    Attributes:
        scenario: the scenario's name.
        calls: timed updates.
        period_us: the control period [us].
        update_us: the duration of each timed update [us], (calls,).
        late_us: how late the loop woke for each deadline [us], (calls,).
        overruns: periods whose wake-up lateness plus update exceeded the period.
        gc_mode: the collector setting; ``gc_runs``: collections per generation during the loop.
        pacing: ``"sleep"`` or ``"spin"``.
        cpu: the CPU the process was pinned to (None: not pinned).
        fifo: the SCHED_FIFO priority (None: the default scheduler).
        load: the number of load processes running.
        loadavg_start: ``os.getloadavg()`` before the loop; ``loadavg_end``: after it.
        ncpu: CPUs of the host.
    """

    scenario: str
    calls: int
    period_us: float
    update_us: np.ndarray
    late_us: np.ndarray
    overruns: int
    gc_mode: str
    gc_runs: list[int] = field(default_factory=lambda: [0, 0, 0])
    pacing: str = "sleep"
    cpu: int | None = None
    fifo: int | None = None
    load: int = 0
    loadavg_start: tuple[float, float, float] = (0.0, 0.0, 0.0)
    loadavg_end: tuple[float, float, float] = (0.0, 0.0, 0.0)
    ncpu: int = 0

    def percentiles(self, x: np.ndarray) -> dict[str, float]:
        """p50, p99, p99.9 and max of ``x``."""
        p = np.percentile(x, [50, 99, 99.9])
        return {"p50": float(p[0]), "p99": float(p[1]), "p99.9": float(p[2]), "max": float(x.max())}

    def to_dict(self) -> dict[str, Any]:
        """The summary as JSON-ready data (no per-call arrays)."""
        return {
            "scenario": self.scenario,
            "calls": self.calls,
            "period_us": self.period_us,
            "update_us": self.percentiles(self.update_us),
            "late_us": self.percentiles(self.late_us),
            "overruns": self.overruns,
            "gc_mode": self.gc_mode,
            "gc_runs": self.gc_runs,
            "pacing": self.pacing,
            "cpu": self.cpu,
            "fifo": self.fifo,
            "load": self.load,
            "loadavg_start": list(self.loadavg_start),
            "loadavg_end": list(self.loadavg_end),
            "ncpu": self.ncpu,
        }


def load_worker(seconds: float, seed: int = 0) -> None:
    """The load generator: matrix products and a 64 MiB memory sweep, alternating, for a while.

    The products keep a core's arithmetic units busy; the sweep evicts the caches the control
    loop would like to keep (a real stack's perception or logging does both). Runs until
    ``seconds`` have passed (or the process is terminated).
    """
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((200, 200))
    big = np.zeros(8 * 2**20)  # 64 MiB of float64
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        for _ in range(20):
            a = np.tanh(a @ a.T / 200.0)
        big += 1.0


def recording(name: str, periods: int) -> tuple[Any, list[tuple[float, Any, Any, Any, Any]]]:
    """The scenario made ``periods`` long, and its closed-loop samples ``(t, y, qd, vd, ad)``."""
    from .scenarios import load_scenario
    from .sim.simulate import simulate

    sc0 = load_scenario(name)
    duration = periods * float(sc0.control_period)
    sc = load_scenario(name, [f"duration={duration!r}"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = simulate(sc, feasibility=False)
    rows = [
        (float(r.t[k]), r.q_meas[k].copy(), r.q_des[k].copy(), r.v_des[k].copy(),
         r.a_des[k].copy())
        for k in range(len(r.t))
    ]  # fmt: skip
    return sc, rows


def _apply_gc(mode: str) -> None:
    if mode == "freeze":
        gc.collect()
        gc.freeze()
    elif mode == "disable":
        gc.collect()
        gc.disable()
    elif mode != "default":
        raise ConfigError(f"gc mode must be 'default', 'freeze' or 'disable', got {mode!r}")


def _restore_gc(mode: str) -> None:
    if mode == "freeze":
        gc.unfreeze()
    elif mode == "disable":
        gc.enable()


def _schedule(cpu: int | None, fifo: int | None) -> Any:
    """Pin and/or raise the priority; returns what to restore (affinity, policy, param)."""
    saved = (os.sched_getaffinity(0), os.sched_getscheduler(0), os.sched_getparam(0))
    try:
        if cpu is not None:
            if cpu not in saved[0]:
                raise ConfigError(f"--cpu {cpu}: this process may run on CPUs {sorted(saved[0])}")
            os.sched_setaffinity(0, {cpu})
        if fifo is not None:
            lo, hi = (
                os.sched_get_priority_min(os.SCHED_FIFO),
                os.sched_get_priority_max(os.SCHED_FIFO),
            )
            if not lo <= fifo <= hi:
                raise ConfigError(f"--fifo must be in {lo}..{hi}, got {fifo}")
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(fifo))
    except PermissionError:
        _unschedule(saved)
        raise SupertwistError(
            "SCHED_FIFO is not permitted here (it needs CAP_SYS_NICE or an rtprio limit, "
            "ulimit -r); run without --fifo"
        ) from None
    return saved


def _unschedule(saved: Any) -> None:
    affinity, policy, param = saved
    os.sched_setscheduler(0, policy, param)
    os.sched_setaffinity(0, affinity)


def _start_load(count: int, seconds: float) -> list[Any]:
    ctx = mp.get_context("spawn")
    procs = [ctx.Process(target=load_worker, args=(seconds, i), daemon=True) for i in range(count)]
    for p in procs:
        p.start()
    return procs


def _stop_load(procs: list[Any]) -> None:
    for p in procs:
        p.terminate()
    for p in procs:
        p.join(timeout=10)


def measure_latency(
    scenario: str,
    calls: int = 100_000,
    *,
    gc_mode: GcMode = "freeze",
    pacing: Pacing = "sleep",
    cpu: int | None = None,
    fifo: int | None = None,
    load: int = 0,
    warmup: int = WARMUP,
) -> LatencyReport:
    """Time ``calls`` updates of a scenario's controller, one per control period (module doc).

    Args:
        scenario: a built-in scenario name or a TOML path.
        calls: timed updates, >= 1.
        gc_mode: the collector during the loop (module docstring).
        pacing: ``"sleep"`` or ``"spin"``.
        cpu: pin to this CPU.
        fifo: SCHED_FIFO priority (1..99).
        load: load processes to run meanwhile (:func:`load_worker`).
        warmup: untimed updates first.

    Raises:
        ConfigError: a bad option or scenario.
        SupertwistError: SCHED_FIFO refused.
    """
    if isinstance(calls, bool) or not isinstance(calls, int) or calls < 1:
        raise ConfigError(f"calls must be an integer >= 1, got {calls!r}")
    if pacing not in ("sleep", "spin"):
        raise ConfigError(f"pacing must be 'sleep' or 'spin', got {pacing!r}")
    if gc_mode not in ("default", "freeze", "disable"):
        raise ConfigError(f"gc mode must be 'default', 'freeze' or 'disable', got {gc_mode!r}")
    if isinstance(load, bool) or not isinstance(load, int) or load < 0:
        raise ConfigError(f"load must be an integer >= 0 (processes), got {load!r}")
    sc, rows = recording(scenario, min(RECORD_PERIODS, calls + warmup))
    dt = float(sc.control_period)
    ctrl = sc.make_controller()
    upd = np.zeros(calls, dtype=np.int64)
    late = np.zeros(calls, dtype=np.int64)
    saved = _schedule(cpu, fifo)
    procs: list[Any] = []
    runs = [0, 0, 0]

    def count(phase: str, info: dict[str, int]) -> None:
        if phase == "start":
            runs[info["generation"]] += 1

    try:
        procs = _start_load(load, calls * dt + 120.0) if load else []
        time.sleep(2.0 if load else 0.0)  # (let the load processes start)
        la0 = os.getloadavg()
        k = _replay(ctrl, rows, warmup, None, None, dt, pacing, 0)
        _apply_gc(gc_mode)
        gc.callbacks.append(count)
        try:
            _replay(ctrl, rows, calls, upd, late, dt, pacing, k)
        finally:
            gc.callbacks.remove(count)
            _restore_gc(gc_mode)
        la1 = os.getloadavg()
    finally:
        _unschedule(saved)
        _stop_load(procs)
    u, lt = upd / 1e3, late / 1e3
    over = int(np.count_nonzero(late + upd > dt * 1e9))
    return LatencyReport(
        str(sc.name), calls, dt * 1e6, u, lt, over, gc_mode, runs, pacing, cpu, fifo, load,
        la0, la1, os.cpu_count() or 0,
    )  # fmt: skip


def _replay(
    ctrl: Any, rows: list[Any], calls: int, upd: Any, late: Any, dt: float, pacing: str, k0: int
) -> int:
    """``calls`` paced updates from row ``k0`` of the recording (cycling); the next row."""
    update, clock, n = ctrl.update, time.perf_counter_ns, len(rows)
    spin = pacing == "spin"
    period = int(round(dt * 1e9))
    k = k0 % n
    if k == 0:
        ctrl.reset(rows[0][0], rows[0][1])
    start = clock() + period
    for i in range(calls):
        deadline = start + i * period
        now = clock()
        if not spin and deadline - now > 0:
            time.sleep((deadline - now) * 1e-9)
        while spin and clock() < deadline:
            pass
        t, y, qd, vd, ad = rows[k]
        t0 = clock()
        update(t, y, qd, vd, ad)
        t1 = clock()
        if upd is not None:
            upd[i] = t1 - t0
            late[i] = t0 - deadline
        k += 1
        if k == n:  # a new cycle of the recording: reset outside the timed call
            k = 0
            ctrl.reset(rows[0][0], rows[0][1])
    return k


def _histogram(x: np.ndarray, width: int = 40) -> list[str]:
    edges = np.array([*EDGES_US, math.inf])
    counts, _ = np.histogram(x, bins=edges)
    top = max(int(counts.max()), 1)
    lines = []
    for lo, hi, c in zip(edges[:-1], edges[1:], counts, strict=True):
        if c == 0 and (lo > x.max() or hi <= x.min()):
            continue
        bar = "#" * max(1 if c else 0, round(width * math.log1p(c) / math.log1p(top)))
        label = f"[{lo:>5g}, {hi:>5g})" if math.isfinite(hi) else f"[{lo:>5g},   inf)"
        lines.append(f"  {label} us  {bar:<{width}} {int(c)}")
    return lines


def format_report(r: LatencyReport) -> str:
    """The printed table: percentiles of the update and of the wake-up, overruns, gc, histogram."""
    pin = "not pinned" if r.cpu is None else f"pinned to CPU {r.cpu}"
    sched = "default scheduler" if r.fifo is None else f"SCHED_FIFO {r.fifo}"
    la = " / ".join(f"{x:.2f}" for x in r.loadavg_start)
    lb = " / ".join(f"{x:.2f}" for x in r.loadavg_end)
    out = [
        f"supertwist latency {r.scenario}: {r.calls} updates paced at "
        f"{1e6 / r.period_us:g} Hz ({r.pacing}), gc {r.gc_mode}, {pin}, {sched}, "
        f"{r.load} load processes",
        f"host: {r.ncpu} CPUs; load average (1/5/15 min) {la} before, {lb} after",
        "",
        f"{'[us]':<22}{'p50':>9}{'p99':>9}{'p99.9':>9}{'max':>9}",
    ]
    for label, x in (("update", r.update_us), ("wake-up lateness", r.late_us)):
        p = r.percentiles(x)
        cells = "".join(f"{p[k]:>9.1f}" for k in ("p50", "p99", "p99.9", "max"))
        out.append(f"{label:<22}{cells}")
    out += [
        "",
        f"periods overrun (lateness + update > {r.period_us:g} us): {r.overruns} of {r.calls}",
        f"gc collections during the loop (gen 0/1/2): {'/'.join(str(x) for x in r.gc_runs)}",
        "",
        "update durations:",
        *_histogram(r.update_us),
    ]
    return "\n".join(out)
