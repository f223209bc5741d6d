"""Child-process entry point: MeshCat's ZMQ/websocket bridge bound to one host.

Run as a script (``python -I path/to/_launcher.py``) by :class:`supertwist.viz.MeshcatServer`;
it imports only meshcat, tornado and zmq, not supertwist. Differences from
``python -m meshcat.servers.zmqserver``:

* the web server listens on ``--host`` only (meshcat's own listens on 0.0.0.0 and [::]);
* the zmq socket is bound to 127.0.0.1 on a free port chosen by the OS;
* the web port is ``--port`` or, when that one is in use, the next free one (``--port 0``: any);
* readiness is announced by writing a JSON file (``--ready-file``) atomically, after both sockets
  are bound; stdout/stderr go wherever the parent points them (a log file);
* the process exits on SIGTERM and when its parent process (``--parent-pid``) is gone, so it
  never outlives the program that started it;
* every request (the page, ``/static/``, the websocket, any path) is answered 403 unless its
  ``Host`` names an address this server serves (127.0.0.1, localhost, ::1, the bound host; on
  a wildcard bind also this machine's names and the address the request came in on) and its
  ``Origin``, when sent, is this server's own page (:func:`refusal`). A DNS-rebinding page
  (``Host: attacker.example``) gets nothing.

Written against meshcat 0.3.2's ``ZMQWebSocketBridge`` (its handlers are reused as they are).
"""

from __future__ import annotations

import argparse
import errno
import json
import os
import signal
import socket
import sys
import warnings
from collections.abc import Sequence
from typing import Any
from urllib.parse import urlsplit

#: the names of this machine's loopback addresses
LOOPBACK = {"127.0.0.1", "localhost", "::1"}
WILDCARDS = {"", "0.0.0.0", "::"}


def _hostname(netloc: str) -> tuple[str | None, int | None]:
    """(host lowercased without brackets or a trailing dot, port) of ``HOST[:PORT]``."""
    try:
        parts = urlsplit(f"//{netloc}")
        host, port = parts.hostname, parts.port
    except ValueError:  # (a port that is not a number, a bad IPv6 literal)
        return None, None
    return (host.rstrip(".") if host else None), port


def served_names(bound: str) -> set[str]:
    """The host names a request may use: the loopback names and the bound host.

    On a wildcard bind (0.0.0.0, ::) also this machine's host name and fully qualified name.
    """
    names = set(LOOPBACK)
    if bound in WILDCARDS:
        names |= {socket.gethostname().lower(), socket.getfqdn().lower()}
    else:
        names.add(bound.strip("[]").lower())
    return names


def refusal(host: str | None, origin: str | None, names: set[str], port: int,
            local: str | None = None) -> str | None:  # fmt: skip
    """Why a request must be refused (None: it may pass).

    Args:
        host: its ``Host`` header (None when missing).
        origin: its ``Origin`` header (None when the client sent none, as for a plain GET).
        names: :func:`served_names`.
        port: the web port this server listens on.
        local: the address the request came in on (allowed as a host name too).
    """
    allowed = names | ({local.lower()} if local else set())
    name, _ = _hostname(host or "")
    if name is None or name not in allowed:
        return f"Host {host!r} is not an address this viewer serves"
    if origin is not None:
        parts = urlsplit(origin)
        oname, oport = _hostname(parts.netloc)
        if parts.scheme != "http" or oname not in allowed or (oport or 80) != port:
            return f"Origin {origin!r} is not this viewer's page"
    return None


def _host_guard_class() -> Any:
    """Tornado's delegate that puts :func:`refusal` in front of an application."""
    import tornado.httputil as httputil

    class HostGuard(httputil.HTTPServerConnectionDelegate):  # type: ignore[misc]
        """The application behind a check of each request's Host and Origin (403 if refused)."""

        def __init__(self, app: Any, names: set[str], port: int) -> None:
            self.app, self.names, self.port = app, names, port

        def start_request(self, server_conn: Any, request_conn: Any) -> Any:
            try:
                local = str(request_conn.stream.socket.getsockname()[0])
            except (AttributeError, OSError, IndexError):
                local = None
            inner = self.app.start_request(server_conn, request_conn)
            return _Guarded(inner, request_conn, self.names, self.port, local)

        def on_close(self, server_conn: Any) -> None:
            self.app.on_close(server_conn)

    class _Guarded(httputil.HTTPMessageDelegate):  # type: ignore[misc]
        def __init__(self, inner: Any, conn: Any, names: set[str], port: int,
                     local: str | None) -> None:  # fmt: skip
            self.inner, self.conn, self.names, self.port, self.local = (
                inner, conn, names, port, local)  # fmt: skip
            self.passing = False

        def headers_received(self, start_line: Any, headers: Any) -> Any:
            why = refusal(headers.get("Host"), headers.get("Origin"), self.names, self.port,
                          self.local)  # fmt: skip
            if why is None:
                self.passing = True
                return self.inner.headers_received(start_line, headers)
            print(f"refused {start_line.method} {start_line.path}: {why}", file=sys.stderr)
            body = f"403 Forbidden: {why}\n".encode()
            self.conn.write_headers(
                httputil.ResponseStartLine("HTTP/1.1", 403, "Forbidden"),
                httputil.HTTPHeaders(
                    {
                        "Content-Type": "text/plain; charset=utf-8",
                        "Content-Length": str(len(body)),
                        "Connection": "close",
                    }
                ),
                body,
            )
            self.conn.finish()
            return None

        def data_received(self, chunk: bytes) -> Any:
            return self.inner.data_received(chunk) if self.passing else None

        def finish(self) -> None:
            if self.passing:
                self.inner.finish()

        def on_connection_close(self) -> None:
            if self.passing:
                self.inner.on_connection_close()

    return HostGuard


def _bridge_class() -> Any:
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    import tornado.httpserver
    import tornado.ioloop
    import tornado.netutil
    import zmq
    from meshcat.servers.tree import SceneTree
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    HostGuard = _host_guard_class()

    class BoundBridge(ZMQWebSocketBridge):  # type: ignore[misc]
        """meshcat's bridge with the web server bound to one address."""

        def __init__(self, host: str, port: int, tries: int) -> None:
            self.host = host
            self.websocket_pool: set[Any] = set()
            self.app = self.make_app()
            self.ioloop = tornado.ioloop.IOLoop.current()
            self.zmq_socket, self.zmq_stream, _ = self.setup_zmq("tcp://127.0.0.1:*")
            self.zmq_url = self.zmq_socket.getsockopt_string(zmq.LAST_ENDPOINT)
            last: OSError | None = None
            candidates = [0] if port == 0 else range(port, min(port + tries, 65536))
            for p in candidates:
                try:
                    sockets = tornado.netutil.bind_sockets(p, address=host)
                except OSError as exc:
                    if exc.errno != errno.EADDRINUSE:
                        raise
                    print(f"port {p} on {host} is in use, trying the next one", file=sys.stderr)
                    last = exc
                    continue
                break
            else:
                raise SystemExit(
                    f"no free port in [{port}, {port + tries}) on {host} ({last}); "
                    "pass another --port"
                )
            self.fileserver_port = int(sockets[0].getsockname()[1])
            guard = HostGuard(self.app, served_names(host), self.fileserver_port)
            self.http_server = tornado.httpserver.HTTPServer(guard)
            self.http_server.add_sockets(sockets)
            url_host = f"[{host}]" if ":" in host else host
            self.web_url = f"http://{url_host}:{self.fileserver_port}/static/"
            self.tree = SceneTree()

    return BoundBridge


def main(argv: Sequence[str] | None = None) -> int:
    """Start the bridge, write the ready file, serve until SIGTERM or the parent exits."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--host", default="127.0.0.1")
    p.add_argument("--port", type=int, default=7000)
    p.add_argument("--tries", type=int, default=100)
    p.add_argument("--ready-file", required=True)
    p.add_argument("--parent-pid", type=int, default=0)
    args = p.parse_args(argv)

    import tornado.ioloop

    bridge = _bridge_class()(args.host, args.port, args.tries)
    info = {
        "zmq_url": bridge.zmq_url,
        "web_url": bridge.web_url,
        "host": args.host,
        "port": bridge.fileserver_port,
        "requested_port": args.port,
        "pid": os.getpid(),
    }
    tmp = args.ready_file + ".tmp"
    with open(tmp, "w") as f:
        json.dump(info, f)
    os.replace(tmp, args.ready_file)
    print(json.dumps(info), flush=True)

    def _stop(signum: int, frame: Any) -> None:
        raise SystemExit(0)

    signal.signal(signal.SIGTERM, _stop)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides when we stop

    if args.parent_pid > 0:

        def _watch_parent() -> None:
            if os.getppid() != args.parent_pid:
                print("parent process is gone, exiting", file=sys.stderr, flush=True)
                bridge.ioloop.stop()

        tornado.ioloop.PeriodicCallback(_watch_parent, 500).start()
    try:
        bridge.run()
    finally:
        bridge.http_server.stop()
        bridge.zmq_socket.close(linger=0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
