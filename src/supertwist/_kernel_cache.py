"""Composed kernels compiled once per machine: generated modules that numba caches on disk.

numba cannot cache a closure, and a controller's period kernel is one (composed at run time
from its observer's step, its surface and its law: :func:`supertwist._jit.compose`). So the
composed function is written out as a module of its own: the builder's inner function, with
each part bound to a module-level name imported from where the part is defined. numba compiles
that module's function with ``cache=True`` like any other, and a second process (every sweep
worker) loads the machine code from disk instead of compiling it again.

The module's file name is a hash of what its code depends on: the source of the whole package
and of any plugin module that supplies a part, the parts' locations and numba's version. numba
itself checks only the generated file's own time stamp, so a change anywhere in the package
(or in a plugin) gives new names and a fresh compilation; stale files are never reused.

Where: ``$SUPERTWIST_CACHE_DIR``, else ``$XDG_CACHE_HOME/supertwist/kernels``, else
``~/.cache/supertwist/kernels``. ``SUPERTWIST_CACHE_DIR=off`` (or a folder that cannot be
written) compiles in every process, as closures.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import inspect
import os
import sys
import tempfile
import textwrap
from collections.abc import Callable
from functools import cache
from pathlib import Path
from types import ModuleType
from typing import Any

__all__ = ["cached_composition", "kernel_cache_dir", "locate", "locator_of"]

#: where each jitable part can be imported from: id(function) -> locator
_LOCATORS: dict[int, tuple[Any, ...]] = {}
#: the function objects of _LOCATORS (kept alive, so that an id is never reused)
_KEEP: list[Any] = []

ENV_DIR = "SUPERTWIST_CACHE_DIR"


def locate(fn: Any, locator: tuple[Any, ...]) -> None:
    """Record where ``fn`` is found in a fresh process.

    Args:
        fn: a jitable function.
        locator: ``("attr", module, "Class.name")`` or ``("call", module, "func", locator)``
            (the function is ``func(<what locator gives>)``, e.g. a wrapper made per class).
    """
    if id(fn) not in _LOCATORS:
        _LOCATORS[id(fn)] = locator
        _KEEP.append(fn)


def locator_of(fn: Any) -> tuple[Any, ...] | None:
    """Where ``fn`` is found: recorded, or its module and qualified name (None: a closure)."""
    loc = _LOCATORS.get(id(fn))
    if loc is not None:
        return loc
    qual = getattr(fn, "__qualname__", "")
    mod = getattr(fn, "__module__", None)
    if mod and qual and "<locals>" not in qual and _resolve(("attr", mod, qual)) is fn:
        return ("attr", mod, qual)
    return None


def _resolve(loc: tuple[Any, ...]) -> Any:
    """The object a locator names (imported as needed)."""
    if loc[0] == "attr":
        obj: Any = sys.modules.get(loc[1]) or importlib.import_module(loc[1])
        for part in loc[2].split("."):
            obj = getattr(obj, part)
        return obj
    return _resolve(("attr", loc[1], loc[2]))(_resolve(loc[3]))


def kernel_cache_dir() -> Path | None:
    """The folder of the generated modules (None: caching off)."""
    env = os.environ.get(ENV_DIR, "")
    if env.strip().lower() in ("off", "0", "none"):
        return None
    if env:
        return Path(env).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "supertwist" / "kernels"


def _modules_of(loc: tuple[Any, ...]) -> list[str]:
    return [loc[1], *(_modules_of(loc[3]) if loc[0] == "call" else [])]


@cache
def _package_digest() -> str:
    """A digest of every source file of the package (any edit changes it)."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        h.update(str(p.relative_to(root)).encode())
        h.update(p.read_bytes())
    return h.hexdigest()


@cache
def _file_digest(module: str) -> str:
    """A digest of a (plugin) module's source file ("" for the package's own modules)."""
    if module.split(".")[0] == "supertwist":
        return ""
    mod = sys.modules.get(module)
    path = getattr(mod, "__file__", None)
    return hashlib.sha256(Path(path).read_bytes()).hexdigest() if path else module


def _source(builder: Callable[..., Any], parts: tuple[Any, ...]) -> tuple[str, str] | None:
    """(the generated module's text, the composed function's name), or None if not possible."""
    locs = [locator_of(p) for p in parts]
    if any(loc is None for loc in locs):
        return None
    inner = builder(*parts)
    free = inner.__code__.co_freevars
    names = list(inspect.signature(builder).parameters)
    if not set(free) <= set(names):
        return None
    try:
        body = textwrap.dedent(inspect.getsource(inner))
    except (OSError, TypeError):
        return None
    bind = "\n".join(f"{n} = _resolve({loc!r})" for n, loc in zip(names, locs, strict=True))
    text = (
        f"# generated by supertwist from {builder.__module__}.{builder.__qualname__}: do not edit\n"
        "import importlib as _importlib\n"
        "import numba as _numba\n"
        "from supertwist._kernel_cache import _resolve\n"
        f"_b = _importlib.import_module({builder.__module__!r})\n"
        "globals().update({k: v for k, v in vars(_b).items() if not k.startswith('__')})\n"
        f"{bind}\n\n\n{body}"
    )
    return text, inner.__name__


def _digest(text: str, parts: tuple[Any, ...]) -> str:
    import numba

    h = hashlib.sha256(text.encode())
    h.update(_package_digest().encode())
    h.update(numba.__version__.encode())
    for p in parts:
        for mod in _modules_of(locator_of(p) or ()):
            h.update(_file_digest(mod).encode())
    return h.hexdigest()[:24]


def _write(path: Path, text: str) -> None:
    """Write atomically (another process may write the same file at the same time)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".py")
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
    os.replace(tmp, path)


def _import(path: Path, name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


def cached_composition(builder: Callable[..., Any], parts: tuple[Any, ...]) -> Any:
    """The composed function from a generated module numba can cache, or None.

    None when caching is off, a part cannot be located (a closure made on the fly), or the
    cache folder cannot be written: the caller then compiles the closure in this process.
    """
    folder = kernel_cache_dir()
    if folder is None:
        return None
    made = _source(builder, parts)
    if made is None:
        return None
    text, fname = made
    name = f"supertwist_kernel_{_digest(text, parts)}"
    if name in sys.modules:
        return getattr(sys.modules[name], fname)
    path = folder / f"{name}.py"
    try:
        if not path.is_file() or path.read_text() != text:
            _write(path, text)
        mod = _import(path, name)
    except OSError:
        return None
    return getattr(mod, fname)
