"""Module layout after the split: compatibility names, no robot <-> uncertainty cycle.

The sizes of every module and function are checked in tests/test_architecture.py.
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import numpy as np

import supertwist as st

SRC = Path(st.__file__).resolve().parent


def _imported_modules(path: Path) -> set[str]:
    """Relative module names imported anywhere in ``path`` (lazy and TYPE_CHECKING included)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level:
            if node.module:
                out.add(node.module)
            out.update(a.name for a in node.names)
    return out


def test_scenarios_package_keeps_its_names():
    scenarios = importlib.import_module("supertwist.scenarios")
    for name in ("Scenario", "build_scenario", "builtin_scenarios", "load_scenario"):
        assert hasattr(scenarios, name), name
    assert scenarios.__all__ == [
        "Scenario",
        "builtin_scenarios",
        "load_scenario",
        "parse_overrides",
    ]
    assert scenarios.Scenario is st.Scenario and scenarios.load_scenario is st.load_scenario


def test_control_gains_keeps_its_names():
    gains = importlib.import_module("supertwist.control.gains")
    derivation = importlib.import_module("supertwist.control.gains.derivation")
    auto = importlib.import_module("supertwist.control.gains.auto")
    assert sorted(gains.__all__) == [
        "AUTO",
        "DerivedGains",
        "Uncertainty",
        "derive_gains",
        "disturbance_bounds",
        "resolve_auto_gains",
        "surface_beta",
    ]
    for name in ("DerivedGains", "SampleFn", "Uncertainty", "derive_gains", "surface_beta"):
        assert getattr(gains, name) is getattr(derivation, name)
    for name in ("AUTO", "GAINS_KEYS", "disturbance_bounds", "needs_auto", "resolve_auto_gains"):
        assert getattr(gains, name) is getattr(auto, name)


def test_no_robot_uncertainty_cycle():
    assert not {"uncertainty"} & _imported_modules(SRC / "robot.py")
    for helper in ("_inertia.py", "_arm_model.py"):
        assert not {"robot", "uncertainty"} & _imported_modules(SRC / helper), helper


def test_perturb_is_robot_perturbed(paper_robot):
    from supertwist.uncertainty import perturb

    kw = {"mass_scale": {"joint1": 1.3}, "payload": (0.2, [0.0, 0.0, 0.1])}
    a = perturb(paper_robot, relative=0.2, seed=4, **kw)
    b = paper_robot.perturbed(relative=0.2, seed=4, **kw)
    q = np.array([0.3, -0.8])
    assert a.name == b.name == f"{paper_robot.name} (perturbed)"
    np.testing.assert_array_equal(a.mass_matrix(q), b.mass_matrix(q))
    np.testing.assert_array_equal(a.gravity_vector(q), b.gravity_vector(q))
