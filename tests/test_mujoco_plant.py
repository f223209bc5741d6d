"""The MuJoCo plant engine: built from the URDF or an MJCF, cross-checked against Pinocchio's."""

from __future__ import annotations

import csv
import io
import json
import sys
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import supertwist as st
from supertwist.cli import main
from supertwist.sim.plants import make_plant

from .test_joint_model import INTO_STOP, check_stop_run

if sys.version_info < (3, 11):  # pragma: no cover
    pytest.skip("the mujoco extra needs Python >= 3.11", allow_module_level=True)

import mujoco  # noqa: E402  (after the Python-version check; CI runs 3.11 and installs it)

ASSET = Path(__file__).parent / "data" / "panda_mjcf_perturbed.xml"
MJ = ["plant.engine=mujoco"]


def _mass_matrix(plant, q, v=None):
    """MuJoCo's M(q) and bias C v + G in the robot's joint order."""
    m, d, b = plant.model, plant.data, plant.built
    d.qpos[b.qpos] = q
    d.qvel[b.dof] = 0.0 if v is None else v
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    return full[np.ix_(b.dof, b.dof)], d.qfrc_bias[b.dof].copy()


def test_a_missing_mujoco_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(st.ConfigError, match=r"pip install 'supertwist\[mujoco\]'"):
        st.load_scenario("paper", MJ)


@pytest.mark.parametrize("name", ["paper", "ur5", "panda", "kinova", "z1"])
def test_the_urdf_model_is_the_pinocchio_plant_with_every_plant_key(name):
    """Mass matrix and bias forces agree: locked links placed, perturbation and payload applied."""
    over = ["plant.relative=0.1", "plant.seed=3", "plant.armature=0.05",
            "plant.payload=[0.3, [0.01, 0.02, 0.05]]"]  # fmt: skip
    sc = st.load_scenario(name, [*MJ, *over])
    plant = make_plant(sc)
    assert plant.engine == "mujoco" and plant.model.nv == sc.plant.dof  # (fingers removed)
    rng = np.random.default_rng(1)
    for _ in range(3):
        q, v = rng.uniform(-1, 1, sc.plant.dof), rng.normal(size=sc.plant.dof)
        M, bias = _mass_matrix(plant, q, v)
        assert np.abs(M - sc.plant.mass_matrix(q)).max() < 1e-12
        assert np.abs(bias - sc.plant.bias_forces(q, v)).max() < 1e-12
    assert np.array_equal(plant.model.dof_damping, np.zeros(sc.plant.dof))  # (URDF's dropped)
    assert plant.model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4


def _replay(name, extra, engine, tau):
    over = ["duration=1", "control_period=1e-4", "plant_substeps=1", "disturbances=[]"]
    sc = st.load_scenario(name, [*over, *extra, f"plant.engine={engine}"])
    plant, Q = make_plant(sc), np.zeros_like(tau)
    step, no_dist = plant.stepper(), np.zeros((3, tau.shape[1]))
    for k in range(tau.shape[0]):
        Q[k] = plant.q
        plant.hold(tau[k], no_dist)  # (a time-only disturbance: its samples, here none)
        assert step(k * 1e-4, 1e-4)
    return Q, plant.meta()["limit"]


@pytest.mark.parametrize("name", ["paper", "ur5", "panda"])
def test_cross_check_open_loop_torque_replay_agrees_to_1e_6_rad(name):
    """One recorded torque sequence, 1 s at 1e-4 s, replayed through both engines built from
    the same URDF: without and with rotor inertia 0.1 and damping 1, no stop touched."""
    over = ["duration=1", "control_period=1e-4", "plant_substeps=1", "disturbances=[]"]
    with warnings.catch_warnings():  # (only a torque source: ur5's loop, with the gains derived
        warnings.simplefilter("ignore", st.RunawayWarning)  # without a disturbance, drifts off)
        tau = st.simulate(st.load_scenario(name, over)).tau
    for extra in ([], ["plant.armature=0.1", "plant.damping=1.0"]):
        q_pin, lim_pin = _replay(name, extra, "pinocchio", tau)
        q_mj, lim_mj = _replay(name, extra, "mujoco", tau)
        assert lim_pin == [] and lim_mj == []
        assert np.ptp(q_pin, axis=0).max() > 0.1  # (the arm moves)
        assert np.abs(q_pin - q_mj).max() <= 1e-6, extra


def test_mujoco_stops_hold_the_joint_and_the_run_reports_it():
    sc = st.load_scenario("paper", [*INTO_STOP, *MJ])
    r = check_stop_run(sc)
    assert r.meta["plant_engine"] == "mujoco"
    off = st.simulate(st.load_scenario("paper", [*INTO_STOP, *MJ, "plant.stops=false"]))
    assert off.q[:, 1].max() > 3.5 and off.meta["limit"] == []


def test_the_perturbed_mjcf_asset_is_what_it_says_and_the_urdf_controller_drives_it():
    sc = st.load_scenario("panda", [*MJ, f"plant.mjcf={ASSET}"])
    assert sc.config["plant"]["mjcf"] == str(ASSET.resolve())
    plant = make_plant(sc)
    assert np.array_equal(plant.model.dof_armature, np.full(7, 0.1))
    nominal = st.load_scenario("panda", [*MJ, "plant.mass_scale=1.0", "plant.payload=0"])
    ref = make_plant(nominal)
    asset = make_plant(
        st.load_scenario(
            "panda", [*MJ, f"plant.mjcf={ASSET}", "plant.mass_scale=1.0", "plant.payload=0"]
        )
    )
    ratio = asset.model.body_mass[1:] / ref.model.body_mass[1:]
    assert np.all(np.abs(ratio - 1) <= 0.2 + 1e-6) and np.ptp(ratio) > 0.1
    # the scenario's controller (its nominal rotor inertia centres 0-0.1 kg m^2) on the asset,
    # whose rotor inertia is 0.1 and masses and inertias +-20 %: it tracks (docs/sim2sim.md)
    r = st.simulate(sc)
    m = st.compute_metrics(r)
    assert max(m.rms_error) < 1e-4 and m.limit == []
    assert r.meta["plant_model"] == str(ASSET.resolve()) and np.isfinite(r.q).all()
    # the asset without its rotor inertia, and a controller told so, tracks too
    no_arm = st.load_scenario(
        "panda", [*MJ, f"plant.mjcf={ASSET}", "plant.armature=0", "robot.armature=0"]
    )
    assert max(st.compute_metrics(st.simulate(no_arm)).rms_error) < 1e-3
    lo, hi = sc.plant.position_limits.T
    assert (r.q >= lo - 0.05).all() and (r.q <= hi + 0.05).all()  # (within the stops)


def _renamed_asset(tmp_path, rename):
    root = ET.fromstring(ASSET.read_text())
    for el in root.iter():
        for attr in ("name", "joint1", "joint2"):
            if el.get(attr) in rename:
                el.set(attr, rename[el.get(attr)])
    path = tmp_path / "vendor.xml"
    path.write_text(ET.tostring(root, encoding="unicode"))
    return path


def test_mjcf_joints_are_matched_by_name_with_a_clear_error(tmp_path):
    rename = {f"panda_joint{i}": f"joint{i}" for i in range(1, 8)}
    rename |= {"panda_finger_joint1": "finger_joint1", "panda_finger_joint2": "finger_joint2"}
    path = _renamed_asset(tmp_path, rename)
    with pytest.raises(st.ConfigError) as ei:
        st.load_scenario("panda", [*MJ, f"plant.mjcf={path}"])
    msg = str(ei.value)
    assert "missing joints ['panda_joint1'" in msg and "extra joints ['joint1'" in msg
    assert "plant.mjcf_joints" in msg and "plant.mjcf_lock" in msg
    names = "[" + ", ".join(f'"joint{i}"' for i in range(1, 8)) + "]"
    with pytest.raises(st.ConfigError, match=r"extra joints \['finger_joint1', 'finger_joint2'\]"):
        st.load_scenario("panda", [*MJ, f"plant.mjcf={path}", f"plant.mjcf_joints={names}"])
    with pytest.raises(st.ConfigError, match="names 2 joints, the robot has 7"):
        st.load_scenario("panda", [*MJ, f"plant.mjcf={path}", 'plant.mjcf_joints=["a", "b"]'])
    lock = 'plant.mjcf_lock=["finger_joint1", "finger_joint2"]'
    ok = st.load_scenario("panda", [*MJ, f"plant.mjcf={path}", f"plant.mjcf_joints={names}", lock])
    same = st.load_scenario("panda", [*MJ, f"plant.mjcf={ASSET}"])
    q = np.linspace(-0.5, 0.5, 7)
    assert np.allclose(_mass_matrix(make_plant(ok), q)[0], _mass_matrix(make_plant(same), q)[0])
    with pytest.raises(st.ConfigError, match="not a file"):
        st.load_scenario("panda", [*MJ, f"plant.mjcf={tmp_path / 'none.xml'}"])
    (tmp_path / "bad.xml").write_text("<mujoco><worldbody><body></mujoco>")
    with pytest.raises(st.ConfigError, match="MuJoCo cannot read"):
        st.load_scenario("panda", [*MJ, f"plant.mjcf={tmp_path / 'bad.xml'}"])


def test_mjcf_values_are_kept_unless_the_keys_replace_them():
    base = make_plant(st.load_scenario("panda", [*MJ, f"plant.mjcf={ASSET}"]))
    assert np.allclose(base.model.dof_damping, 0.003)  # the asset's own (from the URDF)
    keys = ["plant.armature=0.2", "plant.damping=1.0", "plant.friction=0.5"]
    p = make_plant(st.load_scenario("panda", [*MJ, f"plant.mjcf={ASSET}", *keys]))
    m = p.model
    assert np.array_equal(m.dof_armature, np.full(7, 0.2))
    assert np.array_equal(m.dof_damping, np.ones(7))
    assert np.array_equal(m.dof_frictionloss, np.full(7, 0.5))


def test_timestep_and_integrator_keys():
    sc = st.load_scenario("paper", [*MJ, "duration=0.05", "plant.timestep=2e-5",
                                    'plant.integrator="implicitfast"'])  # fmt: skip
    r = st.simulate(sc)
    assert r.meta["plant_timestep"] == 2e-5
    assert r.meta["plant_integrator"] == "mjINT_IMPLICITFAST"
    with pytest.raises(st.ConfigError, match="does not divide the plant step"):
        st.simulate(st.load_scenario("paper", [*MJ, "duration=0.01", "plant.timestep=3e-5"]))
    with pytest.raises(st.ConfigError, match="plant.integrator"):
        st.load_scenario("paper", [*MJ, 'plant.integrator="RK45"'])


def test_collisions_keep_the_urdf_collision_geometry():
    sc = st.load_scenario("panda", [*MJ, "plant.collisions=true"])
    p = make_plant(sc)
    assert p.model.ngeom > 0 and not p.model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert make_plant(st.load_scenario("panda", MJ)).model.ngeom == 0


def test_run_writes_a_normal_result_that_records_the_engine_and_reruns(tmp_path):
    out = tmp_path / "run"
    sets = ["--set", "duration=1", "--set", "blend_time=0.25"]  # (the second half: blended)
    args = ["run", "panda", "--out", str(out), "--quiet", "--no-figures", *sets]
    assert main([*args, "--set", "plant.engine=mujoco"]) == 0
    meta = json.loads((out / "meta.json").read_text())
    assert meta["plant_engine"] == "mujoco" and meta["plant_model"] == "urdf" and meta["complete"]
    assert 'engine = "mujoco"' in (out / "scenario.toml").read_text()
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["plant_engine"] == "mujoco" and metrics["limit"] == []
    assert max(metrics["rms_error"]) < 1e-3
    again = tmp_path / "again"
    assert main(["run", str(out / "scenario.toml"), "--out", str(again), "--quiet",
                 "--no-figures"]) == 0  # fmt: skip
    a, b = st.SimResult.load(out), st.SimResult.load(again)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.tau, b.tau)
    html = tmp_path / "play.html"
    assert main(["view", str(out), "--html", str(html)]) == 0 and html.stat().st_size > 1000


def test_compare_runs_on_the_mujoco_plant(tmp_path):
    from supertwist.compare import compare

    sc = st.load_scenario("paper", [*MJ, "duration=0.5"])  # (built: runs in this process)
    comp = compare(sc, ["ntstc", "stc-linear", "ctc-pd-hosm"], out=tmp_path, figures=False,
                   stream=io.StringIO())  # fmt: skip
    assert all(r.completed for r in comp.rows)  # (0.5 s from 0.3 rad: not all converge yet)
    with (tmp_path / "comparison.csv").open() as fh:
        assert len(list(csv.DictReader(fh))) == 3


def test_sweep_runs_on_the_mujoco_plant(tmp_path):
    pytest.importorskip("pyarrow")
    res = st.sweep("paper", 2, ["plant.mass_scale.*=0.8:1.2"], seed=1, out=tmp_path,
                   overrides=[*MJ, "duration=0.3"], workers=0, figures=False,
                   progress=False)  # fmt: skip
    assert set(res.table.column("status").to_pylist()) <= {"ok", "not-converged"}
    assert 'engine = "mujoco"' in (tmp_path / "scenario.toml").read_text()


def test_an_mjcf_path_in_a_scenario_file_is_taken_from_the_files_folder(tmp_path, monkeypatch):
    folder = tmp_path / "cell"
    folder.mkdir()
    (folder / "vendor.xml").write_text(ASSET.read_text())
    toml = folder / "s.toml"
    toml.write_text(
        '[robot]\nsource = "panda"\n[plant]\nengine = "mujoco"\nmjcf = "vendor.xml"\n'
        '[trajectory]\ntype = "sinusoid"\namplitude = 0.1\nfrequency = 1.0\n'
    )
    monkeypatch.chdir(tmp_path)
    sc = st.load_scenario(str(toml), ["duration=0.01"])
    assert sc.config["plant"]["mjcf"] == str((folder / "vendor.xml").resolve())
