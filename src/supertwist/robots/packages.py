"""ROS packages: where ``package://pkg/...`` and ``$(find pkg)`` point, found as ROS finds them.

A package is a folder holding a ``package.xml`` whose ``<name>`` is the package's name.
:class:`PackageSearch` looks for one, in this order:

1. the folders given as ``package_dirs`` (the argument of :func:`supertwist.load_robot`, or
   ``[robot] package_dirs`` in a scenario), as Pinocchio's ``package_dirs``: a folder ``D``
   that is the package itself, holds it as ``D/pkg``, or holds it deeper (crawled, see below);
2. above the description file: the nearest enclosing folder whose ``package.xml`` names the
   package, at any depth (else the nearest enclosing folder named like it);
3. ``$ROS_PACKAGE_PATH`` (ROS 1): each folder is crawled for ``package.xml`` files; the crawl
   does not descend into a package nor into a folder holding ``CATKIN_IGNORE``,
   ``COLCON_IGNORE`` or ``AMENT_IGNORE``;
4. ``$AMENT_PREFIX_PATH`` (ROS 2): ``PREFIX/share/pkg``;
5. the ``share/`` folder of example-robot-data (its ``example-robot-data`` package).

A crawl visits at most :data:`MAX_CRAWL_DIRS` folders per root, :data:`MAX_CRAWL_DEPTH` deep.
Every package found is a root meshes may come from (:func:`resolve_mesh` confines them).
"""

from __future__ import annotations

import os
import stat
import xml.etree.ElementTree as ET
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from .files import read_regular_file

__all__ = [
    "MAX_CRAWL_DEPTH",
    "MAX_CRAWL_DIRS",
    "PackageSearch",
    "package_name",
    "resolve_mesh",
]

#: deepest folder level a crawl of a package folder descends to
MAX_CRAWL_DEPTH = 8
#: most folders one crawl visits
MAX_CRAWL_DIRS = 20000
_IGNORE_MARKERS = ("CATKIN_IGNORE", "COLCON_IGNORE", "AMENT_IGNORE")
_MAX_MANIFEST_BYTES = 2**20


def package_name(folder: Path) -> str | None:
    """The ``<name>`` in ``folder/package.xml``, or None (no file, unreadable, no name)."""
    try:
        data = read_regular_file(folder / "package.xml", _MAX_MANIFEST_BYTES, "package.xml")
        name = ET.fromstring(data).findtext("name")
    except (OSError, ValueError, ET.ParseError):
        return None
    return name.strip() if name and name.strip() else None


def _paths(value: str | None) -> tuple[Path, ...]:
    return tuple(Path(p).expanduser() for p in (value or "").split(os.pathsep) if p)


def _crawl(root: Path, name: str) -> Path | None:
    """The first package named ``name`` below ``root`` (breadth first, as rospack crawls)."""
    level = [root]
    seen = 0
    for _ in range(MAX_CRAWL_DEPTH + 1):
        nxt: list[Path] = []
        for d in level:
            seen += 1
            if seen > MAX_CRAWL_DIRS:
                return None
            if (d / "package.xml").is_file():
                if package_name(d) == name:
                    return d
                continue  # a package holds no other package
            if any((d / m).exists() for m in _IGNORE_MARKERS):
                continue
            try:
                kids = sorted(p for p in d.iterdir() if p.is_dir() and not p.name.startswith("."))
            except OSError:
                continue
            nxt.extend(kids)
        if not nxt:
            return None
        level = nxt
    return None


@dataclass(frozen=True)
class PackageSearch:
    """Where ROS packages are looked for (module docstring), and what was found.

    Attributes:
        package_dirs: folders given explicitly (searched first).
        start: the folder of the description file (its enclosing packages), or None.
        ros_package_path: the folders of ``$ROS_PACKAGE_PATH``.
        ament_prefix_path: the prefixes of ``$AMENT_PREFIX_PATH``.
        share: further ``share/``-like folders holding packages as ``share/pkg``.
    """

    package_dirs: tuple[Path, ...] = ()
    start: Path | None = None
    ros_package_path: tuple[Path, ...] = ()
    ament_prefix_path: tuple[Path, ...] = ()
    share: tuple[Path, ...] = ()
    _found: dict[str, Path | None] = field(default_factory=dict, compare=False, repr=False)

    @classmethod
    def create(
        cls,
        package_dirs: Sequence[str | os.PathLike[str]] = (),
        start: Path | None = None,
        share: Sequence[Path] = (),
        environ: Mapping[str, str] | None = None,
    ) -> PackageSearch:
        """The search for a description file in ``start``, reading the ROS variables.

        Args:
            package_dirs: explicit folders (relative ones from the current directory).
            start: folder of the description file, or None (an XML string).
            share: ``share/`` folders searched last.
            environ: the environment to read (default ``os.environ``).
        """
        env = os.environ if environ is None else environ
        return cls(
            package_dirs=tuple(Path(os.path.abspath(Path(d).expanduser())) for d in package_dirs),
            start=start,
            ros_package_path=_paths(env.get("ROS_PACKAGE_PATH")),
            ament_prefix_path=_paths(env.get("AMENT_PREFIX_PATH")),
            share=tuple(share),
        )

    def find(self, name: str) -> Path | None:
        """The real path of package ``name``'s folder, or None when it is nowhere searched."""
        if name not in self._found:
            hit = self._lookup(name)
            self._found[name] = Path(os.path.realpath(hit)) if hit is not None else None
        return self._found[name]

    @property
    def found(self) -> dict[str, Path]:
        """The packages found so far: name -> folder."""
        return {k: v for k, v in self._found.items() if v is not None}

    def _lookup(self, name: str) -> Path | None:
        if not name or "/" in name or name in (".", ".."):
            return None
        for d in self.package_dirs:
            if d.is_dir() and (package_name(d) == name or d.name == name):
                return d
            if (d / name).is_dir():
                return d / name
            hit = _crawl(d, name) if d.is_dir() else None
            if hit is not None:
                return hit
        hit = self._above(name)
        if hit is not None:
            return hit
        for d in self.ros_package_path:
            hit = _crawl(d, name) if d.is_dir() else None
            if hit is not None:
                return hit
        for d in (*(p / "share" for p in self.ament_prefix_path), *self.share):
            if (d / name).is_dir():
                return d / name
        return None

    def _above(self, name: str) -> Path | None:
        if self.start is None:
            return None
        chain = [self.start, *self.start.parents]
        for p in chain:
            if package_name(p) == name:
                return p
        for p in chain:
            if p.name == name:
                return p
        return None

    def describe(self) -> str:
        """The places searched, for messages."""
        parts = []
        if self.package_dirs:
            parts.append("package_dirs " + ", ".join(map(str, self.package_dirs)))
        if self.start is not None:
            parts.append(f"the folders above {self.start} (package.xml)")
        parts.append(
            "ROS_PACKAGE_PATH " + (", ".join(map(str, self.ros_package_path)) or "(not set)")
        )
        parts.append(
            "AMENT_PREFIX_PATH " + (", ".join(map(str, self.ament_prefix_path)) or "(not set)")
        )
        if self.share:
            parts.append(", ".join(map(str, self.share)))
        return "; ".join(parts)


def resolve_mesh(
    uri: str,
    base: Path,
    find_package: Callable[[str], Path | None],
    roots: Sequence[Path],
    max_bytes: int,
    searched: str = "",
) -> Path:
    """The real path of a mesh URI, confined to ``roots``.

    ``package://pkg/rest`` is ``find_package(pkg) / rest``; ``file://`` and plain paths are
    taken from ``base`` when relative. The result (symbolic links and ``..`` resolved) must lie
    inside one of ``roots`` and be a regular file of at most ``max_bytes`` bytes; nothing is
    opened.

    Args:
        uri: the ``filename`` of a ``<mesh>``.
        base: folder of the URDF (relative paths).
        find_package: package name -> its folder, or None (e.g. :meth:`PackageSearch.find`).
        roots: folders a mesh may come from.
        max_bytes: size cap [bytes].
        searched: where packages were looked for (for the message when one is not found).

    Returns:
        The resolved path.

    Raises:
        ValueError: the reason the mesh is refused (not found, outside the roots, not a regular
            file, too large); it names the roots.
    """
    if uri.startswith("package://"):
        pkg, _, rest = uri[len("package://") :].partition("/")
        folder = find_package(pkg)
        if folder is None:
            raise ValueError(
                f"package {pkg!r} not found (searched: {searched or 'nowhere'}); pass "
                "package_dirs=[...] or set ROS_PACKAGE_PATH"
            )
        path = folder / rest
        if not path.exists():
            raise ValueError(f"not found in package {pkg!r} ({folder})")
    else:
        raw = Path(uri[len("file://") :] if uri.startswith("file://") else uri)
        path = raw if raw.is_absolute() else base / raw
        if not path.exists():
            raise ValueError("not found")
    real = Path(os.path.realpath(path))
    if not any(real == r or r in real.parents for r in roots):
        raise ValueError(
            f"resolves to {real}, outside the URDF's folder and package roots (the roots: "
            f"{', '.join(map(str, roots))}); to allow it, pass mesh_roots=[...] or set "
            "SUPERTWIST_MESH_ROOTS"
        )
    st_ = real.stat()
    if not stat.S_ISREG(st_.st_mode):
        raise ValueError(f"{real} is not a regular file")
    if st_.st_size > max_bytes:
        raise ValueError(f"{real} is {st_.st_size} bytes, more than the {max_bytes}-byte cap")
    return real
