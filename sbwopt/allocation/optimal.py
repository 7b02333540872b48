"""Optimal allocation: least electrical energy within a PI budget.

:func:`allocate_optimal` builds the :class:`~sbwopt.allocation.problem.AllocationProblem`
and solves it with the separable fast path where no constraint couples the
samples beyond the PI budget (exact for convex brake maps, with a certified
duality gap otherwise), with the motor's RMS limit dualised by a second
multiplier where it has one, or with the CasADi NLP
(:mod:`sbwopt.allocation.nlp`) where that cannot settle it or when asked.

Where the budget cannot be met, the least-error allocation is returned with
``pi_budget_met`` false; under an RMS limit it is computed exactly
(:func:`~sbwopt.allocation.separable.least_error_rms`), never by IPOPT.  A
solve IPOPT does not finish is not an exception: the result carries
``status`` ``"solver_failed:<IPOPT's word>"``, is infeasible, and holds the
best finite point IPOPT had.  A result whose PI or energy is not a finite
number is infeasible too, with status ``"non_finite"``
(:class:`~sbwopt.allocation.result.AllocationResult`).
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from ..design import Design
from ..errors import UsageError
from ..trace import Trace
from .nlp import FAILED_PREFIX, solve_nlp
from .problem import AllocationProblem
from .result import AllocationResult
from .separable import least_error, least_error_rms, solve_separable, solve_separable_rms

__all__ = ["allocate_optimal", "METHODS"]

#: solution methods of :func:`allocate_optimal`
METHODS = ("auto", "fast", "casadi")

#: relative slack within which a least-error PI counts as meeting the budget
_PI_RTOL = 1e-10


def allocate_optimal(
    design: Design,
    trace: Trace,
    pi_max_nm2: float,
    method: Literal["auto", "fast", "casadi"] = "auto",
    mu_hint: float | None = None,
) -> AllocationResult:
    """Allocate with least electrical energy subject to ``pi_nm2 <= pi_max_nm2``.

    Parameters
    ----------
    design : Design
        Spring, brake and motor (each optional).
    trace : Trace
        The demand.
    pi_max_nm2 : float
        PI budget, (N·m)² (0 asks for the least-error allocation).
    method : {"auto", "fast", "casadi"}
        ``auto`` takes the fast path (with the motor's RMS limit dualised by a
        second multiplier where it has one) and falls back to the NLP where
        that cannot settle the problem; ``fast`` insists on the fast path;
        ``casadi`` solves the NLP wherever the budget is within reach.
    mu_hint : float, optional
        Fast path only: a PI multiplier to start the search from (the
        ``info["pi_multiplier"]`` of a similar design); changes speed, not results
        beyond the search tolerance.

    Returns
    -------
    AllocationResult
        ``strategy="optimal"``; ``status`` ``"optimal"`` (or IPOPT's
        ``"optimal_inaccurate"``), ``"solver_failed:<word>"`` where IPOPT did
        not finish (the result is then infeasible), or ``"non_finite"``;
        ``pi_budget_met``; and ``info`` with the method, iterations and the PI
        multiplier and duality gap (fast path) or the relaxation gap and IPOPT's
        return status (CasADi).

    Raises
    ------
    UsageError
        For an unknown method or a negative budget, or ``fast`` where the fast
        path cannot settle an RMS-limited problem.
    """
    if method not in METHODS:
        raise UsageError(
            f"unknown method {method!r}", "method", f"use one of {', '.join(METHODS)}"
        )
    p = AllocationProblem.build(design, trace, pi_max_nm2)
    sol = None
    status = "optimal"
    reach, reachable = None, True
    if p.coupled or method == "casadi":  # the fast path finds the least error by itself
        reach = least_error_rms(p) if p.coupled else least_error(p)
        pi_min = p.pi(*reach)
        reachable = pi_max_nm2 >= pi_min * (1 - _PI_RTOL)
    if p.coupled and not reachable:
        # the least-error allocation is the answer: no solver needed
        assert reach is not None, "a coupled problem has its least-error allocation"
        m, tau_m, met = reach[0], reach[1], False
        info = {
            "method": "fast",
            "iterations": 0,
            "pi_multiplier": float("inf"),
            "budget_active": True,
            "duality_gap_j": 0.0,
        }
    else:
        if method in ("auto", "fast"):
            sol = solve_separable_rms(p) if p.coupled else solve_separable(p, mu_hint=mu_hint)
            if sol is None and method == "fast":
                assert design.motor is not None, "only a motor's RMS limit couples the samples"
                raise UsageError(
                    f"motor {design.motor.id}: with its continuous-torque (RMS) "
                    "limit the fast path does not settle this problem",
                    "method",
                    "use method='casadi' or method='auto'",
                )
        if sol is not None:
            m, tau_m, met = sol.m, sol.tau_m, sol.pi_budget_met
            info = sol.info()
        else:
            # no fast-path answer: the problem is coupled or the method is casadi, and either
            # way the least-error allocation is known
            assert reach is not None, "the least-error allocation precedes the NLP"
            met = reachable
            target = pi_max_nm2 if met else pi_min * (1 + 1e-7) + 1e-15
            # start from the least-error allocation: it meets every constraint
            nsol = solve_nlp(p, pi_target_nm2=target, x0=reach)
            m, tau_m, status = nsol.m, nsol.tau_m, nsol.status
            info = {
                "method": "casadi",
                "iterations": nsol.iterations,
                "return_status": nsol.return_status,
                "relaxation_gap_j": nsol.relaxation_gap_j,
            }
            if not nsol.converged and not met:
                # the least-error allocation is itself the fallback the budget asks for
                m, tau_m, status = reach[0], reach[1], "optimal"
                info["nlp_status"] = nsol.status
    failure = None
    if status.startswith(FAILED_PREFIX):
        met = False
        failure = (
            f"IPOPT did not finish the allocation "
            f"({info.get('return_status', status)}); the torques are "
            "the best finite point it had, not a solution"
        )
    return p.to_result(
        p.s * m if p.has_brake else np.zeros(p.n),
        p.brake_current(m) if p.has_brake else np.zeros(p.n),
        tau_m,
        status=status,
        pi_budget_met=bool(met),
        info=info,
        failure=failure,
    )
