"""Self-contained HTML pages of a scene, built without any server.

:class:`RecordingWindow` stands in for meshcat's client window: it keeps the scene tree exactly
as the MeshCat server would (same caching and ordering), and :meth:`RecordingWindow.html` packs
it, with the viewer's JavaScript, into one page. Unlike ``Visualizer.static_html()`` this needs
no running server, and the commands are applied synchronously in order (so a page can be
frozen at a given animation time).
"""

from __future__ import annotations

import base64
import json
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
from .scene import build_result_scene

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

    def html(self, script: str = "", title: str = "MeshCat") -> str:
        """One self-contained HTML page: viewer JavaScript, the scene, then ``script``.

        Args:
            script: extra JavaScript run after the scene is loaded (``viewer`` is in scope).
            title: the page title.
        """
        js = (Path(VIEWER_ROOT) / "main.min.js").read_text()
        cmds = ",\n".join(json.dumps(base64.b64encode(c).decode("ascii")) for c in self.commands())
        return _PAGE.format(
            title=_escape(title), mainminjs=js.replace("</script", "<\\/script"), cmds=cmds,
            script=script,
        )  # fmt: skip

    def close(self) -> None:
        """Nothing to release (interface of meshcat's window)."""


def _escape(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title>
<style>body {{ margin: 0; }} #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
</style></head>
<body>
<div id="meshcat-pane"></div>
<script>
{mainminjs}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  var cmds = [
{cmds}
  ];
  for (var i = 0; i < cmds.length; i++) {{
    var s = atob(cmds[i]);
    var a = new Uint8Array(s.length);
    for (var j = 0; j < s.length; j++) a[j] = s.charCodeAt(j);
    viewer.handle_command_bytearray(a);
  }}
}})();
{script}
</script>
</body>
</html>
"""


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
    paths (actual in orange-red, desired in blue) and MeshCat's animation controls (play, pause,
    time scrubber, time scale). Open it in any browser, from disk or any web server.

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
    tmp.write_text(window.html(script, title=title), encoding="utf-8")
    tmp.replace(out)
    return out
