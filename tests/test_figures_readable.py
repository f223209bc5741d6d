"""Figures a reader can use: the ranked comparison, the phase portrait's ticks, sweep intervals."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from supertwist.analysis.phase import phase_figure
from supertwist.analysis.reduced_loop import ReducedLoopResult
from supertwist.compare.plot import plot_comparison, ranked_figure
from supertwist.compare.rows import DEFAULT_CONTROLLERS, Comparison, ComparisonRow
from supertwist.sweeps.figures import rate_bins
from supertwist.sweeps.summary import wilson

from .test_viz_browser import _rgb, chromium, screenshot_static  # noqa: F401


def eleven_laws() -> Comparison:
    """The default comparison's eleven controllers, errors spread over seven decades."""
    rng = np.random.default_rng(3)
    rows = []
    t = np.linspace(0, 2, 200)
    for name in DEFAULT_CONTROLLERS:
        rms = 10.0 ** rng.uniform(-9, -2)
        err = rms * (1 + 100 * np.exp(-5 * t))[:, None] * np.ones((1, 2))
        status = "diverged" if name == "smc-sign" else "ok"
        metrics = {"rms_error": [rms, rms / 2], "control_tv": [10.0 ** rng.uniform(1, 5), 1.0]}
        rows.append(ComparisonRow(name, name.endswith("oracle"), status,
                                  diverged_at=1.25 if status != "ok" else None,
                                  metrics=metrics if status == "ok" else {},
                                  t=t, error=err, tau=err))  # fmt: skip
    return Comparison("paper", ["joint1", "joint2"], rows, None, [])


def _boxes(fig, texts):
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    return [t.get_window_extent(r) for t in texts if t.get_text()]


def _overlap(boxes) -> bool:
    return any(a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1 :])


def test_the_ranked_chart_is_readable_with_eleven_laws():
    comp = eleven_laws()
    fig = ranked_figure(comp)
    ax_e, ax_tv = fig.axes[:2]
    labels = [t.get_text() for t in ax_e.get_yticklabels()]
    ok = sorted((r for r in comp.rows if r.status == "ok"), key=lambda r: r.metrics["rms_error"][0])
    assert labels == [r.label for r in ok] + ["smc-sign"]  # best first, the diverged one last
    ticks = _boxes(fig, ax_e.get_yticklabels())
    assert len(ticks) == 11 and not _overlap(ticks)
    notes = [t.get_text() for t in ax_e.texts]
    assert "diverged at t = 1.25 s" in notes
    values = _boxes(fig, ax_e.texts)
    assert not _overlap(values)
    inside = fig.bbox
    assert all(inside.x0 <= b.x0 and b.x1 <= inside.x1 for b in values + ticks)


def test_the_comparison_writes_its_three_figures(tmp_path):
    paths = plot_comparison(eleven_laws(), tmp_path)
    assert [p.name for p in paths] == [
        "comparison_ranked.png",
        "comparison_error.png",
        "comparison_torque.png",
    ]
    assert all(p.stat().st_size > 10_000 for p in paths)


def _loop(amp_e: float, amp_ev: float, cycle: bool) -> ReducedLoopResult:
    t = np.linspace(0, 10, 5001)
    starts = np.array([[a, b] for a in (-0.5, 0.5) for b in (-1.0, 1.0)])
    decay = np.exp(-3 * t)[:, None]
    e = starts[:, 0] * decay + amp_e * np.sin(40 * t)[:, None]
    ev = starts[:, 1] * decay + amp_ev * np.cos(40 * t)[:, None]
    m = len(starts)
    return ReducedLoopResult(starts, t, e, ev, np.full(m, amp_e), np.ones(m), np.full(m, amp_e),
                             np.full(m, amp_e), np.full(m, cycle), "test")  # fmt: skip


@pytest.mark.parametrize(("amp_e", "amp_ev"), [(2.4e-11, 1.3e-7), (1e-3, 4e-2), (0.3, 2.0)])
def test_the_phase_portrait_zoom_has_readable_ticks(amp_e, amp_ev):
    fig = phase_figure(_loop(amp_e, amp_ev, cycle=amp_e > 1e-4))
    ax1 = fig.axes[1]
    for axis, amp in ((ax1.xaxis, amp_e), (ax1.yaxis, amp_ev)):
        fig.canvas.draw()
        labels = [t for t in axis.get_ticklabels() if t.get_text()]
        assert 3 <= len(labels) <= 7
        shown = [re.sub(r"[$]|\\mathdefault|[{}]", "", t.get_text()) for t in labels]
        assert all(len(x) <= 5 for x in shown), shown  # no 2.59548e-11 at each tick
        assert not _overlap(_boxes(fig, labels))
        lo, hi = ax1.get_xlim() if axis is ax1.xaxis else ax1.get_ylim()
        assert -hi == pytest.approx(lo) and hi >= amp  # symmetric, the whole orbit in view


def test_rate_bins_carry_wilson_intervals():
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 2, 300)
    conv = rng.uniform(size=300) > x / 2.5  # fewer converge as x grows
    mid, rate, lo, hi, n = rate_bins(x, conv)
    assert n.sum() == 300 and np.all(np.diff(mid) > 0)
    assert np.all((lo <= rate) & (rate <= hi))
    for b in range(mid.size):
        k = round(rate[b] * n[b])
        assert (lo[b], hi[b]) == pytest.approx(wilson(k, int(n[b])))
    assert rate[0] > rate[-1]
    # a bin of 3 draws has a wide interval, one of 300 a narrow one
    _, _, lo3, hi3, _ = rate_bins(np.arange(3.0), np.ones(3, bool), bins=1)
    assert hi3[0] - lo3[0] > 0.4 and math.isclose(hi3[0], 1.0)


@pytest.mark.browser
def test_the_ranked_chart_in_chromium(chromium, tmp_path):  # noqa: F811
    """The chart renders in a browser page at its size, with ink in both panels."""
    (png,) = [p for p in plot_comparison(eleven_laws(), tmp_path) if "ranked" in p.name]
    page = tmp_path / "chart.html"
    page.write_text(f'<html><body style="margin:0;background:#fff"><img src="{png.name}">')
    img = _rgb(screenshot_static(chromium, page, tmp_path / "shot.png"))
    ink = img.max(axis=2) - img.min(axis=2) > 0.3  # the coloured bars
    h, w = ink.shape
    assert ink[:, : w // 2].sum() > 5000 and ink[:, w // 2 :].sum() > 5000
    assert Path(png).stat().st_size > 10_000
