"""``supertwist run`` and ``supertwist view``: simulate a scenario, play a result back."""

from __future__ import annotations

import argparse
from typing import Any

from .args import add_robot_options, positive_int, robot_overrides


def _cmd_run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..run import print_summary, run_scenario

    out = args.out if args.out is not None else f"results/{Path(args.scenario).stem}"
    overrides = [*args.set, *robot_overrides(args)]
    if args.record_every is not None:
        overrides.append(f"record_every={args.record_every}")
    res = run_scenario(
        args.scenario,
        out,
        overrides,
        progress=not args.quiet,
        figures=not args.no_figures,
        mcap=args.mcap,
    )
    print_summary(res)
    if args.mcap:
        print(f"mcap       {args.mcap} (ROS 2 messages: open it in Foxglove or PlotJuggler)")
    if args.view:
        from ..viz._cli import cmd_view

        view_args = argparse.Namespace(
            dir=str(res.directory), host="127.0.0.1", port=None, html=None, speed=1.0, fps=30.0
        )
        return cmd_view(view_args)
    return 0


def register(sub: Any) -> None:
    """Add ``run`` (with ``--controller``) and ``view`` (each imports its layer lazily)."""
    s = sub.add_parser("run", help="simulate a scenario; write result, metrics, figures")
    s.add_argument("scenario", help="built-in name (paper, paper-tuned, ...) or a .toml file")
    s.add_argument("--out", help="output directory (default results/<scenario>)")
    s.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scenario key, e.g. --set surface.p=7 (repeatable)",
    )
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    s.add_argument("--no-figures", action="store_true", help="skip the figures")
    s.add_argument("--view", action="store_true", help="open the 3D playback after the run")
    s.add_argument(
        "--record-every",
        type=positive_int,
        default=None,
        metavar="K",
        help="record one control period in K (less memory for long runs; default 1)",
    )
    add_robot_options(s)
    s.add_argument(
        "--mcap",
        metavar="FILE",
        default=None,
        help="also write the run as an MCAP file of ROS 2 messages (Foxglove, PlotJuggler): "
        "measured and estimated joint states, efforts, reference, health",
    )
    s.set_defaults(func=_cmd_run)

    # view: browser 3D playback (supertwist.viz imports meshcat, so only when called)
    def _cmd_view(args: argparse.Namespace) -> int:
        from pathlib import Path

        from ..errors import ConfigError
        from ..viz._cli import cmd_view

        if args.port is not None and not 0 <= args.port <= 65535:
            raise ConfigError(f"--port must be in 0..65535 (0: any free port), got {args.port}")
        for flag in ("speed", "fps"):
            val = getattr(args, flag)
            if not (val > 0 and val < float("inf")):
                raise ConfigError(f"--{flag} must be a finite number > 0, got {val}")
        if args.html is not None and (args.html.strip() == "" or Path(args.html).is_dir()):
            raise ConfigError(f"--html {args.html!r} is a directory or empty; give a file path")
        return cmd_view(args)

    s = sub.add_parser("view", help="3D playback of a saved run in the browser (MeshCat)")
    s.add_argument("dir", help="result directory (written by `supertwist run --out DIR`)")
    s.add_argument("--host", default="127.0.0.1", help="listen address (default 127.0.0.1)")
    s.add_argument(
        "--port", type=int, default=None, help="first web port to try (default 7000; next free)"
    )
    s.add_argument("--html", metavar="FILE", help="write a self-contained page instead of serving")
    s.add_argument("--speed", type=float, default=1.0, help="playback speed (1 = recorded time)")
    s.add_argument("--fps", type=float, default=30.0, help="animation frame rate (default 30)")
    s.set_defaults(func=_cmd_view)
    sub.choices["run"].add_argument(
        "--controller", metavar="NAME", help="run this registered controller instead of the "
        "scenario's controller_type, with the gains compare and sweep give it")  # fmt: skip
    sub.choices["run"].set_defaults(func=_cmd_run_as)


def _cmd_run_as(args: argparse.Namespace) -> int:
    """``run --controller NAME``: the scenario's own tables, another controller (as compare)."""
    if getattr(args, "controller", None):
        from pathlib import Path

        from ..scenarios import load_scenario

        args.out = args.out or f"results/{Path(args.scenario).stem}-{args.controller}"
        sc = load_scenario(args.scenario, [*args.set, *robot_overrides(args)])
        sc.controller = sc.make_controller(args.controller)
        args.scenario, args.set = sc, []
        args.lock = args.tip = None
        args.package_dir, args.xacro_arg = [], []
    return _cmd_run(args)
