"""The ``supertwist`` command line."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from ..errors import SupertwistError
from ..plugins import load_plugins
from . import analysis, experiments, model, realtime, run

__all__ = ["main"]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand."""
    p = argparse.ArgumentParser(
        prog="supertwist",
        description="Position-only robust tracking control of serial arms (HOSM observer + "
        "non-singular terminal super-twisting control).",
    )
    p.add_argument(
        "--plugin",
        action="append",
        default=[],
        metavar="FILE_OR_MODULE",
        help="import a module that registers components (surfaces, observers, controllers); "
        "repeatable; also $SUPERTWIST_PLUGINS and installed packages' 'supertwist.plugins' entry "
        "points. A plugin is Python code that runs with your rights: load only what you trust",
    )
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    model.register(sub)
    run.register(sub)
    experiments.register(sub)
    analysis.register(sub)
    realtime.register(sub)
    return p


#: exit codes of the ``supertwist`` command (docs/reliability.md)
EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_BUSY, EXIT_IO, EXIT_MEMORY = 0, 1, 2, 3, 4, 5


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``supertwist`` console script.

    Exit codes: 0 success; 1 checks failed (``check-model``) or a controller errored
    (``compare``); 2 invalid input (usage, scenario, URDF, result file; a diverged run);
    3 the output directory is locked by another run; 4 an I/O error writing or reading files;
    5 out of memory; 128 + N killed by signal N (130 SIGINT, 143 SIGTERM).
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "command", None) == "check-model" and args.gravity is None:
        args.gravity = 9.8 if args.against == "paper" else 9.81
    try:
        load_plugins(args.plugin)
        return int(args.func(args) or 0)
    except SupertwistError as exc:
        print(f"supertwist: error: {exc}", file=sys.stderr)
        return int(getattr(exc, "exit_code", EXIT_USAGE))
    except KeyboardInterrupt as exc:
        signum = int(getattr(exc, "signum", 2))
        detail = f" {getattr(exc, 'detail', '')}".rstrip()
        print(f"supertwist: interrupted ({'SIGTERM' if signum == 15 else 'SIGINT'}){detail}",
              file=sys.stderr)  # fmt: skip
        return 128 + signum
    except MemoryError:
        print("supertwist: error: out of memory; shorten the run or use --record-every K",
              file=sys.stderr)  # fmt: skip
        return EXIT_MEMORY
    except OSError as exc:
        print(f"supertwist: error: {exc}", file=sys.stderr)
        return EXIT_IO
