"""The second URDF reader (yourdfpy): each link's inertial parameters, read independently.

A URDF is read twice, by urdfdom (through Pinocchio) and by yourdfpy, and the two readings of
every link's inertial parameters must agree (:mod:`supertwist._arm_model`). What yourdfpy read
is kept in the user's cache folder, keyed by the SHA-256 of the URDF text and yourdfpy's
version: a later process loading the same file uses it instead of importing yourdfpy (about
1.5 s, with trimesh and scipy), which is most of a warm start-up.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.metadata
import io
import json
import logging
import os
import warnings
from pathlib import Path

import numpy as np

from . import _urdf
from ._kernel_cache import kernel_cache_dir
from .errors import URDFError

__all__ = ["LinkInertia", "second_reader", "second_reading_cache"]

#: one link's inertial parameters: mass [kg], centre of mass (3,) [m] and rotational inertia
#: about it (3, 3) [kg m^2], both in the link frame
LinkInertia = tuple[float, np.ndarray, np.ndarray]


def second_reader(src: _urdf.URDFSource) -> dict[str, LinkInertia]:
    """Each link's inertial parameters as yourdfpy (an independent URDF parser) reads them.

    What yourdfpy read is kept in the user's cache folder, keyed by the SHA-256 of the URDF
    text and yourdfpy's version (:func:`second_reading_cache`): a later process loading the
    same file uses it instead of importing yourdfpy (about 1.5 s with trimesh and scipy).

    Args:
        src: the URDF source (already checked by :func:`supertwist._urdf.validate`).

    Returns:
        Link name -> (mass, centre of mass, inertia about it), for the links with an
        ``<inertial>``; frames in the link frame.

    Raises:
        URDFError: yourdfpy cannot read the file.
    """
    path = second_reading_cache(src.xml)
    if path is not None and path.is_file():
        try:
            return {k: (float(m), np.array(c, float), np.array(i, float))
                    for k, (m, c, i) in json.loads(path.read_text()).items()}  # fmt: skip
        except (OSError, ValueError, TypeError):
            pass  # (an unreadable entry is read again)
    out = _read_with_yourdfpy(src)
    if path is not None:
        text = json.dumps({k: [m, c.tolist(), i.tolist()] for k, (m, c, i) in out.items()})
        with contextlib.suppress(OSError):
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(f".{path.name}.{os.getpid()}")
            tmp.write_text(text)
            os.replace(tmp, path)
    return out


def second_reading_cache(xml: str) -> Path | None:
    """The cache file of the second reader's result for this URDF text (None: caching off)."""
    folder = kernel_cache_dir()
    if folder is None:
        return None
    try:
        version = importlib.metadata.version("yourdfpy")
    except importlib.metadata.PackageNotFoundError:
        version = "?"
    key = hashlib.sha256(f"{version}\n{xml}".encode()).hexdigest()[:32]
    return folder.parent / "urdf" / f"{key}.json"


def _read_with_yourdfpy(src: _urdf.URDFSource) -> dict[str, LinkInertia]:
    import yourdfpy

    logging.getLogger("yourdfpy").setLevel(logging.ERROR)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            u = yourdfpy.URDF.load(
                io.BytesIO(src.xml.encode("utf-8")), build_scene_graph=False, load_meshes=False
            )
    except Exception as exc:  # noqa: BLE001 - any failure of the second reader is the file's
        raise URDFError(
            f"the second URDF reader (yourdfpy) cannot read it: {type(exc).__name__}: {exc}",
            source=src.label,
        ) from None
    out: dict[str, LinkInertia] = {}
    for link in u.robot.links:
        ine = link.inertial
        if ine is None:
            continue
        T = np.eye(4) if ine.origin is None else np.asarray(ine.origin, dtype=float)
        inertia = np.zeros((3, 3)) if ine.inertia is None else np.asarray(ine.inertia, float)
        R = T[:3, :3]
        out[link.name] = (float(ine.mass or 0.0), T[:3, 3].copy(), R @ inertia @ R.T)
    return out
