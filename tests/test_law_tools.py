"""The law-analysis tools (supertwist phase, supertwist pareto) and the paper's eq. (35)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import supertwist as st
from supertwist.analysis.pareto import pareto_points, write_pareto
from supertwist.cli import main


def test_phase_flags_the_earlier_laws_limit_cycle_and_not_the_new_one(tmp_path, capsys):
    out = tmp_path / "accel.png"
    assert (
        main(["phase", "ntstc-accel", "--grid", "3x3", "--duration", "10", "--out", str(out)]) == 0
    )
    text = capsys.readouterr().out
    assert out.is_file() and out.stat().st_size > 10_000
    n = int(text.split("limit cycles: ")[1].split(" of ")[0])
    assert n >= 5  # 8 of 9 measured, at about 1.3e-3 rad
    assert main(["phase", "ntstc", "--grid", "3x3", "--duration", "10", "--out", str(out)]) == 0
    assert "limit cycles: 0 of 9" in capsys.readouterr().out


def test_phase_rejects_a_bad_grid_and_an_unknown_law(tmp_path, capsys):
    assert main(["phase", "ntstc", "--grid", "3by3", "--out", str(tmp_path / "x.png")]) == 2
    assert "--grid must look like 11x11" in capsys.readouterr().err
    assert main(["phase", "kalman", "--out", str(tmp_path / "x.png")]) == 2
    assert "unknown controller 'kalman'" in capsys.readouterr().err


def test_pareto_points_mark_the_default_and_write_their_files(tmp_path):
    knobs = {"ntstc": ("controller.C", (0.5, 5.0), 5.0)}
    pts = pareto_points("paper", knobs, ["duration=2.0"])
    assert [p.value for p in pts] == [0.5, 5.0]
    assert [p.default for p in pts] == [False, True]
    # below the disturbance's bound (k2 = 0.55 < |delta'|) the law does not converge
    assert pts[0].rms_error > 100 * pts[1].rms_error
    files = write_pareto(pts, tmp_path, "paper")
    assert all(f.is_file() for f in files)
    rows = json.loads((tmp_path / "pareto.json").read_text())
    assert rows[1]["default"] and rows[1]["law"] == "ntstc"
    assert "5 (default)" in (tmp_path / "pareto.md").read_text()


def test_paper_law_is_eq_35_with_the_regularised_factor():
    """u = qd'' - drift + (beta q/p) max(|ev|, eps)^(1 - p/q) v - alpha2 sig(e)^(1/3)."""
    sc = st.load_scenario("paper", ["duration=0.01"])
    obs = st.HOSMObserver(sc.robot, sc.control_period, L=10.0)
    surf = st.NonsingularTerminalSurface(2.5, 5, 3)
    ctrl = st.control.PaperNTSTController(
        sc.robot, sc.control_period, obs, surf, C=5.0, eps=1e-3, alpha2=0.7
    )
    law, PL = type(ctrl).law, ctrl.PL
    k1, k2 = ctrl.stc.k1[0], ctrl.stc.k2[0]
    rng = np.random.default_rng(2)
    for _ in range(200):
        e, ev, ad = rng.normal(0, 0.3), rng.normal(0, 0.01) * rng.choice([1e-3, 1.0]), rng.normal()
        (s, ds, drift) = surf.evaluate([e], [ev])[:, 0]
        X = np.array([[rng.normal()]])
        w0 = X[0, 0]
        u, s_law = law(X, 0, e, ev, s, ds, drift, ad, 0.0, False, PL)
        assert s_law == s  # (the law reports the surface's s)
        v = -k1 * np.sqrt(abs(s)) * np.sign(s) + w0
        factor = (2.5 * 3 / 5) * max(abs(ev), 1e-3) ** (1 - 5 / 3)
        ref = ad - (2.5 * 3 / 5) * np.sign(ev) * abs(ev) ** (2 - 5 / 3) + factor * v
        ref -= 0.7 * np.sign(e) * abs(e) ** (1 / 3)
        assert u == pytest.approx(ref, rel=1e-10, abs=1e-12)
    assert k2 == pytest.approx(5.5)


def test_the_band_applies_only_where_the_drift_is_steeper_than_a_square_root():
    sc = st.load_scenario("paper", ["duration=0.01"])
    obs = st.HOSMObserver(sc.robot, sc.control_period, L=10.0)
    for (p, q), on in (((5, 3), True), ((7, 5), False)):
        c = st.NTSTController(sc.robot, 1e-4, obs, st.NonsingularTerminalSurface(2.5, p, q))
        assert bool(c.band_drift().any()) is on
    lin = st.NTSTController(sc.robot, 1e-4, obs, st.LinearSurface(5.0))
    assert not lin.band_drift().any()
