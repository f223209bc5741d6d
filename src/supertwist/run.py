"""``supertwist run``: simulate a scenario and write its result, metrics, scenario and figures."""

from __future__ import annotations

import json
import os
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .analysis.metrics import Metrics, compute_metrics
from .errors import SimulationError
from .scenarios import Scenario, load_scenario
from .sim.result import SimResult
from .sim.simulate import simulate

__all__ = ["RunOutput", "run_scenario"]


@dataclass
class RunOutput:
    """What :func:`run_scenario` wrote."""

    directory: Path
    result: SimResult
    metrics: Metrics
    figures: list[Path]


def _write_text(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
    os.replace(tmp, path)


def run_scenario(
    scenario: str | Path | Scenario,
    out: str | Path,
    overrides: list[str] | dict[str, Any] | None = None,
    *,
    progress: bool = True,
    figures: bool = True,
    live: Any = None,
) -> RunOutput:
    """Simulate and write ``out/result.npz``, ``metrics.json``, ``scenario.toml``, ``figures/``.

    Each file is written whole (temporary file, then rename). When the run diverges, the signals
    computed so far are still saved (``meta.json`` records the failure) and the
    :class:`~supertwist.SimulationError` is raised again.

    Args:
        scenario: built-in name, TOML path, or a built :class:`Scenario`.
        out: output directory (created).
        overrides: ``["table.key=value"]`` or a nested dict, applied to a name or path.
        progress: progress bar on stderr.
        figures: draw the ten figures.
        live: optional live viewer passed to :func:`~supertwist.simulate`.
    """
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario, overrides)
    d = Path(out)
    d.mkdir(parents=True, exist_ok=True)
    _write_text(d / "scenario.toml", sc.to_toml())
    try:
        result = simulate(sc, progress=progress, live=live)
    except SimulationError as exc:
        partial = getattr(exc, "result", None)
        if partial is not None:
            partial.save(d)
        raise
    result.save(d)
    metrics = compute_metrics(result)
    _write_text(d / "metrics.json", json.dumps(metrics.to_dict(), indent=2) + "\n")
    figs: list[Path] = []
    if figures:
        from .analysis.figures import plot_figures

        figs = plot_figures(result, d / "figures")
    return RunOutput(d, result, metrics, figs)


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
    print(
        f"wrote      {out.directory}/result.npz, metrics.json, scenario.toml"
        + (f", figures/ ({len(out.figures)} PNG)" if out.figures else ""),
        file=stream,
    )
