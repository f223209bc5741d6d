"""Running the sweep's tasks: an embedded Dask ``LocalCluster``, an existing cluster, or inline.

* default: a ``distributed.LocalCluster`` of worker processes, one per core (``workers``
  to choose), one thread each, bound to 127.0.0.1 with no dashboard. Its workers are spawned
  processes: a script that calls :func:`~supertwist.sweep` must do so under
  ``if __name__ == "__main__":`` (the ``supertwist`` command does);
* ``scheduler="tcp://HOST:PORT"``: an existing cluster, used as it is (its workers must be able
  to import ``supertwist``). The connection has a deadline (``scheduler_timeout``, 5 s by
  default): the address is probed first (:func:`probe_scheduler`: nothing listening, an HTTP
  server or a silent peer is named in the error), and a cluster without workers after the
  deadline is reported, not waited on;
* ``workers=0`` (and no scheduler): every task inline in this process, no Dask (tests, debugging).

Each task is a chunk of draws. Results stream back as tasks finish (``as_completed``); each is
handed to ``on_rows`` (which writes its Parquet part) before the next is awaited. A worker lost
mid-run costs its chunk only: the scheduler reruns it on another worker; a task that raises is
retried ``retries`` times.
"""

from __future__ import annotations

import asyncio
import logging
import os
import re
import socket
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

from ..errors import ConfigError, SupertwistError
from .task import WorkItem, run_chunk

__all__ = ["check_scheduler", "chunked", "cluster_client", "probe_scheduler", "run_tasks"]

#: seconds to connect to an existing scheduler and to wait for its first worker (default)
SCHEDULER_TIMEOUT = 5.0
_ADDRESS = re.compile(
    r"(?:(?P<scheme>[A-Za-z]+)://)?(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9._-]+):(?P<port>\d{1,5})/?"
)
#: the schemes of distributed's comms with a HOST:PORT address
_SCHEMES = ("tcp", "tls", "ws", "wss")


def check_scheduler(address: str) -> str:
    """``address`` as distributed takes it (``tcp://HOST:PORT``; a bare ``HOST:PORT`` is TCP).

    Raises:
        ConfigError: not such an address (naming the form expected).
    """
    m = _ADDRESS.fullmatch(str(address).strip())
    scheme = (m["scheme"] or "tcp").lower() if m else ""
    if m is None or scheme not in _SCHEMES or not 0 < int(m["port"]) <= 65535:
        raise ConfigError(
            f"--scheduler {address!r} is not a Dask scheduler address: give tcp://HOST:PORT "
            "(what `dask scheduler` prints, e.g. tcp://127.0.0.1:8786); schemes: "
            + ", ".join(_SCHEMES)
        )
    return f"{scheme}://{m['host']}:{int(m['port'])}"


def probe_scheduler(address: str, timeout: float) -> str | None:
    """What answers at ``address`` (from :func:`check_scheduler`), within ``timeout`` [s].

    None when a server there speaks first, as a Dask scheduler does (its handshake); else the
    problem in words: cannot resolve, nothing listening, no answer, an HTTP server, a silent
    peer. Only TCP addresses are probed past the connection (TLS and websockets wait for the
    client).
    """
    m = _ADDRESS.fullmatch(address)
    assert m is not None
    host, port = m["host"].strip("[]"), int(m["port"])
    try:
        sock = socket.create_connection((host, port), timeout=timeout)
    except socket.gaierror as exc:
        return f"cannot resolve the host {host!r} ({exc.strerror})"
    except ConnectionRefusedError:
        return "nothing listens there (connection refused)"
    except TimeoutError:
        return f"no answer within {timeout:g} s (host down, or a firewall)"
    except OSError as exc:
        return f"cannot connect ({exc.strerror or exc})"
    with sock:
        if m["scheme"] != "tcp":
            return None
        try:
            if sock.recv(64):
                return None  # (a Dask server sends its handshake at once)
            return "the connection was closed at once: not a Dask scheduler"
        except TimeoutError:
            pass
        except OSError as exc:
            return f"the connection failed ({exc.strerror or exc})"
        return _silent_peer(sock, timeout)


def _silent_peer(sock: socket.socket, timeout: float) -> str:
    """What a peer that said nothing is: an HTTP server answers a request."""
    try:
        sock.settimeout(1.0)
        sock.sendall(b"HEAD / HTTP/1.0\r\n\r\n")
        reply = sock.recv(200)
    except OSError:
        reply = b""
    if reply.startswith(b"HTTP/"):
        status = reply.split(b"\r\n", 1)[0].decode(errors="replace")
        return (
            f"an HTTP server answered ({status!r}), not a Dask scheduler: give the scheduler's "
            "port (`dask scheduler` prints it; 8786 by default, 8787 is its dashboard)"
        )
    return f"something accepted the connection but said nothing within {timeout:g} s"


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
    scheduler: str | None,
    workers: int | None,
    timeout: float = 120.0,
    scheduler_timeout: float = SCHEDULER_TIMEOUT,
) -> Iterator[tuple[Any, int]]:
    """A ``distributed.Client`` and its number of worker threads.

    Args:
        scheduler: address of an existing scheduler, or None for an embedded LocalCluster.
        workers: LocalCluster worker processes (default ``os.cpu_count()``).
        timeout: how long to wait for the LocalCluster's first worker [s].
        scheduler_timeout: deadline to connect to ``scheduler`` and, again, for its first
            worker [s].

    Raises:
        ConfigError: a bad address, nothing usable answering there, or no worker in time.
    """
    distributed = _require_distributed()
    import dask

    if scheduler is not None:
        client = _connect(distributed, check_scheduler(scheduler), scheduler_timeout)
        try:
            yield client, _wait_for_workers(client, scheduler, scheduler_timeout)
        finally:
            client.close()
        return
    with dask.config.set(_worker_config()):
        cluster = distributed.LocalCluster(
            n_workers=max(1, int(workers or os.cpu_count() or 1)),
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            # no dashboard; the scheduler's small HTTP server (health routes) on a free port
            # of 127.0.0.1: with dashboard_address=None it tries 8787 and warns if it is taken
            dashboard_address="127.0.0.1:0",
            scheduler_kwargs={"dashboard": False},
            silence_logs=logging.ERROR,
        )
    client = distributed.Client(cluster)
    try:
        client.wait_for_workers(1, timeout=timeout)
        yield client, max(1, sum(client.nthreads().values()))
    finally:
        client.close()
        cluster.close()


def _connect(distributed: Any, address: str, timeout: float) -> Any:
    """A client of the scheduler at ``address``, or a ConfigError saying what answered."""
    problem = probe_scheduler(address, timeout)
    if problem is None:
        try:
            return distributed.Client(address, timeout=f"{timeout}s")
        except (OSError, asyncio.TimeoutError) as exc:  # (TimeoutError is an OSError)
            problem = f"{type(exc).__name__}: {exc}"
    raise ConfigError(
        f"no Dask scheduler at {address} within {timeout:g} s: {problem}. Start one (`dask "
        "scheduler`), fix --scheduler, or raise --scheduler-timeout"
    )


def _wait_for_workers(client: Any, address: str, timeout: float) -> int:
    """The cluster's worker threads; ConfigError when it has none after ``timeout`` [s]."""
    try:
        client.wait_for_workers(1, timeout=timeout)
    except (OSError, asyncio.TimeoutError):
        raise ConfigError(
            f"the Dask scheduler at {address} has no workers (none joined within {timeout:g} "
            f"s): start some with `dask worker {address}`, or raise --scheduler-timeout"
        ) from None
    return max(1, sum(client.nthreads().values()))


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
