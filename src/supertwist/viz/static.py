"""Self-contained HTML pages of a scene, built without any server.

:class:`RecordingWindow` stands in for meshcat's client window: it keeps the scene tree exactly
as the MeshCat server would (same caching and ordering), and :meth:`RecordingWindow.html` packs
it, with the viewer's JavaScript, into one page. Unlike ``Visualizer.static_html()`` this needs
no running server, and the commands are applied synchronously in order (so a page can be
frozen at a given animation time).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import meshcat
import umsgpack
from meshcat.servers.tree import SceneTree, find_node, walk
from meshcat.servers.zmqserver import VIEWER_ROOT

from ..robot import Robot
from ..sim.result import SimResult
from ._server import ViewerError
from .page import Legend, page_html
from .scene import ACTUAL_PATH_COLOR, DESIRED_PATH_COLOR, GHOST_RGBA, build_result_scene

__all__ = ["RecordingWindow", "write_html"]


class RecordingWindow:
    """A meshcat window that records the scene instead of sending it to a server."""

    def __init__(self) -> None:
        self.tree = SceneTree()
        self.web_url = "about:blank"

    def send(self, command: Any) -> None:
        """Apply one meshcat command (set_object, set_transform, ...) to the recorded tree."""
        cmd = command.lower()
        kind = cmd["type"]
        path = [p for p in str(cmd.get("path", "")).split("/") if p]
        data = umsgpack.packb(cmd)
        node = find_node(self.tree, path)
        if kind == "set_transform":
            node.transform = data
        elif kind == "set_object":
            node.object = data
            node.properties = []
        elif kind == "set_property":
            node.properties.append(data)
        elif kind == "set_animation":
            node.animation = data
        elif kind == "delete":
            if path:
                parent = find_node(self.tree, path[:-1])
                parent.pop(path[-1], None)
            else:
                self.tree = SceneTree()
        else:
            raise ViewerError(f"a static page cannot record the command {kind!r}")

    def commands(self) -> list[bytes]:
        """The packed commands that rebuild the scene, in the server's order."""
        out: list[bytes] = []
        for node in walk(self.tree):
            if node.object is not None:
                out.append(node.object)
            out.extend(node.properties)
            if node.transform is not None:
                out.append(node.transform)
            if node.animation is not None:
                out.append(node.animation)
        return out

    def html(self, script: str = "", title: str = "MeshCat", legend: Legend | None = None) -> str:
        """One self-contained HTML page: viewer JavaScript, the scene, then ``script``.

        The scene is packed by :func:`supertwist.viz.page.pack_commands` (meshes stored once,
        gzip-compressed); the page has a legend and a time bar (:func:`~.page.page_html`).

        Args:
            script: extra JavaScript run after the scene is loaded (``viewer`` is in scope).
            title: the page title.
            legend: what the legend and time bar say (default: a robot named "robot",
                supertwist's colours, recorded time from 0 at speed 1).
        """
        js = (Path(VIEWER_ROOT) / "main.min.js").read_text()
        legend = legend or Legend(
            "robot", GHOST_RGBA, ACTUAL_PATH_COLOR, DESIRED_PATH_COLOR, t0=0.0, speed=1.0
        )
        return page_html(js, self.commands(), legend, script=script, title=title)

    def close(self) -> None:
        """Nothing to release (interface of meshcat's window)."""


def write_html(
    result: SimResult,
    robot: Robot | None,
    path: str | os.PathLike[str],
    speed: float = 1.0,
    fps: float = 30.0,
    *,
    paused_at: float | None = None,
    loop: bool = True,
) -> Path:
    """Write one self-contained HTML page that plays a recorded run (no server needed).

    The page shows the robot at the recorded q, a translucent ghost at q_des, the end-effector
    paths (actual in orange-red, desired in blue), a legend, and a time bar (play/pause, a
    scrubber, the recorded time), besides MeshCat's own animation controls. The meshes are
    stored once each, compressed (:mod:`supertwist.viz.page`). Open it in any recent browser
    (it needs ``DecompressionStream``), from disk or any web server.

    Example:
        >>> result = st.SimResult.load("results/paper")  # doctest: +SKIP
        >>> write_html(result, result.load_robot(), "results/paper/view.html")  # doctest: +SKIP

    Args:
        result: the run.
        robot: the arm it was recorded on; None rebuilds it with ``result.load_robot()``.
        path: output file (parent directories are created; written atomically).
        speed: playback speed (1 = recorded time scale, 2 = twice as fast).
        fps: frames per second of the animation; the run is decimated to this rate.
        paused_at: when given, the page opens paused at this recorded time [s] instead of
            playing (for stills and tests).
        loop: repeat the animation (else play once and hold the last frame).

    Returns:
        The path written.

    Raises:
        ViewerError: invalid speed/fps/paused_at, or a robot that does not match the result.
    """
    if robot is None:
        robot = result.load_robot()
    window = RecordingWindow()
    vis = meshcat.Visualizer(window=window)
    build_result_scene(vis, robot, result, speed=speed, fps=fps, play=paused_at is None, loop=loop)
    script = ""
    if paused_at is not None:
        t0, t1 = float(result.t[0]), float(result.t[-1])
        if not t0 <= paused_at <= t1:
            raise ViewerError(f"paused_at={paused_at} s is outside the run [{t0:g}, {t1:g}] s")
        display_time = (paused_at - t0) / speed
        script = (
            "viewer.animator.play();"
            f"viewer.animator.seek({display_time!r});"
            "viewer.animator.pause();"
            f"viewer.animator.display_progress({display_time!r});"
        )
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    title = f"supertwist: {robot.name}" + (
        f" ({result.meta['scenario']})" if "scenario" in result.meta else ""
    )
    tmp = out.with_name(out.name + ".tmp")
    legend = Legend(
        robot.name, GHOST_RGBA, ACTUAL_PATH_COLOR, DESIRED_PATH_COLOR, float(result.t[0]), speed
    )
    tmp.write_text(window.html(script, title=title, legend=legend), encoding="utf-8")
    tmp.replace(out)
    return out
