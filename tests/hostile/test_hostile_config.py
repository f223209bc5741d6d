"""Hostile scenario values: each gives a ConfigError naming the key, the type and the value.

Through the command line: ``supertwist: error: ...`` on stderr, exit code 2, no traceback, and
nothing written (the scenario is checked before the output directory is touched).
"""

from __future__ import annotations

import pytest

import supertwist as st
from supertwist.cli import main

# (override, words the message must contain)
BAD_SETS = {
    "compensation=False": (
        ["controller.compensation=False"],
        ["controller.compensation", "boolean", "'False'"],
    ),
    "compensation='false'": (
        ["controller.compensation='false'"],
        ["controller.compensation", "'false'", "without quotes"],
    ),
    "compensation=no": (["controller.compensation=no"], ["controller.compensation", "'no'"]),
    "compensation=1": (
        ["controller.compensation=1"],
        ["controller.compensation", "boolean", "1 (int)"],
    ),
    "saturate='off'": (["controller.saturate='off'"], ["controller.saturate", "'off'"]),
    "saturate=yes": (["controller.saturate=yes"], ["controller.saturate", "'yes'"]),
    "duration=true": (["duration=true"], ["duration", "number > 0", "True (bool)"]),
    "duration=-1": (["duration=-1"], ["duration", "number > 0", "-1"]),
    "duration=0": (["duration=0"], ["duration", "number > 0"]),
    "duration=nan": (["duration=nan"], ["duration", "number > 0", "nan"]),
    "duration=inf": (["duration=inf"], ["duration", "number > 0", "inf"]),
    "duration='10'": (["duration='10'"], ["duration", "'10' (a string)"]),
    "control_period=[1]": (["control_period=[1]"], ["control_period", "a number", "[1]"]),
    "plant_substeps=1.5": (["plant_substeps=1.5"], ["plant_substeps", "integer >= 1", "1.5"]),
    "plant_substeps=0": (["plant_substeps=0"], ["plant_substeps", "integer >= 1"]),
    "record_every=0": (["record_every=0"], ["record_every", "integer >= 1", "0"]),
    "record_every=true": (["record_every=true"], ["record_every", "True (bool)"]),
    "unknown top key": (["durration=2"], ["unknown scenario keys", "durration", "duration"]),
    "unknown plant key": (["plant.mass=2"], ["[plant] has unknown keys", "mass"]),
    "unknown sensor key": (["sensor.noise=2"], ["[sensor] has unknown keys", "noise"]),
    "unknown observer key": (["observer.LL=2"], ["[observer] has unknown keys", "LL"]),
    "unknown controller key": (["controller.CC=2"], ["[controller] has unknown keys", "CC"]),
    "surface.p='7'": (["surface.p='7'"], ["surface.p", "integer", "'7'"]),
    "surface.p=7.5": (["surface.p=7.5"], ["surface.p", "integer", "7.5"]),
    "surface.p=4": (["surface.p=4"], ["surface.p", "positive odd integer", "4"]),
    "surface.beta=true": (["surface.beta=true"], ["surface.beta", "True (bool)"]),
    "observer.L=-1": (["observer.L=-1"], ["observer.L", "number > 0", "-1"]),
    "observer.L='fast'": (["observer.L='fast'"], ["observer.L", "'auto'", "'fast'"]),
    "controller.C=false": (["controller.C=false"], ["controller.C", "False (bool)"]),
    "controller.C=[]": (["controller.C=[]"], ["controller.C", "[]"]),
    "controller.C=0": (["controller.C=0"], ["controller.C", "number > 0", "got 0"]),
    "surface.pp=3": (["surface.pp=3"], ["[surface] has unknown keys ['pp']", "valid keys", "'p'"]),
    "unknown surface type key": (
        ["surface.type='linear'", "surface.beta=2"],
        ["[surface] has unknown keys ['beta']", "'lam'"],
    ),
    "baseline unknown key": (
        ["controller.smc-sign.KK=2"],
        ["[controller.smc-sign] has unknown keys ['KK']", "'K'"],
    ),
    "fast surface g2=3": (
        ["surface.type='fast-nonsingular-terminal'", "surface.g2=3"],
        ["surface.g2", "< 2", "3"],
    ),
    "filtering L='10'": (
        ["observer.type='filtering'", "observer.L='10'"],
        ["observer.L", "a number > 0", "'10'"],
    ),
    "controller.band=-1": (["controller.band=-1"], ["controller.band", "number >= 0"]),
    "baseline K=true": (
        ["controller.smc-sign.K=true"],
        ["controller.smc-sign.K", "number", "True"],
    ),
    "baseline compensation='no'": (
        ["controller.smc-sign.compensation='no'"],
        ["controller.smc-sign.compensation", "'no'"],
    ),
    "plant.mass_scale=-1": (["plant.mass_scale=-1"], ["plant.mass_scale", "number > 0", "-1"]),
    "plant.mass_scale=true": (["plant.mass_scale=true"], ["plant.mass_scale", "True"]),
    "plant.payload=-0.5": (["plant.payload=-0.5"], ["plant.payload", "-0.5"]),
    "plant.relative=2": (["plant.relative=2"], ["plant.relative", "<= 1", "2"]),
    "plant.seed=-1": (["plant.seed=-1"], ["plant.seed", "integer >= 0"]),
    "sensor.noise_std=-1": (["sensor.noise_std=-1"], ["sensor.noise_std", "number >= 0"]),
    "sensor.seed=1.5": (["sensor.seed=1.5"], ["sensor.seed", "integer", "1.5"]),
    "robot.gravity='9.8'": (["robot.gravity='9.8'"], ["robot.gravity", "'9.8'"]),
    "robot.gravity=-9.8": (["robot.gravity=-9.8"], ["robot.gravity", "number >= 0"]),
    "robot.source=5": (["robot.source=5"], ["robot.source", "a string", "5"]),
    "robot.tip=true": (["robot.tip=true"], ["robot.tip", "True"]),
    "initial.q0=[1,'a']": (["initial.q0=[1,'a']"], ["initial.q0", "list of numbers"]),
    "initial.q0='home'": (["initial.q0='home'"], ["initial.q0", "'reference'", "'home'"]),
    "initial.v0=true": (["initial.v0=true"], ["initial.v0", "True"]),
    "trajectory.amplitude=true": (["trajectory.amplitude=true"], ["trajectory.amplitude", "True"]),
    "trajectory.frequency='1'": (["trajectory.frequency='1'"], ["trajectory.frequency", "'1'"]),
    "trajectory.type=true": (["trajectory.type=true"], ["trajectory.type", "True"]),
    "gains.margin=0.5": (["gains.margin=0.5"], ["gains.margin", ">= 1", "0.5"]),
    "gains.safety=2": (["gains.safety=2"], ["gains.safety", "renamed to [gains] margin"]),
    "controller_type=7": (["controller_type=7"], ["controller_type", "a string", "7"]),
    "table set to value": (["observer=5"], ["observer", "a table", "5"]),
    "value then table": (["duration=1", "duration.x=2"], ["duration", "cannot also be a table"]),
    "empty key part": (["surface..p=7"], ["empty part"]),
    "no equals": (["duration"], ["key=value"]),
    "huge duration": (["duration=1e5"], ["needs about", "GiB", "shorten duration"]),
}


@pytest.mark.parametrize("case", sorted(BAD_SETS))
def test_bad_override_is_a_config_error(case, tmp_path):
    sets, words = BAD_SETS[case]
    with pytest.raises(st.ConfigError) as ei:
        st.load_scenario("paper", sets)
    for w in words:
        assert w in str(ei.value), (w, str(ei.value))


@pytest.mark.parametrize(
    "case", ["compensation=False", "duration=true", "unknown top key", "huge duration"]
)
def test_bad_override_through_the_cli(case, tmp_path, capsys):
    sets, words = BAD_SETS[case]
    out = tmp_path / "out"
    argv = ["run", "paper", "--quiet", "--no-figures", "--out", str(out)]
    for x in sets:
        argv += ["--set", x]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("supertwist: error:") and "Traceback" not in err
    assert all(w in err for w in words)
    assert not out.exists()


def test_a_plugin_table_is_typed_by_its_spec_and_unknown_types_are_refused():
    from supertwist.params import Param, Spec, num
    from supertwist.sim.disturbances import DISTURBANCES, ConstantTorque

    @DISTURBANCES.register("test-plugin-torque", "a constant torque (a test plugin)")
    class PluginTorque(ConstantTorque):
        spec = Spec(Param("amplitude", num(), "the torque", "N m", per_joint=True))

        def __init__(self, n, amplitude):
            super().__init__(n, amplitude)

    with pytest.raises(st.ConfigError, match=r"disturbances\[0\]\.amplitude.*'off'"):
        st.load_scenario(
            "paper", {"disturbances": [{"type": "test-plugin-torque", "amplitude": "off"}]}
        )
    with pytest.raises(st.ConfigError, match=r"disturbances\[0\] has unknown keys \['amp'\]"):
        st.load_scenario("paper", {"disturbances": [{"type": "test-plugin-torque", "amp": 1}]})
    with pytest.raises(st.ConfigError, match=r"unknown type 'myplugin'; valid: \["):
        st.load_scenario("paper", {"disturbances": [{"type": "myplugin", "amplitude": 1}]})


def test_written_scenario_keeps_typed_booleans(tmp_path):
    sc = st.load_scenario("paper", ["controller.compensation=false", "duration=0.01"])
    text = sc.to_toml()
    assert "compensation = false" in text
    again = tmp_path / "again.toml"
    again.write_text(text)
    assert st.load_scenario(str(again)).config["controller"]["compensation"] is False


def test_builtin_scenarios_pass_the_schema():
    from supertwist.scenarios import builtin_scenarios
    from supertwist.scenarios.config import load_config
    from supertwist.scenarios.schema import validate_config

    for name in builtin_scenarios():
        cfg, _ = load_config(name)
        validate_config(cfg)


@pytest.mark.parametrize(
    "content, words",
    [
        ("duration = ", ["invalid TOML"]),
        ("duration = 'x'\n", ["duration", "'x'"]),
        ("[robot]\nsource = 'paper_2dof'\n[robot]\n", ["invalid TOML"]),
    ],
)
def test_bad_toml_files(tmp_path, content, words):
    p = tmp_path / "bad.toml"
    p.write_text(content)
    with pytest.raises(st.ConfigError) as ei:
        st.load_scenario(str(p))
    assert all(w in str(ei.value) for w in words)


def test_scenario_fifo_and_device_are_refused(tmp_path):
    import os

    fifo = tmp_path / "s.toml"
    os.mkfifo(fifo)
    with pytest.raises(st.ConfigError, match="not a regular file"):
        st.load_scenario(str(fifo))
    with pytest.raises(st.ConfigError, match="not a regular file"):
        st.load_scenario("/dev/zero")


def test_binary_scenario_file(tmp_path):
    p = tmp_path / "s.toml"
    p.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(st.ConfigError, match="s.toml"):
        st.load_scenario(str(p))


CLI_BAD = {
    "jobs 0": (["compare", "paper", "--jobs", "0"], "--jobs"),
    "jobs -3": (["compare", "paper", "--jobs", "-3"], "--jobs"),
    "jobs word": (["compare", "paper", "--jobs", "many"], "--jobs"),
    "samples 0": (["check-model", "paper_2dof", "--samples", "0"], "--samples"),
    "samples -1": (["check-model", "paper_2dof", "--samples", "-1"], "--samples"),
    "record-every 0": (["run", "paper", "--record-every", "0"], "--record-every"),
    "record-every word": (["run", "paper", "--record-every", "ten"], "--record-every"),
    "unknown flag": (["run", "paper", "--fast"], "unrecognized arguments"),
}


@pytest.mark.parametrize("case", sorted(CLI_BAD))
def test_bad_flags_are_usage_errors(case, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv, word = CLI_BAD[case]
    with pytest.raises(SystemExit) as ei:
        main(argv)
    assert ei.value.code == 2
    err = capsys.readouterr().err
    assert word in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "argv, words",
    [
        (["view", "DIR", "--port", "70000"], ["--port", "70000"]),
        (["view", "DIR", "--speed", "0"], ["--speed"]),
        (["view", "DIR", "--fps", "nan"], ["--fps"]),
        (["check-model", "/dev/zero"], ["not a regular file"]),
        (["check-model", "nosuchrobot"], ["unknown robot"]),
        (["run", "nosuchscenario"], ["unknown scenario"]),
    ],
)
def test_bad_values_exit_2_cleanly(argv, words, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv = [str(tmp_path / "none") if a == "DIR" else a for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("supertwist: error:") and all(w in err for w in words)
    assert list(tmp_path.iterdir()) == []
