"""Hostile sweep directories and arguments: parts that are damaged, forged or of another sweep.

Every part carries its checksum (its name) and the sweep's identity (its metadata). A damaged
part is rejected by name and its runs computed again, never merged: the final table equals
the clean sweep's. Parts or a ``sweep.json`` of another sweep are refused, naming what
differs, with nothing changed. Small inline sweeps (no Dask): the paper arm, 0.2 s runs.
"""

from __future__ import annotations

import io
import json
import shutil
import socket
import threading
import uuid
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import pytest

import supertwist as st
from supertwist.cli import main
from supertwist.sweeps.execute import probe_scheduler

from .conftest import snapshot

pq = pytest.importorskip("pyarrow.parquet")
pa = pytest.importorskip("pyarrow")

VARY = ["plant.mass_scale.*=0.8:1.2"]
SHORT = ["duration=0.2"]
ARGS = dict(vary=VARY, controllers=["ntstc"], overrides=SHORT, workers=0, chunk=1,
            figures=False, progress=False)  # fmt: skip


def _sweep(out: Path, seed: int = 0, draws: int = 3, **kw):
    stream = io.StringIO()
    args = {**ARGS, **kw}
    res = st.sweep("paper", draws, seed=seed, out=out, stream=stream, **args)
    return res, stream.getvalue()


def _table(res):
    return res.table.drop(["wall_time_s"])


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    """The clean sweep: its directory and its table."""
    out = tmp_path_factory.mktemp("clean") / "sweep"
    res, _ = _sweep(out)
    assert res.computed == 3 and len(list((out / "parts").glob("part-*.parquet"))) == 3
    return out, _table(res)


@pytest.fixture
def copy(clean, tmp_path):
    d = tmp_path / "sweep"
    shutil.copytree(clean[0], d)
    (d / "draws.parquet").unlink()
    return d


def _parts(d: Path) -> list[Path]:
    return sorted((d / "parts").glob("part-*.parquet"))


def _rewrite(path: Path, table, metadata: bool = True) -> None:
    """Write ``table`` over ``path`` (its name, hence its checksum, kept)."""
    if metadata:
        table = table.replace_schema_metadata(pq.read_table(path).schema.metadata)
    pq.write_table(table, path)


def _named_by_checksum(path: Path) -> Path:
    """Rename ``path`` to its true checksum (a forger who knows the naming)."""
    import hashlib

    new = path.with_name(f"part-{hashlib.sha256(path.read_bytes()).hexdigest()}.parquet")
    path.rename(new)
    return new


def _pairs(t) -> list[tuple[int, str]]:
    return list(zip(t["draw"].to_pylist(), t["controller"].to_pylist(), strict=True))


def _tamper(p: Path) -> Path:
    t = pq.read_table(p)
    col = t.column_names.index("rms_worst")
    _rewrite(p, t.set_column(col, "rms_worst", pa.array([1e-9] * t.num_rows)))
    return p


def _truncate(p: Path) -> Path:
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])
    return p


def _strip_metadata(p: Path) -> Path:
    _rewrite(p, pq.read_table(p).replace_schema_metadata(None), metadata=False)
    return _named_by_checksum(p)


def _old_name(p: Path) -> Path:
    return p.rename(p.with_name(f"part-{uuid.uuid4().hex}.parquet"))


def _zero_bytes(p: Path) -> Path:
    p.write_bytes(b"")
    return p


def _foreign_rows(p: Path) -> Path:
    """This sweep's metadata on rows whose seed is another sweep's draw's."""
    t = pq.read_table(p)
    col = t.column_names.index("seed")
    _rewrite(p, t.set_column(col, "seed", pa.array([12345] * t.num_rows, pa.int64())))
    return _named_by_checksum(p)


DAMAGE = {
    "tampered": (_tamper, "do not match its checksum"),
    "truncated": (_truncate, "do not match its checksum"),
    "empty": (_zero_bytes, "do not match its checksum"),
    "no-metadata": (_strip_metadata, "unreadable as a part of this sweep"),
    "no-checksum-name": (_old_name, "no checksum in its name"),
    "forged-rows": (_foreign_rows, "seeds are not this sweep's draws"),
}


@pytest.mark.parametrize("kind", sorted(DAMAGE))
def test_a_damaged_part_is_rejected_by_name_and_recomputed(kind, copy, clean):
    damage, why = DAMAGE[kind]
    bad = damage(_parts(copy)[1])
    res, messages = _sweep(copy)
    assert res.computed == 1  # the damaged part's one run, nothing else
    assert f"{bad} rejected: " in messages and why in messages
    assert [p.name for p in res.rejected] == [bad.name] and res.rejected[0].is_file()
    assert _table(res).equals(clean[1])
    pairs = [pair for p in _parts(copy) for pair in _pairs(pq.read_table(p))]
    assert sorted(pairs) == sorted(set(pairs)) and len(pairs) == 3


def test_a_part_damaged_while_the_sweep_runs_is_not_summarised(copy, clean, monkeypatch):
    """Checked again before the table: the part written whole, then truncated, is recomputed."""
    import supertwist.sweeps.engine as engine

    real, hits = engine.write_part, []

    def write_then_damage(*args, **kwargs):
        path = real(*args, **kwargs)
        if not hits:
            hits.append(path)
            _truncate(path)
        return path

    monkeypatch.setattr(engine, "write_part", write_then_damage)
    shutil.rmtree(copy / "parts")
    res, messages = _sweep(copy)
    assert res.computed == 4 and f"{hits[0]} rejected" in messages
    assert _table(res).equals(clean[1])


def _foreign_part(tmp_path: Path, **kw) -> Path:
    other = tmp_path / "other"
    _sweep(other, draws=1, **kw)
    return _parts(other)[0]


OTHER_SWEEPS = {
    "seed": ({"seed": 1}, "its --seed is 1, this sweep's 0"),
    "vary": ({"vary": ["plant.mass_scale.*=0.5:1.5"]}, "its --vary is"),
    "set": ({"overrides": ["duration=0.3"]}, "its base configuration (scenario, --set) differs"),
}


@pytest.mark.parametrize("what", sorted(OTHER_SWEEPS))
@pytest.mark.parametrize("manifest", ["kept", "deleted"])
def test_a_part_of_another_sweep_is_refused_naming_the_mismatch(what, manifest, copy, tmp_path):
    kw, words = OTHER_SWEEPS[what]
    shutil.copy(_foreign_part(tmp_path, **kw), copy / "parts")
    if manifest == "deleted":
        (copy / "sweep.json").unlink()
    before = snapshot(copy)
    with pytest.raises(st.ConfigError, match="is a part of another sweep") as ei:
        _sweep(copy)
    assert words in str(ei.value)
    assert snapshot(copy) == before  # (no sweep.json written, nothing moved)


@pytest.mark.parametrize("seed", [5, 1])
def test_deleted_manifest_and_another_seed_is_refused_by_the_parts(seed, copy):
    (copy / "sweep.json").unlink()
    before = snapshot(copy)
    with pytest.raises(st.ConfigError, match=f"its --seed is 0, this sweep's {seed}"):
        _sweep(copy, seed=seed)
    assert snapshot(copy) == before


def test_deleted_manifest_same_sweep_resumes_from_the_parts(copy, clean):
    (copy / "sweep.json").unlink()
    res, _ = _sweep(copy)
    assert res.computed == 0 and _table(res).equals(clean[1])
    assert json.loads((copy / "sweep.json").read_text())["seed"] == 0


def test_manifest_of_another_seed_is_refused_naming_it(copy):
    before = snapshot(copy)
    with pytest.raises(
        st.ConfigError, match="holds another sweep .*its --seed is 0, this sweep's 7"
    ):
        _sweep(copy, seed=7)
    assert snapshot(copy) == before


CORRUPT_MANIFESTS = {
    "empty": b"",
    "truncated": b'{"scenario": "paper", "dra',
    "not-an-object": b"[1, 2]",
    "binary": bytes(range(256)),
    "null": b"null",
}


@pytest.mark.parametrize("kind", [*sorted(CORRUPT_MANIFESTS), "directory"])
def test_corrupt_manifest_is_a_clear_error(kind, copy, capsys):
    m = copy / "sweep.json"
    if kind == "directory":
        m.unlink()
        m.mkdir()
    else:
        m.write_bytes(CORRUPT_MANIFESTS[kind])
    before = snapshot(copy)
    with pytest.raises(st.ConfigError, match="sweep.json is corrupt .*delete sweep.json"):
        _sweep(copy)
    argv = ["sweep", "paper", "--draws", "3", "--vary", VARY[0], "--controllers", "ntstc",
            "--set", SHORT[0], "--workers", "0", "--out", str(copy), "--quiet",
            "--no-figures"]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("supertwist: error:") and "sweep.json is corrupt" in err
    assert snapshot(copy) == before


# ------------------------------------------------------------------ arguments
BAD_ARGUMENTS = {
    "draws-0": ({"draws": 0}, "--draws must be in 1..1000000, got 0"),
    "draws-negative": ({"draws": -4}, "--draws must be in 1..1000000"),
    "draws-huge": ({"draws": 10**12}, "--draws must be in 1..1000000"),
    "draws-float": ({"draws": 2.5}, "--draws must be an integer"),
    "draws-bool": ({"draws": True}, "--draws must be an integer"),
    "seed-negative": ({"seed": -1}, "--seed must be >= 0"),
    "seed-string": ({"seed": "5"}, "--seed must be an integer"),
    "workers-negative": ({"workers": -1}, "--workers must be in 0.."),
    "workers-huge": ({"workers": 10**6}, "--workers must be in 0.."),
    "chunk-0": ({"chunk": 0}, "--chunk must be >= 1"),
    "chunk-negative": ({"chunk": -3}, "--chunk must be >= 1"),
    "timeout-0": ({"scheduler_timeout": 0}, "--scheduler-timeout must be > 0"),
    "timeout-nan": ({"scheduler_timeout": float("nan")}, "--scheduler-timeout must be > 0"),
    "timeout-inf": ({"scheduler_timeout": float("inf")}, "--scheduler-timeout must be > 0"),
    "scheduler-not-a-url": ({"scheduler": "not-a-url"}, "is not a Dask scheduler address"),
    "scheduler-empty": ({"scheduler": ""}, "is not a Dask scheduler address"),
    "scheduler-no-port": ({"scheduler": "tcp://127.0.0.1"}, "is not a Dask scheduler address"),
    "scheduler-port-0": ({"scheduler": "tcp://127.0.0.1:0"}, "is not a Dask scheduler address"),
    "scheduler-port-huge": ({"scheduler": "tcp://h:70000"}, "is not a Dask scheduler address"),
    "scheduler-http-url": ({"scheduler": "http://127.0.0.1:8787"}, "schemes: tcp"),
}


@pytest.mark.parametrize("name", sorted(BAD_ARGUMENTS))
def test_bad_sweep_arguments_are_refused_before_anything(name, tmp_path):
    kw, words = BAD_ARGUMENTS[name]
    draws = kw.pop("draws", 3)
    with pytest.raises(st.ConfigError) as ei:
        st.sweep("paper", draws, out=tmp_path / "s", **{**ARGS, **kw})
    assert words in str(ei.value), str(ei.value)
    assert not (tmp_path / "s").exists()


@pytest.mark.parametrize("kind", ["file", "fifo"])
def test_out_that_is_not_a_directory(kind, tmp_path, capsys):
    import os

    f = tmp_path / "f"
    f.write_text("x") if kind == "file" else os.mkfifo(f)
    before = snapshot(tmp_path)
    argv = ["sweep", "paper", "--draws", "1", "--set", SHORT[0], "--workers", "0", "--out",
            str(f), "--quiet", "--no-figures"]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("supertwist: error: --out") and "not a directory" in err
    assert snapshot(tmp_path) == before


# ------------------------------------------------------------------ schedulers
def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class _Hello(BaseHTTPRequestHandler):
    def do_HEAD(self) -> None:  # noqa: N802 - http.server's name
        self.send_response(200)
        self.end_headers()

    def log_message(self, *args) -> None:
        pass


@pytest.fixture
def http_server():
    srv = ThreadingHTTPServer(("127.0.0.1", 0), _Hello)
    th = threading.Thread(target=srv.serve_forever, daemon=True)
    th.start()
    yield f"tcp://127.0.0.1:{srv.server_address[1]}"
    srv.shutdown()
    srv.server_close()


@pytest.fixture
def silent_peer():
    """A socket that accepts connections (the kernel's backlog) and never says anything."""
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen(4)
    yield f"tcp://127.0.0.1:{s.getsockname()[1]}"
    s.close()


def _refused(address: str, tmp_path: Path, *words: str) -> None:
    with pytest.raises(st.ConfigError) as ei:
        st.sweep("paper", 1, out=tmp_path / "s", **{**ARGS, "workers": None},
                 scheduler=address, scheduler_timeout=0.5)  # fmt: skip
    msg = str(ei.value)
    assert address in msg, msg
    for w in words:
        assert w in msg, msg


def test_nothing_listening(tmp_path):
    _refused(f"tcp://127.0.0.1:{_free_port()}", tmp_path, "connection refused")


def test_an_http_server_is_named(http_server, tmp_path):
    _refused(http_server, tmp_path, "an HTTP server answered", "'HTTP/1.0 200 OK'", "8786")


def test_a_silent_peer_is_named(silent_peer, tmp_path):
    _refused(silent_peer, tmp_path, "said nothing within 0.5 s")


def test_an_unresolvable_host_is_named():
    assert "cannot resolve the host" in probe_scheduler("tcp://no-such-host.invalid:8786", 2.0)


def test_a_scheduler_without_workers_is_reported_not_waited_on(tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=0, processes=False, protocol="tcp",
                                  host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                  scheduler_kwargs={"dashboard": False}) as cluster:  # fmt: skip
        address = cluster.scheduler_address
        assert probe_scheduler(address, 2.0) is None  # (a real scheduler speaks first)
        _refused(address, tmp_path, "has no workers", f"dask worker {address}")
