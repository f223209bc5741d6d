"""The comparison's tables: comparison.csv and comparison.md."""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path
from typing import Any

from .rows import PER_JOINT, UNITS, Comparison

__all__ = ["to_csv", "to_markdown", "write_text"]


def write_text(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (a temporary file, then a rename)."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
    return path


def _columns(n: int) -> list[str]:
    cols = ["controller", "oracle", "status", "diverged_at_s"]
    for k in PER_JOINT:
        cols += [f"{k}_j{j + 1}" for j in range(n)]
    return [*cols, "wall_time_s"]


def to_csv(comp: Comparison) -> str:
    """comparison.csv: one row per controller, per-joint columns ``<metric>_j<i>``."""
    n = len(comp.joint_names)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(_columns(n))
    for r in comp.rows:
        line: list[Any] = [r.controller, "oracle" if r.oracle else "", r.status]
        line.append("" if r.diverged_at is None else f"{r.diverged_at:.6g}")
        for k in PER_JOINT:
            vals = r.metrics.get(k, [None] * n)
            line += ["" if x is None else repr(float(x)) for x in vals]
        line.append(f"{r.wall_time_s:.4f}")
        w.writerow(line)
    return buf.getvalue()


def _fmt(xs: list[float | None]) -> str:
    return " / ".join("-" if x is None else f"{x:.3g}" for x in xs)


def to_markdown(comp: Comparison, wall: float | None = None) -> str:
    """comparison.md: the table (per-joint values as ``j1 / j2 / ...``) and notes."""
    lines = [
        f"# Comparison on `{comp.scenario}`",
        "",
        f"Joints: {', '.join(comp.joint_names)}. Errors over the second half of the run; "
        "convergence time: |e| <= 5e-3 rad from then on (`-`: never). Values per joint as "
        "`j1 / j2 / ...`.",
        "",
        "| controller | status | "
        + " | ".join(f"{k.replace('_', ' ')} [{UNITS[k]}]" for k in PER_JOINT)
        + " | wall [s] |",
        "|---|---|" + "---|" * len(PER_JOINT) + "---|",
    ]
    for r in comp.rows:
        if r.completed:
            cells = [_fmt(r.metrics[k]) for k in PER_JOINT]
            status = r.status if r.status == "ok" else f"**{r.status}**"
        else:
            when = f" at t = {r.diverged_at:g} s" if r.diverged_at is not None else ""
            status = f"**{r.status}**{when}"
            cells = [r.status] * len(PER_JOINT)
        lines.append(f"| {r.label} | {status} | " + " | ".join(cells) + f" | {r.wall_time_s:.1f} |")
    lines.append("")
    if any(r.oracle for r in comp.rows):
        lines.append(
            "(oracle): reads the plant's true velocity, not position-only; an upper bound on "
            "what a velocity observer can give, not a deployable controller. Its velocity "
            "estimation error is 0 by construction."
        )
        lines.append("")
    for r in comp.rows:
        if r.status != "ok" and r.message:  # (why it did not track)
            lines.append(f"- {r.label}: {r.message.splitlines()[0]}")
    if wall is not None:
        lines += ["", f"Total wall time {wall:.1f} s."]
    return "\n".join(lines) + "\n"
