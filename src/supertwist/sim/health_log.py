"""The controller's health, period by period, recorded beside a run (for its MCAP log).

:class:`HealthRecorder` wraps a built-in controller for :func:`~supertwist.simulate`: it
offers the same protocol (the fast-step one included), passes every call through, and after
each period copies the health rows (innovation, flags, consecutive faulty periods) of the
controller's outputs. The torques are the wrapped controller's own: the run is unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..control.saturation import FCOUNT, FLAGS, INNOV
from ..errors import ConfigError

__all__ = ["HealthLog", "HealthRecorder"]


@dataclass
class HealthLog:
    """The controller's health rows, one per recorded period.

    Attributes:
        innovation: ``|y - q_hat|`` of each period [rad], (N, n).
        flags: the flag bits (:mod:`supertwist.control.health.checks`), (N, n).
        fault_periods: consecutive faulty periods, (N, n).
        fault_after: the count at which a joint is in fault.
    """

    innovation: np.ndarray
    flags: np.ndarray
    fault_periods: np.ndarray
    fault_after: int


class HealthRecorder:
    """A controller with its health rows recorded after every period (module docstring).

    Args:
        controller: a built-in controller (it has the ``out`` rows and ``health_config``).
        periods: the number of periods the run has (its recorded rows, ``record_every`` 1).
    """

    def __init__(self, controller: Any, periods: int) -> None:
        if not hasattr(controller, "out") or not hasattr(controller, "health_config"):
            raise ConfigError(
                f"{type(controller).__name__} has no health rows to record; a built-in "
                "controller does"
            )
        self.inner = controller
        n = controller.n
        self.rows = np.zeros((3, periods, n))
        self.k = 0

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)

    def reset(self, t0: float, y0: Any, v0: Any = None) -> None:
        """As the controller's (the log restarts)."""
        self.k = 0
        self.inner.reset(t0, y0, v0)

    def update(self, t: float, y: Any, qd: Any, vd: Any, ad: Any) -> np.ndarray:
        """As the controller's, then the health rows are recorded."""
        tau = self.inner.update(t, y, qd, vd, ad)
        self._record()
        return tau  # type: ignore[no-any-return]

    def advance(
        self, steps: int, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> np.ndarray:
        """As the controller's, then the health rows are recorded."""
        tau = self.inner.advance(steps, y, qd, vd, ad)
        self._record()
        return tau  # type: ignore[no-any-return]

    def signals(self) -> np.ndarray:
        """The controller's live signals."""
        return self.inner.signals()  # type: ignore[no-any-return]

    @property
    def estimates(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The controller's estimates."""
        return self.inner.estimates  # type: ignore[no-any-return]

    def _record(self) -> None:
        if self.k < self.rows.shape[1]:
            out = self.inner.out
            self.rows[0, self.k] = out[INNOV]
            self.rows[1, self.k] = out[FLAGS]
            self.rows[2, self.k] = out[FCOUNT]
        self.k += 1

    def log(self, rows: int | None = None) -> HealthLog:
        """The recorded rows (the first ``rows``: a run that stopped early has fewer)."""
        m = min(self.k, self.rows.shape[1]) if rows is None else rows
        nf = int(self.inner.health_config.fault_periods)
        return HealthLog(self.rows[0, :m].copy(), self.rows[1, :m].copy(),
                         self.rows[2, :m].copy(), nf)  # fmt: skip
