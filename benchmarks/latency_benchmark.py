"""``make bench`` (f): ``supertwist latency panda-enc16``, idle and loaded, and its options.

Runs, one after the other (each a process of its own):

* ``supertwist latency panda-enc16 --calls N`` (the machine as it is: "idle");
* the same with ``--load 2`` (two load processes: matrix products and a 64 MiB memory sweep,
  supertwist.latency.load_worker);
* the same with ``--fifo 50`` (SCHED_FIFO, when permitted);
* N/10 calls with ``--gc default``, ``--gc freeze``, ``--gc disable``, ``--cpu 1``,
  ``--fifo 50`` (when permitted) and ``--pacing spin``;

and writes the section between the ``latency-benchmark`` markers of docs/benchmarks.md (appended
when absent): the two printed tables as they are, and a table of the variants.

    .venv/bin/python benchmarks/latency_benchmark.py [--calls N] [--from DIR] [--no-write]

``--from DIR`` formats the outputs of an earlier run (DIR/<name>.txt and DIR/<name>.json, as
this script writes them into a temporary folder) instead of measuring.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
SUPERTWIST = Path(sys.executable).parent / "supertwist"
START, END = "<!-- latency-benchmark:start -->", "<!-- latency-benchmark:end -->"
#: name -> (extra flags, the fraction of --calls)
RUNS: dict[str, tuple[list[str], float]] = {
    "idle": ([], 1.0),
    "loaded": (["--load", "2"], 1.0),
    "fifo_full": (["--fifo", "50"], 1.0),
    "gc_default": (["--gc", "default"], 0.1),
    "gc_freeze": (["--gc", "freeze"], 0.1),
    "gc_disable": (["--gc", "disable"], 0.1),
    "cpu1": (["--cpu", "1"], 0.1),
    "fifo": (["--fifo", "50"], 0.1),
    "spin": (["--pacing", "spin"], 0.1),
}
LABELS = {
    "gc_default": "gc as is",
    "gc_freeze": "gc frozen after warm-up (the default)",
    "gc_disable": "gc disabled after warm-up",
    "cpu1": "pinned to CPU 1 (`--cpu 1`)",
    "fifo": "SCHED_FIFO 50 (`--fifo 50`)",
    "spin": "busy-wait pacing (`--pacing spin`)",
}


def measure(calls: int, out: Path) -> None:
    for name, (flags, frac) in RUNS.items():
        n = max(1000, int(calls * frac))
        cmd = [str(SUPERTWIST), "latency", "panda-enc16", "--calls", str(n), *flags]
        cmd += ["--json", str(out / f"{name}.json")]
        print(" ".join(cmd[1:]), file=sys.stderr)
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        (out / f"{name}.txt").write_text(proc.stdout + proc.stderr)


def section(d: Path) -> str:
    def load(name: str) -> dict[str, Any] | None:
        p = d / f"{name}.json"
        return json.loads(p.read_text()) if p.is_file() else None

    lines = [START, "## (h) a 1 kHz loop: `supertwist latency`", ""]
    lines += [
        "Each `update` of panda-enc16's controller, paced at its 1 kHz period and timed call by",
        "call (docs/robot_stack.md, *Real time*, says what the numbers mean). The machine was",
        "shared with other work while this ran: its load averages, printed in each table, are",
        "part of the result. Goals on a 2-core machine, idle, gc frozen: p99.9 < 50 us and",
        "max < 500 us.",
        "",
    ]
    names = [*RUNS, "idle2"]
    las = [x for n in names if (r := load(n)) for x in (r["loadavg_start"][0], r["loadavg_end"][0])]
    if las:
        lines += [
            f"The 1-minute load average over these runs went from {min(las):.2f} to "
            f"{max(las):.2f} on {load('idle')['ncpu'] if load('idle') else '?'} CPUs: the "
            "machine was never idle: the goals' idle case was not available, and the first "
            "table is the machine as it was.",
            "",
        ]
    full = (
        ("idle", "The machine as it was", ""),
        ("idle2", "The machine as it was, a second run later", ""),
        ("loaded", "Loaded: `--load 2`", " --load 2"),
        ("fifo_full", "Under SCHED_FIFO: `--fifo 50`", " --fifo 50"),
    )
    for name, title, flags in full:
        rep = load(name)
        if rep is None:
            continue
        u = rep["update_us"]
        met = u["p99.9"] < 50 and u["max"] < 500
        cmd = f"supertwist latency panda-enc16 --calls {rep['calls']}{flags}"
        lines += [f"### {title}", "", f"`{cmd}`:", "", "```text"]
        lines += (d / f"{name}.txt").read_text().rstrip("\n").splitlines()
        lines += ["```", ""]
        verdict = "met" if met else "**not met**"
        lines += [
            f"Goals (p99.9 < 50 us, max < 500 us): {verdict} (p99.9 {u['p99.9']:.1f} us, "
            f"max {u['max']:.1f} us).",
            "",
        ]
    rows = [(k, load(k)) for k in LABELS]
    if any(r for _, r in rows):
        lines += ["### The options, each a shorter run of its own", ""]
        lines += [
            "Each row is `supertwist latency panda-enc16 --calls N` with the option named (gc",
            "frozen unless named), in a process of its own, one after the other.",
            "",
        ]
        lines += [
            "| run | calls | update p50 / p99 / p99.9 / max [us] | wake-up lateness p99 [us] "
            "| overruns | gc runs (gen 0/1/2) | load average before -> after |",
            "|---|---|---|---|---|---|---|",
        ]
        for k, r in rows:
            if r is None:
                txt = (d / f"{k}.txt").read_text().strip() if (d / f"{k}.txt").is_file() else ""
                lines.append(f"| {LABELS[k]} | - | not measured: {txt[-120:]} | | | | |")
                continue
            u, lt = r["update_us"], r["late_us"]
            p = " / ".join(f"{u[x]:.1f}" for x in ("p50", "p99", "p99.9", "max"))
            la = f"{r['loadavg_start'][0]:.2f} -> {r['loadavg_end'][0]:.2f}"
            gcr = "/".join(str(x) for x in r["gc_runs"])
            lines.append(
                f"| {LABELS[k]} | {r['calls']} | {p} | {lt['p99']:.1f} | {r['overruns']} "
                f"| {gcr} | {la} |"
            )
        lines.append("")
    lines += [END, ""]
    return "\n".join(lines)


def write_section(text: str) -> Path:
    from report import write_marked

    return write_marked(ROOT / "docs" / "benchmarks.md", START, END, text)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=1_000_000)
    ap.add_argument("--from", dest="src", type=Path, help="format an earlier run's outputs")
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    if args.src is not None:
        text = section(args.src)
    else:
        with tempfile.TemporaryDirectory() as tmp:
            measure(args.calls, Path(tmp))
            text = section(Path(tmp))
    print(text)
    if not args.no_write:
        write_section(text)


if __name__ == "__main__":
    main()
