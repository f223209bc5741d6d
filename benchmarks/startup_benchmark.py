"""``make bench`` (start-up part): what a new process costs before its first control period.

Each figure is the wall time of whole processes, so it includes the interpreter, the imports and
numba's compilation as a user meets them:

* ``import``: ``python -c "import supertwist"``, against ``python -c "pass"`` (the interpreter
  alone), median of several runs;
* a **cold** process to its first update: a fresh ``NUMBA_CACHE_DIR`` (nothing compiled on
  disk), ``import supertwist``, ``load_scenario("panda")``, ``reset``, one ``update``; then a
  **warm** process, the same steps with the cache directory the cold one left (a user's second
  run). The child reports where its time went (import, scenario and controller, reset, first
  update) and the latency of the first ``update`` after a second ``reset`` and of the steady
  updates that follow;
* a 16-draw panda sweep (``supertwist sweep panda --draws 16``), end to end, on 1 and on 2
  workers of an embedded LocalCluster, each run twice, alternating, with the warm cache.

It writes the section between the ``startup-benchmark`` markers of docs/benchmarks.md (appended
when absent) and prints the numbers; it measures whatever the code does (it changes nothing).

    .venv/bin/python benchmarks/startup_benchmark.py [--reps 7] [--sweeps 2] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
START, END = "<!-- startup-benchmark:start -->", "<!-- startup-benchmark:end -->"
SWEEP_VARY = ["plant.mass_scale.*=0.7:1.3", "plant.payload=0:2"]

#: the child process: times each step, prints one JSON line
CHILD = r"""
import json, time
t0 = time.perf_counter()
import numpy as np
import supertwist as st
t1 = time.perf_counter()
sc = st.load_scenario("panda")
ctrl = sc.controller
t2 = time.perf_counter()
qd, vd, ad = sc.trajectory(0.0)
ctrl.reset(0.0, sc.q0)
t3 = time.perf_counter()
dt = sc.control_period
ctrl.update(dt, sc.q0, *sc.trajectory(dt))
t4 = time.perf_counter()
ctrl.reset(0.0, sc.q0)
a = time.perf_counter()
ctrl.update(dt, sc.q0, *sc.trajectory(dt))
first_after_reset = time.perf_counter() - a
steady = []
for k in range(2, 502):
    t = k * dt
    q = sc.q0
    ref = sc.trajectory(t)
    a = time.perf_counter()
    ctrl.update(t, q, *ref)
    steady.append(time.perf_counter() - a)
print(json.dumps({
    "import_s": t1 - t0, "scenario_s": t2 - t1, "reset_s": t3 - t2, "first_update_s": t4 - t3,
    "to_first_update_s": t4 - t0, "first_after_reset_s": first_after_reset,
    "steady_update_s": float(np.median(steady)),
}))
"""


def _wall(
    cmd: list[str], env: dict[str, str] | None = None, cwd: Path | None = None
) -> tuple[float, str]:
    t = time.perf_counter()
    out = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True, check=True)
    return time.perf_counter() - t, out.stdout


def import_time(reps: int) -> dict[str, float]:
    py = [sys.executable, "-c"]
    bare, imp = [], []
    for _ in range(reps):  # interleaved
        bare.append(_wall([*py, "pass"])[0])
        imp.append(_wall([*py, "import supertwist"])[0])
    return {
        "python_s": statistics.median(bare),
        "import_s": statistics.median(imp),
        "import_min_s": min(imp),
        "import_max_s": max(imp),
    }


def first_update(cache: Path) -> dict[str, Any]:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    wall, out = _wall([sys.executable, "-c", CHILD], env=env)
    return {"process_s": wall, **json.loads(out.strip().splitlines()[-1])}


def sweep_wall(workers: int, cache: Path, out: Path) -> float:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    exe = Path(sys.executable).with_name("supertwist")
    cmd = [str(exe), "sweep", "panda", "--draws", "16", "--workers", str(workers),
           "--out", str(out), "--no-figures", "--quiet"]  # fmt: skip
    for v in SWEEP_VARY:
        cmd += ["--vary", v]
    return _wall(cmd, env=env)[0]


def measure(reps: int, sweeps: int) -> dict[str, Any]:
    load0 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="st-startup-") as tmp:
        cache = Path(tmp) / "numba-cache"
        cache.mkdir()
        cold = first_update(cache)
        warm = [first_update(cache) for _ in range(2)]
        imp = import_time(reps)
        runs: dict[int, list[float]] = {1: [], 2: []}
        for r in range(sweeps):
            for k in (1, 2):
                runs[k].append(sweep_wall(k, cache, Path(tmp) / f"sweep-{k}-{r}"))
    load = [load0, os.getloadavg()[0]]
    return {"import": imp, "cold": cold, "warm": warm, "sweep": runs, "reps": reps, "load": load}


def _ms(x: float) -> str:
    return f"{1e3 * x:.0f} ms" if x >= 0.01 else f"{1e3 * x:.2f} ms"


def section(m: dict[str, Any]) -> str:
    """The docs/benchmarks.md section."""
    imp, cold, warm = m["import"], m["cold"], m["warm"][-1]
    s1, s2 = m["sweep"][1], m["sweep"][2]
    goals = [
        ("`python -c \"import supertwist\"`", _ms(imp["import_s"]), "< 1 s", imp["import_s"] < 1),
        ("warm process to its first `update`", _ms(warm["process_s"]), "< 2 s",
         warm["process_s"] < 2),
        ("first `update` after `reset` (warm)", _ms(warm["first_after_reset_s"]), "< 1 ms",
         warm["first_after_reset_s"] < 1e-3),
        ("16-draw sweep, 2 workers vs 1", f"{min(s2):.1f} s vs {min(s1):.1f} s", "faster on 2",
         min(s2) < min(s1)),
    ]  # fmt: skip
    L = [
        START,
        "## (g) start-up: import, first update, a small sweep",
        "",
        "Whole processes timed from outside (`benchmarks/startup_benchmark.py`, run by",
        "`make bench`): the interpreter, the imports and numba's compilation as a user meets",
        "them. *Cold*: a fresh `NUMBA_CACHE_DIR`; *warm*: the cache the cold process left. The",
        "child process loads the `panda` scenario, takes `sc.controller`, calls `reset` and one",
        "`update`, then `reset` again and 500 more updates. Host load average (1 min) at the",
        f"start and the end: {m['load'][0]:.1f} and {m['load'][1]:.1f}, on {os.cpu_count()} cores",
        "(other jobs share the host: whole-process times scale with it).",
        "",
        "| goal | measured | target | met |",
        "|---|---|---|---|",
        *[f"| {a} | {b} | {c} | {'yes' if ok else '**no**'} |" for a, b, c, ok in goals],
        "",
        "| process | whole process | import | scenario + controller | reset | first update |"
        " first update after a second reset | steady update |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for label, r in [("cold", cold), *[(f"warm {i + 1}", w) for i, w in enumerate(m["warm"])]]:
        L.append(
            f"| {label} | {_ms(r['process_s'])} | {_ms(r['import_s'])} | {_ms(r['scenario_s'])} "
            f"| {_ms(r['reset_s'])} | {_ms(r['first_update_s'])} | "
            f"{_ms(r['first_after_reset_s'])} | {_ms(r['steady_update_s'])} |"
        )
    L += [
        "",
        f"`import supertwist`: median {_ms(imp['import_s'])} over {m['reps']} runs "
        f"({_ms(imp['import_min_s'])} to {_ms(imp['import_max_s'])}), of which the interpreter "
        f"alone (`python -c pass`) takes {_ms(imp['python_s'])}.",
        "",
        "16-draw panda sweep end to end (`supertwist sweep panda --draws 16 --vary "
        + " --vary ".join(SWEEP_VARY)
        + " --workers K --no-figures`), warm cache, runs alternating:",
        "",
        "| workers | runs [s] | best [s] |",
        "|---|---|---|",
        f"| 1 | {', '.join(f'{x:.1f}' for x in s1)} | {min(s1):.1f} |",
        f"| 2 | {', '.join(f'{x:.1f}' for x in s2)} | {min(s2):.1f} |",
        END,
    ]
    return "\n".join(L) + "\n"


def write_section(text: str) -> Path:
    """Replace (or append) the marked section of docs/benchmarks.md."""
    from report import write_marked  # benchmarks/ (the script's folder), parent only

    return write_marked(ROOT / "docs" / "benchmarks.md", START, END, text)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--sweeps", type=int, default=2)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    m = measure(args.reps, args.sweeps)
    if args.json is not None:
        args.json.write_text(json.dumps(m, indent=1) + "\n")
    text = section(m)
    print(text)
    print(f"wrote {write_section(text)}")


if __name__ == "__main__":
    main()
