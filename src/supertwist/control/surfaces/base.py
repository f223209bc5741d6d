"""The sliding-surface interface: ``s(e, ev)``, its slope ``ds/dev`` and the drift term.

A surface is a sliding variable ``s`` of the position error ``e = y - qd`` and the velocity
error ``ev = v_hat - qd'`` per joint, with its slope ``ds/dev >= 0`` and a drift term such that
under the computed-torque acceleration ``u = qd'' - drift + v``,

.. code-block:: text

    s' = (ds/dev) (v + delta)

(``drift`` cancels the rest of ``s'``): a law ``v`` acts on ``s`` through the slope.

A surface is written once, as the scalar :meth:`Surface.kernel` of one joint, which the
controllers compile into their period; the array methods :meth:`Surface.value`,
:meth:`Surface.slope` and :meth:`Surface.drift` evaluate the same kernel.

Its parameters are declared once, in :attr:`Surface.spec` (:class:`~supertwist.params.Spec`):
the constructor, ``to_config``, the scenario schema of ``[surface]`` and the kernel's named
constant rows all come from it. A surface may hold state (an integral surface's integral):
it names its rows in :attr:`Surface.state` and advances them in :meth:`Surface.advance`.
"""

from __future__ import annotations

import inspect
from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import Any, ClassVar

import numpy as np

from ..._jit import Kernel, compose, jitable, jitable_static
from ..._kernel_cache import locate
from ..._math import param_matrix
from ...errors import ConfigError
from ...params import STR, KernelLayoutError, Spec, audit_rows, bind_args, signature
from ...registry import Registry

__all__ = ["SURFACES", "Surface", "surface_from_config"]

#: the sample points (e, ev) of the kernel audit at class definition: both zeros among them
_AUDIT = [(e, ev) for e in (0.0, 0.3, -0.2) for ev in (0.0, 0.5, -1e-3)]


class Surface(ABC):
    """A sliding variable ``s(e, ev)`` with its slope and non-singular drift term.

    A subclass declares :attr:`spec` (its parameters; the constructor takes them, as keywords or
    in order, and sets them as attributes), and the static, scalar :meth:`kernel` (numba's
    nopython subset; the base class makes it compilable) that reads its constants by name
    (``P[R.beta, j]`` with ``R = spec.rows``). Optionally: :meth:`validate` (conditions
    between parameters), :meth:`row_values` (rows derived from the parameters), and state
    (:attr:`state`, :meth:`advance`). Register the class in :data:`SURFACES` to use it from
    TOML (``[surface] type = "name"``) and the command line.

    The kernel's rows are checked when the class is defined: it must read each declared row and
    no other (:func:`~supertwist.params.audit_rows`).
    """

    #: the registered name (set by ``SURFACES.register``)
    kind: ClassVar[str] = ""
    #: the parameters (and the kernel's constant rows)
    spec: ClassVar[Spec] = Spec()
    #: names of the state rows (none: the surface is a function of (e, ev) alone)
    state: ClassVar[tuple[str, ...]] = ()

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        jitable_static(cls, "kernel")
        jitable_static(cls, "advance")
        cls.__signature__ = signature(cls.spec)  # type: ignore[attr-defined]
        if not inspect.isabstract(cls) and ("kernel" in cls.__dict__ or "spec" in cls.__dict__):
            _audit(cls)

    def __init__(self, *args: Any, **kw: Any) -> None:
        for name, value in bind_args(self.spec, args, kw, f"surface {self.kind!r}").items():
            setattr(self, name, value)
        self.validate()

    def validate(self) -> None:  # noqa: B027 (an optional hook)
        """Check the conditions between parameters (raise ConfigError); none by default."""

    @staticmethod
    @abstractmethod
    def kernel(e: float, ev: float, P: np.ndarray, j: int) -> tuple[float, float, float]:
        """(s, ds/dev, drift) of joint ``j``; ``P[:, j]`` are its constants (rows by name).

        A surface with :attr:`state` takes it as a fifth argument: ``kernel(e, ev, P, j, S)``
        (read only; :meth:`advance` changes it).

        Args:
            e: position error [rad].
            ev: velocity error [rad/s].
            P: the constants (m, n), rows :attr:`spec` ``.rows``.
            j: the joint.

        Returns:
            s, ds/dev, drift [rad/s^2].
        """

    @staticmethod
    def advance(e: float, ev: float, P: np.ndarray, j: int, S: np.ndarray, h: float) -> None:
        """Advance joint j's state rows of ``S`` over ``h`` [s] at (e, ev), before the kernel.

        ``h`` is the time since the last period; 0 at the first period after a reset, where a
        surface may initialise its state (e.g. so that s = 0). Only for surfaces with state.
        """
        return None

    def row_values(self) -> dict[str, Any]:
        """The value of each constant row (a number or n values); by default the parameters."""
        return {r: getattr(self, r) for r in self.spec.row_names}

    def params(self) -> tuple[Any, ...]:
        """The constants in the kernel's row order."""
        vals = self.row_values()
        return tuple(vals[r] for r in self.spec.row_names)

    def param_matrix(self, n: int) -> np.ndarray:
        """The constants as a C-contiguous float64 matrix (m, n), one column per joint."""
        return param_matrix(self.params(), n)

    def to_config(self) -> dict[str, Any]:
        """The TOML table that rebuilds this surface."""
        return {"type": self.kind, **self.spec.config(self)}

    def kernel_function(self) -> Callable[..., Any]:
        """The scalar kernel the controllers compose: ``(e, ev, P, j, S) -> (s, ds, drift)``."""
        return with_state(type(self))

    def advance_function(self) -> Callable[..., Any]:
        """The scalar state update the controllers compose (a no-op without state)."""
        return type(self).advance if self.state else no_advance

    def evaluate(self, e: Any, ev: Any, S: Any = None) -> np.ndarray:
        """(s, ds/dev, drift) of every joint, rows of a (3, n) array (``S``: the state rows)."""
        e = np.ascontiguousarray(e, dtype=np.float64).reshape(-1)
        ev = np.ascontiguousarray(ev, dtype=np.float64).reshape(-1)
        if e.shape != ev.shape:
            raise ConfigError(f"e and ev must have the same shape, got {e.shape} and {ev.shape}")
        S = self.initial_state(e.size) if S is None else np.ascontiguousarray(S, dtype=float)
        out = np.empty((3, e.size))
        _evaluator(self.kernel_function())(e, ev, self.param_matrix(e.size), S, out)
        return out

    def initial_state(self, n: int) -> np.ndarray:
        """The state rows after a reset: zeros, (max(1, rows), n)."""
        return np.zeros((max(1, len(self.state)), n))

    def value(self, e: Any, ev: Any) -> np.ndarray:
        """Sliding variable s [rad]."""
        return self.evaluate(e, ev)[0]

    def slope(self, e: Any, ev: Any) -> np.ndarray:
        """ds/dev [s], the gain through which the law acts on s."""
        return self.evaluate(e, ev)[1]

    def drift(self, e: Any, ev: Any) -> np.ndarray:
        """The term subtracted from qd'' so that ``s' = (ds/dev) (v + delta)`` [rad/s^2]."""
        return self.evaluate(e, ev)[2]

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.to_config().items() if k != "type")
        return f"{type(self).__name__}({args})"


_STATEFUL: dict[type, Callable[..., Any]] = {}


@jitable
def no_advance(e: float, ev: float, P: np.ndarray, j: int, S: np.ndarray, h: float) -> None:
    """The state update of a surface without state."""


def with_state(cls: type[Surface]) -> Callable[..., Any]:
    """The kernel of ``cls`` as ``(e, ev, P, j, S) -> (s, ds, drift)``, made once per class.

    A surface without state declares ``kernel(e, ev, P, j)``; the controllers call every
    surface with its state, so its kernel is wrapped (compiled inline: no cost).
    """
    if cls.state:
        return cls.kernel
    fn = _STATEFUL.get(cls)
    if fn is None:
        k = cls.kernel

        def kernel(e: float, ev: float, P: np.ndarray, j: int, S: np.ndarray) -> Any:
            return k(e, ev, P, j)

        fn = _STATEFUL[cls] = jitable(kernel)
        if "<locals>" not in cls.__qualname__:  # (so that a composition can be cached)
            locate(fn, ("call", __name__, "with_state", ("attr", cls.__module__, cls.__qualname__)))
    return fn


def _audit(cls: type[Surface]) -> None:
    """The class's kernel reads exactly its declared rows and state (KernelLayoutError)."""
    rows = cls.spec.row_names
    who = f"surface {cls.__name__}"
    S = np.zeros((max(1, len(cls.state)), 1))
    kern = with_state(cls)
    nstate = len(cls.state)

    def call(P: Any, i: int) -> None:
        e, ev = (np.float64(x) for x in _AUDIT[i % len(_AUDIT)])
        try:
            if nstate:
                cls.advance(e, ev, P, 0, S, 1e-3 if i >= len(_AUDIT) else 0.0)
            kern(e, ev, P, 0, S)
        except IndexError:
            raise KernelLayoutError(
                f"{who}: its kernel reads a state row beyond its declared state {cls.state}"
            ) from None

    audit_rows(who, rows, call, 2 * len(_AUDIT), probe=_probe_values(cls))


def _probe_values(cls: type[Surface]) -> list[float] | None:
    """The row values of a default instance (first joint), or None when there is none."""
    try:
        vals = cls().row_values()
        return [float(np.ravel(vals[r])[0]) for r in cls.spec.row_names]
    except (ConfigError, TypeError, KeyError, ValueError):
        return None


def _build_evaluate(surf: Any) -> Any:
    def evaluate(
        e: np.ndarray, ev: np.ndarray, P: np.ndarray, S: np.ndarray, out: np.ndarray
    ) -> None:
        for j in range(e.shape[0]):
            s, ds, drift = surf(e[j], ev[j], P, j, S)
            out[0, j] = s
            out[1, j] = ds
            out[2, j] = drift

    return evaluate


def _evaluator(fn: Any) -> Kernel:
    return compose(_build_evaluate, fn)


#: the registered surfaces (``[surface] type = ...``)
SURFACES: Registry[type[Surface]] = Registry("surface type")

#: the type of a ``[surface]`` table's ``type`` key
TYPE_KEY = {"type": STR}


def surface_from_config(cfg: dict[str, Any]) -> Surface:
    """Build a surface from its TOML table (``type`` plus its parameters)."""
    cfg = dict(cfg)
    kind = cfg.pop("type", "nonsingular-terminal")
    cls = SURFACES.get(kind)
    cls.spec.check_table(cfg, "surface")
    return cls(**cfg)
