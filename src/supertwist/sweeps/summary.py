"""The sweep's summary: convergence rate (Wilson 95 %), error quantiles, ranking, worst draws.

A draw *converges* for a controller when its run finished (no divergence, no error) and every
joint's error stays within the convergence tolerance (5e-3 rad) over the whole second half of
the run, the window of the error metrics (:func:`~supertwist.compute_metrics`: every joint's
convergence time is at most half the duration). The worst-joint rms error of a run that did not
finish counts as infinite in the quantiles. Controllers are ranked by convergence rate (higher
first), then by the p95 of the worst-joint rms error (lower first).
"""

from __future__ import annotations

import json
import math
import shlex
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .draws import VarySpec, make_draw

__all__ = ["rank", "reproduce_command", "summarize", "to_markdown", "wilson", "write_summary"]

#: z of a two-sided 95 % interval
Z95 = 1.959963984540054


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a proportion ``k / n`` (default 95 %); (0, 1) when n = 0."""
    if n <= 0:
        return 0.0, 1.0
    p = k / n
    den = 1.0 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    lo = 0.0 if k == 0 else max(0.0, mid - half)
    return lo, 1.0 if k == n else min(1.0, mid + half)


def _q(x: np.ndarray, p: float) -> float:
    return float(np.quantile(x, p, method="linear")) if x.size else float("nan")


def reproduce_command(directory: Path, controller: str, overrides: Sequence[str]) -> str:
    """The ``supertwist run`` command that recomputes one (draw, controller) bit for bit."""
    args = ["supertwist", "run", str(directory / "scenario.toml"), "--controller", controller]
    for item in overrides:
        args += ["--set", item]
    args += ["--out", str(directory / f"worst-{controller}")]
    return " ".join(shlex.quote(a) for a in args)


def _stats(rows: dict[str, np.ndarray], name: str) -> dict[str, Any]:
    """The summary numbers of one controller from its columns."""
    n = int(rows["draw"].size)
    status = rows["status"]
    ok = (status != "diverged") & (status != "error")  # (the run finished: its metrics exist)
    conv = int(np.count_nonzero(rows["converged"]))
    conv_rms = int(np.count_nonzero(rows["converged_rms"])) if "converged_rms" in rows else 0
    rms = np.where(ok, rows["rms_worst"], np.inf)
    rms = np.where(np.isnan(rms), np.inf, rms)
    lo, hi = wilson(conv, n)
    tv = rows["control_tv"][ok]
    # worst draw: largest worst-joint rms; among failed runs the earliest divergence
    key = np.where(np.isfinite(rms), rms, np.inf)
    tie = np.where(np.isnan(rows["diverged_at"]), np.inf, rows["diverged_at"])
    worst = int(np.lexsort((tie, -key))[0]) if n else -1
    return {
        "controller": name,
        "draws": n,
        "ok": int(np.count_nonzero(status == "ok")),
        "not_converged": int(np.count_nonzero(status == "not-converged")),
        "saturated": int(np.count_nonzero(status == "saturated")),
        "fault": int(np.count_nonzero(status == "fault")),
        "diverged": int(np.count_nonzero(status == "diverged")),
        "error": int(np.count_nonzero(status == "error")),
        "converged": conv,
        "convergence_rate": conv / n if n else float("nan"),
        "convergence_rate_ci95": [lo, hi],
        "converged_rms": conv_rms,
        "convergence_rate_rms": conv_rms / n if n else float("nan"),
        "convergence_rate_rms_ci95": list(wilson(conv_rms, n)),
        "rms_worst_p50": _q(rms, 0.5),
        "rms_worst_p95": _q(rms, 0.95),
        "rms_worst_max": float(rms.max()) if n else float("nan"),
        "control_tv_p50": _q(tv, 0.5),
        "peak_torque_ratio_max": float(np.nanmax(rows["peak_torque_ratio"][ok]))
        if np.any(ok)
        else float("nan"),
        "worst_draw": int(rows["draw"][worst]) if n else None,
        "worst_draw_seed": int(rows["seed"][worst]) if n else None,
        "worst_draw_rms": float(rms[worst]) if n else float("nan"),
        "worst_draw_status": str(rows["status"][worst]) if n else None,
    }


def rank(per_controller: Sequence[dict[str, Any]]) -> list[str]:
    """Controller names, best first: convergence rate down, then p95 worst-joint rms up."""
    return [
        s["controller"]
        for s in sorted(per_controller, key=lambda s: (-s["convergence_rate"], s["rms_worst_p95"]))
    ]


def summarize(
    table: Any,
    controllers: Sequence[str],
    manifest: dict[str, Any],
    specs: Sequence[VarySpec],
    directory: Path,
    base: dict[str, Any],
) -> dict[str, Any]:
    """``summary.json``: per controller the rate, its interval, quantiles, worst draw, command.

    Args:
        table: ``draws.parquet`` (a ``pyarrow.Table``).
        controllers: the names, in the sweep's order.
        manifest: ``sweep.json``.
        specs: the ``--vary`` specifications.
        directory: the sweep's directory (for the reproduction commands).
        base: the resolved base configuration.
    """
    n_joints = len(base.get("initial", {}).get("v0", []))  # (q0 may be symbolic)
    cols = {c: np.asarray(table.column(c).to_pylist()) for c in _SUMMARY_COLUMNS}
    if "converged_rms" in table.column_names:  # (absent from the parts of earlier releases)
        cols["converged_rms"] = np.asarray(table.column("converged_rms").to_pylist())
    for c in ("rms_worst", "control_tv", "peak_torque_ratio", "diverged_at"):
        cols[c] = np.asarray(table.column(c).to_numpy(zero_copy_only=False), dtype=float)
    per = []
    for name in controllers:
        mask = cols["controller"] == name
        s = _stats({k: v[mask] for k, v in cols.items()}, name)
        if s["worst_draw"] is not None:
            dr = make_draw(base, specs, manifest["seed"], s["worst_draw"], n_joints)
            s["worst_draw_overrides"] = dr.overrides
            s["reproduce"] = reproduce_command(directory, name, dr.overrides)
        per.append(s)
    return {
        "scenario": manifest["scenario"],
        "draws": manifest["draws"],
        "seed": manifest["seed"],
        "vary": manifest["vary"],
        "overrides": manifest["overrides"],
        "gains": manifest.get("gains", {"derive": False}),
        "ranking": rank(per),
        "controllers": per,
    }


_SUMMARY_COLUMNS = ("draw", "seed", "controller", "status", "converged")


def _fmt(x: float) -> str:
    return "inf" if math.isinf(x) else ("-" if math.isnan(x) else f"{x:.3g}")


def _gains_line(gains: dict[str, Any]) -> str:
    """How the draws' gains were chosen (``sweep.json``'s ``gains``)."""
    if not gains.get("derive"):
        return "Gains: the scenario's own design (fixed for every draw)."
    box = ", ".join(f"{k} = {v}" for k, v in gains.get("uncertainty", {}).items())
    line = f"Gains: derived for the drawn box ([uncertainty] {box}), fixed for every draw."
    if gains.get("uncovered"):
        line += " Not in the box: " + ", ".join(f"`{k}`" for k in gains["uncovered"]) + "."
    return line


def to_markdown(summ: dict[str, Any]) -> str:
    """``summary.md``: the table, the ranking and the worst draws' commands."""
    lines = [
        f"# Sweep of `{summ['scenario']}`: {summ['draws']} draws, seed {summ['seed']}",
        "",
        "Varied: " + (", ".join(f"`{v}`" for v in summ["vary"]) or "nothing") + ".",
        "",
        _gains_line(summ.get("gains") or {}),
        "",
        "Converged: every joint within 5e-3 rad of its reference over the second half of the "
        "run (max criterion); rms: the worst joint's rms within 1e-3 rad. Statuses: ok (tracked), "
        "saturated, not-converged, fault (in fault at the end), diverged.",
        "",
        "| controller | converged | rate [95 % CI] | rms <= 1e-3 [95 % CI] | ok / saturated / "
        "not-converged / fault / diverged | rms worst joint p50 / p95 / max [rad] | TV p50 "
        "[N m] | peak torque / limit |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for s in summ["controllers"]:
        lo, hi = s["convergence_rate_ci95"]
        rlo, rhi = s.get("convergence_rate_rms_ci95", [float("nan")] * 2)
        lines.append(
            f"| {s['controller']} | {s['converged']}/{s['draws']} | "
            f"{s['convergence_rate']:.3f} [{lo:.3f}, {hi:.3f}] | "
            f"{s.get('convergence_rate_rms', float('nan')):.3f} [{rlo:.3f}, {rhi:.3f}] | "
            f"{s['ok']} / {s.get('saturated', 0)} / {s.get('not_converged', 0)} / "
            f"{s.get('fault', 0)} / {s['diverged']} | "
            f"{_fmt(s['rms_worst_p50'])} / {_fmt(s['rms_worst_p95'])} / "
            f"{_fmt(s['rms_worst_max'])} | {_fmt(s['control_tv_p50'])} | "
            f"{_fmt(s['peak_torque_ratio_max'])} |"
        )
    lines += ["", "Ranking (convergence rate, then p95 worst-joint rms): "
              + " > ".join(f"`{x}`" for x in summ["ranking"]) + ".", ""]  # fmt: skip
    lines += ["## Worst draw of each controller", ""]
    for s in summ["controllers"]:
        if s.get("reproduce"):
            lines += [
                f"- `{s['controller']}`: draw {s['worst_draw']} (seed {s['worst_draw_seed']}, "
                f"{s['worst_draw_status']}, worst-joint rms {_fmt(s['worst_draw_rms'])} rad):",
                "",
                "  ```sh",
                f"  {s['reproduce']}",
                "  ```",
                "",
            ]
    return "\n".join(lines)


def _strict(x: Any) -> Any:
    """JSON without NaN / Infinity: NaN -> null, +-inf -> "inf" / "-inf"."""
    if isinstance(x, dict):
        return {k: _strict(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_strict(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None if math.isnan(x) else ("inf" if x > 0 else "-inf")
    return x


def write_summary(directory: Path, summ: dict[str, Any]) -> list[Path]:
    """Write ``summary.json`` and ``summary.md`` (each whole); their paths."""
    out = []
    for name, text in (
        ("summary.json", json.dumps(_strict(summ), indent=2) + "\n"),
        ("summary.md", to_markdown(summ)),
    ):
        p = directory / name
        tmp = p.with_name(f".{name}.tmp")
        tmp.write_text(text)
        tmp.replace(p)
        out.append(p)
    return out
