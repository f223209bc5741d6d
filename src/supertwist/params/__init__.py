"""Parameters declared once: types, units, ranges, defaults and docs of a component's keys.

Every pluggable component (a surface, an observer, a control law, a trajectory, a disturbance)
and every fixed scenario table (``[robot]``, ``[plant]``, ``[sensor]``, ...) declares its keys
in one :class:`Spec` of :class:`Param` entries. From that declaration, and only from it, come:

* the constructor's validation (:meth:`Spec.bind`, with the messages of :class:`SchemaError`);
* ``to_config`` (:meth:`Spec.config`), so that a TOML round trip rebuilds the component;
* the scenario schema of the component's table (:meth:`Spec.check_table`: a plugin's component
  is validated like a built-in);
* the compiled kernel's constant layout: the named rows :attr:`Spec.rows`, checked when the
  class is defined (:func:`audit_rows`: a kernel that reads a row the spec does not declare, or
  never reads one it declares, is refused there, not at run time);
* the parameter tables of the documentation (:meth:`Spec.markdown`).

A kernel reads its constants by name, ``P[R.beta, j]`` with ``R = SPEC.rows``: ``R`` is a
named tuple of integers, which numba freezes into constants (no cost against a literal index).

Values follow TOML's types: a number is an int or a float (never a bool), a per-joint value is a
number or a list of numbers, ``"auto"`` asks for a derived value where a parameter allows it.
"""

from .layout import audit_rows, bind_args, kernel_names, signature
from .spec import Param, Spec
from .types import (
    ANY,
    AUTO,
    BOOL,
    NO_DEFAULT,
    STR,
    STRING_BOOLEANS,
    TABLE,
    KernelLayoutError,
    SchemaError,
    Type,
    integer,
    list_of,
    literal,
    num,
    odd_integer,
    plain,
)

__all__ = [
    "ANY",
    "AUTO",
    "BOOL",
    "NO_DEFAULT",
    "STR",
    "STRING_BOOLEANS",
    "TABLE",
    "KernelLayoutError",
    "Param",
    "SchemaError",
    "Spec",
    "Type",
    "audit_rows",
    "bind_args",
    "integer",
    "kernel_names",
    "list_of",
    "literal",
    "num",
    "odd_integer",
    "plain",
    "signature",
]
