"""``supertwist robots`` and ``supertwist check-model``: the model layer's commands."""

from __future__ import annotations

import argparse
import warnings
from typing import Any

from ..errors import SupertwistError
from .args import add_robot_options, bounded_int, non_negative_int

#: most random states check-model takes
MAX_SAMPLES = 100_000


def _cmd_robots(args: argparse.Namespace) -> int:
    from ..robots import ENTRIES

    for e in ENTRIES:
        print(f"{e.name:16s} {e.description}")
    return 0


def _cmd_check_model(args: argparse.Namespace) -> int:
    from ..analysis.model_check import check_model, paper_reference
    from ..robot import load_robot

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = load_robot(
            args.source,
            lock_joints=args.lock,
            gravity=args.gravity,
            tip=args.tip,
            package_dirs=args.package_dir,
            xacro_args=dict(args.xacro_arg),
        )
    against = paper_reference(robot) if args.against == "paper" else None
    if against is not None and robot.dof != 2:
        raise SupertwistError(f"--against paper needs a 2-DOF arm; {robot.name} has {robot.dof}")
    rep = check_model(robot, samples=args.samples, seed=args.seed, against=against)
    print(f"robot      {robot.name}")
    print(f"dof        {robot.dof}")
    print(f"total mass {robot.total_mass:.4f} kg (moving links)")
    print(f"gravity    {args.gravity} m/s^2 along -z")
    from .._grippers import describe_robot

    for line in describe_robot(robot):
        print(line)
    lim = robot.position_limits
    print(f"\n{'joint':24s} {'type':10s} {'lower':>9s} {'upper':>9s} {'vel':>8s} {'effort':>8s}")
    for i, name in enumerate(robot.joint_names):
        print(
            f"{name:24s} {robot.joint_types[i]:10s} {lim[i, 0]:9.4f} {lim[i, 1]:9.4f} "
            f"{robot.velocity_limits[i]:8.3f} {robot.effort_limits[i]:8.2f}"
        )
    print(f"\nchecks on {rep.samples} random states within the limits (seed {args.seed}):")
    for c in rep.checks:
        op = ">=" if c.at_least else "<="
        print(
            f"  [{'PASS' if c.passed else 'FAIL'}] {c.name:52s} {c.value:10.3e} "
            f"({op} {c.tolerance:.0e})"
        )
    for w in [str(w.message) for w in caught] + rep.warnings:
        print(f"  [WARN] {w}")
    print("\nall checks passed" if rep.passed else "\nSOME CHECKS FAILED")
    return 0 if rep.passed else 1


def register(sub: Any) -> None:
    """Add ``robots`` and ``check-model``."""
    s = sub.add_parser("robots", help="list the robot names that load_robot takes")
    s.set_defaults(func=_cmd_robots)

    s = sub.add_parser("check-model", help="check the dynamics identities of a URDF")
    s.add_argument("source", help="robot name, path to a .urdf or .xacro, or URDF XML")
    s.add_argument("--against", choices=["paper"], help="compare with the paper's closed form")
    s.add_argument(
        "--gravity",
        type=float,
        default=None,
        help="gravity [m/s^2] (default 9.81; 9.8 with --against paper)",
    )
    s.add_argument("--samples", type=bounded_int(1, MAX_SAMPLES), default=200,
                   help=f"number of random states (at most {MAX_SAMPLES})")  # fmt: skip
    s.add_argument("--seed", type=non_negative_int, default=0, help="seed of the states (>= 0)")
    add_robot_options(s)
    s.set_defaults(func=_cmd_check_model)
