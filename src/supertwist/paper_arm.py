"""The source paper's closed-form 2-DOF arm (Anushalalitha, Sharma, Sankar; eqs. 3-5).

It exists to cross-check the Pinocchio path (``urdf/paper_2dof.urdf`` is the same arm).

Note on the paper's printed ``C0 q'`` (second row): it reads ``-m2 l1 r2 sin(q2) q1'^2``; the C
matrix of eq. (5) gives ``+m2 l1 r2 sin(q2) q1'^2``, which is also what Pinocchio returns.
We follow eq. (5).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .errors import ConfigError

__all__ = ["PaperArm"]


class PaperArm:
    """Planar 2-link arm in closed form, with the :class:`~supertwist.Robot` dynamics methods.

    q = 0 is the horizontal arm; positive angles raise the links against gravity.

    Args:
        m1: mass of link 1 [kg].
        m2: mass of link 2 [kg].
        r1: distance from joint 1 to the center of mass of link 1 [m].
        r2: distance from joint 2 to the center of mass of link 2 [m].
        l1: length of link 1 (joint 1 to joint 2) [m]; the paper gives none, we take 1 m.
        J1: inertia of link 1 about its center of mass [kg m^2].
        J2: inertia of link 2 about its center of mass [kg m^2].
        g: gravity [m/s^2].
    """

    dof = 2
    joint_names = ["joint1", "joint2"]
    joint_types = ["revolute", "revolute"]

    def __init__(
        self,
        m1: float = 1.0,
        m2: float = 1.0,
        r1: float = 0.5,
        r2: float = 0.5,
        l1: float = 1.0,
        J1: float = 5.0,
        J2: float = 5.0,
        g: float = 9.8,
    ) -> None:
        params = dict(m1=m1, m2=m2, r1=r1, r2=r2, l1=l1, J1=J1, J2=J2, g=g)
        for key, val in params.items():
            if not np.isfinite(val) or (val <= 0 and key != "g") or val < 0:
                raise ConfigError(f"PaperArm: {key} must be finite and positive, got {val}")
        self.m1, self.m2, self.r1, self.r2 = float(m1), float(m2), float(r1), float(r2)
        self.l1, self.J1, self.J2, self.g = float(l1), float(J1), float(J2), float(g)
        self.position_limits = np.array([[-np.pi, np.pi], [-np.pi, np.pi]])
        self.velocity_limits = np.full(2, np.inf)
        self.effort_limits = np.full(2, np.inf)

    def __repr__(self) -> str:
        return (
            f"PaperArm(m1={self.m1}, m2={self.m2}, r1={self.r1}, r2={self.r2}, "
            f"l1={self.l1}, J1={self.J1}, J2={self.J2}, g={self.g})"
        )

    @staticmethod
    def _vec(x: Any, what: str) -> np.ndarray:
        arr = np.asarray(x, dtype=float)
        if arr.shape != (2,):
            raise ConfigError(f"{what} must have shape (2,), got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ConfigError(f"{what} has non-finite values: {arr}")
        return arr

    def mass_matrix(self, q: Any) -> np.ndarray:
        """M(q), eq. (4)."""
        q = self._vec(q, "q")
        m2l1r2c = self.m2 * self.l1 * self.r2 * np.cos(q[1])
        m22 = self.J2 + self.m2 * self.r2**2
        m11 = (
            self.J1
            + self.J2
            + self.m1 * self.r1**2
            + self.m2 * (self.l1**2 + self.r2**2)
            + 2 * m2l1r2c
        )
        m12 = m22 + m2l1r2c
        return np.array([[m11, m12], [m12, m22]])

    def coriolis_matrix(self, q: Any, v: Any) -> np.ndarray:
        """C(q, v), eq. (5), with h = m2 l1 r2 sin(q2)."""
        q, v = self._vec(q, "q"), self._vec(v, "v")
        h = self.m2 * self.l1 * self.r2 * np.sin(q[1])
        return np.array([[-h * v[1], -h * (v[0] + v[1])], [h * v[0], 0.0]])

    def gravity_vector(self, q: Any) -> np.ndarray:
        """G(q), eq. (5)."""
        q = self._vec(q, "q")
        c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
        g2 = self.m2 * self.r2 * self.g * c12
        return np.array([(self.m1 * self.r1 + self.m2 * self.l1) * self.g * c1 + g2, g2])

    def bias_forces(self, q: Any, v: Any) -> np.ndarray:
        """C(q, v) v + G(q)."""
        return self.coriolis_matrix(q, v) @ self._vec(v, "v") + self.gravity_vector(q)

    def inverse_dynamics(self, q: Any, v: Any, a: Any) -> np.ndarray:
        """M a + C v + G."""
        return self.mass_matrix(q) @ self._vec(a, "a") + self.bias_forces(q, v)

    def forward_dynamics(self, q: Any, v: Any, tau: Any) -> np.ndarray:
        """M^-1 (tau - C v - G)."""
        return np.linalg.solve(self.mass_matrix(q), self._vec(tau, "tau") - self.bias_forces(q, v))
