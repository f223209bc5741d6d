"""Exceptions and warnings raised by supertwist.

Every error derives from :class:`SupertwistError` and says what went wrong and how to fix it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

__all__ = [
    "ConfigError",
    "FaultError",
    "FeasibilityWarning",
    "MissingMeshWarning",
    "ModelCheckError",
    "NumericalError",
    "RunawayWarning",
    "SimulationError",
    "SupertwistError",
    "URDFError",
    "UnknownRobotError",
]


class SupertwistError(Exception):
    """Base class of every error raised by supertwist."""


class URDFError(SupertwistError, ValueError):
    """A URDF that cannot be turned into a serial-arm :class:`~supertwist.Robot`.

    Attributes:
        source: the path, robot name or a short description of the XML string.
        line: the line of the problem in the XML, when known.
    """

    def __init__(self, message: str, *, source: str | None = None, line: int | None = None):
        where = ""
        if source is not None:
            where = f"{source}"
            if line is not None:
                where += f", line {line}"
            where += ": "
        super().__init__(where + message)
        self.source = source
        self.line = line


class UnknownRobotError(URDFError):
    """A robot name that is neither a known example-robot-data name nor an existing file."""

    def __init__(self, name: str, valid: list[str]):
        super().__init__(
            f"unknown robot {name!r}: not a file and not one of the built-in names "
            f"({', '.join(valid)}). Pass one of those names, a path to a .urdf file, or URDF XML."
        )
        self.name = name
        self.valid = valid


class ConfigError(SupertwistError, ValueError):
    """Invalid parameters: gains, surface exponents, shapes, scenario keys."""


class ModelCheckError(SupertwistError):
    """A dynamics identity that does not hold for a model (``supertwist check-model``).

    Attributes:
        failures: the names of the checks that failed.
    """

    def __init__(self, message: str, *, failures: Sequence[str] = ()):
        super().__init__(message)
        self.failures = tuple(failures)


class NumericalError(SupertwistError, ArithmeticError):
    """A controller or observer produced a non-finite value at run time.

    Attributes:
        time: the time of the update [s] (None when unknown).
        values: the offending vector (e.g. the torque) [SI units].
    """

    def __init__(self, message: str, *, time: float | None = None, values: object = None):
        super().__init__(message)
        self.time = time
        self.values = values


class FaultError(SupertwistError, RuntimeError):
    """The controller detected a fault it cannot ride through (its reaction is ``"raise"``).

    Attributes:
        time: the time of the update [s].
        health: the :class:`~supertwist.control.health.checks.Health` report of that period.
        state: the controller's estimates (q_hat, v_hat, d_hat) at the fault.
    """

    def __init__(self, message: str, *, time: float | None, health: Any, state: Any = None):
        super().__init__(message)
        self.time = time
        self.health = health
        self.state = state


class SimulationError(SupertwistError, RuntimeError):
    """The closed loop diverged or produced non-finite values.

    Attributes:
        time: simulation time [s] of the failure.
        last_state: (q, v) at the last finite step.
        result: the :class:`~supertwist.SimResult` recorded up to the last good step (None when
            nothing was recorded).
    """

    def __init__(
        self, message: str, *, time: float, last_state: object = None, result: Any = None
    ) -> None:
        super().__init__(message)
        self.time = time
        self.last_state = last_state
        self.result = result


class FeasibilityWarning(UserWarning):
    """The trajectory needs more torque than the true plant's effort limits allow."""


class RunawayWarning(UserWarning):
    """A closed-loop run in which the arm ran away from its reference (see ``simulate``)."""


class MissingMeshWarning(UserWarning):
    """Mesh files referenced by a URDF are missing; dynamics are unaffected."""
