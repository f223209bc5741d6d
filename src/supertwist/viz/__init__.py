"""Browser 3D playback through MeshCat: recorded runs, live views, self-contained pages.

* :func:`write_html`: one self-contained HTML page that plays a run (no server needed).
* :func:`serve_result`: serve a saved run over HTTP until Ctrl-C (``supertwist view DIR``).
* :class:`Player`: play runs from scripts and notebooks on a managed server.
* :class:`LiveView`: show a loop while it runs (call ``update(t, q, q_des)``).

Every server is a child process started, watched and stopped by :class:`MeshcatServer`,
bound to 127.0.0.1 unless asked otherwise. Importing this package imports meshcat; the
top-level ``supertwist`` package does not.
"""

from ._server import MeshcatServer, ViewerError
from .live import LiveView
from .player import Player, serve_result
from .scene import RobotScene, primitive_visual_model
from .static import write_html

__all__ = [
    "LiveView",
    "MeshcatServer",
    "Player",
    "RobotScene",
    "ViewerError",
    "primitive_visual_model",
    "serve_result",
    "write_html",
]
