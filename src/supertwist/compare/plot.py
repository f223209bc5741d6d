"""The comparison's overlay figures: tracking error and control input, one panel per joint."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .rows import Comparison

__all__ = ["plot_comparison"]


def plot_comparison(comp: Comparison, directory: Path) -> list[Path]:
    """Overlay figures: |tracking error| (log) and torque, one panel per joint."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    n = len(comp.joint_names)
    out = []
    for kind, fname, ylabel in (
        ("error", "comparison_error.png", "|q - q_des| [rad]"),
        ("tau", "comparison_torque.png", "tau [N m]"),
    ):
        fig = Figure(figsize=(9, 2.4 * n + 0.6), constrained_layout=True)
        FigureCanvasAgg(fig)
        axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
        for r in comp.rows:
            data = getattr(r, kind)
            if r.t is None or data is None:
                continue
            for j, ax in enumerate(axes):
                y = np.abs(data[:, j]) if kind == "error" else data[:, j]
                if kind == "error":
                    y = np.maximum(y, 1e-12)
                ax.plot(r.t, y, lw=0.8, label=r.label, ls="--" if r.oracle else "-")
        for j, ax in enumerate(axes):
            if kind == "error":
                ax.set_yscale("log")
            ax.set_ylabel(f"{comp.joint_names[j]}\n{ylabel}")
            ax.grid(True, alpha=0.3)
        axes[-1].set_xlabel("t [s]")
        axes[0].legend(fontsize=7, ncol=4, loc="upper right")
        axes[0].set_title(
            f"{comp.scenario}: {'tracking error' if kind == 'error' else 'control input'}"
        )
        p = directory / fname
        fig.savefig(p, dpi=110)
        out.append(p)
    return out
