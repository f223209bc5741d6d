"""XML checks shared by the description readers: entity refusal, element lines, parsing."""

from __future__ import annotations

import xml.etree.ElementTree as ET

from .errors import URDFError

__all__ = ["element_lines", "parse_root", "refuse_entities"]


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
