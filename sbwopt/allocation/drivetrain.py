"""The drivetrain of a design seen from the handwheel: the terms every strategy shares.

A motor drives the handwheel through its transmission (ratio N, efficiency η,
input inertia J_in, Coulomb friction F; :data:`~sbwopt.components.DIRECT` when
the design has none), so the motor path contributes

    τ_M = u + p_M,    u = N·κ·τ_e,    p_M = N²·(J_rotor + J_in)·α + F·sgn(ω)

with τ_e the electromagnetic torque, κ = 1/η where τ_e·ω ≥ 0 and η otherwise
(:meth:`~sbwopt.components.Transmission.torque_factor`), and α the handwheel's
angular acceleration.  A brake behind a transmission of ratio N_b and
efficiency η_b always absorbs power, so its torque at the handwheel is its
shaft torque times c_b = N_b/η_b (its map, drag and T_b scale by c_b), and its
path adds p_B = N_b²·J_in,b·α + F_b·sgn(ω).  The passive terms p_M and p_B are
felt whatever the currents; every strategy moves them into the demand.

α is the derivative of the trace's steer rate, taken here and nowhere else
(:func:`handwheel_accel_rad_s2`).  With direct drives (or any stage with N = 1,
η = 1, no inertia and no friction, and a motor without rotor inertia) p_M and
p_B are exact zeros, c_b is 1 and u = τ_e, so every number is that of the
drivetrain-free model.

Two more terms belong to the design rather than to a strategy.  The rim of an
SBW handwheel has its own inertia J_hw (a study option, default 0): the driver
holding it supplies J_hw·α, so the parts render only τ_req − J_hw·α
(:func:`rendered_demand`).  And a transmission's backlash is lash the driver
feels at the handwheel: the design's ``backlash_deg`` is the motor stage's
plus the brake stage's, as the catalogue gives them at the output
(:func:`design_backlash_deg`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from ..components import Transmission
from ..design import Design
from ..trace import Trace

__all__ = [
    "Drivetrain",
    "drivetrain",
    "handwheel_accel_rad_s2",
    "rendered_demand",
    "design_backlash_deg",
    "MAX_HANDWHEEL_INERTIA_KG_M2",
]

#: largest handwheel inertia accepted, kg·m² (a steering wheel is about 0.02-0.05)
MAX_HANDWHEEL_INERTIA_KG_M2 = 1.0


def handwheel_accel_rad_s2(trace: Trace) -> np.ndarray:
    """The handwheel's angular acceleration α, rad/s², from the trace's steer rate.

    Second-order central differences inside and second-order one-sided
    differences at the ends (``numpy.gradient``, ``edge_order=2``; first order
    for two samples), as the trace's own rate is derived from its angle.

    Parameters
    ----------
    trace : Trace
        The demand.

    Returns
    -------
    ndarray
        α per sample, rad/s² (zeros for a single sample).
    """
    omega = np.asarray(trace.steer_rate_rad_s, float)
    if omega.size < 2:
        return np.zeros_like(omega)
    edge: Literal[1, 2] = 2 if omega.size >= 3 else 1
    return np.asarray(np.gradient(omega, trace.dt_s, edge_order=edge), float)


def rendered_demand(trace: Trace, handwheel_inertia_kg_m2: float) -> Trace:
    """The trace whose torque is what the parts must render: τ_req − J_hw·α.

    The driver's torque τ_req accelerates the handwheel's own rim (J_hw·α) and
    the parts behind it; the parts render the rest.  Allocating this trace is
    allocating the original one with a handwheel of inertia J_hw, and its PI,
    mean((τ_req − J_hw·α − τ_sbw)²), compares the torque the driver feels,
    τ_sbw + J_hw·α, with τ_req.

    Parameters
    ----------
    trace : Trace
        The demand.
    handwheel_inertia_kg_m2 : float
        J_hw, kg·m² (>= 0).

    Returns
    -------
    Trace
        ``trace`` itself for J_hw = 0 (so every number is unchanged), else a
        copy with the torque τ_req − J_hw·α (α from
        :func:`handwheel_accel_rad_s2`) and the same name.
    """
    j_hw = float(handwheel_inertia_kg_m2)
    if j_hw == 0.0:
        return trace
    torque = np.asarray(trace.torque_nm, float) - j_hw * handwheel_accel_rad_s2(trace)
    torque.setflags(write=False)
    return replace(trace, torque_nm=torque)


def design_backlash_deg(design: Design) -> float:
    """The lash a design's driver feels at the handwheel, deg.

    The ``backlash_deg`` of the motor's transmission plus that of the brake's
    (each as the catalogue gives it, at the output, i.e. at the handwheel); 0
    for direct drives and stages without a backlash figure.  The model has no
    backlash dynamics: this is a design property, like cost and mass, for
    objectives and constraints.

    Parameters
    ----------
    design : Design
        The parts and their transmissions.
    """
    total = 0.0
    if design.motor is not None:
        total += design.motor_stage.backlash_deg or 0.0
    if design.brake is not None:
        total += design.brake_stage.backlash_deg or 0.0
    return float(total)


@dataclass(frozen=True, eq=False)
class Drivetrain:
    """The drivetrain terms of one design on one trace.

    Attributes
    ----------
    motor_stage, brake_stage : Transmission
        The transmissions of the motor and brake (``DIRECT`` for direct drive).
    omega : ndarray
        Handwheel rate ω, rad/s.
    motor_passive_nm, brake_passive_nm : ndarray
        p_M and p_B, N·m (exact zeros without inertia and friction).
    motor_inertia_kg_m2, brake_inertia_kg_m2 : float
        Inertia of each path at the handwheel, kg·m².
    brake_scale : float
        c_b = N_b/η_b: handwheel torque per brake-shaft torque.
    """

    motor_stage: Transmission
    brake_stage: Transmission
    omega: np.ndarray
    motor_passive_nm: np.ndarray
    brake_passive_nm: np.ndarray
    motor_inertia_kg_m2: float
    brake_inertia_kg_m2: float
    brake_scale: float

    @property
    def ratio(self) -> float:
        """The motor's ratio N."""
        return float(self.motor_stage.ratio)

    @property
    def efficiency(self) -> float:
        """The motor transmission's efficiency η."""
        return float(self.motor_stage.efficiency)

    def em_torque_nm(self, u_nm: np.ndarray) -> np.ndarray:
        """The electromagnetic torque τ_e = u/(N·κ) for handwheel-side motor torques u, N·m."""
        return self.motor_stage.electromagnetic_torque_nm(u_nm, self.omega)

    def motor_speed_rad_s(self) -> np.ndarray:
        """The motor's speed N·ω, rad/s."""
        return self.motor_stage.motor_speed_rad_s(self.omega)


def _passive(stage: Transmission, inertia: float, omega: np.ndarray, accel) -> np.ndarray:
    out = np.zeros(omega.shape)
    if inertia > 0.0:
        out = out + inertia * accel()
    if stage.friction_nm > 0.0:
        out = out + stage.friction_torque_nm(omega)
    return out


def drivetrain(design: Design, trace: Trace) -> Drivetrain:
    """The :class:`Drivetrain` of ``design`` on ``trace``.

    Parameters
    ----------
    design : Design
        The parts and their transmissions.
    trace : Trace
        The demand (ω, and α from it where an inertia needs it).
    """
    omega = np.asarray(trace.steer_rate_rad_s, float)
    cache: list[np.ndarray] = []

    def accel() -> np.ndarray:
        if not cache:
            cache.append(handwheel_accel_rad_s2(trace))
        return cache[0]

    ms, bs = design.motor_stage, design.brake_stage
    zeros = np.zeros(omega.shape)
    if design.motor is not None:
        j_m = float(ms.reflected_inertia_kg_m2(design.motor.rotor_inertia_kg_m2 or 0.0))
        p_m = _passive(ms, j_m, omega, accel)
    else:
        j_m, p_m = 0.0, zeros
    if design.brake is not None:
        j_b = float(bs.reflected_inertia_kg_m2(design.brake.rotor_inertia_kg_m2 or 0.0))
        p_b = _passive(bs, j_b, omega, accel)
        scale = float(bs.ratio / bs.efficiency)
    else:
        j_b, p_b, scale = 0.0, zeros, 1.0
    return Drivetrain(
        motor_stage=ms,
        brake_stage=bs,
        omega=omega,
        motor_passive_nm=p_m,
        brake_passive_nm=p_b,
        motor_inertia_kg_m2=j_m,
        brake_inertia_kg_m2=j_b,
        brake_scale=scale,
    )
