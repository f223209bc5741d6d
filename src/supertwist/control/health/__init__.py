"""Health of a controller: the per-period checks, their bounds, the fault reaction, the report.

The checks themselves run inside the period kernel (:mod:`supertwist.control.period`); this
package declares their flags, bounds and configuration (:mod:`.checks`).
"""

from .checks import (
    D_CLAMPED,
    FAULT_FLAGS,
    HIGH_INNOVATION,
    NHB,
    SAMPLE_REPLACED,
    SATURATED,
    V_CLAMPED,
    W_CLAMPED,
    Health,
    HealthBounds,
    HealthConfig,
    Status,
    flag_names,
)

__all__ = [
    "D_CLAMPED",
    "FAULT_FLAGS",
    "HIGH_INNOVATION",
    "NHB",
    "SAMPLE_REPLACED",
    "SATURATED",
    "V_CLAMPED",
    "W_CLAMPED",
    "Health",
    "HealthBounds",
    "HealthConfig",
    "Status",
    "flag_names",
]
