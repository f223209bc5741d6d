"""``supertwist latency``: the worst case of a scenario's ``update`` in a paced 1 kHz loop."""

from __future__ import annotations

import argparse
from typing import Any

from .args import json_output, positive_int, write_json


def _cmd_latency(args: argparse.Namespace) -> int:
    from ..latency import format_report, measure_latency

    out = json_output(args.json)
    rep = measure_latency(
        args.scenario,
        args.calls,
        gc_mode=args.gc,
        pacing=args.pacing,
        cpu=args.cpu,
        fifo=args.fifo,
        load=args.load,
    )
    print(format_report(rep))
    if out is not None:
        write_json(out, rep.to_dict())
    return 0


def register(sub: Any) -> None:
    """Add ``latency``."""
    s = sub.add_parser(
        "latency",
        help="time a scenario's update paced at its control period: p50, p99, p99.9, max",
    )
    s.add_argument("scenario", help="built-in name (e.g. panda-enc16) or a .toml file")
    s.add_argument(
        "--calls", type=positive_int, default=100_000, metavar="N",
        help="timed updates (default 100000; 1000000 is 17 minutes at 1 kHz)",
    )  # fmt: skip
    s.add_argument(
        "--gc", choices=("default", "freeze", "disable"), default="freeze",
        help="the garbage collector during the loop: as is, frozen after warm-up (default), "
        "or disabled after warm-up",
    )  # fmt: skip
    s.add_argument(
        "--pacing", choices=("sleep", "spin"), default="sleep",
        help="wait for each deadline by sleeping (default) or busy-waiting (a whole core)",
    )  # fmt: skip
    s.add_argument("--cpu", type=int, default=None, metavar="K", help="pin to CPU K")
    s.add_argument(
        "--fifo", type=int, default=None, metavar="PRIO",
        help="run under SCHED_FIFO at this priority (needs the privilege)",
    )  # fmt: skip
    s.add_argument(
        "--load", type=int, default=0, metavar="P",
        help="run P load processes meanwhile (matrix products and a 64 MiB memory sweep)",
    )  # fmt: skip
    s.add_argument("--json", metavar="FILE", help="also write the summary as JSON")
    s.set_defaults(func=_cmd_latency)
