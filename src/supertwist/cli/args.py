"""argparse types shared by the subcommands (a bad value is a usage error, exit 2)."""

from __future__ import annotations

import argparse
import json
import math
import os
from collections.abc import Callable
from typing import Any

__all__ = [
    "add_robot_options",
    "json_output",
    "bounded_int",
    "key_value",
    "lock_list",
    "non_negative_int",
    "positive_float",
    "positive_int",
    "robot_overrides",
    "write_json",
]


def _integer(text: str, low: int, high: int | None = None) -> int:
    try:
        value: int | None = int(text)
    except ValueError:
        value = None
    if value is None or value < low or (high is not None and value > high):
        want = f">= {low}" if high is None else f"in {low}..{high}"
        raise argparse.ArgumentTypeError(f"expected an integer {want}, got {text!r}")
    return value


def positive_int(text: str) -> int:
    """An argparse type: an integer >= 1."""
    return _integer(text, 1)


def non_negative_int(text: str) -> int:
    """An argparse type: an integer >= 0 (a seed)."""
    return _integer(text, 0)


def bounded_int(low: int, high: int) -> Callable[[str], int]:
    """An argparse type: an integer in ``low..high``."""

    def parse(text: str) -> int:
        return _integer(text, low, high)

    parse.__name__ = f"integer in {low}..{high}"
    return parse


def positive_float(text: str) -> float:
    """An argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return value


def lock_list(text: str) -> list[str]:
    """An argparse type: ``a,b,*finger*`` -> joint names or glob patterns (none empty)."""
    items = [x.strip() for x in text.split(",")]
    if not text.strip() or not all(items):
        raise argparse.ArgumentTypeError(
            f"expected joint names or glob patterns separated by commas, got {text!r}"
        )
    return items


def key_value(text: str) -> tuple[str, str]:
    """An argparse type: ``KEY=VALUE`` (a xacro argument)."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    return key.strip(), value


def add_robot_options(s: argparse.ArgumentParser) -> None:
    """``--lock``, ``--tip``, ``--package-dir`` and ``--xacro-arg`` (how a robot is loaded)."""
    s.add_argument(
        "--lock",
        type=lock_list,
        action="extend",
        metavar="JOINTS",
        help="lock these joints (names or globs, comma-separated, e.g. '*finger*'); replaces "
        "the default gripper rule (mimic joints stay locked)",
    )
    s.add_argument("--tip", metavar="LINK", help="keep the chain from the base to LINK (the tool)")
    s.add_argument(
        "--package-dir",
        action="append",
        default=[],
        metavar="DIR",
        help="a folder searched first for ROS packages (package://, $(find)); repeatable",
    )
    s.add_argument(
        "--xacro-arg",
        type=key_value,
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="an argument of a .xacro file; repeatable",
    )


def robot_overrides(args: argparse.Namespace) -> list[str]:
    """The ``--set`` items of ``--lock``, ``--tip``, ``--package-dir`` and ``--xacro-arg``.

    Folders given on the command line are made absolute (the current directory's), since a
    scenario's own paths are taken from its file's folder.
    """
    out = []
    if getattr(args, "lock", None):
        out.append(f"robot.lock_joints={json.dumps(args.lock)}")
    if getattr(args, "tip", None):
        out.append(f"robot.tip={json.dumps(args.tip)}")
    if getattr(args, "package_dir", None):
        dirs = [os.path.abspath(os.path.expanduser(d)) for d in args.package_dir]
        out.append(f"robot.package_dirs={json.dumps(dirs)}")
    for key, value in getattr(args, "xacro_arg", None) or []:
        out.append(f"robot.xacro_args.{key}={json.dumps(value)}")
    return out


def json_output(text: str | None, flag: str = "--json") -> Any:
    """The path of a JSON output, checked before any work (None: not asked for).

    Raises:
        ConfigError: a directory or an empty path.
    """
    from pathlib import Path

    from ..errors import ConfigError

    if text is None:
        return None
    out = Path(text)
    if out.is_dir() or not str(text).strip():
        raise ConfigError(f"{flag} {text!r} is a directory or empty; give a file path")
    return out


def write_json(out: Any, obj: Any, flag: str = "--json") -> None:
    """Write ``obj`` as JSON to ``out`` atomically (its folder made); a ConfigError if it cannot."""
    from ..errors import ConfigError
    from ..sim.result import atomic_write

    text = json.dumps(obj, indent=1) + "\n"
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(out, lambda fh: fh.write(text.encode()))
    except OSError as exc:
        raise ConfigError(f"{flag} {out}: cannot write it ({exc.strerror or exc})") from None
