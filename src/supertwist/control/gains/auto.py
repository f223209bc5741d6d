"""Scenario gains given as ``"auto"``: derived from the model when a scenario is built.

``[observer] L``, ``[controller] C`` and ``[surface] beta`` may be ``"auto"`` in a scenario;
:func:`resolve_auto_gains` replaces them by the numbers of
:func:`~supertwist.control.gains.derivation.derive_gains` and
:func:`~supertwist.control.gains.derivation.surface_beta`, taking the uncertainty the design
assumes from the ``[gains]`` and ``[plant]`` tables and the disturbance bounds from the
``[[disturbances]]`` tables (:func:`disturbance_bounds`). The derivation itself is in
:mod:`supertwist.control.gains.derivation`.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ...errors import ConfigError
from ...params import BOOL, TABLE, Param, Spec, integer, num
from .derivation import (
    SAMPLING_TOLERANCE,
    DerivedGains,
    Uncertainty,
    derive_gains,
    largest_period,
    sampling_error,
)

if TYPE_CHECKING:
    from ...robot import Robot

__all__ = [
    "AUTO",
    "AUTO_TABLES",
    "GAINS_KEYS",
    "GAINS_SPEC",
    "AutoContext",
    "design_bounds",
    "disturbance_bounds",
    "needs_auto",
    "resolve_auto_gains",
]

#: the value that asks for a derived gain in a scenario table
AUTO = "auto"

#: the ``[gains]`` table of a scenario: how ``"auto"`` gains are derived
GAINS_SPEC = Spec(
    Param("safety", num(1), "factor on the derived bounds", "", 1.5),
    Param("samples", integer(2), "trajectory samples of the derivation", "", 1000),
    Param("min_bound", num(0, open_lo=True), "floor of the derived bounds", "rad/s^3", 1.0),
    Param("mass_uncertainty", num(0), "relative link-mass uncertainty the design covers "
          "(not set: the [plant] perturbation's)", "", None),
    Param("inertia_uncertainty", num(0), "relative link-inertia uncertainty the design covers "
          "(not set: the [plant] perturbation's)", "", None),
    Param("payload", num(0), "payload mass the design covers (not set: the [plant] "
          "payload's)", "kg", None),
    Param("per_joint_observer", BOOL, "one observer bound L per joint (else the largest)", "",
          False),
    Param("sampling_tolerance", num(0, open_lo=True), "the largest sampling error "
          "1.1 max(C, L) dt^2 the derived gains may have at the control period", "rad",
          SAMPLING_TOLERANCE),
    Param("derived", TABLE, "what the derivation found (written by the build, read back "
          "as a record)", "", None),
    doc="How 'auto' gains are derived: the uncertainty the design covers, its margin.",
)  # fmt: skip
#: keys of the ``[gains]`` table of a scenario
GAINS_KEYS = set(GAINS_SPEC.names)


def disturbance_bounds(
    terms: Sequence[Mapping[str, Any]], n: int, speed: np.ndarray, accel: np.ndarray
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
            samples of the derivation; initial_error: ``max |q0 - qd(0)|`` [rad];
            per_joint_observer: ``[gains] per_joint_observer``; resolution, noise: the
            ``[sensor]`` table's quantum and noise standard deviation [rad] (0 when absent).
    """

    def __init__(self, cfg: Mapping[str, Any], robot: Robot, trajectory: Any, duration: float,
                 q0: np.ndarray, disturbances: Sequence[Mapping[str, Any]]) -> None:  # fmt: skip
        self._args = (cfg, robot, trajectory, duration, disturbances)
        self._bounds: tuple[DerivedGains, dict[str, Any], dict[str, float]] | None = None
        gcfg = _gains_table(cfg)
        self.trajectory, self.duration = trajectory, duration
        self.samples = int(gcfg.get("samples", 1000))
        self.per_joint_observer = bool(gcfg.get("per_joint_observer", False))
        qd0 = trajectory.sample(np.zeros(1))[0][0]  # the desired position at t = 0
        self.initial_error = float(np.abs(np.asarray(q0) - qd0).max())
        sensor = cfg.get("sensor", {})
        self.resolution = float(sensor.get("resolution", 0.0) or 0.0)
        self.noise = float(sensor.get("noise_std", 0.0) or 0.0)

    @property
    def bounds(self) -> tuple[DerivedGains, dict[str, Any], dict[str, float]]:
        """:func:`design_bounds` of the scenario (computed on first use)."""
        if self._bounds is None:
            self._bounds = design_bounds(*self._args)
        return self._bounds

    @property
    def derived(self) -> DerivedGains:
        """The derived gains (L, C per joint, ...)."""
        return self.bounds[0]


def _uncertainty_from_plant(plant: Mapping[str, Any], gains: Mapping[str, Any]) -> dict[str, float]:
    """Default uncertainty magnitudes: what the ``[plant]`` table perturbs, if not given."""

    def spread(x: Any) -> float:
        if x is None:
            return 0.0
        vals = list(x.values()) if isinstance(x, Mapping) else np.atleast_1d(x).tolist()
        return float(max(abs(float(v) - 1.0) for v in vals)) if vals else 0.0

    rel = float(plant.get("relative") or 0.0)
    pay = plant.get("payload") or 0.0
    pay_mass = float(pay[0] if isinstance(pay, list | tuple) else pay)
    return {
        "mass_uncertainty": round(
            float(gains.get("mass_uncertainty", max(spread(plant.get("mass_scale")), rel))), 12
        ),
        "inertia_uncertainty": round(
            float(gains.get("inertia_uncertainty", max(spread(plant.get("inertia_scale")), rel))),
            12,
        ),
        "payload": float(gains.get("payload", pay_mass)),
    }


def design_bounds(
    cfg: Mapping[str, Any],
    robot: Robot,
    trajectory: Any,
    duration: float,
    disturbances: Sequence[Mapping[str, Any]],
) -> tuple[DerivedGains, dict[str, Any], dict[str, float]]:
    """The bounds the design assumes: :func:`derive_gains` with the scenario's uncertainty.

    Returns:
        (the derived gains, the checked ``[gains]`` table without ``derived``, the uncertainty
        magnitudes used). ``extra`` of the gains holds the disturbance bounds.
    """
    gcfg = _gains_table(cfg)
    mags = _uncertainty_from_plant(cfg.get("plant", {}), gcfg)
    samples = int(gcfg.get("samples", 1000))
    n = robot.dof
    ts = np.linspace(0.0, float(duration), samples)
    _, V, A = trajectory.sample(ts)
    tb, rb = disturbance_bounds(disturbances, n, np.abs(V).max(axis=0), np.abs(A).max(axis=0))
    unc = Uncertainty(**mags, torque_bound=tb, torque_rate_bound=rb)
    g = derive_gains(
        robot,
        trajectory,
        duration,
        unc,
        safety=float(gcfg.get("safety", 1.5)),
        samples=samples,
        min_bound=float(gcfg.get("min_bound", 1.0)),
    )
    g.extra = {
        "torque_bound": [float(x) for x in tb],
        "torque_rate_bound": [float(x) for x in rb],
    }
    return g, gcfg, mags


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

    The ``[gains]`` table tunes the derivation (``safety`` = 1.5, ``samples`` = 1000,
    ``min_bound`` = 1 rad/s^3, ``sampling_tolerance`` = 0.01 rad) and may state the
    uncertainty the design assumes (``mass_uncertainty``, ``inertia_uncertainty``,
    ``payload`` [kg]); by default these are the magnitudes of the ``[plant]`` perturbation
    (``max |mass_scale - 1|``, ``relative``, the payload's mass). The disturbance bounds come
    from ``[[disturbances]]``.

    Args:
        cfg: the scenario configuration (not modified).
        robot: the nominal model.
        trajectory: the desired trajectory.
        duration: run length [s].
        q0: initial positions [rad] (their offset from the trajectory sets beta).
        disturbances: the resolved ``[[disturbances]]`` tables.
        control_period: the period the gains are for [s]; given, the gains must be valid at
            it: their :func:`~supertwist.control.gains.derivation.sampling_error` within
            ``sampling_tolerance``.

    Returns:
        A copy of ``cfg`` with numbers in place of ``"auto"`` and ``[gains] derived`` filled.

    Raises:
        ConfigError: the derived gains are not valid at ``control_period`` (the message names
            the largest usable period).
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
    g, gcfg, mags = ctx.bounds
    if _is_auto(cfg.get("surface", {}).get("beta")):
        g.beta = float(out["surface"]["beta"])
    tol = float(gcfg.get("sampling_tolerance", SAMPLING_TOLERANCE))
    if control_period is not None:
        _check_period(out.get("observer", {}), out.get("controller", {}), g,
                      float(control_period), tol, robot)  # fmt: skip
    gcfg.update(
        {"safety": g.safety, "samples": g.samples, "min_bound": float(gcfg.get("min_bound", 1.0)),
         **mags}
    )  # fmt: skip
    gcfg["derived"] = g.to_config()
    out["gains"] = gcfg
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
            "assume less uncertainty ([gains], [plant], [[disturbances]])"
        )


def _gains_table(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of the ``[gains]`` table, checked, without the previous ``derived``."""
    gcfg = dict(GAINS_SPEC.check_table(dict(cfg.get("gains", {})), "gains"))
    gcfg.pop("derived", None)
    return {k: v for k, v in gcfg.items() if v is not None}
