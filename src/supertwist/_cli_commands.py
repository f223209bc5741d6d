"""Registration of the subcommands that belong to the higher layers.

Each layer adds its parser here with one ``register`` call; see :mod:`supertwist.cli`.
"""

from __future__ import annotations

import argparse


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    """Add the run / view / compare subcommands (each module imports lazily)."""
    # (filled as the layers land)
