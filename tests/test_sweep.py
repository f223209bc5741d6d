"""Monte Carlo sweeps without Dask: draws, overrides, URDF friction, summary, resume, repro."""

from __future__ import annotations

import json
import math
import shlex

import numpy as np
import pytest

import supertwist as st
from supertwist.scenarios.config import load_config
from supertwist.sweeps import draw_seed, make_draw, parse_vary, wilson
from supertwist.sweeps.draws import draw_config, toml_value

pytest.importorskip("pyarrow")

SHORT = ["duration=0.3"]
VARY = ["plant.mass_scale.*=0.8:1.2", "initial.q0_offset=-0.02:0.02", "sensor.noise_std=0:1e-5"]


def test_vary_grammar():
    a, b, c = parse_vary(["plant.payload=0:2", "plant.mass_scale.*=0.7:1.3", "sensor.seed=x1:2"])
    assert (a.key, a.low, a.high, a.per_joint, a.factor) == ("plant.payload", 0, 2, False, False)
    assert (
        b.per_joint
        and b.key == "plant.mass_scale"
        and b.columns(2)
        == [
            "plant.mass_scale[1]",
            "plant.mass_scale[2]",
        ]
    )
    assert c.factor and c.text() == "sensor.seed=x1.0:2.0"
    for bad in ("plant.payload", "plant.payload=2:1", "plant.payload=a:b", "x=nan:1", ".a=0:1"):
        with pytest.raises(st.ConfigError):
            parse_vary([bad])
    with pytest.raises(st.ConfigError, match="twice"):
        parse_vary(["plant.payload=0:1", "plant.payload=0:2"])


def test_draws_are_reproducible_from_their_seed_and_in_range():
    base = st.load_scenario("panda").config
    specs = parse_vary(
        [*VARY, "disturbances.0.amplitude=x0.5:1.5", "disturbances.0.frequency.*=1:2"]
    )
    d = make_draw(base, specs, 7, 3, 7)
    assert d.seed == draw_seed(7, 3) and d.seed != draw_seed(7, 4) != draw_seed(8, 3)
    again = make_draw(base, specs, 7, 3, 7)
    assert again.values == d.values and again.overrides == d.overrides
    ms = [d.values[f"plant.mass_scale[{j}]"] for j in range(1, 8)]
    assert all(0.8 <= x <= 1.2 for x in ms) and len(set(ms)) == 7
    cfg = draw_config(base, d.overrides)
    assert cfg["plant"]["mass_scale"] == ms and cfg["plant"]["payload"] == 0.5
    amp = np.asarray(cfg["disturbances"][0]["amplitude"]) / np.asarray(
        base["disturbances"][0]["amplitude"]
    )
    assert np.allclose(amp, amp[0]) and 0.5 <= amp[0] <= 1.5
    assert cfg["disturbances"][0]["phase"] == base["disturbances"][0]["phase"]
    assert cfg["sensor"]["seed"] == d.seed  # a noisy sensor gets the draw's seed
    assert toml_value({"a b": [1, 2.5, True, "x"]}) == '{"a b" = [1, 2.5, true, "x"]}'


def test_draw_config_is_what_run_with_set_builds(tmp_path):
    sc = st.load_scenario("panda")
    (tmp_path / "scenario.toml").write_text(sc.to_toml())
    import tomllib

    base = tomllib.loads(sc.to_toml())
    d = make_draw(base, parse_vary([*VARY, "disturbances.0.phase.*=0:3"]), 1, 0, 7)
    cfg, _ = load_config(tmp_path / "scenario.toml", d.overrides)
    assert cfg == draw_config(base, d.overrides)


def test_wilson_interval():
    lo, hi = wilson(0, 10)
    assert lo == 0 and hi == pytest.approx(0.2775, abs=1e-4)
    lo, hi = wilson(10, 10)
    assert hi == 1 and lo == pytest.approx(0.7225, abs=1e-4)
    lo, hi = wilson(50, 100)
    assert (lo, hi) == pytest.approx((0.4038, 0.5962), abs=1e-4)
    assert wilson(0, 0) == (0.0, 1.0)


def test_urdf_friction_is_the_urdf_dynamics_resolved_to_plain_friction():
    # (v_smooth = 0.05 rad/s: with the default 1e-3 the Coulomb term's slope makes the derived
    # gains too large for 1 kHz, which building the scenario refuses)
    over = ['disturbances=[{type="urdf-friction", source="panda", scale=2.0, coulomb=0.1, '
            "v_smooth=0.05}]"]  # fmt: skip
    sc = st.load_scenario("panda", over)
    (term,) = sc.config["disturbances"]
    assert term["type"] == "friction"
    assert term["viscous"] == pytest.approx([0.006] * 7)  # panda.urdf: damping="0.003"
    assert term["coulomb"] == pytest.approx([0.1] * 7)
    tau = sc.disturbance(0.0, sc.q0, np.ones(7))
    assert tau == pytest.approx(-(0.006 + 0.1 * math.tanh(1.0 / 0.05)) * np.ones(7))
    with pytest.raises(st.ConfigError, match="joints"):
        st.load_scenario("paper", ['disturbances=[{type="urdf-friction", source="panda"}]'])
    with pytest.raises(st.ConfigError, match="scale"):
        st.load_scenario("panda", ['disturbances=[{type="urdf-friction", source="panda", '
                                   "scale=-1.0}]"])  # fmt: skip


@pytest.fixture(scope="module")
def inline_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep")
    res = st.sweep("paper", 4, VARY, ["ntstc", "stc-linear"], seed=3, out=out, overrides=SHORT,
                   workers=0, progress=False)  # fmt: skip
    return res


def test_sweep_writes_table_summary_and_figures(inline_sweep):
    res = inline_sweep
    t = res.table
    assert res.computed == 8 and t.num_rows == 8
    assert t.column("draw").to_pylist() == [0, 0, 1, 1, 2, 2, 3, 3]
    assert t.column("controller").to_pylist() == ["ntstc", "stc-linear"] * 4
    for col in ("seed", "plant.mass_scale[1]", "plant.mass_scale[2]", "initial.q0_offset",
                "sensor.noise_std", "status", "diverged_at", "rms_error_j1", "max_error_j2",
                "rms_worst", "control_tv", "peak_torque_ratio", "convergence_time",
                "wall_time_s"):  # fmt: skip
        assert col in t.column_names, col
    # 0.3 s runs from an offset do not all converge: the status says so, never "ok" for those
    status, conv = t.column("status").to_pylist(), t.column("converged").to_pylist()
    assert set(status) <= {"ok", "not-converged", "saturated"}
    assert all((s == "not-converged") == (not c) for s, c in zip(status, conv, strict=True))
    summ = json.loads((res.directory / "summary.json").read_text())
    assert summ["ranking"] and sorted(summ["ranking"]) == ["ntstc", "stc-linear"]
    s = summ["controllers"][0]
    assert s["draws"] == 4 and len(s["convergence_rate_ci95"]) == 2
    assert s["rms_worst_p50"] <= s["rms_worst_p95"] <= s["rms_worst_max"]
    assert "supertwist run" in (res.directory / "summary.md").read_text()
    for f in ("draws.parquet", "ecdf.png", "rate_vs_keys.png", "worst_draws.png", "scenario.toml"):
        assert (res.directory / f).is_file(), f


def test_rerun_resumes_and_extends(inline_sweep):
    d = inline_sweep.directory
    again = st.sweep("paper", 4, VARY, ["ntstc", "stc-linear"], seed=3, out=d, overrides=SHORT,
                     workers=0, progress=False, figures=False)  # fmt: skip
    assert again.computed == 0
    assert again.table.drop(["wall_time_s"]).equals(inline_sweep.table.drop(["wall_time_s"]))
    more = st.sweep("paper", 5, VARY, ["ntstc", "stc-linear"], seed=3, out=d, overrides=SHORT,
                    workers=0, progress=False, figures=False)  # fmt: skip
    assert more.computed == 2 and more.table.num_rows == 10
    with pytest.raises(st.ConfigError, match="another sweep"):
        st.sweep("paper", 4, VARY, ["ntstc"], seed=4, out=d, overrides=SHORT, workers=0,
                 progress=False)  # fmt: skip


def test_worst_draw_command_reproduces_it_bit_for_bit(inline_sweep, tmp_path):
    from supertwist.cli import main

    summ = inline_sweep.summary
    s = summ["controllers"][1]
    args = shlex.split(s["reproduce"])[1:]
    args[args.index("--out") + 1] = str(tmp_path / "rerun")
    assert main([*args, "--quiet", "--no-figures"]) == 0
    m = json.loads((tmp_path / "rerun" / "metrics.json").read_text())
    t = inline_sweep.table.to_pylist()
    row = next(r for r in t if r["draw"] == s["worst_draw"] and r["controller"] == s["controller"])
    assert m["rms_error"] == [row["rms_error_j1"], row["rms_error_j2"]]
    assert m["max_error"] == [row["max_error_j1"], row["max_error_j2"]]


def test_bad_sweep_arguments_fail_before_any_task(tmp_path):
    with pytest.raises(st.ConfigError, match="unknown"):
        st.sweep("paper", 2, VARY, ["nope"], out=tmp_path, overrides=SHORT, workers=0)
    with pytest.raises(st.ConfigError, match="draws"):
        st.sweep("paper", 0, VARY, out=tmp_path, workers=0)
    with pytest.raises(st.ConfigError):
        st.sweep("paper", 2, ["sensor.noise_std=-2:-1"], out=tmp_path, overrides=SHORT, workers=0)
