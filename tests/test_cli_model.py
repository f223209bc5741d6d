"""supertwist check-model and robots."""

from __future__ import annotations

import pytest

from supertwist.cli import main
from supertwist.robots import chain_urdf

from .conftest import PAPER_URDF


def test_check_model_against_paper(capsys):
    assert main(["check-model", str(PAPER_URDF), "--against", "paper", "--samples", "100"]) == 0
    out = capsys.readouterr().out
    assert "max |M - M_ref|" in out and "all checks passed" in out
    for line in out.splitlines():
        if "_ref|" in line:
            assert float(line.split()[-3]) <= 1e-10


@pytest.mark.parametrize("name", ["panda", "ur5", "kinova"])
def test_check_model_named(capsys, name):
    assert main(["check-model", name, "--samples", "30"]) == 0
    out = capsys.readouterr().out
    assert "FAIL" not in out and "total mass" in out


def test_check_model_fails_against_paper_for_another_arm(capsys, tmp_path):
    path = tmp_path / "other.urdf"
    path.write_text(chain_urdf(2, axes=["y", "y"]))
    assert main(["check-model", str(path), "--against", "paper", "--samples", "10"]) == 1
    out = capsys.readouterr().out
    assert "[FAIL] max |M - M_ref|" in out and "SOME CHECKS FAILED" in out


def test_unknown_robot_exit_code(capsys):
    assert main(["check-model", "robotron"]) == 2
    assert "unknown robot 'robotron'" in capsys.readouterr().err


def test_robots_lists_names(capsys):
    assert main(["robots"]) == 0
    out = capsys.readouterr().out
    for name in ["panda", "ur5", "kinova", "z1", "xarm7", "so100", "double_pendulum"]:
        assert name in out
