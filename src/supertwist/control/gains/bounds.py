"""Bounds of the lumped disturbance over the box, along the trajectory and the start blends.

A *phase* is one reference the controller tracks, sampled: the trajectory over the run, or,
when the controller blends its reference from the measured start (:mod:`..reference`), the
blended reference over the blend from each corner of the declared start offset. Each phase
gives, per sample and joint, the exact worst case of ``|d|`` and ``|d'|`` over the box
(:func:`.box.envelope`) plus the disturbance bounds; :func:`worst_over_phases` takes the
maximum over the phases and records where (phase, time, corner) it is attained.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ...errors import ConfigError
from ..reference import BlendedReference
from .box import Column, corner, envelope, sample_columns

if TYPE_CHECKING:
    from ...robot import Robot

__all__ = ["OFFSET_CORNERS", "Phase", "offset_corners", "phase_bounds", "worst_over_phases"]

#: how the start offset's corners are taken: the four sign patterns, or all 2^n
OFFSET_CORNERS = ("patterns", "all")


@dataclass
class Phase:
    """The bounds along one reference.

    Attributes:
        label: ``"trajectory"`` or ``"blend"``.
        offset: the start offset of a blend [rad] (None on the trajectory).
        ts: the sample times [s] (N,).
        d: worst ``|d|`` over the box per sample and joint [rad/s^2] (N, n).
        d_dot: worst ``|d'|`` [rad/s^3] (N, n).
        growth: ``lambda_max(M0^-1 dM)`` of the heaviest plant per sample (N,).
        minv: ``M0^-1`` per sample (N, n, n).
        D, dD: the column effects and their time derivatives (N, C, n).
        up_d, up_dd: which side attains each envelope (N, n).
        rate_cols: the columns counted in ``d_dot`` (indices into the columns).
    """

    label: str
    offset: np.ndarray | None
    ts: np.ndarray
    d: np.ndarray
    d_dot: np.ndarray
    growth: np.ndarray
    minv: np.ndarray
    D: np.ndarray
    dD: np.ndarray
    up_d: np.ndarray
    up_dd: np.ndarray
    rate_cols: list[int]


def phase_bounds(
    robot: Robot, cols: list[Column], sample: Any, ts: np.ndarray, *, v_smooth: float,
    tau_max: np.ndarray, rate_max: np.ndarray, friction_rate: bool, label: str = "trajectory",
    offset: np.ndarray | None = None,
) -> Phase:  # fmt: skip
    """The worst case over the box along ``sample(ts) -> (Q, V, A)`` (module docstring).

    ``|d|`` counts every column and the disturbance bound ``sum_k |M0^-1|_jk tau_max_k``;
    ``|d'|`` the model columns (and the friction columns when ``friction_rate``), the
    disturbance's ``sum_k |d/dt M0^-1|_jk tau_max_k + |M0^-1|_jk rate_max_k``. Derivatives are
    central differences along the samples.
    """
    Q, V, A = (np.ascontiguousarray(x, dtype=float) for x in sample(ts))
    D, minv, growth, _ = sample_columns(robot, cols, Q, V, A, v_smooth)
    h = float(ts[1] - ts[0])
    dD = np.gradient(D, h, axis=0)
    dminv = np.gradient(minv, h, axis=0)
    absM = np.abs(minv)
    d, up_d = envelope(D, cols)
    d = d + absM @ tau_max
    rate = [i for i, c in enumerate(cols) if c.model is not None or friction_rate]
    dd, up_dd = envelope(dD[:, rate], [cols[i] for i in rate])
    dd = dd + np.abs(dminv) @ tau_max + absM @ rate_max
    return Phase(label, offset, ts, d, dd, growth, minv, D, dD, up_d, up_dd, rate)


def offset_corners(offset: np.ndarray, how: str = "patterns") -> list[np.ndarray]:
    """The start offsets whose blends are bounded: corners of ``[-offset, offset]``.

    ``"patterns"``: ``+o``, ``-o`` and the two alternating ones (``+o_1, -o_2, +o_3, ...`` and
    its negative); ``"all"``: every one of the ``2^n`` corners. Duplicates are dropped.

    Raises:
        ConfigError: an unknown ``how``.
    """
    if how not in OFFSET_CORNERS:
        raise ConfigError(
            f"gains.offset_corners must be one of {list(OFFSET_CORNERS)}, got {how!r}"
        )
    o = np.abs(np.asarray(offset, dtype=float))
    n = o.shape[0]
    if how == "all":
        signs = [np.array(s, dtype=float) for s in itertools.product((1.0, -1.0), repeat=n)]
    else:
        alt = np.array([1.0 if j % 2 == 0 else -1.0 for j in range(n)])
        signs = [np.ones(n), -np.ones(n), alt, -alt]
    out: list[np.ndarray] = []
    for s in signs:
        c = s * o
        if not any(np.array_equal(c, x) for x in out):
            out.append(c)
    return out


def blend_phases(
    robot: Robot, cols: list[Column], trajectory: Any, offsets: list[np.ndarray], T: float,
    samples: int, span: float | None = None, **kw: Any,
) -> list[Phase]:  # fmt: skip
    """One phase per start offset: the blended reference from ``qd(0) + offset`` over ``T``.

    ``span``: the part of the blend sampled [s] (default all of it; a run shorter than the
    blend samples its own length).
    """
    qd0 = np.asarray(trajectory.sample(np.zeros(1))[0][0], dtype=float)
    ts = np.linspace(0.0, T if span is None else min(float(span), T), max(int(samples), 20))
    out = []
    for o in offsets:
        ref = BlendedReference(trajectory, qd0 + o, T)
        out.append(phase_bounds(robot, cols, ref.sample, ts, label="blend", offset=o, **kw))
    return out


def worst_over_phases(
    phases: list[Phase], cols: list[Column], armature: np.ndarray | None = None
) -> dict[str, Any]:
    """Per joint, the largest ``|d|`` and ``|d'|`` over the phases and where they bind.

    Returns:
        ``{"d_max", "d_dot_max"}`` (n,) and ``"corners"``: for ``"d"`` and ``"d_dot"``, one
        record per joint: the phase, the start offset of a blend, the time [s] and the box's
        corner (:func:`.box.corner`).
    """
    n = phases[0].d.shape[1]
    out: dict[str, Any] = {"d_max": np.zeros(n), "d_dot_max": np.zeros(n),
                           "corners": {"d": [None] * n, "d_dot": [None] * n}}  # fmt: skip
    for key, env, up, eff in (("d", "d", "up_d", "D"), ("d_dot", "d_dot", "up_dd", "dD")):
        for j in range(n):
            best, where = -1.0, None
            for ph in phases:
                k = int(np.argmax(getattr(ph, env)[:, j]))
                val = float(getattr(ph, env)[k, j])
                if val > best:
                    best, where = val, (ph, k)
            if where is None:
                continue
            ph, k = where
            idx = list(range(len(cols))) if key == "d" else ph.rate_cols
            use = [cols[i] for i in idx]
            box = corner(getattr(ph, eff)[k, idx, j], use, bool(getattr(ph, up)[k, j]), n,
                         armature)  # fmt: skip
            out[f"{key}_max"][j] = best
            out["corners"][key][j] = {
                "phase": ph.label, "t": float(ph.ts[k]), "box": box,
                **({} if ph.offset is None else {"offset": [float(x) for x in ph.offset]}),
            }  # fmt: skip
    return out
