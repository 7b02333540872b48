"""The allocation problem as a CasADi NLP solved by IPOPT: the general formulation.

Same problem as :mod:`sbwopt.allocation.problem` describes, written whole over
the trace, so that constraints coupling samples (the RMS torque limit; later
brake lag and rate limits) fit in.  Passivity is not a complementarity
condition: along a trace ω is known, so τ_b = s_i·m_i with m_i bounded below
by the drag and above by T_b is a sign bound per sample.

The brake's coil current enters through an epigraph variable c_i ≥ 0 with one
linear constraint per segment of the map, c_i ≥ a_k + σ_k·m_i, and the energy
R_b·c_i².  For a brake whose current rises ever faster with torque (a
saturating brake: G convex) this is exact and smooth, so IPOPT takes Newton
steps with exact Hessians.  A measured curve with small wiggles (the thesis's
LORD curve has three) has a non-convex G; the constraints then describe G's
lower convex envelope, the NLP solves that slightly optimistic problem, and the
post-process reports the true currents and energy of the torques it chose
together with the certified gap between the two (``relaxation_gap_j``: the
true optimum lies within it).

The sections follow CasADi's ``race_car.py`` example: variables, objective,
constraints, initial guess, solve, post-process.

A solve that IPOPT does not finish (its iteration limit, its time limit
:data:`NLP_TIME_LIMIT_S`, restoration failure, a detected infeasibility) is
not an exception: :func:`solve_nlp` returns IPOPT's last iterate, clipped to
the bounds (or the initial guess where that iterate is not finite), with
``converged`` false and ``status`` ``"solver_failed:<IPOPT's word>"``
(``"solver_failed:time_limit"`` for the time limit).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .problem import AllocationProblem, brake_envelope

__all__ = [
    "NlpSolution",
    "solve_nlp",
    "IPOPT_OPTIONS",
    "NLP_TIME_LIMIT_S",
    "NLP_MAX_ITER",
    "FAILED_PREFIX",
    "IPOPT_SUCCESS",
]

#: wall-clock limit of one IPOPT solve, s
NLP_TIME_LIMIT_S = 30.0
#: iteration limit of one IPOPT solve (a converging solve takes a few dozen)
NLP_MAX_ITER = 500
#: prefix of the status of a solve IPOPT did not finish
FAILED_PREFIX = "solver_failed:"

#: IPOPT settings: tight tolerance, quiet, bounded in iterations and time
IPOPT_OPTIONS: dict[str, bool | int | float | str] = {
    "ipopt.tol": 1e-10,
    "ipopt.constr_viol_tol": 1e-10,
    "ipopt.max_iter": NLP_MAX_ITER,
    "ipopt.max_wall_time": NLP_TIME_LIMIT_S,
    "ipopt.print_level": 0,
    "print_time": False,
    "ipopt.sb": "yes",
    "error_on_fail": False,
}

#: IPOPT's return statuses that count as solved, and the status each gives the result
IPOPT_SUCCESS = {"Solve_Succeeded": "optimal", "Solved_To_Acceptable_Level": "optimal_inaccurate"}
_TIME_LIMIT = {"Maximum_WallTime_Exceeded", "Maximum_CpuTime_Exceeded"}


@dataclass(frozen=True)
class NlpSolution:
    """Brake magnitudes m (N·m), motor torques τ_m (N·m) and IPOPT's report.

    ``status`` is ``"optimal"`` or ``"optimal_inaccurate"`` when ``converged``,
    else ``"solver_failed:<word>"`` and m, τ_m are the best finite point IPOPT had.
    """

    m: np.ndarray
    tau_m: np.ndarray
    status: str
    return_status: str
    iterations: int
    pi_nm2: float
    energy_j: float
    relaxation_gap_j: float
    converged: bool = True


def _envelope_segments(p: AllocationProblem) -> tuple[np.ndarray, np.ndarray]:
    """Intercepts a_q (A) and slopes σ_q (A/(N·m)) of the envelope of the brake's map."""
    assert p.design.brake is not None
    ex, ey, _ = brake_envelope(p.design.brake)
    if p.brake_scale != 1.0:  # the map at the handwheel, through the brake's transmission
        ex = ex * p.brake_scale
    sig = np.diff(ey) / np.diff(ex)
    return ey[:-1] - sig * ex[:-1], sig


def solve_nlp(
    p: AllocationProblem,
    pi_target_nm2: float | None = None,
    options: dict | None = None,
    least_error: bool = False,
    x0: tuple[np.ndarray, np.ndarray] | None = None,
) -> NlpSolution:
    """Solve the allocation NLP with IPOPT.

    Parameters
    ----------
    p : AllocationProblem
        The arrays of the problem.
    pi_target_nm2 : float, optional
        PI bound to impose instead of ``p.pi_max_nm2``, (N·m)².
    options : dict, optional
        Extra IPOPT/CasADi options (e.g. ``{"ipopt.max_wall_time": 5.0}``).
    least_error : bool
        Minimise the PI instead of the energy, without a PI bound (the brake's
        current, which the PI does not depend on, is then left out).
    x0 : (m, tau_m), optional
        Initial guess, N·m (default: the brake toward the demand, the motor the rest).

    Returns
    -------
    NlpSolution
        ``converged`` false and ``status`` ``"solver_failed:<word>"`` where IPOPT
        did not finish; never raises for a failed solve.
    """
    import casadi as ca

    n = p.n
    budget = p.pi_max_nm2 if pi_target_nm2 is None else pi_target_nm2
    zeros = ca.DM.zeros(n)
    # the coil current enters the energy only: without it (least error) an epigraph
    # variable would be free above, and IPOPT's steps in it unbounded
    with_current = p.has_brake and not least_error
    # ---- variables: brake magnitude m_i, coil current c_i (epigraph), motor torque τ_m,i
    # where η < 1 the motor's cost differs on the two sides of u = 0: u = u⁺ − u⁻ with
    # u⁺, u⁻ >= 0 and each side's coefficient (at the optimum one of them is 0)
    split = p.has_motor and bool(p.halves)
    m = ca.SX.sym("m", n) if p.has_brake else zeros
    c = ca.SX.sym("c", n) if with_current else zeros
    tm: ca.SX | ca.DM
    if split:
        up, un = ca.SX.sym("u_pos", n), ca.SX.sym("u_neg", n)
        tm = up - un
    else:
        tm = ca.SX.sym("tau_m", n) if p.has_motor else zeros
    x_parts, lbx, ubx = [], [], []
    if p.has_brake:
        x_parts.append(m)
        lbx.append(p.m_lo)
        ubx.append(np.full(n, p.m_hi))
    if with_current:
        x_parts.append(c)
        lbx.append(np.zeros(n))
        ubx.append(np.full(n, np.inf))
    if split:
        # u⁺ − u⁻ then spans exactly [t_lo, t_hi]
        x_parts += [up, un]
        lbx += [np.maximum(p.t_lo, 0.0), np.maximum(-p.t_hi, 0.0)]
        ubx += [np.maximum(p.t_hi, 0.0), np.maximum(-p.t_lo, 0.0)]
    elif p.has_motor:
        x_parts.append(tm)
        lbx.append(p.t_lo)
        ubx.append(p.t_hi)
    x = ca.vertcat(*x_parts)
    # ---- objective: electrical energy (trapezoid weights), J; or the PI, scaled
    resid = p.e - p.s * m - tm
    f: ca.SX | int = 0
    if with_current:
        f = f + ca.dot(p.w * p.r_brake, c * c)
    if split:
        neg, pos = p.halves
        f = f + ca.dot(p.w * pos.alpha, up * up) + ca.dot(p.w * neg.alpha, un * un)
    elif p.has_motor:
        f = f + ca.dot(p.w * p.alpha, tm * tm)
    if least_error:
        f = ca.dot(resid, resid) / n / (float(np.mean(p.e**2)) or 1.0)
    # ---- constraints: PI budget (scaled by the budget), RMS motor torque, current epigraph
    pi_ref = max(budget, 1e-12 * float(np.mean(p.e**2)), 1e-300)
    g_parts = [ca.dot(resid, resid) / n / pi_ref]
    lbg = [np.array([-np.inf])]
    ubg = [np.array([np.inf if least_error else budget / pi_ref])]
    if p.has_motor and p.rms_limit_nm is not None:  # on τ_e: τ_e² = ρ·u²
        if split:
            neg, pos = p.halves
            sq = ca.dot(pos.rho, up * up) + ca.dot(neg.rho, un * un)
        elif np.all(np.asarray(p.rho) == 1.0):
            sq = ca.dot(tm, tm)
        else:
            sq = ca.dot(tm, tm) * float(np.asarray(p.rho).max())
        g_parts.append(sq / n / p.rms_limit_nm**2)
        lbg.append(np.array([-np.inf]))
        ubg.append(np.array([1.0]))
    if p.has_motor and p.output_rms_limit_nm is not None:  # on the path's torque u + p_M
        passive = p.train.motor_passive_nm if p.train is not None else np.zeros(n)
        tm_out = tm + passive if passive.any() else tm
        g_parts.append(ca.dot(tm_out, tm_out) / n / p.output_rms_limit_nm**2)
        lbg.append(np.array([-np.inf]))
        ubg.append(np.array([1.0]))
    if with_current:
        env_a, env_sig = _envelope_segments(p)
        for a_k, s_k in zip(env_a, env_sig, strict=True):
            g_parts.append(c - s_k * m)
            lbg.append(np.full(n, a_k))
            ubg.append(np.full(n, np.inf))
    # ---- initial guess: the brake toward the demand, the motor the rest (not the fast path)
    if x0 is None:
        m0 = np.clip(np.maximum(p.s * p.e, 0.0), p.m_lo, p.m_hi) if p.has_brake else np.zeros(n)
        t0 = np.clip(p.e - p.s * m0, p.t_lo, p.t_hi) if p.has_motor else np.zeros(n)
    else:
        m0 = np.clip(np.asarray(x0[0], float), p.m_lo, p.m_hi) if p.has_brake else np.zeros(n)
        t0 = np.clip(np.asarray(x0[1], float), p.t_lo, p.t_hi) if p.has_motor else np.zeros(n)
    guess = []
    if p.has_brake:
        guess.append(m0)
    if with_current:
        guess.append(p.brake_current(m0))
    if split:
        guess += [np.maximum(t0, 0.0), np.maximum(-t0, 0.0)]
    elif p.has_motor:
        guess.append(t0)
    # ---- solve
    opts = dict(IPOPT_OPTIONS)
    opts.update(options or {})
    solver = ca.nlpsol("allocation", "ipopt", {"x": x, "f": f, "g": ca.vertcat(*g_parts)}, opts)
    try:
        sol = solver(
            x0=np.concatenate(guess),
            lbx=np.concatenate(lbx),
            ubx=np.concatenate(ubx),
            lbg=np.concatenate(lbg),
            ubg=np.concatenate(ubg),
        )
        stats = solver.stats()
        ret = str(stats.get("return_status", "unknown"))
        xs = np.asarray(sol["x"], float).ravel()
        f_val = float(sol["f"])
    except RuntimeError:  # an evaluation error inside CasADi: no iterate to report
        stats, ret, xs, f_val = {}, "exception", np.concatenate(guess), np.nan
    converged = ret in IPOPT_SUCCESS
    if converged:
        status = IPOPT_SUCCESS[ret]
    else:
        status = FAILED_PREFIX + ("time_limit" if ret in _TIME_LIMIT else ret)
    if not np.isfinite(xs).all():
        xs, converged, status = np.concatenate(guess), False, FAILED_PREFIX + "non_finite"
    # ---- post-process: true currents and energy of the chosen torques
    m_val = np.zeros(n)
    t_val = np.zeros(n)
    k = 0
    if p.has_brake:
        m_val = np.clip(xs[:n], p.m_lo, p.m_hi)
        k = 2 * n if with_current else n
    if split:
        t_val = np.clip(xs[k : k + n] - xs[k + n : k + 2 * n], p.t_lo, p.t_hi)
    elif p.has_motor:
        t_val = np.clip(xs[k : k + n], p.t_lo, p.t_hi)
    energy = p.energy(m_val, t_val)
    gap = max(energy - f_val, 0.0) if converged and not least_error else 0.0
    return NlpSolution(
        m=m_val,
        tau_m=t_val,
        status=status,
        return_status=ret,
        iterations=int(stats.get("iter_count", -1)),
        pi_nm2=p.pi(m_val, t_val),
        energy_j=energy,
        relaxation_gap_j=gap,
        converged=converged,
    )
