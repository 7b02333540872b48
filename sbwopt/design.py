"""A design: which parts the actuator is built from (spring, brake, motor, each optional).

A motor or a brake may drive the handwheel through a transmission
(:class:`~sbwopt.components.Transmission`); None means a direct drive.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, cast

from .errors import UsageError

if TYPE_CHECKING:
    from .catalog import Catalog
    from .components import Motor, MRBrake, Spring, Transmission

__all__ = ["Design"]

#: id of the built-in direct drive (sbwopt.components.DIRECT_ID, without importing components)
_DIRECT_ID = "direct"
#: the ratio of a design without a motor (one object, so that rows holding it compare equal)
_NO_RATIO = float("nan")


_DIRECT: list[Transmission] = []  # the direct drive, once components is imported


def _direct() -> Transmission:
    """:data:`~sbwopt.components.DIRECT` (imported on first use: components imports pint)."""
    if not _DIRECT:
        from .components import DIRECT

        _DIRECT.append(DIRECT)
    return _DIRECT[0]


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
    transmission : Transmission or None
        The stage between the motor and the handwheel (None: direct drive).
    brake_transmission : Transmission or None
        The stage between the brake and the handwheel (None: direct drive).

    Raises
    ------
    UsageError
        If no part is given (the empty design renders nothing), a
        transmission is given without its motor (or brake), or the motor is
        not on the transmission's ``motors`` list.
    """

    spring: Spring | None = None
    brake: MRBrake | None = None
    motor: Motor | None = None
    transmission: Transmission | None = None
    brake_transmission: Transmission | None = None

    @classmethod
    def from_catalog(
        cls,
        catalog: Catalog,
        spring: str | None = None,
        brake: str | None = None,
        motor: str | None = None,
        transmission: str | None = None,
        brake_transmission: str | None = None,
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
        transmission, brake_transmission : str, optional
            Ids of the transmissions of the motor and of the brake (``"direct"``,
            the built-in, or None: direct drive).
        spring_rate_nm_per_rad : float or str, optional
            Instead of a catalogue spring, an ad-hoc spring of this rate: a
            number in N·m/rad or a quantity string (``"0.102 N*m/deg"``).  It
            is named ``rate-<k>`` (k in N·m/rad) and has no mass or cost, as
            the spring of ``sbwopt allocate --spring-rate``.

        Raises
        ------
        CatalogError
            For an id the catalogue does not have (with the closest ids), a
            spring rate outside the spring model's range, or a transmission
            whose ``motors`` list leaves the motor out (naming the list).
        UsageError
            For no part at all, both ``spring`` and ``spring_rate_nm_per_rad``,
            a transmission without its motor (or brake), or a ``catalog``
            that is not a :class:`~sbwopt.catalog.Catalog`.
        """
        from .catalog import Catalog, component_from_mapping
        from .components import Spring

        if not isinstance(catalog, Catalog):
            raise UsageError(
                f"must be a Catalog, got a {type(catalog).__name__}",
                "catalog",
                "load one with sbwopt.load_catalogs('catalogs/thesis.yaml')",
            )
        for name, value in (
            ("spring", spring),
            ("brake", brake),
            ("motor", motor),
            ("transmission", transmission),
            ("brake_transmission", brake_transmission),
        ):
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
        if transmission is not None and motor is None:
            raise UsageError(
                f"transmission {transmission!r} given without a motor",
                "transmission",
                "give the motor it drives (motor=...), or drop the transmission",
            )
        if brake_transmission is not None and brake is None:
            raise UsageError(
                f"brake transmission {brake_transmission!r} given without a brake",
                "brake_transmission",
                "give the brake it drives (brake=...), or drop the brake transmission",
            )
        stage = catalog.transmission(transmission) if transmission is not None else None
        if stage is not None and motor is not None and not stage.fits(motor):
            from .errors import CatalogError

            assert stage.motors is not None, "a stage without a motors list fits every motor"
            fitting = [tid for tid in catalog.compatible_transmissions(motor)]
            raise CatalogError(
                f"transmission {stage.id!r} does not fit motor {motor!r} (its motors list: "
                f"{', '.join(stage.motors)})",
                catalog.source_of(stage.id),
                f"pick a transmission that fits {motor!r}: {', '.join(fitting)}",
            )
        return cls(
            spring=part,
            brake=catalog.brake(brake) if brake is not None else None,
            motor=catalog.motor(motor) if motor is not None else None,
            transmission=stage,
            brake_transmission=(
                catalog.transmission(brake_transmission)
                if brake_transmission is not None
                else None
            ),
        )

    def __post_init__(self) -> None:
        if self.spring is None and self.brake is None and self.motor is None:
            raise UsageError(
                "a design needs at least one part", "design", "give a spring, a brake or a motor"
            )
        if self.transmission is not None and self.motor is None:
            raise UsageError(
                f"transmission {self.transmission.id!r} given without a motor",
                "transmission",
                "give the motor it drives, or drop the transmission",
            )
        if self.brake_transmission is not None and self.brake is None:
            raise UsageError(
                f"brake transmission {self.brake_transmission.id!r} given without a brake",
                "brake_transmission",
                "give the brake it drives, or drop the brake transmission",
            )
        stage, motor = self.transmission, self.motor
        if stage is not None and motor is not None and not stage.fits(motor.id):
            raise UsageError(
                f"transmission {stage.id!r} does not fit motor {motor.id!r} (its motors "
                f"list: {', '.join(stage.motors or ())})",
                "transmission",
                "pick a transmission whose motors list names the motor, or one without a list",
            )

    @property
    def parts(self) -> tuple:
        """The parts present, in the order spring, brake, motor."""
        return tuple(p for p in (self.spring, self.brake, self.motor) if p is not None)

    @property
    def transmissions(self) -> tuple:
        """The transmissions present that are not direct drives (brake's first)."""
        return tuple(
            t
            for t in (self.brake_transmission, self.transmission)
            if t is not None and t.id != _DIRECT_ID
        )

    @property
    def design_id(self) -> str:
        """Readable id: the part ids joined by ``+`` (spring, brake, motor order).

        A motor (or brake) behind a transmission other than the direct drive is
        written ``<motor id>@<transmission id>``.  Part ids never contain ``+``
        or ``@`` (:func:`sbwopt.components.base.check_id`), so two different
        designs never share a design id; with direct drives the id is the part
        ids alone.
        """
        out = []
        for part in self.parts:
            stage = (
                self.transmission
                if part is self.motor
                else self.brake_transmission
                if part is self.brake
                else None
            )
            if stage is not None and stage.id != _DIRECT_ID:
                out.append(f"{part.id}@{stage.id}")
            else:
                out.append(part.id)
        return "+".join(out)

    @cached_property
    def cost_usd(self) -> float:
        """Sum of the part costs (transmissions included), USD."""
        return float(sum(p.cost_usd for p in (*self.parts, *self.transmissions)))

    @cached_property
    def mass_kg(self) -> float:
        """Sum of the part masses (transmissions included), kg."""
        return float(sum(p.mass_kg for p in (*self.parts, *self.transmissions)))

    @property
    def transmission_id(self) -> str:
        """Id of the motor's transmission: ``"direct"`` without one, ``""`` without a motor."""
        if self.motor is None:
            return ""
        return self.transmission.id if self.transmission is not None else _DIRECT_ID

    @property
    def transmission_ratio(self) -> float:
        """Ratio N of the motor's transmission (1 for direct drive, NaN without a motor)."""
        if self.motor is None:
            return _NO_RATIO
        return float(self.transmission.ratio) if self.transmission is not None else 1.0

    @property
    def motor_stage(self) -> Transmission:
        """The motor's transmission, :data:`~sbwopt.components.DIRECT` for a direct drive."""
        return self.transmission if self.transmission is not None else _direct()

    @property
    def brake_stage(self) -> Transmission:
        """The brake's transmission, :data:`~sbwopt.components.DIRECT` for a direct drive."""
        return self.brake_transmission if self.brake_transmission is not None else _direct()

    @property
    def spring_rate_nm_per_rad(self) -> float:
        """Spring rate k, N·m/rad (0 without a spring)."""
        return float(self.spring.rate_nm_per_rad) if self.spring is not None else 0.0

    def __str__(self) -> str:
        return self.design_id
