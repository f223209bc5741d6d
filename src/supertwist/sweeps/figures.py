"""The sweep's figures: ECDF of the worst-joint rms, convergence rate per varied key, worst draws.

* ``ecdf.png``: per controller, the empirical CDF of the worst-joint rms error over the draws
  (log scale); runs that did not finish are off the right edge, so a curve that stops below 1
  says how many failed;
* ``rate_vs_keys.png``: per sampled column, the convergence rate per controller in quantile
  bins of that column, with its 95 % Wilson interval (one panel each);
* ``worst_draws.png``: the worst draw of each controller, simulated again here: the worst-joint
  ``|q - q_des|`` against time.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import MissingMeshWarning, SimulationError
from ..scenarios.build import build_scenario
from ..sim.simulate import simulate
from .draws import draw_config
from .summary import wilson

__all__ = ["plot_rate_vs_keys", "plot_sweep", "rate_bins"]

#: quantile bins per varied column
BINS = 6


def _figure(w: float, h: float) -> Any:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(w, h), constrained_layout=True)
    FigureCanvasAgg(fig)
    return fig


def _col(table: Any, name: str) -> np.ndarray:
    return np.asarray(table.column(name).to_pylist())


def plot_ecdf(table: Any, controllers: Sequence[str], path: Path) -> Path:
    """``ecdf.png``: the ECDF of the worst-joint rms error per controller."""
    fig = _figure(7, 4.2)
    ax = fig.subplots()
    ctrl, status = _col(table, "controller"), _col(table, "status")
    rms = np.asarray(_col(table, "rms_worst"), dtype=float)
    for name in controllers:
        m = ctrl == name
        finished = (status != "diverged") & (status != "error")
        x = np.sort(rms[m & finished])
        if m.sum() == 0 or x.size == 0:
            continue
        y = np.arange(1, x.size + 1) / m.sum()
        ax.step(np.maximum(x, 1e-12), y, where="post", label=name)
    ax.set_xscale("log")
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("worst-joint rms error [rad] (second half of the run)")
    ax.set_ylabel("fraction of draws")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=110)
    return path


def rate_bins(
    x: np.ndarray, converged: np.ndarray, bins: int = BINS
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Convergence rate in quantile bins of ``x``, with its 95 % Wilson interval.

    Returns:
        ``(mid, rate, lo, hi, n)`` per bin: the bin's centre, the rate (nan for an empty bin),
        the interval's bounds and the number of draws.
    """
    edges = np.unique(np.quantile(x, np.linspace(0, 1, bins + 1)))
    if edges.size < 2:
        edges = np.array([x.min() - 0.5, x.max() + 0.5])
    mid = 0.5 * (edges[1:] + edges[:-1])
    idx = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, edges.size - 2)
    n = np.array([np.count_nonzero(idx == b) for b in range(mid.size)])
    k = np.array([np.count_nonzero(converged[idx == b]) for b in range(mid.size)])
    with np.errstate(invalid="ignore", divide="ignore"):
        rate = np.where(n > 0, k / np.maximum(n, 1), np.nan)
    lo, hi = np.array([wilson(int(kb), int(nb)) if nb else (np.nan, np.nan)
                       for kb, nb in zip(k, n, strict=True)]).T  # fmt: skip
    return mid, rate, lo, hi, n


def plot_rate_vs_keys(
    table: Any, controllers: Sequence[str], columns: Sequence[str], path: Path
) -> Path:
    """``rate_vs_keys.png``: convergence rate per quantile bin of each sampled column.

    Each point carries its 95 % Wilson interval (a bin of a few draws has a wide one); the
    controllers' points are set side by side within a bin so that the intervals do not hide
    each other.
    """
    k = max(1, len(columns))
    ncol = min(4, k)
    nrow = math.ceil(k / ncol)
    fig = _figure(3.4 * ncol + 0.5, 2.8 * nrow + 0.5)
    axes = np.atleast_1d(fig.subplots(nrow, ncol, squeeze=False)).ravel()
    ctrl, conv = _col(table, "controller"), _col(table, "converged").astype(bool)
    for ax, col in zip(axes, columns, strict=False):
        x = np.asarray(_col(table, col), dtype=float)
        span = float(np.ptp(x)) or 1.0
        for c, name in enumerate(controllers):
            m = ctrl == name
            if not np.any(m):
                continue
            mid, rate, lo, hi, _ = rate_bins(x[m], conv[m])
            dx = (c - (len(controllers) - 1) / 2) * 0.012 * span
            ax.errorbar(mid + dx, rate, yerr=[rate - lo, hi - rate], fmt="o-", ms=3, lw=1,
                        capsize=2, elinewidth=0.8, label=name)  # fmt: skip
        ax.set_title(col, fontsize=8)
        ax.set_ylim(-0.03, 1.03)
        ax.grid(True, alpha=0.3)
    for ax in axes[len(columns) :]:
        ax.set_visible(False)
    axes[0].set_ylabel("convergence rate (95 % Wilson)")
    axes[0].legend(fontsize=7)
    fig.savefig(path, dpi=100)
    return path


def plot_worst(summary: dict[str, Any], base: dict[str, Any], label: str, path: Path) -> Path:
    """``worst_draws.png``: each controller's worst draw simulated again, worst-joint error."""
    per = [s for s in summary["controllers"] if s.get("worst_draw_overrides") is not None]
    fig = _figure(8, 2.2 * max(1, len(per)) + 0.5)
    axes = np.atleast_1d(fig.subplots(max(1, len(per)), 1, squeeze=False)[:, 0])
    for ax, s in zip(axes, per, strict=False):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MissingMeshWarning)
            sc = build_scenario(draw_config(base, s["worst_draw_overrides"]), label)
        try:
            r = simulate(sc, controller=sc.make_controller(s["controller"]))
            note = ""
        except SimulationError as exc:
            r = exc.result
            note = f", diverged at t = {exc.time:g} s"
        if r is not None and len(r.t) > 1:
            err = np.abs(np.asarray(r.error))
            step = max(1, err.shape[0] // 4000)
            ax.semilogy(r.t[::step], np.maximum(err.max(axis=1)[::step], 1e-12), lw=0.8)
        ax.set_title(f"{s['controller']}: draw {s['worst_draw']}{note}", fontsize=9)
        ax.set_ylabel("max_j |e_j| [rad]")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    fig.savefig(path, dpi=100)
    return path


def plot_sweep(
    table: Any,
    summary: dict[str, Any],
    columns: Sequence[str],
    directory: Path,
    base: dict[str, Any],
    label: str,
) -> list[Path]:
    """Every figure of a sweep into ``directory``; their paths."""
    names = [s["controller"] for s in summary["controllers"]]
    out = [plot_ecdf(table, names, directory / "ecdf.png")]
    if columns:
        out.append(plot_rate_vs_keys(table, names, columns, directory / "rate_vs_keys.png"))
    out.append(plot_worst(summary, base, label, directory / "worst_draws.png"))
    return out
