"""supertwist compare: same scenario, several controllers, files with the right columns."""

from __future__ import annotations

import csv
import io
import math

import pytest

import supertwist as st
from supertwist.cli import main
from supertwist.compare.run import PER_JOINT, compare


@pytest.fixture(scope="module")
def short_compare(tmp_path_factory):
    out = tmp_path_factory.mktemp("cmp")
    comp = compare(
        "paper",
        ["ntstc", "ctc-pd-oracle", "stc-linear"],
        out,
        jobs=2,
        overrides=["duration=4.0"],  # long enough for every convergence time
        stream=io.StringIO(),
    )
    return comp, out


def test_compare_writes_both_files_with_the_right_columns(short_compare):
    comp, out = short_compare
    rows = list(csv.DictReader(io.StringIO((out / "comparison.csv").read_text())))
    assert [r["controller"] for r in rows] == ["ntstc", "ctc-pd-oracle", "stc-linear"]
    cols = set(rows[0])
    for k in PER_JOINT:
        assert {f"{k}_j1", f"{k}_j2"} <= cols, k
    assert {"status", "oracle", "wall_time_s", "diverged_at_s"} <= cols
    for r in rows:
        worst = max(float(r["max_error_j1"]), float(r["max_error_j2"]))
        assert r["status"] == ("ok" if worst <= 5e-3 else "not-converged"), r
        for k in PER_JOINT:
            for j in (1, 2):
                assert math.isfinite(float(r[f"{k}_j{j}"])), (r["controller"], k)
    md = (out / "comparison.md").read_text()
    assert "| controller |" in md and "rms error [rad]" in md
    assert (out / "comparison_error.png").stat().st_size > 0
    assert (out / "comparison_torque.png").stat().st_size > 0


def test_oracle_is_labelled(short_compare):
    comp, out = short_compare
    rows = {
        r["controller"]: r
        for r in csv.DictReader(io.StringIO((out / "comparison.csv").read_text()))
    }
    assert rows["ctc-pd-oracle"]["oracle"] == "oracle"
    assert rows["ntstc"]["oracle"] == ""
    md = (out / "comparison.md").read_text()
    assert "ctc-pd-oracle (oracle)" in md and "not position-only" in md
    assert float(rows["ctc-pd-oracle"]["rms_velocity_estimation_error_j1"]) == 0.0


def test_same_plant_for_everyone(short_compare):
    """The NTSTC row equals a plain run of the scenario (controller swapped, nothing else)."""
    comp, _ = short_compare
    ref = st.compute_metrics(st.simulate(st.load_scenario("paper", ["duration=4.0"])))
    assert comp.rows[0].metrics["rms_error"] == pytest.approx(ref.rms_error, rel=1e-12)


def test_unknown_controller_lists_the_valid_ones(tmp_path):
    with pytest.raises(st.ConfigError, match=r"unknown controller.*'nope'.*valid: .*ctc-pd-hosm"):
        compare("paper", ["ntstc", "nope"], tmp_path, overrides=["duration=0.1"])
    assert main(["compare", "paper", "--controllers", "nope", "--out", str(tmp_path)]) == 2


def test_divergence_is_a_row_not_a_crash(tmp_path):
    comp = compare(
        "paper",
        ["ntstc", "smc-sign"],
        tmp_path,
        jobs=1,
        overrides=["duration=0.2", "controller.smc-sign.K=1e12", "controller.saturate=false"],
        figures=False,
        stream=io.StringIO(),
    )
    bad = comp.rows[1]
    assert bad.status == "diverged" and bad.diverged_at is not None and bad.diverged_at <= 0.2
    assert comp.rows[0].completed and comp.rows[0].status == "not-converged"  # (0.2 s from 0.3 rad)
    assert "**diverged** at t =" in (tmp_path / "comparison.md").read_text()


def test_compare_paper_default_set_is_all_finite(tmp_path):
    """`supertwist compare paper`: at least 6 controllers, every cell finite."""
    comp = compare("paper", out=tmp_path, figures=False, stream=io.StringIO())
    assert len(comp.rows) >= 6
    for row in comp.rows:
        assert row.completed, (row.controller, row.message)
        tracked = max(row.metrics["max_error"]) <= 5e-3
        assert (row.status in ("ok", "saturated")) == tracked, (row.controller, row.status)
        for key, values in row.metrics.items():
            assert all(v is not None and math.isfinite(v) for v in values), (row.controller, key)
    with (tmp_path / "comparison.csv").open() as fh:
        table = list(csv.DictReader(fh))
    metric_cols = [c for c in table[0] if c.split("_j")[0] in PER_JOINT]
    assert metric_cols
    assert all(math.isfinite(float(r[c])) for r in table for c in metric_cols)
