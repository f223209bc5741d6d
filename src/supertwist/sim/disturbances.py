"""External disturbance torques ``tau_d(t, q, v)`` acting on the plant."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..params import STR, Param, Spec, num
from ..registry import Registry

__all__ = [
    "DISTURBANCES",
    "ConstantTorque",
    "Disturbance",
    "Friction",
    "SinusoidTorque",
    "SumDisturbance",
    "disturbance_class",
    "disturbance_from_config",
]

DisturbanceFn = Callable[[float, np.ndarray, np.ndarray], np.ndarray]


def _vec(x: Any, n: int, what: str) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    try:
        arr = np.broadcast_to(arr, (n,)).copy()
    except ValueError:
        raise ConfigError(f"{what} must be a number or {n} values, got shape {arr.shape}") from None
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{what} must be finite, got {arr}")
    return arr


#: the registered disturbance terms (``[[disturbances]] type = ...``)
DISTURBANCES: Registry[type[Disturbance]] = Registry("disturbance type")


class Disturbance:
    """Base class: a callable ``(t, q, v) -> tau_d`` [N m] with a TOML form.

    Subclasses registered in :data:`DISTURBANCES` take ``(n, **table)``. A term whose value
    depends on ``t`` only sets :attr:`time_only`; it must then also accept an array of times
    of shape (m, 1) and return (m, n) (the simulator samples it in blocks).
    """

    kind = ""
    #: the keys of its ``[[disturbances]]`` table (besides ``type``)
    spec: Spec = Spec()
    #: the value depends on t only (not on q, v)
    time_only: bool = False

    def __init__(self, n: int) -> None:
        self.n = n

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:  # noqa: D102
        raise NotImplementedError

    def to_config(self) -> dict[str, Any]:
        """The TOML table of this term."""
        raise NotImplementedError


@DISTURBANCES.register("sinusoid", "offset + amplitude sin(frequency t + phase) per joint")
class SinusoidTorque(Disturbance):
    """``offset + amplitude sin(frequency t + phase)`` per joint.

    Args:
        n: number of joints.
        amplitude: [N m].
        frequency: [rad/s].
        phase: [rad].
        offset: [N m].
    """

    time_only = True
    spec = Spec(
        Param("amplitude", num(), "amplitude", "N m", per_joint=True),
        Param("frequency", num(), "angular frequency", "rad/s", per_joint=True),
        Param("phase", num(), "phase", "rad", 0.0, per_joint=True),
        Param("offset", num(), "constant offset", "N m", 0.0, per_joint=True),
    )

    def __init__(
        self, n: int, amplitude: Any, frequency: Any, phase: Any = 0.0, offset: Any = 0.0
    ) -> None:
        super().__init__(n)
        self.amplitude = _vec(amplitude, n, "disturbance amplitude")
        self.frequency = _vec(frequency, n, "disturbance frequency")
        self.phase = _vec(phase, n, "disturbance phase")
        self.offset = _vec(offset, n, "disturbance offset")

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:  # noqa: D102
        return self.offset + self.amplitude * np.sin(self.frequency * t + self.phase)

    def to_config(self) -> dict[str, Any]:  # noqa: D102
        return {
            "type": self.kind,
            "amplitude": self.amplitude.tolist(),
            "frequency": self.frequency.tolist(),
            "phase": self.phase.tolist(),
            "offset": self.offset.tolist(),
        }


@DISTURBANCES.register("constant", "a constant torque per joint")
class ConstantTorque(Disturbance):
    """A constant torque [N m] per joint."""

    time_only = True
    spec = Spec(Param("value", num(), "the torque", "N m", per_joint=True))

    def __init__(self, n: int, value: Any) -> None:
        super().__init__(n)
        self.value = _vec(value, n, "constant disturbance value")

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:  # noqa: D102
        return self.value.copy()

    def to_config(self) -> dict[str, Any]:  # noqa: D102
        return {"type": self.kind, "value": self.value.tolist()}


@DISTURBANCES.register("friction", "viscous + smoothed Coulomb joint friction")
class Friction(Disturbance):
    """Joint friction ``-(viscous v + coulomb tanh(v / v_smooth))``.

    The Coulomb term is smoothed over ``v_smooth`` so the plant stays an ODE that RK4 can
    integrate; with a small ``v_smooth`` it approaches ``coulomb sign(v)``.

    Args:
        n: number of joints.
        viscous: [N m s/rad], >= 0.
        coulomb: [N m], >= 0.
        v_smooth: [rad/s], > 0.
    """

    spec = Spec(
        Param("viscous", num(0), "viscous coefficient", "N m s/rad", 0.0, per_joint=True),
        Param("coulomb", num(0), "Coulomb torque", "N m", 0.0, per_joint=True),
        Param("v_smooth", num(0, open_lo=True), "smoothing velocity of the Coulomb term",
              "rad/s", 1e-3),
    )  # fmt: skip

    def __init__(
        self, n: int, viscous: Any = 0.0, coulomb: Any = 0.0, v_smooth: float = 1e-3
    ) -> None:
        super().__init__(n)
        self.viscous = _vec(viscous, n, "viscous friction")
        self.coulomb = _vec(coulomb, n, "Coulomb friction")
        if np.any(self.viscous < 0) or np.any(self.coulomb < 0):
            raise ConfigError("friction coefficients must be >= 0")
        if not (np.isfinite(v_smooth) and v_smooth > 0):
            raise ConfigError(f"friction v_smooth must be > 0 [rad/s], got {v_smooth}")
        self.v_smooth = float(v_smooth)

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:  # noqa: D102
        return -(self.viscous * v + self.coulomb * np.tanh(v / self.v_smooth))

    def to_config(self) -> dict[str, Any]:  # noqa: D102
        return {
            "type": self.kind,
            "viscous": self.viscous.tolist(),
            "coulomb": self.coulomb.tolist(),
            "v_smooth": self.v_smooth,
        }


class SumDisturbance(Disturbance):
    """The sum of several terms (an empty sum is zero)."""

    kind = "sum"

    def __init__(self, n: int, terms: Sequence[Disturbance]) -> None:
        super().__init__(n)
        self.terms = list(terms)

    @property
    def time_only(self) -> bool:  # type: ignore[override]
        """True when every term depends on time only."""
        return all(bool(getattr(t, "time_only", False)) for t in self.terms)

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:  # noqa: D102
        out = np.zeros(self.n)
        for term in self.terms:
            out = out + term(t, q, v)
        return out

    def to_config(self) -> dict[str, Any]:  # noqa: D102
        return {"terms": [t.to_config() for t in self.terms]}


def disturbance_from_config(terms: Sequence[dict[str, Any]], n: int) -> SumDisturbance:
    """Build the sum of the ``[[disturbances]]`` tables of a scenario."""
    out = []
    for i, cfg in enumerate(terms):
        cls = disturbance_class(cfg, f"disturbances[{i}]")
        cfg = {k: v for k, v in cfg.items() if k != "type"}
        cls.spec.check_table(cfg, f"disturbances[{i}]", n=n)
        missing = [p.name for p in cls.spec if p.required and p.name not in cfg]
        if missing:
            raise ConfigError(f"disturbances[{i}] ({cls.kind}) needs {', '.join(missing)}")
        out.append(cls(n, **cfg))
    return SumDisturbance(n, out)


def disturbance_class(cfg: Any, where: str) -> type[Disturbance]:
    """The registered class of a ``[[disturbances]]`` table's ``type`` (ConfigError if none)."""
    if not isinstance(cfg, Mapping):
        raise ConfigError(f"{where} must be a table, got {cfg!r}")
    kind = cfg.get("type")
    if not STR.accept(kind) or kind not in DISTURBANCES:
        raise ConfigError(f"{where}: unknown type {kind!r}; valid: {DISTURBANCES.names()}")
    return DISTURBANCES.get(str(kind))
