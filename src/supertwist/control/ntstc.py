"""Non-singular terminal super-twisting control with a HOSM observer (NTSTC)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..errors import ConfigError
from .base import Controller, kernel
from .super_twisting import SuperTwisting, stc_gains
from .surfaces import (
    FastNonsingularTerminalSurface,
    LinearSurface,
    NonsingularTerminalSurface,
    Surface,
)

if TYPE_CHECKING:
    from ..observers.hosm import Observer
    from ..robot import Robot

__all__ = ["NTSTController"]


class NTSTController(Controller):
    """Non-singular terminal sliding surface + super-twisting law on computed torque.

    With ``e = y - qd``, ``ev = v_hat - qd'`` and the observer's estimates (q_hat, v_hat, d_hat):

    .. code-block:: text

        s   = e + (1/beta) sig(ev)^(p/q)                      (the surface; Feng et al. 2002)
        v   = -k1 sig(s)^(1/2) + w,     w' = -k2 sign(s)      (super-twisting; Levant 1993)
        u   = qd'' - beta (q/p) sig(ev)^(2 - p/q) + v - d_hat (non-singular law; DESIGN.md)
        tau = M0(y) u + C0(y, v_hat) v_hat + G0(y)            (one nominal RNEA call)

    so that ``s' = (p / (q beta)) |ev|^(p/q - 1) (v + delta)``. The paper's eq. (18)/(35)
    multiplies the super-twisting term by ``|ev|^(1 - p/q)``, unbounded at ev = 0; we do not.
    ``w`` is integrated with the current ``sign(s)`` (semi-implicit Euler) and held on joints
    whose torque was saturated in the previous period (anti-windup).

    Args:
        robot: nominal model.
        dt: control period [s].
        observer: HOSM observer (or Levant differentiator) giving (q_hat, v_hat, d_hat).
        surface: sliding surface (default non-singular terminal, beta = 2.5, p/q = 5/3).
        C: bound on |delta'| [rad/s^3] for the gains k1 = 1.5 sqrt(C), k2 = 1.1 C.
        k1: explicit gain [rad^(1/2)/s^2] (with k2, instead of C).
        k2: explicit gain [rad/s^3].
        compensation: subtract the observer's disturbance estimate d_hat from u.
        saturate: clip tau at ``effort_limits`` with anti-windup.
        effort_limits: |tau| bounds [N m]; default the URDF's.
    """

    name = "ntstc"

    def __init__(
        self,
        robot: Robot,
        dt: float,
        observer: Observer,
        surface: Surface | None = None,
        C: float | None = 5.0,
        k1: Any = None,
        k2: Any = None,
        compensation: bool = True,
        saturate: bool = True,
        effort_limits: Any = None,
    ) -> None:
        super().__init__(robot, dt, observer, saturate, effort_limits)
        if observer is None:
            raise ConfigError("NTSTController needs an observer (HOSMObserver(robot, dt, L=...))")
        self.surface = surface if surface is not None else NonsingularTerminalSurface()
        if (k1 is None) != (k2 is None):
            raise ConfigError("give both k1 and k2, or neither (then C sets them)")
        if k1 is None:
            if C is None:
                raise ConfigError("give the bound C or the gains k1, k2")
            k1, k2 = stc_gains(C)
        self.C = C
        self.stc = SuperTwisting(self.n, k1, k2)
        self.compensation = bool(compensation)
        self._law = _LAW.pick()
        self._fused = _FUSED.pick()
        self._u = np.zeros(self.n)
        self._surf_key: tuple[Surface, int, tuple[float, float, float, float]] | None = None
        from ..observers.hosm import HOSMObserver  # here: hosm imports control.base

        self._hosm_type = HOSMObserver
        self._plain_q = not robot._has_cont

    def _reset_states(self, y0: np.ndarray) -> None:
        self.stc.reset()

    def _surface_consts(self) -> tuple[int, tuple[float, float, float, float]]:
        key = self._surf_key
        if key is None or key[0] is not self.surface:
            key = (self.surface, *_surface_code(self.surface))
            self._surf_key = key
        return key[1], key[2]

    def _step(
        self, steps: int, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> np.ndarray:
        """One period; with the HOSM observer and a built-in surface, one fused kernel call.

        The fused path computes exactly what :meth:`Controller._step` does through
        ``observer.update`` and :meth:`_compute` (one ABA, one kernel, one RNEA).
        """
        obs = self.observer
        kind, c = self._surface_consts()
        if steps != 1 or kind < 0 or type(obs) is not self._hosm_type:
            return super()._step(steps, y, qd, vd, ad)
        z1, y_prev = obs.z1, obs._y  # type: ignore[union-attr]
        model, stc = self._model, self.stc
        if self._plain_q:
            f0 = pin.aba(model, obs._data, y_prev, z1, self._tau)  # type: ignore[union-attr]
        else:
            f0 = obs._f0(y_prev, z1, self._tau)  # type: ignore[union-attr]
        self._fused(
            obs.z0, z1, obs.z2, y_prev, f0, obs.a1, obs.a2, obs.a3, obs.dt, y,  # type: ignore[union-attr]
            kind, c[0], c[1], c[2], c[3], qd, vd, ad, self.compensation,
            stc.k1, stc.k2, stc.w, self._sat, self.dt, self._s, self._u,
        )  # fmt: skip
        if self._plain_q:
            tau = pin.rnea(model, self._data, y, z1, self._u)
        else:
            tau = self._rnea(y, z1, self._u)
        return self._finish(tau)

    def _compute(
        self, steps: int, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> np.ndarray:
        obs = self.observer
        assert obs is not None
        kind, c = self._surface_consts()
        if kind >= 0:  # a built-in surface: the whole law in one kernel call
            v_hat = obs.z1
            stc = self.stc
            d = obs._disturbance_view() if self.compensation else v_hat
            self._law(
                kind, c[0], c[1], c[2], c[3], y, qd, vd, ad, v_hat, d, self.compensation,
                stc.k1, stc.k2, stc.w, self._sat, steps * self.dt, self._s, self._u,
            )  # fmt: skip
            return self._rnea(y, v_hat, self._u)
        return self._compute_generic(steps, y, qd, vd, ad)

    def _compute_generic(
        self, steps: int, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> np.ndarray:
        """The law through the surface's and the STC's methods (any :class:`Surface`)."""
        obs = self.observer
        assert obs is not None
        v_hat = obs.z1
        e = y - qd
        ev = v_hat - vd
        s = self.surface.value(e, ev)
        if steps:
            self.stc.advance(s, steps * self.dt, hold=self._sat)
        u = ad - self.surface.drift(e, ev) + self.stc.output(s)
        if self.compensation:
            u = u - obs.disturbance()
        self._s = s
        return self._rnea(y, v_hat, u)


def _surface_code(surface: Surface) -> tuple[int, tuple[float, float, float, float]]:
    """The kernel's code and constants of a built-in surface; (-1, ...) for any other."""
    t = type(surface)
    if t is NonsingularTerminalSurface:
        return 0, (surface._r, surface.beta, 0.0, 0.0)  # type: ignore[attr-defined]
    if t is LinearSurface:
        return 1, (surface.lam, 0.0, 0.0, 0.0)  # type: ignore[attr-defined]
    if t is FastNonsingularTerminalSurface:
        s = surface
        return 2, (s.alpha, s.beta, s.g1, s.g2)  # type: ignore[attr-defined]
    return -1, (0.0, 0.0, 0.0, 0.0)


def _ntstc_law(
    kind: int,
    c0: float,
    c1: float,
    c2: float,
    c3: float,
    y: np.ndarray,
    qd: np.ndarray,
    vd: np.ndarray,
    ad: np.ndarray,
    v_hat: np.ndarray,
    d_hat: np.ndarray,
    compensation: bool,
    k1: np.ndarray,
    k2: np.ndarray,
    w: np.ndarray,
    hold: np.ndarray,
    dt: float,
    s_out: np.ndarray,
    u_out: np.ndarray,
) -> None:
    """Surface, super-twisting step and u of :class:`NTSTController` in one pass, in place.

    The same arithmetic as ``Surface.value``/``drift`` and ``SuperTwisting.advance``/``output``
    (kind 0: non-singular terminal, c = (p/q, beta); 1: linear, c = (lam,); 2: fast, c = (alpha,
    beta, g1, g2)); ``dt = 0`` skips the integration of w.
    """
    e = y - qd
    ev = v_hat - vd
    if kind == 0:
        s = e + np.sign(ev) * np.abs(ev) ** c0 / c1
        drift = (c1 / c0) * (np.sign(ev) * np.abs(ev) ** (2.0 - c0))
    elif kind == 1:
        s = e + ev / c0
        drift = c0 * ev
    else:
        s = e + c0 * (np.sign(e) * np.abs(e) ** c2) + c1 * (np.sign(ev) * np.abs(ev) ** c3)
        scale = 1.0 + c0 * c2 * np.abs(e) ** (c2 - 1.0)
        drift = scale * (np.sign(ev) * np.abs(ev) ** (2.0 - c3)) / (c1 * c3)
    sg = np.sign(s)
    if dt > 0.0:
        w += np.where(hold, 0.0, -dt * k2 * sg)
    u = ad - drift + (-k1 * np.sqrt(np.abs(s)) * sg + w)
    if compensation:
        u = u - d_hat
    s_out[:] = s
    u_out[:] = u


_LAW = kernel(_ntstc_law)


def _ntstc_hosm_step(
    z0: np.ndarray,
    z1: np.ndarray,
    z2: np.ndarray,
    y_prev: np.ndarray,
    f0: np.ndarray,
    a1: float,
    a2: float,
    a3: float,
    h: float,
    y: np.ndarray,
    kind: int,
    c0: float,
    c1: float,
    c2: float,
    c3: float,
    qd: np.ndarray,
    vd: np.ndarray,
    ad: np.ndarray,
    compensation: bool,
    k1: np.ndarray,
    k2: np.ndarray,
    w: np.ndarray,
    hold: np.ndarray,
    dt: float,
    s_out: np.ndarray,
    u_out: np.ndarray,
) -> None:
    """One period of HOSM observer + NTSTC law, fused (the arithmetic of both, in order).

    The observer step of :class:`~supertwist.observers.hosm.HOSMObserver` (from the previous
    measurement ``y_prev``, then ``y_prev <- y``) followed by :func:`_ntstc_law` with
    ``v_hat = z1``, ``d_hat = z2``.
    """
    eps = y_prev - z0
    sg = np.sign(eps)
    c = np.cbrt(np.abs(eps))
    z0 += h * (z1 + a1 * c * c * sg)
    z1 += h * (z2 + a2 * c * sg + f0)
    z2 += h * (a3 * sg)
    y_prev[:] = y
    e = y - qd
    ev = z1 - vd
    if kind == 0:
        s = e + np.sign(ev) * np.abs(ev) ** c0 / c1
        drift = (c1 / c0) * (np.sign(ev) * np.abs(ev) ** (2.0 - c0))
    elif kind == 1:
        s = e + ev / c0
        drift = c0 * ev
    else:
        s = e + c0 * (np.sign(e) * np.abs(e) ** c2) + c1 * (np.sign(ev) * np.abs(ev) ** c3)
        scale = 1.0 + c0 * c2 * np.abs(e) ** (c2 - 1.0)
        drift = scale * (np.sign(ev) * np.abs(ev) ** (2.0 - c3)) / (c1 * c3)
    ss = np.sign(s)
    if dt > 0.0:
        w += np.where(hold, 0.0, -dt * k2 * ss)
    u = ad - drift + (-k1 * np.sqrt(np.abs(s)) * ss + w)
    if compensation:
        u = u - z2
    s_out[:] = s
    u_out[:] = u


_FUSED = kernel(_ntstc_hosm_step)
