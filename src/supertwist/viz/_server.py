"""A MeshCat server running as a child process that we start, watch and stop.

MeshCat's self-started server (``meshcat.Visualizer()`` without a URL) listens on every
interface and writes its output to a pipe nobody reads (it blocks after ~64 KiB); a client
connecting to a dead server waits forever. :class:`MeshcatServer` avoids all three: it starts
``_launcher.py`` with output to a log file, binds the host you ask for (127.0.0.1 by default),
waits for readiness with a timeout, and connects clients whose requests time out.
"""

from __future__ import annotations

import atexit
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import weakref
from pathlib import Path
from typing import Any

import meshcat
import zmq
from meshcat.visualizer import ViewerWindow

from ..errors import SupertwistError

__all__ = ["DEFAULT_PORT", "MeshcatServer", "ViewerError"]

#: First web port tried when none is given (MeshCat's usual 7000); the next free one is used.
DEFAULT_PORT = 7000

_LAUNCHER = Path(__file__).with_name("_launcher.py")
_LIVE: weakref.WeakSet[MeshcatServer] = weakref.WeakSet()


class ViewerError(SupertwistError):
    """The MeshCat server could not be started, stopped responding, or the scene is invalid.

    Attributes:
        log_path: the server's log file, when a server was involved.
    """

    def __init__(self, message: str, *, log_path: Path | None = None) -> None:
        if log_path is not None:
            message += f" (server log: {log_path})"
        super().__init__(message)
        self.log_path = log_path


class _TimeoutWindow(ViewerWindow):  # type: ignore[misc]
    """A meshcat client window whose requests fail after ``timeout`` instead of hanging."""

    def __init__(self, zmq_url: str, web_url: str, timeout: float, log_path: Path) -> None:
        self.server_proc = None
        self.zmq_url = zmq_url
        self.web_url = web_url
        self._timeout_ms = int(timeout * 1000)
        self._log_path = log_path
        self.zmq_socket: zmq.Socket[bytes] | None = None
        self.connect_zmq()

    def connect_zmq(self) -> None:
        sock = self.context.socket(zmq.REQ)
        sock.setsockopt(zmq.RCVTIMEO, self._timeout_ms)
        sock.setsockopt(zmq.SNDTIMEO, self._timeout_ms)
        sock.setsockopt(zmq.LINGER, 0)
        sock.connect(self.zmq_url)
        self.zmq_socket = sock

    def send(self, command: Any) -> None:
        try:
            super().send(command)
        except zmq.Again:
            self.close()
            raise ViewerError(
                f"the MeshCat server at {self.zmq_url} did not answer within "
                f"{self._timeout_ms / 1000:g} s; it may have died",
                log_path=self._log_path,
            ) from None

    def close(self) -> None:
        if self.zmq_socket is not None:
            self.zmq_socket.close(linger=0)
            self.zmq_socket = None


class MeshcatServer:
    """A MeshCat web/zmq server in a child process, bound to ``host``.

    Example:
        >>> with MeshcatServer() as server:  # doctest: +SKIP
        ...     vis = server.visualizer()
        ...     print(server.url)

    Args:
        host: address the web server listens on. Keep the default 127.0.0.1 unless other
            machines must see the page ("0.0.0.0" exposes it to the network). The zmq socket
            is always on 127.0.0.1.
        port: first web port to try (default :data:`DEFAULT_PORT`); when it is in use the next
            free port is taken and :attr:`port` differs from :attr:`requested_port`. 0 picks
            any free port.
        timeout: seconds to wait for the server to come up and for each request [s].
    """

    def __init__(
        self, host: str = "127.0.0.1", port: int | None = None, *, timeout: float = 20.0
    ) -> None:
        if port is not None and not 0 <= int(port) <= 65535:
            raise ViewerError(f"port must be in 0..65535, got {port}")
        if timeout <= 0:
            raise ViewerError(f"timeout must be > 0 [s], got {timeout}")
        self.host = host
        self.requested_port = DEFAULT_PORT if port is None else int(port)
        self.timeout = float(timeout)
        self._proc: subprocess.Popen[bytes] | None = None
        self._dir: Path | None = None
        self._info: dict[str, Any] = {}
        self._windows: list[_TimeoutWindow] = []

    # ------------------------------------------------------------------ lifecycle
    def start(self) -> MeshcatServer:
        """Start the child process and wait until both sockets are bound.

        Returns:
            self, for chaining.

        Raises:
            ViewerError: the process exited or was not ready within :attr:`timeout`; the
                message names the log file.
        """
        if self.running:
            return self
        self._dir = Path(tempfile.mkdtemp(prefix="supertwist-meshcat-"))
        ready = self._dir / "ready.json"
        log = self.log_path
        assert log is not None
        cmd = [
            sys.executable,
            "-u",
            "-I",
            str(_LAUNCHER),
            "--host",
            self.host,
            "--port",
            str(self.requested_port),
            "--ready-file",
            str(ready),
            "--parent-pid",
            str(os.getpid()),
        ]
        with open(log, "wb") as out:
            self._proc = subprocess.Popen(
                cmd, stdin=subprocess.DEVNULL, stdout=out, stderr=subprocess.STDOUT,
                start_new_session=True,
            )  # fmt: skip
        _LIVE.add(self)
        deadline = time.monotonic() + self.timeout
        while not ready.exists():
            code = self._proc.poll()
            if code is not None:
                self._proc = None
                raise ViewerError(
                    f"the MeshCat server exited with code {code} before it was ready: {_tail(log)}",
                    log_path=log,
                )
            if time.monotonic() > deadline:
                self._kill()
                raise ViewerError(
                    f"the MeshCat server was not ready within {self.timeout:g} s; "
                    "pass a larger timeout if the machine is slow",
                    log_path=log,
                )
            time.sleep(0.02)
        self._info = json.loads(ready.read_text())
        return self

    def close(self) -> None:
        """Disconnect the clients, stop the child (SIGTERM, then SIGKILL after 5 s), clean up.

        Safe to call twice. The log directory is removed when the server stopped cleanly.
        """
        for w in self._windows:
            w.close()
        self._windows.clear()
        clean = True
        if self._proc is not None:
            if self._proc.poll() is not None:
                clean = False  # it died on its own: keep the log for the error message
            self._proc.terminate()
            try:
                self._proc.wait(5.0)
            except subprocess.TimeoutExpired:
                clean = False
                self._kill()
            self._proc = None
        if clean and self._dir is not None:
            shutil.rmtree(self._dir, ignore_errors=True)
            self._dir = None
        _LIVE.discard(self)

    def _kill(self) -> None:
        if self._proc is not None:
            self._proc.kill()
            self._proc.wait()
            self._proc = None

    def __enter__(self) -> MeshcatServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        if getattr(self, "_proc", None) is not None:
            self.close()

    # ------------------------------------------------------------------ state
    @property
    def running(self) -> bool:
        """Whether the child process is alive."""
        return self._proc is not None and self._proc.poll() is None

    @property
    def pid(self) -> int | None:
        """Process id of the server, or None when not running."""
        return self._proc.pid if self._proc is not None else None

    @property
    def log_path(self) -> Path | None:
        """The server's log file (stdout and stderr), once started."""
        return self._dir / "server.log" if self._dir is not None else None

    @property
    def url(self) -> str:
        """The page to open in a browser, e.g. ``http://127.0.0.1:7000/static/``."""
        return str(self._ready_info()["web_url"])

    @property
    def zmq_url(self) -> str:
        """The zmq endpoint clients send scene commands to (always on 127.0.0.1)."""
        return str(self._ready_info()["zmq_url"])

    @property
    def port(self) -> int:
        """The web port actually bound."""
        return int(self._ready_info()["port"])

    def _ready_info(self) -> dict[str, Any]:
        if not self._info:
            raise ViewerError("the MeshCat server is not started: call start() first")
        return self._info

    def visualizer(self) -> meshcat.Visualizer:
        """A new :class:`meshcat.Visualizer` connected to this server.

        Its requests raise :class:`ViewerError` after :attr:`timeout` seconds instead of
        hanging when the server is gone.
        """
        if not self.running:
            raise ViewerError(
                "the MeshCat server is not running: call start() first",
                log_path=self.log_path,
            )
        assert self.log_path is not None
        window = _TimeoutWindow(self.zmq_url, self.url, self.timeout, self.log_path)
        self._windows.append(window)
        return meshcat.Visualizer(window=window)

    def __repr__(self) -> str:
        state = f"url={self.url!r}, pid={self.pid}" if self.running else "stopped"
        return f"MeshcatServer({state})"


def _tail(path: Path, lines: int = 5) -> str:
    try:
        text = path.read_text(errors="replace").strip().splitlines()
    except OSError:
        return "(no log)"
    return " | ".join(text[-lines:]) or "(empty log)"


@atexit.register
def _close_all() -> None:
    for server in list(_LIVE):
        server.close()
