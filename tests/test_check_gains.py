"""``supertwist check-gains``: each condition with its value, PASS/FAIL, and the exit code."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import supertwist as st
from supertwist.cli import main
from supertwist.control.gains.check import check_gains

NAMES = {
    "observer bound L >= |d'|/b_min",
    "observer sampling error a3 dt^2 <= tolerance",
    "observer faster than controller: L >= C",
    "super-twisting k2 >= 1.1 |d'|/b_min",
    "super-twisting k1 >= 1.5 sqrt(|d'|/b_min)",
    "controller sampling error k2 dt^2 <= tolerance",
    "torque over the box <= effort limit",
}


def _by_name(rep):
    return {c.name: c for c in rep.conditions}


@pytest.mark.parametrize("name", ["paper", "panda", "so100-enc16"])
def test_derived_gains_pass_every_condition(name):
    rep = check_gains(st.load_scenario(name))
    assert set(_by_name(rep)) == NAMES and rep.passed, rep.lines()


def test_derived_gains_meet_the_bounds_with_their_safety_factor():
    """The requirement is the derivation at safety 1: the scenario's gains are 1.5 x it."""
    sc = st.load_scenario("panda")
    c = _by_name(check_gains(sc))["super-twisting k2 >= 1.1 |d'|/b_min"]
    k2 = np.asarray(sc.controller.stc.k2)
    j = sc.robot.joint_names.index(c.joint)
    assert c.value == pytest.approx(k2[j]) and c.value == pytest.approx(1.5 * c.bound, rel=1e-6)


def test_small_gains_fail_the_bounds_and_long_periods_the_sampling_error(tmp_path, capsys):
    weak = check_gains(st.load_scenario("panda", ["controller.C=5.0", "observer.L=50.0"]))
    rows = _by_name(weak)
    assert not rows["observer bound L >= |d'|/b_min"].passed
    assert not rows["super-twisting k2 >= 1.1 |d'|/b_min"].passed
    assert not rows["super-twisting k1 >= 1.5 sqrt(|d'|/b_min)"].passed
    assert rows["observer faster than controller: L >= C"].passed  # 50 >= 5
    assert not weak.passed
    slow = check_gains(
        st.load_scenario(
            "panda",
            ["control_period=0.01", "controller.C=500.0", "observer.L=500.0", "surface.beta=5.0"],
        )
    )
    rows = _by_name(slow)
    assert not rows["controller sampling error k2 dt^2 <= tolerance"].passed  # 550 x 1e-4
    assert rows["controller sampling error k2 dt^2 <= tolerance"].value == pytest.approx(0.055)
    assert not rows["observer sampling error a3 dt^2 <= tolerance"].passed
    out = tmp_path / "report.json"
    code = main(["check-gains", "panda", "--set", "controller.C=5.0", "--json", str(out)])
    assert code == 1 and "[FAIL] super-twisting k2" in capsys.readouterr().out
    data = json.loads(out.read_text())
    assert data["passed"] is False and len(data["conditions"]) == len(NAMES)
    assert main(["check-gains", "paper"]) == 0


def test_a_payload_beyond_the_effort_limits_fails_the_torque_condition():
    sc = st.load_scenario(
        "panda",
        ["uncertainty.payload=30.0", "controller.C=500.0", "observer.L=500.0", "duration=1.0"],
    )
    row = _by_name(check_gains(sc))["torque over the box <= effort limit"]
    assert not row.passed and row.value > row.bound


def test_a_period_too_long_for_auto_gains_is_refused_with_the_largest_period(capsys):
    assert main(["check-gains", "panda", "--set", "control_period=0.01"]) == 2
    # the period at which 1.1 max(C, L) dt^2 reaches the 0.01 rad tolerance, for the gains the
    # scenario derives at its own period
    cfg = st.load_scenario("panda").config
    top = max(max(cfg["controller"]["C"]), np.max(cfg["observer"]["L"]))
    assert f"largest usable period is {math.sqrt(0.01 / (1.1 * top)):.3g} s" in (
        capsys.readouterr().err
    )
