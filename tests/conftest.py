from __future__ import annotations

import warnings
from pathlib import Path

import pytest

import supertwist as st

ROOT = Path(__file__).resolve().parents[1]
PAPER_URDF = ROOT / "urdf" / "paper_2dof.urdf"

_CACHE: dict[str, st.Robot] = {}


def cached_robot(name: str) -> st.Robot:
    """Heavy models load once per session; tests must not mutate them."""
    if name not in _CACHE:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", st.MissingMeshWarning)
            _CACHE[name] = st.load_robot(name)
    return _CACHE[name]


@pytest.fixture(scope="session")
def paper_robot() -> st.Robot:
    return st.load_robot(PAPER_URDF, gravity=9.8)


@pytest.fixture(scope="session")
def panda() -> st.Robot:
    return cached_robot("panda")


@pytest.fixture(scope="session")
def kinova() -> st.Robot:
    return cached_robot("kinova")
