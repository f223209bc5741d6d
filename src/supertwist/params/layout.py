"""A component's kernel against its spec: the rows it reads, the constructor a spec gives."""

from __future__ import annotations

import inspect
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from ..errors import ConfigError
from .spec import Spec
from .types import KernelLayoutError

__all__ = ["audit_rows", "bind_args", "kernel_names", "signature"]


# ---------------------------------------------------------------------------- kernel audit
class _RowProbe:
    """A stand-in for a constant matrix that records the rows a plain kernel reads."""

    def __init__(self, values: Sequence[float], ncols: int) -> None:
        self.values = list(values)
        self.shape = (len(self.values), ncols)
        self.reads: set[int] = set()

    def __getitem__(self, idx: Any) -> float:
        r = idx[0] if isinstance(idx, tuple) else idx
        if isinstance(r, bool) or not isinstance(r, int | np.integer):
            raise KernelLayoutError(f"reads a constant row by {r!r}, not by an integer index")
        r = int(r)
        if not 0 <= r < len(self.values):
            raise KernelLayoutError(f"reads constant row {r}, beyond the {len(self.values)}")
        self.reads.add(r)
        return np.float64(self.values[r])


def audit_rows(
    who: str,
    row_names: Sequence[str],
    call: Callable[[Any, int], Any],
    samples: int,
    probe: Sequence[float] | None = None,
    optional: Iterable[str] = (),
) -> None:
    """Check that a kernel reads exactly the constant rows its spec declares.

    Runs the kernel's plain (Python) form ``call(P, i)`` on ``samples`` sample inputs (the
    caller maps ``i`` to inputs, as NumPy float64 scalars) with a probe ``P`` that records the
    rows read. Arithmetic follows NumPy's error model, as the compiled kernels do (a division
    by zero gives inf or nan, not an exception): the audit is about the layout, the
    conformance tests are about the values.

    Args:
        who: the component, for the message.
        row_names: the declared rows.
        call: ``call(P, i)`` runs the kernel on sample i with the constant matrix P.
        samples: how many samples.
        probe: the value each row reads as (default 0.5: finite, non-zero); pass the values of
            a default instance where there is one.
        optional: rows that only some inputs read (not required to be read).

    Raises:
        KernelLayoutError: a row read that is not declared, or a declared row never read.
    """
    names = list(row_names)
    values = list(probe) if probe is not None else [0.5] * len(names)
    P = _RowProbe(values, 1)
    for i in range(samples):
        try:
            with np.errstate(all="ignore"):
                call(P, i)
        except AttributeError as exc:
            if "'Rows' object has no attribute" not in str(exc):
                raise
            row = str(exc).rsplit(" ", 1)[-1]
            raise KernelLayoutError(
                f"{who}: its kernel reads the row {row} by name, which its spec does not "
                f"declare (rows {names}): declare it (Spec rows / Param(row=True))"
            ) from None
        except KernelLayoutError as exc:
            raise KernelLayoutError(
                f"{who}: its kernel {exc}; the spec declares the rows {names}: declare the row "
                "it reads (Spec rows / Param(row=True)) or read it by name (P[R.name, j])"
            ) from None
    unread = [n for i, n in enumerate(names) if i not in P.reads and n not in set(optional)]
    if unread:
        raise KernelLayoutError(
            f"{who}: its spec declares the rows {unread} that its kernel never reads; drop them "
            "from the spec's rows or read them (P[R.name, j])"
        )


# ---------------------------------------------------------------------------- constructors
def signature(spec: Spec, leading: Sequence[str] = ()) -> inspect.Signature:
    """The constructor signature a spec gives: ``leading`` positional names, then the params."""
    pos = inspect.Parameter.POSITIONAL_OR_KEYWORD
    empty = inspect.Parameter.empty
    return inspect.Signature(
        [inspect.Parameter(name, pos) for name in leading]
        + [inspect.Parameter(p.name, pos, default=empty if p.required else p.default)
           for p in spec]
    )  # fmt: skip


def bind_args(
    spec: Spec, args: Sequence[Any], kw: Mapping[str, Any], where: str, n: int | None = None
) -> dict[str, Any]:
    """A constructor's values: positional ``args`` in the spec's order, then ``kw``, checked.

    Raises:
        ConfigError: too many positional values, a value given twice, an unknown keyword
            (naming the valid ones), a missing or ill-typed value.
    """
    names = spec.names
    if len(args) > len(names):
        raise ConfigError(
            f"{where} takes {len(names)} parameters ({', '.join(names)}), "
            f"got {len(args)} positional values"
        )
    values = dict(kw)
    for name, value in zip(names, args, strict=False):
        if name in values:
            raise ConfigError(f"{where}: {name} given twice")
        values[name] = value
    return spec.bind(values, where, n)


def kernel_names(cls: type, prefix: str) -> list[str]:
    """The static methods of ``cls`` named ``prefix`` or ``prefix_*`` (a kernel's variants)."""
    out = []
    for name in dir(cls):
        if name == prefix or name.startswith(prefix + "_"):
            for base in cls.__mro__:
                if name in base.__dict__:
                    if isinstance(base.__dict__[name], staticmethod):
                        out.append(name)
                    break
    return sorted(out)
