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
  never outlives the program that started it.

Written against meshcat 0.3.2's ``ZMQWebSocketBridge`` (its handlers are reused as they are).
"""

from __future__ import annotations

import argparse
import errno
import json
import os
import signal
import sys
import warnings
from collections.abc import Sequence
from typing import Any


def _bridge_class() -> Any:
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    import tornado.httpserver
    import tornado.ioloop
    import tornado.netutil
    import zmq
    from meshcat.servers.tree import SceneTree
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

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
            self.http_server = tornado.httpserver.HTTPServer(self.app)
            self.http_server.add_sockets(sockets)
            self.fileserver_port = int(sockets[0].getsockname()[1])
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
