"""Supply energy as the cost of a convex allocation program.

The ``supply_energy_j`` metric (:func:`sbwopt.metrics.supply_energy_j`) is, per
drive, ∫ max(0, R·i² − K_e·ω_m·i)/η_drive dt + P_standby·T.  In the variables of
the allocation programs (:mod:`sbwopt.allocation.lag`: brake current
Ĝ(c) from the envelope fill, the motor's handwheel torque u) it is convex:

- **Brake.** A brake only absorbs power, so its drive supplies the coil's
  copper loss: w·R_b·Ĝ(c)²/η_b per sample.
- **Motor.** With τ_e = f·u (f = 1/(N·κ) = √ρ on each side of u = 0, κ from the
  transmission's efficiency, :class:`~sbwopt.allocation.problem.MotorHalf`),
  i = τ_e/K_t and ω_m = N·ω,

      R·i² − K_e·ω_m·i = A·u² − B·u,   A = R·f²/K_t² (= the copper coefficient α),
                                        B = K_e·N·ω·f/K_t,

  so a sample costs w·max(0, A·u² − B·u)/η_drive: the positive part of a
  convex quadratic, which is convex.  Where η < 1 the programs split
  u = u⁺ − u⁻ (u⁺, u⁻ ≥ 0) and charge each part its own side's cost,
  max(0, A⁺·u⁺² − B⁺·u⁺) + max(0, A⁻·u⁻² + B⁻·u⁻).  Both costs are zero at 0
  and non-decreasing on [0, ∞), so a split with both parts positive never
  costs less than its net alone: the minimum over splits is the true cost.

The standby power P_standby·T is a constant of the design; it is added to the
program's value, not optimised.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .problem import AllocationProblem

__all__ = ["OBJECTIVES", "SupplyCoefficients", "supply_coefficients", "supply_expression"]

#: what an optimal allocation may minimise
OBJECTIVES = ("energy_j", "supply_energy_j")


@dataclass(frozen=True)
class SupplyCoefficients:
    """Per-sample coefficients of the supply cost of one problem (module docstring).

    Attributes
    ----------
    brake : ndarray
        w·R_b/η_b per sample, W/A²·s (zeros without a brake).
    quad, lin : tuple of ndarray
        Per motor side (u ≥ 0 only where η = 1; else u ≤ 0 part u⁻, then u ≥ 0
        part u⁺): w·A/η_d and w·B/η_d with B signed for that part's variable
        (cost w·max(0, quad·x² − lin·x)/... for x = u⁺, u⁻ or u), J/(N·m)² and J/(N·m).
    standby_j : float
        P_standby·T of the motor's and brake's drives, J.
    """

    brake: np.ndarray
    quad: tuple[np.ndarray, ...]
    lin: tuple[np.ndarray, ...]
    standby_j: float


def supply_coefficients(p: AllocationProblem) -> SupplyCoefficients:
    """The supply cost's coefficients for a problem (module docstring).

    Parameters
    ----------
    p : AllocationProblem
        The problem (its design, trace, weights, drivetrain and motor halves).

    Returns
    -------
    SupplyCoefficients
        One quadratic and one linear coefficient per motor variable: a single
        variable u where the problem has no halves, else (u⁻, u⁺).
    """
    design, n = p.design, p.n
    duration = p.trace.dt_s * max(n - 1, 0)
    standby = 0.0
    brake = np.zeros(n)
    if design.brake is not None:
        brake = p.w * p.r_brake / float(design.brake.drive_efficiency)
        standby += float(design.brake.standby_power_w) * duration
    quad: tuple[np.ndarray, ...] = ()
    lin: tuple[np.ndarray, ...] = ()
    mo = design.motor
    if mo is not None:
        scale = p.w / float(mo.drive_efficiency)
        standby += float(mo.standby_power_w) * duration
        ratio = float(p.train.ratio) if p.train is not None else 1.0
        omega = np.asarray(p.trace.steer_rate_rad_s, float)
        k = mo.emf_constant_v_s_per_rad * ratio * omega / mo.torque_constant_nm_per_a
        if p.halves:
            neg, pos = p.halves
            # u⁻ >= 0 stands for u = −u⁻: τ_e = −f⁻·u⁻, so −B·u = +K_e·N·ω·f⁻/K_t·u⁻
            quad = (scale * neg.alpha, scale * pos.alpha)
            lin = (-scale * k * np.sqrt(neg.rho), scale * k * np.sqrt(pos.rho))
        else:
            f = np.sqrt(np.broadcast_to(np.asarray(p.rho, float), (n,)))
            quad = (scale * np.broadcast_to(p.alpha, (n,)),)
            lin = (scale * k * f,)
    return SupplyCoefficients(brake=brake, quad=quad, lin=lin, standby_j=standby)


def supply_expression(
    p: AllocationProblem,
    current: Any,
    motor_vars: tuple[Any, ...],
    *,
    current_scale_a: float,
    torque_scale_nm: float,
    energy_scale_j: float,
) -> tuple[Any, float]:
    """The supply cost in a cvxpy program's scaled variables.

    Parameters
    ----------
    p : AllocationProblem
        The problem.
    current : cvxpy expression
        The brake current per sample over ``current_scale_a`` (None without a brake).
    motor_vars : tuple of cvxpy expressions
        The motor's handwheel torque over ``torque_scale_nm``: ``(u,)`` without
        halves, ``(u⁻, u⁺)`` with them (both >= 0), as in
        :func:`supply_coefficients`; ``()`` without a motor.
    current_scale_a, torque_scale_nm, energy_scale_j : float
        The program's scales, A, N·m and J.

    Returns
    -------
    expression, float
        The supply energy over ``energy_scale_j`` without the standby term, and
        the standby energy P_standby·T, J.
    """
    import cvxpy as cp

    co = supply_coefficients(p)
    terms = []
    if current is not None and p.design.brake is not None:
        terms.append(
            cp.sum_squares(
                cp.multiply(np.sqrt(co.brake * current_scale_a**2 / energy_scale_j), current)
            )
        )
    for x, q, b in zip(motor_vars, co.quad, co.lin, strict=True):
        qs = q * torque_scale_nm**2 / energy_scale_j
        bs = b * torque_scale_nm / energy_scale_j
        terms.append(cp.sum(cp.pos(cp.multiply(qs, cp.square(x)) - cp.multiply(bs, x))))
    expr = cp.sum(cp.hstack(terms)) if terms else cp.Constant(0.0)
    return expr, co.standby_j
