"""Semi-active magnetorheological (MR) brake.

The brake can only dissipate.  Its torque magnitude is set by the coil current
through a measured torque–current curve; the sign of its torque always opposes
the handwheel motion.  Passivity (docs/catalogs.md):

* τ_b·ω ≥ 0 and |τ_b| ≤ T_b, with T_b the curve torque at ``max_current_a``;
* when ω ≠ 0 the brake also drags at least the off-state torque (the curve
  torque at 0 A);
* when ω = 0 (stiction) any |τ_b| ≤ T_b of either sign.

Two torque↔current maps are offered:

``pwl`` (default)
    Piecewise-linear interpolation of the curve, and its exact inverse.
``poly5``
    The thesis's fifth-order polynomial fits (appendix ``master_mrbrake``):
    ``i = max(polyval(current_from_torque, min(|τ|, T_b)), 0)`` and
    ``τ = 0 if i == 0 else clip(polyval(torque_from_current, i), 0, T_b)``.
    The two fits are not exact inverses (the thesis's round trip is off by up
    to about 0.05 N·m), which is where its residual PI of ~3e-4 (N·m)² comes from.

Coil power is P = R·i².
"""

from __future__ import annotations

from typing import Annotated, ClassVar, Literal

import numpy as np
from numpy.typing import ArrayLike
from pydantic import Field, model_validator

from .._validation import FiniteFloat, NonNegativeFloat, PositiveFloat, StrictModel
from .base import Component
from .transmission import Efficiency

__all__ = ["BrakeCurve", "MRBrake", "POLY5_DEGREE", "MAX_CURRENT_A", "MAX_TORQUE_NM"]

#: degree of the thesis's polynomial fits (6 coefficients, highest power first)
POLY5_DEGREE = 5
#: samples used to check that a poly5 fit is monotone over its range
_MONOTONE_SAMPLES = 1025
#: largest current of a curve, A
MAX_CURRENT_A = 1e3
#: largest torque of a curve, N·m
MAX_TORQUE_NM = 1e4
#: largest magnitude of a poly5 coefficient
MAX_COEFFICIENT = 1e6


def _readonly(values: tuple[float, ...]) -> np.ndarray:
    out = np.array(values, dtype=float)
    out.setflags(write=False)
    return out


def _first_non_increasing(values: tuple[float, ...]) -> int | None:
    diffs = np.diff(np.asarray(values, dtype=float))
    bad = np.flatnonzero(diffs <= 0.0)
    return int(bad[0]) + 1 if bad.size else None


class BrakeCurve(StrictModel):
    """Measured static torque–current curve of an MR brake.

    Parameters
    ----------
    current_a : sequence of float
        Coil currents, A: at least 2 points, strictly increasing, starting at
        exactly 0 A, at most 1000 A.
    torque_nm : sequence of float
        Brake torque magnitude at each current, N·m: same length, strictly
        increasing, from 0 to 1e4 N·m.  ``torque_nm[0]`` is the off-state drag.
    """

    current_a: tuple[FiniteFloat, ...] = Field(min_length=2)
    torque_nm: tuple[FiniteFloat, ...] = Field(min_length=2)

    @model_validator(mode="after")
    def _check_shape(self) -> BrakeCurve:
        n_i, n_t = len(self.current_a), len(self.torque_nm)
        if n_i != n_t:
            raise ValueError(
                f"current_a and torque_nm must have the same length, got {n_i} "
                f"and {n_t} points (give one torque per current)"
            )
        if self.current_a[0] != 0.0:
            raise ValueError(
                f"current_a must start at exactly 0 A, got {self.current_a[0]!r} "
                "(the first point is the off-state: 0 A and the drag torque)"
            )
        k = _first_non_increasing(self.current_a)
        if k is not None:
            raise ValueError(
                f"current_a must be strictly increasing, but current_a[{k}] = "
                f"{self.current_a[k]!r} follows {self.current_a[k - 1]!r}"
            )
        if self.torque_nm[0] < 0.0:
            raise ValueError(f"torque_nm must be >= 0, got torque_nm[0] = {self.torque_nm[0]!r}")
        for name, top, unit in (
            ("current_a", MAX_CURRENT_A, "A"),
            ("torque_nm", MAX_TORQUE_NM, "N*m"),
        ):
            values = getattr(self, name)
            if values[-1] > top:
                k = next(i for i, v in enumerate(values) if v > top)
                raise ValueError(
                    f"{name} must be at most {top:g} {unit}, got {name}[{k}] = {values[k]!r}"
                )
        k = _first_non_increasing(self.torque_nm)
        if k is not None:
            raise ValueError(
                f"torque_nm must be strictly increasing, but torque_nm[{k}] = "
                f"{self.torque_nm[k]!r} follows {self.torque_nm[k - 1]!r}"
            )
        return self

    # plain properties, not cached: a cached value in the instance __dict__ would break
    # pydantic's equality check (it compares __dict__ first) and go stale in model_copy
    @property
    def current_array(self) -> np.ndarray:
        """The curve's currents as a read-only float array, A."""
        return _readonly(self.current_a)

    @property
    def torque_array(self) -> np.ndarray:
        """The curve's torques as a read-only float array, N·m."""
        return _readonly(self.torque_nm)


Coefficients = Annotated[tuple[FiniteFloat, ...], Field(min_length=1)]


class MRBrake(Component):
    """A magnetorheological brake with a torque–current curve.

    Parameters
    ----------
    id : str
        Unique part name.
    coil_resistance_ohm : float
        Coil resistance R, Ω (1e-4 to 1e4); coil power is R·i².
    max_current_a : float
        Largest coil current the part may be driven with, A (1e-4 to 1000, at
        most the curve's last current).
    curve : BrakeCurve or mapping
        ``{current_a: [...], torque_nm: [...]}``, see :class:`BrakeCurve`.
    mass_kg, cost_usd : float
        Mass, kg, and unit cost, USD (>= 0).
    model : {"pwl", "poly5"}
        Torque↔current map (module docstring).  Default ``"pwl"``.
    torque_from_current, current_from_torque : sequence of 6 float, optional
        Polynomial coefficients, highest power first: τ [N·m] of i [A], and
        i [A] of τ [N·m], each of magnitude at most 1e6.  Required with
        ``model: poly5``, refused otherwise.
    response_time_s : float, optional
        Torque response time constant T, s (1e-6 to 10): with brake lag on
        (``brake_lag``), the torque magnitude follows its current through a
        first-order lag of this time constant (:mod:`sbwopt.allocation.lag`).
    rotor_inertia_kg_m2 : float, optional
        Inertia of the brake's rotor, kg·m² (0, or 1e-12 to 10): the brake path
        adds N_b²·(J_rotor + J_in)·α at the handwheel whatever the current
        (:mod:`sbwopt.allocation.drivetrain`).
    length_mm, diameter_mm : float, optional
        Envelope, mm (0.1 to 1e4): what ``design_space.envelope`` of a study
        checks.
    supply_voltage_v : float, optional
        Voltage of the coil's supply, V (0.01 to 1e4); it bounds the coil
        current to V/R.
    drive_efficiency : float
        Efficiency of the coil's driver in (0, 1], default 1.
    standby_power_w : float
        Power the driver draws whatever the current, W (0, or 1e-6 to 1e4;
        default 0).
    vendor, source, notes : str, optional
        Provenance.
    """

    kind: ClassVar[str] = "brake"
    field_units: ClassVar[dict[str, str]] = {
        **Component.field_units,
        "coil_resistance_ohm": "ohm",
        "max_current_a": "A",
        "response_time_s": "s",
        "rotor_inertia_kg_m2": "kg*m**2",
        "length_mm": "mm",
        "diameter_mm": "mm",
        "supply_voltage_v": "V",
        "standby_power_w": "W",
    }
    field_ranges: ClassVar[dict[str, tuple[float, float]]] = {
        **Component.field_ranges,
        "coil_resistance_ohm": (1e-4, 1e4),
        "max_current_a": (1e-4, MAX_CURRENT_A),
        "response_time_s": (1e-6, 10.0),
        "rotor_inertia_kg_m2": (1e-12, 10.0),
        "length_mm": (0.1, 1e4),
        "diameter_mm": (0.1, 1e4),
        "supply_voltage_v": (1e-2, 1e4),
        "standby_power_w": (1e-6, 1e4),
    }

    coil_resistance_ohm: PositiveFloat
    max_current_a: PositiveFloat
    curve: BrakeCurve
    model: Literal["pwl", "poly5"] = "pwl"
    torque_from_current: Coefficients | None = None
    current_from_torque: Coefficients | None = None
    response_time_s: PositiveFloat | None = None
    rotor_inertia_kg_m2: NonNegativeFloat | None = None
    length_mm: PositiveFloat | None = None
    diameter_mm: PositiveFloat | None = None
    supply_voltage_v: PositiveFloat | None = None
    drive_efficiency: Efficiency = 1.0
    standby_power_w: NonNegativeFloat = 0.0

    @model_validator(mode="after")
    def _check_brake(self) -> MRBrake:
        last = self.curve.current_a[-1]
        if self.max_current_a > last:
            raise ValueError(
                f"max_current_a = {self.max_current_a!r} A is beyond the curve, "
                f"which ends at {last!r} A (extend the curve to max_current_a or "
                "lower max_current_a)"
            )
        if self.model == "pwl":
            for name in ("torque_from_current", "current_from_torque"):
                if getattr(self, name) is not None:
                    raise ValueError(
                        f"{name} is only used with model: poly5 (remove it, or set "
                        "model: poly5 to use the polynomial fits)"
                    )
            return self
        n_coef = POLY5_DEGREE + 1
        for name in ("torque_from_current", "current_from_torque"):
            coef = getattr(self, name)
            if coef is None:
                raise ValueError(
                    f"model poly5 needs {name} (give {n_coef} coefficients, highest "
                    "power first, or use model: pwl)"
                )
            if len(coef) != n_coef:
                raise ValueError(
                    f"{name} must have {n_coef} coefficients for model poly5 "
                    f"(highest power first), got {len(coef)}"
                )
            big = [k for k, c in enumerate(coef) if abs(c) > MAX_COEFFICIENT]
            if big:
                raise ValueError(
                    f"{name} coefficients must be at most {MAX_COEFFICIENT:g} in "
                    f"magnitude, got {name}[{big[0]}] = {coef[big[0]]!r}"
                )
        if self.curve.torque_nm[0] != 0.0:
            raise ValueError(
                "model poly5 reproduces the thesis fits, which assume no off-state "
                f"torque, but curve.torque_nm[0] = {self.curve.torque_nm[0]!r} "
                "(use model: pwl for a brake with drag)"
            )
        self._check_poly_monotone("torque_from_current", self.max_current_a, "A")
        self._check_poly_monotone("current_from_torque", self.max_torque_nm, "N*m")
        return self

    def _check_poly_monotone(self, name: str, upper: float, unit: str) -> None:
        x = np.linspace(0.0, upper, _MONOTONE_SAMPLES)
        y = np.polyval(getattr(self, name), x)
        falls = np.flatnonzero(np.diff(y) < 0.0)
        if falls.size:
            at = x[falls[0]]
            raise ValueError(
                f"{name} must not decrease on [0, {upper:g}] {unit}, but it falls "
                f"near {at:.4g} {unit} (refit the polynomial or use model: pwl)"
            )

    # ----------------------------------------------------------------- ratings
    @property
    def max_torque_nm(self) -> float:
        """Maximum brake torque T_b, N·m: the curve torque at ``max_current_a``.

        Piecewise-linear interpolation of the curve, for both models.
        """
        return float(
            np.interp(self.max_current_a, self.curve.current_array, self.curve.torque_array)
        )

    @property
    def drag_torque_nm(self) -> float:
        """Off-state drag, N·m: the curve torque at 0 A."""
        return float(self.curve.torque_nm[0])

    # ------------------------------------------------------------------- maps
    def current_for_torque_a(self, torque_nm: ArrayLike) -> np.ndarray:
        """Coil current needed for a brake torque.

        Parameters
        ----------
        torque_nm : array_like
            Wanted brake torque, N·m; only its magnitude matters and it is
            clipped to [0, T_b].

        Returns
        -------
        ndarray
            Current i >= 0, A, same shape as ``torque_nm``; 0 where the wanted
            magnitude is at or below the drag torque.  ``pwl``: inverse
            piecewise-linear interpolation of the curve.  ``poly5``:
            ``max(polyval(current_from_torque, |τ|), 0)``, at most
            ``max_current_a``.
        """
        magnitude = np.minimum(np.abs(np.asarray(torque_nm, dtype=float)), self.max_torque_nm)
        if self.model == "pwl":
            # the curve starts at (0 A, drag), so np.interp gives 0 A below the drag;
            # the cap only removes rounding at T_b (interp(T_b) may be max_current + 1 ulp)
            current = np.minimum(
                np.interp(magnitude, self.curve.torque_array, self.curve.current_array),
                self.max_current_a,
            )
        else:
            coefficients = self.current_from_torque
            assert coefficients is not None, "a poly5 brake has both fits (checked when built)"
            current = np.clip(np.polyval(coefficients, magnitude), 0.0, self.max_current_a)
            current = np.where(magnitude <= self.drag_torque_nm, 0.0, current)
        return np.asarray(current, dtype=float)

    def torque_at_current_nm(self, current_a: ArrayLike) -> np.ndarray:
        """Brake torque magnitude made at a coil current.

        Parameters
        ----------
        current_a : array_like
            Coil current, A; its magnitude is used (the MR effect does not
            depend on the current's sign), limited to ``max_current_a``.

        Returns
        -------
        ndarray
            Torque magnitude in [0, T_b], N·m, same shape as ``current_a``.
            ``pwl``: interpolation of the curve, so
            ``torque_at_current_nm(current_for_torque_a(m)) == m`` for
            drag <= m <= T_b.  ``poly5``: 0 where i == 0, otherwise
            ``clip(polyval(torque_from_current, i), 0, T_b)`` (thesis).
        """
        current = np.minimum(np.abs(np.asarray(current_a, dtype=float)), self.max_current_a)
        if self.model == "pwl":
            torque = np.interp(current, self.curve.current_array, self.curve.torque_array)
        else:
            coefficients = self.torque_from_current
            assert coefficients is not None, "a poly5 brake has both fits (checked when built)"
            torque = np.clip(np.polyval(coefficients, current), 0.0, self.max_torque_nm)
            torque = np.where(current == 0.0, 0.0, torque)
        return np.asarray(torque, dtype=float)

    def coil_power_w(self, current_a: ArrayLike) -> np.ndarray:
        """Electrical power dissipated in the coil.

        Parameters
        ----------
        current_a : array_like
            Coil current, A.

        Returns
        -------
        ndarray
            P = R·i², W, same shape as ``current_a``.
        """
        current = np.asarray(current_a, dtype=float)
        return np.asarray(self.coil_resistance_ohm * current * current)

    # ---------------------------------------------------------------- summary
    def ratings(self) -> dict[str, float]:
        """Key ratings: T_b, drag, max current and coil resistance."""
        return {
            "max_torque_nm": self.max_torque_nm,
            "drag_torque_nm": self.drag_torque_nm,
            "max_current_a": self.max_current_a,
            "resistance_ohm": self.coil_resistance_ohm,
        }

    def describe(self) -> str:
        """One line: T_b at max current, drag, coil resistance, model, mass and cost."""
        return (
            f"T_b {self.max_torque_nm:.4g} N*m at {self.max_current_a:g} A, "
            f"drag {self.drag_torque_nm:g} N*m, R {self.coil_resistance_ohm:g} ohm, "
            f"{len(self.curve.current_a)}-point curve, model {self.model}, "
            f"{self.mass_kg:g} kg, USD {self.cost_usd:g}"
        )
