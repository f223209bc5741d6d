"""``supertwist run``: simulate a scenario and write its result, metrics, scenario and figures.

The output directory is locked for the run (a second run into it fails at once,
:class:`OutputBusyError`). Everything is written into a hidden staging folder inside it and
moved into place when the run ends: the previous run's files are removed first, ``meta.json``
(the last file of a result) before anything else and back last, so the folder never holds a
mix of two runs' files that loads. SIGINT and SIGTERM stop the simulation, and the signals
computed so far are saved with ``complete: false`` in ``meta.json``; a run stopped before its
first period saves nothing and leaves the previous result in place.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import sys
import tempfile
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .analysis.metrics import Metrics, compute_metrics
from .analysis.status import classify
from .errors import ConfigError, SimulationError, SupertwistError
from .scenarios import Scenario, load_scenario
from .sim.result import SimResult, atomic_write
from .sim.simulate import simulate

__all__ = ["OutputBusyError", "RUN_FILES", "RunInterrupted", "RunOutput", "run_scenario"]

#: the files of one run in its output directory (``meta.json`` comes last)
RUN_FILES = ("scenario.toml", "result.npz", "metrics.json", "figures")
LOCK_NAME = ".supertwist.lock"


class OutputBusyError(SupertwistError):
    """Another run holds the output directory (``supertwist`` exits with code 3)."""

    exit_code = 3


class RunInterrupted(KeyboardInterrupt):
    """SIGTERM (or SIGINT) stopped a run.

    Attributes:
        signum: the signal number.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


@dataclass
class RunOutput:
    """What :func:`run_scenario` wrote."""

    directory: Path
    result: SimResult
    metrics: Metrics
    figures: list[Path]
    robot: Any = None


def _write_text(path: Path, text: str) -> None:
    atomic_write(path, lambda fh: fh.write(text.encode()))


def prepare_output(out: str | Path) -> Path:
    """Create the output directory; ConfigError when it cannot be one."""
    if str(out).strip() == "":
        raise ConfigError("--out is empty; give a directory")
    d = Path(out)
    if d.exists() and not d.is_dir():
        raise ConfigError(f"--out {d} exists and is not a directory")
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"--out {d}: cannot create the directory ({exc.strerror})") from None
    if not os.access(d, os.W_OK | os.X_OK):
        raise ConfigError(f"--out {d}: the directory is not writable")
    return d


@contextlib.contextmanager
def output_lock(d: Path) -> Iterator[None]:
    """Hold the lock of output directory ``d`` (``flock``; released by the kernel on any exit).

    Raises:
        OutputBusyError: another process holds it.
    """
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: no lock
        yield
        return
    fd = os.open(d / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            other = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
            raise OutputBusyError(
                f"--out {d} is in use by another supertwist run (pid {other}); wait for it to "
                "finish or choose another --out"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)


@contextlib.contextmanager
def _terminate_as_interrupt() -> Iterator[None]:
    """SIGTERM raises :class:`RunInterrupted` while the run lasts (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: Any) -> None:
        raise RunInterrupted(signum)

    old = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


@contextlib.contextmanager
def _signals_blocked() -> Iterator[None]:
    """Defer SIGINT and SIGTERM (e.g. while the files of a run are moved into place)."""
    sigs = {signal.SIGINT, signal.SIGTERM}
    old = signal.pthread_sigmask(signal.SIG_BLOCK, sigs)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def commit(stage: Path, d: Path) -> None:
    """Replace the run in ``d`` by the files in ``stage``: old ``meta.json`` first, new last."""
    with _signals_blocked():
        (d / "meta.json").unlink(missing_ok=True)
        for name in RUN_FILES:
            old = d / name
            if old.is_dir() and not old.is_symlink():
                shutil.rmtree(old)
            elif old.exists() or old.is_symlink():
                old.unlink()
        for name in RUN_FILES:
            if (stage / name).exists():
                os.replace(stage / name, d / name)
        if (stage / "meta.json").exists():
            os.replace(stage / "meta.json", d / "meta.json")
        fd = os.open(d, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def run_scenario(
    scenario: str | Path | Scenario,
    out: str | Path,
    overrides: list[str] | dict[str, Any] | None = None,
    *,
    progress: bool = True,
    figures: bool = True,
    live: Any = None,
    mcap: str | Path | None = None,
) -> RunOutput:
    """Simulate; write ``result.npz``, ``meta.json``, ``metrics.json``, ``scenario.toml``, figures.

    The scenario is built (and checked) before the directory is touched. The directory is
    locked; the files are staged and moved into place at the end, replacing the previous
    run's (module docstring). When the run diverges or is interrupted (SIGINT, SIGTERM), the
    signals computed so far are saved (``meta.json``: ``complete: false`` and the reason) and
    the exception is raised again; interrupted before its first period, it saves nothing and
    ``out`` keeps its previous result.

    Args:
        scenario: built-in name, TOML path, or a built :class:`Scenario`.
        out: output directory (created).
        overrides: ``["table.key=value"]`` or a nested dict, applied to a name or path.
        progress: progress bar on stderr.
        figures: draw the ten figures.
        live: optional live viewer passed to :func:`~supertwist.simulate`.
        mcap: also write the run as an MCAP file of ROS 2 messages there, with the controller's
            health of every period (:mod:`supertwist.sim.mcap_log`; a run that stopped early
            too). Needs the ``mcap`` extra.

    Raises:
        ConfigError: an invalid scenario or an unusable ``out``.
        OutputBusyError: another run writes into ``out``.
        SimulationError: the run diverged (partial result saved).
        KeyboardInterrupt: SIGINT, or :class:`RunInterrupted` on SIGTERM (partial result saved).
    """
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario, overrides)
    mcap_path = _check_mcap(mcap)
    d = prepare_output(out)
    with output_lock(d), _terminate_as_interrupt():
        for stale in d.glob(".staging-*"):  # left by a killed run (we hold the lock)
            shutil.rmtree(stale, ignore_errors=True)
        stage = Path(tempfile.mkdtemp(dir=d, prefix=".staging-"))
        try:
            return _run_into(sc, d, stage, progress, figures, live, mcap_path)
        finally:
            shutil.rmtree(stage, ignore_errors=True)


def _check_mcap(mcap: str | Path | None) -> Path | None:
    """The MCAP path, checked before the run (its folder exists, the extra is installed)."""
    if mcap is None:
        return None
    p = Path(mcap)
    if str(mcap).strip() == "" or p.is_dir():
        raise ConfigError(f"--mcap {mcap!r} must be a file path (e.g. run.mcap)")
    if not p.parent.is_dir():
        raise ConfigError(f"--mcap {p}: the folder {p.parent} does not exist")
    try:
        import mcap_ros2.writer  # noqa: F401
    except ImportError:
        msg = "--mcap needs mcap-ros2-support: pip install 'supertwist[mcap]'"
        raise ConfigError(msg) from None
    return p


def _run_into(
    sc: Scenario,
    d: Path,
    stage: Path,
    progress: bool,
    figures: bool,
    live: Any,
    mcap: Path | None = None,
) -> RunOutput:
    from .sim.health_log import HealthRecorder

    _write_text(stage / "scenario.toml", sc.to_toml())
    rec = None
    if mcap is not None and hasattr(sc.controller, "out"):  # (a built-in: health rows)
        rec = HealthRecorder(sc.controller, int(round(sc.duration / sc.control_period)) + 1)
    try:
        result = simulate(sc, progress=progress, live=live, controller=rec)
    except SimulationError as exc:
        _save_partial(getattr(exc, "result", None), stage, d, "diverged", rec, mcap)
        raise
    except KeyboardInterrupt as exc:
        if not _save_partial(
            getattr(exc, "partial_result", None), stage, d, "interrupted", rec, mcap
        ):
            exc.detail = f"before the first period: nothing saved, {d} is as it was"  # type: ignore[attr-defined]
        raise
    result.meta["complete"] = True
    result.save(stage)
    if mcap is not None:
        _write_mcap(result, rec, mcap)
    metrics = compute_metrics(result)
    metrics.status = classify(
        result, sc.plant.effort_limits, metrics, resolution=float(sc.sensor.resolution)
    ).to_dict()
    figs: list[Path] = []
    try:
        _write_text(stage / "metrics.json", json.dumps(metrics.to_dict(), indent=2) + "\n")
        if figures:
            from .analysis.figures import plot_figures

            figs = plot_figures(result, stage / "figures")
    except KeyboardInterrupt:
        commit(stage, d)  # the result is complete; the figures were not all drawn
        raise
    commit(stage, d)
    return RunOutput(d, result, metrics, [d / "figures" / p.name for p in figs], sc.robot)


def _save_partial(
    partial: SimResult | None,
    stage: Path,
    d: Path,
    why: str,
    rec: Any = None,
    mcap: Path | None = None,
) -> bool:
    """Save the signals of a run that stopped early, ``complete: false``, and commit them.

    A run stopped before its first period (during the start-up: the kernels' compilation, the
    controller's reset) has nothing to save: ``d`` keeps its previous result and this returns
    False.
    """
    if partial is None or int(partial.meta.get("steps", partial.t.size - 1)) < 1:
        return False
    partial.meta["complete"] = False
    partial.meta["stopped"] = why
    partial.save(stage)
    commit(stage, d)
    if mcap is not None:
        _write_mcap(partial, rec, mcap)
    return True


def _write_mcap(result: SimResult, rec: Any, path: Path) -> None:
    """The MCAP log of a run with its recorded health (the rows ``record_every`` keeps)."""
    log = None
    if rec is not None:
        every = int(result.meta.get("record_every", 1))
        log, rows = rec.log(), len(result.t)
        for name in ("innovation", "flags", "fault_periods"):
            setattr(log, name, getattr(log, name)[::every][:rows])
        log = log if log.innovation.shape[0] == rows else None
    result.to_mcap(path, log)


def print_summary(out: RunOutput, stream: Any = None) -> None:
    """A short human summary of a run."""
    stream = stream or sys.stdout
    m = out.metrics
    r = out.result

    def fmt(xs: list[Any]) -> str:
        return "[" + ", ".join("-" if x is None else f"{x:.3e}" for x in xs) + "]"

    print(
        f"scenario   {r.meta.get('scenario')}  ({r.dof} joints, {m.steps} steps, "
        f"{m.wall_time_s:.2f} s wall, {m.steps_per_s:,.0f} steps/s)",
        file=stream,
    )
    if out.robot is not None:
        from ._grippers import describe_robot

        for line in describe_robot(out.robot):
            print(line, file=stream)
    for line in status_lines(m.status):
        print(line, file=stream)
    print(f"window     t in [{m.window[0]:g}, {m.window[1]:g}] s", file=stream)
    print(f"rms error                      {fmt(m.rms_error)} rad", file=stream)
    print(f"max error                      {fmt(m.max_error)} rad", file=stream)
    print(
        f"rms velocity estimation error  {fmt(m.rms_velocity_estimation_error)} rad/s", file=stream
    )
    print(
        f"convergence time (|e| <= {m.convergence_tolerance:g})  {fmt(m.convergence_time)} s",
        file=stream,
    )
    print(f"control total variation        {fmt(m.control_tv)} N m", file=stream)
    print(f"max torque                     {fmt(m.max_torque)} N m", file=stream)
    for e in m.limit:
        print(
            f"joint stop     {e['joint']} ({e['side']} limit {e['position']:g} rad) reached at "
            f"t = {e['time']:.4g} s, at most {e['max_overshoot']:.2g} rad past it",
            file=stream,
        )
    print(
        f"wrote      {out.directory}/result.npz, metrics.json, scenario.toml"
        + (f", figures/ ({len(out.figures)} PNG)" if out.figures else ""),
        file=stream,
    )


def status_lines(status: dict[str, Any] | None) -> list[str]:
    """The status of a run as the lines ``supertwist run`` prints."""
    if not status:
        return []
    tol = f"{status['tolerance']:g} rad"
    if status.get("tolerance_counts"):
        tol += f" = {status['tolerance_counts']:.0f} encoder counts"
    rms = "yes" if status["converged_rms"] else "no"
    out = [f"status     {status['status']}: {status['reason']} (tolerance {tol}; rms <= "
           f"{status['rms_tolerance']:g} rad: {rms})"]  # fmt: skip
    if status["saturated"]:
        out.append("saturated  " + ", ".join(
            f"{k} {v:.1%} of the run" for k, v in status["saturated"].items()))  # fmt: skip
    for f in status["faults"]:
        end = "still in fault" if f["end"] is None else f"to t = {f['end']:.4g} s"
        out.append(f"fault      {f['joint']} from t = {f['start']:.4g} s {end} "
                   f"({'; '.join(f['flags'])})")  # fmt: skip
    return out
