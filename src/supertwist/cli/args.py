"""argparse types shared by the subcommands."""

from __future__ import annotations

import argparse
import json
import os

__all__ = [
    "add_robot_options",
    "key_value",
    "lock_list",
    "positive_int",
    "robot_overrides",
]


def positive_int(text: str) -> int:
    """An argparse type: an integer >= 1 (else a usage error, exit 2)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {value}")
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
