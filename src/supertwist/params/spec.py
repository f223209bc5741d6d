"""A parameter (:class:`Param`) and the declaration of a component's parameters (:class:`Spec`)."""

from __future__ import annotations

import dataclasses
from collections import namedtuple
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..errors import ConfigError
from .types import AUTO, NO_DEFAULT, SchemaError, Type, list_of, literal, plain

__all__ = ["Param", "Spec"]


# ---------------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class Param:
    """One parameter: its name, type, unit, default and one line of documentation.

    Attributes:
        name: the key (a TOML key and the constructor's keyword).
        type: what a value must be (one joint's value when ``per_joint``).
        doc: one line: what it is.
        unit: SI unit (``"rad/s^3"``), empty for a pure number.
        default: the value when absent (:data:`NO_DEFAULT`: it must be given; ``None``: absent
            means "not set").
        per_joint: a number for every joint, or a list with one per joint.
        auto: ``"auto"`` asks for a derived value (the component's ``auto`` rule).
        row: the kernel reads it as a constant row of the same name (see :class:`Spec`).
    """

    name: str
    type: Type
    doc: str
    unit: str = ""
    default: Any = NO_DEFAULT
    per_joint: bool = False
    auto: bool = False
    row: bool = False

    @property
    def required(self) -> bool:
        """True when the parameter has no default."""
        return self.default is NO_DEFAULT

    @property
    def accepts(self) -> Type:
        """The full type: per joint a number or a list, ``"auto"`` where allowed."""
        t = self.type
        if self.per_joint:
            t = t | list_of(self.type)
        if self.auto:
            t = t | literal(AUTO)
        if self.default is None:
            t = t | Type("absent", lambda v: v is None)
        return t

    def check(self, value: Any, where: str, n: int | None = None) -> Any:
        """``value`` (as TOML values) if it has the right type, else a :class:`SchemaError`.

        Args:
            value: the value.
            where: the dotted key for the message.
            n: the number of joints, to check a per-joint list's length (None: not checked).
        """
        v = plain(value)
        t = self.accepts
        if not t.accept(v):
            unit = f" [{self.unit}]" if self.unit else ""
            raise SchemaError(where, t.expected + unit, value)
        if n is not None and self.per_joint and isinstance(v, list) and len(v) != n:
            raise ConfigError(f"{where} has {len(v)} values; the robot has {n} joints")
        return v

    def type_text(self) -> str:
        """The accepted type in words (for the docs; "not set" is the default column's)."""
        t = self.type | list_of(self.type) if self.per_joint else self.type
        return (t | literal(AUTO)).expected if self.auto else t.expected

    def default_text(self) -> str:
        """The default for the docs."""
        if self.required:
            return "required"
        if self.default is None:
            return "not set"
        d = self.default
        return repr(d) if isinstance(d, str) else ("true" if d is True else "false" if d is False
                                                   else str(d))  # fmt: skip


class Spec:
    """The declared parameters of a component or a table, and its kernel's constant rows.

    Args:
        params: the parameters, in the constructor's order.
        rows: the names of the constant rows the kernel reads, in order: by default the
            parameters declared with ``row=True``; a component whose rows are derived from its
            parameters (``p / q`` from ``p`` and ``q``) names them here and computes them in its
            ``row_values``.
        doc: what the table is (one line, for the docs).
    """

    def __init__(self, *params: Param, rows: Sequence[str] | None = None, doc: str = "") -> None:
        names = [p.name for p in params]
        dup = sorted({x for x in names if names.count(x) > 1})
        if dup:
            raise ConfigError(f"parameters declared twice: {dup}")
        self.params: tuple[Param, ...] = tuple(params)
        self.row_names: tuple[str, ...] = (
            tuple(rows) if rows is not None else tuple(p.name for p in params if p.row)
        )
        self.doc = doc
        self._by_name = {p.name: p for p in params}

    def __repr__(self) -> str:
        return f"Spec({', '.join(self.names)}; rows {list(self.row_names)})"

    def extend(self, *params: Param, rows: Sequence[str] | None = None, doc: str = "") -> Spec:
        """This spec with ``params`` added or replaced (a subclass's own).

        The rows are ``rows`` if given, else this spec's rows and the new ``row=True`` ones.
        """
        own = {p.name: p for p in params}
        kept = [own.pop(p.name, p) for p in self.params]
        if rows is None:
            rows = [*self.row_names, *(p.name for p in params if p.row and p.name not in
                                        self.row_names)]  # fmt: skip
        return Spec(*kept, *own.values(), rows=rows, doc=doc or self.doc)

    def with_defaults(self, **defaults: Any) -> Spec:
        """This spec with other defaults (a tuned variant of a component)."""
        unknown = sorted(set(defaults) - set(self.names))
        if unknown:
            raise ConfigError(f"no parameters {unknown} to give defaults to; valid: {self.names}")
        return Spec(
            *(dataclasses.replace(p, default=defaults[p.name]) if p.name in defaults else p
              for p in self.params),
            rows=self.row_names, doc=self.doc,
        )  # fmt: skip

    def only(self, *names: str) -> Spec:
        """This spec with only the parameters ``names`` (in this spec's order)."""
        return self.without(*(n for n in self.names if n not in names))

    def without(self, *names: str) -> Spec:
        """This spec without the parameters ``names``."""
        return Spec(
            *(p for p in self.params if p.name not in names),
            rows=[r for r in self.row_names if r not in names],
            doc=self.doc,
        )

    # ------------------------------------------------------------------ access
    @property
    def names(self) -> list[str]:
        """The parameter names, in order."""
        return [p.name for p in self.params]

    @property
    def rows(self) -> Any:
        """The kernel's row indices by name: ``R = spec.rows`` then ``P[R.beta, j]``."""
        return _rows_tuple(self.row_names)

    def __getitem__(self, name: str) -> Param:
        return self._by_name[name]

    def __contains__(self, name: object) -> bool:
        return name in self._by_name

    def __iter__(self) -> Iterator[Param]:
        return iter(self.params)

    def __len__(self) -> int:
        return len(self.params)

    def defaults(self) -> dict[str, Any]:
        """Each parameter's default (required ones left out)."""
        return {p.name: p.default for p in self.params if not p.required}

    # ------------------------------------------------------------------ checks
    def unknown_keys_error(self, unknown: Sequence[str], where: str, extra: Iterable[str] = ()):
        """The ConfigError of keys the table does not have, listing the valid ones."""
        valid = sorted({*self.names, *extra})
        name = where if where.endswith("]") else f"[{where}]"
        return ConfigError(f"{name} has unknown keys {sorted(unknown)}; valid keys: {valid}")

    def check_table(
        self,
        table: Any,
        where: str,
        *,
        extra: Mapping[str, Type] | None = None,
        n: int | None = None,
    ) -> dict[str, Any]:
        """Check a TOML table: every key known, every value of its type.

        Args:
            table: the table.
            where: its dotted name (``"surface"``, ``"disturbances[1]"``).
            extra: keys the table may also hold (``type``), with their types.
            n: the number of joints (checks per-joint lists' lengths), if known.

        Returns:
            ``table``.

        Raises:
            SchemaError: a value of the wrong type.
            ConfigError: an unknown key (the message lists the valid ones).
        """
        if not isinstance(table, dict):
            raise SchemaError(where, "a table", table)
        extra = dict(extra or {})
        unknown = [k for k in table if k not in self._by_name and k not in extra]
        if unknown:
            raise self.unknown_keys_error(unknown, where, extra)
        for k, v in table.items():
            key = f"{where}.{k}" if where else k
            if k in extra:
                if not extra[k].accept(v):
                    raise SchemaError(key, extra[k].expected, v)
            else:
                self._by_name[k].check(v, key, n)
        return table

    def bind(self, values: Mapping[str, Any], where: str, n: int | None = None) -> dict[str, Any]:
        """The parameters of a constructor call: each checked, the defaults filled in.

        Args:
            values: keyword -> value (NumPy arrays and tuples are taken as lists).
            where: who is built, for the messages (``"surface 'linear'"``).
            n: the number of joints, if known.

        Raises:
            ConfigError: an unknown keyword (listing the valid ones), a missing required
                parameter, or a value of the wrong type (:class:`SchemaError`).
        """
        unknown = [k for k in values if k not in self._by_name]
        if unknown:
            raise ConfigError(
                f"{where} has no parameter {', '.join(repr(k) for k in sorted(unknown))}; "
                f"valid: {', '.join(self.names)}"
            )
        out: dict[str, Any] = {}
        for p in self.params:
            if p.name in values:
                v = values[p.name]
                if p.auto and isinstance(v, str) and v == AUTO:
                    raise ConfigError(
                        f"{where} {p.name} = 'auto' is derived when a scenario is built "
                        "(load_scenario / build_scenario); give a number here"
                    )
                out[p.name] = p.check(v, f"{where} {p.name}", n)
            elif p.required:
                raise ConfigError(f"{where} needs {p.name} ({p.doc})")
            else:
                out[p.name] = p.default
        return out

    def config(self, obj: Any, *, skip_defaults: bool = False) -> dict[str, Any]:
        """The TOML table of ``obj``'s parameters (its attributes of the parameters' names).

        Parameters whose value is None (not set) are left out; with ``skip_defaults`` so are
        those at their default.
        """
        out: dict[str, Any] = {}
        for p in self.params:
            v = plain(getattr(obj, p.name))
            if v is None or (skip_defaults and not p.required and v == plain(p.default)):
                continue
            out[p.name] = v
        return out

    # ------------------------------------------------------------------ docs
    def markdown(self, extra: Sequence[tuple[str, str, str, str, str]] = ()) -> str:
        """The parameter table: key, type, unit, default, meaning (one row per parameter)."""
        lines = ["| key | type | unit | default | meaning |", "|---|---|---|---|---|"]
        rows = [*extra]
        for p in self.params:
            t = p.type_text() + (" (per joint)" if p.per_joint else "")
            rows.append((p.name, t, p.unit, p.default_text(), p.doc))
        for r in rows:
            cells = [str(c).replace("|", "\\|") for c in r]
            lines.append(f"| `{cells[0]}` | {cells[1]} | {cells[2]} | {cells[3]} | {cells[4]} |")
        return "\n".join(lines)


_ROWS: dict[tuple[str, ...], Any] = {}


def _rows_tuple(names: tuple[str, ...]) -> Any:
    """A named tuple ``(name_0 = 0, name_1 = 1, ...)``, one class per layout."""
    rows = _ROWS.get(names)
    if rows is None:
        cls = namedtuple("Rows", names) if names else namedtuple("Rows", ())  # type: ignore[misc]
        rows = _ROWS[names] = cls(*range(len(names)))
    return rows
