"""``supertwist compare``: several controllers on one scenario, same plant, disturbance and sensor.

:mod:`.run` runs the controllers (in worker processes), :mod:`.rows` holds the results,
:mod:`.report` writes the tables and :mod:`.plot` the figures.
"""

from .plot import plot_comparison
from .report import to_csv, to_markdown
from .rows import DEFAULT_CONTROLLERS, PER_JOINT, Comparison, ComparisonRow
from .run import check_controller_names, compare

__all__ = [
    "DEFAULT_CONTROLLERS",
    "PER_JOINT",
    "Comparison",
    "ComparisonRow",
    "check_controller_names",
    "compare",
    "plot_comparison",
    "to_csv",
    "to_markdown",
]
