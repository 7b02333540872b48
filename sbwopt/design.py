"""A design: which parts the actuator is built from (spring, brake, motor, each optional)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, cast

from .errors import UsageError

if TYPE_CHECKING:
    from .catalog import Catalog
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

    @classmethod
    def from_catalog(
        cls,
        catalog: Catalog,
        spring: str | None = None,
        brake: str | None = None,
        motor: str | None = None,
        *,
        spring_rate_nm_per_rad: float | str | None = None,
    ) -> Design:
        """The design of the catalogue parts with these ids.

        Parameters
        ----------
        catalog : Catalog
            Where the ids are looked up (:func:`sbwopt.load_catalogs`).
        spring, brake, motor : str, optional
            Part ids; None leaves the part out.
        spring_rate_nm_per_rad : float or str, optional
            Instead of a catalogue spring, an ad-hoc spring of this rate: a
            number in N·m/rad or a quantity string (``"0.102 N*m/deg"``).  It
            is named ``rate-<k>`` (k in N·m/rad) and has no mass or cost, as
            the spring of ``sbwopt allocate --spring-rate``.

        Raises
        ------
        CatalogError
            For an id the catalogue does not have (with the closest ids), or a
            spring rate outside the spring model's range.
        UsageError
            For no part at all, both ``spring`` and ``spring_rate_nm_per_rad``,
            or a ``catalog`` that is not a :class:`~sbwopt.catalog.Catalog`.
        """
        from .catalog import Catalog, component_from_mapping
        from .components import Spring

        if not isinstance(catalog, Catalog):
            raise UsageError(
                f"must be a Catalog, got a {type(catalog).__name__}",
                "catalog",
                "load one with sbwopt.load_catalogs('catalogs/thesis.yaml')",
            )
        for name, value in (("spring", spring), ("brake", brake), ("motor", motor)):
            if value is not None and not isinstance(value, str):
                raise UsageError(
                    f"must be a part id (a string) or None, got a {type(value).__name__}",
                    name,
                    "give an id from the catalogue",
                )
        if spring is not None and spring_rate_nm_per_rad is not None:
            raise UsageError(
                "spring and spring_rate_nm_per_rad both given",
                "spring_rate_nm_per_rad",
                "give a catalogue spring id or a rate, not both",
            )
        part: Spring | None = None
        if spring is not None:
            part = catalog.spring(spring)
        elif spring_rate_nm_per_rad is not None:
            from .study import spring_id_for_rate

            where = "spring_rate_nm_per_rad"
            fields = {
                "rate_nm_per_rad": spring_rate_nm_per_rad,
                "mass_kg": 0.0,
                "cost_usd": 0.0,
                "notes": "ad-hoc spring rate; mass and cost unknown",
            }
            k = cast(
                Spring, component_from_mapping("spring", {"id": "rate", **fields}, where)
            ).rate_nm_per_rad
            part = cast(
                Spring,
                component_from_mapping(
                    "spring", {**fields, "id": spring_id_for_rate(k), "rate_nm_per_rad": k}, where
                ),
            )
        return cls(
            spring=part,
            brake=catalog.brake(brake) if brake is not None else None,
            motor=catalog.motor(motor) if motor is not None else None,
        )

    def __post_init__(self) -> None:
        if self.spring is None and self.brake is None and self.motor is None:
            raise UsageError(
                "a design needs at least one part", "design", "give a spring, a brake or a motor"
            )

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
