"""The lagged allocation polished on the brake's exact map: a CasADi NLP solved by IPOPT.

The lagged program of :mod:`sbwopt.allocation.lag` is convex because it costs
the brake's current on the lower convex envelope Ĝ of its current-vs-torque
map G.  Where G has wiggles (Ĝ < G on some commanded torques) its currents,
read on G, cost more than the program's value.  This module re-solves the
same program (the lag recursion, the holding bounds, the motor's bounds and
RMS ratings, the PI budget) with the exact current cost, from the convex
solution, with IPOPT: a local method on a non-convex program, so the result
is a better allocation, not a certified optimum.

**The map in the NLP.**

``pwl``
    G is piecewise linear in torque, its slope jumping at the table's
    breakpoints x_j.  A kink has no second derivative, and IPOPT's Newton
    steps with exact Hessians stall or cycle on one; so G is written as
    G(c) = i_0 + σ_0·(c − x_0) + Σ_j (σ_j − σ_{j−1})·max(c − x_j, 0) with each
    max(z, 0) smoothed to (z + √(z² + ε²))/2, ε = :data:`SMOOTHING` times the
    shortest segment.  That form is C∞, equals G up to ε·|σ_j − σ_{j−1}|/2 at a
    kink and up to ε²·|σ_j − σ_{j−1}|/(4·|c − x_j|) away from it.  (A CasADi
    ``'linear'`` interpolant would be exact, but its Hessian is zero and its
    gradient jumps, the same non-smoothness.)  ε is a compromise: at a
    thousandth of a segment IPOPT ran into its iteration limit on the thesis's
    LORD curve; at 5 % it converges in a few dozen iterations, and the
    smoothing's error only moves the point the polish proposes (it is read
    on the exact G before it is accepted).
``poly5``
    The brake's torque-from-current polynomial P is smooth; the NLP's
    variable is the current i ∈ [0, i_cap], the commanded torque P(i) and the
    coil cost R·i².

The accepted allocation is evaluated exactly as the unpolished one, on the
table G of :func:`~sbwopt.allocation.problem.brake_table` (for ``poly5`` the
129-point table of P), with the recursion recomputed from the commands; the
smoothing and the table only ever decide whether a polish is accepted, never
what is reported.

**The program is built once per structure**: the trace's length, its
standstill samples, the brake's map kind and size, and which motor terms are
present (a small least-recently-used cache).  The demand, signs, weights,
pole, map and bounds enter as CasADi parameters and bounds, so a search over
parts on one trace reuses the solver.  The map is one sample's SX function
mapped over the trace in an MX graph: the same expression written out over
all samples in SX took seconds to differentiate on a 1,786-sample trace.

The sections follow :mod:`sbwopt.allocation.nlp`: variables, objective,
constraints, initial guess, solve, post-process.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.signal import lfilter

from .nlp import IPOPT_OPTIONS, IPOPT_SUCCESS
from .problem import AllocationProblem, brake_table

__all__ = ["PolishedProgram", "polish_lagged", "clear_cache", "SMOOTHING", "POLISH_OPTIONS"]

#: width of the smoothed kinks of a ``pwl`` map, as a fraction of its shortest segment
SMOOTHING = 0.05

#: IPOPT settings of the polish: the project's (quiet, bounded), a small barrier start
#: so that the convex solution, already near a local optimum, is not pushed inwards
POLISH_OPTIONS: dict[str, bool | int | float | str] = {
    **IPOPT_OPTIONS,
    "ipopt.tol": 1e-9,
    "ipopt.mu_init": 1e-6,
    "ipopt.bound_push": 1e-9,
    "ipopt.bound_frac": 1e-9,
    "ipopt.warm_start_init_point": "yes",
}

#: solvers kept (one per structure), least recently used dropped first
_CACHE_SIZE = 8
_CACHE: OrderedDict[tuple, _Built] = OrderedDict()


@dataclass(frozen=True)
class PolishedProgram:
    """IPOPT's allocation on the exact map (before the acceptance check).

    Attributes
    ----------
    commanded_nm : ndarray
        Static torques c_k of the commanded currents at the handwheel, N·m.
    held_nm : ndarray
        Held torques at the standstill samples, N·m (empty without any).
    tau_m : ndarray
        Motor torque at the handwheel without its path's passive terms, N·m.
    converged : bool
        Whether IPOPT finished (``Solve_Succeeded`` or ``Solved_To_Acceptable_Level``).
    return_status : str
        IPOPT's word.
    iterations : int
        IPOPT's iterations.
    """

    commanded_nm: np.ndarray
    held_nm: np.ndarray
    tau_m: np.ndarray
    converged: bool
    return_status: str
    iterations: int


@dataclass(frozen=True)
class _Built:
    """A solver and the layout of its decision vector and parameters."""

    solver: Any
    n_x: int
    n_held: int
    n_motor: int  # 0, n (one torque) or 2n (u⁺, u⁻)
    n_g: int


def _map_parameters(p: AllocationProblem, t_s: float, i_s: float) -> tuple[str, np.ndarray]:
    """The map's kind and its parameter vector (scaled: torques by t_s, currents by i_s)."""
    brake = p.design.brake
    assert brake is not None, "the polish needs a brake"
    if brake.model == "poly5":
        coef = np.asarray(brake.torque_from_current, float)
        # P in scaled units: c/t_s = Σ coef_j·(i_s·î)^(5−j)·scale/t_s
        powers = np.arange(coef.size - 1, -1, -1)
        return "poly5", coef * i_s**powers * p.brake_scale / t_s
    tq, cur = brake_table(brake)
    x = tq * p.brake_scale / t_s
    y = cur / i_s
    sig = np.diff(y) / np.diff(x)
    eps = SMOOTHING * float(np.min(np.diff(x)))
    # [x_0, i_0, σ_0, ε, x_1.., Δσ_1..]
    head = np.array([x[0], y[0], sig[0], eps])
    return "pwl", np.concatenate([head, x[1:-1], np.diff(sig)])


def _build(key: tuple, opts: dict) -> _Built:
    """The NLP of one structure (see the module docstring)."""
    import casadi as ca

    kind, n, still, has_motor, split, rms, out_rms, exact_pi, n_map = key
    n_held = len(still)
    # ---- variables (scaled): the map's argument q (torque c, or current i for poly5),
    # the magnitude m, the held torques h, the motor torque (u⁺, u⁻ where η < 1)
    q = ca.MX.sym("q", n)
    m = ca.MX.sym("m", n)
    h = ca.MX.sym("h", n_held)
    n_motor = (2 * n if split else n) if has_motor else 0
    u = ca.MX.sym("u", n_motor)
    x = ca.vertcat(q, m, h, u)
    # parameters: demand e, signs where moving (0 at standstill), brake and motor weights,
    # RMS weights, the pole a, the PI scale, the map and the motor path's passive torque
    e = ca.MX.sym("e", n)
    s = ca.MX.sym("s", n)
    wb = ca.MX.sym("wb", n)
    wm = ca.MX.sym("wm", n_motor)
    rho = ca.MX.sym("rho", n_motor)
    a = ca.MX.sym("a")
    pi_scale = ca.MX.sym("pi_scale")
    mp = ca.MX.sym("map", n_map)
    pm = ca.MX.sym("passive", n if out_rms else 0)
    par = ca.vertcat(e, s, wb, wm, rho, a, pi_scale, mp, pm)
    # the map of one sample (SX), mapped over the trace: a graph of one sample's size
    # (the same expression written over n samples takes seconds to differentiate)
    qs = ca.SX.sym("q")
    ms = ca.SX.sym("map", n_map)
    if kind == "poly5":
        cs: ca.SX = ca.SX(0.0)
        for j in range(n_map):  # Horner
            cs = cs * qs + ms[j]
        i_s = qs
    else:
        n_kinks = (n_map - 4) // 2
        i_s = ms[1] + ms[2] * (qs - ms[0])
        for j in range(n_kinks):
            z = qs - ms[4 + j]
            i_s = i_s + ms[4 + n_kinks + j] * (z + ca.sqrt(z * z + ms[3] * ms[3])) / 2
        cs = qs
    one = ca.Function("brake_map", [qs, ms], [i_s, cs])
    cur_row, c_row = one.map(n)(q.T, ca.repmat(mp, 1, n))
    cur, c = cur_row.T, c_row.T
    if split:
        tm = u[:n] - u[n:]
    elif has_motor:
        tm = u
    else:
        tm = ca.MX.zeros(n)
    brake_t = s * m
    if n_held:
        pattern = ca.Sparsity.triplet(n, n_held, list(still), list(range(n_held)))
        sel = ca.DM(pattern, 1.0)
        brake_t = brake_t + ca.mtimes(sel, h)
    resid = e - brake_t - tm
    # ---- objective: the energy (trapezoid weights, scaled), the current on the exact map
    f = ca.dot(wb, cur * cur)
    if has_motor:
        f = f + ca.dot(wm, u * u)
    # ---- constraints: the lag recursion, holding, PI budget, RMS ratings
    shifted = ca.vertcat(ca.MX.zeros(1), m[:-1])
    g = [m - a * shifted - (1 - a) * c]
    if n_held:
        idx = list(still)
        g += [m[idx] - h, m[idx] + h]
    g.append(resid if exact_pi else ca.dot(resid, resid) * pi_scale)
    if rms:
        g.append(ca.dot(rho, u * u))
    if out_rms:
        g.append(ca.dot(tm + pm, tm + pm))  # the path's torque u + p_M
    gg = ca.vertcat(*g)
    solver = ca.nlpsol("lag_polish", "ipopt", {"x": x, "p": par, "f": f, "g": gg}, opts)
    return _Built(solver, int(x.shape[0]), n_held, n_motor, int(gg.shape[0]))


def _solver(key: tuple, opts: dict) -> _Built:
    full = (*key, tuple(sorted((k, str(v)) for k, v in opts.items())))
    built = _CACHE.get(full)
    if built is None:
        built = _build(key, opts)
        _CACHE[full] = built
        while len(_CACHE) > _CACHE_SIZE:
            _CACHE.popitem(last=False)
    else:
        _CACHE.move_to_end(full)
    return built


def polish_lagged(
    p: AllocationProblem,
    lag: float,
    m0_nm: float,
    commanded_nm: np.ndarray,
    brake_nm: np.ndarray,
    tau_m: np.ndarray,
    pi_target_nm2: float,
    options: dict | None = None,
) -> PolishedProgram:
    """Re-solve the lagged program on the exact map from a (convex) solution.

    Parameters
    ----------
    p : AllocationProblem
        The lag-free problem's arrays.
    lag : float
        The pole a in [0, 1).
    m0_nm : float
        Brake magnitude before the first sample at the handwheel, N·m.
    commanded_nm, brake_nm, tau_m : ndarray
        The initial guess: commanded static torques, the brake's own torque and
        the motor's torque at the handwheel, N·m.
    pi_target_nm2 : float
        PI bound, (N·m)² (0: the demand rendered exactly).
    options : dict, optional
        IPOPT/CasADi options replacing :data:`POLISH_OPTIONS`' (a solver of its own).

    Returns
    -------
    PolishedProgram
        IPOPT's last iterate (``converged`` false where it did not finish).
    """
    brake = p.design.brake
    assert brake is not None, "the polish needs a brake"
    n = p.n
    passive = p.train.motor_passive_nm if p.train is not None else np.zeros(n)
    rms_nm = p.rms_limit_nm if p.has_motor else None
    out_rms_nm = p.output_rms_limit_nm if p.has_motor else None
    out_rms = out_rms_nm is not None
    tq, cur_tab = brake_table(brake)
    drag = float(tq[0]) * p.brake_scale
    top = float(tq[-1]) * p.brake_scale
    cap = float(cur_tab[-1])
    moving = np.asarray(p.trace.steer_rate_rad_s, float) != 0.0
    still = tuple(int(k) for k in np.flatnonzero(~moving))
    split = p.has_motor and bool(p.halves)
    rms = rms_nm is not None
    t_s = max(float(np.abs(p.e).max()), top, 1e-9)
    i_s = max(cap, 1e-9)
    e_s = float(np.sum(p.w)) * (p.r_brake * i_s**2 + p.alpha * t_s**2) or 1.0
    kind, mpar = _map_parameters(p, t_s, i_s)
    exact_pi = pi_target_nm2 <= 0.0
    opts = dict(POLISH_OPTIONS)
    opts.update(options or {})
    key = (kind, n, still, p.has_motor, split, rms, out_rms, exact_pi, mpar.size)
    built = _solver(key, opts)
    # ---- parameters and bounds
    wb = p.w * p.r_brake * i_s**2 / e_s
    if split:
        neg, pos = p.halves
        wm = np.concatenate([p.w * pos.alpha, p.w * neg.alpha]) * t_s**2 / e_s
        rho = np.concatenate([np.broadcast_to(pos.rho, (n,)), np.broadcast_to(neg.rho, (n,))])
        u_lo = np.concatenate([np.maximum(p.t_lo, 0.0), np.maximum(-p.t_hi, 0.0)]) / t_s
        u_hi = np.concatenate([np.maximum(p.t_hi, 0.0), np.maximum(-p.t_lo, 0.0)]) / t_s
    elif p.has_motor:
        wm = p.w * np.broadcast_to(p.motor_alpha(np.zeros(n)), (n,)) * t_s**2 / e_s
        rho = np.broadcast_to(np.asarray(p.rho, float), (n,)).copy()
        u_lo, u_hi = p.t_lo / t_s, p.t_hi / t_s
    else:
        wm = rho = u_lo = u_hi = np.zeros(0)
    pi_scale = t_s**2 / (pi_target_nm2 * n) if not exact_pi else 0.0
    par = np.concatenate(
        [
            p.e / t_s,
            np.where(moving, p.s, 0.0),
            wb,
            wm,
            rho,
            [lag, pi_scale],
            mpar,
            passive / t_s if out_rms else [],
        ]
    )
    if kind == "poly5":
        q_lo, q_hi = np.zeros(n), np.full(n, cap / i_s)
    else:
        q_lo, q_hi = np.full(n, drag / t_s), np.full(n, top / t_s)
    m_lo = min(drag, m0_nm) / t_s
    m_hi = max(top, m0_nm) / t_s
    n_h = built.n_held
    lbx = np.concatenate([q_lo, np.full(n, m_lo), np.full(n_h, -m_hi), u_lo])
    ubx = np.concatenate([q_hi, np.full(n, m_hi), np.full(n_h, m_hi), u_hi])
    first = np.zeros(n)
    first[0] = lag * m0_nm / t_s
    lbg = [first]
    ubg = [first]
    if n_h:
        lbg += [np.zeros(2 * n_h)]
        ubg += [np.full(2 * n_h, np.inf)]
    if exact_pi:
        lbg.append(np.zeros(n))
        ubg.append(np.zeros(n))
    else:
        lbg.append(np.array([-np.inf]))
        ubg.append(np.array([1.0]))
    for limit_nm in (rms_nm, out_rms_nm):
        if limit_nm is not None:
            lbg.append(np.array([-np.inf]))
            ubg.append(np.array([n * (limit_nm / t_s) ** 2]))
    # ---- initial guess: the convex solution (its current on the table for poly5)
    c0 = np.clip(commanded_nm, drag, top)
    q0 = p.brake_current(c0) / i_s if kind == "poly5" else c0 / t_s
    m0v = _recursion(c0, lag, m0_nm)
    h0 = brake_nm[list(still)] if n_h else np.zeros(0)
    if split:
        u0 = np.concatenate([np.maximum(tau_m, 0.0), np.maximum(-tau_m, 0.0)]) / t_s
    elif p.has_motor:
        u0 = tau_m / t_s
    else:
        u0 = np.zeros(0)
    x0 = np.clip(np.concatenate([q0, m0v / t_s, h0 / t_s, u0]), lbx, ubx)
    # ---- solve
    try:
        sol = built.solver(
            x0=x0, p=par, lbx=lbx, ubx=ubx, lbg=np.concatenate(lbg), ubg=np.concatenate(ubg)
        )
        stats = built.solver.stats()
        ret = str(stats.get("return_status", "unknown"))
        xs = np.asarray(sol["x"], float).ravel()
        its = int(stats.get("iter_count", -1))
    except RuntimeError:  # an evaluation error inside CasADi: no iterate
        ret, xs, its = "exception", x0, -1
    converged = ret in IPOPT_SUCCESS and bool(np.isfinite(xs).all())
    if not np.isfinite(xs).all():
        xs, ret = x0, "non_finite"
    # ---- post-process: unscale; the commanded torques from the map's argument
    qv = np.clip(xs[:n], q_lo, q_hi)
    if kind == "poly5":
        assert brake.torque_from_current is not None
        cv = np.polyval(np.asarray(brake.torque_from_current, float), qv * i_s) * p.brake_scale
    else:
        cv = qv * t_s
    k = 2 * n
    held = xs[k : k + n_h] * t_s
    k += n_h
    if split:
        tv = (xs[k : k + n] - xs[k + n : k + 2 * n]) * t_s
    elif p.has_motor:
        tv = xs[k : k + n] * t_s
    else:
        tv = np.zeros(n)
    return PolishedProgram(
        commanded_nm=np.clip(cv, drag, top),
        held_nm=held,
        tau_m=np.clip(tv, p.t_lo, p.t_hi),
        converged=converged,
        return_status=ret,
        iterations=its,
    )


def _recursion(c: np.ndarray, lag: float, m0: float) -> np.ndarray:
    """m_k = a·m_{k−1} + (1 − a)·c_k from m_{−1} = m0 (the guess only), N·m."""
    if lag == 0.0:
        return c.copy()
    out, _ = lfilter([1.0 - lag], [1.0, -lag], c, zi=[lag * m0])
    return np.asarray(out, float)


def clear_cache() -> None:
    """Drop the built solvers (they are rebuilt on demand)."""
    _CACHE.clear()
