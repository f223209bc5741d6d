"""``supertwist view DIR``: serve a saved run, or write it as one HTML page."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..sim.result import SimResult
from .player import serve_result
from .static import write_html

__all__ = ["cmd_view"]


def cmd_view(args: argparse.Namespace) -> int:
    """Run the ``view`` subcommand (arguments: dir, host, port, html, speed, fps)."""
    if args.html:
        result = SimResult.load(args.dir)
        robot = result.load_robot()
        out = write_html(result, robot, args.html, speed=args.speed, fps=args.fps)
        size = Path(out).stat().st_size / 1e6
        print(f"wrote {out} ({size:.1f} MB); open it in a browser, no server needed")
        return 0
    serve_result(args.dir, host=args.host, port=args.port, speed=args.speed, fps=args.fps)
    return 0
