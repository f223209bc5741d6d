"""Compiled kernels: each per-joint equation is written once, as a plain Python function.

Two decorators, both leaving the function callable from Python as it is:

* :func:`jitable` marks a scalar helper (a surface's ``s``, an observer's step, the
  super-twisting step): numba compiles it inline into any compiled kernel that calls it.
* :func:`kernel` wraps a function that loops over joints in a :class:`Kernel`, whose ``plain``
  form is the function itself and whose ``compiled`` form is the same source compiled by numba.

:func:`compose` builds a kernel from parts chosen at run time (a controller's period from its
observer's, surface's and law's scalar functions): the builder closes over the parts and the one
resulting function is both the plain form and the source that numba compiles. Plain and compiled
paths therefore always run the same source.

numba compiles with NumPy's error model (a division by zero gives inf or nan, as in NumPy, with
no test per division) and keeps the GIL (releasing it costs about 60 ns a call, and the kernels
run single-threaded: parallel runs use processes).

The compiled path is the default; ``SUPERTWIST_JIT=0`` in the environment, or
:func:`use_compiled` (False), selects the plain one for the components built afterwards (for
debugging, coverage, and the conformance tests that compare the two).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Hashable
from typing import Any, TypeVar

import numba
from numba.extending import register_jitable

from ._kernel_cache import cached_composition, locate

__all__ = [
    "Kernel",
    "compiled_enabled",
    "compose",
    "jitable",
    "jitable_static",
    "kernel",
    "use_compiled",
]

# (SUPERTWIST_FAST is the name of earlier releases)
_ENABLED = os.environ.get("SUPERTWIST_JIT", os.environ.get("SUPERTWIST_FAST", "1")) != "0"

F = TypeVar("F", bound=Callable[..., Any])


def jitable(fn: F) -> F:
    """Mark a scalar function as callable from compiled kernels (it stays a Python function)."""
    return register_jitable(fn)  # type: ignore[no-any-return]


def jitable_static(cls: type, name: str) -> None:
    """Make the static method ``name`` that ``cls`` itself defines :func:`jitable` (if any).

    The component bases call it from ``__init_subclass__``, so that a subclass's scalar kernel
    compiles into the kernels that call it without a decorator of its own. Its location
    (``cls.name``) is recorded, so that a kernel composed from it can be cached on disk.
    """
    k = cls.__dict__.get(name)
    if isinstance(k, staticmethod):
        jitable(k.__func__)
        if "<locals>" not in cls.__qualname__:
            locate(k.__func__, ("attr", cls.__module__, f"{cls.__qualname__}.{name}"))


class Kernel:
    """A numeric function in its two forms: ``plain`` (Python) and ``compiled`` (numba).

    Calling the kernel calls the form in force (see :func:`use_compiled`).

    Args:
        fn: the Python function (numba's nopython subset: scalars, arrays, math; it may call
            :func:`jitable` functions).
        cache: cache the compilation on disk (False for closures, which numba cannot cache).
    """

    def __init__(self, fn: Callable[..., Any], cache: bool = True) -> None:
        self.plain = fn
        self._cache = cache
        self._compiled: Any = None
        self._entries: dict[str, Callable[..., Any]] = {}
        self.__doc__ = fn.__doc__
        self.__name__ = getattr(fn, "__name__", "kernel")

    @property
    def compiled(self) -> Any:
        """The numba dispatcher of the same source (compiled lazily, on first call)."""
        if self._compiled is None:
            self._compiled = numba.njit(cache=self._cache, error_model="numpy")(self.plain)
        return self._compiled

    def pick(self, compiled: bool | None = None) -> Callable[..., Any]:
        """The form in force (``compiled=None``), or the one asked for."""
        use = _ENABLED if compiled is None else compiled
        return self.compiled if use else self.plain  # type: ignore[no-any-return]

    def entry(self, signature: str, compiled: bool | None = None) -> Callable[..., Any]:
        """The form in force; compiled, its entry point for ``signature``.

        The entry point skips numba's per-call type dispatch (about 0.2 us a call) and does not
        check the argument types: the caller must pass exactly ``signature``'s types (use
        ``float64[:]`` for arrays the caller does not own).

        Args:
            signature: numba signature, e.g. ``"(float64[:, ::1], float64[:])"``.
            compiled: force the compiled (True) or plain (False) form.
        """
        use = _ENABLED if compiled is None else compiled
        if not use:
            return self.plain
        ent = self._entries.get(signature)
        if ent is None:
            ent = self._entries[signature] = self.compiled.compile(signature)
        return ent

    def __call__(self, *args: Any) -> Any:
        return self.pick()(*args)

    def __repr__(self) -> str:
        return f"Kernel({self.__name__})"


def kernel(fn: Callable[..., Any]) -> Kernel:
    """Decorator: the function as a :class:`Kernel` (plain and compiled forms of one source)."""
    return Kernel(fn)


def compiled_enabled() -> bool:
    """True when components built from now on use the compiled kernels (the default)."""
    return _ENABLED


def use_compiled(enabled: bool) -> bool:
    """Select the compiled (True, the default) or plain (False) kernels for new components.

    Args:
        enabled: the new setting.

    Returns:
        The previous setting.
    """
    global _ENABLED
    old = _ENABLED
    _ENABLED = bool(enabled)
    return old


_COMPOSED: dict[tuple[Hashable, ...], Kernel] = {}


def compose(builder: Callable[..., Callable[..., Any]], *parts: Callable[..., Any]) -> Kernel:
    """The kernel ``builder(*parts)``, built once per (builder, parts) in a process.

    The composed function is written out as a generated module and compiled with numba's
    on-disk cache (:mod:`supertwist._kernel_cache`), so that other processes load it instead of
    compiling it; where that is not possible (a part made on the fly, caching off), it is the
    closure ``builder(*parts)``, compiled in this process.

    Args:
        builder: returns the composed function, which calls the parts.
        parts: :func:`jitable` functions.

    Returns:
        A :class:`Kernel` (compiled on first use).
    """
    key = (builder, *parts)
    k = _COMPOSED.get(key)
    if k is None:
        fn = cached_composition(builder, parts)
        k = Kernel(fn, cache=True) if fn is not None else Kernel(builder(*parts), cache=False)
        _COMPOSED[key] = k
    return k
