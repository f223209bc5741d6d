"""xacro files to URDF text, without a ROS install (the ``xacro`` extra).

The ``xacro`` package on PyPI is the ROS project's own xacro (pure Python). Its ``$(find pkg)``
asks ROS (``ament_index_python``), which a plain Python install lacks; here it is answered by
the same :class:`~supertwist.robots.packages.PackageSearch` that resolves ``package://`` URIs,
so both point at the same package folders, and those folders become mesh roots.
"""

from __future__ import annotations

import threading
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .packages import PackageSearch

__all__ = ["XacroError", "expand_xacro", "is_xacro", "xacro_mappings"]

#: the xacro XML namespace (a file that declares it is processed as xacro)
XACRO_NS = "http://www.ros.org/wiki/xacro"
_LOCK = threading.Lock()
#: xacro answers ``$(find pkg)`` through these two names of ``xacro.substitution_args`` (the
#: hook xacro itself leaves for ROS); they are swapped for our package search during a call
_FIND_HOOK = "_eval_find"
_EVAL_TABLE = "_eval_dict"


class XacroError(Exception):
    """xacro could not expand a file (the message says why)."""


def is_xacro(path: Path | None, text: str) -> bool:
    """Whether a description is xacro: a ``.xacro`` file, or XML declaring the xacro namespace."""
    return (path is not None and path.suffix == ".xacro") or XACRO_NS in text[:4096]


def xacro_mappings(args: Mapping[str, Any] | None) -> dict[str, str]:
    """``xacro_args`` as xacro's string mappings (booleans as ``true``/``false``).

    Raises:
        XacroError: a key that is not a string, or a value that is not a string, number or bool.
    """
    out: dict[str, str] = {}
    for k, v in (args or {}).items():
        if not isinstance(k, str) or not k:
            raise XacroError(f"xacro_args keys must be non-empty strings, got {k!r}")
        if isinstance(v, bool):
            out[k] = "true" if v else "false"
        elif isinstance(v, (str, int, float)):
            out[k] = str(v)
        else:
            raise XacroError(
                f"xacro_args[{k!r}] = {v!r}: give a string, a number or a boolean "
                "(xacro arguments are text)"
            )
    return out


def expand_xacro(
    path: Path, args: Mapping[str, Any] | None, search: PackageSearch
) -> tuple[str, dict[str, Path]]:
    """The URDF text of the xacro file ``path``, and the packages its ``$(find ...)`` used.

    Args:
        path: the ``.xacro`` file (relative includes are taken from its folder).
        args: the xacro arguments (``<xacro:arg name=...>``), e.g. ``{"prefix": "L_"}``.
        search: where ``$(find pkg)`` looks for packages.

    Returns:
        ``(urdf_text, packages)``: the expanded XML and package name -> folder.

    Raises:
        XacroError: xacro is not installed, a package is not found (naming where it was
            looked for), or xacro reports an error in the file.
    """
    try:
        import xacro
        from xacro import substitution_args
    except ImportError:
        raise XacroError(
            "reading a .xacro file needs the xacro package: pip install 'supertwist[xacro]'"
        ) from None
    mappings = xacro_mappings(args)
    used: dict[str, Path] = {}
    missing: list[str] = []

    def find(pkg: str) -> str:
        folder = search.find(pkg)
        if folder is None:
            missing.append(pkg)
            raise XacroError(f"$(find {pkg}): package {pkg!r} not found")
        used[pkg] = folder
        return str(folder)

    table = getattr(substitution_args, _EVAL_TABLE)
    with _LOCK:
        saved, saved_entry = getattr(substitution_args, _FIND_HOOK), table.get("find")
        setattr(substitution_args, _FIND_HOOK, find)
        table["find"] = find
        try:
            doc = xacro.process_file(str(path), mappings=mappings)
            text = doc.toxml()
        except Exception as exc:  # noqa: BLE001 - xacro raises many types; all are the file's
            if missing:
                raise XacroError(
                    f"$(find {missing[0]}): package {missing[0]!r} not found (searched: "
                    f"{search.describe()}); pass package_dirs=[...] or set ROS_PACKAGE_PATH"
                ) from None
            raise XacroError(f"xacro failed: {type(exc).__name__}: {exc}") from None
        finally:
            setattr(substitution_args, _FIND_HOOK, saved)
            table["find"] = saved_entry
    return text, used
