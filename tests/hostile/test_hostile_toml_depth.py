"""Deeply nested TOML trees: a clean ConfigError (and exit 2), never a RecursionError.

A scenario needs three levels of tables and arrays; more than ``MAX_DEPTH`` (32) below the
root is refused, in a scenario file and in a ``--set``, whether Python's parser would recurse
too deep (100 000 brackets) or not (40).
"""

from __future__ import annotations

import pytest

import supertwist as st
from supertwist.cli import main
from supertwist.scenarios.config import MAX_DEPTH

from .conftest import snapshot

DEEP_FILES = {
    "arrays-40": "a = " + "[" * 40 + "]" * 40,
    "arrays-100000": "a = " + "[" * 100_000 + "]" * 100_000,
    "inline-tables-40": "a = " + "{b = " * 40 + "1" + "}" * 40,
    "inline-tables-5000": "a = " + "{b = " * 5000 + "1" + "}" * 5000,
    "table-header-5000": "[" + ".".join(["a"] * 5000) + "]\nx = 1",
    "dotted-key-5000": ".".join(["a"] * 5000) + " = 1",
    "array-of-tables-40": "[[" + ".".join(["a"] * 40) + "]]\nx = 1",
}


@pytest.mark.parametrize("name", sorted(DEEP_FILES))
def test_deep_scenario_file_is_refused(name, tmp_path):
    f = tmp_path / "deep.toml"
    f.write_text(DEEP_FILES[name])
    with pytest.raises(st.ConfigError, match=f"nested more than {MAX_DEPTH} deep"):
        st.load_scenario(f)


DEEP_SETS = {
    "value-40": "duration=" + "[" * 40 + "]" * 40,
    "value-100000": "duration=" + "[" * 100_000 + "]" * 100_000,
    "inline-table-5000": "plant=" + "{b = " * 5000 + "1" + "}" * 5000,
    "key-5000": ".".join(["a"] * 5000) + "=1",
}


@pytest.mark.parametrize("name", sorted(DEEP_SETS))
def test_deep_set_is_refused(name):
    with pytest.raises(st.ConfigError, match=f"--set .*nested more than {MAX_DEPTH} deep"):
        st.load_scenario("paper", [DEEP_SETS[name]])


def test_the_depth_limit_is_where_it_says(tmp_path):
    """32 levels below the root pass the reader (and fail on the unknown key); 33 do not."""
    f = tmp_path / "deep.toml"
    f.write_text("zz = " + "[" * MAX_DEPTH + "]" * MAX_DEPTH)
    with pytest.raises(st.ConfigError, match=r"unknown scenario keys \['zz'\]"):
        st.load_scenario(f)
    f.write_text("zz = " + "[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1))
    with pytest.raises(st.ConfigError, match="nested more than"):
        st.load_scenario(f)


@pytest.mark.parametrize("command", ["run", "check-gains", "compare", "sweep"])
def test_cli_on_a_deep_scenario_exits_2(command, tmp_path, capsys):
    f = tmp_path / "deep.toml"
    f.write_text(DEEP_FILES["arrays-100000"])
    before = snapshot(tmp_path)
    argv = [command, str(f)] + (
        ["--out", str(tmp_path / "out")] if command != "check-gains" else []
    )
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("supertwist: error:") and "nested more than" in err
    assert "Traceback" not in err
    assert snapshot(tmp_path) == before
