"""Running the sweep's tasks: an embedded Dask ``LocalCluster``, an existing cluster, or inline.

* default: a ``distributed.LocalCluster`` of worker processes, one per core (``workers``
  to choose), one thread each, bound to 127.0.0.1 with no dashboard. Its workers are spawned
  processes: a script that calls :func:`~supertwist.sweep` must do so under
  ``if __name__ == "__main__":`` (the ``supertwist`` command does);
* ``scheduler="tcp://HOST:PORT"``: an existing cluster, used as it is (its workers must be able
  to import ``supertwist``);
* ``workers=0`` (and no scheduler): every task inline in this process, no Dask (tests, debugging).

Each task is a chunk of draws. Results stream back as tasks finish (``as_completed``); each is
handed to ``on_rows`` (which writes its Parquet part) before the next is awaited. A worker lost
mid-run costs its chunk only: the scheduler reruns it on another worker; a task that raises is
retried ``retries`` times.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

from ..errors import ConfigError, SupertwistError
from .task import WorkItem, run_chunk

__all__ = ["chunked", "cluster_client", "run_tasks"]

Rows = list[dict[str, Any]]


def chunked(items: Sequence[WorkItem], size: int) -> list[list[WorkItem]]:
    """``items`` in consecutive chunks of ``size`` (the last one shorter)."""
    size = max(1, int(size))
    return [list(items[i : i + size]) for i in range(0, len(items), size)]


def _require_distributed() -> Any:
    try:
        import distributed
    except ImportError:  # pragma: no cover - the extra is installed by make test
        raise ConfigError(
            "sweeps need dask, distributed and pyarrow: pip install 'supertwist[sweep]'"
        ) from None
    return distributed


def _worker_config() -> dict[str, Any]:
    """Dask settings of the embedded cluster's workers, for CPU-bound tasks of a few MB.

    * no statistical profiler: by default it samples the task thread's stack every 10 ms,
      taking the GIL from the run (a run is about 4 % slower with it);
    * a quieter event loop: its health tick every 2 s instead of 20 ms, the memory monitor
      every 2 s instead of 100 ms, the system monitor every 10 s instead of 0.5 s. Each wake-up
      takes the GIL from the task thread; at the defaults a run in the task thread costs 15 %
      more than the same run in the worker's own thread, with these settings the same;
    * no ``MALLOC_TRIM_THRESHOLD_=65536`` in the workers' environment: it hands freed memory
      back to the system at once, which also turns off glibc's adaptive mmap threshold, so
      every buffer of a run over 128 KiB (the recorded signals, the trajectory blocks) is a
      fresh mmap with its page faults (a run is 4-5 % slower with it).

    Each measured by A/B in a 1-worker LocalCluster, alternating clusters with and without the
    setting. An existing cluster (``scheduler``) is used as it is.
    """
    import dask

    env = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}) or {})
    env.pop("MALLOC_TRIM_THRESHOLD_", None)
    return {
        "distributed.nanny.pre-spawn-environ": env,
        "distributed.worker.profile.enabled": False,
        "distributed.admin.tick.interval": "2s",
        "distributed.worker.memory.monitor-interval": "2s",
        "distributed.admin.system-monitor.interval": "10s",
    }


@contextmanager
def cluster_client(
    scheduler: str | None, workers: int | None, timeout: float = 120.0
) -> Iterator[tuple[Any, int]]:
    """A ``distributed.Client`` and its number of worker threads.

    Args:
        scheduler: address of an existing scheduler, or None for an embedded LocalCluster.
        workers: LocalCluster worker processes (default ``os.cpu_count()``).
        timeout: how long to wait for the first worker [s].
    """
    distributed = _require_distributed()
    import dask

    cluster = None
    if scheduler is None:
        with dask.config.set(_worker_config()):
            cluster = distributed.LocalCluster(
                n_workers=max(1, int(workers or os.cpu_count() or 1)),
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
                silence_logs=logging.ERROR,
            )
        client = distributed.Client(cluster)
    else:
        client = distributed.Client(scheduler, timeout=f"{timeout}s")
    try:
        client.wait_for_workers(1, timeout=timeout)
        yield client, max(1, sum(client.nthreads().values()))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run_tasks(
    base: dict[str, Any],
    label: str,
    chunks: list[list[WorkItem]],
    on_rows: Callable[[Rows], None],
    *,
    client: Any = None,
    retries: int = 2,
) -> None:
    """Run every chunk, calling ``on_rows`` with each one's rows as it finishes.

    Args:
        base: the resolved base configuration (sent to the workers as plain data).
        label: the scenario label (for messages).
        chunks: the work, one task per chunk.
        on_rows: called in this process with each finished task's rows.
        client: a ``distributed.Client``; None runs the chunks inline, one after the other.
        retries: reruns of a task that raised.

    Raises:
        SupertwistError: some tasks failed after their retries (the others are saved).
    """
    if client is None:
        for chunk in chunks:
            on_rows(run_chunk(base, label, chunk))
        return
    distributed = _require_distributed()
    futures = [
        client.submit(run_chunk, base, label, chunk, retries=retries, pure=False)
        for chunk in chunks
    ]
    failed: list[str] = []
    try:
        for fut in distributed.as_completed(futures):
            try:
                rows = fut.result()
            except Exception as exc:  # lost too many workers, or the task raised each time
                failed.append(f"{type(exc).__name__}: {exc}")
                continue
            on_rows(rows)
            fut.release()
    finally:
        for fut in futures:
            fut.cancel()
    if failed:
        raise SupertwistError(
            f"{len(failed)} of {len(chunks)} tasks failed ({failed[0]}); the finished ones "
            "are saved: rerun the same command to resume"
        )
