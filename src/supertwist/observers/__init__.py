"""State and disturbance observers from position measurements."""

from .hosm import STANDARD_LAMBDAS, HOSMObserver, LevantDifferentiator, Observer, hosm_gains

__all__ = ["STANDARD_LAMBDAS", "HOSMObserver", "LevantDifferentiator", "Observer", "hosm_gains"]
