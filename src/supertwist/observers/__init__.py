"""State and disturbance observers from position measurements.

A new observer is one module with an :class:`Observer` subclass registered in
:data:`OBSERVERS` (see docs/architecture.md).
"""

from .adaptive import AdaptiveHOSMObserver
from .base import OBSERVERS, Observer
from .differentiator import SecondOrderDifferentiator
from .filtering import FilteringDifferentiator
from .gains import STANDARD_LAMBDAS, hosm_gains
from .hosm import HOSMObserver
from .levant import LevantDifferentiator

__all__ = [
    "OBSERVERS",
    "STANDARD_LAMBDAS",
    "AdaptiveHOSMObserver",
    "FilteringDifferentiator",
    "HOSMObserver",
    "LevantDifferentiator",
    "Observer",
    "SecondOrderDifferentiator",
    "hosm_gains",
]
