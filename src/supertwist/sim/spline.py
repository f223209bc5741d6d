"""A cubic-spline trajectory through waypoints (``[trajectory] type = "spline"``)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Literal, cast, get_args

import numpy as np

from ..errors import ConfigError
from ..params import Param, Spec, list_of, literal, num
from .trajectories import TRAJECTORIES, Trajectory, sample_times

__all__ = ["BoundaryCondition", "Spline"]

BoundaryCondition = Literal["clamped", "natural", "not-a-knot", "periodic"]
_BC_TYPES: tuple[str, ...] = get_args(BoundaryCondition)


@TRAJECTORIES.register("spline", "cubic spline through waypoints")
class Spline(Trajectory):
    """Cubic spline through waypoints (:class:`scipy.interpolate.CubicSpline`, per joint).

    Velocity and acceleration are the spline's own first and second derivatives. Outside
    ``[times[0], times[-1]]`` the end waypoint is held with zero velocity and acceleration
    (continuous in velocity only for ``"clamped"``, whose end velocities are zero), except for
    ``"periodic"`` splines, which repeat.

    Args:
        times: knot times [s], shape (k,), k >= 2, strictly increasing.
        waypoints: positions [rad or m] at the knots, shape (k, n) (or (k,) for one joint).
        bc_type: boundary condition: ``"clamped"`` (zero end velocities, the default),
            ``"natural"`` (zero end accelerations), ``"not-a-knot"`` or ``"periodic"`` (first and
            last waypoints must be equal).

    Raises:
        ConfigError: non-finite values, wrong shapes, times not strictly increasing, or an
            unknown boundary condition.
    """

    spec = Spec(
        Param("times", list_of(num()), "knot times, strictly increasing", "s"),
        Param("waypoints", list_of(num()) | list_of(list_of(num())),
              "positions at the knots, one row (n values) per knot", "rad"),
        Param("bc_type", literal(*_BC_TYPES), "boundary condition", "", "clamped"),
    )  # fmt: skip

    @classmethod
    def from_config(cls, kw: dict[str, Any], dof: int) -> Trajectory:  # noqa: D102
        bc = cast(BoundaryCondition, kw.get("bc_type", "clamped"))
        return cls(kw["times"], kw["waypoints"], bc)

    def __init__(
        self,
        times: Sequence[float] | np.ndarray,
        waypoints: Sequence[Sequence[float]] | Sequence[float] | np.ndarray,
        bc_type: BoundaryCondition = "clamped",
    ) -> None:
        cls = "Spline"
        try:
            t = np.array(times, dtype=float)
            w = np.array(waypoints, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ConfigError(
                f"{cls}: times must be a list of numbers and waypoints a list of per-joint "
                f"lists (shape (k, n)): {exc}"
            ) from exc
        if t.ndim != 1 or t.size < 2:
            raise ConfigError(
                f"{cls}: times must be a 1-D list of at least 2 knot times [s], got shape {t.shape}"
            )
        if w.ndim == 1:
            w = w[:, None]
        if w.ndim != 2 or w.shape[0] != t.size or w.shape[1] == 0:
            raise ConfigError(
                f"{cls}: waypoints must have shape (k, n) = ({t.size}, n), one row per knot time, "
                f"got shape {w.shape}"
            )
        if not np.all(np.isfinite(t)):
            raise ConfigError(f"{cls}: times must be finite, got {t.tolist()}")
        if not np.all(np.isfinite(w)):
            raise ConfigError(f"{cls}: waypoints must be finite; replace the NaN/inf entries")
        steps = np.diff(t)
        if np.any(steps <= 0):
            i = int(np.flatnonzero(steps <= 0)[0])
            raise ConfigError(
                f"{cls}: times must be strictly increasing, but times[{i}] = {t[i]:g} and "
                f"times[{i + 1}] = {t[i + 1]:g}; sort the knots and remove duplicates"
            )
        if bc_type not in _BC_TYPES:
            raise ConfigError(
                f"{cls}: unknown bc_type {bc_type!r}; use one of {', '.join(_BC_TYPES)}"
            )
        if bc_type == "periodic" and not np.allclose(w[0], w[-1], rtol=0, atol=1e-12):
            raise ConfigError(
                f"{cls}: bc_type 'periodic' needs the first and last waypoints equal, got "
                f"{w[0].tolist()} and {w[-1].tolist()}; repeat the first waypoint at the end"
            )
        if bc_type == "periodic":
            w[-1] = w[0]
        self.times = t
        self.waypoints = w
        self.bc_type: BoundaryCondition = bc_type
        extrapolate: bool | Literal["periodic"] = "periodic" if bc_type == "periodic" else False
        from scipy.interpolate import CubicSpline  # imported here: scipy costs ~0.5 s to import

        self._pp = CubicSpline(t, w, axis=0, bc_type=bc_type, extrapolate=extrapolate)
        self._dpp = self._pp.derivative(1)
        self._ddpp = self._pp.derivative(2)

    @property
    def dof(self) -> int:
        """Number of joints n."""
        return int(self.waypoints.shape[1])

    def sample(self, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Evaluate at many times; see :meth:`Trajectory.sample`."""
        t = sample_times(ts)
        if self.bc_type == "periodic":
            return self._pp(t), self._dpp(t), self._ddpp(t)
        tc = np.clip(t, self.times[0], self.times[-1])
        inside = ((t >= self.times[0]) & (t <= self.times[-1]))[:, None]
        q = np.asarray(self._pp(tc), dtype=float)
        v = np.where(inside, self._dpp(tc), 0.0)
        a = np.where(inside, self._ddpp(tc), 0.0)
        return q, v, a

    def to_config(self) -> dict[str, Any]:
        """The ``{"type": "spline", ...}`` table of this trajectory."""
        return {
            "type": "spline",
            "times": self.times.tolist(),
            "waypoints": self.waypoints.tolist(),
            "bc_type": self.bc_type,
        }
