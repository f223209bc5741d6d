"""Live view of a running simulation or controller: :class:`LiveView`."""

from __future__ import annotations

import math
import threading
import time
from typing import Any

import numpy as np

from ..robot import Robot
from ._server import MeshcatServer, ViewerError
from .scene import RobotScene, joint_points

__all__ = ["LiveView"]


class LiveView:
    """Shows the robot (and a translucent ghost at the desired pose) while a loop runs.

    Starts its own MeshCat server; open :attr:`url` in a browser. The caller throttles:
    call :meth:`update` every ``round(1 / (live.rate_hz * dt))`` control steps of period ``dt``
    (:meth:`steps_per_update` computes it).

    :meth:`update` only copies the poses into a one-slot mailbox; a background thread sends the
    latest one to the server (one ``display`` of the robot and one of the ghost). When the loop
    posts faster than the server takes them (or faster than ``max_fps`` per wall-clock second),
    intermediate poses are dropped, never queued, so the view cannot fall behind and the loop is
    slowed as little as possible (see docs/viewer.md for the measured overhead).

    Example:
        >>> with LiveView(robot) as live:  # doctest: +SKIP
        ...     print("open", live.url)
        ...     every = live.steps_per_update(dt)
        ...     for k in range(steps):
        ...         ...  # one control step
        ...         if k % every == 0:
        ...             live.update(k * dt, q, q_des)

    Args:
        robot: the arm.
        rate_hz: display rate the caller aims at [frames/s of simulated time].
        host: address the web server listens on (127.0.0.1: this machine only).
        port: first web port to try; None starts at 7000 and takes the next free one.
        ghost: draw the ghost at q_des.
        timeout: seconds to wait for the server to start and for each update [s].
        background: send from a background thread (default); False sends inside
            :meth:`update` (every pose is drawn, slower for the caller).
        max_fps: in background mode, at most this many poses are sent per wall-clock second
            [1/s] (a loop running faster than real time would otherwise spend its time drawing).
    """

    def __init__(
        self,
        robot: Robot,
        rate_hz: float = 30.0,
        host: str = "127.0.0.1",
        port: int | None = None,
        *,
        ghost: bool = True,
        timeout: float = 20.0,
        background: bool = True,
        max_fps: float = 30.0,
    ) -> None:
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise ViewerError(f"rate_hz must be a finite number > 0 [Hz], got {rate_hz}")
        if not (math.isfinite(max_fps) and max_fps > 0):
            raise ViewerError(f"max_fps must be a finite number > 0 [1/s], got {max_fps}")
        self.robot = robot
        self.rate_hz = float(rate_hz)
        self.max_fps = float(max_fps)
        self.t: float | None = None
        self.frames = 0
        self.sent = 0
        self._pending: tuple[np.ndarray, np.ndarray | None] | None = None
        self._error: BaseException | None = None
        self._closing = False
        self._cond = threading.Condition()
        self._thread: threading.Thread | None = None
        self._server = MeshcatServer(host, port, timeout=timeout).start()
        try:
            self._scene = RobotScene(self._server.visualizer(), robot, ghost=ghost)
            self._scene.frame_camera(_view_points(robot))
        except BaseException:
            self._server.close()
            raise
        if background:
            self._thread = threading.Thread(target=self._sender, name="LiveView", daemon=True)
            self._thread.start()

    @property
    def url(self) -> str:
        """The page to open in a browser."""
        return self._server.url

    @property
    def server(self) -> MeshcatServer:
        """The managed server."""
        return self._server

    def steps_per_update(self, dt: float) -> int:
        """Control steps between two updates for a loop of period ``dt`` [s] (at least 1)."""
        if not (math.isfinite(dt) and dt > 0):
            raise ViewerError(f"dt must be a finite number > 0 [s], got {dt}")
        return max(1, round(1.0 / (self.rate_hz * dt)))

    def update(self, t: float, q: Any, q_des: Any = None) -> None:
        """Show the robot at ``q`` and the ghost at ``q_des`` (both (n,) [rad]) at time t [s].

        Raises:
            ViewerError: the server stopped answering (raised by the next call after it
                happened, in background mode).
        """
        q_arr = np.array(q, dtype=float)
        qd_arr = None if q_des is None else np.array(q_des, dtype=float)
        self.t = float(t)
        self.frames += 1
        if self._thread is None:
            self._scene.display(q_arr, qd_arr)
            self.sent += 1
            return
        with self._cond:
            if self._error is not None:
                raise self._error
            self._pending = (q_arr, qd_arr)
            self._cond.notify()

    def flush(self, timeout: float = 5.0) -> None:
        """Wait until the last pose given to :meth:`update` has been sent [s].

        Raises:
            ViewerError: not sent within ``timeout``, or sending failed.
        """
        if self._thread is None:
            return
        with self._cond:
            done = self._cond.wait_for(
                lambda: self._pending is None or self._error is not None, timeout
            )
            if self._error is not None:
                raise self._error
        if not done:
            raise ViewerError(f"LiveView: the last pose was not sent within {timeout:g} s")

    def _sender(self) -> None:
        next_send = 0.0
        while True:
            pause = next_send - time.monotonic()
            if pause > 0:
                time.sleep(pause)
            with self._cond:
                self._cond.wait_for(lambda: self._pending is not None or self._closing)
                if self._pending is None:
                    return
                q, q_des = self._pending
            next_send = time.monotonic() + 1.0 / self.max_fps
            try:
                self._scene.display(q, q_des)
            except BaseException as exc:  # reported to the caller by update()/flush()/close()
                with self._cond:
                    self._error = exc
                    self._pending = None
                    self._cond.notify_all()
                return
            with self._cond:
                self.sent += 1
                if self._pending is not None and self._pending[0] is q:
                    self._pending = None
                self._cond.notify_all()

    def close(self) -> None:
        """Send the last pose, stop the sender and the server. Safe to call twice."""
        if self._thread is not None:
            try:
                self.flush(timeout=self._server.timeout)
            except ViewerError:
                pass
            with self._cond:
                self._closing = True
                self._cond.notify_all()
            self._thread.join(self._server.timeout)
            self._thread = None
        self._server.close()

    def __enter__(self) -> LiveView:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _view_points(robot: Robot) -> np.ndarray:
    """Points the live camera keeps in view: the arm at its reference posture, with a margin."""
    pts = joint_points(robot, [robot.reference_posture])
    reach = float(np.max(np.linalg.norm(pts, axis=1)))
    margin = 0.25 * max(reach, 0.2)
    tool = pts[-1]
    box = tool + margin * np.array([[1, 1, 1], [-1, -1, -1]], dtype=float)
    return np.vstack([pts, box])
