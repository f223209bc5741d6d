"""Scenario gains given as ``"auto"``: derived from the model when a scenario is built.

``[observer] L``, ``[controller] C`` and ``[surface] beta`` may be ``"auto"`` in a scenario;
:func:`resolve_auto_gains` replaces them by the numbers of
:func:`~supertwist.control.gains.derivation.derive_gains` and
:func:`~supertwist.control.gains.derivation.surface_beta`, over the box the ``[uncertainty]``
table declares (:mod:`supertwist.control.gains.table`; by default what the ``[plant]`` table
perturbs), with the other disturbances' bounds from the ``[[disturbances]]`` tables
(:func:`disturbance_bounds`); the ``[gains]`` table says how (margin, samples, ...). The
derivation itself is in :mod:`supertwist.control.gains.derivation`.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ...errors import ConfigError
from ...params import BOOL, TABLE, Param, Spec, integer, literal, num
from .bounds import OFFSET_CORNERS
from .derivation import (
    MARGIN,
    SAMPLING_TOLERANCE,
    DerivedGains,
    Uncertainty,
    derive_gains,
    largest_period,
    sampling_error,
)
from .table import check_moved_keys, resolved_table, told_sensor, uncertainty_from_config

if TYPE_CHECKING:
    from ...robot import Robot

__all__ = [
    "AUTO",
    "AUTO_TABLES",
    "GAINS_KEYS",
    "GAINS_SPEC",
    "AutoContext",
    "blend_time",
    "design_bounds",
    "disturbance_bounds",
    "needs_auto",
    "resolve_auto_gains",
]

#: the value that asks for a derived gain in a scenario table
AUTO = "auto"

#: the ``[gains]`` table of a scenario: how ``"auto"`` gains are derived (the box they cover is
#: ``[uncertainty]``, :data:`~supertwist.control.gains.table.UNCERTAINTY_SPEC`)
GAINS_SPEC = Spec(
    Param("margin", num(1), "factor on the bounds the box gives", "", MARGIN),
    Param("samples", integer(2), "trajectory samples of the derivation", "", 1000),
    Param("min_bound", num(0, open_lo=True), "floor of the derived bounds", "rad/s^3", 1.0),
    Param("per_joint_observer", BOOL, "one observer bound L per joint (else the largest)", "",
          False),
    Param("sampling_tolerance", num(0, open_lo=True), "the largest sampling error "
          "1.1 max(C, L) dt^2 the derived gains may have at the control period", "rad",
          SAMPLING_TOLERANCE),
    Param("friction_rate", BOOL, "the bounds C and L also cover the friction's derivative "
          "(its |d| is always covered)", "", False),
    Param("blend_time", num(0), "the reference blend from the measured start that the bounds "
          "follow from the offset's corners (not set: the scenario's blend_time, the "
          "controller's own)", "s", None),
    Param("offset_corners", literal(*OFFSET_CORNERS), "the start offset's corners the blend "
          "is bounded from: the four sign patterns or all 2^n", "", "patterns"),
    Param("derived", TABLE, "what the derivation found (written by the build, read back "
          "as a record)", "", None),
    doc="How 'auto' gains are derived from the [uncertainty] box: the margin, the samples.",
)  # fmt: skip
#: keys of the ``[gains]`` table of a scenario
GAINS_KEYS = set(GAINS_SPEC.names)


def disturbance_bounds(
    terms: Sequence[Mapping[str, Any]],
    n: int,
    speed: np.ndarray,
    accel: np.ndarray,
    friction: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Per-joint bounds on |tau_d| and |tau_d'| from ``[[disturbances]]`` tables.

    ``sinusoid``: ``|offset| + |amplitude|`` and ``|amplitude frequency|``; ``constant``:
    ``|value|`` and 0; ``friction``: ``viscous |v| + coulomb`` and
    ``(viscous + coulomb / v_smooth) |a|`` with the trajectory's peak speed and acceleration.

    Args:
        terms: the resolved disturbance tables (each with ``type``).
        n: number of joints.
        speed: peak |qd'| per joint [rad/s].
        accel: peak |qd''| per joint [rad/s^2].
        friction: count the ``friction`` terms (False: the box's friction columns cover them).

    Returns:
        ``(torque_bound, torque_rate_bound)``, each (n,) [N m], [N m/s].

    Raises:
        ConfigError: a disturbance type whose bound is not known.
    """
    bound = np.zeros(n)
    rate = np.zeros(n)

    def vec(x: Any) -> np.ndarray:
        return np.abs(np.broadcast_to(np.asarray(x, dtype=float), (n,)))

    for i, t in enumerate(terms):
        kind = t.get("type")
        if kind == "sinusoid":
            amp = vec(t.get("amplitude", 0.0))
            bound += vec(t.get("offset", 0.0)) + amp
            rate += amp * vec(t.get("frequency", 0.0))
        elif kind == "constant":
            bound += vec(t.get("value", 0.0))
        elif kind == "friction" and not friction:
            continue
        elif kind == "friction":
            b, c = vec(t.get("viscous", 0.0)), vec(t.get("coulomb", 0.0))
            vs = float(t.get("v_smooth", 1e-3))
            bound += b * speed + c
            rate += (b + c / vs) * accel
        else:
            raise ConfigError(
                f"disturbances[{i}]: no known bound for type {kind!r}, so gains cannot be "
                "derived ('auto'); give [observer] L and [controller] C as numbers"
            )
    return bound, rate


def _is_auto(x: Any) -> bool:
    return isinstance(x, str) and x == AUTO


#: the tables whose components may derive a parameter (``"auto"``)
AUTO_TABLES = ("observer", "surface", "controller")


def needs_auto(cfg: Mapping[str, Any]) -> bool:
    """True when a scenario asks for a derived parameter (``"auto"``) of a component."""
    return any(
        _is_auto(v)
        for table in AUTO_TABLES
        if isinstance(cfg.get(table), Mapping)
        for v in cfg[table].values()
    )


def auto_rule(cfg: Mapping[str, Any], table: str) -> tuple[str, Any]:
    """(the component's name, its ``auto(name, table, ctx)`` rule) for one of AUTO_TABLES."""
    from ...observers.base import OBSERVERS
    from ..registry import CONTROLLERS
    from ..surfaces import SURFACES

    tab = cfg.get(table, {})
    if table == "observer":
        kind = tab.get("type", "hosm")
        return f"observer {kind!r}", getattr(OBSERVERS.get(kind), "auto", None)
    if table == "surface":
        kind = tab.get("type", "nonsingular-terminal")
        return f"surface {kind!r}", getattr(SURFACES.get(kind), "auto", None)
    kind = cfg.get("controller_type", "ntstc")
    return f"controller {kind!r}", getattr(CONTROLLERS.get(kind), "auto", None)


class AutoContext:
    """What a component's ``auto`` rule may read: the design bounds and the scenario.

    Attributes:
        trajectory: the desired trajectory; duration: its length [s]; samples: trajectory
            samples of the derivation; initial_error: the largest start offset the box
            declares, ``max_j [uncertainty] q0_offset`` (by default ``max |q0 - qd(0)|``)
            [rad]; per_joint_observer: ``[gains] per_joint_observer``; resolution, noise: the
            quantum and noise standard deviation the controller is told of, ``[uncertainty]``'s
            else ``[sensor]``'s [rad] (0 when absent).
    """

    def __init__(self, cfg: Mapping[str, Any], robot: Robot, trajectory: Any, duration: float,
                 q0: np.ndarray, disturbances: Sequence[Mapping[str, Any]]) -> None:  # fmt: skip
        self._args = (cfg, robot, trajectory, duration, disturbances, q0)
        self._bounds: tuple[DerivedGains, dict[str, Any], Uncertainty] | None = None
        gcfg = _gains_table(cfg)
        self.trajectory, self.duration = trajectory, duration
        self.samples = int(gcfg.get("samples", 1000))
        self.per_joint_observer = bool(gcfg.get("per_joint_observer", False))
        off = (cfg.get("uncertainty") or {}).get("q0_offset")
        if off is None:
            off = np.asarray(q0) - trajectory.sample(np.zeros(1))[0][0]  # (from qd(0))
        self.initial_error = float(np.abs(np.asarray(off, dtype=float)).max())
        self.noise, self.resolution = told_sensor(cfg)

    @property
    def bounds(self) -> tuple[DerivedGains, dict[str, Any], Uncertainty]:
        """:func:`design_bounds` of the scenario (computed on first use)."""
        if self._bounds is None:
            self._bounds = design_bounds(*self._args)
        return self._bounds

    @property
    def derived(self) -> DerivedGains:
        """The derived gains (L, C per joint, ...)."""
        return self.bounds[0]


def blend_time(cfg: Mapping[str, Any]) -> float:
    """The reference blend the derivation follows [s].

    ``[gains] blend_time`` if given (an experiment: bounds for another blend than the
    controller's), else the scenario's top-level ``blend_time`` (the controller's own blend;
    the scenario builder writes its default in), else 0 (no blend).
    """
    gains = cfg.get("gains") or {}
    if gains.get("blend_time") is not None:
        return float(gains["blend_time"])
    value = cfg.get("blend_time")
    return float(value) if isinstance(value, int | float) and not isinstance(value, bool) else 0.0


def _start_offset(cfg: Mapping[str, Any], trajectory: Any, q0: Any) -> np.ndarray:
    """``|q0 - qd(0)|`` of the scenario (q0 given, or the resolved ``[initial] q0`` list)."""
    qd0 = np.asarray(trajectory.sample(np.zeros(1))[0][0], dtype=float)
    if q0 is None:
        q0 = (cfg.get("initial") or {}).get("q0")
        if not isinstance(q0, list | tuple | np.ndarray):
            return np.zeros_like(qd0)
    return np.abs(np.asarray(q0, dtype=float) - qd0)


def design_bounds(
    cfg: Mapping[str, Any],
    robot: Robot,
    trajectory: Any,
    duration: float,
    disturbances: Sequence[Mapping[str, Any]],
    q0: Any = None,
) -> tuple[DerivedGains, dict[str, Any], Uncertainty]:
    """The bounds the design assumes: :func:`derive_gains` over the scenario's box.

    Args:
        cfg: the scenario configuration (``[uncertainty]``, ``[gains]``, ``[plant]``, ...).
        robot: the nominal robot.
        trajectory: the desired trajectory.
        duration: run length [s].
        disturbances: the resolved ``[[disturbances]]`` tables.
        q0: the start [rad] (its offset is the box's default ``q0_offset``; None: the
            resolved ``[initial] q0``).

    Returns:
        (the derived gains, the checked ``[gains]`` table without ``derived``, the box).
        ``extra`` of the gains holds the disturbance bounds.
    """
    gcfg = _gains_table(cfg)
    samples = int(gcfg.get("samples", 1000))
    n = robot.dof
    ts = np.linspace(0.0, float(duration), samples)
    _, V, A = trajectory.sample(ts)
    tb, rb = disturbance_bounds(disturbances, n, np.abs(V).max(axis=0), np.abs(A).max(axis=0),
                                friction=False)  # fmt: skip
    unc = uncertainty_from_config(cfg, robot, disturbances, tb, rb,
                                  _start_offset(cfg, trajectory, q0))  # fmt: skip
    g = derive_gains(
        robot,
        trajectory,
        duration,
        unc,
        margin=float(gcfg.get("margin", MARGIN)),
        samples=samples,
        min_bound=float(gcfg.get("min_bound", 1.0)),
        friction_rate=bool(gcfg.get("friction_rate", False)),
        blend_time=blend_time(cfg),
        offset_corners=str(gcfg.get("offset_corners", "patterns")),
    )
    g.extra = {
        "torque_bound": [float(x) for x in tb],
        "torque_rate_bound": [float(x) for x in rb],
    }
    return g, gcfg, unc


def resolve_auto_gains(
    cfg: Mapping[str, Any],
    robot: Robot,
    trajectory: Any,
    duration: float,
    q0: np.ndarray,
    disturbances: Sequence[Mapping[str, Any]],
    control_period: float | None = None,
) -> dict[str, Any]:
    """Replace ``"auto"`` in ``[observer] L``, ``[controller] C``, ``[surface] beta`` by numbers.

    The box the gains cover is the ``[uncertainty]`` table (by default what ``[plant]``,
    ``[[disturbances]]`` and the start say of the true plant); the ``[gains]`` table tunes the
    derivation (``margin`` = 1.5, ``samples`` = 1000, ``min_bound`` = 1 rad/s^3,
    ``sampling_tolerance`` = 0.01 rad, ``friction_rate``, ``blend_time``, ``offset_corners``).
    The other disturbances' bounds come from ``[[disturbances]]``.

    Args:
        cfg: the scenario configuration (not modified).
        robot: the nominal model.
        trajectory: the desired trajectory.
        duration: run length [s].
        q0: initial positions [rad] (their offset from the trajectory is the box's default
            start offset, which sets beta and the start blend's bounds).
        disturbances: the resolved ``[[disturbances]]`` tables.
        control_period: the period the gains are for [s]; given, the gains must be valid at
            it: their :func:`~supertwist.control.gains.derivation.sampling_error` within
            ``sampling_tolerance``.

    Returns:
        A copy of ``cfg`` with numbers in place of ``"auto"``, ``[gains] derived`` filled and
        the ``[uncertainty]`` table resolved.

    Raises:
        ConfigError: the derived gains (``L`` or ``C`` ``"auto"``) are not valid at
            ``control_period`` (the message names the largest usable period).
    """
    out = copy.deepcopy(dict(cfg))
    if not needs_auto(out):
        return out
    ctx = AutoContext(out, robot, trajectory, duration, q0, disturbances)
    for table in AUTO_TABLES:
        tab = dict(out.get(table, {}))
        keys = [k for k, v in tab.items() if _is_auto(v)]
        if not keys:
            continue
        who, rule = auto_rule(out, table)
        if rule is None:
            raise ConfigError(f"[{table}] {keys[0]} = 'auto': {who} has no rule to derive it")
        for k in keys:
            tab[k] = rule(k, {x: v for x, v in tab.items() if x not in keys and x != "type"},
                          ctx)  # fmt: skip
        out[table] = tab
    g, gcfg, unc = ctx.bounds
    if _is_auto(cfg.get("surface", {}).get("beta")):
        g.beta = float(out["surface"]["beta"])
    tol = float(gcfg.get("sampling_tolerance", SAMPLING_TOLERANCE))
    derived = _is_auto(cfg.get("observer", {}).get("L")) or _is_auto(
        cfg.get("controller", {}).get("C")
    )  # (hand-set bounds with another key "auto", e.g. a threshold: check-gains reports them)
    if control_period is not None and derived:
        _check_period(out.get("observer", {}), out.get("controller", {}), g,
                      float(control_period), tol, robot)  # fmt: skip
    gcfg.update({"margin": g.margin, "samples": g.samples,
                 "min_bound": float(gcfg.get("min_bound", 1.0))})  # fmt: skip
    gcfg["derived"] = g.to_config()
    out["gains"] = gcfg
    out["uncertainty"] = resolved_table(unc, cfg)
    return out


def _check_period(
    obs: Mapping[str, Any],
    ctrl: Mapping[str, Any],
    g: DerivedGains,
    h: float,
    tol: float,
    robot: Robot,
) -> None:
    """Record the sampling error of the gains at period h in ``g``; ConfigError beyond ``tol``.

    The gains are those the tables now give (``"auto"`` already replaced): ``C``, or ``k2 /
    1.1`` when the law's gains are explicit (the derived C when neither is there), and the
    observer's ``L``, or its default when the table has none.
    """
    from ..laws.factories import DEFAULT_L

    n = robot.dof
    C = ctrl.get("C")
    if C is None and ctrl.get("k2") is not None:
        C = np.asarray(ctrl["k2"], dtype=float) / 1.1  # (k2 = 1.1 C)
    C = np.broadcast_to(np.asarray(g.C if C is None else C, dtype=float), (n,))
    L = np.broadcast_to(np.asarray(obs.get("L", DEFAULT_L), dtype=float), (n,))
    err = sampling_error(C, L, h)
    h_max = largest_period(C, L, tol)
    g.extra.update(
        {"sampling_error": [float(x) for x in err], "largest_period": h_max, "period": h}
    )
    if float(err.max()) > tol:
        j = int(np.argmax(err))
        raise ConfigError(
            f"the derived gains are not valid at control_period = {h:g} s: the sampling error "
            f"1.1 max(C, L) dt^2 reaches {err[j]:.3g} rad on {robot.joint_names[j]} (C = "
            f"{C[j]:.4g}, L = {L[j]:.4g} rad/s^3), beyond [gains] sampling_tolerance = {tol:g} "
            f"rad. The largest usable period is {h_max:.3g} s: shorten control_period, or "
            "assume less uncertainty ([uncertainty], [[disturbances]])"
        )


def _gains_table(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of the ``[gains]`` table, checked, without the previous ``derived``."""
    check_moved_keys(cfg.get("gains"))
    gcfg = dict(GAINS_SPEC.check_table(dict(cfg.get("gains", {})), "gains"))
    gcfg.pop("derived", None)
    return {k: v for k, v in gcfg.items() if v is not None}
