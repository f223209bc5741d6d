from __future__ import annotations

from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest

import supertwist as st
from supertwist.analysis.figures import FIGURE_NAMES, _envelope, _peak_abs, plot_figures
from supertwist.sim.result import SimResult

EXPECTED = [
    "fig01_link1_position.png",
    "fig02_link2_position.png",
    "fig03_link1_velocity.png",
    "fig04_link2_velocity.png",
    "fig05_sliding_surface.png",
    "fig06_position_tracking_error.png",
    "fig07_velocity_tracking_error.png",
    "fig08_control_input.png",
    "fig09_position_estimation_error.png",
    "fig10_velocity_estimation_error.png",
]


def synthetic_result(n: int, duration: float = 10.0, dt: float = 1e-4, seed: int = 0) -> SimResult:
    """A run-like result: sinusoidal reference, exponentially decaying errors, noisy torque."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration + dt / 2, dt)
    N = t.size
    j = np.arange(1, n + 1)
    phase = np.linspace(0.0, np.pi / 2, n)
    q_des = np.sin(t[:, None] + phase)
    v_des = np.cos(t[:, None] + phase)
    a_des = -q_des
    decay = np.exp(-3.0 * t)[:, None]
    e0 = 0.3 * (-1.0) ** j / j
    e = e0 * decay + 1e-4 * np.sin(40 * t[:, None] + j)  # 1e-4 steady-state error
    q = q_des + e
    v = v_des - 3.0 * e0 * decay + 4e-3 * np.cos(40 * t[:, None] + j)
    chatter = rng.standard_normal((N, n))
    q_hat = q + 1e-7 * chatter * (1 - 0.9 * decay) - 0.05 * t[:, None] * np.exp(-20 * t)[:, None]
    v_hat = v - v * np.exp(-30 * t)[:, None] + 1e-3 * chatter
    d_hat = 0.5 * np.sin(2 * t)[:, None] + 0.1 * chatter
    s = e + 0.4 * np.sign(v - v_des) * np.abs(v - v_des) ** (5 / 3) + 1e-5 * chatter
    tau = 10.0 / j * np.cos(t)[:, None] + 2.0 / j * chatter
    tau_dist = 0.5 * np.column_stack(
        [np.sin(2 * t) if i % 2 == 0 else np.cos(2 * t) for i in range(n)]
    )
    return SimResult(
        t=t,
        q=q,
        v=v,
        q_des=q_des,
        v_des=v_des,
        a_des=a_des,
        q_meas=q,
        q_hat=q_hat,
        v_hat=v_hat,
        d_hat=d_hat,
        s=s,
        tau=tau,
        tau_dist=tau_dist,
        meta={"scenario": "synthetic", "joint_names": [f"panda_joint{i}" for i in j]},
    )


def test_names_are_the_contract() -> None:
    assert list(FIGURE_NAMES) == EXPECTED


@pytest.mark.parametrize("n", [2, 7])
def test_ten_valid_non_blank_pngs(n: int, tmp_path: Path) -> None:
    out = tmp_path / "nested" / "figures"  # created on demand
    paths = plot_figures(synthetic_result(n), out)
    assert [p.name for p in paths] == EXPECTED
    assert sorted(p.name for p in out.iterdir()) == EXPECTED  # nothing else, no temp files
    for p in paths:
        assert p.stat().st_size > 10_000
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        img = mpimg.imread(p)
        assert img.ndim == 3 and img.shape[0] > 300 and img.shape[1] > 600
        gray = img[..., :3].mean(axis=2)
        assert gray.var() > 1e-3, f"{p.name} looks blank"
        # more than the axes frame: a sizeable fraction of non-white pixels
        assert (gray < 0.9).mean() > 0.01, f"{p.name} has almost no ink"


def test_overwrites_existing_figures(tmp_path: Path) -> None:
    res = synthetic_result(2, duration=1.0, dt=1e-3)
    first = plot_figures(res, tmp_path)
    size = first[0].stat().st_size
    again = plot_figures(res, tmp_path)
    assert again == first and again[0].stat().st_size == size


def test_short_and_single_joint_results(tmp_path: Path) -> None:
    paths = plot_figures(synthetic_result(1, duration=0.05, dt=1e-3), tmp_path / "one")
    assert len(paths) == 10 and all(p.exists() for p in paths)


def test_zero_and_nan_signals_do_not_break(tmp_path: Path) -> None:
    res = synthetic_result(2, duration=1.0, dt=1e-3)
    res.q_hat = res.q.copy()  # zero estimation error everywhere
    res.s[-10:] = np.nan  # a run stopped early leaves NaNs at the end
    paths = plot_figures(res, tmp_path)
    assert len(paths) == 10


def test_too_short_result_raises(tmp_path: Path) -> None:
    res = synthetic_result(2, duration=1.0, dt=1e-3)
    short = SimResult(**{k: getattr(res, k)[:1] for k in res.__dataclass_fields__ if k != "meta"})
    with pytest.raises(st.ConfigError, match="at least 2 samples"):
        plot_figures(short, tmp_path / "x")
    assert not (tmp_path / "x" / EXPECTED[0]).exists()


# ------------------------------------------------------------------ reduction keeps peaks
def test_envelope_keeps_every_extreme() -> None:
    rng = np.random.default_rng(1)
    t = np.linspace(0.0, 10.0, 100001)
    y = np.sin(t) + 0.1 * rng.standard_normal(t.size)
    y[54321] = 7.0  # a single-sample spike
    tr, yr = _envelope(t, y, bins=500)
    assert tr.size <= 2 * 500 + 4
    assert np.all(np.diff(tr) > 0)  # still a time series
    assert yr.max() == 7.0 and yr.min() == y.min()
    assert tr[0] == t[0] and tr[-1] == t[-1]
    # every bin's min and max is present
    k = t.size // 500
    for b in range(0, 500, 37):
        seg = y[b * k : (b + 1) * k]
        assert seg.max() in yr and seg.min() in yr


def test_peak_abs_is_an_upper_envelope() -> None:
    t = np.linspace(0.0, 1.0, 20001)
    y = np.exp(-5 * t) * np.sin(300 * t)
    tr, yr = _peak_abs(t, y, bins=200)
    assert tr.size == 201
    assert yr.max() == pytest.approx(np.abs(y).max())
    edges = np.linspace(0, t.size, 201).astype(int)
    for b in range(200):
        assert yr[b + 1] == np.abs(y[edges[b] : edges[b + 1]]).max()
        assert edges[b] <= np.searchsorted(t, tr[b + 1]) < edges[b + 1]


def test_second_half_inset_only_when_it_adds_information() -> None:
    from supertwist.analysis.figures import _Context, _error_figure

    res = synthetic_result(2, duration=2.0, dt=1e-3)
    ctx = _Context(res)
    # tracking error: 0.3 rad transient, 1e-4 rad steady state -> zoomed inset
    fig = _error_figure(ctx, "error", "e", "$e$", "$e$", "[rad]")
    assert len(fig.axes[0].child_axes) == 1
    # tau is stationary: the second half is as large as the run, an inset would hide data
    fig = _error_figure(ctx, "tau", "tau", "$u$", "$u$", "[N m]")
    assert len(fig.axes[0].child_axes) == 0
