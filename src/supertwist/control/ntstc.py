"""Non-singular terminal super-twisting control with a HOSM observer (NTSTC)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..errors import ConfigError
from .base import Controller, _entry, _saturate_plain, kernel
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

# rows of NTSTController._W (n columns); the compiled kernels index them by number
_K1, _K2, _WW, _HOLD, _S, _U, _TAU, _LO, _HI = range(9)
_NROWS = 9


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
    requires_observer = True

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
        self._packed = _entry(_PACKED, _PACKED_SIG)
        self._u = np.zeros(self.n)
        self._surf_key: tuple[Surface, int, tuple[float, float, float, float]] | None = None
        #: the fused kernel's constants (see _ntstc_hosm_packed), for the surface in _P_surf
        self._P = np.zeros(11)
        self._P_surf: Surface | None = None
        self._sat_w = _entry(_SAT_W, _SAT_W_SIG)
        #: the law's state, rows _K1 .. _HI; stc.k1, stc.k2, stc.w, _s, _u, _tau are its rows
        self._W = np.zeros((_NROWS, self.n))
        self._views: tuple[np.ndarray, ...] = ()
        self._bind_work()
        from ..observers.hosm import HOSMObserver  # here: hosm imports control.base

        self._hosm_type = HOSMObserver
        self._plain_q = not robot._has_cont

    def _reset_states(self, y0: np.ndarray) -> None:
        self.stc.reset()
        self._P_surf = None  # rebuild the fused constants (gains may have been changed)
        self._bind_work()

    def _bind_work(self) -> None:
        """Copy the law's state into the work matrix and make the attributes its rows."""
        W, stc = self._W, self.stc
        W[_K1], W[_K2], W[_WW], W[_HOLD] = stc.k1, stc.k2, stc.w, self._sat
        W[_S], W[_U], W[_TAU], W[_LO], W[_HI] = self._s, self._u, self._tau, self._lo, self._hi
        stc.k1, stc.k2, stc.w = W[_K1], W[_K2], W[_WW]
        self._s, self._u, self._tau = W[_S], W[_U], W[_TAU]
        self._views = (stc.k1, stc.k2, stc.w, self._s, self._tau, self._sat)

    def _bound(self) -> bool:
        """True while the attributes are still the work matrix's rows (nobody rebound them)."""
        v, stc = self._views, self.stc
        return (
            stc.w is v[2]
            and self._s is v[3]
            and self._tau is v[4]
            and stc.k1 is v[0]
            and stc.k2 is v[1]
            and self._sat is v[5]
        )

    def _finish(self, tau: np.ndarray) -> np.ndarray:
        if not self._bound():
            self._bind_work()
        return self._finish_w(tau)

    def _finish_w(self, tau: np.ndarray) -> np.ndarray:
        """:meth:`Controller._finish` on the work matrix (also stores the hold flags)."""
        if not self._sat_w(self._W, tau, self._sat):
            raise ConfigError(
                f"controller produced a non-finite torque at t = {self._t_last}: {self._tau}; "
                "check the gains and the measurement"
            )
        return self._tau

    def _surface_consts(self) -> tuple[int, tuple[float, float, float, float]]:
        key = self._surf_key
        if key is None or key[0] is not self.surface:
            key = (self.surface, *_surface_code(self.surface))
            self._surf_key = key
        return key[1], key[2]

    def _fused_params(self) -> np.ndarray | None:
        """The fused kernel's constant vector, or None when the fused path does not apply."""
        if self._P_surf is not self.surface:
            kind, c = self._surface_consts()
            obs = self.observer
            if kind < 0 or type(obs) is not self._hosm_type:
                return None
            self._P[:] = (
                obs.a1, obs.a2, obs.a3, obs.dt, kind, *c,  # type: ignore[union-attr]
                float(self.compensation), self.dt,
            )  # fmt: skip
            self._P_surf = self.surface
        return self._P

    def _update(
        self, t: float, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> np.ndarray:
        """:meth:`Controller.update` after the shape checks; one period on the fused path.

        The fused kernel checks the four inputs are finite before it changes any state, and the
        clock moves only after it accepted them; anything unusual (the first update, a missed
        sample, a bad time) takes the generic route, which raises the same errors.
        """
        P = self._P
        if self._P_surf is not self.surface:
            P = self._fused_params()  # type: ignore[assignment]
        if P is None or self._t_last is None:  # not fusable, or the first update
            return super()._update(t, y, qd, vd, ad)
        try:
            tf = float(t)
            k = round((tf - self._t0) / self.dt)  # (a non-finite t raises here)
        except (TypeError, ValueError, OverflowError):
            return super()._update(t, y, qd, vd, ad)
        if k - self._k_last != 1:
            return super()._update(t, y, qd, vd, ad)
        v, stc = self._views, self.stc
        if not (
            stc.w is v[2]
            and self._s is v[3]
            and stc.k1 is v[0]
            and stc.k2 is v[1]
            and self._tau is v[4]
            and self._sat is v[5]
        ):  # an attribute was rebound (see _bind_work)
            self._bind_work()
        obs = self.observer
        z1 = obs.z1  # type: ignore[union-attr]
        if self._plain_q:
            f0 = pin.aba(self._model, obs._data, obs._y, z1, self._tau)  # type: ignore[union-attr]
        else:
            f0 = obs._f0(obs._y, z1, self._tau)  # type: ignore[union-attr]
        W = self._W
        if not self._packed(obs._Z, W, P, y, qd, vd, ad, f0):  # type: ignore[union-attr]
            self._reject(y, qd, vd, ad)
        self._t_last = tf
        self._k_last = k
        if self._plain_q:
            tau = pin.rnea(self._model, self._data, y, z1, self._u)
        else:
            tau = self._rnea(y, z1, self._u)
        if not self._sat_w(W, tau, self._sat):
            self._finish_w(tau)  # raises
        return self._tau

    def _step(
        self, steps: int, y: np.ndarray, qd: np.ndarray, vd: np.ndarray, ad: np.ndarray
    ) -> np.ndarray:
        """One period; with the HOSM observer and a built-in surface, one fused kernel call.

        The fused path computes exactly what :meth:`Controller._step` does through
        ``observer.update`` and :meth:`_compute` (one ABA, one kernel, one RNEA).
        """
        P = self._fused_params() if steps == 1 else None
        if P is None:
            return super()._step(steps, y, qd, vd, ad)
        if not self._bound():
            self._bind_work()
        obs = self.observer
        z1 = obs.z1  # type: ignore[union-attr]
        if self._plain_q:
            f0 = pin.aba(self._model, obs._data, obs._y, z1, self._tau)  # type: ignore[union-attr]
        else:
            f0 = obs._f0(obs._y, z1, self._tau)  # type: ignore[union-attr]
        if not self._packed(obs._Z, self._W, P, y, qd, vd, ad, f0):  # type: ignore[union-attr]
            # a non-finite input (state untouched): the generic path, as before
            return super()._step(steps, y, qd, vd, ad)
        if self._plain_q:
            tau = pin.rnea(self._model, self._data, y, z1, self._u)
        else:
            tau = self._rnea(y, z1, self._u)
        return self._finish_w(tau)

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
    _ntstc_law(
        kind, c0, c1, c2, c3, y, qd, vd, ad, z1, z2, compensation, k1, k2, w, hold, dt,
        s_out, u_out,
    )  # fmt: skip


def _ntstc_hosm_packed_plain(
    Z: np.ndarray,
    W: np.ndarray,
    P: np.ndarray,
    y: np.ndarray,
    qd: np.ndarray,
    vd: np.ndarray,
    ad: np.ndarray,
    f0: np.ndarray,
) -> bool:
    """:func:`_ntstc_hosm_step` on packed arguments; False (nothing changed) on non-finite input.

    ``Z`` holds the observer's rows (z0, z1, z2, previous measurement), ``W`` the law's
    (k1, k2, w, hold, s, u, ...: rows ``_K1`` ..), ``P`` the constants (a1, a2, a3, h, surface
    kind, c0, c1, c2, c3, compensation, dt).
    """
    tot = sum(y.tolist()) + sum(qd.tolist()) + sum(vd.tolist()) + sum(ad.tolist())
    if not math.isfinite(tot) and not all(bool(np.isfinite(x).all()) for x in (y, qd, vd, ad)):
        return False
    p = P.tolist()
    _ntstc_hosm_step(
        Z[0], Z[1], Z[2], Z[3], f0, p[0], p[1], p[2], p[3], y,
        int(p[4]), p[5], p[6], p[7], p[8], qd, vd, ad, p[9] != 0.0,
        W[_K1], W[_K2], W[_WW], W[_HOLD], p[10], W[_S], W[_U],
    )  # fmt: skip
    return True


def _ntstc_hosm_packed_fast(
    Z: np.ndarray,
    W: np.ndarray,
    P: np.ndarray,
    y: np.ndarray,
    qd: np.ndarray,
    vd: np.ndarray,
    ad: np.ndarray,
    f0: np.ndarray,
) -> bool:  # pragma: no cover - compiled
    """The same arithmetic per joint (compiled: no temporaries)."""
    n = y.shape[0]
    for i in range(n):
        if not (
            math.isfinite(y[i])
            and math.isfinite(qd[i])
            and math.isfinite(vd[i])
            and math.isfinite(ad[i])
        ):
            return False
    a1, a2, a3, h = P[0], P[1], P[2], P[3]
    kind = int(P[4])
    c0, c1, c2, c3 = P[5], P[6], P[7], P[8]
    comp = P[9] != 0.0
    dt = P[10]
    for i in range(n):
        z0, z1, z2 = Z[0, i], Z[1, i], Z[2, i]
        eps = Z[3, i] - z0
        sg = np.sign(eps)
        c = np.cbrt(abs(eps))
        Z[0, i] = z0 + h * (z1 + a1 * c * c * sg)
        z1 = z1 + h * (z2 + a2 * c * sg + f0[i])
        z2 = z2 + h * (a3 * sg)
        Z[1, i] = z1
        Z[2, i] = z2
        Z[3, i] = y[i]
        e = y[i] - qd[i]
        ev = z1 - vd[i]
        if kind == 0:
            s = e + np.sign(ev) * abs(ev) ** c0 / c1
            drift = (c1 / c0) * (np.sign(ev) * abs(ev) ** (2.0 - c0))
        elif kind == 1:
            s = e + ev / c0
            drift = c0 * ev
        else:
            s = e + c0 * (np.sign(e) * abs(e) ** c2) + c1 * (np.sign(ev) * abs(ev) ** c3)
            scale = 1.0 + c0 * c2 * abs(e) ** (c2 - 1.0)
            drift = scale * (np.sign(ev) * abs(ev) ** (2.0 - c3)) / (c1 * c3)
        ss = np.sign(s)
        w = W[2, i]  # _WW
        if dt > 0.0 and W[3, i] == 0.0:  # _HOLD
            w += -dt * W[1, i] * ss  # _K2
            W[2, i] = w
        u = ad[i] - drift + (-W[0, i] * math.sqrt(abs(s)) * ss + w)  # _K1
        if comp:
            u = u - z2
        W[4, i] = s  # _S
        W[5, i] = u  # _U
    return True


#: :func:`_ntstc_hosm_step` with the state and constants packed (8 kernel arguments, not 26)
_PACKED = kernel(_ntstc_hosm_packed_plain, fast=_ntstc_hosm_packed_fast)
#: its argument types (called through :func:`~supertwist.control.base._entry`)
_PACKED_SIG = "(float64[:, ::1], float64[:, ::1], float64[::1]" + ", float64[:]" * 5 + ")"


def _sat_w_plain(W: np.ndarray, tau: np.ndarray, sat: np.ndarray) -> bool:
    """The saturation of :class:`Controller` into row ``_TAU`` of W, flags in sat and ``_HOLD``."""
    ok = _saturate_plain(tau, W[_LO], W[_HI], W[_TAU], sat)
    W[_HOLD] = sat
    return ok


def _sat_w_fast(
    W: np.ndarray, tau: np.ndarray, sat: np.ndarray
) -> bool:  # pragma: no cover - compiled
    ok = True
    for i in range(tau.shape[0]):
        t = tau[i]
        x = min(max(t, W[7, i]), W[8, i]) if t == t else t  # _LO, _HI
        W[6, i] = x  # _TAU
        b = x != t
        sat[i] = b
        W[3, i] = 1.0 if b else 0.0  # _HOLD
        if not math.isfinite(x):
            ok = False
    return ok


_SAT_W = kernel(_sat_w_plain, fast=_sat_w_fast)
_SAT_W_SIG = "(float64[:, ::1], float64[:], boolean[:])"
