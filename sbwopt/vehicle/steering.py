"""The handwheel torque of the conventional steering (thesis eq. 11).

Reference (no assist)::

    τ_sw = (J_sw + g²·J_w)·dω/dt + g²·b_s·ω + g·c·F_yf

J_w and b_s sit at the road wheels and are reflected to the handwheel by g²
(physics-notes s1: b_s = 375 N·m·s/rad applied at the handwheel would give
650 N·m at 100 °/s).  With the hydraulic assist option on, the road-side load
``g²·J_w·dω/dt + g²·b_s·ω + g·c·F_yf`` is shared between the torsion bar and
the assist (:mod:`sbwopt.vehicle.assist`), and the driver feels
``J_sw·dω/dt + T_tb``.

With the steering friction option on (:mod:`sbwopt.vehicle.friction`), the
rack friction T_rack joins the road-side load (so the assist shares it) and
the column friction T_col is added to what the driver feels::

    T_load = g²·J_w·dω/dt + g²·b_s·ω + g·c·F_yf + T_rack(θ)
    τ_sw   = J_sw·dω/dt + T_tb(T_load) + T_col(θ)        (T_tb = T_load without assist)

Both frictions follow the handwheel angle θ from a relaxed start (0 N·m at
the first sample).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import UsageError
from .params import VehicleParams

__all__ = ["TorqueBreakdown", "handwheel_torque"]


@dataclass(frozen=True, eq=False)
class TorqueBreakdown:
    """The terms of the handwheel torque, N·m, sample by sample.

    Attributes
    ----------
    handwheel_inertia_nm : ndarray
        J_sw·dω/dt.
    road_wheel_inertia_nm : ndarray
        g²·J_w·dω/dt.
    damping_nm : ndarray
        g²·b_s(U)·ω.
    aligning_nm : ndarray
        g·c·F_yf.
    column_friction_nm : ndarray
        Column friction T_col, felt by the driver directly (zeros when off).
    rack_friction_nm : ndarray
        Rack and gear friction at the handwheel, T_rack, part of the load (zeros when off).
    load_nm : ndarray
        Road-side load at the pinion: road-wheel inertia + damping + aligning
        + rack friction.
    assist_nm : ndarray
        Torque supplied by the power assist (zeros when the assist is off).
    driver_nm : ndarray
        Torque the driver applies, τ_sw (the ``torque_nm`` of a trace).
    """

    handwheel_inertia_nm: np.ndarray
    road_wheel_inertia_nm: np.ndarray
    damping_nm: np.ndarray
    aligning_nm: np.ndarray
    column_friction_nm: np.ndarray
    rack_friction_nm: np.ndarray
    load_nm: np.ndarray
    assist_nm: np.ndarray
    driver_nm: np.ndarray


def handwheel_torque(
    vehicle: VehicleParams,
    speed_m_s: float,
    steer_rate_rad_s: np.ndarray,
    steer_accel_rad_s2: np.ndarray,
    front_force_n: np.ndarray,
    steer_angle_rad: np.ndarray | None = None,
) -> TorqueBreakdown:
    """Handwheel torque from the handwheel motion and the front axle force (eq. 11).

    Parameters
    ----------
    vehicle : VehicleParams
        Vehicle; ``vehicle.assist.enabled`` switches the hydraulic assist and
        ``vehicle.friction.enabled`` the steering friction.
    speed_m_s : float
        Forward speed U, m/s (selects the steering damping and the assist gain).
    steer_rate_rad_s : ndarray
        Handwheel rate ω, rad/s.
    steer_accel_rad_s2 : ndarray
        Handwheel acceleration dω/dt, rad/s².
    front_force_n : ndarray
        Front axle lateral force F_yf, N.
    steer_angle_rad : ndarray, optional
        Handwheel angle θ, rad, the path the friction follows; needed only
        when ``vehicle.friction.enabled``.

    Returns
    -------
    TorqueBreakdown
        With the assist and the friction off, ``driver_nm`` is exactly
        ``(J_sw + g²·J_w)·dω/dt + g²·b_s·ω + g·c·F_yf``.

    Raises
    ------
    UsageError
        If the friction is on and no angle of the rate's length is given.
    """
    omega = np.asarray(steer_rate_rad_s, dtype=float)
    omega_dot = np.asarray(steer_accel_rad_s2, dtype=float)
    f_yf = np.asarray(front_force_n, dtype=float)
    g = vehicle.steering_gain
    j_sw = vehicle.handwheel_inertia_kg_m2
    j_w = vehicle.road_wheel_inertia_kg_m2
    b_s = vehicle.steering_damping_nm_s_per_rad(speed_m_s)
    c = vehicle.trail_m
    handwheel_inertia = j_sw * omega_dot
    road_wheel_inertia = g**2 * j_w * omega_dot
    damping = g**2 * b_s * omega
    aligning = g * c * f_yf
    load = road_wheel_inertia + damping + aligning
    friction = vehicle.friction
    if friction.enabled:
        theta = _friction_path(steer_angle_rad, load.shape)
        column, rack = friction.column_torque_nm(theta), friction.rack_torque_nm(theta)
        load = load + rack
    else:
        column, rack = np.zeros_like(load), np.zeros_like(load)
    if vehicle.assist.enabled:
        bar = vehicle.assist.bar_torque_nm(load, speed_m_s)
        assist = load - bar
        driver = handwheel_inertia + bar
    else:
        assist = np.zeros_like(load)
        # the reference formula, evaluated as written in the thesis's eq. 11
        driver = (j_sw + g**2 * j_w) * omega_dot + g**2 * b_s * omega + g * c * f_yf
        if friction.enabled:
            driver = driver + rack
    if friction.enabled:
        driver = driver + column
    return TorqueBreakdown(
        handwheel_inertia_nm=handwheel_inertia,
        road_wheel_inertia_nm=road_wheel_inertia,
        damping_nm=damping,
        aligning_nm=aligning,
        column_friction_nm=column,
        rack_friction_nm=rack,
        load_nm=load,
        assist_nm=assist,
        driver_nm=driver,
    )


def _friction_path(steer_angle_rad, shape: tuple[int, ...]) -> np.ndarray:
    if steer_angle_rad is None:
        raise UsageError(
            "the steering friction follows the handwheel angle: steer_angle_rad "
            "is required when vehicle.friction is on",
            "handwheel_torque",
            "pass the angle the rate was derived from",
        )
    theta = np.asarray(steer_angle_rad, dtype=float)
    if theta.shape != shape or theta.ndim != 1:
        raise UsageError(
            f"steer_angle_rad must be 1-D with the rate's shape {shape}, got {theta.shape}",
            "handwheel_torque",
        )
    return theta
