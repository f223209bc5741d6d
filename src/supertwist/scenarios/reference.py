"""The parameter reference of the scenario format, generated from the specs (docs/parameters.md).

Every table's keys are declared once, in a :class:`~supertwist.params.Spec`; this module writes
them out as the reference page, so that the docs cannot drift from the code:
``python -m supertwist.scenarios.reference > docs/parameters.md`` rewrites it, and a test fails
when the page and the specs disagree. Only the package's own components are listed (a plugin's
appear in its own docs).
"""

from __future__ import annotations

import sys
from typing import Any

from ..control.registry import CONTROLLERS
from ..control.surfaces import SURFACES
from ..observers import OBSERVERS
from ..params import Spec
from ..sim.disturbances import DISTURBANCES
from ..sim.trajectories import TRAJECTORIES
from .schema import table_specs

__all__ = ["builtin", "parameter_reference"]

_HEAD = """# Scenario parameters

Every key of a scenario file, with its type, unit, default and meaning. This page is generated
from the parameter declarations in the code (`python -m supertwist.scenarios.reference >
docs/parameters.md`); `tests/test_parameters.py` fails when the two disagree. A key that is not
written takes its default, and the resolved `scenario.toml` of every run writes the defaults
out. `"auto"` (where a key allows it) is derived from the model when the scenario is built
(docs/scenarios.md).
"""

_FIXED = (
    ("", "The top level"), ("robot", "`[robot]`"), ("plant", "`[plant]`"),
    ("initial", "`[initial]`"), ("sensor", "`[sensor]`"), ("gains", "`[gains]`"),
    ("uncertainty", "`[uncertainty]`"),
)  # fmt: skip


def builtin(obj: Any) -> bool:
    """True for the package's own components (not a plugin's)."""
    return str(getattr(obj, "__module__", "")).startswith("supertwist.")


def _section(title: str, spec: Spec, doc: str = "") -> list[str]:
    out = [f"### {title}", ""]
    if doc:
        out += [doc, ""]
    out += [spec.markdown() if len(spec) else "No parameters.", ""]
    return out


def _components(heading: str, registry: Any, table: str) -> list[str]:
    out = [f"## {heading}", ""]
    for name, obj in registry.items():
        if not builtin(obj):
            continue
        spec = getattr(obj, "spec", None)
        if spec is None:
            continue
        out += _section(f"`{table}` type `{name}`", spec, registry.description(name))
    return out


def parameter_reference() -> str:
    """The reference page (markdown)."""
    lines = [_HEAD, "## Fixed tables", ""]
    specs = table_specs()
    for key, title in _FIXED:
        lines += _section(title, specs[key], specs[key].doc)
    lines += _components("Sliding surfaces", SURFACES, "[surface]")
    lines += _components("Observers", OBSERVERS, "[observer]")
    lines += [
        "## Controllers",
        "",
        "The `[controller]` keys of the scenario's `controller_type`; the same keys, for another",
        "controller, in a `[controller.<name>]` sub-table (what `supertwist compare` and",
        "`sweep --controllers` run it with).",
        "",
    ]
    for name, fn in CONTROLLERS.items():
        spec = getattr(fn, "spec", None)
        if builtin(fn) and spec is not None:
            lines += _section(f'`controller_type = "{name}"`', spec, CONTROLLERS.description(name))
    lines += _components("Trajectories", TRAJECTORIES, "[trajectory]")
    lines += _components("Disturbances", DISTURBANCES, "[[disturbances]]")
    return "\n".join(lines).rstrip() + "\n"


if __name__ == "__main__":  # pragma: no cover
    sys.stdout.write(parameter_reference())
