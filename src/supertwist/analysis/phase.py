"""Phase portraits of a law on the scalar reduced loop (see :mod:`.reduced_loop`)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from .reduced_loop import ReducedLoopResult

__all__ = ["phase_figure", "plot_phase_portrait", "summarize"]


def summarize(r: ReducedLoopResult) -> str:
    """One paragraph: worst late error, TV, and how many starts end on a limit cycle."""
    worst = int(np.argmax(r.max_error_late))
    cyc = int(r.limit_cycle.sum())
    lines = [
        f"{r.label}: {len(r.starts)} starts, worst max|e| over the second half "
        f"{r.max_error_late.max():.2e} rad (from e0 = {r.starts[worst, 0]:+.2f} rad, "
        f"ev0 = {r.starts[worst, 1]:+.2f} rad/s)",
        f"  control TV over the second half: median {np.median(r.control_tv):.3g}, "
        f"max {r.control_tv.max():.3g} rad/s^2",
        f"  limit cycles: {cyc} of {len(r.starts)} starts"
        + (f" (amplitude up to {r.amplitude_last[r.limit_cycle].max():.2e} rad)" if cyc else ""),
    ]
    return "\n".join(lines)


def phase_figure(r: ReducedLoopResult) -> Any:
    """The phase portrait as a matplotlib Figure (see :func:`plot_phase_portrait`)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    fig = Figure(figsize=(11, 4.6), constrained_layout=True)
    FigureCanvasAgg(fig)
    ax0, ax1 = fig.subplots(1, 2)
    late = r.t >= r.t[-1] - 2.0
    for j in range(r.e.shape[1]):
        color = "tab:red" if r.limit_cycle[j] else "tab:blue"
        ax0.plot(r.e[:, j], r.ev[:, j], color=color, lw=0.5, alpha=0.6)
        ax1.plot(r.e[late, j], r.ev[late, j], color=color, lw=0.6, alpha=0.7)
    ax0.plot(r.starts[:, 0], r.starts[:, 1], "k.", ms=3)
    ax0.set(xlabel="e [rad]", ylabel="ev [rad/s]", title=f"{r.label}: trajectories")
    # the last 2 s on symmetric linear axes, 5 ticks at most, a common power of ten
    for which, data in (("x", r.e[late]), ("y", r.ev[late])):
        peak = float(np.abs(data).max()) if data.size else 0.0
        lim = 1.1 * peak if peak > 0 else 1.0
        (ax1.set_xlim if which == "x" else ax1.set_ylim)(-lim, lim)
        axis = ax1.xaxis if which == "x" else ax1.yaxis
        axis.set_major_locator(MaxNLocator(5, symmetric=True))
    ax1.ticklabel_format(style="sci", scilimits=(-2, 3), useMathText=True)
    cyc = int(r.limit_cycle.sum())
    ax1.set(
        xlabel="e [rad]",
        ylabel="ev [rad/s]",
        title=f"last 2 s: {cyc} limit cycle(s) in red, worst |e| {r.amplitude_last.max():.1e}",
    )
    for ax in (ax0, ax1):
        ax.grid(True, alpha=0.3)
    return fig


def plot_phase_portrait(r: ReducedLoopResult, path: str | Path) -> Path:
    """(e, ev) trajectories from every start; limit cycles in red, with a zoom on the end.

    Left: the whole trajectories. Right: the last 2 s of each, on symmetric linear axes scaled
    to them (a common power of ten beside each axis), where a converged start shrinks to the
    origin and a limit cycle stays a closed orbit.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    phase_figure(r).savefig(path, dpi=110)
    return path
