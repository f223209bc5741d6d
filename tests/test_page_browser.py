"""The playback page in headless Chromium: packed scene, legend, time bar, ghost, floor.

* the packed page (meshes stored once, gzip) draws exactly what the unpacked page (one base64
  string per command, the format of earlier releases) draws, at the default camera;
* the time bar says the recorded time of the paused frame, the legend names the robot;
* a ghost that coincides with the robot leaves no trace (no z-fighting speckles);
* the floor is seen from above, as a floor, under the robot.
"""

from __future__ import annotations

import subprocess
import tempfile
from pathlib import Path

import meshcat
import numpy as np
import pytest
from meshcat.servers.zmqserver import VIEWER_ROOT

from .test_viz import load, make_result
from .test_viz_browser import BROWSER_FLAGS, _rgb, chromium, screenshot_static  # noqa: F401

viz = pytest.importorskip("supertwist.viz")
from supertwist.viz import page as vpage  # noqa: E402
from supertwist.viz import scene as vscene  # noqa: E402
from supertwist.viz.static import RecordingWindow  # noqa: E402

pytestmark = pytest.mark.browser

#: screen areas of the page's own overlays (legend, time bar, MeshCat's control button)
OVERLAYS = [(slice(0, 110), slice(0, 260)), (slice(700, 768), slice(0, 1024)),
            (slice(0, 24), slice(760, 1024))]  # fmt: skip


def scene_window(robot, result, paused_at=None, drop_ghost=False) -> tuple[RecordingWindow, str]:
    w = RecordingWindow()
    vis = meshcat.Visualizer(window=w)
    vscene.build_result_scene(vis, robot, result, play=paused_at is None)
    if drop_ghost:
        vis[f"{vscene.ROOT}/ghost"].delete()
    script = ""
    if paused_at is not None:
        x = paused_at - float(result.t[0])
        script = (f"viewer.animator.play(); viewer.animator.seek({x}); viewer.animator.pause();"
                  f"viewer.animator.display_progress({x});")  # fmt: skip
    return w, script


def unpacked_page(w: RecordingWindow, script: str) -> str:
    """The page as earlier releases wrote it: every command a base64 string, nothing shared."""
    return vpage.unpacked_page_html((Path(VIEWER_ROOT) / "main.min.js").read_text(),
                                    w.commands(), script)  # fmt: skip


def masked(img: np.ndarray) -> np.ndarray:
    rgb = _rgb(img).copy()
    for rows, cols in OVERLAYS:
        rgb[rows, cols] = 0.0
    return rgb


def differing(a: np.ndarray, b: np.ndarray) -> int:
    return int(np.count_nonzero(np.abs(masked(a) - masked(b)).max(axis=2) > 0.05))


def dom(chromium_exe: str, page: Path) -> str:
    with tempfile.TemporaryDirectory() as profile:
        out = subprocess.run(
            [chromium_exe, *BROWSER_FLAGS, f"--user-data-dir={profile}", "--dump-dom",
             "--virtual-time-budget=8000", page.resolve().as_uri()],
            capture_output=True, timeout=60, check=True,
        )  # fmt: skip
    return out.stdout.decode()


@pytest.fixture(scope="module")
def panda():
    return load("panda", 9.81)


@pytest.fixture(scope="module")
def shots(chromium, panda, tmp_path_factory):  # noqa: F811
    """Screenshots of panda pages paused at 0.7 s: each scene written packed or unpacked."""
    tmp = tmp_path_factory.mktemp("pages")
    apart = make_result(panda, "panda", duration=2.0)  # q_des ahead of q: the ghost shows
    same = make_result(panda, "panda", duration=2.0)
    same.q_des[:] = same.q
    out, sizes = {}, {}
    for name, result, drop, packed in (
        ("unpacked", apart, False, False),
        ("packed", apart, False, True),
        ("coincident", same, False, True),
        ("no ghost", same, True, True),
    ):
        w, script = scene_window(panda, result, paused_at=0.7, drop_ghost=drop)
        page = tmp / f"{name}.html"
        page.write_text(w.html(script) if packed else unpacked_page(w, script))
        sizes[name] = page.stat().st_size
        out[name] = screenshot_static(chromium, page, tmp / f"{name}.png")
    return out, sizes


def test_packed_page_draws_what_the_unpacked_page_draws(shots):
    img, sizes = shots
    assert sizes["packed"] < 0.35 * sizes["unpacked"]  # meshes once, compressed
    assert np.count_nonzero(masked(img["unpacked"]).max(axis=2) < 0.6) > 5000  # a robot
    assert differing(img["unpacked"], img["packed"]) < 50  # the same picture


def test_a_coincident_ghost_leaves_no_trace(shots):
    """q_des = q: the page with the ghost looks like the page without it (no z-fighting)."""
    img, _ = shots
    assert differing(img["coincident"], img["no ghost"]) < 200
    # and the ghost is drawn where it differs from the robot
    assert differing(img["packed"], img["no ghost"]) > 2000


def test_the_time_bar_and_the_legend(chromium, tmp_path):  # noqa: F811
    robot = load("paper_2dof", 9.8)
    result = make_result(robot, "paper_2dof", duration=10.0)
    page = viz.write_html(result, robot, tmp_path / "p.html", paused_at=2.5, speed=2.0)
    html = dom(chromium, page)
    assert 'data-loaded="1"' in html
    assert '<span id="st-time">t = 2.50 s / 10.00 s</span>' in html
    assert "paper_2dof at the recorded q" in html and "ghost at desired q_des" in html
    assert '<button id="st-play">play</button>' in html  # paused


def test_the_floor_is_seen_from_above(chromium, panda, tmp_path):  # noqa: F811
    """Floor lines cover the lower part of the view, below the robot, and not the top."""
    result = make_result(panda, "panda", duration=2.0)
    w, script = scene_window(panda, result, paused_at=0.7, drop_ghost=True)
    vis = meshcat.Visualizer(window=w)
    vis[f"{vscene.ROOT}/robot"].delete()
    vis[f"{vscene.ROOT}/paths"].delete()
    vis["/Axes"].set_property("visible", False)
    p = tmp_path / "floor.html"
    p.write_text(w.html(script))
    rgb = masked(screenshot_static(chromium, p, tmp_path / "floor.png"))[110:700]
    bg = np.median(rgb, axis=1, keepdims=True)  # each row's background
    rows = (np.abs(rgb - bg).max(axis=2) > 0.08).sum(axis=1)
    lower, upper = rows[len(rows) // 2 :], rows[: len(rows) // 4]
    assert np.count_nonzero(lower > 8) > 0.9 * len(lower)  # grid lines cross every lower row
    assert upper.sum() < 0.05 * lower.sum()  # the floor is below the horizon
