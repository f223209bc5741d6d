"""Every subcommand on hostile arguments: exit 2, one clear message, no traceback, nothing written.

Two message forms, both exit 2:

* ``usage``: argparse rejects the argument before the command runs (a flag's type: not a number,
  a count below its minimum, an unknown flag or choice); it prints the usage and
  ``supertwist COMMAND: error: argument --FLAG: ...``;
* ``error``: the command rejects the value (a file, a range the type does not know, a scenario
  key): ``supertwist: error: ...`` naming the flag or the file and the fix.

Each case also asserts the key words of the message and that nothing under the test's folder
changed. The commands run in this process (``supertwist.cli.main``) and fail before any
simulation or server starts.
"""

from __future__ import annotations

import os
import re

import pytest

from supertwist.cli import main
from supertwist.run import run_scenario

from .conftest import snapshot

#: (argv with {placeholders}, form, words the message must hold)
CASES: dict[str, tuple[list[str], str, list[str]]] = {
    # -- the command line itself
    "no-command": ([], "usage", ["required: COMMAND"]),
    "unknown-command": (["fly"], "usage", ["invalid choice: 'fly'"]),
    "robots-extra-argument": (["robots", "extra"], "usage", ["unrecognized arguments: extra"]),
    "robots-unknown-flag": (["robots", "--bogus"], "usage", ["unrecognized arguments: --bogus"]),
    # -- check-model
    "check-model-missing-file": (["check-model", "{missing}.urdf"], "error", ["file not found"]),
    "check-model-directory": (["check-model", "{dir}"], "error", ["is a directory"]),
    "check-model-fifo": (["check-model", "{fifo}"], "error", ["not a regular file"]),
    "check-model-dev-zero": (["check-model", "/dev/zero"], "error", ["not a regular file"]),
    "check-model-empty-name": (["check-model", ""], "error", ["is a directory, not a URDF"]),
    "check-model-binary": (["check-model", "{binary}"], "error", ["{binary}"]),
    "check-model-samples-0": (
        ["check-model", "paper_2dof", "--samples", "0"],
        "usage",
        ["--samples", "1..100000"],
    ),  # fmt: skip
    "check-model-samples-negative": (
        ["check-model", "paper_2dof", "--samples", "-5"],
        "usage",
        ["--samples"],
    ),  # fmt: skip
    "check-model-samples-huge": (
        ["check-model", "paper_2dof", "--samples", "1000000000000"],
        "usage",
        ["--samples", "1..100000"],
    ),  # fmt: skip
    "check-model-samples-nan": (
        ["check-model", "paper_2dof", "--samples", "nan"],
        "usage",
        ["--samples"],
    ),  # fmt: skip
    "check-model-samples-float": (
        ["check-model", "paper_2dof", "--samples", "2.5"],
        "usage",
        ["--samples"],
    ),  # fmt: skip
    "check-model-seed-negative": (
        ["check-model", "paper_2dof", "--seed", "-1"],
        "usage",
        ["--seed", "integer >= 0"],
    ),  # fmt: skip
    "check-model-seed-word": (["check-model", "paper_2dof", "--seed", "one"], "usage", ["--seed"]),
    "check-model-gravity-nan": (
        ["check-model", "paper_2dof", "--gravity", "nan"],
        "error",
        ["gravity must be a finite magnitude"],
    ),  # fmt: skip
    "check-model-gravity-inf": (
        ["check-model", "paper_2dof", "--gravity", "inf"],
        "error",
        ["gravity must be a finite magnitude"],
    ),  # fmt: skip
    "check-model-gravity-negative": (
        ["check-model", "paper_2dof", "--gravity=-9.8"],
        "error",
        ["gravity must be a finite magnitude >= 0"],
    ),  # fmt: skip
    "check-model-gravity-word": (
        ["check-model", "paper_2dof", "--gravity", "g"],
        "usage",
        ["--gravity"],
    ),  # fmt: skip
    "check-model-against-bogus": (
        ["check-model", "paper_2dof", "--against", "bogus"],
        "usage",
        ["invalid choice"],
    ),  # fmt: skip
    # -- run
    "run-missing-scenario": (["run", "{missing}.toml", "--out", "{out}"], "error", ["not found"]),
    "run-scenario-directory": (["run", "{dir}", "--out", "{out}"], "error", ["is a directory"]),
    "run-scenario-fifo": (["run", "{fifo}", "--out", "{out}"], "error", ["not a regular file"]),
    "run-scenario-binary": (["run", "{binary}", "--out", "{out}"], "error", ["{binary}"]),
    "run-scenario-not-toml": (["run", "{text}", "--out", "{out}"], "error", ["invalid TOML"]),
    "run-unknown-name": (
        ["run", "no-such-scenario", "--out", "{out}"],
        "error",
        ["unknown scenario"],
    ),  # fmt: skip
    "run-record-every-0": (["run", "paper", "--record-every", "0"], "usage", ["--record-every"]),
    "run-record-every-negative": (
        ["run", "paper", "--record-every", "-3"],
        "usage",
        ["--record-every"],
    ),  # fmt: skip
    "run-record-every-nan": (
        ["run", "paper", "--record-every", "nan"],
        "usage",
        ["--record-every"],
    ),  # fmt: skip
    "run-duration-negative": (
        ["run", "paper", "--set", "duration=-1", "--out", "{out}"],
        "error",
        ["duration"],
    ),  # fmt: skip
    "run-duration-nan": (
        ["run", "paper", "--set", "duration=nan", "--out", "{out}"],
        "error",
        ["duration"],
    ),  # fmt: skip
    "run-duration-huge": (
        ["run", "paper", "--set", "duration=1e12", "--out", "{out}"],
        "error",
        ["GiB", "shorten duration"],
    ),  # fmt: skip
    "run-duration-word": (
        ["run", "paper", "--set", "duration=long", "--out", "{out}"],
        "error",
        ["duration"],
    ),  # fmt: skip
    "run-set-without-value": (
        ["run", "paper", "--set", "duration", "--out", "{out}"],
        "error",
        ["--set expects key=value"],
    ),  # fmt: skip
    "run-unknown-controller": (
        ["run", "paper", "--controller", "bogus", "--out", "{out}"],
        "error",
        ["unknown controller 'bogus'"],
    ),  # fmt: skip
    "run-out-fifo": (
        ["run", "paper", "--set", "duration=0.01", "--out", "{fifo}"],
        "error",
        ["--out", "not a directory"],
    ),  # fmt: skip
    "run-out-file": (
        ["run", "paper", "--set", "duration=0.01", "--out", "{text}"],
        "error",
        ["--out", "not a directory"],
    ),  # fmt: skip
    "run-unknown-flag": (["run", "paper", "--fast"], "usage", ["unrecognized arguments: --fast"]),
    # -- view
    "view-missing": (["view", "{missing}"], "error", ["no result at"]),
    "view-file": (["view", "{text}"], "error", ["no result at"]),
    "view-fifo": (["view", "{fifo}"], "error", ["no result at"]),
    "view-empty-directory": (["view", "{dir}"], "error", ["no result at"]),
    "view-port-negative": (["view", "{result}", "--port=-1"], "error", ["--port", "0..65535"]),
    "view-port-huge": (["view", "{result}", "--port", "70000"], "error", ["--port", "0..65535"]),
    "view-port-word": (["view", "{result}", "--port", "web"], "usage", ["--port"]),
    "view-speed-0": (["view", "{result}", "--speed", "0"], "error", ["--speed", "> 0"]),
    "view-speed-negative": (["view", "{result}", "--speed=-2"], "error", ["--speed", "> 0"]),
    "view-speed-nan": (["view", "{result}", "--speed", "nan"], "error", ["--speed", "> 0"]),
    "view-speed-inf": (["view", "{result}", "--speed", "inf"], "error", ["--speed", "> 0"]),
    "view-speed-tiny": (
        ["view", "{result}", "--html", "{out}/p.html", "--speed", "1e-300"],
        "error",
        ["animation frames", "raise the speed"],
    ),  # fmt: skip
    "view-fps-0": (["view", "{result}", "--fps", "0"], "error", ["--fps", "> 0"]),
    "view-fps-nan": (["view", "{result}", "--fps", "nan"], "error", ["--fps", "> 0"]),
    "view-fps-huge": (
        ["view", "{result}", "--html", "{out}/p.html", "--fps", "1e300"],
        "error",
        ["animation frames", "lower the frame rate"],
    ),  # fmt: skip
    "view-fps-word": (["view", "{result}", "--fps", "fast"], "usage", ["--fps"]),
    "view-html-directory": (
        ["view", "{result}", "--html", "{dir}"],
        "error",
        ["--html", "is a directory"],
    ),  # fmt: skip
    "view-html-empty": (["view", "{result}", "--html", ""], "error", ["--html", "empty"]),
    # -- compare
    "compare-missing-scenario": (
        ["compare", "{missing}.toml", "--out", "{out}"],
        "error",
        ["not found"],
    ),  # fmt: skip
    "compare-scenario-fifo": (
        ["compare", "{fifo}", "--out", "{out}"],
        "error",
        ["not a regular file"],
    ),  # fmt: skip
    "compare-unknown-controller": (
        ["compare", "paper", "--controllers", "bogus", "--out", "{out}"],
        "error",
        ["unknown controller(s) 'bogus'"],
    ),  # fmt: skip
    "compare-no-controller": (
        ["compare", "paper", "--controllers", ",", "--out", "{out}"],
        "error",
        ["no controllers given"],
    ),  # fmt: skip
    "compare-jobs-0": (["compare", "paper", "--jobs", "0"], "usage", ["--jobs"]),
    "compare-jobs-negative": (["compare", "paper", "--jobs", "-2"], "usage", ["--jobs"]),
    "compare-jobs-word": (["compare", "paper", "--jobs", "all"], "usage", ["--jobs"]),
    "compare-draws-0": (
        ["compare", "paper", "--draws", "0", "--out", "{out}"],
        "error",
        ["--draws must be in 1..1000000"],
    ),  # fmt: skip
    "compare-draws-negative": (
        ["compare", "paper", "--draws", "-3", "--out", "{out}"],
        "error",
        ["--draws must be in 1..1000000"],
    ),  # fmt: skip
    "compare-draws-huge": (
        ["compare", "paper", "--draws", "1000000000000", "--out", "{out}"],
        "error",
        ["--draws must be in 1..1000000"],
    ),  # fmt: skip
    "compare-draws-nan": (["compare", "paper", "--draws", "nan"], "usage", ["--draws"]),
    # -- sweep
    "sweep-missing-scenario": (
        ["sweep", "{missing}.toml", "--out", "{out}"],
        "error",
        ["not found"],
    ),  # fmt: skip
    "sweep-draws-0": (
        ["sweep", "paper", "--draws", "0", "--out", "{out}"],
        "error",
        ["--draws must be in 1..1000000"],
    ),  # fmt: skip
    "sweep-draws-huge": (
        ["sweep", "paper", "--draws", "99999999999", "--out", "{out}"],
        "error",
        ["--draws must be in 1..1000000"],
    ),  # fmt: skip
    "sweep-draws-word": (["sweep", "paper", "--draws", "many"], "usage", ["--draws"]),
    "sweep-seed-negative": (
        ["sweep", "paper", "--seed", "-1", "--out", "{out}"],
        "error",
        ["--seed must be >= 0"],
    ),  # fmt: skip
    "sweep-seed-nan": (["sweep", "paper", "--seed", "nan"], "usage", ["--seed"]),
    "sweep-workers-negative": (
        ["sweep", "paper", "--workers", "-1", "--out", "{out}"],
        "error",
        ["--workers must be in 0.."],
    ),  # fmt: skip
    "sweep-workers-huge": (
        ["sweep", "paper", "--workers", "100000", "--out", "{out}"],
        "error",
        ["--workers must be in 0.."],
    ),  # fmt: skip
    "sweep-chunk-0": (
        ["sweep", "paper", "--chunk", "0", "--out", "{out}"],
        "error",
        ["--chunk must be >= 1"],
    ),  # fmt: skip
    "sweep-vary-garbage": (
        ["sweep", "paper", "--vary", "bogus", "--out", "{out}"],
        "error",
        ["--vary expects KEY=LOW:HIGH"],
    ),  # fmt: skip
    "sweep-vary-nan": (
        ["sweep", "paper", "--vary", "plant.payload=nan:1", "--out", "{out}"],
        "error",
        ["need finite LOW <= HIGH"],
    ),  # fmt: skip
    "sweep-vary-reversed": (
        ["sweep", "paper", "--vary", "plant.payload=2:1", "--out", "{out}"],
        "error",
        ["need finite LOW <= HIGH"],
    ),  # fmt: skip
    "sweep-vary-inf": (
        ["sweep", "paper", "--vary", "plant.payload=0:inf", "--out", "{out}"],
        "error",
        ["need finite LOW <= HIGH"],
    ),  # fmt: skip
    "sweep-unknown-controller": (
        ["sweep", "paper", "--controllers", "bogus", "--out", "{out}"],
        "error",
        ["unknown or no controller(s) 'bogus'"],
    ),  # fmt: skip
    "sweep-scheduler-not-a-url": (
        ["sweep", "paper", "--scheduler", "not-a-url", "--out", "{out}"],
        "error",
        ["not a Dask scheduler address"],
    ),  # fmt: skip
    "sweep-scheduler-no-port": (
        ["sweep", "paper", "--scheduler", "tcp://127.0.0.1", "--out", "{out}"],
        "error",
        ["not a Dask scheduler address"],
    ),  # fmt: skip
    "sweep-scheduler-timeout-0": (
        ["sweep", "paper", "--scheduler-timeout", "0"],
        "usage",
        ["--scheduler-timeout"],
    ),  # fmt: skip
    "sweep-scheduler-timeout-negative": (
        ["sweep", "paper", "--scheduler-timeout=-5"],
        "usage",
        ["--scheduler-timeout"],
    ),  # fmt: skip
    "sweep-scheduler-timeout-nan": (
        ["sweep", "paper", "--scheduler-timeout", "nan"],
        "usage",
        ["--scheduler-timeout"],
    ),  # fmt: skip
    "sweep-scheduler-timeout-inf": (
        ["sweep", "paper", "--scheduler-timeout", "inf"],
        "usage",
        ["--scheduler-timeout"],
    ),  # fmt: skip
    "sweep-out-file": (
        [
            "sweep",
            "paper",
            "--draws",
            "1",
            "--workers",
            "0",
            "--set",
            "duration=0.01",
            "--out",
            "{text}",
        ],
        "error",
        ["--out", "not a directory"],
    ),  # fmt: skip
    # -- phase
    "phase-dt-negative": (["phase", "ntstc", "--dt=-1"], "usage", ["--dt", "> 0"]),
    "phase-dt-0": (["phase", "ntstc", "--dt", "0"], "usage", ["--dt", "> 0"]),
    "phase-dt-nan": (["phase", "ntstc", "--dt", "nan"], "usage", ["--dt", "> 0"]),
    "phase-dt-inf": (["phase", "ntstc", "--dt", "inf"], "usage", ["--dt", "> 0"]),
    "phase-dt-word": (["phase", "ntstc", "--dt", "fast"], "usage", ["--dt"]),
    "phase-duration-negative": (["phase", "ntstc", "--duration=-1"], "usage", ["--duration"]),
    "phase-duration-0": (["phase", "ntstc", "--duration", "0"], "usage", ["--duration"]),
    "phase-duration-huge": (
        ["phase", "ntstc", "--duration", "1e12", "--out", "{out}/p.png"],
        "error",
        ["GiB", "shorten the duration"],
    ),  # fmt: skip
    "phase-duration-shorter-than-dt": (
        ["phase", "ntstc", "--duration", "1e-6", "--out", "{out}/p.png"],
        "error",
        ["shorter than dt"],
    ),  # fmt: skip
    "phase-grid-0x0": (["phase", "ntstc", "--grid", "0x0"], "error", ["--grid"]),
    "phase-grid-negative": (["phase", "ntstc", "--grid=-3x3"], "error", ["--grid"]),
    "phase-grid-huge": (
        ["phase", "ntstc", "--grid", "100000x100000"],
        "error",
        ["--grid", "at most 10000 starts"],
    ),  # fmt: skip
    "phase-grid-garbage": (["phase", "ntstc", "--grid", "axb"], "error", ["--grid must look like"]),
    "phase-unknown-law": (["phase", "bogus"], "error", ["unknown controller 'bogus'"]),
    "phase-missing-scenario": (
        ["phase", "ntstc", "--scenario", "{missing}.toml"],
        "error",
        ["not found"],
    ),  # fmt: skip
    "phase-out-directory": (
        ["phase", "ntstc", "--out", "{dir}"],
        "error",
        ["--out", "is a directory"],
    ),  # fmt: skip
    # -- pareto
    "pareto-missing-scenario": (
        ["pareto", "{missing}.toml", "--quiet", "--out", "{out}"],
        "error",
        ["not found"],
    ),  # fmt: skip
    "pareto-scenario-fifo": (
        ["pareto", "{fifo}", "--quiet", "--out", "{out}"],
        "error",
        ["not a regular file"],
    ),  # fmt: skip
    "pareto-unknown-law": (
        ["pareto", "paper", "--laws", "bogus", "--out", "{out}"],
        "error",
        ["no knob known for ['bogus']"],
    ),  # fmt: skip
    "pareto-bad-set": (
        ["pareto", "paper", "--quiet", "--set", "duration=-1", "--out", "{out}"],
        "error",
        ["duration"],
    ),  # fmt: skip
    # -- check-gains
    "check-gains-missing-scenario": (["check-gains", "{missing}.toml"], "error", ["not found"]),
    "check-gains-directory": (["check-gains", "{dir}"], "error", ["is a directory"]),
    "check-gains-fifo": (["check-gains", "{fifo}"], "error", ["not a regular file"]),
    "check-gains-bad-set": (
        ["check-gains", "paper", "--set", "surface.p=4"],
        "error",
        ["positive odd integer"],
    ),  # fmt: skip
    "check-gains-json-directory": (
        ["check-gains", "paper", "--json", "{dir}"],
        "error",
        ["--json", "is a directory"],
    ),  # fmt: skip
    "check-gains-json-under-a-file": (
        ["check-gains", "paper", "--json", "{text}/report.json"],
        "error",
        ["--json", "cannot write it"],
    ),  # fmt: skip
    # -- latency
    "latency-missing-scenario": (["latency", "{missing}.toml"], "error", ["not found"]),
    "latency-directory": (["latency", "{dir}"], "error", ["is a directory"]),
    "latency-calls-zero": (["latency", "paper", "--calls", "0"], "usage", ["--calls"]),
    "latency-calls-negative": (["latency", "paper", "--calls", "-3"], "usage", ["--calls"]),
    "latency-calls-nan": (["latency", "paper", "--calls", "nan"], "usage", ["--calls"]),
    "latency-gc-bogus": (["latency", "paper", "--gc", "bogus"], "usage", ["--gc"]),
    "latency-pacing-bogus": (["latency", "paper", "--pacing", "x"], "usage", ["--pacing"]),
    "latency-cpu-absent": (["latency", "paper", "--cpu", "4096"], "error", ["--cpu 4096"]),
    "latency-fifo-out-of-range": (["latency", "paper", "--fifo", "1000"], "error", ["--fifo"]),
    "latency-load-negative": (["latency", "paper", "--load", "-1"], "error", ["load"]),
    "latency-json-directory": (
        ["latency", "paper", "--calls", "10", "--json", "{dir}"],
        "error",
        ["--json", "is a directory"],
    ),  # fmt: skip
}

COMMANDS = {"robots", "check-model", "run", "view", "compare", "sweep", "phase", "pareto",
            "check-gains", "latency"}  # fmt: skip


def test_every_subcommand_has_hostile_cases():
    from supertwist.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    assert set(sub.choices) == COMMANDS
    assert {argv[0] for argv, _, _ in CASES.values() if argv and argv[0] in COMMANDS} == COMMANDS


@pytest.fixture(scope="module")
def result_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("view") / "result"
    run_scenario("paper", d, ["duration=0.05"], progress=False, figures=False)
    return d


@pytest.fixture
def places(tmp_path, result_dir):
    """The hostile paths: missing, a directory, a FIFO, a text and a binary file."""
    (tmp_path / "dir").mkdir()
    os.mkfifo(tmp_path / "fifo")
    (tmp_path / "notes.txt").write_text("not [toml\n")
    (tmp_path / "blob.bin").write_bytes(bytes(range(256)) * 8)
    return {
        "missing": str(tmp_path / "missing"),
        "dir": str(tmp_path / "dir"),
        "fifo": str(tmp_path / "fifo"),
        "text": str(tmp_path / "notes.txt"),
        "binary": str(tmp_path / "blob.bin"),
        "out": str(tmp_path / "out"),
        "result": str(result_dir),
    }


@pytest.mark.parametrize("name", sorted(CASES))
def test_hostile_arguments_exit_2_with_one_clear_message(name, places, tmp_path, capsys):
    argv, form, words = CASES[name]
    argv = [a.format(**places) for a in argv]
    before = snapshot(tmp_path)
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Traceback" not in err
    if form == "usage":
        assert err.startswith("usage: supertwist")
        assert re.search(r"^supertwist(?: [a-z-]+)?: error: ", err, re.MULTILINE), err
    else:
        assert err.startswith("supertwist: error: ") and err.count("\n") == 1, err
    for w in words:
        assert w.format(**places) in err, (w, err)
    assert snapshot(tmp_path) == before
