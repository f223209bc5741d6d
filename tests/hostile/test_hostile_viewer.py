"""The viewer's server against DNS rebinding and cross-origin pages: Host and Origin checked.

A page on ``attacker.example`` whose name is rebound to 127.0.0.1 reaches the server with
``Host: attacker.example:PORT`` (and that ``Origin``): every route answers 403, the websocket
included (no 101), ``/static/`` and unknown paths too. The loopback names, the bound host and
the server's own page pass. Raw HTTP requests on a real server (``MeshcatServer``).
"""

from __future__ import annotations

import socket

import pytest

pytest.importorskip("meshcat")

from supertwist import viz  # noqa: E402
from supertwist.viz._launcher import refusal, served_names  # noqa: E402

WS = [
    "Upgrade: websocket",
    "Connection: Upgrade",
    "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==",
    "Sec-WebSocket-Version: 13",
]


@pytest.fixture(scope="module")
def server():
    with viz.MeshcatServer(port=0) as srv:
        yield srv


def _status(port: int, host: str | None, path: str, origin: str | None, websocket: bool) -> int:
    lines = [f"GET {path} HTTP/1.1"]
    lines += [f"Host: {host}"] if host is not None else []
    lines += [f"Origin: {origin}"] if origin is not None else []
    lines += WS if websocket else []
    with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        s.sendall(("\r\n".join(lines) + "\r\n\r\n").encode())
        head = s.recv(200).split(b"\r\n", 1)[0].decode()
    return int(head.split()[1])


#: (Host, path, Origin, websocket?, expected status); PORT is the server's port
REQUESTS = {
    "page-127": ("127.0.0.1:PORT", "/static/", None, False, 200),
    "page-localhost": ("localhost:PORT", "/static/", None, False, 200),
    "page-localhost-upper-dot": ("LocalHost.:PORT", "/static/", None, False, 200),
    "page-ipv6-loopback": ("[::1]:PORT", "/static/", None, False, 200),
    "page-own-origin": ("127.0.0.1:PORT", "/static/", "http://127.0.0.1:PORT", False, 200),
    "websocket-own-page": ("127.0.0.1:PORT", "/", "http://127.0.0.1:PORT", True, 101),
    "websocket-localhost-page": ("localhost:PORT", "/", "http://localhost:PORT", True, 101),
    "rebound-page": ("attacker.example:PORT", "/static/", None, False, 403),
    "rebound-static-file": ("attacker.example:PORT", "/static/index.html", None, False, 403),
    "rebound-websocket": ("attacker.example:PORT", "/", "http://attacker.example:PORT", True, 403),
    "rebound-unknown-path": ("attacker.example:PORT", "/secret", None, False, 403),
    "rebound-no-port": ("attacker.example", "/static/", None, False, 403),
    "lookalike-127": ("127.0.0.1.attacker.example:PORT", "/static/", None, False, 403),
    "lookalike-localhost": ("localhost.attacker.example:PORT", "/static/", None, False, 403),
    "no-host": (None, "/static/", None, False, 403),
    "empty-host": ("", "/static/", None, False, 403),
    "bad-port-host": ("127.0.0.1:web", "/static/", None, False, 403),
    "websocket-foreign-origin": ("127.0.0.1:PORT", "/", "http://attacker.example:PORT", True, 403),
    "websocket-other-local-port": ("127.0.0.1:PORT", "/", "http://localhost:8080", True, 403),
    "websocket-null-origin": ("127.0.0.1:PORT", "/", "null", True, 403),
    "websocket-https-origin": ("127.0.0.1:PORT", "/", "https://127.0.0.1:PORT", True, 403),
    "static-foreign-origin": ("127.0.0.1:PORT", "/static/", "http://attacker.example", False, 403),
}


@pytest.mark.parametrize("name", sorted(REQUESTS))
def test_host_and_origin_are_checked_on_every_route(name, server):
    host, path, origin, websocket, expected = REQUESTS[name]
    port = server.port

    def fill(x):
        return None if x is None else x.replace("PORT", str(port))

    assert _status(port, fill(host), path, fill(origin), websocket) == expected


def test_refusals_are_logged(server):
    _status(server.port, "attacker.example:1", "/static/", None, False)
    assert "refused GET /static/: Host 'attacker.example:1'" in server.log_path.read_text()


@pytest.mark.parametrize(
    ("bound", "host", "ok"),
    [
        ("192.168.7.7", "192.168.7.7:7000", True),  # the bound host
        ("192.168.7.7", "10.0.0.1:7000", False),
        ("::", "127.0.0.1:7000", True),
        ("0.0.0.0", "attacker.example:7000", False),
        ("0.0.0.0", "10.1.2.3:7000", True),  # the address the request came in on
    ],
)
def test_bound_and_wildcard_hosts(bound, host, ok):
    """Checked without binding them: ``refusal`` with the names such a server would serve."""
    why = refusal(
        host, None, served_names(bound), 7000, local="10.1.2.3" if bound == "0.0.0.0" else None
    )
    assert (why is None) is ok, why


def test_a_wildcard_bind_serves_the_machines_names():
    names = served_names("0.0.0.0")
    assert socket.gethostname().lower() in names and {"127.0.0.1", "localhost"} <= names
