"""The checks every component must pass, written once: the conformance tests run them over what
the registries hold, and the tests of the checks themselves run them on broken components.

* surfaces: finite (s, ds/dev, drift) at e = 0, ev = 0 and tiny values, at the parameter
  ranges' edges; s constant along the nominal sliding flow (``ev' = -drift``), which is what
  makes ``s' = (ds/dev) (v + delta)`` under ``u = qd'' - drift + v``, for surfaces with state
  too;
* every component: a short closed loop on the paper arm and on the 7-DOF panda, started on the
  trajectory, with finite torques within the limits and a bounded error.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import numpy as np

import supertwist as st
from supertwist.params import Param

#: (e, ev) samples: both zero, each zero, tiny, ordinary [rad, rad/s]
ZERO_SAMPLES = [
    (0.0, 0.0), (0.0, 1e-12), (1e-12, 0.0), (0.0, -1e-9), (-1e-9, 0.0), (0.0, 0.3),
    (0.2, 0.0), (1e-6, -1e-6), (-0.4, 1.5),
]  # fmt: skip


def edge_values(p: Param) -> list[Any]:
    """Values of a numeric parameter at its range's edges (inside the range)."""
    t = p.type
    if t.lo is None and t.hi is None:
        return []
    integer = t.expected.startswith("an integer")
    out = []
    if t.lo is not None:
        lo = float(t.lo)
        out.append(lo + (max(abs(lo), 1.0) * 1e-6 if t.open_lo else 0.0))
    if t.hi is not None:
        hi = float(t.hi)
        out.append(hi - (max(abs(hi), 1.0) * 1e-6 if t.open_hi else 0.0))
    elif t.lo is not None:
        out.append(float(t.lo) + 1e3)
    if integer:
        out = sorted({int(math.ceil(v)) for v in out})
    return [v for v in out if p.type.accept(v)]


def at_edges(cls: type) -> Iterator[tuple[str, Any, Any]]:
    """(parameter, value, instance) for each edge value a surface's parameters accept.

    Values that a condition between parameters refuses (``g1 > g2``) are skipped: the
    constructor names the condition, which is the contract for them.
    """
    for p in cls.spec:
        for v in edge_values(p):
            try:
                yield p.name, v, cls(**{p.name: v})
            except st.ConfigError:
                continue


def check_surface_finite(surf: Any) -> None:
    """(s, ds/dev, drift) finite, and ds/dev >= 0, at every sample of ZERO_SAMPLES."""
    e = np.array([x[0] for x in ZERO_SAMPLES])
    ev = np.array([x[1] for x in ZERO_SAMPLES])
    with np.errstate(all="ignore"):
        out = surf.evaluate(e, ev)
    bad = [ZERO_SAMPLES[j] for j in range(e.size) if not np.isfinite(out[:, j]).all()]
    assert not bad, f"{surf!r}: non-finite (s, ds/dev, drift) at (e, ev) = {bad}"
    assert (out[1] >= 0).all(), f"{surf!r}: negative slope ds/dev {out[1]}"


def check_surface_flow(surf: Any, seed: int = 3) -> None:
    """s is constant along ``e' = ev``, ``ev' = -drift`` (v = delta = 0), to first order.

    One explicit step of length dt from (e, ev, state) moves s by O(dt^2); a wrong drift moves
    it by O(dt). For a surface without state this is ``(ds/de) ev = (ds/dev) drift``.
    """
    rng = np.random.default_rng(seed)
    n = 6
    e, ev = rng.uniform(-0.5, 0.5, n), rng.uniform(-2.0, 2.0, n)
    ev[np.abs(ev) < 0.05] += 0.1  # (away from ev = 0, where a terminal slope vanishes)
    P = surf.param_matrix(n)
    kern, adv = surf.kernel_function(), surf.advance_function()
    moves = []
    for dt in (1e-4, 5e-5):
        S = surf.initial_state(n)
        for j in range(n):
            adv(e[j], ev[j], P, j, S, 0.0)  # (a surface with state starts here)
        s0 = np.array([kern(e[j], ev[j], P, j, S)[0] for j in range(n)])
        drift = np.array([kern(e[j], ev[j], P, j, S)[2] for j in range(n)])
        e1, ev1 = e + dt * ev, ev - dt * drift
        for j in range(n):
            adv(e1[j], ev1[j], P, j, S, dt)
        s1 = np.array([kern(e1[j], ev1[j], P, j, S)[0] for j in range(n)])
        moves.append(np.abs(s1 - s0))
    # second order: halving dt divides the move by about 4 (an O(dt) error would halve it)
    ratio = moves[0] / np.maximum(moves[1], 1e-300)
    small = moves[0] < 1e-12
    assert np.all(small | (ratio > 3.0)), (
        f"{surf!r}: s moves along the sliding flow by {moves[0]} at dt = 1e-4 (ratio to "
        f"dt/2 {ratio}): drift does not cancel s'"
    )


def on_trajectory(name: str, duration: float = 0.3) -> list[str]:
    """Overrides that start a built-in scenario on its trajectory, for a short run.

    The paper arm starts at rest on a rest-to-rest quintic (e = ev = 0 exactly at the first
    period: where an unguarded surface divides 0 by 0); the other arms on their own moving
    reference, without the initial offset.
    """
    over = [f"duration={duration}", "initial.q0='trajectory'", "initial.v0='trajectory'",
            "initial.q0_offset=0.0"]  # fmt: skip
    if name == "paper":
        over.append(
            'trajectory={type="quintic", q_start=[0.3, 0.7], q_goal=[0.6, 0.2], duration=1.0}'
        )
    return over


def closed_loop(sc: Any, ctrl: Any) -> st.SimResult:
    """The closed loop of ``ctrl`` on ``sc``; asserts finite signals and torques in limits."""
    r = st.simulate(sc, controller=ctrl, feasibility=False)
    for k in ("q", "v", "q_hat", "v_hat", "s", "tau"):
        x = getattr(r, k)
        assert np.isfinite(x).all(), f"{getattr(ctrl, 'name', ctrl)}: {k} is not finite"
    lim = sc.robot.effort_limits
    assert (np.abs(r.tau) <= lim + 1e-9).all(), f"{ctrl.name}: torque beyond the limits"
    return r


def max_error(r: st.SimResult) -> float:
    """max |q - q_des| over the run and the joints [rad]."""
    return float(np.abs(r.q - r.q_des).max())
