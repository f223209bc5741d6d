"""Baseline controllers to compare the NTSTC with, on the same :class:`Controller` interface.

Each is registered as a named controller (``supertwist compare``); its gains default to
:data:`BASELINE_DEFAULTS`, tuned once on the paper scenario (docs/baselines.md,
benchmarks/tune_baselines.py), and are overridden per controller from the scenario's
``[controller.<name>]`` sub-table (or the ``[controller]`` table itself when the scenario's
``controller_type`` is that baseline), e.g. ``--set controller.smc-sign.K=2``. Every baseline
with an observer uses the scenario's ``[observer]`` (the same velocity source as the NTSTC).

Every law is written in the acceleration channel of the nominal computed torque,

.. code-block:: text

    tau = M0(y) u + C0(y, v) v + G0(y)        (one nominal RNEA call; v = v_hat or the oracle's)

with ``e = y - qd`` and ``ev = v - qd'``; only ``u`` differs between them:

* :class:`ComputedTorquePD`: ``u = qd'' - kd ev - kp e`` (computed torque / inverse dynamics
  control; Spong, Hutchinson & Vidyasagar, *Robot Modeling and Control*, 2006, sec. 9.3). With
  the HOSM observer's ``v_hat`` (``ctc-pd-hosm``) or with the plant's true velocity
  (``ctc-pd-oracle``: an *oracle*, not position-only, an upper bound on what an observer buys).
* :class:`SlidingModeController`: ``u = qd'' - drift(e, ev) - K switch(s)``, the first-order
  sliding-mode law on a surface ``s(e, ev)``: with the linear surface ``s = e + ev / lam``,
  ``switch = sign`` (classical SMC; Utkin 1977, Slotine & Li 1991 ch. 7) or
  ``switch = sat(s / phi)`` (boundary layer; Slotine & Sastry 1983); with the non-singular
  terminal surface ``s = e + (1/beta) sig(ev)^(p/q)`` and ``sign`` (NTSM; Feng, Yu & Man 2002,
  eq. 9, with ``drift = beta (q/p) sig(ev)^(2 - p/q)``).

The super-twisting baselines reuse :class:`~supertwist.control.laws.ntstc.NTSTController` (see
:mod:`supertwist.control.laws.factories`): ``stc-linear`` on the linear surface and ``ntstc-levant``
fed by the model-free :class:`~supertwist.observers.levant.LevantDifferentiator`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, cast

from ...errors import ConfigError
from ...observers import OBSERVERS
from ...params import Param, Spec
from ..computed_torque import BASE_SPEC
from ..registry import controller_spec, register_controller
from ..surfaces import LinearSurface, NonsingularTerminalSurface, Surface
from ..surfaces.linear import SPEC as LINEAR_SPEC
from ..surfaces.nonsingular_terminal import SPEC as NT_SPEC
from .cta import ContinuousTwisting
from .factories import build_observer, controller_table, ntstc_factory
from .ntstc import NTSTController
from .ntstc_paper import PaperNTSTController
from .pd import ComputedTorquePD
from .smc import SlidingModeController

if TYPE_CHECKING:
    from ...observers.base import Observer
    from ...robot import Robot

__all__ = ["BASELINE_DEFAULTS", "BASELINE_SPECS", "ComputedTorquePD", "SlidingModeController"]

_SHARED = ("saturate", "effort_limits")
_PD, _SMC, _NTSTC = ComputedTorquePD.spec, SlidingModeController.spec, NTSTController.spec
_COMP = "compensation"
_LAM = LINEAR_SPEC["lam"]

#: each baseline's keys (its ``[controller.<name>]`` table), with the tuned defaults
#: (docs/baselines.md: grid, criterion, results)
BASELINE_SPECS: dict[str, Spec] = {
    "ctc-pd-hosm": _PD.only("kp", "kd", _COMP, *_SHARED).with_defaults(
        kp=400.0, kd=40.0, compensation=False),
    "ctc-pd-oracle": _PD.only("kp", "kd", *_SHARED).with_defaults(kp=400.0, kd=40.0),
    "smc-sign": Spec(_LAM, *_SMC.only("K", _COMP, *_SHARED).params).with_defaults(
        lam=5.0, K=1.0, compensation=False),
    "smc-sat": Spec(_LAM, *_SMC.only("K", "phi", _COMP, *_SHARED).params).with_defaults(
        lam=10.0, K=5.0, phi=0.001, compensation=False),
    "stc-linear": Spec(_LAM, *_NTSTC.only("C", _COMP, *_SHARED).params).with_defaults(
        lam=5.0, C=5.0, compensation=True),
    "ntsm-sign": Spec(*NT_SPEC.params, *_SMC.only("K", _COMP, *_SHARED).params).with_defaults(
        beta=2.5, p=5, q=3, K=1.0, compensation=False),
    "ntstc-levant": Spec(
        Param("L", _NTSTC["C"].type, "bound of the Levant differentiator's gains (|q'''|)",
              "rad/s^3", 100.0),
        BASE_SPEC[_COMP], *BASE_SPEC.only(*_SHARED).params,
    ).with_defaults(compensation=False),
    "ntstc-accel": BASE_SPEC.only(*_SHARED),
    "ntstc-paper": PaperNTSTController.spec.only("eps", "alpha2", *_SHARED),
    "cta": ContinuousTwisting.spec.only("L", _COMP, *_SHARED).with_defaults(
        L=0.5, compensation=False),
}  # fmt: skip

#: the tuned defaults of each baseline (from :data:`BASELINE_SPECS`, without the shared keys)
BASELINE_DEFAULTS: dict[str, dict[str, Any]] = {
    name: {k: v for k, v in spec.defaults().items() if k not in _SHARED}
    for name, spec in BASELINE_SPECS.items()
}


def _params(config: dict[str, Any], name: str) -> dict[str, Any]:
    """Defaults <- ``[controller.<name>]`` (<- ``[controller]`` when it is the scenario's own).

    ``saturate`` and ``effort_limits`` of the scenario's ``[controller]`` apply to every
    controller unless its own table sets them.
    """
    ctrl = dict(config.get("controller", {}))
    own = ctrl.get(name, {})
    if not isinstance(own, dict):
        raise ConfigError(f"[controller.{name}] must be a table of gains, got {own!r}")
    if config.get("controller_type") == name:
        own = {**controller_table(config), **own}
        own.pop("type", None)
    spec = BASELINE_SPECS[name]
    spec.check_table(own, f"controller.{name}")
    out = {**spec.defaults(), **own}
    for k in _SHARED:
        if k not in own and k in ctrl and not isinstance(ctrl[k], dict):
            out[k] = ctrl[k]
    return out


def _observer(robot: Robot, dt: float, config: dict[str, Any]) -> Observer:
    return build_observer(robot, dt, dict(config.get("observer", {})))


def _shared(p: dict[str, Any]) -> dict[str, Any]:
    return {"saturate": p["saturate"], "effort_limits": p["effort_limits"]}


@register_controller(
    "ctc-pd-hosm", "computed-torque PD, velocity from the HOSM observer",
    spec=BASELINE_SPECS["ctc-pd-hosm"],
)  # fmt: skip
def _ctc_pd_hosm(robot: Robot, dt: float, config: dict[str, Any]) -> ComputedTorquePD:
    p = _params(config, "ctc-pd-hosm")
    return ComputedTorquePD(
        robot, dt, _observer(robot, dt, config), kp=p["kp"], kd=p["kd"],
        compensation=p["compensation"], **_shared(p),
    )  # fmt: skip


@register_controller(
    "ctc-pd-oracle",
    "computed-torque PD with the plant's TRUE velocity (oracle, not position-only)",
    spec=BASELINE_SPECS["ctc-pd-oracle"],
)
def _ctc_pd_oracle(robot: Robot, dt: float, config: dict[str, Any]) -> ComputedTorquePD:
    p = _params(config, "ctc-pd-oracle")
    return ComputedTorquePD(
        robot, dt, None, kp=p["kp"], kd=p["kd"], oracle=True, compensation=False, **_shared(p)
    )


def _smc(robot: Robot, dt: float, config: dict[str, Any], name: str) -> SlidingModeController:
    p = _params(config, name)
    if name == "ntsm-sign":
        surface: Surface = NonsingularTerminalSurface(beta=p["beta"], p=p["p"], q=p["q"])
    else:
        surface = LinearSurface(lam=p["lam"])
    ctrl = SlidingModeController(
        robot, dt, _observer(robot, dt, config), surface=surface, K=p["K"],
        switching="sat" if name == "smc-sat" else "sign", phi=p.get("phi", 0.01),
        compensation=p["compensation"], **_shared(p),
    )  # fmt: skip
    ctrl.name = name
    return ctrl


@register_controller(
    "smc-sign", "first-order SMC, linear surface, sign switching", spec=BASELINE_SPECS["smc-sign"]
)
def _smc_sign(robot: Robot, dt: float, config: dict[str, Any]) -> SlidingModeController:
    return _smc(robot, dt, config, "smc-sign")


@register_controller(
    "smc-sat", "first-order SMC, linear surface, boundary layer (saturation)",
    spec=BASELINE_SPECS["smc-sat"],
)  # fmt: skip
def _smc_sat(robot: Robot, dt: float, config: dict[str, Any]) -> SlidingModeController:
    return _smc(robot, dt, config, "smc-sat")


@register_controller(
    "ntsm-sign", "non-singular terminal SMC with sign switching (Feng 2002)",
    spec=BASELINE_SPECS["ntsm-sign"],
)  # fmt: skip
def _ntsm_sign(robot: Robot, dt: float, config: dict[str, Any]) -> SlidingModeController:
    return _smc(robot, dt, config, "ntsm-sign")


@register_controller(
    "stc-linear", "super-twisting on a linear surface + HOSM observer",
    spec=BASELINE_SPECS["stc-linear"],
)  # fmt: skip
def _stc_linear(robot: Robot, dt: float, config: dict[str, Any]) -> NTSTController:
    """``s = e + ev / lam``, the NTSTC's super-twisting law and compensation otherwise."""
    p = _params(config, "stc-linear")
    ctrl = NTSTController(
        robot, dt, _observer(robot, dt, config), surface=LinearSurface(lam=p["lam"]),
        C=p["C"], compensation=p["compensation"], exponent=0.5, band=0.0,
        discretization=_scenario_ntstc_table(config, p).get("discretization", "explicit"),
        **_shared(p),
    )  # fmt: skip
    ctrl.name = "stc-linear"
    return ctrl


@register_controller(
    "ntstc-levant", "the NTSTC fed by the model-free Levant differentiator (no model injection)",
    spec=BASELINE_SPECS["ntstc-levant"],
)  # fmt: skip
def _ntstc_levant(robot: Robot, dt: float, config: dict[str, Any]) -> NTSTController:
    """The scenario's NTSTC (surface, C, compensation) with the observer swapped for Levant's."""
    p = _params(config, "ntstc-levant")
    levant = OBSERVERS.get("levant").spec  # (the scenario's observer keys Levant's takes)
    own = {k: v for k, v in dict(config.get("observer", {})).items() if k in levant}
    obs = {**own, "type": "levant", "L": p["L"]}
    ctrl_tab = {**_scenario_ntstc_table(config, p), "compensation": p["compensation"]}
    table = {**config, "observer": obs, "controller": ctrl_tab}
    ctrl = cast(NTSTController, ntstc_factory(robot, dt, table))
    ctrl.name = "ntstc-levant"
    return ctrl


def _scenario_ntstc_table(config: dict[str, Any], p: dict[str, Any]) -> dict[str, Any]:
    """The scenario's own NTSTC ``[controller]`` keys (if it runs the NTSTC); saturation from p."""
    top = controller_table(config) if config.get("controller_type", "ntstc") == "ntstc" else {}
    spec = controller_spec("ntstc")
    tab = {k: v for k, v in top.items() if spec is not None and k in spec}
    tab.update(_shared(p))
    return {k: v for k, v in tab.items() if v is not None}


@register_controller(
    "ntstc-accel",
    "the NTSTC law of earlier releases: super-twisting in the acceleration channel (limit cycle)",
    spec=BASELINE_SPECS["ntstc-accel"],
)
def _ntstc_accel(robot: Robot, dt: float, config: dict[str, Any]) -> NTSTController:
    """The scenario's NTSTC with rho = 1/2 and no drift band (kept for the record)."""
    p = _params(config, "ntstc-accel")
    tab = {**_scenario_ntstc_table(config, p), "exponent": 0.5, "band": 0.0}
    ctrl = cast(NTSTController, ntstc_factory(robot, dt, {**config, "controller": tab}))
    ctrl.name = "ntstc-accel"
    return ctrl


@register_controller(
    "ntstc-paper", "the paper's eq. (35): typos fixed, singular factor regularised (eps)",
    spec=BASELINE_SPECS["ntstc-paper"],
)  # fmt: skip
def _ntstc_paper(robot: Robot, dt: float, config: dict[str, Any]) -> PaperNTSTController:
    """The scenario's surface, observer, C and compensation; eps, alpha2 from its sub-table."""
    p = _params(config, "ntstc-paper")
    tab = _scenario_ntstc_table(config, p)
    for key in ("exponent", "band"):
        tab.pop(key, None)
    base = cast(NTSTController, ntstc_factory(robot, dt, {**config, "controller": tab}))
    return PaperNTSTController(
        robot, dt, base.observer, base.surface, k1=base.stc.k1.tolist(),
        k2=base.stc.k2.tolist(), compensation=base.compensation, eps=p["eps"],
        alpha2=p["alpha2"], discretization=base.discretization, **_shared(p),
    )  # fmt: skip


@register_controller(
    "cta", "continuous twisting (Torres-Gonzalez et al. 2017) + HOSM observer, no surface",
    spec=BASELINE_SPECS["cta"],
)  # fmt: skip
def _cta(robot: Robot, dt: float, config: dict[str, Any]) -> ContinuousTwisting:
    p = _params(config, "cta")
    return ContinuousTwisting(
        robot, dt, _observer(robot, dt, config), L=p["L"], compensation=p["compensation"],
        **_shared(p),
    )  # fmt: skip
