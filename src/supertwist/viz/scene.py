"""The 3D scene of a run: robot, translucent ghost at q_des, end-effector paths, camera.

Everything here writes to a :class:`meshcat.Visualizer`, live (a server) or recording (a static
page, see :mod:`supertwist.viz.static`). Scene paths:

* ``/supertwist/robot/visuals/*``: the robot at the actual configuration q;
* ``/supertwist/ghost/visuals/*``: the same geometry, translucent, at the desired q_des;
* ``/supertwist/paths/actual`` and ``/supertwist/paths/desired``: end-effector paths (lines);
* ``/supertwist/floor``: a floor grid under the motion, at the base's height (z = 0).

The ghost's material does not write depth and is drawn with a polygon offset away from the
camera, so where it coincides with the robot (a run that tracks) the robot is drawn, in its own
colours, instead of the two flickering against each other (z-fighting); the ghost shows where
the desired pose leaves the actual one. MeshCat's own 20 m grid is hidden: the floor grid here is
only as large as the motion, so no line of it passes behind the camera (software renderers drop
such lines, leaving a few far ones that look like a floor seen edge-on).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import coal
import meshcat
import meshcat.animation
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from pinocchio.visualize import MeshcatVisualizer

from ..robot import Robot
from ..sim.result import SimResult
from ._server import ViewerError

__all__ = [
    "ACTUAL_PATH_COLOR",
    "BACKGROUND_BOTTOM",
    "BACKGROUND_TOP",
    "DESIRED_PATH_COLOR",
    "FLOOR_COLOR",
    "GHOST_MATERIAL",
    "GHOST_RGBA",
    "RobotScene",
    "animation_samples",
    "primitive_visual_model",
]

ROOT = "supertwist"
#: Colour and opacity of the ghost robot drawn at q_des (RGBA in 0..1).
GHOST_RGBA = (0.2, 0.55, 1.0, 0.35)
#: three.js material settings of the ghost: no depth writes, pushed behind where coincident
GHOST_MATERIAL = {
    "depthWrite": False,
    "polygonOffset": True,
    "polygonOffsetFactor": 2.0,
    "polygonOffsetUnits": 8.0,
}
#: Colour of the floor grid (0xRRGGBB).
FLOOR_COLOR = 0x9A9FA8
#: Colour of the recorded end-effector path (0xRRGGBB).
ACTUAL_PATH_COLOR = 0xE4572E
#: Colour of the desired end-effector path (0xRRGGBB).
DESIRED_PATH_COLOR = 0x2E86E4
#: Background gradient, top and bottom (RGB in 0..1): neutral, so the blue ghost stands out.
BACKGROUND_TOP = (0.97, 0.97, 0.97)
BACKGROUND_BOTTOM = (0.78, 0.80, 0.83)
_LINK_RGBA = np.array([0.62, 0.64, 0.68, 1.0])
_JOINT_RGBA = np.array([0.95, 0.5, 0.1, 1.0])
_MAX_PATH_POINTS = 2000


def primitive_visual_model(robot: Robot, radius: float | None = None) -> pin.GeometryModel:
    """Capsules between consecutive joint origins and the tool frame, spheres at the joints.

    Used when the URDF has no visuals (or its meshes are missing). Shapes are attached to the
    joints of ``robot.model``, so :class:`pinocchio.visualize.MeshcatVisualizer` places them.

    Args:
        robot: the arm.
        radius: capsule radius [m]; default 4 % of the arm's reach (at least 1 cm).

    Returns:
        A visual :class:`pinocchio.GeometryModel` for ``robot.model``.
    """
    model = robot.model
    tool = model.frames[model.getFrameId(robot.tool_frame)]
    # (parent joint, segment end in the parent joint's frame)
    segments: list[tuple[int, np.ndarray]] = []
    for j in range(1, model.njoints):
        segments.append((int(model.parents[j]), np.array(model.jointPlacements[j].translation)))
    segments.append((int(tool.parentJoint), np.array(tool.placement.translation)))
    reach = sum(float(np.linalg.norm(end)) for _, end in segments)
    r = radius if radius is not None else max(0.01, 0.04 * reach)
    geom = pin.GeometryModel()
    z = np.array([0.0, 0.0, 1.0])
    for k, (parent, end) in enumerate(segments):
        length = float(np.linalg.norm(end))
        if length < 1e-6:
            continue
        rot = pin.Quaternion.FromTwoVectors(z, end / length).toRotationMatrix()
        placement = pin.SE3(rot, end / 2.0)
        obj = pin.GeometryObject(f"link_{k}", parent, placement, coal.Capsule(r, length))
        obj.meshColor = _LINK_RGBA.copy()
        geom.addGeometryObject(obj)
    for j in range(1, model.njoints):
        obj = pin.GeometryObject(f"joint_{j}", j, pin.SE3.Identity(), coal.Sphere(1.4 * r))
        obj.meshColor = _JOINT_RGBA.copy()
        geom.addGeometryObject(obj)
    obj = pin.GeometryObject("tool", int(tool.parentJoint), tool.placement, coal.Sphere(1.2 * r))
    obj.meshColor = _JOINT_RGBA.copy()
    geom.addGeometryObject(obj)
    return geom


#: most frames of an animation (an hour at 30 frames/s)
MAX_FRAMES = 108_000


def animation_samples(t: np.ndarray, speed: float, fps: float) -> np.ndarray:
    """Indices of the samples shown as animation frames.

    Frame k is displayed at ``k / fps`` seconds of wall time and shows the sample nearest to the
    recorded time ``t[0] + k * speed / fps``; the last sample is always included.

    Args:
        t: recorded time stamps [s], increasing, shape (N,).
        speed: playback speed (1 = the recorded time scale, 2 = twice as fast).
        fps: display frame rate [frames/s].

    Returns:
        Sample indices, shape (K,), non-decreasing.

    Raises:
        ViewerError: a speed or rate that is not a finite number > 0, or more frames than
            :data:`MAX_FRAMES`.
    """
    _check_rate(speed, fps)
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size == 0:
        raise ViewerError(f"the result has no time samples (t has shape {t.shape})")
    duration = float(t[-1] - t[0])
    if duration * fps / speed > MAX_FRAMES:
        raise ViewerError(
            f"{duration:g} s at {fps:g} frames/s and speed {speed:g} is more than {MAX_FRAMES} "
            "animation frames: raise the speed or lower the frame rate"
        )
    n_frames = int(math.floor(duration * fps / speed + 1e-9)) + 1
    times = t[0] + np.arange(n_frames) * (speed / fps)
    idx = np.clip(np.searchsorted(t, times), 0, t.size - 1)
    prev = np.clip(idx - 1, 0, t.size - 1)
    idx = np.where(np.abs(t[prev] - times) <= np.abs(t[idx] - times), prev, idx)
    if idx[-1] != t.size - 1:
        idx = np.append(idx, t.size - 1)
    return idx.astype(int)


def _check_rate(speed: float, fps: float) -> None:
    if not (math.isfinite(speed) and speed > 0):
        raise ViewerError(f"speed must be a finite number > 0 (1 = recorded time), got {speed}")
    if not (math.isfinite(fps) and fps > 0):
        raise ViewerError(f"fps must be a finite number > 0 [frames/s], got {fps}")


class _MeshFileGeometry(mg.MeshGeometry):  # type: ignore[misc]
    """A mesh file sent as geometry only, so that a material of our choice applies to it."""

    def lower(self, object_data: object) -> dict[str, object]:
        return {
            "type": "_meshfile_geometry",
            "uuid": self.uuid,
            "format": self.mesh_format,
            "data": self.contents,
        }


class _TintedVisualizer(MeshcatVisualizer):  # type: ignore[misc]
    """Pinocchio's MeshCat visualizer whose Collada meshes take the ``visual_color``.

    Pinocchio sends .dae files as whole objects that keep their own materials (so a colour
    override has no effect on them); here they are sent as geometry plus our material.
    """

    def loadMeshFromFile(self, geometry_object: pin.GeometryObject) -> object:  # noqa: N802
        path = geometry_object.meshPath
        if path.lower().endswith(".dae"):
            with open(path, encoding="utf-8", errors="replace") as f:
                return _MeshFileGeometry(f.read(), "dae")
        return super().loadMeshFromFile(geometry_object)


class _GhostWindow:
    """A meshcat window that gives every material it forwards :data:`GHOST_MATERIAL`."""

    def __init__(self, window: object) -> None:
        self.window = window

    def send(self, command: object) -> None:
        material = getattr(getattr(command, "object", None), "material", None)
        if material is not None:
            material.properties.update(GHOST_MATERIAL)
        self.window.send(command)  # type: ignore[attr-defined]

    def __getattr__(self, name: str) -> object:
        return getattr(self.window, name)


def _nice_step(span: float) -> float:
    """A round grid spacing [m] giving about 10 cells over ``span`` [m]."""
    raw = span / 10.0
    for step in (0.01, 0.02, 0.05, 0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 5.0):
        if step >= raw:
            return step
    return 10.0


def floor_lines(center: np.ndarray, half: float) -> np.ndarray:
    """Endpoints (3, 2 K) of a square floor grid at z = 0 around ``center`` (x, y) [m].

    Args:
        center: the grid's centre; its x and y are rounded to the spacing, z is ignored.
        half: half the side of the square [m].
    """
    step = _nice_step(2 * half)
    cx, cy = (np.round(np.asarray(center, float)[:2] / step) * step).tolist()
    k = int(np.ceil(half / step))
    ticks = np.arange(-k, k + 1) * step
    lo, hi = -k * step, k * step
    pts = []
    for u in ticks:
        pts += [(cx + u, cy + lo, 0.0), (cx + u, cy + hi, 0.0)]
        pts += [(cx + lo, cy + u, 0.0), (cx + hi, cy + u, 0.0)]
    return np.array(pts, dtype=np.float32).T


@dataclass(frozen=True)
class Camera:
    """Where the default camera looks from.

    Attributes:
        target: orbit centre, world frame [m].
        position: camera position, world frame [m].
    """

    target: np.ndarray
    position: np.ndarray


class RobotScene:
    """The robot and its ghost in one visualizer, with paths and camera helpers.

    Args:
        vis: a connected (or recording) :class:`meshcat.Visualizer`.
        robot: the arm; its URDF visuals are used when :attr:`Robot.visual_model` is available,
            primitive shapes (:func:`primitive_visual_model`) otherwise.
        ghost: also draw the translucent ghost for q_des.
    """

    def __init__(self, vis: meshcat.Visualizer, robot: Robot, *, ghost: bool = True) -> None:
        self.vis = vis
        self.robot = robot
        visual = robot.visual_model
        self.uses_primitives = visual is None
        if visual is None:
            visual = primitive_visual_model(robot)
        self.visual_model = visual
        vis[ROOT].delete()
        vis["/Background"].set_property("top_color", list(BACKGROUND_TOP))
        vis["/Background"].set_property("bottom_color", list(BACKGROUND_BOTTOM))
        self._robot = self._load(visual, f"{ROOT}/robot")
        self._ghost = None
        if ghost:
            # the ghost shows only what moves: geometry fixed to the world (a base) is left out
            moving = pin.GeometryModel()
            for go in visual.geometryObjects:
                if go.parentJoint != 0:
                    moving.addGeometryObject(go)
            self._ghost = self._load(moving, f"{ROOT}/ghost", color=GHOST_RGBA, ghost=True)
        q0 = robot.reference_posture
        self.display(q0, q0 if ghost else None)

    def _load(
        self,
        visual: pin.GeometryModel,
        root: str,
        color: Sequence[float] | None = None,
        ghost: bool = False,
    ) -> MeshcatVisualizer:
        mv = (_TintedVisualizer if color is not None else MeshcatVisualizer)(
            self.robot.model, None, visual
        )
        viewer = meshcat.Visualizer(window=_GhostWindow(self.vis.window)) if ghost else self.vis
        mv.initViewer(viewer=viewer)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            mv.loadViewerModel(root, visual_color=None if color is None else list(color))
        problems = [str(w.message) for w in caught if issubclass(w.category, UserWarning)]
        if problems:
            warnings.warn(
                f"some visuals of {self.robot.name} could not be drawn: {problems[0]}",
                UserWarning,
                stacklevel=3,
            )
        return mv

    def display(self, q: np.ndarray, q_des: np.ndarray | None = None) -> None:
        """Place the robot at q and (when given and drawn) the ghost at q_des [rad]."""
        self._robot.display(self.robot.to_pinocchio(q))
        if q_des is not None and self._ghost is not None:
            self._ghost.display(self.robot.to_pinocchio(q_des))

    def set_paths(self, actual: np.ndarray | None, desired: np.ndarray | None) -> None:
        """Draw end-effector paths as lines.

        Args:
            actual: tool positions along the run [m], shape (K, 3), or None.
            desired: tool positions along the desired trajectory [m], shape (K, 3), or None.
        """
        for name, pts, color in (
            ("actual", actual, ACTUAL_PATH_COLOR),
            ("desired", desired, DESIRED_PATH_COLOR),
        ):
            if pts is None or len(pts) < 2:
                continue
            geometry = mg.PointsGeometry(np.asarray(pts, dtype=np.float32).T)
            material = mg.LineBasicMaterial(color=color, linewidth=2)
            self.vis[f"{ROOT}/paths/{name}"].set_object(mg.Line(geometry, material))

    def frame_camera(self, points: np.ndarray) -> Camera:
        """Point the default camera at the bounding box of ``points`` so all of it is in view.

        Sets ``/Cameras/default/rotated/<object>`` (position, in the y-up frame of the viewer)
        directly, since Pinocchio's camera helpers do not work with meshcat 0.3.2. MeshCat's
        orbit controls turn about the world origin, so the scene (``/supertwist``, ``/Axes``)
        is translated by ``-center`` to put the box centre there. MeshCat's grid is hidden and
        a floor grid of side 2.5 x the box's half-diagonal is drawn at z = 0 under it.

        Args:
            points: world points the view must contain [m], shape (K, 3).

        Returns:
            The camera placement, in the original (unshifted) world frame.
        """
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        center = (lo + hi) / 2.0
        radius = max(float(np.linalg.norm(hi - lo)) / 2.0, 0.15)
        # vertical field of view 75 deg: distance so that the bounding sphere fits, plus margin
        distance = 1.1 * radius / math.tan(math.radians(75.0 / 2.0)) + 0.5 * radius
        direction = np.array([0.55, -1.0, 0.6])  # from the front right, 28 deg above
        offset = distance * direction / np.linalg.norm(direction)
        # The orbit controls always look at the world origin, so the scene is shifted instead:
        # the robot, its floor and the axes move by -center (the picture is the same as unshifted).
        shift = np.eye(4)
        shift[:3, 3] = -center
        for node in (ROOT, "/Axes"):
            self.vis[node].set_transform(shift)
        self.vis["/Grid"].set_property("visible", False)
        floor = mg.PointsGeometry(floor_lines(center, 1.25 * radius))
        self.vis[f"{ROOT}/floor"].set_object(
            mg.LineSegments(floor, mg.LineBasicMaterial(color=FLOOR_COLOR))
        )
        # the rotated node maps viewer (x, y, z) to world (x, -z, y): world (X, Y, Z) -> (X, Z, -Y)
        cam = [float(offset[0]), float(offset[2]), float(-offset[1])]
        self.vis["/Cameras/default/rotated/<object>"].set_property("position", cam)
        return Camera(target=center, position=center + offset)

    def animate(
        self,
        q: np.ndarray,
        q_des: np.ndarray | None,
        fps: float,
        *,
        play: bool = True,
        loop: bool = True,
    ) -> None:
        """Send one animation: frame k shows ``q[k]`` (and the ghost at ``q_des[k]``).

        Args:
            q: configurations per frame [rad], shape (K, n).
            q_des: desired configurations per frame [rad], shape (K, n), or None.
            fps: frames per second of display time.
            play: start playing when the page opens.
            loop: repeat forever (else play once and hold the last frame).
        """
        anim = meshcat.animation.Animation(default_framerate=fps)
        robot_viewer, ghost_viewer = self._robot.viewer, getattr(self._ghost, "viewer", None)
        for k in range(len(q)):
            with anim.at_frame(self.vis, k) as frame:
                self._robot.viewer = frame
                if self._ghost is not None:
                    self._ghost.viewer = frame
                self.display(q[k], None if q_des is None else q_des[k])
        self._robot.viewer = robot_viewer
        if self._ghost is not None:
            self._ghost.viewer = ghost_viewer
        self.display(q[0], None if q_des is None else q_des[0])
        repetitions = 1_000_000 if loop else 1
        self.vis.set_animation(anim, play=play, repetitions=repetitions)


def tool_path(robot: Robot, q: np.ndarray) -> np.ndarray:
    """World positions of the tool frame [m], shape (K, 3), for configurations (K, n)."""
    return np.array([robot.frame_position(qk) for qk in q]).reshape(-1, 3)


def joint_points(robot: Robot, q: Sequence[np.ndarray]) -> np.ndarray:
    """World positions of every joint origin and the tool [m], stacked for all configurations."""
    data = robot.model.createData()
    fid = robot.model.getFrameId(robot.tool_frame)
    out = [np.zeros(3)]
    for qk in q:
        pin.framesForwardKinematics(robot.model, data, robot.to_pinocchio(qk))
        out.extend(np.array(data.oMi[j].translation) for j in range(1, robot.model.njoints))
        out.append(np.array(data.oMf[fid].translation))
    return np.array(out)


def build_result_scene(
    vis: meshcat.Visualizer,
    robot: Robot,
    result: SimResult,
    *,
    speed: float = 1.0,
    fps: float = 30.0,
    play: bool = True,
    loop: bool = True,
) -> RobotScene:
    """Draw a recorded run: robot, ghost, paths, camera and the animation.

    Args:
        vis: target visualizer (live or recording).
        robot: the arm the result was recorded on (same joint order).
        result: the run.
        speed: playback speed (1 = recorded time scale).
        fps: display frame rate of the animation [frames/s].
        play: start playing immediately.
        loop: repeat the animation.

    Returns:
        The scene.
    """
    _check_rate(speed, fps)
    if result.dof != robot.dof:
        raise ViewerError(
            f"the result has {result.dof} joints but {robot.name} has {robot.dof}: pass the "
            "robot the run was recorded on (result.load_robot())"
        )
    idx = animation_samples(result.t, speed, fps)
    q = result.q[idx]
    q_des = result.q_des[idx]
    scene = RobotScene(vis, robot)
    n = len(result.t)
    path_idx = np.unique(np.linspace(0, n - 1, min(n, _MAX_PATH_POINTS)).round().astype(int))
    actual = tool_path(robot, result.q[path_idx])
    desired = tool_path(robot, result.q_des[path_idx])
    scene.set_paths(actual, desired)
    stride = max(1, len(idx) // 200)
    scene.frame_camera(np.vstack([joint_points(robot, q[::stride]), actual, desired]))
    scene.animate(q, q_des, fps, play=play, loop=loop)
    return scene
