"""A run interrupted during its start-up, before its first period, leaves ``--out`` as it was.

Start-up (building the controller's kernels, ``reset``) can take seconds on a cold cache: a
Ctrl-C or SIGTERM then has no signal to save, and the previous complete result must survive
byte for byte (it used to be replaced by an empty one).
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import supertwist as st
from supertwist.run import RunInterrupted, run_scenario

from .conftest import snapshot

SRC = str(Path(st.__file__).resolve().parents[1])

#: a plugin that makes the start-up slow: every controller's reset marks a file, then waits
SLOW_START = """
import os, pathlib, time
import supertwist.control.base as base

def reset(self, *args, **kwargs):
    pathlib.Path(os.environ["SUPERTWIST_TEST_MARK"]).write_text("in reset")
    time.sleep(120)

base.Controller.reset = reset
"""


@pytest.fixture(scope="module")
def complete_result(tmp_path_factory):
    d = tmp_path_factory.mktemp("start") / "out"
    run_scenario("paper", d, ["duration=0.05"], progress=False, figures=False)
    return d


@pytest.fixture
def old(complete_result, tmp_path):
    d = tmp_path / "res"
    shutil.copytree(complete_result, d)
    return d


def _visible(d: Path) -> dict[str, str]:
    return {k: v for k, v in snapshot(d).items() if not k.startswith(".")}


@pytest.mark.parametrize(
    ("where", "exc"),
    [
        ("reset", KeyboardInterrupt()),
        ("reset", RunInterrupted(signal.SIGTERM)),
        ("first-update", KeyboardInterrupt()),
        ("first-update", RunInterrupted(signal.SIGTERM)),
    ],
)
def test_interrupt_before_the_first_period_keeps_the_old_result(where, exc, old):
    before = _visible(old)
    sc = st.load_scenario("paper", ["duration=0.05"])
    ctrl = sc.controller
    if where == "reset":

        def reset(*args, **kwargs):
            raise exc

        ctrl.reset = reset
    else:

        def advance(*args, **kwargs):
            raise exc

        ctrl.advance = advance
    with pytest.raises(KeyboardInterrupt) as ei:
        run_scenario(sc, old, progress=False, figures=False)
    assert _visible(old) == before
    assert "nothing saved" in ei.value.detail
    assert st.SimResult.load(old).meta["complete"] is True
    assert not list(old.glob(".staging-*"))


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_during_start_up_keeps_the_old_result(sig, code, old, tmp_path):
    plugin = tmp_path / "slow_start.py"
    plugin.write_text(SLOW_START)
    mark = tmp_path / "mark"
    before = _visible(old)
    argv = [sys.executable, "-m", "supertwist.cli", "--plugin", str(plugin), "run", "paper",
            "--quiet", "--no-figures", "--out", str(old), "--set", "duration=0.05"]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": SRC, "SUPERTWIST_TEST_MARK": str(mark)}
    p = subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         start_new_session=True)  # fmt: skip
    t0 = time.time()
    while not mark.exists():
        assert p.poll() is None, p.communicate()
        assert time.time() - t0 < 120
        time.sleep(0.05)
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    assert p.returncode == code, err
    assert b"before the first period: nothing saved" in err and b"Traceback" not in err
    assert _visible(old) == before
    assert st.SimResult.load(old).meta["complete"] is True
