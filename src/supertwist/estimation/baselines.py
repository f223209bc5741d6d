"""The estimators robot stacks use today, on the same interface, for comparison.

* :class:`BackwardDifference`: ``(y_k - y_(k-1)) / h``, then a first-order low-pass filter
  (exact discretisation of ``1 / (1 + s / (2 pi fc))``: ``x += (1 - exp(-2 pi fc h)) (u - x)``);
  the acceleration is the backward difference of the filtered velocity, filtered again.
* :class:`ConstantAccelerationKalman`: the steady-state Kalman filter of the constant-
  acceleration model (white jerk of spectral density q), i.e. an alpha-beta-gamma filter whose
  gains come from the discrete Riccati equation (:func:`scipy.linalg.solve_discrete_are`).
* :class:`SavitzkyGolay`: the causal Savitzky-Golay filter: the least-squares polynomial of the
  last ``window`` samples, differentiated at the newest sample
  (:func:`scipy.signal.savgol_coeffs` with ``pos = window - 1``).
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np
from scipy.linalg import solve_discrete_are
from scipy.signal import savgol_coeffs

from ..errors import ConfigError
from .base import VelocityEstimator

__all__ = ["BackwardDifference", "ConstantAccelerationKalman", "SavitzkyGolay"]


def _positive(x: Any, name: str, unit: str) -> float:
    try:
        val = float(x)
    except (TypeError, ValueError):
        raise ConfigError(f"estimator {name} must be a number [{unit}], got {x!r}") from None
    if not (math.isfinite(val) and val > 0):
        raise ConfigError(f"estimator {name} must be finite and > 0 [{unit}], got {x!r}")
    return val


class BackwardDifference(VelocityEstimator):
    """Backward difference with a first-order low-pass filter (module docstring).

    Exact on first-degree polynomials (a ramp) once the filter has settled; on a quadratic its
    velocity lags by ``h/2 + 1 / (2 pi fc)``.

    Args:
        dt: sampling period [s].
        n: number of joints.
        cutoff: the filter's cut-off frequency fc [Hz]; None: no filter.
    """

    kind = "backward-difference"
    order: ClassVar[int] = 1

    def __init__(self, dt: float, n: int, cutoff: float | None = None) -> None:
        super().__init__(dt, n)
        self.cutoff = None if cutoff is None else _positive(cutoff, "cutoff", "Hz")
        fc = self.cutoff
        self.alpha = 1.0 if fc is None else 1.0 - math.exp(-2 * math.pi * fc * self.dt)
        self.y_prev = np.zeros(self.n)
        self.v_prev = np.zeros(self.n)
        self.raw = np.zeros(self.n)

    def _start(self, y0: np.ndarray) -> None:
        self.y_prev[:] = y0
        self.v_prev[:] = 0.0

    def _step(self, y: np.ndarray, tau: np.ndarray | None) -> None:
        al, h, raw = self.alpha, self.dt, self.raw
        np.subtract(y, self.y_prev, out=raw)
        raw /= h
        self.v += al * (raw - self.v)
        np.subtract(self.v, self.v_prev, out=raw)
        raw /= h
        self.a += al * (raw - self.a)
        self.y_prev[:] = y
        self.v_prev[:] = self.v

    def to_config(self) -> dict[str, Any]:  # noqa: D102
        return {"type": self.kind, "cutoff": self.cutoff}


class ConstantAccelerationKalman(VelocityEstimator):
    """Steady-state Kalman filter of the constant-acceleration model, per joint.

    State ``x = (q, q', q'')``, ``x_k = F x_(k-1) + w`` with white jerk of spectral density
    ``q`` (``Q = q [[h^5/20, h^4/8, h^3/6], [h^4/8, h^3/3, h^2/2], [h^3/6, h^2/2, h]]``) and
    measurement ``y = q + eta``, ``Var eta = r^2``. The gain is the steady state's: predict
    ``x- = F x``, correct ``x = x- + K (y - x-_0)``. Exact on quadratics once settled (the model
    predicts them exactly, so the innovation vanishes).

    Args:
        dt: sampling period [s].
        n: number of joints.
        jerk_psd: q, the jerk's spectral density [rad^2/s^5].
        noise_std: r, the measurement noise's standard deviation [rad].

    Attributes:
        K: the steady-state gain (3,).
    """

    kind = "kalman"
    order: ClassVar[int] = 2

    def __init__(self, dt: float, n: int, jerk_psd: float = 1e3, noise_std: float = 1e-4) -> None:
        super().__init__(dt, n)
        self.jerk_psd = _positive(jerk_psd, "jerk_psd", "rad^2/s^5")
        self.noise_std = _positive(noise_std, "noise_std", "rad")
        h = self.dt
        self.F = np.array([[1.0, h, h * h / 2], [0.0, 1.0, h], [0.0, 0.0, 1.0]])
        Q = self.jerk_psd * np.array(
            [
                [h**5 / 20, h**4 / 8, h**3 / 6],
                [h**4 / 8, h**3 / 3, h**2 / 2],
                [h**3 / 6, h**2 / 2, h],
            ]
        )
        H = np.array([[1.0, 0.0, 0.0]])
        P = solve_discrete_are(self.F.T, H.T, Q, np.array([[self.noise_std**2]]))
        self.K = (P @ H.T / (H @ P @ H.T + self.noise_std**2)).reshape(3)
        self.X = np.zeros((3, self.n))
        self.innov = np.zeros(self.n)

    def _start(self, y0: np.ndarray) -> None:
        self.X[:] = 0.0
        self.X[0] = y0

    def _step(self, y: np.ndarray, tau: np.ndarray | None) -> None:
        X, h, K, e = self.X, self.dt, self.K, self.innov
        X[0] += h * X[1] + (0.5 * h * h) * X[2]
        X[1] += h * X[2]
        np.subtract(y, X[0], out=e)
        X[0] += K[0] * e
        X[1] += K[1] * e
        X[2] += K[2] * e
        self.v[:] = X[1]
        self.a[:] = X[2]

    def to_config(self) -> dict[str, Any]:  # noqa: D102
        return {"type": self.kind, "jerk_psd": self.jerk_psd, "noise_std": self.noise_std}


class SavitzkyGolay(VelocityEstimator):
    """Causal Savitzky-Golay: the least-squares polynomial of the last ``window`` samples.

    Derivatives at the newest sample (:func:`scipy.signal.savgol_coeffs`, ``pos = window - 1``,
    ``use = "dot"``). Exact on polynomials of degree ``polyorder`` once ``window`` samples have
    arrived (before that the window is padded with the first sample, a joint at rest).

    Args:
        dt: sampling period [s].
        n: number of joints.
        window: the number of samples, > polyorder.
        polyorder: the polynomial's degree, 1 or more (the acceleration is 0 for degree 1).
    """

    kind = "savgol"

    def __init__(self, dt: float, n: int, window: int = 31, polyorder: int = 2) -> None:
        super().__init__(dt, n)
        for name, val in (("window", window), ("polyorder", polyorder)):
            if isinstance(val, bool) or not isinstance(val, int | np.integer) or val < 1:
                raise ConfigError(f"Savitzky-Golay {name} must be an integer >= 1, got {val!r}")
        if window <= polyorder:
            raise ConfigError(
                f"Savitzky-Golay window ({window}) must exceed polyorder ({polyorder})"
            )
        self.window, self.polyorder = int(window), int(polyorder)
        self.order = self.polyorder  # type: ignore[misc]
        pos = self.window - 1
        self.c1 = savgol_coeffs(self.window, self.polyorder, deriv=1, delta=dt, pos=pos, use="dot")
        self.c2 = (
            savgol_coeffs(self.window, self.polyorder, deriv=2, delta=dt, pos=pos, use="dot")
            if self.polyorder >= 2
            else np.zeros(self.window)
        )
        self.B = np.zeros((self.window, self.n))  # oldest sample first

    def _start(self, y0: np.ndarray) -> None:
        self.B[:] = y0

    def _step(self, y: np.ndarray, tau: np.ndarray | None) -> None:
        B = self.B
        B[:-1] = B[1:]
        B[-1] = y
        np.dot(self.c1, B, out=self.v)
        np.dot(self.c2, B, out=self.a)

    def to_config(self) -> dict[str, Any]:  # noqa: D102
        return {"type": self.kind, "window": self.window, "polyorder": self.polyorder}
