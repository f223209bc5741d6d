"""URDF sources: resolve names, paths, xacro files and XML strings; validate them first.

Pinocchio (urdfdom) reports most URDF problems only on stderr and raises a bare
``ValueError: ... does not contain a valid URDF model``, and silently drops an ``<inertial>`` it
cannot parse. We parse the XML ourselves first so that every error carries the real reason and,
where there is one, the line: a DOCTYPE that declares entities is refused (urdfdom and our
parser would expand it differently), every number must parse and be finite, moving joints need
a non-zero axis and ``lower <= upper``. Files are read only when they are regular files below a
size cap; a ``.xacro`` file is expanded first (:mod:`supertwist.robots.xacro`). Mesh paths are
resolved inside the declared roots only (:func:`check_meshes`): the URDF's folder, the ROS
packages it uses (:class:`~supertwist.robots.PackageSearch`), and the folders given.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ._xml import (
    MOVING_JOINTS,
    check_inertial_numbers,
    check_joint_numbers,
    check_limit,
    element_lines,
    parse_root,
    refuse_entities,
)
from .errors import UnknownRobotError, URDFError
from .robots import (
    PackageSearch,
    RobotEntry,
    XacroError,
    available_robots,
    entry_urdf_path,
    expand_xacro,
    is_xacro,
    read_regular_file,
    resolve_mesh,
    robot_entry,
    share_dir,
)

_KNOWN = MOVING_JOINTS | {"fixed", "floating", "planar"}

#: largest URDF file read [bytes]
MAX_URDF_BYTES = 16 * 2**20
#: largest mesh file the visual geometry may load [bytes]
MAX_MESH_BYTES = 64 * 2**20
#: environment variable: extra folders (``os.pathsep``-separated) meshes may come from
MESH_ROOTS_ENV = "SUPERTWIST_MESH_ROOTS"


@dataclass
class URDFSource:
    """A URDF text with where it came from.

    Attributes:
        xml: the URDF text (a xacro file's expansion).
        label: the name or path, for messages.
        path: the real path of the file (the ``.xacro`` for a xacro), or None.
        entry: the table entry of a named robot, or None.
        search: where ROS packages are looked for; its ``found`` lists those used so far.
        xacro_args: the arguments a xacro file was expanded with (empty otherwise).
    """

    xml: str
    label: str
    path: Path | None = None
    entry: RobotEntry | None = None
    search: PackageSearch = field(default_factory=PackageSearch)
    xacro_args: dict[str, Any] = field(default_factory=dict)


@dataclass
class JointInfo:
    """One ``<joint>`` element."""

    name: str
    type: str
    parent: str
    child: str
    line: int | None
    mimic: str | None = None


@dataclass
class URDFInfo:
    """What we read from the XML before building the model."""

    name: str
    joints: list[JointInfo]
    links: list[str]
    meshes: list[str] = field(default_factory=list)


def _share() -> tuple[Path, ...]:
    try:
        return (share_dir(),)
    except FileNotFoundError:
        return ()


def resolve_source(
    source: str | os.PathLike[str],
    package_dirs: Sequence[str | os.PathLike[str]] = (),
    xacro_args: Mapping[str, Any] | None = None,
) -> URDFSource:
    """Turn a robot name, a URDF or xacro file path, or URDF XML into text.

    Args:
        source: the robot name, path or XML.
        package_dirs: folders searched first for ROS packages (``package://``, ``$(find)``).
        xacro_args: arguments of a ``.xacro`` file.

    Raises:
        UnknownRobotError: a plain word that is no built-in name and no file.
        URDFError: a path that does not exist or cannot be read, a xacro that does not
            expand, ``xacro_args`` for a file that is not xacro.
    """
    if isinstance(source, os.PathLike):
        src = _read_file(Path(source))
    elif not isinstance(source, str):
        raise URDFError(
            f"expected a robot name, a path or URDF XML as a string, got {type(source).__name__}"
        )
    elif source.strip().startswith("<"):
        src = URDFSource(xml=source, label="<URDF string>")
    elif robot_entry(source.strip()) is not None:
        entry = robot_entry(source.strip())
        assert entry is not None
        path = entry_urdf_path(entry)
        src = _read_file(path)
        src = URDFSource(xml=src.xml, label=entry.name, path=path, entry=entry)
    else:
        text = source.strip()
        path = Path(text).expanduser()
        if not (path.exists() or text.endswith((".urdf", ".xml", ".xacro")) or os.sep in text):
            raise UnknownRobotError(text, available_robots())
        src = _read_file(path)
    start = src.path.parent if src.path is not None else None
    src.search = PackageSearch.create(package_dirs, start=start, share=_share())
    if is_xacro(src.path, src.xml):
        _expand(src, xacro_args)
    elif xacro_args:
        raise URDFError(
            "xacro_args were given, but this is not a xacro file (a .xacro file, or XML "
            "declaring the xacro namespace); remove xacro_args",
            source=src.label,
        )
    return src


def _expand(src: URDFSource, xacro_args: Mapping[str, Any] | None) -> None:
    """Replace ``src.xml`` (a xacro) by its URDF expansion."""
    if src.path is None:
        raise URDFError(
            "this XML string is xacro: write it to a .xacro file and pass the path (its "
            "includes are relative to a file)",
            source=src.label,
        )
    try:
        src.xml, _ = expand_xacro(src.path, xacro_args, src.search)
    except XacroError as exc:
        raise URDFError(str(exc), source=src.label) from None
    src.xacro_args = dict(xacro_args or {})


def _read_file(path: Path) -> URDFSource:
    try:
        data = read_regular_file(path, MAX_URDF_BYTES, "URDF")
    except FileNotFoundError:
        raise URDFError(
            "file not found: check the path (relative paths are taken from the current "
            f"directory, {Path.cwd()})",
            source=str(path),
        ) from None
    except ValueError as exc:
        raise URDFError(str(exc), source=str(path)) from None
    except OSError as exc:
        raise URDFError(f"cannot be read: {exc}", source=str(path)) from exc
    try:
        xml = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise URDFError(f"cannot be read: not UTF-8 text ({exc})", source=str(path)) from None
    return URDFSource(xml=xml, label=str(path), path=path.resolve())


def validate(src: URDFSource) -> URDFInfo:
    """Check that the XML is a URDF that describes a fixed-base kinematic tree.

    Raises:
        URDFError: with the reason and the line.
    """
    label = src.label
    refuse_entities(src.xml, label)
    root = parse_root(src.xml, label)
    lines = element_lines(src.xml)
    if root.tag != "robot":
        raise URDFError(
            f"the root element is <{root.tag}>, a URDF needs <robot name=...>", source=label, line=1
        )
    links = _read_links(root, lines, label)
    for link in root.iter("link"):
        check_inertial_numbers(link, label, lines.get(("link", link.get("name", ""))))
    joints: list[JointInfo] = []
    for j in root.iter("joint"):
        if j.get("type") is None and j.find("parent") is None:
            continue  # e.g. <joint> inside a <transmission>
        joints.append(_read_joint(j, links, lines, label))
    _check_tree(joints, links, label)
    _check_mimic(joints, label)
    meshes = [m.get("filename", "") for m in root.iter("mesh")]
    return URDFInfo(name=root.get("name", "robot"), joints=joints, links=links, meshes=meshes)


def _read_links(root: ET.Element, lines: dict[tuple[str, str], int], label: str) -> list[str]:
    """The names of the ``<link>`` elements (named, unique, at least one)."""
    links = []
    for link in root.iter("link"):
        name = link.get("name")
        if not name:
            raise URDFError("a <link> has no name attribute", source=label)
        if name in links:
            raise URDFError(
                f"link {name!r} is defined twice", source=label, line=lines.get(("link", name))
            )
        links.append(name)
    if not links:
        raise URDFError("the URDF has no <link>", source=label)
    return links


def _read_joint(
    j: ET.Element, links: list[str], lines: dict[tuple[str, str], int], label: str
) -> JointInfo:
    """One kinematic ``<joint>``: a known fixed-base type between two defined links."""
    name = j.get("name") or ""
    jline: int | None = lines.get(("joint", name))
    jtype = j.get("type", "")
    if not name:
        raise URDFError("a <joint> has no name attribute", source=label)
    if jtype not in _KNOWN:
        raise URDFError(
            f"joint {name!r} has unknown type {jtype!r}; valid types: {', '.join(sorted(_KNOWN))}",
            source=label,
            line=jline,
        )
    parent, child = j.find("parent"), j.find("child")
    if parent is None or child is None or not parent.get("link") or not child.get("link"):
        raise URDFError(
            f"joint {name!r} needs <parent link=...> and <child link=...>",
            source=label,
            line=jline,
        )
    for role, link_name in (("parent", parent.get("link")), ("child", child.get("link"))):
        if link_name not in links:
            raise URDFError(
                f"joint {name!r} names {role} link {link_name!r}, which is not defined; "
                "add the <link> or fix the name",
                source=label,
                line=jline,
            )
    if jtype in ("floating", "planar"):
        raise URDFError(
            f"joint {name!r} is of type {jtype!r}: that is a floating or mobile base. "
            "supertwist controls fixed-base serial arms; make the joint 'fixed' or remove it",
            source=label,
            line=jline,
        )
    if jtype in ("revolute", "prismatic") or (
        jtype == "continuous" and j.find("limit") is not None
    ):
        check_limit(j, name, jtype, label, jline)
    check_joint_numbers(j, name, jtype, label, jline)
    mimic = j.find("mimic")
    return JointInfo(
        name,
        jtype,
        parent.get("link", ""),
        child.get("link", ""),
        jline,
        (mimic.get("joint") or "") if mimic is not None else None,
    )


def _check_mimic(joints: list[JointInfo], label: str) -> None:
    """Every ``<mimic joint=...>`` names another moving joint of the file."""
    moving = {j.name for j in joints if j.type in MOVING_JOINTS}
    for j in joints:
        if j.mimic is None:
            continue
        if j.mimic == "" or j.mimic not in moving or j.mimic == j.name:
            what = "itself" if j.mimic == j.name else f"{j.mimic!r}, which is no moving joint"
            raise URDFError(
                f"joint {j.name!r}: <mimic joint=...> names {what}; name the moving joint it "
                f"follows (one of {sorted(moving - {j.name})[:8]}) or remove the <mimic>",
                source=label,
                line=j.line,
            )


def _check_tree(joints: list[JointInfo], links: list[str], label: str) -> None:
    """Every link but one (the base) is the child of exactly one joint."""
    children = [j.child for j in joints]
    for c in set(children):
        if children.count(c) > 1:
            raise URDFError(
                f"link {c!r} is the child of several joints (a closed loop)", source=label
            )
    roots = [name for name in links if name not in children]
    if len(roots) != 1:
        raise URDFError(
            f"expected one root link, found {len(roots)} ({', '.join(roots[:5])}): every link "
            "but the base must be the child of a joint",
            source=label,
        )


def package_dirs_for(src: URDFSource) -> list[str]:
    """Folders in which Pinocchio looks up ``package://`` URIs of ``src`` (parents of packages)."""
    dirs = [str(p.parent) for p in src.search.found.values()]
    return list(dict.fromkeys([*dirs, *map(str, _share())]))


def _packages_used(info: URDFInfo) -> list[str]:
    return list(
        dict.fromkeys(
            u[len("package://") :].split("/", 1)[0]
            for u in info.meshes
            if u.startswith("package://")
        )
    )


def mesh_roots(
    src: URDFSource, info: URDFInfo, extra: Sequence[str | os.PathLike[str]] = ()
) -> list[Path]:
    """The folders meshes of ``src`` may come from (real paths, each once).

    The URDF's folder (the current directory for an XML string); the folder of every ROS
    package it uses (``package://``, a xacro's ``$(find)``), found by ``src.search``; the
    nearest enclosing folder with a ``package.xml`` (its own package); the folders given as
    ``package_dirs``; the example-robot-data folder; and ``extra`` plus the folders listed in
    ``$SUPERTWIST_MESH_ROOTS``.
    """
    base = src.path.parent if src.path is not None else Path.cwd()
    roots = [base]
    for pkg in _packages_used(info):
        src.search.find(pkg)
    roots += list(src.search.found.values())
    roots += [p for p in [base, *base.parents] if (p / "package.xml").is_file()][:1]
    roots += list(src.search.package_dirs)
    roots += [d / "example-robot-data" for d in _share()]
    env = [x for x in os.environ.get(MESH_ROOTS_ENV, "").split(os.pathsep) if x]
    roots += [Path(x).expanduser() for x in [*extra, *env]]
    return list(dict.fromkeys(Path(os.path.realpath(r)) for r in roots))


def check_meshes(
    src: URDFSource, info: URDFInfo, extra_roots: Sequence[str | os.PathLike[str]] = ()
) -> tuple[dict[str, str], list[str]]:
    """Resolve every mesh URI of ``info`` inside :func:`mesh_roots`.

    Returns:
        ``(resolved, problems)``: URI -> real path of the meshes that may be loaded, and one
        ``"URI: reason"`` per mesh that is missing or refused (the reason names the roots).
    """
    base = src.path.parent if src.path is not None else Path.cwd()
    roots = mesh_roots(src, info, extra_roots)
    searched = src.search.describe()
    resolved: dict[str, str] = {}
    problems: list[str] = []
    for uri in dict.fromkeys(info.meshes):
        try:
            path = resolve_mesh(uri, base, src.search.find, roots, MAX_MESH_BYTES, searched)
            resolved[uri] = str(path)
        except (ValueError, OSError) as exc:
            problems.append(f"{uri}: {exc}")
    return resolved, problems


def with_mesh_paths(xml: str, resolved: dict[str, str]) -> str:
    """``xml`` with each ``<mesh filename>`` replaced by its resolved absolute path."""
    root = ET.fromstring(xml)
    for m in root.iter("mesh"):
        fn = m.get("filename", "")
        if fn in resolved:
            m.set("filename", resolved[fn])
    return ET.tostring(root, encoding="unicode")
