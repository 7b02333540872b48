"""Optimal allocation that minimises the supply energy within the PI budget.

``allocate(..., "optimal", minimise="supply_energy_j")``.  The supply energy
(:func:`sbwopt.metrics.supply_energy_j`) counts the work a motor delivers as
well as its copper loss, credits no regeneration, and divides each drive's
draw by its efficiency.  A motor the driver back-drives therefore draws
nothing from the supply while its copper loss stays below the power the driver
puts in: the cheapest allocation is no longer the copper-optimal one
(docs/drivetrain.md, *Minimising supply energy*).

The problem is convex on the brake's envelope Ĝ
(:mod:`sbwopt.allocation.supply_cost`), but its cost is not separable into
the per-sample quadratics of the copper fast path, so it is solved as one
convex program over the whole trace: the program of
:func:`~sbwopt.allocation.lag.solve_lagged` with the supply cost, with the
brake's lag where the design and ``brake_lag`` ask for it and without
(a = 0) otherwise; Clarabel through cvxpy.  The result's currents are the
brake's true map at the commanded torques; ``info["convex_energy_j"]`` is the
program's supply energy on the envelope, equal to ``metrics.supply_energy_j``
for a convex (saturating) map and a lower bound of the true optimum otherwise
(``info["relaxation_gap_j"]``).  The copper-energy polish of non-convex maps
(:mod:`sbwopt.allocation.lag_polish`) does not apply to this cost.
"""

from __future__ import annotations

import numpy as np

from ..design import Design
from ..trace import Trace
from .lag import PI_RTOL, lag_coefficient, solve_lagged
from .optimal import allocate_optimal
from .problem import AllocationProblem
from .result import AllocationResult

__all__ = ["allocate_supply_optimal"]


def allocate_supply_optimal(
    design: Design, trace: Trace, pi_max_nm2: float, *, brake_lag: bool = False
) -> AllocationResult:
    """Least supply energy with the PI at most ``pi_max_nm2`` (module docstring).

    Parameters
    ----------
    design : Design
        Spring, brake and motor (each optional).  Without a brake or a motor no
        current flows: the result is :func:`allocate_optimal`'s.
    trace : Trace
        The demand.
    pi_max_nm2 : float
        PI budget, (N·m)² (0 asks for the least-error allocation).
    brake_lag : bool
        Let a brake with a ``response_time_s`` lag its current.

    Returns
    -------
    AllocationResult
        ``strategy="optimal"``; ``info`` with ``method`` ``"supply_convex"``,
        ``minimise`` ``"supply_energy_j"``, ``lag``, ``convex_energy_j`` (the
        program's supply energy, J), ``relaxation_gap_j`` and ``iterations``.

    Raises
    ------
    UsageError
        For a negative budget.
    SolverError
        When Clarabel fails on the program and on its least-error fallback.
    """
    p = AllocationProblem.build(design, trace, pi_max_nm2)
    if not (p.has_brake or p.has_motor):
        return allocate_optimal(design, trace, pi_max_nm2)
    lag = 0.0
    if brake_lag and design.brake is not None and design.brake.response_time_s is not None:
        lag = lag_coefficient(trace.dt_s, design.brake.response_time_s)
    sol = solve_lagged(p, lag, objective="supply_energy_j")
    failed = sol.status not in ("optimal", "optimal_inaccurate")
    resid = p.e - sol.brake_nm - sol.tau_m
    pi = float(np.mean(resid * resid))
    met = sol.pi_budget_met and not failed and pi <= pi_max_nm2 * (1 + PI_RTOL) + 1e-12
    i_b = p.brake_current(sol.commanded_nm) if p.has_brake else np.zeros(p.n)
    result = p.to_result(
        sol.brake_nm,
        i_b,
        sol.tau_m,
        status=("solver_failed:" + sol.status) if failed else sol.status,
        pi_budget_met=bool(met),
        info={
            "method": "supply_convex",
            "minimise": "supply_energy_j",
            "lag": lag,
            "iterations": sol.iterations,
            "convex_energy_j": sol.convex_energy_j,
        },
        failure=(f"Clarabel did not finish the allocation ({sol.status})" if failed else None),
    )
    result.info["relaxation_gap_j"] = max(
        result.metrics.supply_energy_j - sol.convex_energy_j, 0.0
    )
    return result
