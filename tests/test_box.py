"""The declared uncertainty box: armature in the model, the exact corners, the moved keys."""

from __future__ import annotations

import json

import numpy as np
import pytest

import supertwist as st
from supertwist.control.gains.box import geometric_armature
from supertwist.control.gains.check import check_gains
from supertwist.control.gains.derivation import Uncertainty, derive_gains


@pytest.fixture(scope="module")
def panda():
    return st.load_robot("panda")


def test_armature_is_added_to_the_mass_matrix_diagonal(panda):
    a = np.linspace(0.01, 0.07, 7)
    q = panda.reference_posture + 0.1
    for r in (panda.with_armature(a), st.load_robot("panda", armature=a)):
        np.testing.assert_allclose(r.mass_matrix(q), panda.mass_matrix(q) + np.diag(a), atol=1e-12)
        tau = np.arange(7.0)
        v = np.full(7, 0.2)
        acc = r.forward_dynamics(q, v, tau)
        np.testing.assert_allclose(r.inverse_dynamics(q, v, acc), tau, atol=1e-9)
    named = panda.with_armature({"panda_joint7": 0.2})
    assert named.armature.tolist() == [0.0] * 6 + [0.2]
    with pytest.raises(st.ConfigError, match="unknown joint"):
        panda.with_armature({"nope": 0.1})
    with pytest.raises(st.ConfigError, match=">= 0"):
        panda.with_armature(-0.1)


def test_geometric_armature_solves_its_equation(panda):
    lo, hi = np.zeros(7), np.full(7, 0.1)
    a0 = geometric_armature(panda, lo, hi)
    m = np.diag(panda.mass_matrix(panda.reference_posture))
    np.testing.assert_allclose((m + a0) ** 2, (m + lo) * (m + hi), rtol=1e-12)
    assert np.all((a0 > lo) & (a0 < hi))
    sc = st.load_scenario(
        "panda", ['robot.armature="auto"', "uncertainty.armature=[0.0, 0.1]", "duration=0.5"]
    )
    np.testing.assert_allclose(sc.robot.armature, a0, rtol=1e-12)
    assert sc.config["robot"]["armature"] == pytest.approx(list(a0))
    with pytest.raises(st.ConfigError, match=r"\[uncertainty\] armature"):
        st.load_scenario("ur5", ['robot.armature="auto"', "duration=0.5"])


def _box():
    return Uncertainty(
        mass_range=(0.7, 1.2),
        payload_range=(0.0, 2.0),
        armature=np.tile([0.0, 0.1], (7, 1)),
        viscous=np.full(7, 0.3),
        coulomb=np.full(7, 0.5),
        v_smooth=0.05,
    )


def _d_at(nominal, corner_box, traj, t, vs):
    """The lumped disturbance at time t on the plant at a corner of the box, computed directly."""
    plant = nominal.perturbed(mass_scale=corner_box["mass"], payload=corner_box["payload"])
    plant = plant.with_armature(corner_box["armature"])
    q, v, a = traj(t)
    tau_f = -np.asarray(corner_box["viscous"]) * v - np.asarray(corner_box["coulomb"]) * np.tanh(
        v / vs
    )
    tau_plant = plant.inverse_dynamics(q, v, a) - tau_f
    return np.linalg.solve(nominal.mass_matrix(q), nominal.inverse_dynamics(q, v, a) - tau_plant)


def test_the_binding_corner_attains_the_bound_on_a_perturbed_model(panda):
    traj = st.load_scenario("panda", ["duration=2.0"]).trajectory
    nominal = panda.with_armature(0.03)
    box = _box()
    g = derive_gains(nominal, traj, 2.0, box, margin=1.0, samples=200)
    for j in range(7):
        c = g.corners["d"][j]
        d = _d_at(nominal, c["box"], traj, c["t"], box.v_smooth)
        assert abs(d[j]) == pytest.approx(g.d_max[j], rel=1e-9)
    rng = np.random.default_rng(0)
    ts = np.linspace(0.0, 2.0, 200)
    for _ in range(10):  # any plant inside the box stays within the bound
        inside = {"mass": rng.uniform(0.7, 1.2, 7).tolist(), "payload": rng.uniform(0, 2),
                  "armature": rng.uniform(0, 0.1, 7).tolist(),
                  "viscous": rng.uniform(0, 0.3, 7).tolist(),
                  "coulomb": rng.uniform(0, 0.5, 7).tolist()}  # fmt: skip
        t = float(ts[rng.integers(200)])
        assert np.all(np.abs(_d_at(nominal, inside, traj, t, 0.05)) <= g.d_max + 1e-9)


def test_friction_enters_d_and_its_rate_only_when_asked(panda):
    traj = st.load_scenario("panda", ["duration=2.0"]).trajectory
    base = Uncertainty(mass_range=(0.8, 1.2))
    fr = Uncertainty(mass_range=(0.8, 1.2), coulomb=np.full(7, 0.5), v_smooth=0.05)
    g0 = derive_gains(panda, traj, 2.0, base, samples=200)
    g1 = derive_gains(panda, traj, 2.0, fr, samples=200)
    g2 = derive_gains(panda, traj, 2.0, fr, samples=200, friction_rate=True)
    assert np.all(g1.d_max > g0.d_max)
    np.testing.assert_allclose(g1.d_dot_max, g0.d_dot_max)
    assert np.all(g2.d_dot_max > g1.d_dot_max)


def test_heavier_armature_range_lowers_the_input_gain(panda):
    traj = st.load_scenario("panda", ["duration=2.0"]).trajectory
    b = [derive_gains(panda, traj, 2.0, Uncertainty(armature=np.tile([0.0, hi], (7, 1))),
                      samples=100).input_gain_min for hi in (0.01, 0.1)]  # fmt: skip
    assert 0 < b[1] < b[0] < 1


@pytest.mark.parametrize(
    ("key", "where"),
    [("gains.safety=2.0", "renamed to [gains] margin"),
     ("gains.mass_uncertainty=0.3", "[uncertainty] mass"),
     ("gains.inertia_uncertainty=0.3", "[uncertainty] inertia"),
     ("gains.payload=2.0", "[uncertainty] payload")],
)  # fmt: skip
def test_moved_gains_keys_name_their_new_place(key, where):
    with pytest.raises(st.ConfigError, match=where.replace("[", r"\[").replace("]", r"\]")):
        st.load_scenario("panda", [key, "duration=0.5"])


def test_check_gains_names_the_binding_corner_and_fails_below_the_box():
    sets = ["duration=1.0", "uncertainty.payload=[0.0, 2.0]", 'robot.armature="auto"',
            "uncertainty.armature=[0.0, 0.1]", "gains.blend_time=0.5"]  # fmt: skip
    rep = check_gains(st.load_scenario("panda", sets), samples=100)
    assert rep.passed
    k2 = next(c for c in rep.conditions if c.name.startswith("super-twisting k2"))
    assert set(k2.corner["box"]) >= {"mass", "payload", "armature"}
    assert k2.corner["phase"] in ("trajectory", "blend")
    assert "binding corner" in "\n".join(rep.lines())
    json.dumps(rep.to_dict())  # (plain data, with the corners)
    low = [*sets, f"controller.C={0.5 * k2.bound / 1.1}"]
    rep2 = check_gains(st.load_scenario("panda", low), samples=100)
    assert not rep2.passed
    assert not next(c for c in rep2.conditions if c.name.startswith("super-twisting k2")).passed


def test_sweep_derives_gains_for_the_drawn_box_and_replaces_the_start_offset(tmp_path):
    pytest.importorskip("pyarrow")
    from supertwist.scenarios.build import build_scenario
    from supertwist.sweeps.draws import draw_config

    vary = ["plant.payload=0:2", "plant.armature.*=0:0.1", "initial.q0_offset.*=-0.02:0.02"]
    sets = ["duration=0.2"]
    res = st.sweep("panda", 1, vary, seed=3, out=tmp_path / "s", overrides=sets, workers=0,
                   figures=False, progress=False, derive_gains=True)  # fmt: skip
    manifest = json.loads((tmp_path / "s" / "sweep.json").read_text())
    gains = manifest["gains"]
    assert gains["derive"] is True
    assert gains["uncertainty"] == {"payload": [0.0, 2.0], "armature": [0.0, 0.1],
                                    "q0_offset": 0.02}  # fmt: skip
    own = st.load_scenario("panda", [*sets, "uncertainty.payload=[0.0, 2.0]",
                                     "uncertainty.armature=[0.0, 0.1]",
                                     "uncertainty.q0_offset=0.02"])  # fmt: skip
    assert gains["C"] == pytest.approx(own.config["controller"]["C"], rel=1e-12)
    assert gains["C"] != pytest.approx(st.load_scenario("panda", sets).config["controller"]["C"])
    assert res.summary["gains"]["derive"] is True
    import tomllib

    base = tomllib.loads((tmp_path / "s" / "scenario.toml").read_text())
    assert base["initial"]["q0"] == "trajectory"
    from supertwist.sweeps.draws import make_draw, parse_vary

    dr = make_draw(base, parse_vary(vary), 3, 0, 7)
    sc = build_scenario(draw_config(base, dr.overrides))
    drawn = np.array([dr.values[f"initial.q0_offset[{j + 1}]"] for j in range(7)])
    np.testing.assert_allclose(sc.q0 - sc.trajectory(0.0)[0], drawn, atol=1e-12)
    np.testing.assert_allclose(
        sc.plant.armature, [dr.values[f"plant.armature[{j + 1}]"] for j in range(7)]
    )
