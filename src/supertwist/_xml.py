"""The URDF checks made on the XML itself: entities, element lines, parsing, every number."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

from .errors import URDFError

#: the joint types that move (one degree of freedom each)
MOVING_JOINTS = {"revolute", "continuous", "prismatic"}

__all__ = [
    "MOVING_JOINTS",
    "check_inertial_numbers",
    "check_joint_numbers",
    "check_limit",
    "element_lines",
    "number",
    "numbers",
    "parse_root",
    "refuse_entities",
]


def element_lines(xml: str) -> dict[tuple[str, str], int]:
    """Map (tag, name attribute) -> line, using expat's position info."""
    import xml.parsers.expat as expat

    lines: dict[tuple[str, str], int] = {}
    p = expat.ParserCreate()

    def start(tag: str, attrs: dict[str, str]) -> None:
        if "name" in attrs:
            lines.setdefault((tag, attrs["name"]), p.CurrentLineNumber)

    p.StartElementHandler = start
    try:
        p.Parse(xml, True)
    except expat.ExpatError:
        pass
    return lines


def refuse_entities(xml: str, label: str) -> None:
    """Raise URDFError when the XML declares entities (in a DOCTYPE) or references a DTD.

    urdfdom (TinyXML) does not expand internal entities where Python's parser does: the two
    would read different numbers from the same file, so such a file is refused outright.
    """
    import xml.parsers.expat as expat

    p = expat.ParserCreate()
    found: list[tuple[str, int]] = []

    def entity(name: str, *args: object) -> None:
        found.append((f"declares the entity {name!r}", p.CurrentLineNumber))
        raise _StopParse

    def doctype(name: str, sysid: str | None, pubid: str | None, internal: int) -> None:
        if sysid or pubid:
            found.append((f"references the external DTD {sysid or pubid!r}", p.CurrentLineNumber))
            raise _StopParse

    p.EntityDeclHandler = entity
    p.StartDoctypeDeclHandler = doctype
    try:
        p.Parse(xml, True)
    except (expat.ExpatError, _StopParse):
        pass
    if found:
        what, line = found[0]
        raise URDFError(
            f"the DOCTYPE {what}: entities and DTDs are refused (urdfdom would read the file "
            "differently); write the values out",
            source=label,
            line=line,
        )


class _StopParse(Exception):
    pass


def parse_root(xml: str, label: str) -> ET.Element:
    """The root element of ``xml``; URDFError with the line on malformed XML."""
    try:
        return ET.fromstring(xml)
    except ET.ParseError as exc:
        line, col = exc.position
        reason = str(exc).split(":")[0]
        raise URDFError(
            f"malformed XML: {reason} (column {col}); fix the XML syntax", source=label, line=line
        ) from None


def number(val: str, what: str, label: str, line: int | None) -> float:
    """``val`` as a finite float; URDFError naming ``what`` and the value otherwise."""
    try:
        x = float(val)
    except ValueError:
        raise URDFError(f"{what} = {val!r} is not a number", source=label, line=line) from None
    if not math.isfinite(x):
        raise URDFError(f"{what} = {val!r} is not a finite number", source=label, line=line)
    return x


def numbers(
    val: str | None, count: int, what: str, label: str, line: int | None
) -> list[float] | None:
    """``count`` space-separated finite numbers (None when the attribute is absent)."""
    if val is None:
        return None
    parts = val.split()
    if len(parts) != count:
        raise URDFError(
            f"{what} = {val!r} must be {count} numbers separated by spaces", source=label, line=line
        )
    return [number(x, what, label, line) for x in parts]


def check_inertial_numbers(link: ET.Element, label: str, line: int | None) -> None:
    """Every number of a link's ``<inertial>`` parses and is finite; mass >= 0."""
    name = link.get("name", "")
    for inertial in link.findall("inertial"):
        mass = inertial.find("mass")
        if mass is not None:
            m = number(mass.get("value", ""), f"link {name!r}: <mass value>", label, line)
            if m < 0:
                raise URDFError(
                    f"link {name!r}: <mass value={mass.get('value')!r}> is negative; a mass "
                    "must be >= 0 [kg]",
                    source=label,
                    line=line,
                )
        inertia = inertial.find("inertia")
        if inertia is not None:
            for attr in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                raw = inertia.get(attr, "0")
                number(raw, f"link {name!r}: <inertia {attr}>", label, line)
        origin = inertial.find("origin")
        if origin is not None:
            for attr in ("xyz", "rpy"):
                numbers(
                    origin.get(attr), 3, f"link {name!r}: <inertial><origin {attr}>", label, line
                )


def check_joint_numbers(
    j: ET.Element, name: str, jtype: str, label: str, jline: int | None
) -> None:
    """Origin and axis are 3 finite numbers each; a moving joint's axis is not zero."""
    origin = j.find("origin")
    if origin is not None:
        for attr in ("xyz", "rpy"):
            numbers(origin.get(attr), 3, f"joint {name!r}: <origin {attr}>", label, jline)
    if jtype not in MOVING_JOINTS:
        return
    axis_el = j.find("axis")
    axis = numbers(
        axis_el.get("xyz") if axis_el is not None else None,
        3,
        f"joint {name!r}: <axis xyz>",
        label,
        jline,
    )
    if axis is not None and math.sqrt(sum(a * a for a in axis)) < 1e-9:
        raise URDFError(
            f"joint {name!r}: <axis xyz={axis_el.get('xyz') if axis_el is not None else ''!r}> "
            "is the zero vector; give the direction the joint moves along (e.g. '0 0 1')",
            source=label,
            line=jline,
        )


def check_limit(j: ET.Element, name: str, jtype: str, label: str, jline: int | None) -> None:
    """A revolute or prismatic joint needs a ``<limit>``: finite numbers, lower <= upper."""
    lim = j.find("limit")
    if lim is None:
        raise URDFError(
            f"{jtype} joint {name!r} has no <limit>: add <limit lower=.. upper=.. "
            "effort=.. velocity=../>" + (" or make it 'continuous'" if jtype == "revolute" else ""),
            source=label,
            line=jline,
        )
    vals: dict[str, float] = {}
    for attr in ("lower", "upper", "effort", "velocity"):
        val = lim.get(attr)
        if val is not None:
            vals[attr] = number(val, f"joint {name!r}: <limit {attr}>", label, jline)
    if vals.get("lower", 0.0) > vals.get("upper", 0.0):
        raise URDFError(
            f"joint {name!r}: <limit lower={lim.get('lower')!r}> is above "
            f"upper={lim.get('upper')!r}; lower must be <= upper",
            source=label,
            line=jline,
        )
    for attr in ("effort", "velocity"):
        if vals.get(attr, 0.0) < 0:
            raise URDFError(
                f"joint {name!r}: <limit {attr}={lim.get(attr)!r}> is negative; it must be >= 0",
                source=label,
                line=jline,
            )
