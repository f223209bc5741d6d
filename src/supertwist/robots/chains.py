"""Generated serial chains as URDF text (for tests, examples and benchmarks)."""

from __future__ import annotations

__all__ = ["chain_urdf"]


def chain_urdf(
    joint_types: list[str] | int,
    *,
    link_length: float = 0.3,
    link_mass: float = 1.0,
    name: str = "chain",
    axes: list[str] | None = None,
) -> str:
    """URDF XML of a generated serial chain (for tests, examples and benchmarks).

    Args:
        joint_types: a list of ``"revolute"``, ``"continuous"``, ``"prismatic"`` or ``"fixed"``,
            or an integer n for n revolute joints.
        link_length: distance between consecutive joints along z [m].
        link_mass: mass of every link [kg] (uniform rod of radius 0.03 m).
        name: robot name.
        axes: per-joint axis as "x", "y" or "z"; default alternates z, y, y, x, y, z...

    Returns:
        The URDF text. Each moving joint ``j<i>`` has limits +-2.8 rad (or +-0.5 m), 10 rad/s,
        200 N m.
    """
    types = ["revolute"] * joint_types if isinstance(joint_types, int) else list(joint_types)
    default_axes = ["z", "y", "y", "x", "y", "z"]
    vec = {"x": "1 0 0", "y": "0 1 0", "z": "0 0 1"}
    L, m, r = link_length, link_mass, 0.03
    ixx = m * (3 * r**2 + L**2) / 12
    izz = m * r**2 / 2

    def link(i: int) -> str:
        return (
            f'<link name="link{i}"><inertial><origin xyz="0 0 {L / 2}"/><mass value="{m}"/>'
            f'<inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{ixx}" iyz="0" izz="{izz}"/></inertial>'
            f'<visual><origin xyz="0 0 {L / 2}"/><geometry><cylinder radius="{r}" length="{L}"/>'
            "</geometry></visual></link>"
        )

    parts = [f'<robot name="{name}">', '<link name="base"/>', link(0)]
    parts.append(
        '<joint name="mount" type="fixed"><parent link="base"/><child link="link0"/></joint>'
    )
    for i, jt in enumerate(types):
        ax = vec[(axes or default_axes)[i % len(axes or default_axes)]]
        lim = ""
        if jt == "revolute":
            lim = '<limit lower="-2.8" upper="2.8" effort="200" velocity="10"/>'
        elif jt == "prismatic":
            lim = '<limit lower="-0.5" upper="0.5" effort="200" velocity="2"/>'
        elif jt == "continuous":
            lim = '<limit effort="200" velocity="10"/>'
        parts.append(
            f'<joint name="j{i + 1}" type="{jt}"><parent link="link{i}"/>'
            f'<child link="link{i + 1}"/><origin xyz="0 0 {L}"/><axis xyz="{ax}"/>{lim}</joint>'
        )
        parts.append(link(i + 1))
    parts.append(
        f'<joint name="tool_joint" type="fixed"><parent link="link{len(types)}"/>'
        f'<child link="tool"/><origin xyz="0 0 {L}"/></joint><link name="tool"/>'
    )
    parts.append("</robot>")
    return "\n".join(parts)
