"""The 3D playback in a real (headless) Chromium: static pages and the live server.

Needs Debian's ``chromium``; skipped without it locally, a failure when the ``CI`` variable is
set (CI installs it: see .ci/run).
"""

from __future__ import annotations

import asyncio
import base64
import io
import json
import os
import shutil
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread, imsave

from .test_viz import listening_sockets, load, make_result, port_is_free

viz = pytest.importorskip("supertwist.viz")

pytestmark = pytest.mark.browser

BROWSER_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--use-gl=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]


@pytest.fixture(scope="module")
def chromium() -> str:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed; CI must `apt-get install -y chromium`")
        pytest.skip("chromium is not installed (apt-get install -y chromium)")
    return exe


def colored_pixels(img: np.ndarray) -> int:
    """Pixels with a clearly saturated colour (the orange joints, the blue ghost, the paths).

    The page's background is a grey gradient, the grid grey and the control bar (top 24 rows,
    cropped) black/white, so none of them count: an empty scene gives about 300 (the axes).
    """
    rgb = _rgb(img)[24:]
    return int(np.count_nonzero(rgb.max(axis=2) - rgb.min(axis=2) > 0.25))


def has_our_background(img: np.ndarray) -> bool:
    """Whether the background is supertwist's grey gradient (not MeshCat's default blue).

    The background is set after the robot and the ghost, so on a live page it is the last
    part of the scene to arrive. Each row's median pixel is background.
    """
    bg = np.median(_rgb(img)[24:], axis=1)
    return bool(np.max(bg.max(axis=1) - bg.min(axis=1)) < 0.1)


def _rgb(img: np.ndarray) -> np.ndarray:
    rgb = img[..., :3].astype(float)
    return rgb / 255.0 if rgb.max() > 1.0 else rgb


def screenshot_static(chromium: str, page: Path, out: Path) -> np.ndarray:
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run(
            [
                chromium,
                *BROWSER_FLAGS,
                f"--user-data-dir={profile}",
                f"--screenshot={out}",
                "--window-size=1024,768",
                "--virtual-time-budget=8000",
                page.resolve().as_uri(),
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            timeout=60,
            check=True,
        )
    return imread(out)


@pytest.mark.parametrize("source", ["paper_2dof", "panda"])
def test_static_page_draws_the_robot_and_animates(chromium, source, tmp_path):
    robot = load(source, 9.8)
    result = make_result(robot, source)
    imgs = []
    for k, t in enumerate((0.0, 2.5)):
        page = viz.write_html(result, robot, tmp_path / f"at{k}.html", paused_at=t)
        imgs.append(screenshot_static(chromium, page, tmp_path / f"at{k}.png"))
    for img in imgs:
        assert img.shape[:2] == (768, 1024)
        assert has_our_background(img), "the scene was not applied"
        assert colored_pixels(img) > 1500, "robot and ghost not drawn"
    changed = np.abs(imgs[0][..., :3] - imgs[1][..., :3]).max(axis=2) > 0.1
    assert np.count_nonzero(changed) > 1000, "the two animation times look the same"


async def _capture_until_stable(ws_url: str, timeout: float, min_pixels: int) -> np.ndarray:
    from tornado.websocket import websocket_connect

    conn = await websocket_connect(ws_url, max_message_size=64 * 2**20)
    ids = iter(range(1, 1_000_000))

    async def call(method: str, **params: object) -> dict:
        mid = next(ids)
        await conn.write_message(json.dumps({"id": mid, "method": method, "params": params}))
        while True:
            raw = await conn.read_message()
            if raw is None:
                raise RuntimeError("the browser closed the devtools connection")
            msg = json.loads(raw)
            if msg.get("id") == mid:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg["result"]

    counts: list[int] = []  # -1: the scene has not fully arrived yet
    deadline = time.monotonic() + timeout
    try:
        while time.monotonic() < deadline:
            shot = await call("Page.captureScreenshot", format="png")
            img = imread(io.BytesIO(base64.b64decode(shot["data"])), format="png")
            counts.append(colored_pixels(img) if has_our_background(img) else -1)
            last = counts[-3:]
            if len(last) == 3 and min(last) > min_pixels and min(last) > 0.7 * max(last):
                return img
            await asyncio.sleep(0.5)
    finally:
        conn.close()
        # wait for the closing handshake so the socket is closed before the loop ends
        try:
            while await asyncio.wait_for(conn.read_message(), 5.0) is not None:
                pass
        except asyncio.TimeoutError:
            pass
    raise AssertionError(f"the live scene did not arrive within {timeout} s: {counts}")


def _open_live(chromium: str, url: str, profile: str) -> tuple[subprocess.Popen[bytes], str]:
    proc = subprocess.Popen(
        [
            chromium,
            *BROWSER_FLAGS,
            f"--user-data-dir={profile}",
            "--remote-debugging-port=0",
            "--window-size=800,600",  # software rendering: a smaller window renders faster
            url,
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    port_file = Path(profile) / "DevToolsActivePort"
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:
        if port_file.exists() and port_file.read_text().strip():
            port = int(port_file.read_text().split()[0])
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=5) as r:
                pages = [p for p in json.load(r) if p.get("type") == "page"]
            if pages:
                return proc, pages[0]["webSocketDebuggerUrl"]
        time.sleep(0.1)
    proc.kill()
    raise AssertionError("chromium did not open its remote-debugging port")


# The panda's live page is checked at the protocol level in test_viz.py: in software rendering
# (swiftshader) Chromium renders one frame per websocket message, and the panda's ~60 mesh
# messages take ~35 s to show; its meshes are rendered here through the static page.
@pytest.mark.parametrize("source", ["paper_2dof"])
def test_live_page_receives_the_scene(chromium, source, tmp_path):
    robot = load(source, 9.8)
    result = make_result(robot, source, duration=4.0)
    with viz.Player(robot, port=0, fps=15.0) as player:
        url = player.play(result)
        pid, port = player.server.pid, player.port
        profile = tempfile.mkdtemp(dir=tmp_path)
        browser, ws_url = _open_live(chromium, url, profile)
        try:
            img = asyncio.run(_capture_until_stable(ws_url, timeout=40.0, min_pixels=800))
            # while a browser is connected, the server still listens on 127.0.0.1 only
            socks = listening_sockets(pid)
            assert socks and all(addr == "127.0.0.1" for addr, _ in socks), socks
        finally:
            browser.terminate()
            browser.wait(10)
    assert img.shape[1] == 800 and img.shape[0] > 400  # the viewport (window minus chrome)
    imsave(tmp_path / "live.png", img)
    assert port_is_free(port), "the web port is still taken after close()"
