"""Sweeps on real Dask clusters: a killed sweep resumes; a lost worker costs only its chunk.

The killed sweep's directory is then damaged before the resume: one part rewritten with other
values, one truncated, and ``sweep.json`` deleted. A rerun with another seed is refused (the
parts carry the sweep's identity), the rerun with the same arguments recomputes the two damaged
parts' runs only, and its table equals the clean inline run's.

Both start real processes on 127.0.0.1 (free ports) and clean them up: ``supertwist sweep`` in
its own process group (with its embedded LocalCluster), and for the cluster test a
``dask scheduler`` with two ``dask worker`` processes. Timeouts are generous: workers compile
the kernels on their first task.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

import supertwist as st

pytest.importorskip("distributed")
pq = pytest.importorskip("pyarrow.parquet")

SRC = Path(st.__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
ARGS = ["paper", "--draws", "20", "--seed", "5", "--controllers", "ntstc,stc-linear",
        "--vary", "plant.mass_scale.*=0.8:1.2", "--vary", "initial.q0_offset=-0.02:0.02",
        "--vary", "sensor.noise_std=0:1e-5", "--set", "duration=0.3", "--chunk", "1",
        "--no-figures", "--quiet"]  # fmt: skip
VARY = ["plant.mass_scale.*=0.8:1.2", "initial.q0_offset=-0.02:0.02", "sensor.noise_std=0:1e-5"]
TIMEOUT = 600.0


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(SRC), *filter(None, [env.get("PYTHONPATH")])])
    return env


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _start(cmd: list[str], log: Path) -> subprocess.Popen[bytes]:
    with open(log, "wb") as f:
        return subprocess.Popen(cmd, env=_env(), stdout=f, stderr=subprocess.STDOUT,
                                start_new_session=True)  # fmt: skip


def _stop(p: subprocess.Popen[bytes]) -> None:
    if p.poll() is None:
        os.killpg(p.pid, signal.SIGKILL)
    p.wait(timeout=60)


def _sweep_cmd(out: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "supertwist.cli", "sweep", *ARGS, "--out", str(out), *extra]


def _parts(out: Path) -> list[Path]:
    return sorted((out / "parts").glob("part-*.parquet"))


def _wait(cond, what: str, proc: subprocess.Popen[bytes] | None = None) -> None:
    t0 = time.monotonic()
    while not cond():
        if proc is not None and proc.poll() is not None:
            pytest.fail(f"process ended (rc {proc.returncode}) before {what}")
        if time.monotonic() - t0 > TIMEOUT:
            pytest.fail(f"timed out waiting for {what}")
        time.sleep(0.02)


def _table(out: Path):
    return pq.read_table(out / "draws.parquet").drop(["wall_time_s"])


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The same sweep computed inline in this process (no Dask)."""
    out = tmp_path_factory.mktemp("reference")
    st.sweep("paper", 20, VARY, ["ntstc", "stc-linear"], seed=5, out=out,
             overrides=["duration=0.3"], workers=0, figures=False, progress=False)  # fmt: skip
    return _table(out)


def _damage(out: Path) -> tuple[list[Path], int]:
    """Rewrite the first part with other values, truncate the second; the rows left good."""
    import pyarrow as pa

    first, second = _parts(out)[:2]
    t = pq.read_table(first)
    col = t.column_names.index("rms_worst")
    t = t.set_column(col, "rms_worst", pa.array([0.0] * t.num_rows))
    pq.write_table(t.replace_schema_metadata(pq.read_table(first).schema.metadata), first)
    second.write_bytes(second.read_bytes()[:-100])
    good = sum(pq.read_table(f).num_rows for f in _parts(out)[2:])
    return [first, second], good


def test_killed_sweep_resumes_without_computing_a_draw_twice(tmp_path, reference):
    out = tmp_path / "sweep"
    p = _start(_sweep_cmd(out, "--workers", "1"), tmp_path / "first.log")
    try:
        _wait(lambda: len(_parts(out)) >= 4, "four finished tasks", p)
    finally:
        _stop(p)  # a crash: the CLI and its LocalCluster workers are killed at once
    before = len(_parts(out))
    assert not (out / "draws.parquet").exists() and before < 20, "killed too late"
    damaged, rows_good = _damage(out)
    (out / "sweep.json").unlink()
    snap = {f.name: f.read_bytes() for f in _parts(out)}
    with pytest.raises(st.ConfigError, match="its --seed is 5, this sweep's 6"):
        st.sweep("paper", 20, VARY, ["ntstc", "stc-linear"], seed=6, out=out,
                 overrides=["duration=0.3"], workers=0, figures=False, progress=False)  # fmt: skip
    assert {f.name: f.read_bytes() for f in _parts(out)} == snap  # nothing mixed, nothing moved
    assert not (out / "sweep.json").exists()
    r = subprocess.run(_sweep_cmd(out, "--workers", "2"), env=_env(), capture_output=True,
                       text=True, timeout=TIMEOUT)  # fmt: skip
    assert r.returncode == 0, r.stderr[-2000:]
    assert f"computed {40 - rows_good} runs" in r.stdout
    for f in damaged:
        assert f"{f} rejected: its bytes do not match its checksum" in r.stderr
        assert (out / "rejected" / f.name).is_file() and not f.exists()
    parts = [pq.read_table(f) for f in _parts(out)]
    pairs = [
        pair
        for t in parts
        for pair in zip(
            t.column("draw").to_pylist(), t.column("controller").to_pylist(), strict=True
        )
    ]
    assert len(pairs) == len(set(pairs)) == 40  # no (draw, controller) computed twice
    assert _table(out).equals(reference)


def test_sweep_on_a_real_cluster_survives_a_lost_worker(tmp_path, reference):
    dask = BIN / "dask"
    if not dask.exists():
        pytest.fail(f"{dask} missing: install the sweep extra (make test does)")
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    procs = [_start([str(dask), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                     "--no-dashboard"], tmp_path / "scheduler.log")]  # fmt: skip
    try:
        for i in range(2):
            procs.append(_start([str(dask), "worker", addr, "--nthreads", "1", "--no-nanny",
                                 "--host", "127.0.0.1", "--no-dashboard"],
                                tmp_path / f"worker{i}.log"))  # fmt: skip
        out = tmp_path / "sweep"
        sweep = _start(
            _sweep_cmd(out, "--scheduler", addr, "--scheduler-timeout", "120"),
            tmp_path / "sweep.log",
        )  # (the workers may still be starting)
        procs.append(sweep)
        _wait(lambda: len(_parts(out)) >= 1, "the first finished task", sweep)
        _stop(procs[1])  # one worker lost mid-run
        assert sweep.wait(timeout=TIMEOUT) == 0, (tmp_path / "sweep.log").read_text()[-3000:]
        assert len(_parts(out)) == 20
        assert _table(out).equals(reference)
    finally:
        for p in reversed(procs):
            _stop(p)


def test_embedded_cluster_workers_run_without_profiler_or_malloc_trim():
    """The LocalCluster's workers: no stack sampler, no malloc trim, a quiet event loop."""
    import dask

    from supertwist.sweeps.execute import cluster_client

    with cluster_client(None, 1) as (client, nthreads):
        profile = list(client.run(dask.config.get, "distributed.worker.profile.enabled").values())
        trim = list(client.run(os.getenv, "MALLOC_TRIM_THRESHOLD_").values())
        omp = list(client.run(os.getenv, "OMP_NUM_THREADS").values())
        tick = list(client.run(dask.config.get, "distributed.admin.tick.interval").values())
    assert nthreads == 1
    assert profile == [False] and trim == [None] and omp == ["1"] and tick == ["2s"]
    assert dask.config.get("distributed.worker.profile.enabled")  # this process: unchanged
