"""Grippers and tools found from a URDF's structure: which joints to lock, which frame is the tool.

A URDF of an arm often carries a gripper: a Robotiq ``finger_joint`` with ``<mimic>`` joints, a
pair of fingers, a jaw. None of these is an arm joint. :func:`find_gripper` walks the kinematic
tree from the base along the arm: while the next moving joint is single and shows no sign of
a gripper, it is an arm joint. It stops at the first of

* a ``<mimic>`` joint, or the joint a mimic joint follows (its master);
* a joint whose name says gripper (``finger``, ``gripper``, ``jaw``, ``knuckle``, ``claw``),
  or a last joint (nothing moves after it) whose child link's name does;
* a branch (several moving joints after one link) that holds one of the above.

The link where it stopped is the **flange**; every moving joint past it is a gripper joint. A
tree that branches with no sign of a gripper is not one: it is left for the serial-chain check
(which asks for ``tip``). The default tool frame is on the flange side of the gripper: the
frame fixed to the flange whose name says tool (``tcp``, ``tool``, ``end_effector``, ``ee``,
``flange``, ``hand``, ``tip``), else the flange link itself.
"""

from __future__ import annotations

import fnmatch
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from ._urdf import JointInfo, URDFInfo
from ._xml import MOVING_JOINTS
from .robots import GRIPPER_PATTERN

__all__ = [
    "Gripper",
    "TOOL_HINTS",
    "chain_end_frame",
    "describe_robot",
    "find_gripper",
    "match_joints",
    "tool_link",
]

#: name parts of a tool frame, most specific first
TOOL_HINTS = ("tcp", "tool", "end_effector", "ee", "flange", "hand", "tip")


@dataclass
class Gripper:
    """What :func:`find_gripper` found.

    Attributes:
        joints: the gripper's moving joints (base to tip order), empty when there is none.
        flange: the link where the arm ends (the last arm joint's child), or None.
        evidence: why, one phrase per kind of evidence (e.g. ``"mimic joints"``).
    """

    joints: list[str] = field(default_factory=list)
    flange: str | None = None
    evidence: list[str] = field(default_factory=list)


def _by_parent(info: URDFInfo) -> dict[str, list[JointInfo]]:
    out: dict[str, list[JointInfo]] = {}
    for j in info.joints:
        out.setdefault(j.parent, []).append(j)
    return out


def _frontier(link: str, kids: dict[str, list[JointInfo]]) -> list[JointInfo]:
    """The moving joints reached from ``link`` through fixed joints only."""
    out, todo = [], [link]
    while todo:
        for j in kids.get(todo.pop(), []):
            if j.type in MOVING_JOINTS:
                out.append(j)
            else:
                todo.append(j.child)
    return out


def _subtree(joints: Sequence[JointInfo], kids: dict[str, list[JointInfo]]) -> list[JointInfo]:
    out, todo = [], list(joints)
    while todo:
        j = todo.pop(0)
        out.append(j)
        todo.extend(kids.get(j.child, []))
    return out


def _signs(j: JointInfo, masters: set[str], kids: dict[str, list[JointInfo]]) -> list[str]:
    """The signs that ``j`` is a gripper joint (a child link's name counts on a last joint)."""
    found = []
    if j.mimic is not None:
        found.append("mimic joints")
    if j.name in masters:
        found.append("a joint that mimic joints follow")
    last = not any(k.type in MOVING_JOINTS for k in _subtree(kids.get(j.child, []), kids))
    if GRIPPER_PATTERN.search(j.name) or (last and GRIPPER_PATTERN.search(j.child)):
        found.append("gripper names (finger, gripper, jaw, knuckle, claw)")
    return found


def find_gripper(info: URDFInfo) -> Gripper:
    """The gripper of a URDF found by structure (module docstring); empty when there is none."""
    kids = _by_parent(info)
    masters = {j.mimic for j in info.joints if j.mimic is not None}
    children = {j.child for j in info.joints}
    roots = [ln for ln in info.links if ln not in children]
    if len(roots) != 1:
        return Gripper()
    link = roots[0]
    while True:
        nxt = _frontier(link, kids)
        if not nxt:
            return Gripper()
        signs = [s for j in nxt for s in _signs(j, masters, kids)]
        if len(nxt) == 1 and not signs:
            link = nxt[0].child
            continue
        rest = [j for j in _subtree(nxt, kids) if j.type in MOVING_JOINTS]
        signs += [s for j in rest for s in _signs(j, masters, kids)]
        if not signs:
            return Gripper()  # a branch without a gripper: a tree, not a tool
        return Gripper([j.name for j in rest], link, list(dict.fromkeys(signs)))


def tool_link(info: URDFInfo, gripper: Gripper) -> str | None:
    """The default tool frame of an arm with a gripper: fixed to the flange, named like a tool.

    Returns:
        The link name, or None when ``gripper`` has no flange.
    """
    if gripper.flange is None:
        return None
    kids = _by_parent(info)
    fixed, todo = [gripper.flange], [gripper.flange]
    while todo:
        for j in kids.get(todo.pop(), []):
            if j.type not in MOVING_JOINTS:
                fixed.append(j.child)
                todo.append(j.child)
    for hint in TOOL_HINTS:
        for name in reversed(fixed):
            low = name.lower()
            if hint in low and not GRIPPER_PATTERN.search(low):
                return name
    return gripper.flange


def match_joints(patterns: Sequence[str], names: Sequence[str]) -> tuple[list[str], list[str]]:
    """The joints that ``patterns`` (names or globs, ``*``/``?``/``[...]``) name, in order.

    Returns:
        ``(matched, unmatched)``: joint names in ``names`` order, and the patterns that match
        no joint.
    """
    hit = {p: [n for n in names if n == p or fnmatch.fnmatchcase(n, p)] for p in patterns}
    matched = [n for n in names if any(n in v for v in hit.values())]
    return matched, [p for p, v in hit.items() if not v]


def chain_end_frame(model: pin.Model) -> str:
    """The frame at the end of a model's chain: named like a tool, else the farthest one.

    Among the frames fixed to the last joint (bodies and operational frames), the first whose
    name holds a :data:`TOOL_HINTS` part (and not ``finger``), else the one farthest from the
    joint, else the joint itself.
    """
    last = model.njoints - 1
    frames = [
        f
        for f in model.frames
        if f.parentJoint == last and f.type in (pin.FrameType.BODY, pin.FrameType.OP_FRAME)
    ]
    if not frames:
        return str(model.names[last])
    for hint in TOOL_HINTS:
        for f in reversed(frames):
            if hint in f.name.lower() and "finger" not in f.name.lower():
                return str(f.name)
    far = max(frames, key=lambda f: float(np.linalg.norm(f.placement.translation)))
    return str(far.name)


def describe_robot(robot: Any) -> list[str]:
    """What was locked and why, which frame is the tool, where the ROS packages came from.

    Args:
        robot: a :class:`~supertwist.Robot` (its ``lock_reasons``, ``tool_frame``, ``origin``).

    Returns:
        Lines such as ``"locked     finger_joint, ... (gripper)"`` and ``"tool frame flange"``.
    """
    lines = []
    by_reason: dict[str, list[str]] = {}
    for name, why in robot.lock_reasons.items():
        by_reason.setdefault(why, []).append(name)
    for why, names in by_reason.items():
        lines.append(f"locked     {', '.join(names)} ({why})")
    if not robot.lock_reasons:
        lines.append("locked     nothing")
    lines.append(f"tool frame {robot.tool_frame}")
    if robot.origin is not None:
        for pkg, folder in robot.origin.packages.items():
            lines.append(f"package    {pkg}: {folder}")
    return lines
