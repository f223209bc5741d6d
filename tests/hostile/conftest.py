"""Shared helpers of the hostile-input suite: a snapshot of a directory tree."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from supertwist.robots import paper_urdf_path


def snapshot(root: Path) -> dict[str, str]:
    """Relative path -> sha256 of every file under ``root``.

    Directories show as "<dir>", FIFOs and other special files as "<special>" (never read).
    """
    out: dict[str, str] = {}
    if not root.exists():
        return out
    for p in sorted(root.rglob("*")):
        rel = str(p.relative_to(root))
        if p.is_dir():
            out[rel] = "<dir>"
        elif p.is_file():
            out[rel] = hashlib.sha256(p.read_bytes()).hexdigest()
        else:
            out[rel] = "<special>"
    return out


@pytest.fixture
def paper_xml() -> str:
    """The paper arm's URDF text (a valid 2-DOF model to corrupt)."""
    return paper_urdf_path().read_text()


@pytest.fixture
def unchanged(tmp_path):
    """Assert at the end of the test that nothing under tmp_path changed."""
    before = snapshot(tmp_path)
    yield tmp_path
    assert snapshot(tmp_path) == before
