"""The recorded signals of one closed-loop run, with ``save``/``load``.

Every file is written atomically (a unique temporary name in the same folder, flushed, then
``os.replace``), ``meta.json`` last: it records the SHA-256 of ``result.npz``, so a reader can
tell a whole result from a mix of two runs. :meth:`SimResult.load` reads the array headers
first and refuses declared sizes that do not match the file, or would not fit in memory,
before anything is allocated.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import zipfile
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import IO, Any

import numpy as np

from ..errors import ConfigError

__all__ = ["SIGNALS", "SimResult", "atomic_write", "available_memory", "sha256_of"]

#: Keys of ``result.npz`` (written by ``supertwist run --out DIR``, README.md), each an array of
#: shape (N, n) except ``t`` (N,).
SIGNALS = (
    "t",
    "q",
    "v",
    "q_des",
    "v_des",
    "a_des",
    "q_meas",
    "q_hat",
    "v_hat",
    "d_hat",
    "s",
    "tau",
    "tau_dist",
)


@dataclass
class SimResult:
    """Signals sampled once per control period.

    Attributes:
        t: time [s], shape (N,).
        q: true joint positions [rad], (N, n).
        v: true joint velocities [rad/s], (N, n).
        q_des: desired positions [rad], (N, n).
        v_des: desired velocities [rad/s], (N, n).
        a_des: desired accelerations [rad/s^2], (N, n).
        q_meas: measured positions (sensor output) [rad], (N, n).
        q_hat: observer position estimate [rad], (N, n).
        v_hat: observer velocity estimate [rad/s], (N, n).
        d_hat: observer disturbance estimate [rad/s^2], (N, n).
        s: sliding variable [rad], (N, n).
        tau: applied (saturated) joint torque [N m], (N, n).
        tau_dist: external disturbance torque acting on the plant [N m], (N, n).
        meta: JSON-serialisable information: scenario name, robot source, joint names, the
            failure message when the run stopped early.
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    q_des: np.ndarray
    v_des: np.ndarray
    a_des: np.ndarray
    q_meas: np.ndarray
    q_hat: np.ndarray
    v_hat: np.ndarray
    d_hat: np.ndarray
    s: np.ndarray
    tau: np.ndarray
    tau_dist: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        n_t = np.asarray(self.t).shape[0]
        for f in fields(self):
            if f.name in ("t", "meta"):
                continue
            arr = np.asarray(getattr(self, f.name), dtype=float)
            if arr.ndim != 2 or arr.shape[0] != n_t:
                raise ConfigError(f"SimResult.{f.name} must have shape ({n_t}, n), got {arr.shape}")
            setattr(self, f.name, arr)
        self.t = np.asarray(self.t, dtype=float)

    @property
    def dof(self) -> int:
        """Number of joints n."""
        return int(self.q.shape[1])

    @property
    def error(self) -> np.ndarray:
        """Position tracking error q - q_des [rad], (N, n)."""
        return self.q - self.q_des

    @property
    def velocity_error(self) -> np.ndarray:
        """Velocity tracking error v - v_des [rad/s], (N, n)."""
        return self.v - self.v_des

    @property
    def joint_names(self) -> list[str]:
        """Joint names from ``meta`` (or j1..jn)."""
        names = self.meta.get("joint_names")
        return list(names) if names else [f"joint{i + 1}" for i in range(self.dof)]

    def load_robot(self) -> Any:
        """Rebuild the nominal :class:`~supertwist.Robot` from ``meta["robot"]``.

        ``meta["robot"]`` holds the keyword arguments of :func:`~supertwist.load_robot`
        (``source``, ``gravity``, ``lock_joints``, ``tip``, ``package_dirs``, ``xacro_args``);
        a run of a scenario file records the file's absolute path and the package folders it
        used, so this works from any directory.
        """
        from ..robot import load_robot

        spec = self.meta.get("robot")
        if not isinstance(spec, dict) or "source" not in spec:
            raise ConfigError("this result records no robot (meta['robot']); cannot rebuild it")
        return load_robot(
            spec["source"],
            lock_joints=spec.get("lock_joints"),
            gravity=float(spec.get("gravity", 9.81)),
            tip=spec.get("tip"),
            package_dirs=spec.get("package_dirs") or (),
            xacro_args=spec.get("xacro_args"),
        )

    def to_mcap(self, path: str | Path, health: Any = None) -> Path:
        """Write the run as an MCAP file of ROS 2 messages (Foxglove, PlotJuggler open it).

        The topics and messages are listed in :mod:`supertwist.sim.mcap_log`; ``health`` is an
        optional :class:`~supertwist.sim.health_log.HealthLog` of the run (the controller's
        health per period), else the health topic carries what the result holds. Needs the
        ``mcap`` extra.

        Returns:
            The path written (atomically).
        """
        from .mcap_log import write_mcap

        p = Path(path)
        if not p.parent.is_dir():
            raise ConfigError(f"{p}: the folder {p.parent} does not exist")
        atomic_write(p, lambda fh: write_mcap(self, fh, health))
        return p

    def save(self, directory: str | Path) -> Path:
        """Write ``result.npz`` (every signal) and then ``meta.json`` into ``directory``.

        Each file is written atomically; ``meta.json`` holds :attr:`meta`, the SHA-256 of
        ``result.npz`` (``result_sha256``) and ``complete`` (False when the run stopped early:
        ``meta["failure"]``, or an interrupt).

        Returns:
            The path of ``result.npz``.
        """
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        path = d / "result.npz"
        arrays = {k: getattr(self, k) for k in SIGNALS}
        atomic_write(path, lambda fh: np.savez_compressed(fh, **arrays))
        meta = dict(self.meta)
        meta.setdefault("complete", "failure" not in meta)
        meta["result_sha256"] = sha256_of(path)
        text = json.dumps(meta, indent=2, default=_jsonable) + "\n"
        atomic_write(d / "meta.json", lambda fh: fh.write(text.encode()))
        return path

    @classmethod
    def load(cls, directory: str | Path) -> SimResult:
        """Read a result written by :meth:`save` (a directory or the ``result.npz`` path).

        Raises:
            ConfigError: no result, a missing or corrupt ``meta.json``, a ``result.npz`` that
                does not match it (a mix of two runs), a corrupt or foreign file, or declared
                array sizes that do not match the file or would not fit in memory.
        """
        p = Path(directory)
        path = p if p.suffix == ".npz" else p / "result.npz"
        if not path.is_file():
            raise ConfigError(f"no result at {path}: run `supertwist run SCENARIO --out {p}` first")
        meta = _read_meta(path)
        want = meta.get("result_sha256")
        if want is not None and sha256_of(path) != want:
            raise ConfigError(
                f"{path} does not match {path.parent / 'meta.json'} (SHA-256): the folder mixes "
                "files of two runs, or the file is corrupt; rerun the simulation"
            )
        return cls(**_read_arrays(path), meta=meta)


def atomic_write(path: Path, write: Callable[[IO[bytes]], object]) -> None:
    """Write ``path`` whole or not at all: a unique temporary file, fsync, ``os.replace``.

    Args:
        path: the file to write.
        write: writes the content into the open binary file it is given.
    """
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)  # as open() would create it (mkstemp makes it 0600)
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def sha256_of(path: Path) -> str:
    """The SHA-256 of a file, hex."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def available_memory() -> int:
    """Bytes that may be allocated: ``$SUPERTWIST_MAX_MEMORY``, else the system's free memory."""
    env = os.environ.get("SUPERTWIST_MAX_MEMORY")
    if env:
        try:
            return int(float(env))
        except ValueError:
            raise ConfigError(f"$SUPERTWIST_MAX_MEMORY must be bytes, got {env!r}") from None
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return 2**62


def _read_meta(path: Path) -> dict[str, Any]:
    meta_path = path.parent / "meta.json"
    if not meta_path.is_file():
        raise ConfigError(
            f"{meta_path} is missing: the run writing {path.parent} did not finish (meta.json "
            "is written last); rerun the simulation"
        )
    try:
        meta = json.loads(meta_path.read_text(encoding="utf-8"))
    except (ValueError, OSError) as exc:
        raise ConfigError(f"{meta_path} is corrupt ({exc}); rerun the simulation") from None
    if not isinstance(meta, dict):
        raise ConfigError(f"{meta_path} is not a JSON object; rerun the simulation")
    return meta


def _read_arrays(path: Path) -> dict[str, np.ndarray]:
    """The signals of ``result.npz``, their headers checked before any array is allocated."""
    try:
        with zipfile.ZipFile(path) as zf:
            shapes = _check_headers(zf, path)
        total = sum(int(np.prod(s)) * 8 for s in shapes.values())
        if total > 0.8 * available_memory():
            raise ConfigError(
                f"{path} declares {total / 2**30:.3g} GiB of signals, more than the memory "
                "available; it is not a result this machine can load"
            )
        with np.load(path, allow_pickle=False) as data:
            return {k: np.array(data[k], dtype=float) for k in SIGNALS}
    except (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError, KeyError) as exc:
        raise ConfigError(f"{path} is corrupt or not a supertwist result ({exc})") from None


def _check_headers(zf: zipfile.ZipFile, path: Path) -> dict[str, tuple[int, ...]]:
    """Each signal's declared shape: float64, (N,) or (N, n), and as large as its member."""
    names = set(zf.namelist())
    missing = [k for k in SIGNALS if f"{k}.npy" not in names]
    if missing:
        raise ConfigError(f"{path} lacks the signals {missing}; not a supertwist result")
    shapes: dict[str, tuple[int, ...]] = {}
    for k in SIGNALS:
        info = zf.getinfo(f"{k}.npy")
        with zf.open(info) as fh:
            version = np.lib.format.read_magic(fh)
            read = (
                np.lib.format.read_array_header_1_0
                if version == (1, 0)
                else np.lib.format.read_array_header_2_0
            )
            shape, _, dtype = read(fh)
            header = fh.tell()
        if dtype != np.dtype("<f8") or dtype.hasobject:
            raise ConfigError(f"{path}: signal {k!r} has dtype {dtype}, not float64")
        if int(np.prod(shape)) * 8 != info.file_size - header:
            raise ConfigError(
                f"{path}: signal {k!r} declares shape {shape} ({int(np.prod(shape)) * 8} bytes) "
                f"but holds {info.file_size - header} bytes: the file is corrupt or forged"
            )
        shapes[k] = tuple(shape)
    n_t = shapes["t"]
    for k, shp in shapes.items():
        ok = shp == n_t if k == "t" else (len(shp) == 2 and shp[0] == n_t[0] and len(n_t) == 1)
        if not ok or shp != shapes["q"] and k != "t":
            raise ConfigError(f"{path}: signal {k!r} has shape {shp}; t has {n_t}")
    return shapes


def _jsonable(x: Any) -> Any:
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    return str(x)
