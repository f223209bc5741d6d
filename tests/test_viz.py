"""Browser playback (supertwist.viz) without a browser: scene content, server lifecycle, CLI."""

from __future__ import annotations

import base64
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import umsgpack

import supertwist as st
from supertwist.sim.result import SIGNALS, SimResult

viz = pytest.importorskip("supertwist.viz")
from supertwist.viz import scene as vscene  # noqa: E402
from supertwist.viz.static import RecordingWindow  # noqa: E402

THREE_DOF_NO_VISUALS = """<?xml version="1.0"?>
<robot name="bare3">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <link name="l1"><inertial><origin xyz="0 0 0.1"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <link name="l2"><inertial><origin xyz="0.2 0 0"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <link name="l3"><inertial><origin xyz="0.15 0 0"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="tool_joint" type="fixed"><parent link="l3"/><child link="tool"/>
    <origin xyz="0.3 0 0"/></joint>
  <link name="tool"/>
</robot>
"""


def load(source: str, gravity: float = 9.81) -> st.Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", st.MissingMeshWarning)
        return st.load_robot(source, gravity=gravity)


def make_result(
    robot: st.Robot, source: str, duration: float = 10.0, dt: float = 1e-3, gravity: float = 9.8
) -> SimResult:
    """A stand-in for a simulated run: q = q0 + 0.5 sin(t + phase), q_des slightly ahead."""
    t = np.arange(0.0, duration + dt / 2, dt)
    phase = np.arange(robot.dof)
    q = robot.reference_posture + 0.5 * np.sin(t[:, None] + phase)
    q_des = robot.reference_posture + 0.5 * np.sin(t[:, None] + phase + 0.4)
    zeros = np.zeros_like(q)
    arrays = {k: zeros for k in SIGNALS}
    arrays.update(t=t, q=q, q_des=q_des)
    meta = {
        "robot": {"source": source, "gravity": gravity},
        "joint_names": robot.joint_names,
    }
    return SimResult(**arrays, meta=meta)


@pytest.fixture(scope="module")
def paper() -> st.Robot:
    return load("paper_2dof", 9.8)


@pytest.fixture(scope="module")
def paper_result(paper: st.Robot) -> SimResult:
    return make_result(paper, "paper_2dof")


@pytest.fixture(scope="module")
def paper_dir(paper_result: SimResult, tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("paper_run")
    paper_result.save(d)
    return d


def decode(packed: bytes) -> dict:
    return umsgpack.unpackb(packed)


def recorded_scene(robot: st.Robot, result: SimResult, **kw: float) -> RecordingWindow:
    import meshcat

    window = RecordingWindow()
    vscene.build_result_scene(meshcat.Visualizer(window=window), robot, result, **kw)
    return window


def node(window: RecordingWindow, path: str):
    from meshcat.servers.tree import find_node

    return find_node(window.tree, [p for p in path.split("/") if p])


def listening_sockets(pid: int) -> list[tuple[str, int]]:
    """(address, port) of every TCP socket in LISTEN state owned by process pid."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        m = re.match(r"socket:\[(\d+)\]", target)
        if m:
            inodes.add(m.group(1))
    out = []
    for table, v6 in (("/proc/net/tcp", False), ("/proc/net/tcp6", True)):
        if not os.path.exists(table):
            continue
        for line in Path(table).read_text().splitlines()[1:]:
            cols = line.split()
            local, state, inode = cols[1], cols[3], cols[9]
            if state != "0A" or inode not in inodes:  # 0A = LISTEN
                continue
            addr_hex, port_hex = local.split(":")
            raw = bytes.fromhex(addr_hex)
            if v6:
                words = b"".join(raw[i : i + 4][::-1] for i in range(0, 16, 4))
                addr = socket.inet_ntop(socket.AF_INET6, words)
            else:
                addr = socket.inet_ntop(socket.AF_INET, raw[::-1])
            out.append((addr, int(port_hex, 16)))
    return out


def port_is_free(port: int, host: str = "127.0.0.1") -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind((host, port))
        except OSError:
            return False
    return True


# ---------------------------------------------------------------------------------- packaging
def test_top_level_import_does_not_import_meshcat():
    code = "import sys, supertwist; assert 'meshcat' not in sys.modules, 'meshcat imported'"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_all_is_sorted_and_importable():
    assert list(viz.__all__) == sorted(viz.__all__)
    for name in viz.__all__:
        assert getattr(viz, name) is not None
    assert {"Player", "LiveView", "write_html", "serve_result", "ViewerError"} <= set(viz.__all__)
    assert issubclass(viz.ViewerError, st.SupertwistError)


# ---------------------------------------------------------------------------------- timing
@pytest.mark.parametrize(("speed", "fps"), [(1.0, 30.0), (2.0, 30.0), (0.5, 24.0)])
def test_animation_samples_follow_recorded_time(speed, fps):
    t = np.arange(0.0, 10.0 + 5e-4, 1e-3)
    idx = vscene.animation_samples(t, speed, fps)
    assert len(idx) == int(np.floor(10.0 * fps / speed)) + 1
    # frame k (shown at k / fps of wall time) holds the sample at recorded time k * speed / fps
    k = np.arange(len(idx))
    assert np.max(np.abs(t[idx] - k * speed / fps)) <= 0.5e-3 + 1e-12
    assert idx[0] == 0 and idx[-1] == len(t) - 1


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_speed_or_fps_is_a_viewer_error(bad):
    t = np.linspace(0, 1, 11)
    with pytest.raises(viz.ViewerError, match="speed"):
        vscene.animation_samples(t, bad, 30.0)
    with pytest.raises(viz.ViewerError, match="fps"):
        vscene.animation_samples(t, 1.0, bad)


# ---------------------------------------------------------------------------------- scene
def test_recorded_scene_has_robot_ghost_paths_camera_and_animation(paper, paper_result):
    speed, fps = 2.0, 20.0
    w = recorded_scene(paper, paper_result, speed=speed, fps=fps)
    visual = paper.visual_model
    assert visual is not None
    names = [g.name for g in visual.geometryObjects]
    robot_nodes = node(w, "meshcat/supertwist/robot/visuals")
    ghost_nodes = node(w, "meshcat/supertwist/ghost/visuals")
    assert set(robot_nodes) == set(names)
    fixed = {g.name for g in visual.geometryObjects if g.parentJoint == 0}
    assert fixed and set(ghost_nodes) == set(names) - fixed  # the base is not ghosted
    for name in ghost_nodes:
        obj = decode(ghost_nodes[name].object)["object"]
        (material,) = obj["materials"]
        assert material["transparent"] and material["opacity"] == pytest.approx(
            vscene.GHOST_RGBA[3]
        )
    for which in ("actual", "desired"):
        line = decode(node(w, f"meshcat/supertwist/paths/{which}").object)["object"]
        assert line["object"]["type"] == "Line"
    (anim,) = [decode(n.animation) for n in _walk(w) if n.animation is not None]
    n_frames = int(np.floor(10.0 * fps / speed)) + 1
    clips = anim["animations"]
    assert len(clips) == len(robot_nodes) + len(ghost_nodes)
    for clip in clips:
        assert clip["clip"]["fps"] == fps
        for track in clip["clip"]["tracks"]:
            assert [k["time"] for k in track["keys"]] == list(range(n_frames))
    cam = node(w, "Cameras/default/rotated/<object>")
    (prop,) = [decode(p) for p in cam.properties]
    assert prop["property"] == "position"


def test_animation_frames_place_the_tool_where_kinematics_says(paper, paper_result):
    """The tool sphere's keyframes are the forward kinematics of the decimated q (shifted)."""
    fps = 10.0
    w = recorded_scene(paper, paper_result, speed=1.0, fps=fps)
    shift = np.array(decode(node(w, "meshcat/supertwist").transform)["matrix"]).reshape(4, 4).T
    (anim,) = [decode(n.animation) for n in _walk(w) if n.animation is not None]
    visual = paper.visual_model
    tool_geom = next(
        g for g in visual.geometryObjects if g.parentFrame == paper.model.getFrameId("tool")
    )
    clip = next(
        c for c in anim["animations"] if c["path"].endswith(f"robot/visuals/{tool_geom.name}")
    )
    pos = next(tr for tr in clip["clip"]["tracks"] if tr["name"] == ".position")
    idx = vscene.animation_samples(paper_result.t, 1.0, fps)
    for k in (0, 17, len(idx) - 1):
        expected = paper.frame_position(paper_result.q[idx[k]], "tool")
        got = np.array(pos["keys"][k]["value"])
        np.testing.assert_allclose(got, expected, atol=1e-6)
    assert np.allclose(shift[:3, :3], np.eye(3))


def test_camera_sees_the_whole_motion(paper, paper_result):
    w = recorded_scene(paper, paper_result)
    shift = np.array(decode(node(w, "meshcat/supertwist").transform)["matrix"]).reshape(4, 4).T
    center = -shift[:3, 3]
    cam = decode(node(w, "Cameras/default/rotated/<object>").properties[0])["value"]
    cam_world = np.array([cam[0], -cam[2], cam[1]])  # viewer y-up -> world z-up
    tool = vscene.tool_path(paper, paper_result.q)
    radius = np.max(np.linalg.norm(tool - center, axis=1))
    # every tool position lies inside the 75 deg vertical field of view around the centre
    assert np.linalg.norm(cam_world) * np.tan(np.radians(37.5)) > radius
    assert cam_world[2] > 0  # looking from above the robot's centre


def test_primitive_shapes_when_the_urdf_has_no_visuals():
    robot = load(THREE_DOF_NO_VISUALS)
    assert robot.visual_model is None
    geom = vscene.primitive_visual_model(robot)
    capsules = [g for g in geom.geometryObjects if g.name.startswith("link_")]
    assert len(capsules) == 4  # base->j1, j1->j2, j2->j3, j3->tool (all of non-zero length)
    # property: each capsule spans the segment between consecutive origins, at any q
    rng = np.random.default_rng(0)
    data = robot.model.createData()
    gdata = pin.GeometryData(geom)
    tool = robot.model.getFrameId(robot.tool_frame)
    for _ in range(5):
        q = rng.uniform(-2, 2, robot.dof)
        pin.framesForwardKinematics(robot.model, data, q)
        pin.updateGeometryPlacements(robot.model, data, geom, gdata)
        ends = [np.zeros(3)] + [data.oMi[j].translation for j in range(1, robot.model.njoints)]
        ends.append(data.oMf[tool].translation)
        pairs = [
            (a, b) for a, b in zip(ends[:-1], ends[1:], strict=True) if np.linalg.norm(b - a) > 1e-6
        ]
        for cap, (a, b) in zip(capsules, pairs, strict=True):
            m = gdata.oMg[geom.getGeometryId(cap.name)]
            np.testing.assert_allclose(m.translation, (a + b) / 2, atol=1e-12)
            axis = m.rotation[:, 2]
            np.testing.assert_allclose(axis, (b - a) / np.linalg.norm(b - a), atol=1e-12)
            assert cap.geometry.halfLength * 2 == pytest.approx(np.linalg.norm(b - a))
    result = make_result(robot, THREE_DOF_NO_VISUALS, duration=1.0)
    w = recorded_scene(robot, result)
    assert set(node(w, "meshcat/supertwist/robot/visuals")) == {
        g.name for g in geom.geometryObjects
    }


def test_robot_result_mismatch_is_a_clear_error(paper):
    other = load(THREE_DOF_NO_VISUALS)
    result = make_result(other, "x", duration=0.1)
    with pytest.raises(viz.ViewerError, match="3 joints.*2"):
        recorded_scene(paper, result)


def test_write_html_is_self_contained_and_atomic(paper, paper_result, tmp_path):
    out = viz.write_html(paper_result, paper, tmp_path / "sub" / "view.html", speed=2.0)
    text = out.read_text()
    assert "new MeshCat.Viewer" in text and "handle_command_bytearray" in text
    assert not re.search(r"""(src|href)=["']?(https?:)?//""", text)  # nothing fetched
    assert not list(tmp_path.glob("sub/*.tmp"))
    with pytest.raises(viz.ViewerError, match="outside the run"):
        viz.write_html(paper_result, paper, tmp_path / "bad.html", paused_at=11.0)
    assert not (tmp_path / "bad.html").exists()


def _walk(w: RecordingWindow):
    from meshcat.servers.tree import walk

    return walk(w.tree)


# ---------------------------------------------------------------------------------- server
def test_server_binds_loopback_only_and_frees_its_port():
    with viz.MeshcatServer(port=0) as server:
        socks = listening_sockets(server.pid)
        assert len(socks) == 2  # web + zmq
        assert all(addr == "127.0.0.1" for addr, _ in socks), socks
        assert server.port in {p for _, p in socks}
        port, pid = server.port, server.pid
    assert not Path(f"/proc/{pid}").exists() or _is_zombie_free(pid)
    assert port_is_free(port)


def _is_zombie_free(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().split()[2]
    except OSError:
        return True
    return state not in ("R", "S", "D")


def test_port_in_use_takes_the_next_free_one():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with viz.MeshcatServer(port=port) as server:
            assert server.requested_port == port
            assert server.port > port
            assert "in use" in server.log_path.read_text()


def test_server_that_cannot_start_names_its_log():
    server = viz.MeshcatServer(host="256.0.0.1", port=0, timeout=10.0)
    with pytest.raises(viz.ViewerError, match="server log: .*server.log") as exc:
        server.start()
    assert exc.value.log_path is not None and exc.value.log_path.exists()
    assert not server.running
    shutil.rmtree(exc.value.log_path.parent)  # kept for the user on failure; tidy up here


def test_dead_server_raises_instead_of_hanging():
    with viz.MeshcatServer(port=0, timeout=1.0) as server:
        vis = server.visualizer()
        os.kill(server.pid, signal.SIGKILL)
        time.sleep(0.2)
        t0 = time.monotonic()
        with pytest.raises(viz.ViewerError, match="did not answer"):
            vis["x"].set_transform(np.eye(4))
        assert time.monotonic() - t0 < 5.0
        log_dir = server.log_path.parent
    assert log_dir.exists()  # a server that died on its own keeps its log
    shutil.rmtree(log_dir)


def _scene_commands(server: viz.MeshcatServer) -> list[dict]:
    html = server.visualizer().static_html()
    blobs = re.findall(r"octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


@pytest.mark.parametrize("background", [True, False])
def test_live_view_puts_the_tool_where_kinematics_says(paper, background):
    q = np.array([0.4, -0.9])
    q_des = np.array([0.1, 0.2])
    with viz.LiveView(paper, rate_hz=25.0, port=0, background=background) as live:
        assert live.rate_hz == 25.0 and live.steps_per_update(1e-4) == 400
        live.update(0.0, np.zeros(2), np.zeros(2))
        live.update(0.1, q, q_des)
        live.flush()
        assert live.sent >= 1 and live.t == pytest.approx(0.1)
        cmds = _scene_commands(live.server)
        url, pid = live.url, live.server.pid
    assert url.startswith("http://127.0.0.1:")
    shift = next(
        c for c in cmds if c["type"] == "set_transform" and c["path"] == "/meshcat/supertwist"
    )
    offset = np.array(shift["matrix"]).reshape(4, 4).T[:3, 3]
    tool_geom = next(
        g.name
        for g in paper.visual_model.geometryObjects
        if g.parentFrame == paper.model.getFrameId("tool")
    )
    for root, conf in (("robot", q), ("ghost", q_des)):
        tf = next(
            c
            for c in cmds
            if c["type"] == "set_transform" and c["path"].endswith(f"{root}/visuals/{tool_geom}")
        )
        pos = np.array(tf["matrix"]).reshape(4, 4).T[:3, 3]
        np.testing.assert_allclose(pos, paper.frame_position(conf, "tool"), atol=1e-6)
    assert np.all(np.isfinite(offset))
    assert not Path(f"/proc/{pid}").exists() or _is_zombie_free(pid)


def test_player_serves_and_closes(paper, paper_result):
    with viz.Player(paper, port=0, fps=10.0) as player:
        url = player.play(paper_result)
        assert url == player.url and f":{player.port}/" in url
        port = player.port
        cmds = _scene_commands(player.server)
        assert any(c["type"] == "set_animation" for c in cmds)
    assert port_is_free(port)


def test_live_view_rejects_bad_rate(paper):
    with pytest.raises(viz.ViewerError, match="rate_hz"):
        viz.LiveView(paper, rate_hz=0.0)


# ---------------------------------------------------------------------------------- CLI
def test_cli_view_html(paper_dir, tmp_path, capsys):
    from supertwist.cli import main

    out = tmp_path / "page.html"
    assert main(["view", str(paper_dir), "--html", str(out), "--speed", "2", "--fps", "15"]) == 0
    assert "wrote" in capsys.readouterr().out
    assert out.stat().st_size > 100_000


def test_cli_view_missing_result_is_a_clear_error(tmp_path, capsys):
    from supertwist.cli import main

    assert main(["view", str(tmp_path / "nothing")]) == 2
    assert "no result" in capsys.readouterr().err


def _children(pid: int) -> list[int]:
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_cli_view_serves_until_signal_then_cleans_up(paper_dir, sig):
    exe = Path(sys.executable).with_name("supertwist")
    proc = subprocess.Popen(
        [str(exe), "view", str(paper_dir), "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        url = None
        deadline = time.monotonic() + 30
        assert proc.stdout is not None
        while url is None and time.monotonic() < deadline:
            line = proc.stdout.readline()
            m = re.search(r"at (http://127\.0\.0\.1:(\d+)/static/)", line)
            if m:
                url, port = m.group(1), int(m.group(2))
        assert url is not None, "no URL printed"
        (server_pid,) = _children(proc.pid)
        assert all(a == "127.0.0.1" for a, _ in listening_sockets(server_pid))
        proc.send_signal(sig)
        rest, _ = proc.communicate(timeout=15)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, rest
    assert "stopping" in rest
    assert not Path(f"/proc/{server_pid}").exists() or _is_zombie_free(server_pid)
    assert port_is_free(port)


@pytest.mark.parametrize("source", ["paper_2dof", "panda"])
def test_live_server_sends_the_whole_scene_to_a_websocket_client(source):
    """What a browser receives on connecting: every mesh of robot and ghost, then the rest."""
    import asyncio

    from tornado.websocket import websocket_connect

    robot = load(source, 9.8)
    result = make_result(robot, source, duration=2.0)

    async def receive(url: str) -> list[dict]:
        conn = await websocket_connect(url, max_message_size=2**30)
        msgs = []
        try:
            while True:
                raw = await asyncio.wait_for(conn.read_message(), 2.0)
                if raw is None:
                    break
                msgs.append(umsgpack.unpackb(raw))
        except asyncio.TimeoutError:
            pass
        finally:
            conn.close()
            try:
                while await asyncio.wait_for(conn.read_message(), 5.0) is not None:
                    pass
            except asyncio.TimeoutError:
                pass
        return msgs

    with viz.Player(robot, port=0, fps=10.0) as player:
        url = player.play(result).replace("http://", "ws://").replace("/static/", "/")
        msgs = asyncio.run(receive(url))
    objects = {m["path"] for m in msgs if m["type"] == "set_object"}
    names = {g.name for g in robot.visual_model.geometryObjects}
    assert {f"/meshcat/supertwist/robot/visuals/{n}" for n in names} <= objects
    moving = {g.name for g in robot.visual_model.geometryObjects if g.parentJoint != 0}
    assert {f"/meshcat/supertwist/ghost/visuals/{n}" for n in moving} <= objects
    assert sum(m["type"] == "set_animation" for m in msgs) == 1
    props = [m for m in msgs if m["type"] == "set_property"]
    assert {p["property"] for p in props} >= {"top_color", "bottom_color", "position"}
