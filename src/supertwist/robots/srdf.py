"""The SRDF reference posture of a named robot (its first ``group_state``)."""

from __future__ import annotations

import xml.etree.ElementTree as ET

from .table import RobotEntry, robots_root

__all__ = ["srdf_posture"]


def srdf_posture(entry: RobotEntry | None) -> dict[str, float]:
    """Joint values of the SRDF reference posture of a named robot (first group_state)."""
    if entry is None or entry.srdf is None:
        return {}
    path = robots_root() / entry.srdf
    if not path.exists():
        return {}
    root = ET.parse(path).getroot()
    states = list(root.iter("group_state"))
    if not states:
        return {}
    return {j.get("name", ""): float(j.get("value", "0")) for j in states[0].iter("joint")}
