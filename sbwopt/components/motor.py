"""Active motor: τ_m = K_t·i, copper power R·i²."""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike
from pydantic import model_validator

from .._validation import NonNegativeFloat, PositiveFloat
from .base import Component
from .transmission import Efficiency

__all__ = ["Motor"]


class Motor(Component):
    """A direct-drive (or reflected) permanent-magnet motor.

    Parameters
    ----------
    id : str
        Unique part name.
    peak_torque_nm : float
        Peak torque T_peak, N·m (1e-4 to 1e4); |τ_m| <= T_peak.
    torque_constant_nm_per_a : float
        Torque constant K_t, N·m/A (1e-4 to 100).
    resistance_ohm : float
        Winding (terminal) resistance R, Ω (1e-4 to 1e4); copper power is R·i².
    mass_kg, cost_usd : float
        Mass, kg, and unit cost, USD (>= 0).
    continuous_torque_nm : float, optional
        Continuous (thermal) torque, N·m (> 0, <= peak); a limit on the RMS
        torque over a trace.
    voltage_v : float, optional
        Supply voltage V, V (0.01 to 1e4); with a back-EMF constant it bounds
        |R·i − K_e·ω| <= V (i = τ/K_t in the sign convention of the torque the driver
        feels; docs/drivetrain.md).
    back_emf_v_s_per_rad : float, optional
        Back-EMF constant K_e, V·s/rad (1e-4 to 100).
    rotor_inertia_kg_m2 : float, optional
        Rotor inertia, kg·m² (0, or 1e-12 to 10).
    length_mm, diameter_mm : float, optional
        Envelope, mm (0.1 to 1e4): what ``design_space.envelope`` of a study
        checks.
    drive_efficiency : float
        Efficiency of the motor's drive (amplifier) in (0, 1], default 1: the
        supply delivers the drive's output power divided by it.
    standby_power_w : float
        Power the drive draws whatever the torque, W (0, or 1e-6 to 1e4;
        default 0).
    vendor, source, notes : str, optional
        Provenance.
    """

    kind: ClassVar[str] = "motor"
    field_units: ClassVar[dict[str, str]] = {
        **Component.field_units,
        "peak_torque_nm": "N*m",
        "torque_constant_nm_per_a": "N*m/A",
        "resistance_ohm": "ohm",
        "continuous_torque_nm": "N*m",
        "voltage_v": "V",
        "back_emf_v_s_per_rad": "V*s/rad",
        "rotor_inertia_kg_m2": "kg*m**2",
        "length_mm": "mm",
        "diameter_mm": "mm",
        "standby_power_w": "W",
    }
    field_ranges: ClassVar[dict[str, tuple[float, float]]] = {
        **Component.field_ranges,
        "peak_torque_nm": (1e-4, 1e4),
        "torque_constant_nm_per_a": (1e-4, 1e2),
        "resistance_ohm": (1e-4, 1e4),
        "continuous_torque_nm": (1e-4, 1e4),
        "voltage_v": (1e-2, 1e4),
        "back_emf_v_s_per_rad": (1e-4, 1e2),
        "rotor_inertia_kg_m2": (1e-12, 10.0),
        "length_mm": (0.1, 1e4),
        "diameter_mm": (0.1, 1e4),
        "standby_power_w": (1e-6, 1e4),
    }

    peak_torque_nm: PositiveFloat
    torque_constant_nm_per_a: PositiveFloat
    resistance_ohm: PositiveFloat
    continuous_torque_nm: PositiveFloat | None = None
    voltage_v: PositiveFloat | None = None
    back_emf_v_s_per_rad: PositiveFloat | None = None
    rotor_inertia_kg_m2: NonNegativeFloat | None = None
    length_mm: PositiveFloat | None = None
    diameter_mm: PositiveFloat | None = None
    drive_efficiency: Efficiency = 1.0
    standby_power_w: NonNegativeFloat = 0.0

    @model_validator(mode="after")
    def _check_motor(self) -> Motor:
        cont = self.continuous_torque_nm
        if cont is not None and cont > self.peak_torque_nm:
            raise ValueError(
                f"continuous_torque_nm = {cont!r} N*m exceeds peak_torque_nm = "
                f"{self.peak_torque_nm!r} N*m (the continuous rating must be <= "
                "the peak; check the columns were not swapped)"
            )
        return self

    @property
    def peak_current_a(self) -> float:
        """Current at peak torque, T_peak/K_t, A."""
        return self.peak_torque_nm / self.torque_constant_nm_per_a

    @property
    def emf_constant_v_s_per_rad(self) -> float:
        """The machine's back-EMF constant K_e, V·s/rad: the catalogue's, else K_t.

        For a permanent-magnet machine in SI units K_e [V·s/rad] = K_t [N·m/A]
        (power balance K_e·ω·i = K_t·i·ω).  The supply energy uses it always; the
        voltage limit only where a supply voltage is given (:attr:`back_emf_constant`).
        """
        if self.back_emf_v_s_per_rad is not None:
            return float(self.back_emf_v_s_per_rad)
        return float(self.torque_constant_nm_per_a)

    @property
    def back_emf_constant(self) -> float | None:
        """Back-EMF constant K_e used for the voltage limit, V·s/rad, or None.

        ``back_emf_v_s_per_rad`` when given.  Otherwise, when ``voltage_v`` is
        given, the torque constant: for an ideal permanent-magnet machine in SI
        units K_e [V·s/rad] = K_t [N·m/A] (power balance K_e·ω·i = K_t·i·ω).
        Otherwise None (no voltage limit can be formed).
        """
        if self.back_emf_v_s_per_rad is not None:
            return self.back_emf_v_s_per_rad
        if self.voltage_v is not None:
            return self.torque_constant_nm_per_a
        return None

    @property
    def no_load_speed_rad_s(self) -> float | None:
        """Ideal no-load speed V/K_e, rad/s, or None without a voltage."""
        ke = self.back_emf_constant
        if self.voltage_v is None or ke is None:
            return None
        return self.voltage_v / ke

    def current_a(self, torque_nm: ArrayLike) -> np.ndarray:
        """Winding current for a motor torque.

        Parameters
        ----------
        torque_nm : array_like
            Motor torque τ_m, N·m (signed; not limited here).

        Returns
        -------
        ndarray
            i = τ_m/K_t, A, same shape and sign as ``torque_nm``.
        """
        return np.asarray(np.asarray(torque_nm, dtype=float) / self.torque_constant_nm_per_a)

    def copper_power_w(self, current_a: ArrayLike) -> np.ndarray:
        """Copper (resistive) power loss.

        Parameters
        ----------
        current_a : array_like
            Winding current, A.

        Returns
        -------
        ndarray
            P = R·i², W, same shape as ``current_a``.
        """
        current = np.asarray(current_a, dtype=float)
        return np.asarray(self.resistance_ohm * current * current)

    def ratings(self) -> dict[str, float]:
        """Key ratings: peak torque, peak current, K_t, R (and continuous torque, voltage)."""
        out = {
            "max_torque_nm": self.peak_torque_nm,
            "max_current_a": self.peak_current_a,
            "resistance_ohm": self.resistance_ohm,
            "torque_constant_nm_per_a": self.torque_constant_nm_per_a,
        }
        if self.continuous_torque_nm is not None:
            out["continuous_torque_nm"] = self.continuous_torque_nm
        if self.voltage_v is not None:
            out["voltage_v"] = self.voltage_v
        return out

    def describe(self) -> str:
        """One line: peak torque, K_t, peak current, R, voltage, mass and cost."""
        parts = [f"peak {self.peak_torque_nm:g} N*m"]
        if self.continuous_torque_nm is not None:
            parts.append(f"cont. {self.continuous_torque_nm:g} N*m")
        parts.append(
            f"Kt {self.torque_constant_nm_per_a:g} N*m/A ({self.peak_current_a:.3g} A peak)"
        )
        parts.append(f"R {self.resistance_ohm:g} ohm")
        if self.voltage_v is not None:
            parts.append(f"{self.voltage_v:g} V")
        parts.append(f"{self.mass_kg:g} kg, USD {self.cost_usd:g}")
        if self.drive_efficiency != 1.0:
            parts.append(f"drive eta {self.drive_efficiency:g}")
        if self.standby_power_w:
            parts.append(f"standby {self.standby_power_w:g} W")
        return ", ".join(parts)
