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
