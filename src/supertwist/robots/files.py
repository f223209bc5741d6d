"""Reading description files safely: regular files below a size cap, checked before opening."""

from __future__ import annotations

import stat
from pathlib import Path

__all__ = ["read_regular_file"]


def read_regular_file(path: Path, limit: int, what: str) -> bytes:
    """The bytes of ``path`` when it is a regular file of at most ``limit`` bytes.

    The file is checked with ``stat`` before it is opened, so a FIFO, a device (``/dev/zero``)
    or a directory is refused without blocking or reading.

    Args:
        path: the file.
        limit: the size cap [bytes].
        what: what the file is, for messages (e.g. ``"URDF"``).

    Raises:
        FileNotFoundError: no such file.
        ValueError: not a regular file, or larger than ``limit``.
        OSError: the file cannot be read.
    """
    st_ = path.stat()
    if stat.S_ISDIR(st_.st_mode):
        raise ValueError(f"is a directory, not a {what} file")
    if not stat.S_ISREG(st_.st_mode):
        raise ValueError(f"is not a regular file (a device, FIFO or socket); give a {what} file")
    if st_.st_size > limit:
        raise ValueError(f"is {st_.st_size} bytes, more than the {limit}-byte cap for a {what}")
    with open(path, "rb") as fh:
        data = fh.read(limit + 1)
    if len(data) > limit:
        raise ValueError(f"grew beyond the {limit}-byte cap for a {what} while being read")
    return data
