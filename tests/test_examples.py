"""The examples run, check themselves and exit 0 (shortened runs)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize(
    ("script", "duration"),
    [("external_loop_paper.py", "0.3"), ("external_loop_panda.py", "0.5")],
)
def test_external_loop_example_matches_simulate(script: str, duration: str) -> None:
    proc = subprocess.run(
        [sys.executable, str(EXAMPLES / script), "--duration", duration],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "max diff" in proc.stdout
    assert "rms tracking error" in proc.stdout


def test_every_example_is_in_the_readme() -> None:
    readme = (EXAMPLES / "README.md").read_text()
    for path in EXAMPLES.glob("*.py"):
        assert path.name in readme, f"{path.name} is missing from examples/README.md"


def test_extending_example_runs_new_components_at_builtin_cost() -> None:
    """A new surface, observer and controller (one file each) track the paper scenario."""
    proc = subprocess.run(
        [sys.executable, str(EXAMPLES / "extending_supertwist.py"), "--duration", "2"],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "FAIL" not in proc.stdout
    for label in ("real-exponent surface", "ESO observer", "ctc-pid"):
        assert label in proc.stdout


def test_a_plugin_surface_works_from_the_command_line(tmp_path: Path) -> None:
    plugin = EXAMPLES / "extending" / "real_exponent_surface.py"
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "supertwist.cli", "--plugin", str(plugin), "run", "paper"]
    cmd += ["--set", "surface.type='real-exponent-terminal'", "--set", "surface.r=1.5"]
    cmd += ["--set", "duration=0.2", "--out", str(out), "--quiet"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert 'type = "real-exponent-terminal"' in (out / "scenario.toml").read_text()
    bad = subprocess.run(
        [sys.executable, "-m", "supertwist.cli", "--plugin", str(tmp_path / "nope.py"), "robots"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert bad.returncode == 2 and "supertwist: error: plugin" in bad.stderr
    assert "nope.py" in bad.stderr and "file not found" in bad.stderr
