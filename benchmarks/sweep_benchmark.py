"""``make bench`` (sweep part): throughput of a 200-draw panda sweep on 1 and 2 Dask workers.

This host's speed drifts by up to 20 % within a minute, so a reference timed a minute away from
the sweep says as much about the host as about the sweep. The benchmark therefore interleaves
everything it compares, seconds apart:

* two embedded LocalClusters stay up (the ones ``st.sweep`` starts,
  :func:`supertwist.sweeps.execute.cluster_client`): one with 1 worker process, one with 2;
* the 200-draw sweep is grown in rounds of 50 draws into one output directory per cluster:
  round ``r`` reruns ``st.sweep`` with ``draws = 50 r``, and the resume computes draws
  ``50 (r - 1) .. 50 r - 1`` only, in tasks of 5 draws (10 a round, 5 per worker of 2: both
  workers stay busy to the round's end). After the last round each directory holds the whole
  200-draw sweep;
* before, between and after the segments, the reference: the median of 3 warm ``simulate``
  runs of the nominal ``panda`` scenario in a plain spawned Python process (no Dask in it),
  timed while the workers are idle.

Per segment, the steady throughput [runs/s] comes from the Parquet parts' times (a part is
written as its task's result arrives): the rows of the parts after the first ``k`` (one per
worker: the first task of each worker carries its start) over the time from the ``k``-th part
to the last one. With ``k`` workers finishing a chunk every ``T``, that is ``k chunk / T``
exactly; counting from the first part alone would overstate 2 workers by one chunk in the
span, and a round whose tasks do not split evenly between the workers would leave one idle at
its end.

Reported per round and as the median over rounds:

* the per-worker throughput against one ``simulate``: ``runs/s per worker x t_simulate``, with
  the reference just before and just after the segment (goal >= 0.9: the sweep's per-draw
  overhead, rebuild + metrics + transport + the Dask worker, under 10 %);
* the parallel efficiency ``runs/s (2) / (2 runs/s (1))`` of the two adjacent segments
  (goal >= 0.85).

It writes the section between the ``sweep-benchmark`` markers of docs/benchmarks.md (appended
when absent) and prints the numbers.

    .venv/bin/python benchmarks/sweep_benchmark.py [--draws 200] [--rounds 4] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import statistics
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from contextlib import ExitStack
from pathlib import Path
from typing import Any

import supertwist as st

ROOT = Path(__file__).resolve().parents[1]
VARY = ["plant.mass_scale.*=0.7:1.3", "plant.payload=0:2"]
CHUNK = 5
START, END = "<!-- sweep-benchmark:start -->", "<!-- sweep-benchmark:end -->"
_SCENARIO: list[Any] = []


def single_simulate(reps: int = 3) -> float:
    """Median wall time of ``reps`` warm ``simulate`` runs of the panda scenario [s]."""
    if not _SCENARIO:
        _SCENARIO.append(st.load_scenario("panda"))
        st.simulate(_SCENARIO[0])  # compile
    sc = _SCENARIO[0]
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        st.simulate(sc, controller=sc.make_controller("ntstc"))
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def steady(parts: list[Path], k: int) -> float:
    """Runs/s of ``k`` workers from their Parquet parts (see the module docstring)."""
    import pyarrow.parquet as pq

    parts = sorted(parts, key=lambda p: p.stat().st_mtime)
    if len(parts) <= k:
        return float("nan")
    rows = sum(pq.read_metadata(p).num_rows for p in parts[k:])
    span = parts[-1].stat().st_mtime - parts[k - 1].stat().st_mtime
    return rows / span if span > 0 else float("nan")


def segment(out: Path, draws: int, address: str, k: int) -> dict[str, Any]:
    """Grow the sweep in ``out`` to ``draws`` on the cluster at ``address`` (``k`` workers)."""
    before = set((out / "parts").glob("part-*.parquet"))
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    res = st.sweep("panda", draws, VARY, ["ntstc"], seed=0, out=out, scheduler=address,
                   chunk=CHUNK, figures=False, progress=False)  # fmt: skip
    wall = time.perf_counter() - t0
    new = [p for p in (out / "parts").glob("part-*.parquet") if p not in before]
    return {
        "workers": k,
        "draws": draws,
        "computed": res.computed,
        "tasks": len(new),
        "wall_s": wall,
        "steady_runs_per_s": steady(new, k),
        "ok": res.table.column("status").to_pylist().count("ok"),
        "load_average_1min": load,
    }


def measure(draws: int, rounds: int) -> dict[str, Any]:
    """The interleaved rounds (see the module docstring)."""
    from supertwist.sweeps.execute import cluster_client

    step = -(-draws // rounds)
    refs: list[float] = []
    segs: list[dict[str, Any]] = []
    with ExitStack() as stack, tempfile.TemporaryDirectory() as tmp:
        pool = stack.enter_context(
            ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"))
        )
        pool.submit(single_simulate, 1).result()  # spawn the process, compile the kernels
        t0 = time.perf_counter()
        clusters = {k: stack.enter_context(cluster_client(None, k))[0] for k in (1, 2)}
        start_s = time.perf_counter() - t0
        for k, client in clusters.items():  # every worker compiles the kernels, then a task each
            client.run(single_simulate, 1)
            segment(Path(tmp) / f"warm{k}", k * CHUNK, client.scheduler.address, k)
        for r in range(1, rounds + 1):
            for k, client in clusters.items():
                refs.append(pool.submit(single_simulate).result())
                n = min(draws, r * step)
                segs.append(segment(Path(tmp) / f"w{k}", n, client.scheduler.address, k))
        refs.append(pool.submit(single_simulate).result())
    for i, s in enumerate(segs):  # the references just before and just after the segment
        s["t_simulate_s"] = (refs[i] + refs[i + 1]) / 2
        s["per_worker"] = s["steady_runs_per_s"] / s["workers"] * s["t_simulate_s"]
    one = [s for s in segs if s["workers"] == 1]
    two = [s for s in segs if s["workers"] == 2]
    eff = [
        b["steady_runs_per_s"] / (2 * a["steady_runs_per_s"]) for a, b in zip(one, two, strict=True)
    ]
    return {
        "cpus": os.cpu_count(),
        "draws": draws,
        "rounds": rounds,
        "chunk": CHUNK,
        "cluster_start_s": start_s,
        "references_s": refs,
        "segments": segs,
        "per_worker_1": statistics.median(s["per_worker"] for s in one),
        "per_worker_2": statistics.median(s["per_worker"] for s in two),
        "efficiency": statistics.median(eff),
        "efficiency_rounds": eff,
        "ok": [one[-1]["ok"], two[-1]["ok"]],
    }


def _range(xs: list[float]) -> str:
    return f"{min(xs):.2f}-{max(xs):.2f}"


def section(m: dict[str, Any]) -> str:
    """The docs/benchmarks.md section."""
    one = [s for s in m["segments"] if s["workers"] == 1]
    two = [s for s in m["segments"] if s["workers"] == 2]
    p1, p2, eff = m["per_worker_1"], m["per_worker_2"], m["efficiency"]
    lines = [
        START,
        "## (e) Monte Carlo sweeps on Dask",
        "",
        f"`benchmarks/sweep_benchmark.py`: a {m['draws']}-draw sweep of the `panda` scenario "
        "(`--vary 'plant.mass_scale.*=0.7:1.3' --vary plant.payload=0:2`, controller `ntstc`, "
        "5 s runs at 1 kHz) on the embedded LocalCluster, one process per worker, once on 1 "
        "worker and once on 2. This host drifts by up to 20 % within a minute, so the "
        f"benchmark interleaves what it compares: each sweep is grown in {m['rounds']} rounds "
        "(rerunning `st.sweep` with more draws into the same directory: the resume computes "
        f"the new draws only, in tasks of {m['chunk']} draws), the 1- and 2-worker rounds "
        "alternate, and one `simulate` of the "
        "nominal scenario (the median of 3 warm runs, in a plain spawned process, the workers "
        "idle) is timed before, between and after them. Steady throughput of a round: the "
        "runs of its Parquet parts after each worker's first, over the time from that part to "
        f"the last. {m['cpus']} cores, shared with other jobs.",
        "",
        "| round | draws | runs/s, 1 worker | runs/s, 2 workers | one simulate [ms] | "
        "per worker (1) | per worker (2) | efficiency | load average |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for i, (a, b) in enumerate(zip(one, two, strict=True)):
        lines.append(
            f"| {i + 1} | {a['draws'] - a['computed']}-{a['draws'] - 1} | "
            f"{a['steady_runs_per_s']:.2f} | {b['steady_runs_per_s']:.2f} | "
            f"{a['t_simulate_s'] * 1e3:.0f} | {a['per_worker']:.2f} | {b['per_worker']:.2f} | "
            f"{m['efficiency_rounds'][i]:.2f} | {a['load_average_1min']:.1f} |"
        )
    lines += [
        "",
        "| measure (median over the rounds, and range) | value | goal | met |",
        "|---|---|---|---|",
        f"| per-worker throughput x one simulate, 1 worker | {p1:.2f} "
        f"({_range([s['per_worker'] for s in one])}) | >= 0.9 | {'yes' if p1 >= 0.9 else 'no'} |",
        f"| per-worker throughput x one simulate, 2 workers | {p2:.2f} "
        f"({_range([s['per_worker'] for s in two])}) | >= 0.9 | {'yes' if p2 >= 0.9 else 'no'} |",
        f"| parallel efficiency, runs/s (2) / (2 x runs/s (1)) | {eff:.2f} "
        f"({_range(m['efficiency_rounds'])}) | >= 0.85 | {'yes' if eff >= 0.85 else 'no'} |",
        "",
        f"Both sweeps ended with {m['ok'][0]} and {m['ok'][1]} of {m['draws']} draws `ok`. "
        f"Starting the two clusters took {m['cluster_start_s']:.1f} s; each worker process "
        "also compiles the kernels once (a few seconds, in a warm-up sweep before the rounds, "
        "not counted). The per-worker ratio is the sweep's whole per-draw cost against a bare "
        "`simulate`: rebuilding the draw's scenario from its configuration, the metrics, the "
        "transport to this process and the Dask worker's own event loop.",
        END,
    ]
    return "\n".join(lines) + "\n"


def write_section(text: str) -> Path:
    """Replace (or append) the marked section of docs/benchmarks.md."""
    from report import write_marked

    return write_marked(ROOT / "docs" / "benchmarks.md", START, END, text)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    m = measure(args.draws, args.rounds)
    print(json.dumps(m, indent=1))
    if args.json:
        args.json.write_text(json.dumps(m, indent=1) + "\n")
    print(f"wrote {write_section(section(m))}")


if __name__ == "__main__":
    main()
