"""Brake lag and supply voltage: the brake's torque follows its current through a first-order lag.

**Model.**  An MR brake with a response time T (catalogue ``response_time_s``)
does not make the torque of its static map at once.  With c_k = map(i_k) the
static torque magnitude of the current commanded for sample k (the drag at
0 A), the magnitude m follows

    m_k = a·m_{k−1} + (1 − a)·c_k,     a = exp(−Δt/T),     m_{−1} = m0,

the exact step response of a first-order lag to a current held for one
sample step: the current of sample k acts over the step that ends at sample
k, and m_k is the magnitude at its end.  (This is the recursion
m[k+1] = a·m[k] + (1 − a)·map(i[k]) with the magnitude rendered at sample k
being the state after i[k] has acted; so T → 0 gives m = c, the lag-free
model, and a unit step from rest gives m_k = 1 − a^(k+1).)  While the wheel
turns the brake's torque is sgn(ω_k)·m_k; at standstill it holds any torque
of magnitude at most m_k.  The brake starts off and settled: m0 is its drag.
A coil supply of ``supply_voltage_v`` V bounds the current to
i ≤ min(max_current_a, V/R), so c ≤ map(min(max_current_a, V/R)).

**The lagged optimal allocation** (:func:`allocate_lagged_optimal`) is, over
the whole trace, with the notation of :mod:`sbwopt.allocation.problem`:

    minimise   Σ_k w_k·[R_b·Ĝ(c_k)² + α·τ_m,k²]
    subject to m_k − a·m_{k−1} = (1 − a)·c_k,   drag ≤ c_k ≤ map(i_cap)
               τ_b,k = s_k·m_k (ω_k ≠ 0),   |τ_b,k| ≤ m_k (ω_k = 0)
               τ_lo,k ≤ τ_m,k ≤ τ_hi,k,   (1/n)·Σ_k ρ·τ_m,k² ≤ T_cont²
               (1/n)·Σ_k (e_k − τ_b,k − τ_m,k)² ≤ PI_max

with Ĝ the lower convex envelope of the current against torque
(:func:`~sbwopt.allocation.problem.brake_envelope`, of the map up to the
capped current).  Ĝ(c) enters as a fill of the envelope's segments,
c = Σ_q δ_q, 0 ≤ δ_q ≤ L_q, current Σ_q σ_q·δ_q (the optimum fills the
cheapest segments first, the slopes σ_q increase, so this is Ĝ(c) with no
epigraph variable).  The program is convex, solved by Clarabel through cvxpy.
Its value (``info["convex_energy_j"]``) is a lower bound of the lagged
problem on the true map G, since Ĝ ≤ G.  Read on G, the program's commanded
torques cost the unpolished exact energy (``info["unpolished_energy_j"]``),
at most ``envelope_ratio**2`` times the convex value.  For a convex map (a
saturating brake) the two agree to the solver's accuracy and the program's
allocation is the result (``info["polish"]`` ``"skipped: convex map"``:
the relaxation gap is within :data:`GAP_RTOL` of the energy).

**The polish.**  Where the gap is larger, the map is not convex on the
commanded torques, and :func:`~sbwopt.allocation.lag_polish.polish_lagged`
re-solves the same program (recursion, holding, motor bounds, RMS ratings,
PI budget) on the exact map with CasADi/IPOPT, from the convex solution (a
``pwl`` map with its kinks smoothed, a ``poly5`` map through its polynomial;
that module's docstring says why).  Its allocation, the recursion recomputed
from its commands, replaces the convex one only if it meets the budget
(within :data:`PI_RTOL`), the RMS ratings (within :data:`PI_RTOL`) and the
bounds, and its energy on G is lower by more than :data:`GAP_RTOL`
(``"improved"``); else the convex allocation stays (``"not improved"``, or
``"failed: <IPOPT's word>"`` where IPOPT did not finish).  Where the program
did not meet the budget or did not finish there is nothing to polish
(``"skipped: budget not met"``, ``"skipped: solver failed"``).  So, with
``info["exact_energy_j"]`` (= ``metrics.energy_j``) the result's energy on G,

    convex_energy_j ≤ exact_energy_j ≤ unpolished_energy_j

(the first up to the budget's and the solver's tolerance), and the lagged
optimum on G lies in [convex_energy_j, exact_energy_j]
(``info["relaxation_gap_j"]`` is their difference).  IPOPT is a local
method: the polish finds a better allocation, not a certified optimum.

**The lower bound** (:func:`lag_free_bound_j`).  The rendered magnitudes m
of any lagged allocation, with its motor torques, are a lag-free allocation
with the same PI (m0 = drag keeps m within [drag, T_b]), and its lag-free
energy is no larger: with g = Ĝ (convex, non-decreasing, g(drag) = 0) and L
the lag with zero initial state, Jensen's inequality gives g(m) ≤ L·g(c)
elementwise, and the lag contracts the trapezoid-weighted norm,

    Σ w_k·x_k² − Σ w_k·(Lx)_k²
        = a·Δt/(1 − a)²·[a·y_0²/2 + Σ_{k=1}^{n−2} (y_k − y_{k−1})²
                         + (y_{n−1} − y_{n−2})²/2 + (1 − a)·(y_{n−2}² + y_{n−1}²)/2] ≥ 0

(y = Lx; telescoping c_k = (y_k − a·y_{k−1})/(1 − a)).  Hence
E_lagged ≥ E*_lag-free on the envelope Ĝ; for a convex map that is the
lag-free optimum itself.  For T1 < T2 the commands c1 = H·c2 with
H = θ·I + (1 − θ)·z⁻¹·L_{a2}, θ = (1 − a2)/(1 − a1), render the same
torques; H is a convex averaging (Jensen again), so the optimum does not
decrease with T wherever H also contracts the trapezoid-weighted norm (its
largest eigenvalue of HᵀWH − W is ≤ 0; checked for the instance the tests use).

**The heuristic under lag** (:func:`allocate_lagged_heuristic`): the thesis
rule commands the currents it would command without lag (capped by the
supply); the brake's torque follows the lag of their static torques, the
motor's torque is the rule's (it is not told about the lag), and the PI shows
the cost.  Energy is unchanged unless the supply caps a current.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..design import Design
from ..errors import SolverError, UsageError
from ..trace import Trace
from .drivetrain import drivetrain
from .heuristic import heuristic_result, passive_share
from .optimal import allocate_optimal
from .problem import AllocationProblem, brake_envelope
from .ratings import rating_violations
from .result import AllocationResult
from .separable import solve_separable
from .supply import brake_current_cap_a, supply_limited

__all__ = [
    "lag_coefficient",
    "lag_response",
    "brake_current_cap_a",
    "LaggedProgram",
    "solve_lagged",
    "allocate_lagged_optimal",
    "allocate_lagged_heuristic",
    "lag_free_bound_j",
    "PI_RTOL",
    "GAP_RTOL",
]

#: relative slack within which the program's PI counts as meeting the budget (Clarabel's accuracy)
PI_RTOL = 1e-6
#: relative relaxation gap below which the map counts as convex on the commanded torques,
#: and the least relative gain for which a polished allocation replaces the convex one
GAP_RTOL = 1e-7

_CLARABEL: dict[str, Any] = {
    "tol_gap_abs": 1e-9,
    "tol_gap_rel": 1e-9,
    "tol_feas": 1e-9,
    "max_iter": 400,
}
#: the supply cost's positive parts are second-order cones, on which Clarabel reaches
#: 1e-9 only "almost" (its optimal_inaccurate); 1e-8 solves the same allocation to 1e-7
_CLARABEL_SUPPLY: dict[str, Any] = {
    **_CLARABEL,
    "tol_gap_abs": 1e-8,
    "tol_gap_rel": 1e-8,
    "tol_feas": 1e-8,
}


def lag_coefficient(dt_s: float, time_constant_s: float | None) -> float:
    """The lag's pole a = exp(−Δt/T); 0 (no lag) for T None or 0.

    Parameters
    ----------
    dt_s : float
        Sample step Δt, s (> 0).
    time_constant_s : float or None
        Time constant T, s (>= 0).
    """
    if not (math.isfinite(dt_s) and dt_s > 0):
        raise UsageError(
            f"must be a number > 0, got {dt_s!r}", "dt_s", "give the sample step in s"
        )
    if time_constant_s is None or time_constant_s == 0:
        return 0.0
    if not (math.isfinite(time_constant_s) and time_constant_s > 0):
        raise UsageError(
            f"must be a number >= 0, got {time_constant_s!r}",
            "time_constant_s",
            "give the brake's response time in s (0 or None: no lag)",
        )
    return math.exp(-dt_s / time_constant_s)


def lag_response(
    commanded_nm, dt_s: float, time_constant_s: float | None, m0: float = 0.0
) -> np.ndarray:
    """Torque magnitude of a first-order lag driven by commanded static torques.

    m_k = a·m_{k−1} + (1 − a)·c_k with a = exp(−Δt/T) and m_{−1} = ``m0``
    (module docstring), computed by :func:`scipy.signal.lfilter`.

    Parameters
    ----------
    commanded_nm : array_like
        Static torques c_k of the commanded currents, N·m, one per sample.
    dt_s : float
        Sample step Δt, s.
    time_constant_s : float or None
        Time constant T, s; None or 0 gives m = c exactly.
    m0 : float
        Magnitude before the first sample, N·m.

    Returns
    -------
    ndarray
        m_k, N·m, same length as ``commanded_nm``.
    """
    c = np.asarray(commanded_nm, dtype=float)
    a = lag_coefficient(dt_s, time_constant_s)
    if a == 0.0 or c.size == 0:
        return c.copy()
    from scipy.signal import lfilter  # on first use: scipy.signal takes about 1 s to import

    out, _ = lfilter([1.0 - a], [1.0, -a], c, zi=[a * float(m0)])
    return np.asarray(out, dtype=float)


def _time_constant(design: Design, time_constant_s: float | None) -> float | None:
    if time_constant_s is not None:
        return time_constant_s
    return design.brake.response_time_s if design.brake is not None else None


@dataclass(frozen=True)
class LaggedProgram:
    """The solution of the lagged program (:func:`solve_lagged`).

    Attributes
    ----------
    commanded_nm : ndarray
        Static torques c_k of the commanded currents at the handwheel, N·m.
    magnitude_nm : ndarray
        Lagged magnitudes m_k, N·m (the recursion of c, recomputed exactly).
    brake_nm : ndarray
        The brake's own torque at the handwheel (without its path's passive
        terms), N·m.
    tau_m : ndarray
        Motor torque at the handwheel without its path's passive terms, N·m.
    status : str
        cvxpy's status of the energy program (``"optimal"``,
        ``"optimal_inaccurate"``) or ``"solver_failed:<word>"``.
    convex_energy_j : float
        The program's value (energy on the envelope Ĝ), J.
    pi_budget_met : bool
        Whether the budget was reachable (else the least-error allocation).
    iterations : int
        Clarabel's iterations (of the last solve).
    """

    commanded_nm: np.ndarray
    magnitude_nm: np.ndarray
    brake_nm: np.ndarray
    tau_m: np.ndarray
    status: str
    convex_energy_j: float
    pi_budget_met: bool
    iterations: int


def solve_lagged(
    p: AllocationProblem,
    lag: float,
    m0_nm: float | None = None,
    objective: str = "energy_j",
) -> LaggedProgram:
    """Solve the lagged allocation program (module docstring) of a problem.

    Parameters
    ----------
    p : AllocationProblem
        The lag-free problem's arrays (demand, signs, weights, motor bounds).
    lag : float
        The pole a in [0, 1) (0: no lag, the lag-free program).
    m0_nm : float, optional
        Brake magnitude before the first sample at the handwheel, N·m
        (default the drag: the brake off and settled).
    objective : {"energy_j", "supply_energy_j"}
        The copper energy on the envelope (default), or the supply energy
        (:mod:`sbwopt.allocation.supply_cost`; then ``convex_energy_j`` is the
        program's supply energy, standby included).

    Returns
    -------
    LaggedProgram
        Without a brake the brake arrays are zeros.

    Raises
    ------
    SolverError
        When Clarabel fails on both the energy and the least-error program.
    """
    import cvxpy as cp
    import scipy.sparse as sp

    brake = p.design.brake
    assert brake is not None or p.has_motor, "the program needs a brake or a motor"
    n = p.n
    moving = np.asarray(p.trace.steer_rate_rad_s, float) != 0.0
    still = np.flatnonzero(~moving) if brake is not None else np.zeros(0, int)
    if brake is not None:
        ex, ey, _ = brake_envelope(brake)  # of the map up to the supply's cap
        ex = ex * p.brake_scale
        drag = float(brake.drag_torque_nm) * p.brake_scale
    else:
        ex, ey, drag = np.zeros(1), np.zeros(1), 0.0
    top = float(ex[-1])
    m0 = drag if m0_nm is None else float(m0_nm)
    # ---- scales: torque, current, energy
    t_s = max(float(np.abs(p.e).max()), top, 1e-9)
    i_s = max(float(ey[-1]), 1e-9)
    e_s = float(np.sum(p.w)) * (p.r_brake * i_s**2 + p.alpha * t_s**2) or 1.0
    # ---- variables (scaled): segment fill δ (c = Σδ), magnitude m, held torque h, motor
    resid = p.e / t_s
    cons: list[Any] = []
    cur: Any = None
    c: Any = None
    m: Any = None
    h: Any = None
    if brake is not None:
        seg_len = np.diff(ex) / t_s
        seg_sig = (np.diff(ey) / np.diff(ex)) * t_s / i_s
        under = ex[1:] <= drag * (1 + 1e-12)  # segments below the drag: c >= drag fills them
        d = cp.Variable((n, seg_len.size), name="fill")
        m = cp.Variable(n, name="magnitude")
        h = cp.Variable(still.size, name="held") if still.size else None
        c = cp.sum(d, axis=1)
        cur = d @ seg_sig
        brake_t = cp.multiply(np.where(moving, p.s, 0.0), m)
        if h is not None:
            sel = sp.csr_matrix(
                (np.ones(still.size), (still, np.arange(still.size))), shape=(n, still.size)
            )
            brake_t = brake_t + sel @ h
        resid = resid - brake_t
    split = p.has_motor and bool(p.halves)
    if split:
        up, un = cp.Variable(n, name="u_pos"), cp.Variable(n, name="u_neg")
        tm = up - un
    elif p.has_motor:
        tm = cp.Variable(n, name="tau_m")
    if p.has_motor:
        resid = resid - tm
    # ---- objective: the energy (trapezoid weights) or the supply energy, scaled
    standby_j = 0.0
    if objective == "supply_energy_j":
        from .supply_cost import supply_expression

        motor_vars = (un, up) if split else ((tm,) if p.has_motor else ())
        energy, standby_j = supply_expression(
            p,
            cur,
            motor_vars,
            current_scale_a=i_s,
            torque_scale_nm=t_s,
            energy_scale_j=e_s,
        )
    else:
        energy = cp.Constant(0.0)
        if cur is not None:
            energy = cp.sum_squares(cp.multiply(np.sqrt(p.w * p.r_brake * i_s**2 / e_s), cur))
        if split:
            neg, pos = p.halves
            energy = energy + cp.sum_squares(
                cp.multiply(np.sqrt(p.w * pos.alpha * t_s**2 / e_s), up)
            )
            energy = energy + cp.sum_squares(
                cp.multiply(np.sqrt(p.w * neg.alpha * t_s**2 / e_s), un)
            )
        elif p.has_motor:
            energy = energy + cp.sum_squares(
                cp.multiply(np.sqrt(p.w * p.alpha * t_s**2 / e_s), tm)
            )
    # ---- constraints: fill bounds, lag recursion, holding, motor bounds and RMS
    if brake is not None:
        lb = np.zeros((n, seg_len.size))
        lb[:, under] = seg_len[under]
        cons += [d >= lb, d <= np.broadcast_to(seg_len, lb.shape)]
        shift = sp.diags([np.full(n - 1, lag)], [-1], shape=(n, n), format="csr")
        first = np.zeros(n)
        first[0] = lag * m0 / t_s
        cons.append(m - shift @ m == (1.0 - lag) * c + first)
        if h is not None:
            cons += [h <= m[still], -h <= m[still]]
    if split:
        cons += [
            up >= np.maximum(p.t_lo, 0.0) / t_s,
            up <= np.maximum(p.t_hi, 0.0) / t_s,
            un >= np.maximum(-p.t_hi, 0.0) / t_s,
            un <= np.maximum(-p.t_lo, 0.0) / t_s,
        ]
    elif p.has_motor:
        cons += [tm >= p.t_lo / t_s, tm <= p.t_hi / t_s]
    if p.has_motor and p.rms_limit_nm is not None:  # on τ_e: τ_e² = ρ·u²
        if split:
            neg, pos = p.halves
            sq = cp.sum_squares(cp.multiply(np.sqrt(pos.rho), up)) + cp.sum_squares(
                cp.multiply(np.sqrt(neg.rho), un)
            )
        else:
            sq = cp.sum_squares(cp.multiply(np.sqrt(np.broadcast_to(p.rho, (n,))), tm))
        cons.append(sq <= n * (p.rms_limit_nm / t_s) ** 2)
    if p.has_motor and p.output_rms_limit_nm is not None:
        passive = p.train.motor_passive_nm if p.train is not None else np.zeros(n)
        cons.append(cp.sum_squares(tm + passive / t_s) <= n * (p.output_rms_limit_nm / t_s) ** 2)
    sq_resid = cp.sum_squares(resid)
    budget = p.pi_max_nm2 * n / t_s**2
    pi_con = sq_resid <= budget if budget > 0 else resid == 0
    # ---- initial guess: none (Clarabel is an interior-point method without warm start)
    # ---- solve: the energy program; where the budget is out of reach, the least error
    # first, then the least energy at that error

    settings = _CLARABEL_SUPPLY if objective == "supply_energy_j" else _CLARABEL

    def run(prob) -> tuple[str, int]:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # cvxpy's "may be inaccurate"
                prob.solve(solver=cp.CLARABEL, **settings)
        except cp.error.SolverError as exc:
            return "solver_error:" + str(exc)[:60], -1
        stats = prob.solver_stats
        its = int(stats.num_iters) if stats is not None and stats.num_iters else -1
        return str(prob.status), its

    ok = (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)
    met = True
    status, its = run(cp.Problem(cp.Minimize(energy), [*cons, pi_con]))
    if status not in ok:
        met = False
        least = cp.Problem(cp.Minimize(sq_resid / n), cons)
        st_le, its = run(least)
        if st_le not in ok or sq_resid.value is None:
            raise SolverError(
                f"Clarabel ended the lagged allocation with status {status!r}, and the "
                f"least-error program with {st_le!r}",
                f"design {p.design.design_id}",
                "report the trace and parts",
                status=st_le,
            )
        reach = float(sq_resid.value) * (1 + 1e-7) + 1e-15
        status, its = run(cp.Problem(cp.Minimize(energy), [*cons, sq_resid <= reach]))
        if status not in ok:
            status = st_le  # the least-error point is the answer
    # ---- post-process: unscale; the recursion recomputed exactly from the commands
    if brake is not None:
        c_val = np.clip(np.asarray(c.value, float).ravel() * t_s, drag, top)
        m_val = lag_response(c_val, p.trace.dt_s, _tau_of(lag, p.trace.dt_s), m0=m0)
        own = np.where(moving, p.s * m_val, 0.0)
        if h is not None:
            own[still] = np.clip(np.asarray(h.value, float) * t_s, -m_val[still], m_val[still])
    else:
        c_val, m_val, own = np.zeros(n), np.zeros(n), np.zeros(n)
    if p.has_motor:
        t_val = np.clip(np.asarray(tm.value, float).ravel() * t_s, p.t_lo, p.t_hi)
    else:
        t_val = np.zeros(n)
    value = energy.value
    return LaggedProgram(
        commanded_nm=c_val,
        magnitude_nm=m_val,
        brake_nm=own,
        tau_m=t_val,
        status=status,
        convex_energy_j=(float(value) * e_s if value is not None else float("nan")) + standby_j,
        pi_budget_met=met,
        iterations=its,
    )


def _tau_of(lag: float, dt_s: float) -> float | None:
    """The time constant of a pole (None for no lag), s."""
    return None if lag == 0.0 else -dt_s / math.log(lag)


def allocate_lagged_optimal(
    design: Design,
    trace: Trace,
    pi_max_nm2: float,
    time_constant_s: float | None = None,
    m0_nm: float | None = None,
    polish: bool = True,
) -> AllocationResult:
    """Least-energy allocation within a PI budget with the brake's torque lagging its current.

    Parameters
    ----------
    design : Design
        Spring, brake and motor (each optional).  Without a brake there is
        nothing to lag: the result is :func:`allocate_optimal`'s.
    trace : Trace
        The demand.
    pi_max_nm2 : float
        PI budget, (N·m)².
    time_constant_s : float, optional
        Brake time constant T, s (default the brake's ``response_time_s``; 0
        or None: no lag, still with the supply's current cap).
    m0_nm : float, optional
        Brake magnitude before the first sample, N·m at the handwheel (default
        its drag: off and settled).
    polish : bool
        Polish a non-convex map's allocation on the exact map (module
        docstring); default True.  False keeps the convex program's.

    Returns
    -------
    AllocationResult
        ``strategy="optimal"``; currents from the brake's true map at the
        commanded torques, ``metrics.energy_j`` evaluated on them; ``info``
        with ``method`` ``"lagged_convex"``, ``time_constant_s``, ``lag``,
        ``convex_energy_j`` (the program's value, a lower bound),
        ``unpolished_energy_j`` (the program's torques on the true map),
        ``polish`` (``"skipped: convex map"``, ``"improved"``, ``"not
        improved"``, ``"failed: <IPOPT's word>"``, ``"skipped: budget not
        met"``, ``"skipped: solver failed"`` or ``"skipped: not asked"``),
        ``polished_energy_j`` (the polish's energy on the true map, accepted
        or not; None where it did not run or finish), ``polish_iterations``,
        ``exact_energy_j`` (the result's energy, between the first two) and
        ``relaxation_gap_j`` (its distance from the convex value, 0 for a
        convex map up to the solver's accuracy), ``current_cap_a``,
        ``iterations`` and ``commanded_brake_torque_nm``.

    Raises
    ------
    UsageError
        For a negative budget or time constant.
    SolverError
        When Clarabel fails (an IPOPT failure in the polish is not an error:
        the convex allocation stays).
    """
    if design.brake is None:
        return allocate_optimal(design, trace, pi_max_nm2)
    tc = _time_constant(design, time_constant_s)
    lag = lag_coefficient(trace.dt_s, tc)
    p = AllocationProblem.build(design, trace, pi_max_nm2)
    sol = solve_lagged(p, lag, m0_nm)
    brake = design.brake
    m0 = float(brake.drag_torque_nm) * p.brake_scale if m0_nm is None else float(m0_nm)
    failed = sol.status not in ("optimal", "optimal_inaccurate")
    status = ("solver_failed:" + sol.status) if failed else sol.status
    resid = p.e - sol.brake_nm - sol.tau_m
    pi = float(np.mean(resid * resid))
    met = sol.pi_budget_met and not failed and pi <= pi_max_nm2 * (1 + PI_RTOL) + 1e-12
    exact = _exact_energy(p, sol.commanded_nm, sol.tau_m)
    gap = max(exact - sol.convex_energy_j, 0.0)
    commanded, own, tau_m = sol.commanded_nm, sol.brake_nm, sol.tau_m
    polished_j: float | None = None
    its_polish = 0
    if not polish:
        word = "skipped: not asked"
    elif failed or not met:
        word = "skipped: " + ("solver failed" if failed else "budget not met")
    elif gap <= GAP_RTOL * max(exact, 0.0) + 1e-12:
        word = "skipped: convex map"
    else:
        from .lag_polish import polish_lagged

        pol = polish_lagged(p, lag, m0, commanded, own, tau_m, pi_max_nm2)
        its_polish = pol.iterations
        if not pol.converged:
            word = "failed: " + pol.return_status
        else:
            c_new = pol.commanded_nm
            # the recursion recomputed exactly from the commands, as for the convex solution
            m_new = lag_response(c_new, trace.dt_s, _tau_of(lag, trace.dt_s), m0=m0)
            moving = np.asarray(trace.steer_rate_rad_s, float) != 0.0
            own_new = np.where(moving, p.s * m_new, 0.0)
            still = np.flatnonzero(~moving)
            own_new[still] = np.clip(pol.held_nm, -m_new[still], m_new[still])
            polished_j = _exact_energy(p, c_new, pol.tau_m)
            r_new = p.e - own_new - pol.tau_m
            feasible = float(np.mean(r_new * r_new)) <= pi_max_nm2 * (1 + PI_RTOL) + 1e-12
            feasible = feasible and _within_rms(p, pol.tau_m)
            if feasible and polished_j < exact * (1 - GAP_RTOL):
                word = "improved"
                commanded, own, tau_m = c_new, own_new, pol.tau_m
            else:
                word = "not improved"
    i_b = p.brake_current(commanded)  # the true map, capped by the supply
    final = _exact_energy(p, commanded, tau_m)
    info = {
        "method": "lagged_convex",
        "time_constant_s": tc,
        "lag": lag,
        "iterations": sol.iterations,
        "convex_energy_j": sol.convex_energy_j,
        "exact_energy_j": final,
        "relaxation_gap_j": max(final - sol.convex_energy_j, 0.0),
        "polish": word,
        "unpolished_energy_j": exact,
        "polished_energy_j": polished_j,
        "polish_iterations": its_polish,
        "current_cap_a": brake_current_cap_a(brake),
        "commanded_brake_torque_nm": commanded,
    }
    return p.to_result(
        own,
        i_b,
        tau_m,
        status=status,
        pi_budget_met=bool(met),
        info=info,
        failure=(
            f"Clarabel did not finish the lagged allocation ({sol.status})" if failed else None
        ),
    )


def _exact_energy(p: AllocationProblem, commanded_nm: np.ndarray, tau_m: np.ndarray) -> float:
    """Energy of commanded torques on the brake's true map G, with the motor's, J."""
    i_b = p.brake_current(commanded_nm)
    return float(np.dot(p.w, p.r_brake * i_b**2 + p.motor_alpha(tau_m) * tau_m**2))


def _within_rms(p: AllocationProblem, tau_m: np.ndarray) -> bool:
    """Whether motor torques meet the continuous ratings of the program (within PI_RTOL)."""
    if not p.has_motor:
        return True
    if p.rms_limit_nm is not None:
        if p.halves:
            neg, pos = p.halves
            rho = np.where(tau_m >= 0.0, pos.rho, neg.rho)
        else:
            rho = np.broadcast_to(np.asarray(p.rho, float), tau_m.shape)
        if float(np.mean(rho * tau_m**2)) > p.rms_limit_nm**2 * (1 + PI_RTOL):
            return False
    if p.output_rms_limit_nm is not None:
        out = p.motor_path_torque(tau_m)
        if float(np.mean(out**2)) > p.output_rms_limit_nm**2 * (1 + PI_RTOL):
            return False
    return True


def allocate_lagged_heuristic(
    design: Design,
    trace: Trace,
    time_constant_s: float | None = None,
    m0_nm: float | None = None,
) -> AllocationResult:
    """The thesis rule with the brake's torque lagging the current the rule commands.

    The rule's currents are those it commands without lag (the brake's capped
    by its supply, V/R); the brake's static torque at that current goes
    through the lag; the motor's torque and current are the rule's.  Where
    the rule has the wheel at standstill and the brake holding a torque no
    larger than its drag (no current), the held torque is unchanged.

    Parameters
    ----------
    design : Design
        Spring, brake and motor (each optional).
    trace : Trace
        The demand.
    time_constant_s : float, optional
        Brake time constant T, s (default the brake's ``response_time_s``).
    m0_nm : float, optional
        Brake magnitude before the first sample, N·m at the handwheel (default
        its drag).

    Returns
    -------
    AllocationResult
        ``strategy="heuristic"``, ``info`` with ``time_constant_s`` and ``lag``.
    """
    share = passive_share(design, trace)
    base = heuristic_result(design, trace, share)
    brake = design.brake
    if brake is None:
        return base
    tc = _time_constant(design, time_constant_s)
    lag = lag_coefficient(trace.dt_s, tc)
    scale, p_b = 1.0, np.zeros(trace.n)
    if design.brake_transmission is not None or brake.rotor_inertia_kg_m2:
        train = drivetrain(
            Design(brake=brake, brake_transmission=design.brake_transmission), trace
        )
        scale = train.brake_scale
        p_b = train.brake_passive_nm
    cap = brake_current_cap_a(brake)
    i_b = share.brake_current_a  # the rule's currents, already capped by the supply
    made = supply_limited(brake).torque_at_current_nm(i_b)
    if scale != 1.0:
        made = made * scale
    drag = brake.drag_torque_nm * scale
    m = lag_response(made, trace.dt_s, tc, m0=drag if m0_nm is None else m0_nm)
    omega = np.asarray(trace.steer_rate_rad_s)
    moving = omega != 0.0
    tau_aug = np.asarray(trace.torque_nm) - share.spring_torque_nm - p_b
    sign = np.where(moving, np.sign(omega), np.sign(tau_aug))
    # current-driven samples: the wheel turns (on or dragging), or it is held above the drag
    driven = moving | (share.brake_current_a > 0.0)
    tau_b = np.where(driven, sign * m + p_b, share.brake_torque_nm)
    violations = rating_violations(
        design,
        trace,
        base.motor_torque_nm,
        base.motor_current_a,
        i_b,
        em_torque_nm=(
            None
            if design.motor is None
            else _em_torque(design, trace, base.motor_torque_nm, share)
        ),
    )
    return replace(
        base,
        brake_torque_nm=np.asarray(tau_b, float),
        brake_current_a=np.asarray(i_b, float),
        feasible=not violations,
        violations=violations,
        info={"time_constant_s": tc, "lag": lag, "current_cap_a": cap},
    )


def _em_torque(design: Design, trace: Trace, tau_m: np.ndarray, share) -> np.ndarray | None:
    """The motor's electromagnetic torque of the rule's motor-path torque (None: direct)."""
    assert design.motor is not None
    train = drivetrain(Design(motor=design.motor, transmission=design.transmission), trace)
    st = train.motor_stage
    if not (train.motor_passive_nm.any() or st.ratio != 1.0 or st.efficiency != 1.0):
        return None
    on = share.motor_on if share.motor_on is not None else np.ones(trace.n, bool)
    return train.em_torque_nm(np.where(on, tau_m - train.motor_passive_nm, 0.0))


def lag_free_bound_j(design: Design, trace: Trace, pi_max_nm2: float) -> float:
    """The lag-free optimal energy on the brake map's convex envelope, J: a lower bound.

    Every lagged allocation of the design that meets the budget (any time
    constant, any supply, the brake starting at its drag) has at least this
    energy (module docstring); for a convex map this is the lag-free optimum
    of :func:`allocate_optimal`.  Solved by the exact fast path on the
    envelope, returning its Lagrangian dual bound; with an RMS limit (samples
    coupled) :func:`allocate_optimal`'s energy, which is a bound for convex
    maps only.

    Parameters
    ----------
    design : Design
        The parts.
    trace : Trace
        The demand.
    pi_max_nm2 : float
        PI budget, (N·m)².
    """
    p = AllocationProblem.build(design, trace, pi_max_nm2)
    if p.has_brake:
        assert design.brake is not None
        ex, ey, ratio = brake_envelope(design.brake)
        if ratio > 1.0:
            ex = ex * p.brake_scale
            sig = np.diff(ey) / np.diff(ex)
            p = replace(
                p, seg_lo=ex[:-1], seg_hi=ex[1:], seg_a=ey[:-1] - sig * ex[:-1], seg_sigma=sig
            )
    if not p.coupled:
        sol = solve_separable(p)
        return float(sol.dual_bound_j) if np.isfinite(sol.dual_bound_j) else float(sol.energy_j)
    return float(allocate_optimal(design, trace, pi_max_nm2).metrics.energy_j)
