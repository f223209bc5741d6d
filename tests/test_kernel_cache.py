"""Composed kernels are compiled once per machine: a second process loads them from disk.

Each test points ``SUPERTWIST_CACHE_DIR`` at its own folder, so that nothing depends on what an
earlier run left in the user's cache.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import supertwist as st
from supertwist import _kernel_cache as kc
from supertwist._jit import compose
from supertwist.control.period import _build_period, no_step
from supertwist.control.surfaces.base import no_advance, with_state

PROBE = """
import json, sys
import supertwist as st
sc = st.load_scenario("paper", ["duration=0.01"])
from supertwist._jit import _COMPOSED
stats = {}
for key, kern in _COMPOSED.items():
    disp = kern._compiled
    if disp is not None:
        stats[key[0].__name__] = [sum(disp.stats.cache_hits.values()),
                                  sum(disp.stats.cache_misses.values())]
print(json.dumps({"stats": stats, "module": type(sc.controller).law.__module__}))
"""


def _probe(cache: Path) -> dict:
    env = {**os.environ, "SUPERTWIST_CACHE_DIR": str(cache)}
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True,
                         timeout=600, check=True)  # fmt: skip
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_a_second_process_loads_the_period_kernel_from_disk(tmp_path):
    first = _probe(tmp_path)["stats"]
    assert first["_build_period"][1] >= 1  # compiled: a cache miss
    files = sorted(p.name for p in tmp_path.glob("supertwist_kernel_*.py"))
    assert files and list((tmp_path / "__pycache__").glob("*.nbi"))
    second = _probe(tmp_path)["stats"]
    assert second["_build_period"] == [1, 0]  # loaded, not compiled
    assert sorted(p.name for p in tmp_path.glob("supertwist_kernel_*.py")) == files


def test_the_generated_module_is_named_by_what_its_code_depends_on(tmp_path, monkeypatch):
    monkeypatch.setenv("SUPERTWIST_CACHE_DIR", str(tmp_path))
    parts = (no_step, with_state(st.LinearSurface), no_advance, st.NTSTController.law)
    made = kc._source(_build_period, parts)
    assert made is not None
    text, name = made
    assert name == "period" and "law = _resolve(('attr', 'supertwist.control.laws.ntstc'" in text
    other = (no_step, with_state(st.LinearSurface), no_advance, st.NTSTController.law_implicit)
    assert kc._digest(text, parts) != kc._digest(kc._source(_build_period, other)[0], other)


def test_a_plugin_file_edit_gives_a_new_module(tmp_path, monkeypatch):
    from supertwist.plugins import load_plugin

    monkeypatch.setenv("SUPERTWIST_CACHE_DIR", str(tmp_path / "cache"))
    src = (
        Path(__file__).resolve().parents[1] / "examples" / "extending" / "real_exponent_surface.py"
    )
    mod = load_plugin(str(src))
    surf = with_state(mod.RealExponentTerminalSurface)
    parts = (no_step, surf, no_advance, st.NTSTController.law)
    text = kc._source(_build_period, parts)[0]
    before = kc._digest(text, parts)
    kc._file_digest.cache_clear()
    monkeypatch.setattr(kc, "_file_digest", lambda m: "edited" if "plugin" in m else "")
    assert kc._digest(text, parts) != before


def test_caching_off_or_an_unlocatable_part_compiles_the_closure(tmp_path, monkeypatch):
    monkeypatch.setenv("SUPERTWIST_CACHE_DIR", "off")
    assert kc.cached_composition(_build_period, (no_step, no_advance, no_advance, no_step)) is None
    monkeypatch.setenv("SUPERTWIST_CACHE_DIR", str(tmp_path))

    def local_law(X, j, e, ev, s, ds, drift, ad, h, hold, P):
        return ad, s

    assert kc.locator_of(local_law) is None
    assert (
        kc.cached_composition(_build_period, (no_step, no_advance, no_advance, local_law)) is None
    )
    k = compose(_build_period, no_step, with_state(st.LinearSurface), no_advance, local_law)
    assert k.plain.__code__.co_freevars  # (the closure itself)
    assert not list(tmp_path.glob("*.py"))


READER = """
import sys
import supertwist as st
st.load_robot("panda")
print("yourdfpy" in sys.modules)
"""


def test_a_urdf_read_once_is_not_read_by_yourdfpy_again(tmp_path):
    """The second reader's result is kept by the URDF's hash: a later process skips yourdfpy."""
    env = {**os.environ, "SUPERTWIST_CACHE_DIR": str(tmp_path / "kernels")}
    run = [sys.executable, "-c", READER]
    first = subprocess.run(run, env=env, capture_output=True, text=True, timeout=300, check=True)
    assert first.stdout.strip() == "True"
    assert len(list((tmp_path / "urdf").glob("*.json"))) == 1
    again = subprocess.run(run, env=env, capture_output=True, text=True, timeout=300, check=True)
    assert again.stdout.strip() == "False"
