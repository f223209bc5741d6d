"""Plugins in the open: where they come from, what they may replace, how their errors read.

A plugin is code: these tests load small ones written into a temporary folder, through
``--plugin``, ``$SUPERTWIST_PLUGINS`` and an installed package's entry point (a ``.dist-info``
folder on ``PYTHONPATH``, as pip would leave it).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import supertwist as st
from supertwist.plugins import PluginError, load_plugin
from supertwist.registry import Registry, replacements

SURFACE = """
from supertwist import SURFACES, Surface
from supertwist.params import Param, Spec, num

SPEC = Spec(Param("lam", num(0, open_lo=True), "bandwidth", "1/s", 5.0, row=True))
R = SPEC.rows


@SURFACES.register("ep-linear", "a linear surface from an installed package")
class EPLinear(Surface):
    spec = SPEC

    @staticmethod
    def kernel(e, ev, P, j):
        lam = P[R.lam, j]
        return e + ev / lam, 1.0 / lam, lam * ev
"""


def _cli(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "supertwist.cli", *args], capture_output=True, text=True,
        timeout=300, check=False, env={**os.environ, **(env or {})},
    )  # fmt: skip


def test_a_plugin_that_raises_is_an_error_naming_the_file(tmp_path):
    bad = tmp_path / "broken_plugin.py"
    bad.write_text("raise RuntimeError('the plugin is broken')\n")
    with pytest.raises(PluginError, match=r"plugin .*broken_plugin.py: raised RuntimeError: the"):
        load_plugin(str(bad))
    proc = _cli("--plugin", str(bad), "robots")
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.startswith("supertwist: error: plugin") and "Traceback" not in proc.stderr
    assert "broken_plugin.py" in proc.stderr and "RuntimeError" in proc.stderr


def test_a_plugin_may_not_silently_replace_a_registered_name():
    reg: Registry[type] = Registry("widget")

    @reg.register("a")
    class A:
        pass

    with pytest.raises(st.ConfigError, match=r"widget 'a' is already registered .*replace=True"):

        @reg.register("a")
        class B:
            pass

    @reg.register("a", replace=True)
    class C:
        pass

    assert reg.get("a") is C
    assert any(r.startswith("widget a: ") and r.endswith(".C") for r in replacements())


def test_replacing_the_builtin_ntstc_is_refused_then_named_in_meta_json(tmp_path):
    plugin = tmp_path / "my_ntstc.py"
    plugin.write_text(
        "from supertwist.control.laws.factories import ntstc_factory\n"
        "from supertwist.control.registry import register_controller\n"
        "mine = lambda r, dt, c: ntstc_factory(r, dt, c)\n"
        "register_controller('ntstc', 'my NTSTC'{replace})(mine)\n"
    )
    text = plugin.read_text()
    plugin.write_text(text.replace("{replace}", ""))
    proc = _cli("--plugin", str(plugin), "robots")
    assert proc.returncode == 2 and "controller 'ntstc' is already registered" in proc.stderr
    plugin.write_text(text.replace("{replace}", ", replace=True"))
    out = tmp_path / "run"
    proc = _cli("--plugin", str(plugin), "run", "paper", "--set", "duration=0.05", "--quiet",
                "--no-figures", "--out", str(out))  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    meta = json.loads((out / "meta.json").read_text())
    assert any(r.startswith("controller ntstc: ") for r in meta["replaced_components"])


def test_an_installed_packages_entry_point_is_loaded_by_the_command_line(tmp_path):
    (tmp_path / "ep_surface.py").write_text(SURFACE)
    dist = tmp_path / "ep_surface-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: ep-surface\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[supertwist.plugins]\nep = ep_surface\n")
    env = {"PYTHONPATH": str(tmp_path) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    out = tmp_path / "run"
    args = ["--set", "duration=0.05", "--quiet", "--no-figures", "--out", str(out)]
    proc = _cli("run", "paper", "--set", "surface.type='ep-linear'", "--set", "surface.lam=4",
                *args, env=env)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert 'type = "ep-linear"' in (out / "scenario.toml").read_text()
    proc = _cli("run", "paper", "--set", "surface.type='ep-linear'", "--set", "surface.lam=-1",
                "--quiet", "--out", str(tmp_path / "bad"), env=env)  # fmt: skip
    assert proc.returncode == 2 and "surface.lam: expected a number > 0" in proc.stderr
    without = _cli("run", "paper", "--set", "surface.type='ep-linear'", "--quiet",
                   "--out", str(tmp_path / "none"))  # fmt: skip
    assert without.returncode == 2 and "unknown surface type 'ep-linear'" in without.stderr


def test_the_help_says_a_plugin_is_code(capsys):
    from supertwist.cli import build_parser

    text = build_parser().format_help()
    assert "runs with your rights" in text and "supertwist.plugins" in text
    assert Path(st.plugins.__file__).read_text().count("runs it with the") == 1
