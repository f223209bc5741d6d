"""``supertwist phase``, ``pareto`` and ``check-gains``: the law-analysis commands."""

from __future__ import annotations

import argparse
from typing import Any

from .args import json_output, positive_float, write_json

#: most starts a phase portrait takes (--grid)
MAX_STARTS = 10_000


def register(sub: Any) -> None:
    """The law-analysis subcommands: phase portraits and the accuracy / TV front."""
    s = sub.add_parser("phase", help="phase portrait of a law on the scalar reduced loop")
    s.add_argument("law", help="a computed-torque controller name (ntstc, ntstc-accel, cta, ...)")
    s.add_argument("--scenario", default="paper", help="where the law's gains come from")
    s.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key (e.g. surface.p=7)")  # fmt: skip
    s.add_argument("--grid", default="11x11", help="starts: E x EV over [-0.5, 0.5] x [-2, 2]")
    s.add_argument("--dt", type=positive_float, default=1e-4, help="control period [s]")
    s.add_argument("--duration", type=positive_float, default=10.0, help="run length [s]")
    s.add_argument("--out", help="figure path (default results/phase-<law>.png)")
    s.set_defaults(func=_cmd_phase)
    s = sub.add_parser("pareto", help="rms error vs control TV over each law's main knob")
    s.add_argument("scenario", nargs="?", default="paper", help="built-in name or .toml")
    s.add_argument("--laws", help="comma-separated (default ntstc, ntstc-accel, ntstc-paper, cta, "
                   "stc-linear)")  # fmt: skip
    s.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key")  # fmt: skip
    s.add_argument("--out", help="output directory (default results/pareto-<scenario>)")
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    s.set_defaults(func=_cmd_pareto)
    s = sub.add_parser("check-gains", help="the stability conditions of a scenario's gains, "
                       "PASS/FAIL (exit 1 on a FAIL)")  # fmt: skip
    s.add_argument("scenario", help="built-in name or .toml")
    s.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key (e.g. control_period=5e-4)")  # fmt: skip
    s.add_argument("--json", metavar="FILE", help="also write the report as JSON")
    s.set_defaults(func=_cmd_check_gains)


def _cmd_check_gains(args: argparse.Namespace) -> int:
    from ..control.gains.check import check_gains
    from ..scenarios import load_scenario

    out = json_output(args.json)
    rep = check_gains(load_scenario(args.scenario, list(args.set)))
    print("\n".join(rep.lines()))
    if out is not None:
        write_json(out, rep.to_dict())
    return 0 if rep.passed else 1


def _cmd_phase(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..analysis.phase import plot_phase_portrait, summarize
    from ..analysis.reduced_loop import reduced_loop, start_grid
    from ..control.computed_torque import ComputedTorqueController
    from ..errors import ConfigError
    from ..scenarios import load_scenario

    try:
        ne, nv = (int(x) for x in args.grid.lower().split("x"))
    except ValueError:
        raise ConfigError(f"--grid must look like 11x11, got {args.grid!r}") from None
    if ne < 1 or nv < 1 or ne * nv > MAX_STARTS:
        raise ConfigError(
            f"--grid needs at least 1x1 and at most {MAX_STARTS} starts, got {args.grid!r}"
        )
    if args.out and Path(args.out).is_dir():
        raise ConfigError(f"--out {args.out} is a directory; give the figure's file path")
    sc = load_scenario(args.scenario, [*args.set, "duration=0.01"])
    ctrl = sc.make_controller(args.law)
    if not isinstance(ctrl, ComputedTorqueController):
        raise ConfigError(f"{args.law!r} is not a computed-torque law; phase needs one")
    r = reduced_loop(ctrl, start_grid(shape=(ne, nv)), dt=args.dt, duration=args.duration)
    path = plot_phase_portrait(r, args.out or f"results/phase-{args.law}.png")
    print(summarize(r))
    print(f"wrote {path}")
    return 0


def _cmd_pareto(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..analysis.pareto import DEFAULT_KNOBS, pareto_points, write_pareto
    from ..errors import ConfigError

    knobs = DEFAULT_KNOBS
    if args.laws:
        names = [x.strip() for x in args.laws.split(",") if x.strip()]
        unknown = [x for x in names if x not in DEFAULT_KNOBS]
        if unknown:
            raise ConfigError(f"no knob known for {unknown}; known: {', '.join(DEFAULT_KNOBS)}")
        knobs = {k: DEFAULT_KNOBS[k] for k in names}
    pts = pareto_points(args.scenario, knobs, args.set, progress=not args.quiet)
    out = args.out or f"results/pareto-{Path(args.scenario).stem}"
    files = write_pareto(pts, out, args.scenario)
    print((Path(out) / "pareto.md").read_text())
    print(f"wrote {', '.join(str(f) for f in files)}")
    return 0
