"""The comparison's figures, readable with a dozen laws.

* ``comparison_ranked.png``: the laws ranked by their worst-joint rms error (best at the top),
  beside their control total variation, one bar each (log scales, values written out); a law
  that diverged or failed sits at the bottom with what happened;
* ``comparison_error.png``: small multiples, one panel per law: the worst-joint
  ``|q - q_des|`` against time on a shared log scale (the best law's curve in grey behind each);
* ``comparison_torque.png``: the control input, one panel per joint, a line per law, the legend
  beside the panels (not over the lines).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from .rows import Comparison, ComparisonRow

__all__ = [
    "plot_comparison",
    "plot_error_panels",
    "plot_ranked",
    "ranked_figure",
    "ranked_rows",
]


def _figure(w: float, h: float) -> Any:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(w, h), constrained_layout=True)
    FigureCanvasAgg(fig)
    return fig


def _worst(r: ComparisonRow, key: str) -> float:
    vals = [x for x in r.metrics.get(key, []) if x is not None and math.isfinite(x)]
    return max(vals) if vals and r.completed else math.nan


def ranked_rows(comp: Comparison) -> tuple[list[ComparisonRow], list[ComparisonRow]]:
    """The laws with a finite error, best (smallest worst-joint rms) first; then the others."""
    ok = [r for r in comp.rows if math.isfinite(_worst(r, "rms_error"))]
    ok.sort(key=lambda r: _worst(r, "rms_error"))
    return ok, [r for r in comp.rows if r not in ok]


def _why(r: ComparisonRow) -> str:
    if r.status == "diverged":
        return "diverged" + (f" at t = {r.diverged_at:.3g} s" if r.diverged_at is not None else "")
    return r.status if r.status != "ok" else "no finite error"


def plot_ranked(comp: Comparison, path: Path) -> Path:
    """``comparison_ranked.png``: worst-joint rms error and control TV per law, ranked."""
    ranked_figure(comp).savefig(path, dpi=110)
    return path


def ranked_figure(comp: Comparison) -> Any:
    """The figure of :func:`plot_ranked` (a matplotlib Figure)."""
    ok, bad = ranked_rows(comp)
    n = len(ok) + len(bad)
    fig = _figure(10, 0.38 * n + 1.5)
    ax_e, ax_tv = fig.subplots(1, 2, sharey=True)
    y = np.arange(n)
    labels = [r.label for r in ok] + [r.label for r in bad]
    for ax, key, what, color in (
        (ax_e, "rms_error", "worst-joint rms error [rad]", "tab:blue"),
        (ax_tv, "control_tv", "worst-joint control total variation [N m]", "tab:orange"),
    ):
        vals = np.array([_worst(r, key) for r in ok])
        ax.barh(y[: len(ok)], vals, color=color, height=0.6)
        ax.set_xscale("log")
        good = vals[np.isfinite(vals) & (vals > 0)]
        lo, hi = (good.min(), good.max()) if good.size else (1e-3, 1.0)
        ax.set_xlim(lo / 5, hi * 30)
        for k, v in enumerate(vals):
            if math.isfinite(v) and v > 0:
                ax.text(v * 1.15, k, f"{v:.2g}", va="center", fontsize=8)
        for k, r in enumerate(bad, start=len(ok)):
            ax.text(lo / 4, k, _why(r), va="center", fontsize=8, color="tab:red")
        ax.set_xlabel(what)
        ax.grid(True, axis="x", alpha=0.3)
    ax_e.set_yticks(y, labels, fontsize=9)
    ax_e.invert_yaxis()
    fig.suptitle(f"{comp.scenario}: {n} controllers ranked by tracking error (best at the top)")
    return fig


def plot_error_panels(comp: Comparison, path: Path) -> Path:
    """``comparison_error.png``: one panel per law, worst-joint |error| against time."""
    ok, bad = ranked_rows(comp)
    rows = [r for r in [*ok, *bad] if r.t is not None and r.error is not None]
    ncol = 3 if len(rows) > 4 else max(1, len(rows))
    nrow = max(1, math.ceil(len(rows) / ncol))
    fig = _figure(3.6 * ncol, 2.0 * nrow + 0.6)
    axes = np.atleast_1d(fig.subplots(nrow, ncol, sharex=True, sharey=True, squeeze=False)).ravel()
    best = rows[0] if rows else None
    for ax, r in zip(axes, rows, strict=False):
        e = np.maximum(np.abs(np.asarray(r.error)).max(axis=1), 1e-12)
        if best is not None and r is not best and best.t is not None and best.error is not None:
            eb = np.maximum(np.abs(np.asarray(best.error)).max(axis=1), 1e-12)
            ax.semilogy(best.t, eb, lw=0.6, color="0.75")
        ax.semilogy(r.t, e, lw=0.8, color="tab:red" if r.status != "ok" else "tab:blue")
        ax.set_title(r.label + ("" if r.status == "ok" else f" ({_why(r)})"), fontsize=9)
        ax.grid(True, alpha=0.3)
    for ax in axes[len(rows) :]:
        ax.set_visible(False)
    for ax in axes[::ncol]:
        ax.set_ylabel("max_j |q - q_des| [rad]", fontsize=8)
    for ax in axes[max(0, len(rows) - ncol) : len(rows)]:
        ax.set_xlabel("t [s]")
    note = f" (grey: {best.label}, the best)" if best is not None and len(rows) > 1 else ""
    fig.suptitle(f"{comp.scenario}: worst-joint tracking error per controller{note}")
    fig.savefig(path, dpi=100)
    return path


def plot_torque(comp: Comparison, path: Path) -> Path:
    """``comparison_torque.png``: the torque per joint, one line per law, legend outside."""
    n = len(comp.joint_names)
    fig = _figure(11, 2.2 * n + 0.6)
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    for r in comp.rows:
        if r.t is None or r.tau is None:
            continue
        for j, ax in enumerate(axes):
            ax.plot(r.t, r.tau[:, j], lw=0.7, label=r.label, ls="--" if r.oracle else "-")
    for j, ax in enumerate(axes):
        ax.set_ylabel(f"{comp.joint_names[j]}\ntau [N m]")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    handles, labels = axes[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside right upper", fontsize=8)
    axes[0].set_title(f"{comp.scenario}: control input")
    fig.savefig(path, dpi=100)
    return path


def plot_comparison(comp: Comparison, directory: Path) -> list[Path]:
    """The comparison's figures (module docstring) into ``directory``; their paths."""
    return [
        plot_ranked(comp, directory / "comparison_ranked.png"),
        plot_error_panels(comp, directory / "comparison_error.png"),
        plot_torque(comp, directory / "comparison_torque.png"),
    ]
