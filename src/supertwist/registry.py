"""One registry pattern for every pluggable kind: controllers, observers, surfaces, ...

A :class:`Registry` maps a name (what TOML files, ``--set`` and the command line use) to an object
(a class or a factory) and a one-line description. Register with the decorator::

    from supertwist.control.surfaces import SURFACES, Surface

    @SURFACES.register("my-surface", "what it is, in one line")
    class MySurface(Surface):
        ...

Registering a class also sets its ``kind`` attribute to the name, so that ``to_config`` can
write it back. A name is registered once: registering another object under a taken name is
refused unless the call says ``replace=True``, and every replacement is recorded
(:func:`replacements`; each result's meta.json lists them).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any, Generic, TypeVar

from .errors import ConfigError

__all__ = ["Registry", "replacements"]

T = TypeVar("T")

#: every replacement made in this process: "<kind> <name>: <module>" (see Registry.register)
_REPLACED: list[str] = []


def replacements() -> list[str]:
    """The registered names that a plugin replaced (``replace=True``), in this process."""
    return list(_REPLACED)


class Registry(Generic[T]):
    """Named objects of one kind.

    Args:
        kind: what the registry holds, for messages (e.g. ``"surface"``).
    """

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self._items: dict[str, tuple[T, str]] = {}

    def register(
        self, name: str, description: str = "", *, replace: bool = False
    ) -> Callable[[T], T]:
        """Decorator that registers an object under ``name``.

        Args:
            name: the name (what TOML files and the command line use).
            description: one line.
            replace: allow replacing an object already registered under ``name`` (a plugin
                that overrides a built-in must say so; the replacement is recorded).

        Raises:
            ConfigError: ``name`` is taken by another object and ``replace`` is not set.
        """
        if not name or not isinstance(name, str):
            raise ConfigError(f"a {self.kind} name must be a non-empty string, got {name!r}")

        def deco(obj: T) -> T:
            old = self._items.get(name)
            if old is not None and old[0] is not obj and not _same(old[0], obj):
                if not replace:
                    raise ConfigError(
                        f"the {self.kind} {name!r} is already registered (by "
                        f"{_origin(old[0])}); {_origin(obj)} may replace it only with "
                        f"register({name!r}, ..., replace=True), or choose another name"
                    )
                _REPLACED.append(f"{self.kind} {name}: {_origin(obj)}")
            if isinstance(obj, type):
                obj.kind = name  # type: ignore[attr-defined]
            self._items[name] = (obj, description)
            return obj

        return deco

    def get(self, name: str) -> T:
        """The object registered as ``name``.

        Raises:
            ConfigError: the name is unknown (the message lists the valid names).
        """
        try:
            return self._items[name][0]
        except (KeyError, TypeError):
            raise ConfigError(
                f"unknown {self.kind} {name!r}; valid: {', '.join(self.names())}"
            ) from None

    def description(self, name: str) -> str:
        """The one-line description of ``name``."""
        self.get(name)
        return self._items[name][1]

    def names(self) -> list[str]:
        """The registered names, sorted."""
        return sorted(self._items)

    def items(self) -> list[tuple[str, T]]:
        """(name, object) pairs, sorted by name."""
        return [(k, self._items[k][0]) for k in self.names()]

    def __contains__(self, name: object) -> bool:
        return name in self._items

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())

    def __len__(self) -> int:
        return len(self._items)

    def __repr__(self) -> str:
        return f"Registry({self.kind!r}: {', '.join(self.names())})"


def _origin(obj: Any) -> str:
    return f"{getattr(obj, '__module__', '?')}.{getattr(obj, '__qualname__', repr(obj))}"


def _same(a: Any, b: Any) -> bool:
    """The same definition imported twice (a module re-executed): same module and name."""
    return _origin(a) == _origin(b)
