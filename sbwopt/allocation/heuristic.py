"""The thesis's sign-of-power heuristic (thesis Figure 33 and appendix code).

Per sample, with τ_aug = τ_req − k·θ and P = τ_aug·ω:

- motor present and (P < 0 or no brake): τ_m = τ_aug (not clamped);
- brake present and P ≥ 0: τ_b = sign(τ_aug)·min(|τ_aug|, T_b), made by the
  current the brake's torque map gives for that torque;
- otherwise the part is off.

A brake with off-state drag (curve torque at 0 A above zero) keeps dragging
while the wheel turns: where it is off it still makes sign(ω)·drag, and where
it is on it cannot make less than the drag.  With a motor present the motor
covers the drag where it runs (τ_m = τ_aug − τ_b); without drag this is the
thesis rule exactly.  At ω = 0 the brake holds any |τ| ≤ T_b of either sign.
T_b and the map end at the brake's current cap: ``max_current_a``, or V/R
where its ``supply_voltage_v`` allows less (:mod:`sbwopt.allocation.supply`).
A design whose motor torque exceeds the motor's peak rating is infeasible.

Drivetrain (docs/drivetrain.md): the brake path's passive torque p_B (its
transmission's reflected inertia and friction) is always there, like the
spring's, so the rule works on the augmented demand d = τ_req − k·θ − p_B and
the brake's map at the handwheel (torques × N_b/η_b).  Where the motor runs it
also cancels its own path's inertia and friction: it makes u = d − τ_b − p_M,
so that its path renders d − τ_b; where the rule leaves it off (τ_e = 0) its
path still renders p_M.  The motor's current is τ_e/K_t with τ_e = u/(N·κ).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design import Design
from ..trace import Trace
from .drivetrain import drivetrain
from .ratings import rating_violations
from .result import AllocationResult
from .supply import supply_limited

__all__ = ["allocate_heuristic", "passive_share", "heuristic_result", "PassiveShare"]


@dataclass(frozen=True, eq=False)
class PassiveShare:
    """What the spring and brake of a heuristic design make, and what is left for a motor.

    The thesis rule sorts samples by the sign of P = τ_aug·ω, which does not
    depend on the motor, so one :class:`PassiveShare` serves every motor that
    could join a given spring and brake: the motor makes ``motor_torque_nm``
    whatever its catalogue entry (the rule does not clamp it).
    """

    spring_torque_nm: np.ndarray
    brake_torque_nm: np.ndarray
    brake_current_a: np.ndarray
    motor_torque_nm: np.ndarray
    #: samples where the rule runs the motor (None: every sample with a motor torque)
    motor_on: np.ndarray | None = None


def passive_share(design: Design, trace: Trace) -> PassiveShare:
    """Spring and brake torques of the heuristic, and the motor torque it would ask for.

    ``design.motor`` is ignored except for whether the brake is present (the
    motor covers every sample without a brake, the P < 0 samples with one).
    ``brake_torque_nm`` is the brake path's torque at the handwheel (with its
    transmission's passive terms); ``motor_torque_nm`` the torque the motor
    path is asked to render at the handwheel where it runs (``motor_on``).
    """
    theta = np.asarray(trace.steer_angle_rad)
    omega = np.asarray(trace.steer_rate_rad_s)
    tau_req = np.asarray(trace.torque_nm)
    n = trace.n
    zeros = np.zeros(n)

    tau_s = design.spring.torque_nm(theta) if design.spring is not None else zeros
    tau_aug = tau_req - tau_s
    # the brake as its coil supply lets it work (current at most V/R)
    brake = supply_limited(design.brake) if design.brake is not None else None
    p_b = zeros
    scale = 1.0
    if brake is not None and (design.brake_transmission is not None or brake.rotor_inertia_kg_m2):
        train = drivetrain(
            Design(brake=brake, brake_transmission=design.brake_transmission), trace
        )
        scale = train.brake_scale
        if train.brake_passive_nm.any():
            p_b = train.brake_passive_nm
            tau_aug = tau_aug - p_b
    # the sign of P = τ_aug·ω from the signs (a product can underflow to -0.0)
    power = np.sign(tau_aug) * np.sign(omega)

    tau_b = zeros
    i_b = zeros
    if brake is not None:
        on = power >= 0.0
        moving = omega != 0.0
        top, drag = brake.max_torque_nm, brake.drag_torque_nm
        if scale != 1.0:
            top, drag = top * scale, drag * scale
        wanted = np.minimum(np.abs(tau_aug), top)
        i_b = np.where(
            on, brake.current_for_torque_a(wanted if scale == 1.0 else wanted / scale), 0.0
        )
        made = brake.torque_at_current_nm(i_b)
        if scale != 1.0:
            made = made * scale
        # static wheel: the brake holds any torque up to T_b without current below the drag
        made = np.where(on & ~moving & (wanted <= drag), wanted, made)
        sign = np.where(moving, np.sign(omega), np.sign(tau_aug))
        tau_b = np.where(on | moving, sign * made, 0.0)
        motor_on = power < 0.0
        tau_m = np.where(motor_on, tau_aug - tau_b, 0.0)
        if p_b is not zeros:
            tau_b = tau_b + p_b
    else:
        tau_m = tau_aug
        motor_on = np.ones(n, bool)
    return PassiveShare(
        spring_torque_nm=np.asarray(tau_s, dtype=float),
        brake_torque_nm=np.asarray(tau_b, dtype=float),
        brake_current_a=np.asarray(i_b, dtype=float),
        motor_torque_nm=np.asarray(tau_m, dtype=float),
        motor_on=motor_on,
    )


def heuristic_result(design: Design, trace: Trace, share: PassiveShare) -> AllocationResult:
    """The heuristic's :class:`AllocationResult` for ``design`` from a precomputed share."""
    n = trace.n
    motor = design.motor
    tau_e = None
    if motor is not None:
        tau_m = share.motor_torque_nm
        train = drivetrain(Design(motor=motor, transmission=design.transmission), trace)
        st = train.motor_stage
        if train.motor_passive_nm.any() or st.ratio != 1.0 or st.efficiency != 1.0:
            on = share.motor_on if share.motor_on is not None else np.ones(n, bool)
            # where it runs the motor also cancels its path's inertia and friction
            u = np.where(on, tau_m - train.motor_passive_nm, 0.0)
            tau_e = train.em_torque_nm(u)
            tau_m = u + train.motor_passive_nm
            i_m = motor.current_a(tau_e)
        else:
            i_m = motor.current_a(tau_m)
    else:
        tau_m = np.zeros(n)
        i_m = np.zeros(n)
    violations = rating_violations(
        design, trace, tau_m, i_m, share.brake_current_a, em_torque_nm=tau_e
    )
    return AllocationResult(
        design=design,
        trace=trace,
        strategy="heuristic",
        spring_torque_nm=share.spring_torque_nm,
        brake_torque_nm=share.brake_torque_nm,
        motor_torque_nm=tau_m,
        brake_current_a=share.brake_current_a,
        motor_current_a=i_m,
        status="ok",
        feasible=not violations,
        violations=violations,
        pi_budget_met=None,
    )


def allocate_heuristic(design: Design, trace: Trace) -> AllocationResult:
    """Allocate a trace's torque by the thesis's sign-of-power rule.

    Parameters
    ----------
    design : Design
        Spring, brake and motor (each optional, at least one present).
    trace : Trace
        The demand: θ (rad), ω (rad/s) and τ_req (N·m) per sample.

    Returns
    -------
    AllocationResult
        Part torques and currents with ``strategy="heuristic"``, ``status="ok"``,
        and ``feasible`` false where a rating is broken (``violations`` says which).
    """
    return heuristic_result(design, trace, passive_share(design, trace))
