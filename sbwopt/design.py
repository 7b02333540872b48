"""A design: which parts the actuator is built from (spring, brake, motor, each optional)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from .errors import UsageError

if TYPE_CHECKING:
    from .components import Motor, MRBrake, Spring

__all__ = ["Design"]


@dataclass(frozen=True)
class Design:
    """A handwheel actuator design: a spring, an MR brake and a motor, each optional.

    Parameters
    ----------
    spring : Spring or None
        Passive torsion spring, τ_s = k·θ.
    brake : MRBrake or None
        Semi-active MR brake.
    motor : Motor or None
        Active motor.

    Raises
    ------
    UsageError
        If no part is given (the empty design renders nothing).
    """

    spring: Spring | None = None
    brake: MRBrake | None = None
    motor: Motor | None = None

    def __post_init__(self) -> None:
        if self.spring is None and self.brake is None and self.motor is None:
            raise UsageError("a design needs at least one part", "design",
                             "give a spring, a brake or a motor")

    @property
    def parts(self) -> tuple:
        """The parts present, in the order spring, brake, motor."""
        return tuple(p for p in (self.spring, self.brake, self.motor) if p is not None)

    @property
    def design_id(self) -> str:
        """Readable id: the part ids joined by ``+`` (spring, brake, motor order).

        Part ids never contain ``+`` (:func:`sbwopt.components.base.check_id`),
        so two different designs never share a design id.
        """
        return "+".join(p.id for p in self.parts)

    @property
    def cost_usd(self) -> float:
        """Sum of the part costs, USD."""
        return float(sum(p.cost_usd for p in self.parts))

    @property
    def mass_kg(self) -> float:
        """Sum of the part masses, kg."""
        return float(sum(p.mass_kg for p in self.parts))

    @property
    def spring_rate_nm_per_rad(self) -> float:
        """Spring rate k, N·m/rad (0 without a spring)."""
        return float(self.spring.rate_nm_per_rad) if self.spring is not None else 0.0

    def __str__(self) -> str:
        return self.design_id
