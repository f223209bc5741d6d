"""The self-contained playback page: the scene packed small, a legend, a time bar.

:func:`pack_commands` stores the recorded MeshCat commands once each, meshes deduplicated: a
mesh file sent for the robot and again for its ghost, or shared by several links, is kept
once, and every command that carries it refers to it. The whole is gzip-compressed and
base64-encoded; the page inflates it with the browser's ``DecompressionStream`` and hands each
command to the viewer byte for byte as the server would have, so the scene is the same.

:func:`page_html` wraps it with the viewer's JavaScript, a legend (robot, ghost, the two tool
paths) and a time bar (play/pause, a scrubber, the recorded time).
"""

from __future__ import annotations

import base64
import gzip
import hashlib
import json
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import umsgpack

__all__ = ["MIN_SHARED_BYTES", "Legend", "pack_commands", "page_html", "unpacked_page_html"]

#: byte strings at least this long (mesh files) are stored once and referred to
MIN_SHARED_BYTES = 4096


def _long_values(x: Any) -> Iterator[bytes]:
    """The long strings and byte strings of a decoded command, as the bytes msgpack holds."""
    if isinstance(x, dict):
        for v in x.values():
            yield from _long_values(v)
    elif isinstance(x, list):
        for v in x:
            yield from _long_values(v)
    elif isinstance(x, str | bytes) and len(x) >= MIN_SHARED_BYTES:
        yield x.encode("utf-8") if isinstance(x, str) else x


def pack_commands(commands: Sequence[bytes]) -> tuple[bytes, list[list[list[int]]]]:
    """One compressed payload of ``commands``, each long value stored once.

    Args:
        commands: msgpack-packed MeshCat commands, in order.

    Returns:
        ``(payload, index)``: the gzip-compressed bytes, and per command the ``[offset,
        length]`` slices of the inflated payload whose concatenation is the command exactly.
    """
    data = bytearray()
    stored: dict[bytes, int] = {}  # sha256 -> offset of a long value already in ``data``
    index: list[list[list[int]]] = []

    def put(chunk: bytes) -> list[int]:
        data.extend(chunk)
        return [len(data) - len(chunk), len(chunk)]

    for cmd in commands:
        cuts = []
        for val in _long_values(umsgpack.unpackb(cmd)):
            at = cmd.find(val)
            if at >= 0:
                cuts.append((at, val))
        cuts.sort(key=lambda c: c[0])
        slices, pos = [], 0
        for at, val in cuts:
            if at < pos:
                continue  # overlapping finds (a value inside another): keep the first
            if at > pos:
                slices.append(put(cmd[pos:at]))
            key = hashlib.sha256(val).digest()
            if key not in stored:
                stored[key] = put(val)[0]
            slices.append([stored[key], len(val)])
            pos = at + len(val)
        if pos < len(cmd) or not slices:
            slices.append(put(cmd[pos:]))
        index.append(slices)
    return gzip.compress(bytes(data), 6, mtime=0), index


@dataclass(frozen=True)
class Legend:
    """What the page's legend and time bar show.

    Attributes:
        robot: the robot's label (the swatch is its link colour).
        ghost_rgba: the ghost's colour and opacity (RGBA in 0..1).
        actual_color: the recorded tool path's colour (0xRRGGBB).
        desired_color: the desired tool path's colour (0xRRGGBB).
        t0: recorded time of the first frame [s].
        speed: playback speed (recorded seconds per displayed second).
    """

    robot: str
    ghost_rgba: tuple[float, float, float, float]
    actual_color: int
    desired_color: int
    t0: float
    speed: float


def _css_rgba(rgba: Sequence[float]) -> str:
    r, g, b, a = rgba
    return f"rgba({round(255 * r)}, {round(255 * g)}, {round(255 * b)}, {max(a, 0.5):.2f})"


def _escape(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def page_html(
    viewer_js: str, commands: Sequence[bytes], legend: Legend, script: str = "", title: str = ""
) -> str:
    """One self-contained page: the viewer, the packed scene, the legend and the time bar.

    Args:
        viewer_js: MeshCat's ``main.min.js``.
        commands: the scene's packed MeshCat commands, in order.
        legend: what the legend and the time bar show.
        script: JavaScript run once the scene is loaded (``viewer`` is in scope).
        title: the page title.
    """
    payload, index = pack_commands(commands)
    rows = [
        ("st-sw-robot", "background: #9ea3ad", f"{_escape(legend.robot)} at the recorded q"),
        ("st-sw-ghost", f"background: {_css_rgba(legend.ghost_rgba)}", "ghost at desired q_des"),
        ("st-sw-line", f"background: #{legend.actual_color:06x}", "tool path, recorded"),
        ("st-sw-line", f"background: #{legend.desired_color:06x}", "tool path, desired"),
    ]  # fmt: skip
    items = "\n".join(
        f'<div><span class="{cls}" style="{style}"></span>{text}</div>' for cls, style, text in rows
    )
    return _PAGE.format(
        title=_escape(title),
        mainminjs=viewer_js.replace("</script", "<\\/script"),
        payload=base64.b64encode(payload).decode("ascii"),
        index=json.dumps(index, separators=(",", ":")),
        legend=items,
        t0=json.dumps(float(legend.t0)),
        speed=json.dumps(float(legend.speed)),
        script=script,
    )


def unpacked_page_html(viewer_js: str, commands: Sequence[bytes], script: str = "") -> str:
    """The page as earlier releases wrote it: each command one base64 string, nothing shared.

    No legend, no time bar; kept to compare the packed page with (sizes, screenshots).
    """
    cmds = ",\n".join(json.dumps(base64.b64encode(c).decode("ascii")) for c in commands)
    return _UNPACKED.format(mainminjs=viewer_js.replace("</script", "<\\/script"), cmds=cmds,
                            script=script)  # fmt: skip


_UNPACKED = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>MeshCat</title>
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

_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ margin: 0; font: 13px/1.4 system-ui, sans-serif; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#st-legend {{ position: absolute; left: 10px; top: 10px; padding: 6px 10px; color: #222;
  background: rgba(255, 255, 255, 0.85); border-radius: 4px; }}
#st-legend span {{ display: inline-block; width: 16px; height: 12px; margin-right: 6px;
  vertical-align: -1px; border-radius: 2px; }}
#st-legend span.st-sw-line {{ height: 3px; vertical-align: 3px; }}
#st-bar {{ position: absolute; left: 10px; right: 10px; bottom: 10px; display: flex;
  align-items: center; gap: 10px; padding: 6px 10px; color: #222;
  background: rgba(255, 255, 255, 0.85); border-radius: 4px; }}
#st-scrub {{ flex: 1; }}
#st-time {{ min-width: 150px; text-align: right; font-variant-numeric: tabular-nums; }}
#st-play {{ min-width: 64px; }}
</style></head>
<body>
<div id="meshcat-pane"></div>
<div id="st-legend">
{legend}
</div>
<div id="st-bar"><button id="st-play">pause</button>
<input id="st-scrub" type="range" min="0" max="1" step="any" value="0">
<span id="st-time">loading...</span></div>
<script>
{mainminjs}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var T0 = {t0}, SPEED = {speed};
var PAYLOAD = "{payload}";
var INDEX = {index};
function stBytes(s) {{
  var bin = atob(s), a = new Uint8Array(bin.length);
  for (var i = 0; i < bin.length; i++) a[i] = bin.charCodeAt(i);
  return a;
}}
function stInflate(bytes) {{
  var stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
  return new Response(stream).arrayBuffer().then(function (b) {{ return new Uint8Array(b); }});
}}
function stBar() {{
  var anim = viewer.animator, scrub = document.getElementById("st-scrub");
  var play = document.getElementById("st-play"), label = document.getElementById("st-time");
  var fmt = function (x) {{ return (T0 + x * SPEED).toFixed(2); }};
  scrub.max = anim.duration;
  scrub.oninput = function () {{
    var x = parseFloat(scrub.value);
    anim.pause(); anim.seek(x); anim.display_progress(x);
  }};
  play.onclick = function () {{ if (anim.playing) anim.pause(); else anim.play(); }};
  (function tick() {{
    scrub.value = anim.time;
    label.textContent = "t = " + fmt(anim.time) + " s / " + fmt(anim.duration) + " s";
    play.textContent = anim.playing ? "pause" : "play";
    requestAnimationFrame(tick);
  }})();
}}
stInflate(stBytes(PAYLOAD)).then(function (data) {{
  for (var c = 0; c < INDEX.length; c++) {{
    var parts = INDEX[c], n = 0, k = 0;
    for (var p = 0; p < parts.length; p++) n += parts[p][1];
    var cmd = new Uint8Array(n);
    for (var p = 0; p < parts.length; p++) {{
      cmd.set(data.subarray(parts[p][0], parts[p][0] + parts[p][1]), k);
      k += parts[p][1];
    }}
    viewer.handle_command_bytearray(cmd);
  }}
  {script}
  stBar();
  document.body.setAttribute("data-loaded", "1");
}}).catch(function (err) {{
  document.getElementById("st-time").textContent = "cannot load the scene: " + err;
}});
</script>
</body>
</html>
"""
