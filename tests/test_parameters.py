"""Each component's parameters are declared once; the schema, to_config, the constructor and the
docs all agree with that declaration.

For every registered built-in surface, observer, controller, trajectory and disturbance term:

* the constructor's signature is the spec's (names, order, defaults);
* ``to_config`` writes only declared keys, and the schema accepts the table it writes, which
  rebuilds the same component (the TOML round trip);
* the schema types every declared key (a quoted number is refused, naming the key): a
  component missing from a hand-kept schema (the fast surface and the filtering observer once
  were) fails here;
* an unknown key is refused, with the valid keys named, from Python and from the command line
  (``supertwist: error:``, exit 2);
* docs/parameters.md is the page the specs generate, so every parameter has its docs row.
"""

from __future__ import annotations

import inspect
from pathlib import Path

import pytest

import supertwist as st
from supertwist.cli import main
from supertwist.control.registry import CONTROLLERS, controller_spec
from supertwist.params import SchemaError
from supertwist.scenarios.reference import builtin, parameter_reference
from supertwist.sim.disturbances import DISTURBANCES
from supertwist.sim.trajectories import TRAJECTORIES

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "parameters.md"

SURFACES = [n for n, c in st.SURFACES.items() if builtin(c)]
OBSERVERS = [n for n, c in st.OBSERVERS.items() if builtin(c)]
CTRLS = [n for n, f in CONTROLLERS.items() if builtin(f)]
TRAJS = [n for n, c in TRAJECTORIES.items() if builtin(c)]
DISTS = [n for n, c in DISTURBANCES.items() if builtin(c) and n != "urdf-friction"]


@pytest.fixture(scope="module")
def paper():
    return st.load_scenario("paper", ["duration=0.01"])


def _numeric(spec):
    return [p for p in spec if p.type.lo is not None or p.type.expected.startswith("a number")]


def test_the_docs_page_is_the_one_the_specs_generate():
    assert PAGE.read_text() == parameter_reference(), (
        "docs/parameters.md is stale: python -m supertwist.scenarios.reference > docs/parameters.md"
    )


def test_every_parameter_has_its_docs_row():
    text = PAGE.read_text()
    tables = {"[surface]": (st.SURFACES, SURFACES), "[observer]": (st.OBSERVERS, OBSERVERS),
              "[trajectory]": (TRAJECTORIES, TRAJS)}  # fmt: skip
    for table, (reg, names) in tables.items():
        for name in names:
            section = text.split(f"### `{table}` type `{name}`", 1)[1].split("\n### ", 1)[0]
            for p in reg.get(name).spec:
                assert f"| `{p.name}` |" in section, (table, name, p.name)
    for name in CTRLS:
        section = text.split(f'### `controller_type = "{name}"`', 1)[1].split("\n### ", 1)[0]
        for p in controller_spec(name):
            assert f"| `{p.name}` |" in section, (name, p.name)


@pytest.mark.parametrize("name", SURFACES)
def test_surface_signature_to_config_and_schema_agree(name, paper):
    cls = st.SURFACES.get(name)
    sig = inspect.signature(cls)
    assert list(sig.parameters) == cls.spec.names
    for p in cls.spec:
        assert sig.parameters[p.name].default == p.default
    cfg = cls().to_config()
    assert set(cfg) - {"type"} <= set(cls.spec.names)
    sc = st.load_scenario("paper", {"duration": 0.01, "surface": cfg})
    assert sc.controller.surface.to_config() == cfg
    _schema_types_every_key("surface", {"type": name}, cls.spec)


@pytest.mark.parametrize("name", OBSERVERS)
def test_observer_signature_to_config_and_schema_agree(name, paper):
    cls = st.OBSERVERS.get(name)
    sig = inspect.signature(cls)
    assert list(sig.parameters) == ["robot", "dt", *cls.spec.names]
    obs = cls(paper.robot, 1e-4)
    cfg = obs.to_config()
    assert set(cfg) - {"type"} <= set(cls.spec.names)
    sc = st.load_scenario("paper", {"duration": 0.01, "observer": cfg})
    assert sc.controller.observer.to_config() == cfg
    _schema_types_every_key("observer", {"type": name}, cls.spec)


@pytest.mark.parametrize("name", CTRLS)
def test_controller_table_is_typed_by_its_factorys_spec(name, paper):
    spec = controller_spec(name)
    assert spec is not None, f"{name}: register it with spec=..."
    ctrl = paper.make_controller(name)  # (the defaults build)
    assert ctrl is not None
    for p in _numeric(spec):
        for where, over in (
            (f"controller.{name}.{p.name}", {"controller": {name: {p.name: "1"}}}),
            (f"controller.{p.name}", {"controller_type": name, "controller": {p.name: "1"}}),
        ):
            with pytest.raises(SchemaError, match=rf"{where}: expected .*'1' \(a string\)"):
                st.load_scenario("paper", over)
    with pytest.raises(st.ConfigError, match=rf"\[controller.{name}\] has unknown keys \['zz'\]"):
        st.load_scenario("paper", {"controller": {name: {"zz": 1}}})


@pytest.mark.parametrize("name", TRAJS)
def test_trajectory_table_is_typed_by_its_spec(name):
    _schema_types_every_key("trajectory", {"type": name}, TRAJECTORIES.get(name).spec)


@pytest.mark.parametrize("name", DISTS)
def test_disturbance_table_is_typed_by_its_spec(name):
    spec = DISTURBANCES.get(name).spec
    for p in _numeric(spec):
        with pytest.raises(SchemaError, match=rf"disturbances\[0\]\.{p.name}: expected"):
            st.load_scenario("paper", {"disturbances": [{"type": name, p.name: "1"}]})
    with pytest.raises(st.ConfigError, match=r"disturbances\[0\] has unknown keys \['zz'\]"):
        st.load_scenario("paper", {"disturbances": [{"type": name, "zz": 1}]})


def _schema_types_every_key(table, base, spec):
    for p in _numeric(spec):
        with pytest.raises(SchemaError, match=rf"{table}\.{p.name}: expected .*'1' \(a string\)"):
            st.load_scenario("paper", {table: {**base, p.name: "1"}})
    with pytest.raises(st.ConfigError, match=rf"\[{table}\] has unknown keys \['zz'\]; valid"):
        st.load_scenario("paper", {table: {**base, "zz": 1}})


@pytest.mark.parametrize(
    ("key", "valid"),
    [
        ("surface.pp=3", "'beta', 'p', 'q'"),
        ("observer.LL=3", "'L', 'discretization', 'gains', 'lambdas'"),
        ("controller.CC=3", "'C', 'band', 'compensation'"),
        ("controller.smc-sign.KK=3", "'K', 'compensation'"),
        ("trajectory.freq=3", "'amplitude', 'frequency', 'offset', 'phase'"),
        ("sensor.noise=3", "'noise_std', 'resolution', 'seed'"),
        ("gains.margn=3", "'margin'"),
    ],
)
def test_every_unknown_key_is_a_usage_error_naming_the_valid_keys(key, valid, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["run", "paper", "--quiet", "--no-figures", "--out", str(out), "--set", key]) == 2
    err = capsys.readouterr().err
    assert err.startswith("supertwist: error:") and "Traceback" not in err
    assert "has unknown keys" in err and "valid keys" in err and valid in err, err
    assert not out.exists()


def test_a_constructor_keyword_that_is_not_a_parameter_names_the_valid_ones(paper):
    with pytest.raises(
        st.ConfigError, match="surface 'linear' has no parameter 'lamda'; valid: lam"
    ):
        st.LinearSurface(lamda=3.0)
    with pytest.raises(st.ConfigError, match="has no parameter 'l'; valid: L, gains"):
        st.HOSMObserver(paper.robot, 1e-4, l=3.0)
    with pytest.raises(st.ConfigError, match="'auto' is derived when a scenario is built"):
        st.HOSMObserver(paper.robot, 1e-4, L="auto")
