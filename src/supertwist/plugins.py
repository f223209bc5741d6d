"""Plugins: modules that register components (surfaces, observers, controllers, ...).

A plugin is a Python file or an importable module whose import registers components in the
registries (``@SURFACES.register(...)`` etc.). **A plugin is code: loading one runs it with the
rights of the user who runs supertwist.** Load only plugins you trust.

Where they come from:

* ``supertwist --plugin FILE_OR_MODULE ...`` (repeatable);
* the environment variable ``SUPERTWIST_PLUGINS`` (entries separated by ``os.pathsep``);
* installed packages that declare an entry point in the group ``supertwist.plugins``
  (``[project.entry-points."supertwist.plugins"] name = "package.module"`` in their
  pyproject.toml): the command line loads them all at start-up; from Python,
  :func:`load_plugins` does.

A plugin may not silently take a built-in's name: ``register(name, ..., replace=True)`` says it
does, and every such replacement is named in each result's meta.json
(:func:`~supertwist.registry.replacements`). A plugin that fails to import is reported as a
:class:`PluginError` naming it.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import importlib.util
import os
import sys
from pathlib import Path
from types import ModuleType

from .errors import ConfigError

__all__ = ["ENTRY_POINT_GROUP", "ENV_VAR", "PluginError", "load_plugin", "load_plugins"]

#: the environment variable with plugins to load at start-up
ENV_VAR = "SUPERTWIST_PLUGINS"
#: the entry-point group of installed plugins
ENTRY_POINT_GROUP = "supertwist.plugins"


class PluginError(ConfigError):
    """A plugin could not be found or failed while it was imported.

    Attributes:
        plugin: the file, module or entry point.
    """

    def __init__(self, plugin: str, message: str) -> None:
        super().__init__(f"plugin {plugin}: {message}")
        self.plugin = plugin


def load_plugin(spec: str) -> ModuleType:
    """Import a plugin: a path to a ``.py`` file, or a module name on ``sys.path``.

    Raises:
        PluginError: the file does not exist, the module cannot be found, or its import raised
            (the message names the plugin and the exception).
    """
    path = Path(spec)
    if spec.endswith(".py") or path.is_file():
        if not path.is_file():
            raise PluginError(repr(spec), "file not found; give a .py file or a module name")
        name = f"supertwist_plugin_{path.stem}"
        if name in sys.modules:
            return sys.modules[name]
        mod_spec = importlib.util.spec_from_file_location(name, path)
        if mod_spec is None or mod_spec.loader is None:  # pragma: no cover - a .py file loads
            raise PluginError(repr(spec), "cannot be loaded as a module")
        module = importlib.util.module_from_spec(mod_spec)
        sys.modules[name] = module
        try:
            mod_spec.loader.exec_module(module)
        except Exception as exc:
            del sys.modules[name]
            raise PluginError(str(path), f"raised {type(exc).__name__}: {exc}") from exc
        return module
    try:
        return importlib.import_module(spec)
    except ModuleNotFoundError as exc:
        if exc.name and spec.startswith(exc.name):
            raise PluginError(
                repr(spec), "module not found; give a .py file or an importable module name"
            ) from None
        raise PluginError(repr(spec), f"raised {type(exc).__name__}: {exc}") from exc
    except Exception as exc:
        raise PluginError(repr(spec), f"raised {type(exc).__name__}: {exc}") from exc


def entry_point_plugins() -> list[importlib.metadata.EntryPoint]:
    """The installed packages' plugins (entry-point group ``supertwist.plugins``)."""
    return sorted(importlib.metadata.entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name)


def load_plugins(
    specs: list[str] | None = None, *, environment: bool = True, installed: bool = True
) -> list[ModuleType]:
    """Load the plugins of ``specs``, of ``$SUPERTWIST_PLUGINS`` and the installed ones.

    Args:
        specs: files or module names.
        environment: also those of ``$SUPERTWIST_PLUGINS``.
        installed: also the entry points of the group ``supertwist.plugins``.

    Raises:
        PluginError: one could not be found or raised while it was imported.
    """
    todo = list(specs or [])
    if environment:
        todo += [s for s in os.environ.get(ENV_VAR, "").split(os.pathsep) if s.strip()]
    out = [load_plugin(s) for s in todo]
    if installed:
        for ep in entry_point_plugins():
            try:
                out.append(ep.load())
            except Exception as exc:
                raise PluginError(
                    f"{ep.name} (entry point {ep.value})", f"raised {type(exc).__name__}: {exc}"
                ) from exc
    return out
