"""The sweep's directory: the manifest, the streamed Parquet parts, resume and the final table.

Layout of ``DIR``:

* ``sweep.json``: the arguments and the sweep's identity (:func:`identity`: hashes of what
  defines the draws); a rerun into the same directory must match it;
* ``scenario.toml``: the resolved base configuration (what the reproduction commands run);
* ``parts/part-<sha256>.parquet``: one file per finished task, each written whole (temporary
  file, then rename) as its result arrives, so a crash or Ctrl-C loses nothing already
  finished. The name is the SHA-256 of the file's bytes (its checksum), and the file's schema
  metadata (key ``supertwist.sweep``) records the sweep's identity and the controllers it ran;
* ``rejected/``: parts that failed their checks (corrupt, truncated, or without a checksum),
  moved out of ``parts/``: their runs are computed again;
* ``draws.parquet``: every row of the parts, one per (draw, controller), sorted by draw and
  in the order of the controllers, written at the end.

Resuming reads the parts (:func:`scan_parts`): each must match its checksum (else it is
rejected, named, and its runs recomputed, never merged) and carry this sweep's identity (else
the directory holds another sweep's parts and the run is refused, naming what differs). The
(draw, controller) pairs of the good parts are not computed again. ``draws.parquet`` is built
from parts checked the same way.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import uuid
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import ConfigError
from ..sim.result import sha256_of
from .draws import VarySpec, draw_seed
from .task import result_columns

__all__ = [
    "PartScan",
    "check_manifest",
    "fingerprint",
    "identity",
    "read_manifest",
    "reject_parts",
    "require",
    "scan_parts",
    "schema",
    "write_manifest",
    "write_part",
    "write_table",
]

EXTRA = "sweep"
#: schema metadata key of a part's identity
META_KEY = b"supertwist.sweep"
#: what a part is named: its SHA-256
_PART_NAME = re.compile(r"^part-([0-9a-f]{64})\.parquet$")


def require() -> Any:
    """Import pyarrow (with ``pyarrow.parquet``), or say which extra installs it."""
    try:
        import pyarrow as pa
        import pyarrow.parquet  # noqa: F401
    except ImportError:  # pragma: no cover - the extra is installed by make test
        raise ConfigError(
            f"sweeps need dask, distributed and pyarrow: pip install 'supertwist[{EXTRA}]'"
        ) from None
    return pa


def fingerprint(base_toml: str, specs: Sequence[VarySpec], seed: int) -> str:
    """What identifies a sweep's draws: sha256 of the base configuration, specs and seed."""
    h = hashlib.sha256()
    h.update(base_toml.encode())
    h.update(json.dumps([s.text() for s in specs]).encode())
    h.update(str(int(seed)).encode())
    return h.hexdigest()


def identity(base_toml: str, specs: Sequence[VarySpec], seed: int) -> dict[str, Any]:
    """The sweep's identity: the hash of the resolved base, the ``--vary`` specs, the seed.

    ``fingerprint`` combines the three; the parts and ``sweep.json`` record them all, so that a
    mismatch can be named. The controllers are not part of it: another controller or more
    draws extend a sweep (each part records the controllers it ran).
    """
    return {
        "base_sha256": hashlib.sha256(base_toml.encode()).hexdigest(),
        "vary": [s.text() for s in specs],
        "seed": int(seed),
        "fingerprint": fingerprint(base_toml, specs, seed),
    }


def _mismatch(old: dict[str, Any], new: dict[str, Any]) -> list[str]:
    """What differs between two identities, in words (empty when they match)."""
    if old.get("fingerprint") == new["fingerprint"]:
        return []
    out = []
    if old.get("seed") != new["seed"]:
        out.append(f"its --seed is {old.get('seed')!r}, this sweep's {new['seed']}")
    if old.get("vary") != new["vary"]:
        out.append(f"its --vary is {old.get('vary')!r}, this sweep's {new['vary']!r}")
    if old.get("base_sha256") != new["base_sha256"]:
        out.append("its base configuration (scenario, --set) differs")
    return out or ["its identity differs"]


def read_manifest(directory: Path) -> dict[str, Any] | None:
    """``sweep.json`` of ``directory`` (None when there is none).

    Raises:
        ConfigError: it exists but is not a JSON object (corrupt, truncated, a directory).
    """
    p = directory / "sweep.json"
    if not p.exists() and not p.is_symlink():
        return None
    try:
        data = json.loads(p.read_text())
    except (OSError, ValueError) as exc:  # (JSONDecodeError, UnicodeDecodeError: ValueError)
        data = exc
    if not isinstance(data, dict):
        why = f"{type(data).__name__}: {data}" if isinstance(data, Exception) else "not an object"
        raise ConfigError(
            f"{p} is corrupt ({why}); the parts carry the sweep's identity: delete "
            "sweep.json to rebuild it from them, or choose another --out"
        )
    return data


def _atomic_text(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def check_manifest(directory: Path, ident: dict[str, Any]) -> None:
    """Refuse a directory whose ``sweep.json`` is another sweep's (naming what differs).

    Raises:
        ConfigError: ``sweep.json`` is corrupt or of another sweep.
    """
    old = read_manifest(directory)
    diff = _mismatch(old, ident) if old is not None else []
    if diff:
        raise ConfigError(
            f"{directory} holds another sweep ({'; '.join(diff)}): choose another --out or "
            "delete it"
        )


def write_manifest(directory: Path, manifest: dict[str, Any], base_toml: str) -> None:
    """Write ``sweep.json`` and ``scenario.toml``; refuse a directory of another sweep.

    Raises:
        ConfigError: ``directory`` holds a sweep with another identity.
    """
    check_manifest(directory, manifest)
    (directory / "parts").mkdir(parents=True, exist_ok=True)
    _atomic_text(directory / "scenario.toml", base_toml)
    _atomic_text(directory / "sweep.json", json.dumps(manifest, indent=2) + "\n")


def schema(value_columns: Sequence[str], n: int) -> Any:
    """The Arrow schema of ``draws.parquet`` for these sampled columns and ``n`` joints."""
    pa = require()
    types = {"f": pa.float64(), "i": pa.int64(), "s": pa.string(), "b": pa.bool_()}
    fields = [
        pa.field("draw", pa.int64()),
        pa.field("seed", pa.int64()),
        pa.field("controller", pa.string()),
    ]
    fields += [pa.field(c, pa.float64()) for c in value_columns]
    fields += [pa.field(k, types[kind]) for k, kind in result_columns(n)]
    return pa.schema(fields)


def write_part(
    directory: Path, rows: list[dict[str, Any]], sch: Any, ident: dict[str, Any]
) -> Path:
    """One finished task's rows as ``parts/part-<sha256>.parquet`` (written whole).

    The schema metadata records ``ident`` and the controllers of the rows; the name is the
    SHA-256 of the file.
    """
    pa = require()
    import pyarrow.parquet as pq

    controllers = sorted({str(r["controller"]) for r in rows})
    meta = {"format": 1, **ident, "controllers": controllers}
    table = pa.Table.from_pylist(rows, schema=sch)
    table = table.replace_schema_metadata({META_KEY: json.dumps(meta).encode()})
    tmp = directory / "parts" / f".part-{uuid.uuid4().hex}.tmp"
    pq.write_table(table, tmp)
    path = tmp.with_name(f"part-{sha256_of(tmp)}.parquet")
    os.replace(tmp, path)
    return path


@dataclass
class PartScan:
    """The parts of a sweep directory, checked.

    Attributes:
        table: the rows of the good parts (cast to the sweep's schema).
        good: the good parts.
        rejected: ``(path, why)`` of each part that failed its checks.
    """

    table: Any
    good: list[Path] = field(default_factory=list)
    rejected: list[tuple[Path, str]] = field(default_factory=list)

    def pairs(self) -> set[tuple[int, str]]:
        """The (draw, controller) pairs of the good parts."""
        t = self.table
        draws, names = t.column("draw").to_pylist(), t.column("controller").to_pylist()
        return set(zip(draws, names, strict=True))


def _read_part(path: Path, sch: Any, ident: dict[str, Any]) -> tuple[Any, str | None]:
    """(table, None) for a good part, (None, why) for a bad one; ConfigError for a foreign one."""
    import pyarrow.parquet as pq

    m = _PART_NAME.match(path.name)
    if m is None:
        return None, "no checksum in its name (written by an older supertwist?)"
    if sha256_of(path) != m.group(1):
        return None, "its bytes do not match its checksum (corrupt, truncated or rewritten)"
    try:
        t = pq.read_table(path)
        meta = json.loads((t.schema.metadata or {})[META_KEY])
        t = t.select(sch.names).cast(sch)
    except Exception as exc:  # (an unreadable file, no or bad metadata, other columns)
        return None, f"unreadable as a part of this sweep ({type(exc).__name__}: {exc})"
    diff = _mismatch(meta, ident)
    if diff:
        raise ConfigError(
            f"{path} is a part of another sweep ({'; '.join(diff)}): choose another --out, "
            f"or delete {path.parent.parent} to start over"
        )
    names, draws = t.column("controller").to_pylist(), t.column("draw").to_pylist()
    seeds = t.column("seed").to_pylist()
    if not set(names) <= set(meta.get("controllers", [])):
        return None, "its rows name controllers its metadata does not"
    if any(s != draw_seed(ident["seed"], d) for d, s in zip(draws, seeds, strict=True)):
        return None, "its rows' seeds are not this sweep's draws"
    return t, None


def scan_parts(directory: Path, sch: Any, ident: dict[str, Any]) -> PartScan:
    """Every part of ``directory/parts``, checked (checksum, identity, rows).

    Raises:
        ConfigError: a part of another sweep (the mismatch named), before anything is moved.
    """
    pa = require()
    scan = PartScan(sch.empty_table())
    tables = []
    for path in sorted((directory / "parts").glob("part-*.parquet")):
        t, why = _read_part(path, sch, ident)
        if why is None:
            tables.append(t)
            scan.good.append(path)
        else:
            scan.rejected.append((path, why))
    if tables:
        scan.table = pa.concat_tables(tables)
    return scan


def reject_parts(directory: Path, rejected: Sequence[tuple[Path, str]]) -> list[Path]:
    """Move the rejected parts into ``directory/rejected/`` (kept for inspection); new paths."""
    out = []
    if rejected:
        (directory / "rejected").mkdir(exist_ok=True)
    for path, _ in rejected:
        dest = directory / "rejected" / path.name
        os.replace(path, dest)
        out.append(dest)
    return out


def write_table(
    directory: Path, scan: PartScan, draws: int, controllers: Sequence[str]
) -> tuple[Any, Path]:
    """``draws.parquet``: the rows of the requested draws and controllers, sorted, one per pair."""
    pa = require()
    import pyarrow.parquet as pq

    t = scan.table
    order = {c: i for i, c in enumerate(controllers)}
    seen: set[tuple[int, str]] = set()
    keep: list[tuple[int, int, int]] = []
    for i, (d, c) in enumerate(
        zip(t.column("draw").to_pylist(), t.column("controller").to_pylist(), strict=True)
    ):
        if d < draws and c in order and (d, c) not in seen:
            seen.add((d, c))
            keep.append((d, order[c], i))
    keep.sort()
    table = t.take(pa.array([i for _, _, i in keep], type=pa.int64()))
    path = directory / "draws.parquet"
    tmp = path.with_name(f".{path.name}.tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, path)
    return table, path
