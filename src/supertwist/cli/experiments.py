"""``supertwist compare`` and ``supertwist sweep``: many runs, one table."""

from __future__ import annotations

import argparse
from typing import Any

from ..sweeps.execute import SCHEDULER_TIMEOUT
from .args import positive_float, positive_int


def register(sub: Any) -> None:
    """Add ``compare`` (one run per controller, or ``--draws N``) and ``sweep``."""
    s = sub.add_parser("compare", help="run several controllers on one scenario; table + figures")
    s.add_argument("scenario", help="built-in name (paper, ...) or a .toml file")
    s.add_argument(
        "--controllers",
        help="comma-separated names (default: all built-in; see supertwist.control.registry)",
    )
    s.add_argument("--out", help="output directory (default results/compare-<scenario>)")
    s.add_argument(
        "--jobs", type=positive_int, default=None, help="worker processes (default: all cores)"
    )
    s.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scenario key, e.g. --set duration=2 or controller.smc-sign.K=2",
    )
    s.add_argument("--no-figures", action="store_true", help="skip the figures")
    s.set_defaults(func=_cmd_compare)
    _register_sweep(sub)


def _cmd_compare(args: argparse.Namespace) -> int:
    from ..compare.run import compare

    names = args.controllers.split(",") if args.controllers else None
    comp = compare(
        args.scenario,
        names,
        args.out,
        jobs=args.jobs,
        overrides=args.set,
        figures=not args.no_figures,
    )
    assert comp.directory is not None
    print((comp.directory / "comparison.md").read_text())
    print(f"wrote {', '.join(str(p) for p in comp.files)}")
    return 1 if any(r.status == "error" for r in comp.rows) else 0  # diverged is a result


def _register_sweep(sub: Any) -> None:
    """``sweep``, and the robust mode of ``compare`` (``--draws N``) built on it."""

    def common(s: Any, draws_help: str) -> None:
        s.add_argument("--draws", type=int, default=None, metavar="N", help=draws_help)
        s.add_argument("--vary", action="append", default=[], metavar="KEY=LOW:HIGH",
                       help="uniform draw of a scenario key (KEY.* per joint; xLOW:HIGH a "
                       "factor on its value); repeatable")  # fmt: skip
        s.add_argument("--seed", type=int, default=0, help="sweep seed (default 0)")
        s.add_argument("--scheduler", metavar="ADDRESS", help="existing Dask scheduler "
                       "(tcp://host:port); default an embedded LocalCluster")  # fmt: skip
        s.add_argument("--scheduler-timeout", type=positive_float, default=SCHEDULER_TIMEOUT,
                       metavar="S", help="seconds to connect to --scheduler and for its first "
                       f"worker (default {SCHEDULER_TIMEOUT:g})")  # fmt: skip
        s.add_argument("--workers", type=int, default=None, metavar="K",
                       help="LocalCluster processes (default one per core; 0 inline)")  # fmt: skip
        s.add_argument("--chunk", type=int, default=None, help="draws per Dask task")

    s = sub.add_parser("sweep", help="Monte Carlo sweep over uncertain plants (Dask); "
                       "draws.parquet, summary, figures")  # fmt: skip
    s.add_argument("scenario", help="built-in name (paper, panda, ...) or a .toml file")
    s.add_argument("--controllers", help="comma-separated names (default the scenario's)")
    s.add_argument("--out", help="output directory (default results/sweep-<scenario>)")
    s.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key before the draws (repeatable)")  # fmt: skip
    s.add_argument("--no-figures", action="store_true", help="skip the figures")
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    s.add_argument("--derive-gains", action="store_true",
                   help="derive the scenario's 'auto' gains for the box the --vary ranges "
                   "span (default: keep its own design)")  # fmt: skip
    common(s, "number of draws (default 100)")
    s.set_defaults(func=_cmd_sweep, draws=100)
    common(sub.choices["compare"], "robust mode: rank over N sweep draws (default: one run)")
    sub.choices["compare"].set_defaults(func=_cmd_compare_or_robust)


def _cmd_sweep(args: argparse.Namespace) -> int:
    from ..sweeps import sweep

    names = args.controllers.split(",") if args.controllers else None
    res = sweep(
        args.scenario, args.draws, args.vary, names, seed=args.seed, out=args.out,
        overrides=args.set, scheduler=args.scheduler, workers=args.workers, chunk=args.chunk,
        figures=not args.no_figures, progress=not getattr(args, "quiet", False),
        scheduler_timeout=args.scheduler_timeout,
        derive_gains=bool(getattr(args, "derive_gains", False)),
    )  # fmt: skip
    print((res.directory / "summary.md").read_text())
    print(f"computed {res.computed} runs in {res.wall_time_s:.1f} s; wrote "
          f"{', '.join(str(p) for p in res.files)}")  # fmt: skip
    statuses = set(res.table.column("status").to_pylist())
    return 1 if "error" in statuses else 0


def _cmd_compare_or_robust(args: argparse.Namespace) -> int:
    if args.draws is None:
        return _cmd_compare(args)
    from pathlib import Path

    from ..compare.run import DEFAULT_CONTROLLERS
    from ..sweeps import DEFAULT_VARY

    args.controllers = args.controllers or ",".join(DEFAULT_CONTROLLERS)
    args.vary = args.vary or list(DEFAULT_VARY)
    args.out = args.out or f"results/compare-{Path(args.scenario).stem}-robust"
    return _cmd_sweep(args)
