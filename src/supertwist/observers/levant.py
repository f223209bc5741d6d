"""Levant's model-free robust exact differentiator, as an observer."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from ..errors import ConfigError
from .base import OBSERVERS
from .differentiator import SecondOrderDifferentiator

__all__ = ["LevantDifferentiator"]


@OBSERVERS.register("levant", "Levant's model-free robust exact differentiator")
class LevantDifferentiator(SecondOrderDifferentiator):
    """Model-free robust exact differentiator (Levant 2003), the same interface.

    ``z2`` estimates q''. The disturbance estimate is ``d_hat = z2 - f0(y, z1, tau)``, the
    nominal model's view of the disturbance, so that a controller can compensate it the same
    way; it is refreshed after each update (one ABA, outside the differentiator's dynamics).

    Args:
        robot: nominal model (used only for ``d_hat``).
        dt: update period [s].
        L: bound on ``|q'''|`` [rad/s^3].
        gains: as for :class:`~supertwist.HOSMObserver`.
        lambdas: (l1, l2, l3) of the standard gains.
    """

    state: ClassVar[tuple[str, ...]] = ("z0", "z1", "z2", "d")
    DISTURBANCE: ClassVar[int] = 3
    injects_model: ClassVar[bool] = False
    fusable: ClassVar[bool] = False

    def after_step(self, tau: np.ndarray) -> None:
        """d_hat = z2 - f0(y, z1, tau): measured acceleration minus the nominal model's."""
        Z = self.Z
        Z[3] = Z[2] - self.dynamics.aba(self.y_prev, Z[1], tau)

    @classmethod
    def auto(cls, name: str, table: dict[str, Any], ctx: Any) -> Any:
        """``L = "auto"`` is refused: the derived bound is the model error's.

        The rule derives the bound of the disturbance a model-injected observer estimates; the
        differentiator has no model and needs a bound on ``|q'''|`` itself (measured: the
        derived bound gives 1.2 rad on the paper arm and the panda, where the HOSM observer
        with it tracks to 2.7e-8 and 1.5e-5 rad).
        """
        raise ConfigError(
            f'[observer] {name} = "auto" derives the bound of the model error, which a '
            "model-injected observer (hosm, hosm-adaptive, filtering) estimates; levant has no "
            "model and needs a bound on |q'''| [rad/s^3]: give [observer] L as a number"
        )
