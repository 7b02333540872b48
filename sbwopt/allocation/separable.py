"""Fast exact solution of the allocation problem when only the PI budget couples samples.

Dualising the budget with a multiplier μ ≥ 0 separates the problem: per sample,

    min_{m, τ_m}  w·[R_b·G(m)² + α·τ_m²] + q·(e − s·m − τ_m)²,   q = μ/n,

over the sample's box.  For fixed m the best τ_m is κ·r clipped to the motor
bounds, with r = e − s·m and κ = q/(w·α + q), so the value is a convex,
piecewise-quadratic function of r with three regimes (motor at its lower bound,
interior, at its upper bound).  On each segment of the brake's piecewise-linear
map G is affine, so the whole function is a convex quadratic on every
(segment × regime) piece: its minimiser is a clipped stationary point in closed
form.  The global per-sample minimum is the least of these candidates — exact
even where the brake map makes G² non-convex across segments.  Everything is
vectorised over samples × segments × regimes.

Where the motor's cost differs on the two sides of u = 0 (η < 1), each brake
segment is split where the residual changes sign and both sides are solved in
one pass (one column per segment, one more for the segment that holds r = 0).

The outer problem is one-dimensional: PI(μ) does not increase with μ.  μ = 0
(no current at all, taken as the limit μ → 0+: of the allocations without
current the one of least error, :func:`zero_current_allocation`) is optimal if
it meets the budget; if even the least-error
allocation misses it, that allocation is returned (``pi_budget_met`` false);
its PI is known in closed form, so the allocation itself is computed only
then.  Otherwise μ is found by Newton steps on log PI against log μ with the
analytic slope of the per-sample closed forms, safeguarded by the bracket
(regula falsi, bisection) where a step leaves it.  For a convex
current map (a saturating brake) PI(μ) is continuous and the result is the
optimum.  A measured map with wiggles can make PI(μ) jump across the budget
(a duality gap); then the samples that switch are moved from the cheaper to
the more accurate solution, in order of energy per unit of PI gained, until the
budget holds, and the Lagrangian dual bound D(μ) = E(x_μ) + μ·(PI(x_μ) − B) ≤ E*
certifies how far from the optimum the result can be (``duality_gap_j``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from . import compiled
from .problem import AllocationProblem
from .ratings import exceeds

__all__ = [
    "SeparableSolution",
    "solve_separable",
    "solve_separable_rms",
    "solve_for_multiplier",
    "least_error",
    "least_error_rms",
    "least_error_rows",
    "zero_current_allocation",
    "largest_share_within",
    "regime_candidates",
    "least_error_candidates",
    "split_candidates",
    "residual_rate",
    "safe_div",
    "IllinoisBracket",
    "bracketing_step",
    "newton_target",
]

_PI_RTOL = 1e-10
#: the search on μ ends at a PI within this relative distance below the budget
_SETTLE_RTOL = 1e-12
#: where its Newton steps aim: a PI this far below the budget (inside the settling window)
_AIM_RTOL = 1e-14
_MAX_ITER = 200


@dataclass(frozen=True)
class SeparableSolution:
    """Brake magnitudes m (N·m) and motor torques τ_m (N·m) with how they were found."""

    m: np.ndarray
    tau_m: np.ndarray
    multiplier: float  # μ on the PI budget (inf for the least-error allocation)
    pi_nm2: float
    energy_j: float
    pi_budget_met: bool
    budget_active: bool
    iterations: int
    dual_bound_j: float  # Lagrangian lower bound on the optimal energy (-inf if none)
    #: the brake's current G(m) per sample, A, where the solver has it (None: not kept)
    brake_current_a: np.ndarray | None = None

    def info(self) -> dict[str, object]:
        """What an :class:`~sbwopt.allocation.result.AllocationResult` of the fast path
        records of it (its ``info``)."""
        return {
            "method": "fast",
            "iterations": self.iterations,
            "pi_multiplier": float(self.multiplier),
            "budget_active": self.budget_active,
            "duality_gap_j": self.duality_gap_j,
        }

    @property
    def duality_gap_j(self) -> float:
        """Certified bound on how far the energy is above the optimum, J (0 when exact)."""
        return (
            max(self.energy_j - self.dual_bound_j, 0.0) if np.isfinite(self.dual_bound_j) else 0.0
        )


def safe_div(num, den, fallback):
    """num/den where den > 0, else ``fallback`` (broadcast)."""
    ok = den > 0
    if np.all(ok):  # the usual case: one division, no mask to apply
        q = np.true_divide(num, den)
        shape = np.broadcast_shapes(np.shape(q), np.shape(fallback))
        return q if np.shape(q) == shape else np.broadcast_to(q, shape).copy()
    out = np.empty(np.broadcast(num, den).shape)
    np.divide(num, den, out=out, where=ok)
    return np.where(ok, out, fallback)


def _col(x):
    """A per-sample array as a column (n, 1); a scalar unchanged."""
    x = np.asarray(x, float)
    return x[:, None] if x.ndim == 1 else x


class _Prepared:
    """Arrays of a problem that do not depend on μ: samples × brake-map segments.

    Where the motor's cost differs on the two sides of u = 0 (a transmission
    with η < 1), one prepared problem per side (``halves``).
    """

    e: np.ndarray
    s: np.ndarray
    w: np.ndarray
    se: np.ndarray
    a: np.ndarray
    sig: np.ndarray
    lo_i: np.ndarray
    hi_i: np.ndarray
    valid: np.ndarray
    wr: np.ndarray
    wrss: np.ndarray
    wrsa: np.ndarray
    wa: np.ndarray

    def __init__(self, p: AllocationProblem, nu: float = 0.0, like: _Prepared | None = None):
        self.p = p
        self.knots = np.unique(np.concatenate([p.seg_lo, p.seg_hi, [p.m_hi]]))
        self.halves: list[_Prepared] = []
        self.empty = [h.empty for h in p.halves]
        if p.halves:  # the sides hold everything the solution needs
            first = _Prepared(p.half(p.halves[0]), nu)
            self.halves = [first, _Prepared(p.half(p.halves[1]), nu, like=first)]
            self._split_at_zero_residual()
            return
        # the RMS limit's multiplier ν adds (ν/n)·τ_m² per sample to the motor's cost
        self.wa = p.w[:, None] * _col(p.cost_coefficient) + (nu / p.n) * _col(p.rho)
        if like is not None:  # the other side of u = 0: only the motor's cost differs
            self.e, self.s, self.w, self.se = like.e, like.s, like.w, like.se
            self.a, self.sig, self.lo_i, self.hi_i = like.a, like.sig, like.lo_i, like.hi_i
            self.valid, self.wr, self.wrss, self.wrsa = like.valid, like.wr, like.wrss, like.wrsa
            return
        self.e, self.s, self.w = p.e[:, None], p.s[:, None], p.w[:, None]
        self.se = self.s * self.e
        self.a, self.sig = p.seg_a[None, :], p.seg_sigma[None, :]
        self.lo_i = np.maximum(p.seg_lo[None, :], p.m_lo[:, None])
        self.hi_i = np.broadcast_to(np.minimum(p.seg_hi[None, :], p.m_hi), self.lo_i.shape)
        self.valid = self.lo_i <= self.hi_i
        self.wr = self.w * p.r_brake
        self.wrss = self.wr * self.sig * self.sig
        self.wrsa = self.wr * self.sig * self.a

    def _split_at_zero_residual(self) -> None:
        """One column per brake segment and one more, each on one side of u = 0.

        With r = e − s·m = s·(b − m), b = s·e, the brake magnitudes of a segment
        below b give r the sign of s, those above b the other sign.  Each
        segment's column is its part below b (side s) where it starts at or below
        b, else the whole segment (side −s); the one segment that contains b in
        [lo, hi) adds its part above b as the extra column.  Bounds and sides do
        not depend on μ, so they are set once here.
        """
        neg, pos = self.halves
        lo_i, hi_i, valid = pos.lo_i, pos.hi_i, pos.valid
        s = pos.s
        b = s * pos.e
        starts_below = lo_i <= b
        self.col_lo = lo_i
        self.col_hi = np.where(starts_below, np.minimum(hi_i, b), hi_i)
        self.col_valid = valid
        self.col_pos = np.where(starts_below, s > 0, s < 0)  # the column's side is u >= 0
        straddle = valid & starts_below & (b < hi_i)
        has = straddle.any(axis=1)
        k = np.argmax(straddle, axis=1)
        rows = np.arange(k.size)
        # the extra column: the straddling segment's part above b, side −s
        self.x_lo = np.where(has, b[:, 0], 0.0)
        self.x_hi = np.where(has, hi_i[rows, k], 0.0)
        self.x_has = has
        self.x_pos = s[:, 0] < 0
        self.x_a = np.broadcast_to(pos.a, lo_i.shape)[rows, k]
        self.x_sig = np.broadcast_to(pos.sig, lo_i.shape)[rows, k]
        self.x_wrss = np.broadcast_to(pos.wrss, lo_i.shape)[rows, k]
        self.x_wrsa = np.broadcast_to(pos.wrsa, lo_i.shape)[rows, k]


def _pick(f, *arrays):
    """Per row, the entries of ``arrays`` (broadcastable to f's shape) where f is least."""
    k = np.argmin(f, axis=1)
    rows = np.arange(f.shape[0])
    out = []
    for x in arrays:
        x = np.asarray(x)
        if x.shape[1] == 1:
            out.append(x[:, 0] if x.shape[0] == f.shape[0] else np.full(f.shape[0], x[0, 0]))
        elif x.shape[0] == 1:
            out.append(x[0, k])
        else:
            out.append(x[rows, k])
    return out


def _clip(x, lo, hi):
    """``np.clip(x, lo, hi)`` as max then min (the same values, without np.clip's overhead)."""
    return np.minimum(np.maximum(x, lo), hi)


def _take(f: np.ndarray, k: np.ndarray, x) -> np.ndarray:
    """Entries of ``x`` (broadcast to f's shape) at the indices ``k`` of f's last axis."""
    x = np.broadcast_to(x, f.shape)
    return np.take_along_axis(x, k[..., None], axis=-1)[..., 0]


def _free_brake_top(p: AllocationProblem) -> float:
    """The largest brake magnitude the map gives without current, N·m (−inf: none
    beyond m_lo).  The map's leading segments of zero current (the standstill
    segment [0, drag], held by the drag) give it; every magnitude where the coil
    costs nothing (R_b = 0) is free."""
    if p.r_brake == 0.0:
        return float(p.m_hi)
    zero = (p.seg_a == 0.0) & (p.seg_sigma == 0.0)
    run = int(np.argmin(zero)) if not zero.all() else zero.size
    return float(p.seg_hi[run - 1]) if run else -np.inf


def zero_current_allocation(p: AllocationProblem, e=None, t_lo=None, t_hi=None):
    """The allocation the per-sample minimisers tend to as μ → 0+: the least energy,
    and of the allocations of least energy the one of least error.

    The motor takes the torque nearest 0 its bounds allow (its cost α·τ² has one
    least point); the brake, any magnitude it gives without current, from m_lo
    up to :func:`_free_brake_top` (at standstill it holds up to its drag), of
    which the one nearest s·(e − τ) has the least error.  ``e``, ``t_lo`` and
    ``t_hi`` (default ``p``'s) may carry a leading motor axis.

    Returns
    -------
    m, tau_m : ndarray
        Brake magnitude and motor torque per sample, N·m.
    """
    e = p.e if e is None else e
    t = _clip(0.0, p.t_lo if t_lo is None else t_lo, p.t_hi if t_hi is None else t_hi)
    shape = np.broadcast_shapes(np.shape(e), np.shape(t))
    if not p.has_brake:
        return np.zeros(shape), np.broadcast_to(t, shape).copy()
    top = np.minimum(np.maximum(p.m_lo, _free_brake_top(p)), p.m_hi)
    m = _clip(p.s * (e - t), p.m_lo, top)
    return np.broadcast_to(m, shape).copy(), np.broadcast_to(t, shape).copy()


def regime_candidates(e, s, lo, hi, wa, q, a, sig, seg_lo, seg_hi, valid0, wr, wrss, wrsa):
    """The per-sample closed forms of the three motor regimes, one regime at a time.

    For fixed brake magnitude m the best motor torque is κ·r clipped to [lo, hi]
    (κ = q/(wa + q), r = e − s·m), so on each brake segment the sample's
    Lagrangian is a quadratic in m on each of three ranges: motor at its lower
    bound, interior, at its upper bound.  Arguments broadcast (samples, or
    motor × sample pairs, against segments); ``valid0`` marks the segments a
    sample may use.

    Yields
    ------
    (f, m, t)
        Per regime: the Lagrangian value (inf where the regime or segment does
        not apply), the brake magnitude (N·m) and motor torque (N·m) of its
        clipped stationary point, shaped like the segments' broadcast.
    """
    kappa = q / (wa + q)
    beta = wa * kappa
    r_lo, r_hi = lo / kappa, hi / kappa
    # brake magnitude ranges of the regimes, m = s·(e − r): motor at its lower bound
    # (r <= r_lo), interior (r_lo <= r <= r_hi), at its upper bound (r >= r_hi)
    inf = np.where(s > 0, np.inf, -np.inf)
    ends = (
        ("lo", s * (e - r_lo), inf),
        ("in", s * (e - r_lo), s * (e - r_hi)),
        ("hi", s * (e - r_hi), -inf),
    )
    for regime, x1, x2 in ends:
        lo_r = np.maximum(seg_lo, np.minimum(x1, x2))
        hi_r = np.minimum(seg_hi, np.maximum(x1, x2))
        valid = valid0 & (lo_r <= hi_r)
        if regime == "in":
            m_star = safe_div(beta * s * e - wrsa, wrss + beta, lo_r)
        else:
            bnd = lo if regime == "lo" else hi
            m_star = safe_div(q * s * (e - bnd) - wrsa, wrss + q, lo_r)
        m_c = np.clip(m_star, lo_r, hi_r)
        r = e - s * m_c
        if regime == "in":
            t_c = np.clip(kappa * r, lo, hi)
        else:
            t_c = np.broadcast_to(lo if regime == "lo" else hi, m_c.shape)
        cur = a + sig * m_c
        f = np.where(valid, wr * cur * cur + wa * t_c * t_c + q * (r - t_c) ** 2, np.inf)
        yield f, m_c, t_c


def _three_regimes(c: _Prepared, q: float, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact per-sample minimisers on ``rows`` with the motor bounds as three regimes."""
    p = c.p
    best_f = np.full((len(rows), 1), np.inf)
    best_m = np.zeros((len(rows), 1))
    best_t = np.zeros((len(rows), 1))
    for f, m_c, t_c in regime_candidates(
        c.e[rows],
        c.s[rows],
        p.t_lo[rows, None],
        p.t_hi[rows, None],
        c.wa[rows],
        q,
        c.a,
        c.sig,
        c.lo_i[rows],
        c.hi_i[rows],
        c.valid[rows],
        c.wr[rows],
        c.wrss[rows],
        c.wrsa[rows],
    ):
        fk, mk, tk = _pick(f, f, m_c, t_c)
        better = fk[:, None] < best_f
        best_f = np.where(better, fk[:, None], best_f)
        best_m = np.where(better, mk[:, None], best_m)
        best_t = np.where(better, tk[:, None], best_t)
    return best_m[:, 0], best_t[:, 0]


def solve_for_multiplier(
    p: AllocationProblem, mu: float, prepared: _Prepared | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Per-sample minimisers of the Lagrangian for multiplier ``mu`` (vectorised, exact).

    With a motor, every sample is first solved as if the motor had no bounds
    (value h(m) + β·r², a lower bound of the true one); where the motor torque
    κ·r that gives is within its bounds, that is the exact minimiser.  Only the
    samples where it is not are solved again with the three motor regimes.

    Returns
    -------
    m, tau_m : ndarray
        Brake magnitude and motor torque per sample, N·m.
    """
    if mu <= 0.0:
        return zero_current_allocation(p)
    c = prepared or _Prepared(p)
    q = mu / p.n
    if c.halves:
        return _two_sided(c, q)
    if not p.has_motor:
        # the only regime: τ_m = 0, value h(m) + q·(e − s·m)²
        m_c = _clip((q * c.se - c.wrsa) / (c.wrss + q), c.lo_i, c.hi_i)
        r = c.e - c.s * m_c
        cur = c.a + c.sig * m_c
        f = np.where(c.valid, c.wr * cur * cur + q * r * r, np.inf)
        (m,) = _pick(f, m_c)
        return m, np.zeros(p.n)
    kappa = q / (c.wa + q)
    beta = c.wa * kappa
    m_c = _clip((beta * c.se - c.wrsa) / (c.wrss + beta), c.lo_i, c.hi_i)
    r = c.e - c.s * m_c
    cur = c.a + c.sig * m_c
    f = np.where(c.valid, c.wr * cur * cur + beta * r * r, np.inf)
    m, r_best = _pick(f, m_c, r)
    t = kappa[:, 0] * r_best
    out = np.flatnonzero((t < p.t_lo) | (t > p.t_hi))
    if out.size:
        m[out], t[out] = _three_regimes(c, q, out)
    return m, t


def _two_sided(c: _Prepared, q: float) -> tuple[np.ndarray, np.ndarray]:
    """Per-sample minimisers where the motor's cost differs on the two sides of u = 0.

    For a fixed brake magnitude the best unbounded u has the sign of the residual
    r = e − s·m, so the motor-unbounded value is β₊·r² where r ≥ 0 and β₋·r² where
    r ≤ 0: on each brake segment, split where r changes sign, a convex quadratic
    in m with a closed-form minimiser.  The pieces are set once per problem
    (:meth:`_Prepared._split_at_zero_residual`: one column per segment on the
    side it starts on, one more for the segment that contains r = 0), so both
    sides are solved in one pass.  Where the u this gives is within its side's
    bounds it is the exact minimiser; the other samples are solved on each side
    with the three motor regimes and the better side is kept.
    """
    neg, pos = c.halves
    p = c.p
    e, s = neg.e, neg.s
    k_pos = q / (pos.wa + q)
    k_neg = q / (neg.wa + q)
    b_pos, b_neg = pos.wa * k_pos, neg.wa * k_neg
    beta = np.where(c.col_pos, b_pos, b_neg)
    m_c = np.minimum(
        np.maximum((beta * pos.se - pos.wrsa) / (pos.wrss + beta), c.col_lo), c.col_hi
    )
    r = e - s * m_c
    cur = pos.a + pos.sig * m_c
    f = np.where(c.col_valid, pos.wr * cur * cur + beta * r * r, np.inf)
    fk, mk, rk = _pick(f, f, m_c, r)
    # the extra column (the straddling segment's part on the other side)
    bx = np.where(c.x_pos, b_pos[:, 0], b_neg[:, 0])
    se, wr = pos.se[:, 0], pos.wr[:, 0]
    mx = np.minimum(np.maximum((bx * se - c.x_wrsa) / (c.x_wrss + bx), c.x_lo), c.x_hi)
    rx = e[:, 0] - s[:, 0] * mx
    cx = c.x_a + c.x_sig * mx
    fx = np.where(c.x_has, wr * cx * cx + bx * rx * rx, np.inf)
    take = fx < fk
    m = np.where(take, mx, mk)
    r_best = np.where(take, rx, rk)
    t = r_best * np.where(r_best >= 0.0, k_pos[:, 0], k_neg[:, 0])
    on_pos = t >= 0.0
    lo = np.where(on_pos, pos.p.t_lo, neg.p.t_lo)
    hi = np.where(on_pos, pos.p.t_hi, neg.p.t_hi)
    side_empty = np.where(on_pos, c.empty[1], c.empty[0])
    out = np.flatnonzero((t < lo) | (t > hi) | side_empty)
    if out.size:
        best_v = np.full(out.size, np.inf)
        best_m, best_t = m[out].copy(), t[out].copy()
        for ch, empty in zip(c.halves, c.empty, strict=True):
            m_h, t_h = _three_regimes(ch, q, out)
            i_b = p.brake_current(m_h)
            res = p.e[out] - p.s[out] * m_h - t_h
            val = p.w[out] * p.r_brake * i_b * i_b + ch.wa[out, 0] * t_h * t_h + q * res * res
            val = np.where(empty[out], np.inf, val)
            better = val < best_v
            best_v = np.where(better, val, best_v)
            best_m = np.where(better, m_h, best_m)
            best_t = np.where(better, t_h, best_t)
        m[out], t[out] = best_m, best_t
    return m, t


def least_error_candidates(p: AllocationProblem, t, lo, hi, alpha, segments=None):
    """Per sample and brake segment, the least-energy split of a total torque ``t``.

    The motor torque τ_m = t − s·m must lie in [lo, hi], so m lies in
    s·[t − hi, t − lo] within the segment; on it the energy R_b·(a + σ·m)² +
    α·τ_m² is a quadratic with a clipped stationary point.  ``t``, ``lo``,
    ``hi`` and ``alpha`` broadcast against samples × 1 (a leading motor axis
    is allowed).

    ``segments``, if given, are the indices of the segments to try, one row
    per sample (broadcast like ``t`` against a last axis of candidates);
    otherwise every segment is tried.

    Returns
    -------
    (f, m, t)
        The energy per segment (inf where the segment cannot hold the split),
        the brake magnitude and the motor torque, N·m.
    """
    if segments is None:
        a, sig = p.seg_a[None, :], p.seg_sigma[None, :]
        seg_lo, seg_hi = p.seg_lo[None, :], p.seg_hi[None, :]
    else:
        a, sig = p.seg_a[segments], p.seg_sigma[segments]
        seg_lo, seg_hi = p.seg_lo[segments], p.seg_hi[segments]
    return split_candidates(
        p.s[:, None], p.m_lo[:, None], p.m_hi, p.r_brake, a, sig, seg_lo, seg_hi, t, lo, hi,
        alpha,
    )  # fmt: skip


def split_candidates(s, m_lo, m_hi, r_brake, a, sig, seg_lo, seg_hi, t, lo, hi, alpha):
    """:func:`least_error_candidates` on explicit arrays (all broadcast together).

    ``s`` and ``m_lo`` are the brake's sign and least magnitude per sample,
    ``a``, ``sig``, ``seg_lo``, ``seg_hi`` its map's segments (a + σ·m on
    [start, end]), ``m_hi`` its largest magnitude and ``r_brake`` its coil
    resistance; ``t`` the total torque, ``lo``, ``hi`` the motor's bounds and
    ``alpha`` its cost coefficient.
    """
    seg_lo = np.maximum(seg_lo, m_lo)
    seg_hi = np.minimum(seg_hi, m_hi)
    # τ_m = t − s·m must lie in [lo, hi]  →  m in s·[t − hi, t − lo]
    x1, x2 = s * (t - hi), s * (t - lo)
    lo_i = np.maximum(seg_lo, np.minimum(x1, x2))
    hi_i = np.minimum(seg_hi, np.maximum(x1, x2))
    valid = lo_i <= hi_i + 1e-12
    hi_i = np.maximum(hi_i, lo_i)
    den = r_brake * sig * sig + alpha
    m_star = safe_div(alpha * s * t - r_brake * sig * a, den, lo_i)
    m_c = _clip(m_star, lo_i, hi_i)
    t_c = _clip(t - s * m_c, lo, hi)
    cur = a + sig * m_c
    f = np.where(valid, r_brake * cur * cur + alpha * t_c * t_c, np.inf)
    return f, m_c, t_c


def least_error_rows(
    p0: AllocationProblem, t_lo, t_hi, alpha, e=None
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`least_error` of motors that share ``p0``'s brake (one motor: ``p0``'s
    own): per motor and sample the demand clipped to what brake and motor can
    add, split for least energy R_b·G(m)² + α·τ².

    ``t_lo``, ``t_hi`` (motors × samples) and ``alpha`` (per motor, or per motor
    and sample) are the motors'; ``e``, the demand, is one row per motor or one
    for all (``p0``'s by default).

    The split's energy on m >= P = max(L, m_lo, s·T) (L the least m the motor's
    bounds allow) cannot fall where G is non-negative and non-decreasing: both
    terms rise there.  So only the segments from the one that holds L to the
    last that starts at or below P are candidates: the (motor, sample) pairs
    with one are split on it in one array, the others on theirs
    (:func:`split_candidates`), each taking the
    first least value as over every segment.  Every segment stays a candidate
    where the map falls somewhere.
    """
    alpha = np.asarray(alpha, float)
    if compiled.enabled():
        return _least_error_compiled(p0, t_lo, t_hi, alpha, e)
    b_lo = np.where(p0.s > 0, p0.m_lo, -p0.m_hi)
    b_hi = np.where(p0.s > 0, p0.m_hi, -p0.m_lo)
    total = np.clip(p0.e if e is None else e, b_lo + t_lo, b_hi + t_hi)
    alpha = np.broadcast_to(alpha[:, None] if alpha.ndim == 1 else alpha, total.shape)
    ends = _least_error_ends(p0, total, t_lo, t_hi)
    if ends is None:
        f, m_c, t_c = least_error_candidates(
            p0, total[..., None], t_lo[..., None], t_hi[..., None], alpha[..., None]
        )
        k = np.argmin(f, axis=-1)
        return _take(f, k, m_c), _take(f, k, t_c)
    first, last = ends
    f_c, m_c, t_c = least_error_candidates(
        p0, total[..., None], t_lo[..., None], t_hi[..., None], alpha[..., None],
        segments=first[..., None],
    )  # fmt: skip
    m, t = m_c[..., 0], np.broadcast_to(t_c, m_c.shape)[..., 0].copy()
    rows, cols = np.nonzero(last > first)
    if rows.size:
        # the pairs with more candidates: the next segments one at a time, each taken
        # where it is strictly better (the first least value, as argmin over all)
        f_b, m_b, t_b = f_c[..., 0][rows, cols], m[rows, cols], t[rows, cols]
        span = last[rows, cols] - first[rows, cols]
        on = np.arange(rows.size)
        for j in range(1, int(span.max()) + 1):
            if j > 1:
                on = on[span[on] >= j]
            r, c = rows[on], cols[on]
            seg = first[r, c] + j
            f, m_j, t_j = split_candidates(
                p0.s[c], p0.m_lo[c], p0.m_hi, p0.r_brake,
                p0.seg_a[seg], p0.seg_sigma[seg], p0.seg_lo[seg], p0.seg_hi[seg],
                total[r, c], t_lo[r, c], t_hi[r, c], alpha[r, c],
            )  # fmt: skip
            better = f < f_b[on]
            at = on[better]
            f_b[at], m_b[at], t_b[at] = f[better], m_j[better], t_j[better]
        m[rows, cols] = m_b
        t[rows, cols] = t_b
    return m, t


def _least_error_compiled(p0: AllocationProblem, t_lo, t_hi, alpha, e):
    """:func:`least_error_rows` by the compiled loop (the same allocations)."""
    from . import kernels

    t_lo = np.ascontiguousarray(t_lo, float)
    t_hi = np.ascontiguousarray(t_hi, float)
    e = np.asarray(p0.e if e is None else e, float)
    e = np.ascontiguousarray(e if e.ndim == 2 else e[None, :])
    alpha = np.ascontiguousarray(
        np.broadcast_to(alpha[:, None] if alpha.ndim == 1 else alpha, t_lo.shape)
    )
    m, t = np.empty(t_lo.shape), np.empty(t_lo.shape)
    kernels.least_error_split(
        e, t_lo, t_hi, alpha, np.ascontiguousarray(p0.s, float),
        np.ascontiguousarray(np.broadcast_to(p0.m_lo, (p0.n,)), float), float(p0.m_hi),
        float(p0.r_brake), np.ascontiguousarray(p0.seg_a, float),
        np.ascontiguousarray(p0.seg_sigma, float), np.ascontiguousarray(p0.seg_lo, float),
        np.ascontiguousarray(p0.seg_hi, float), not _rising_map(p0), m, t,
    )  # fmt: skip
    return m, t


def _rising_map(p0: AllocationProblem) -> bool:
    """Whether the brake's current rises with torque (non-negative, non-decreasing,
    continuous between segments): only then may the least-error split skip segments."""
    cur_lo = p0.seg_a + p0.seg_sigma * p0.seg_lo
    cur_hi = p0.seg_a + p0.seg_sigma * p0.seg_hi
    rising = np.all(p0.seg_sigma >= 0.0) and np.all(cur_lo >= -1e-12)
    return bool(p0.seg_lo.size >= 2 and rising and np.all(cur_hi[:-1] <= cur_lo[1:] + 1e-12))


def _least_error_ends(p0: AllocationProblem, total, t_lo, t_hi):
    """The first and last candidate segment of :func:`least_error_rows` per motor and
    sample (indices into the map's segments), or None for every segment."""
    n_seg = p0.seg_lo.size
    if not _rising_map(p0):
        return None  # a map that falls somewhere: every segment stays
    s = p0.s
    # m within s·[T − hi, T − lo] and [m_lo, T_b]: its least value L, and P
    low = np.maximum(np.minimum(s * (total - t_hi), s * (total - t_lo)), p0.m_lo)
    top = np.maximum(low, np.maximum(p0.m_lo, s * total))
    first = np.clip(np.searchsorted(p0.seg_hi, low.ravel(), side="left"), 0, n_seg - 1)
    last = np.clip(np.searchsorted(p0.seg_lo, top.ravel(), side="right") - 1, 0, n_seg - 1)
    return first.reshape(low.shape), np.maximum(last, first).reshape(low.shape)


def least_error(p: AllocationProblem) -> tuple[np.ndarray, np.ndarray]:
    """The least-error allocation, and among those the one of least energy.

    Per sample the total torque is the demand clipped to what brake and motor
    can add together; the split between them minimises the sample's energy.
    Where the motor's cost differs on the two sides of u = 0, each side is
    solved and the one of smaller error (then smaller energy) kept per sample.
    """
    if p.halves:
        sides = [least_error(p.half(h)) for h in p.halves]
        err = [
            np.where(h.empty, np.inf, (p.e - p.s * m - t) ** 2)
            for h, (m, t) in zip(p.halves, sides, strict=True)
        ]
        energy = [_sample_energy(p, m, t) for m, t in sides]
        least = np.minimum(err[0], err[1])
        tol = least * 1e-12 + 1e-300
        ok1 = err[1] <= least + tol
        ok0 = err[0] <= least + tol
        take = ok1 & (~ok0 | (energy[1] < energy[0]))
        return (
            np.where(take, sides[1][0], sides[0][0]),
            np.where(take, sides[1][1], sides[0][1]),
        )
    lo_tot, hi_tot = p.total_bounds()
    if not (p.t_lo.any() or p.t_hi.any()):
        # no motor torque (a design without a motor): the brake renders the whole
        # clipped demand, m = s·T, with nothing to split
        total = np.clip(p.e, lo_tot, hi_tot)
        m = np.clip(p.s * total, p.m_lo, p.m_hi) if p.has_brake else np.zeros(p.n)
        return m, np.zeros(p.n)
    alpha = np.broadcast_to(np.asarray(p.cost_coefficient, float), (p.n,))
    m, t = least_error_rows(p, p.t_lo[None, :], p.t_hi[None, :], alpha[None, :])
    return m[0], t[0]


def _least_error_for_share(p: AllocationProblem, u: float) -> tuple[np.ndarray, np.ndarray]:
    """Least-error allocation with the motor's share of the brake's shortfall scaled by u."""
    b_lo, b_hi = np.where(p.s > 0, p.m_lo, -p.m_hi), np.where(p.s > 0, p.m_hi, -p.m_lo)
    gap = p.e - np.clip(p.e, b_lo, b_hi)
    t = np.clip(u * gap, p.t_lo, p.t_hi)
    m = np.clip(p.s * (p.e - t), p.m_lo, p.m_hi) if p.has_brake else np.zeros(p.n)
    return m, t


def largest_share_within(probe, limit, gap, t_lo, t_hi, rho, t_one, active) -> np.ndarray:
    """Per row, the largest float u in [0, 1] whose motor torques keep the RMS limit.

    The motor torques of share u are τ = clip(u·g, τ_lo, τ_hi) (g the brake's
    shortfall) and the rated RMS is sqrt(mean(ρ·τ²)), ρ = 1/(N·κ)² per sample
    (fixed for u > 0: the sign of τ is that of g).  The RMS rises with u, in
    floating point too, so the answer is the u that bisection from [0, 1]
    reaches, where lo and hi are adjacent floats.  On a piece where no sample
    changes between clipped and free the mean square is (u²·A + C)/n, A =
    Σ_free ρ·g², C = Σ_clipped ρ·τ², so each step probes that piece's root
    where it lies strictly inside the bracket (the next float inward where it
    points at the bracket's end, the midpoint every fourth step and where the
    root is of no use), which ends in a few steps where bisection takes 53.

    Parameters
    ----------
    probe : callable
        ``probe(u)`` for a vector u (one entry per row) gives the RMS per row
        (compared with ``limit`` exactly as the caller accepts it) and the
        motor torques (rows × samples).
    limit : ndarray
        The RMS limit per row, N·m.
    gap, t_lo, t_hi, rho : ndarray
        g, τ_lo, τ_hi and ρ, broadcast to rows × samples.
    t_one : ndarray
        The motor torques at u = 1 (rows × samples): the first piece.
    active : ndarray of bool
        The rows to solve, each with RMS(0) <= limit < RMS(1); the others get 0.

    Returns
    -------
    ndarray
        u per row.
    """
    k = np.shape(limit)[0]
    n = np.shape(t_one)[-1]
    lo, hi = np.zeros(k), np.ones(k)
    t = np.broadcast_to(t_one, (k, n))
    target = n * np.asarray(limit, float) ** 2
    g2 = rho * gap * gap
    for step in range(300):  # every fourth step halves the bracket at least
        todo = active & (np.nextafter(lo, np.inf) < hi)
        if not todo.any():
            break
        free = (t > t_lo) & (t < t_hi)
        a = np.where(free, g2, 0.0).sum(axis=-1)
        c = np.where(free, 0.0, rho * t * t).sum(axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            root = np.sqrt(np.maximum(target - c, 0.0) / a)
        mid = 0.5 * (lo + hi)
        inside = np.isfinite(root) & (root > lo) & (root < hi)
        x = np.where(inside, root, mid)
        if step % 4 != 3:
            x = np.where(np.isfinite(root) & (root <= lo), np.nextafter(lo, np.inf), x)
            x = np.where(np.isfinite(root) & (root >= hi), np.nextafter(hi, -np.inf), x)
        else:
            x = mid
        x = np.where(todo, x, lo)
        got, t_x = probe(x)
        ok = got <= limit
        lo = np.where(todo & ok, x, lo)
        hi = np.where(todo & ~ok, x, hi)
        t = np.where(todo[:, None], t_x, t)
    return np.where(active, lo, 0.0)


def least_error_rms(p: AllocationProblem) -> tuple[np.ndarray, np.ndarray]:
    """The least-error allocation under the motor's RMS limit (exact, no NLP).

    Without the brake's energy, per sample the PI term depends on the motor
    torque τ only through the distance of e − τ to the brake's interval
    s·[m_lo, T_b]: with g = e − clip(e, brake interval) the shortfall the brake
    leaves, dualising (1/n)·Σ τ² ≤ T_cont² with ν ≥ 0 gives per sample
    min (g − τ)² + ν·τ² over the motor's bounds, so τ = clip(g/(1 + ν), τ_lo, τ_hi)
    and the brake takes what is left, m = clip(s·(e − τ), m_lo, T_b).  The RMS
    of τ rises with u = 1/(1 + ν) ∈ [0, 1], and u is the largest float that
    keeps the limit (:func:`largest_share_within`, the u bisection reaches).  Where the limit does not bind, :func:`least_error`
    (which also splits each sample for least energy) is returned if it holds the
    limit, else the split with the least motor torque (u = 1).  Where even u = 0
    (each motor torque the one nearest zero its bounds allow) breaks the limit,
    that allocation is returned and the rating check reports the RMS.

    Returns
    -------
    m, tau_m : ndarray
        Brake magnitude and motor torque per sample, N·m.
    """
    limit = p.rms_limit_nm
    if limit is None or not p.has_motor:
        return least_error(p)

    def rms(t: np.ndarray) -> float:  # of the electromagnetic torque, the rated one
        te = p.em_torque(t)
        return float(np.sqrt(np.mean(te * te)))

    best = least_error(p)
    if rms(best[1]) <= limit:
        return best
    full = _least_error_for_share(p, 1.0)
    if rms(full[1]) <= limit:
        return full
    least_motor = _least_error_for_share(p, 0.0)
    if rms(least_motor[1]) > limit:
        return least_motor
    b_lo, b_hi = np.where(p.s > 0, p.m_lo, -p.m_hi), np.where(p.s > 0, p.m_hi, -p.m_lo)
    gap = p.e - np.clip(p.e, b_lo, b_hi)
    # ρ = (τ_e/τ)² per sample, fixed for u > 0 (where τ = 0 it does not count)
    te_full = p.em_torque(full[1])
    with np.errstate(divide="ignore", invalid="ignore"):
        rho = np.where(full[1] != 0.0, (te_full / full[1]) ** 2, 0.0)

    def probe(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t = _least_error_for_share(p, float(u[0]))[1]
        return np.array([rms(t)]), t[None, :]

    u = largest_share_within(
        probe, np.array([float(limit)]), gap, p.t_lo, p.t_hi, rho, full[1][None, :],
        np.array([True]),
    )  # fmt: skip
    return _least_error_for_share(p, float(u[0]))


def _sample_energy(p: AllocationProblem, m, t):
    i_b = p.brake_current(m)
    return p.w * (p.r_brake * i_b**2 + p.motor_alpha(t) * t**2)


def _fill_gap(p: AllocationProblem, cheap, accurate):
    """Move samples from ``cheap`` to ``accurate`` until the budget holds (least energy first)."""
    m0, t0 = cheap
    m1, t1 = accurate
    err0 = (p.e - p.s * m0 - t0) ** 2
    err1 = (p.e - p.s * m1 - t1) ** 2
    d_pi = (err0 - err1) / p.n  # PI gained by switching, ≥ 0 where it helps
    d_e = _sample_energy(p, m1, t1) - _sample_energy(p, m0, t0)
    idx = np.flatnonzero(d_pi > 0)
    order = idx[np.argsort(d_e[idx] / d_pi[idx], kind="stable")]
    need = float(np.mean(err0)) - p.pi_max_nm2
    gained = np.cumsum(d_pi[order])
    k = int(np.searchsorted(gained, need * (1 + 1e-12))) + 1
    if k > len(order):
        return m1, t1
    switch = order[:k]
    m, t = m0.copy(), t0.copy()
    m[switch], t[switch] = m1[switch], t1[switch]
    return m, t


def newton_target(x: float, f: float, slope: float) -> float:
    """The Newton point x − f/f' (nan where the slope gives none)."""
    if not (np.isfinite(slope) and slope != 0.0 and np.isfinite(f)):
        return float("nan")
    return x - f / slope


#: the largest step of the bracketing search in log μ (a factor 1e4 in μ)
_MAX_JUMP = float(np.log(1e4))


def _ratio_step(ratio: float) -> float:
    """A step in log μ for a PI ``ratio`` from the budget: far from the optimum PI falls
    roughly as 1/μ², so step by √ratio, with margins."""
    return float(np.log(np.clip(1.3 * np.sqrt(max(ratio, 1.0)), 1.5, 1e4)))


def bracketing_step(
    last: tuple[float, float, float],
    up: bool,
    lo_pi: float,
    hi_pi: float,
    budget: float,
    pi_min: float,
) -> float:
    """The next log μ while the budget is not yet bracketed.

    The Newton point of the last probe ``(x, f, f')`` (f = log PI − log target)
    where it moves the right way (``up``: no feasible μ yet, so upwards; else
    down to an infeasible one), else a step by the PI's ratio to the budget;
    at most :data:`_MAX_JUMP`.  Shared by the per-design search and the
    batched one (:mod:`sbwopt.allocation.batched`).
    """
    x_now, f_now, slope = last
    dx = newton_target(x_now, f_now, slope) - x_now
    if up:
        if not dx > 0.0:
            dx = _ratio_step((lo_pi - pi_min) / max(budget - pi_min, 1e-300))
    elif not dx < 0.0:
        dx = -_ratio_step((budget - pi_min) / max(hi_pi - pi_min, 1e-300))
    return x_now + float(np.clip(dx, -_MAX_JUMP, _MAX_JUMP))


def _illinois(
    probe: Callable[[float], tuple[float, bool] | tuple[float, bool, float] | None],
    xa: float,
    fa: float,
    xb: float,
    fb: float,
    *,
    settled: Callable[[], bool],
    narrow: Callable[[float, float], bool],
    max_steps: int,
    count: int = 0,
    bisect_every: int = 0,
    last: tuple[float, float, float] | None = None,
) -> int | None:
    """Safeguarded Newton and regula falsi (Illinois variant) on a bracket [xa, xb].

    f is positive at ``xa`` and not positive at ``xb``.  Where the probe gives
    the slope f'(x), each step tries the Newton point of the last probe; where
    that falls outside the bracket, or the bracket has not halved over the last
    two steps, it tries the secant point of (xa, fa), (xb, fb) — a bisection
    where that falls outside the bracket or on every ``bisect_every``-th
    secant step — and replaces the end on its side; the kept end's value is
    halved when the same end is replaced twice in a row, so the bracket shrinks
    from both sides.

    Parameters
    ----------
    probe : callable
        ``probe(x) -> (f(x), above)`` or ``(f(x), above, f'(x))``, ``above``
        true where x replaces ``xa``; None to abandon the search.  The caller
        keeps what it needs of each probe.
    xa, fa, xb, fb : float
        The bracket's ends and f there.
    settled : callable
        Checked before each step: true when the current ``xb`` end is good enough.
    narrow : callable
        ``narrow(xa, xb)``, checked before each step: true when the bracket is
        too narrow to go on.
    max_steps : int
        At most this many probes.
    count : int
        Steps counted before this search (for ``bisect_every``).
    bisect_every : int
        Bisect on every secant step whose count is a multiple of it (0: never).
    last : tuple, optional
        ``(x, f(x), f'(x))`` of the last probe before this search, for a first
        Newton step.

    Returns
    -------
    int or None
        ``count`` plus the probes made; None where ``probe`` abandoned the search.
    """
    br = IllinoisBracket(xa, fa, xb, fb, count=count, bisect_every=bisect_every, last=last)
    for _ in range(max_steps):
        if narrow(br.xa, br.xb) or settled():
            break
        x = br.next_x()
        out = probe(x)
        if out is None:
            return None
        br.update(x, out[0], out[1], out[2] if len(out) > 2 else None)
    return br.count


class IllinoisBracket:
    """The state of :func:`_illinois`'s safeguarded Newton / Illinois steps on [xa, xb].

    f is positive at ``xa`` and not positive at ``xb``.  :meth:`next_x` is the
    next point to probe (the Newton point of the last probe where the bracket
    halved over the last two steps, else the secant point, else a bisection),
    and :meth:`update` takes f there.  Shared by the per-design search and the
    batched one (:mod:`sbwopt.allocation.batched`), which drives one per motor.
    """

    def __init__(
        self,
        xa: float,
        fa: float,
        xb: float,
        fb: float,
        *,
        count: int = 0,
        bisect_every: int = 0,
        last: tuple[float, float, float] | None = None,
    ):
        self.xa, self.fa, self.xb, self.fb = xa, fa, xb, fb
        self.count = count
        self.bisect_every = bisect_every
        self.last = last
        self.side = 0
        self.widths = [np.inf, np.inf]  # the bracket's width before the last two steps

    def next_x(self) -> float:
        """The next point to probe (counts a step)."""
        xa, fa, xb, fb = self.xa, self.fa, self.xb, self.fb
        self.count += 1
        x = float("nan")
        if self.last is not None and (xb - xa) <= 0.5 * self.widths[0]:
            x = newton_target(*self.last)
        if not xa < x < xb:
            x = xb - fb * (xb - xa) / (fb - fa) if fb != fa else 0.5 * (xa + xb)
            every = self.bisect_every
            if not (xa < x < xb) or (every and self.count % every == 0):
                x = 0.5 * (xa + xb)
        self.widths = [self.widths[1], xb - xa]
        return x

    def update(self, x: float, fx: float, above: bool, slope: float | None = None) -> None:
        """Take f(x) (and f'(x) where known); ``above``: x replaces ``xa``."""
        self.last = (x, fx, slope) if slope is not None else None
        if above:
            self.xa, self.fa = x, fx
            if self.side == -1:
                self.fb *= 0.5
            self.side = -1
        else:
            self.xb, self.fb = x, fx
            if self.side == 1:
                self.fa *= 0.5
            self.side = 1


def _pi_log_slope(c: _Prepared, q: float, m: np.ndarray, t: np.ndarray, pi: float) -> float:
    """d log PI / d log μ at the per-sample minimisers (m, t) for q = μ/n (≤ 0).

    From the closed forms of :func:`solve_for_multiplier`: with the residual
    ρ = e − s·m − τ_m and the motor's cost coefficient a_m, per sample
    dρ/dq = −ρ·(1/(a_m + q) + β'/(a_b + β)) where neither brake nor motor is
    at a bound (β = a_m·q/(a_m + q), β' = (a_m/(a_m + q))², a_b = w·R_b·σ² of
    the brake's segment), −ρ/(a_m + q) with the brake at a knot, −ρ/(a_b + q)
    with the motor at a bound, 0 with both; then
    d log PI/d log q = (2q/(n·PI))·Σ ρ·dρ/dq.  Exact on the piece where no
    sample changes regime, which is what a Newton step needs.
    """
    p = c.p
    if pi <= 0.0:
        return float("nan")
    res = p.e - p.s * m - t
    if p.halves:
        neg, pos = c.halves
        on_pos = t >= 0.0
        wa = np.where(t > 0.0, pos.wa[:, 0], neg.wa[:, 0])
        lo = np.where(on_pos, pos.p.t_lo, neg.p.t_lo)
        hi = np.where(on_pos, pos.p.t_hi, neg.p.t_hi)
    else:
        wa = np.broadcast_to(c.wa[:, 0], (p.n,))
        lo, hi = p.t_lo, p.t_hi
    motor_free = (t > lo) & (t < hi) & (t != 0.0)
    if p.has_brake:
        knots = c.knots
        at = np.clip(np.searchsorted(knots, m), 0, knots.size - 1)
        brake_free = (knots[at] != m) & (m != p.m_lo)
        k = np.clip(np.searchsorted(p.seg_hi, m, side="left"), 0, len(p.seg_hi) - 1)
        sig = p.seg_sigma[k]
        ab = p.w * p.r_brake * sig * sig
    else:
        brake_free = np.zeros(p.n, bool)
        ab = np.zeros(p.n)
    d = residual_rate(motor_free, brake_free, wa, q, ab)
    return float(-2.0 * q * np.dot(res * res, d) / (p.n * pi))


def residual_rate(motor_free, brake_free, wa, q, ab):
    """−(dρ/dq)/ρ per sample, the term of :func:`_pi_log_slope` (arrays broadcast).

    1/(a_m + q) + β'/(a_b + β) with motor and brake free (β = a_m·q/(a_m + q),
    β' = (a_m/(a_m + q))²), 1/(a_m + q) with the brake at a knot, 1/(a_b + q)
    with the motor at a bound, 0 with both; ``wa`` is a_m = w·α, ``ab`` a_b =
    w·R_b·σ² of the brake's segment.
    """
    wq = wa + q
    ratio = safe_div(wa, wq, 0.0)
    beta = ratio * q
    with np.errstate(divide="ignore", invalid="ignore"):  # the branches not taken
        return np.where(
            motor_free,
            np.where(brake_free, 1.0 / wq + ratio * ratio / (ab + beta), 1.0 / wq),
            np.where(brake_free, 1.0 / (ab + q), 0.0),
        )


def solve_separable(
    p: AllocationProblem, mu_hint: float | None = None, _nu: float = 0.0
) -> SeparableSolution:
    """Solve the allocation problem by per-sample minimisation and a search on μ.

    The search on x = log μ takes Newton steps on f = log PI − log B with the
    analytic slope (:func:`_pi_log_slope`), aimed at the middle of the window
    B·(1 − 1e-10) ≤ PI ≤ B that settles it, kept inside the bracket found so
    far (:func:`_illinois`).  The least-error allocation is computed only
    where it may be the answer: its PI, the distance of the demand to what
    brake and motor can add together, is known in closed form.

    The motor's RMS limit, if any, is not imposed here (:func:`solve_separable_rms`).

    Parameters
    ----------
    p : AllocationProblem
        The problem (no RMS limit).
    mu_hint : float, optional
        A multiplier expected to be close (e.g. that of a similar design); the
        search starts there.  Only speed depends on it.
    """
    budget = p.pi_max_nm2

    def done(m, t, mu, met, active, it, bound=-np.inf):
        e = p.energy(m, t)
        return SeparableSolution(
            m=m,
            tau_m=t,
            multiplier=mu,
            pi_nm2=p.pi(m, t),
            energy_j=e,
            pi_budget_met=met,
            budget_active=active,
            iterations=it,
            dual_bound_j=e if bound == -np.inf and not active else bound,
        )

    def dual(mu, sol):  # D(μ) = min E + μ·(PI − B) <= E*, at the per-sample minimisers
        return p.energy(*sol) + mu * (p.pi(*sol) - budget)

    lo_tot, hi_tot = p.total_bounds()
    gap = p.e - np.clip(p.e, lo_tot, hi_tot)
    pi_min = float(np.mean(gap * gap))  # the least-error PI, in closed form
    if pi_min >= budget * (1 - 1e-6):  # the least-error allocation may be the answer
        m_inf, t_inf = least_error(p)
        pi_min = p.pi(m_inf, t_inf)
        if pi_min > budget:
            return done(m_inf, t_inf, np.inf, False, True, 0)
        if pi_min >= budget * (1 - _PI_RTOL):  # only the least-error allocations meet it
            return done(m_inf, t_inf, np.inf, True, True, 0)
    m0, t0 = solve_for_multiplier(p, 0.0)
    pi0 = p.pi(m0, t0)
    if pi0 <= budget:
        return done(m0, t0, 0.0, True, False, 0)
    prep = _Prepared(p, _nu)
    target = np.log(budget) + np.log1p(-_AIM_RTOL)  # inside the settling window
    it = 0
    lo_mu, lo_sol, lo_pi = 0.0, (m0, t0), pi0  # largest μ with PI above the budget
    hi_mu, hi_sol, hi_pi = np.inf, None, -np.inf  # smallest μ with PI within it
    last = (0.0, 0.0, float("nan"))

    def probe(x: float) -> tuple[float, bool, float]:
        nonlocal lo_mu, lo_sol, lo_pi, hi_mu, hi_sol, hi_pi, last
        mu_x = float(np.exp(x))
        sol = solve_for_multiplier(p, mu_x, prep)
        val = p.pi(*sol)
        above = val > budget
        if above and mu_x > lo_mu:
            lo_mu, lo_sol, lo_pi = mu_x, sol, val
        elif not above and mu_x < hi_mu:
            hi_mu, hi_sol, hi_pi = mu_x, sol, val
        fx = float(np.log(max(val, 1e-300)) - target)
        slope = _pi_log_slope(prep, mu_x / p.n, sol[0], sol[1], val)
        last = (x, fx, slope)
        return fx, above, slope

    def settled() -> bool:
        return hi_sol is not None and hi_pi >= budget * (1 - _SETTLE_RTOL)

    x = (
        float(np.log(mu_hint))
        if mu_hint is not None and np.isfinite(mu_hint) and mu_hint > 0
        else 0.0
    )
    probe(x)
    it = 1
    # bracket: Newton steps (at most a factor 1e4 in μ), the PI-ratio step where the
    # slope gives no step in the right direction
    while it < _MAX_ITER and not settled() and (lo_mu == 0.0 or hi_sol is None):
        # no feasible μ yet: go up; else down to an infeasible one
        x = bracketing_step(last, hi_sol is None, lo_pi, hi_pi, budget, pi_min)
        if x > 690.0 or x < -690.0:  # μ beyond 1e300 or below 1e-300
            break
        probe(x)
        it += 1
    if hi_sol is None:  # only the limit μ → ∞ meets the budget
        m_inf, t_inf = least_error(p)
        return done(m_inf, t_inf, np.inf, True, True, it)
    if lo_mu > 0.0 and not settled():
        it_done = _illinois(
            probe,
            np.log(lo_mu),
            np.log(lo_pi) - target,
            np.log(hi_mu),
            np.log(max(hi_pi, 1e-300)) - target,
            settled=settled,
            narrow=lambda xa, xb: not ((xb - xa) > 1e-13 * max(1.0, abs(xb))),
            max_steps=_MAX_ITER - it,
            count=it,
            bisect_every=4,
            last=last,
        )
        assert it_done is not None
        it = it_done
    m, t = hi_sol
    bound = dual(hi_mu, hi_sol)
    if lo_mu > 0.0:
        bound = max(bound, dual(lo_mu, lo_sol))
    if hi_pi < budget * (1 - 1e-6):  # PI(μ) jumps across the budget: fill the duality gap
        m_g, t_g = _fill_gap(p, lo_sol, hi_sol)
        if p.pi(m_g, t_g) <= budget * (1 + 1e-12) and p.energy(m_g, t_g) < p.energy(m, t):
            m, t = m_g, t_g
    return done(m, t, hi_mu, True, True, it, bound)


def solve_separable_rms(p: AllocationProblem) -> SeparableSolution | None:
    """The fast path with the motor's RMS limit dualised too (a second multiplier ν).

    With ν ≥ 0 on (1/n)·Σ τ_m² ≤ T_cont², every sample's motor cost becomes
    (w·α + ν/n)·τ_m², so for fixed ν the problem is the separable one; the RMS of
    its solution falls as ν grows, and ν is found by regula falsi on log ν.
    Returns None where this cannot settle it — the PI budget out of reach, or
    no ν meeting both limits — and the caller falls back to the NLP.
    """
    if p.output_rms_limit_nm is not None:  # a second coupled limit: the NLP's
        return None
    limit = p.rms_limit_nm
    assert limit is not None

    def rms(sol):  # of the electromagnetic torque, the rated one
        te = p.em_torque(sol.tau_m)
        return float(np.sqrt(np.mean(te * te)))

    sol0 = solve_separable(p)
    if not sol0.pi_budget_met:
        return None
    if not exceeds(rms(sol0), limit):  # within the rating check's tolerance
        return sol0
    nu_scale = p.n * float(np.median(p.w)) * max(float(np.max(p.cost_coefficient)), 1e-12)
    lo_nu, lo_r = 0.0, rms(sol0)
    nu, hi = nu_scale, None
    for _ in range(40):
        sol = solve_separable(p, _nu=nu)
        if not sol.pi_budget_met:
            return None
        r = rms(sol)
        if r <= limit:
            hi = (nu, sol, r)
            break
        lo_nu, lo_r = nu, r
        nu *= 10.0
    if hi is None:
        return None
    hi_nu, hi_sol, hi_r = hi
    if lo_nu == 0.0:
        lo_nu = hi_nu / 1e6
        lo_r = rms(solve_separable(p, _nu=lo_nu))
        if lo_r <= limit:
            return hi_sol

    def probe(x: float) -> tuple[float, bool] | None:
        nonlocal hi_sol, hi_r
        sol = solve_separable(p, mu_hint=hi_sol.multiplier, _nu=float(np.exp(x)))
        if not sol.pi_budget_met:
            return None
        r = rms(sol)
        above = r > limit
        if not above:
            hi_sol, hi_r = sol, r
        return np.log(max(r, 1e-300) / limit), above

    found = _illinois(
        probe,
        np.log(lo_nu),
        np.log(lo_r / limit),
        np.log(hi_nu),
        np.log(max(hi_r, 1e-300) / limit),
        settled=lambda: hi_r >= limit * (1 - 1e-9),
        narrow=lambda xa, xb: xb - xa < 1e-12,
        max_steps=60,
    )
    return None if found is None else hi_sol
