"""Passive torsion spring: τ_s = k·θ."""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike

from .._validation import PositiveFloat
from .base import Component

__all__ = ["Spring"]


class Spring(Component):
    """A linear torsion spring on the handwheel shaft.

    The spring's torque is in the sense of the handwheel angle: with θ positive
    to the left, τ_s = k·θ is the part of the driver's torque the spring
    supplies.  It needs no power and stores/returns energy, so it can supply
    torque in every quadrant of the torque–rate plane.

    Parameters
    ----------
    id : str
        Unique part name.
    rate_nm_per_rad : float or str
        Torsional rate k, N·m/rad (1e-12 to 1e5; the low end admits the near-zero
        rates an optimiser may return).  A quantity string such as
        ``"0.102 N*m/deg"`` is converted.
    mass_kg : float
        Mass, kg (>= 0).
    cost_usd : float
        Unit cost, USD (>= 0).
    vendor, source, notes : str, optional
        Provenance, see :class:`~sbwopt.components.base.Component`.
    """

    kind: ClassVar[str] = "spring"
    field_units: ClassVar[dict[str, str]] = {**Component.field_units, "rate_nm_per_rad": "N*m/rad"}
    field_ranges: ClassVar[dict[str, tuple[float, float]]] = {
        **Component.field_ranges,
        "rate_nm_per_rad": (1e-12, 1e5),
    }

    rate_nm_per_rad: PositiveFloat

    @property
    def rate_nm_per_deg(self) -> float:
        """Torsional rate k, N·m/deg (the thesis's unit)."""
        return self.rate_nm_per_rad * math.pi / 180.0

    def torque_nm(self, angle_rad: ArrayLike) -> np.ndarray:
        """Spring torque at a handwheel angle.

        Parameters
        ----------
        angle_rad : array_like
            Handwheel angle θ, rad (positive to the left).

        Returns
        -------
        ndarray
            τ_s = k·θ, N·m, same shape as ``angle_rad``.
        """
        return np.asarray(self.rate_nm_per_rad * np.asarray(angle_rad, dtype=float))

    def ratings(self) -> dict[str, float]:
        """Key ratings: ``rate_nm_per_rad`` and ``rate_nm_per_deg``."""
        return {"rate_nm_per_rad": self.rate_nm_per_rad, "rate_nm_per_deg": self.rate_nm_per_deg}

    def describe(self) -> str:
        """One line: rate in N·m/rad and N·m/deg, mass and cost."""
        return (
            f"k {self.rate_nm_per_rad:.4g} N*m/rad ({self.rate_nm_per_deg:.4g} N*m/deg), "
            f"{self.mass_kg:g} kg, USD {self.cost_usd:g}"
        )
