"""The page's packing: every command rebuilt byte for byte, each mesh stored once."""

from __future__ import annotations

import functools
import gzip
import hashlib

import meshcat
import umsgpack

from supertwist.viz import page as vpage
from supertwist.viz import scene as vscene
from supertwist.viz.static import RecordingWindow

from .test_viz import load, make_result


@functools.cache
def _scene(source: str) -> list[bytes]:
    robot = load(source)
    w = RecordingWindow()
    vscene.build_result_scene(meshcat.Visualizer(window=w), robot, make_result(robot, source, 1.0))
    return w.commands()


def _rebuilt(payload: bytes, index: list[list[list[int]]]) -> list[bytes]:
    data = gzip.decompress(payload)
    return [b"".join(data[o : o + n] for o, n in parts) for parts in index]


def test_every_command_is_rebuilt_exactly():
    for source in ("panda", "paper_2dof"):
        cmds = _scene(source)
        payload, index = vpage.pack_commands(cmds)
        assert _rebuilt(payload, index) == cmds


def test_each_mesh_is_stored_once():
    cmds = _scene("panda")
    payload, _ = vpage.pack_commands(cmds)
    data = gzip.decompress(payload)
    meshes = {}
    for c in cmds:
        for v in vpage._long_values(umsgpack.unpackb(c)):  # noqa: SLF001
            meshes[hashlib.sha256(v).hexdigest()] = v
    once = sum(len(v) for v in meshes.values())
    everywhere = sum(len(v) for c in cmds for v in vpage._long_values(umsgpack.unpackb(c)))
    assert everywhere > 1.8 * once  # robot and ghost carry the same meshes
    assert len(data) < sum(map(len, cmds)) - everywhere + once + 1000  # each stored once
    for v in meshes.values():
        assert data.count(v) == 1


def test_the_page_holds_the_legend_and_the_payload():
    legend = vpage.Legend("panda", vscene.GHOST_RGBA, 0xE4572E, 0x2E86E4, t0=0.5, speed=2.0)
    html = vpage.page_html("/* viewer */", _scene("paper_2dof"), legend, title="a <b>")
    assert "panda at the recorded q" in html and "ghost at desired q_des" in html
    assert "var T0 = 0.5, SPEED = 2.0;" in html and "<title>a &lt;b&gt;</title>" in html
    assert 'id="st-scrub"' in html and "DecompressionStream" in html
