"""Gains derived from the model (the STC bound C, the observer bound L, the surface's beta).

This module gathers, under their historical names, the derivation
(:mod:`supertwist.control.gains.derivation`: :func:`derive_gains`, :func:`surface_beta`, with the
bounds and their proof in its docstring) and the resolution of ``"auto"`` gains in a scenario's
tables (:mod:`supertwist.control.gains.auto`: :func:`resolve_auto_gains`, :func:`needs_auto`,
:func:`disturbance_bounds`).
"""

from __future__ import annotations

from .auto import AUTO, disturbance_bounds, resolve_auto_gains
from .auto import GAINS_KEYS as GAINS_KEYS
from .auto import needs_auto as needs_auto
from .derivation import DerivedGains, Uncertainty, derive_gains, surface_beta
from .derivation import SampleFn as SampleFn

__all__ = [
    "AUTO",
    "DerivedGains",
    "Uncertainty",
    "derive_gains",
    "disturbance_bounds",
    "resolve_auto_gains",
    "surface_beta",
]
