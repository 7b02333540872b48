"""The separable fast path for many motors at once: designs that share a spring and a brake.

The designs of a search group differ only in their motor, so on one trace their
allocation problems share the brake signs s, the energy weights w, the brake's
drag and its map's segments, and usually the demand after the spring e; the
motor's cost coefficient α and its torque bounds differ (and e, by J·α, for a
motor with a rotor inertia).  :func:`build_group`
builds the shared part once; :func:`solve_group` solves such problems
together: every pass of the per-sample closed forms of
:mod:`sbwopt.allocation.separable` is one array over motors × samples ×
candidate segments, with one multiplier μ per motor, and every motor's search
on μ takes the steps of :func:`~sbwopt.allocation.separable.solve_separable`
(Newton on log PI against log μ with the analytic slope, safeguarded by the
bracket and the Illinois steps) to the same settling window, so each motor
ends at the answer the per-design path gives, to its tolerance.  The
least-error allocation, where the budget may be out of reach, is one array
over motors too.

Three things make the search cheaper than the per-design one besides the one
array.  First, μ nearly scales with α (without a brake the PI of an unbounded
motor depends on μ/α only), so one pilot motor is solved first and every other
motor starts from the pilot's μ scaled by its α.  Second, the first pass of
each motor also gives the *piece model* of PI(μ) (:meth:`_Motors.piece_roots`):
on the range of μ where no sample changes regime every residual is a closed
form in μ with a constant of its own, and samples of one energy weight and
brake segment share the rest, so a few sums are the whole model and its root
takes a few operations per motor.  The next pass, at that root, settles
wherever no sample changed regime on the way: two passes for most motors
instead of three or four (the later steps are the usual Newton and Illinois
ones).  Third, with the motor unbounded only the brake segments that start at
or below max(m_lo, s·e) can hold a sample's minimiser (G ≥ 0 and
non-decreasing), so the samples where the brake stays at its drag need no
segment at all and most others one; the samples are reordered once so that
each kind is a slice, and one pass gives the minimisers, the brake currents,
the PI and its slope together (:meth:`_Motors.step`).

Covered: motors that drive the handwheel directly or behind a stage of
η = 1 (no halves), without an RMS limit, or with one that the budget's
solution keeps (as :func:`~sbwopt.allocation.separable.solve_separable_rms`
takes it), or with one under which the budget is out of reach (the least
error under the limit, :func:`~sbwopt.allocation.separable.least_error_rms`,
bisected for all motors at once where τ_e = u).  A motor's rotor inertia
gives it a demand of its own (e plus its J·α): the arrays then carry one
demand row per motor, and the samples' kinds are those of the largest s·e
over the motors.  Left to :func:`~sbwopt.allocation.optimal.allocate_optimal` design
by design: a lossy stage, an RMS limit that binds while the budget stays
within reach (the RMS multiplier's search), an output RMS limit, a design
without a motor.  A motor whose PI jumps across the budget (a duality gap to
fill) is finished by ``solve_separable`` itself.

The search needs the solutions' metrics, not their results:
:func:`allocate_optimal_group_rows` (``allocate_optimal_group(...,
as_rows=True)``) computes them, with the statuses and the rating checks, as
arrays over motors × samples (:class:`GroupRows`), equal to what each
design's :class:`~sbwopt.allocation.result.AllocationResult` says.
"""

from __future__ import annotations

from collections.abc import Generator, Sequence
from dataclasses import dataclass, replace
from typing import Literal, overload

import numpy as np

from ..components import Motor
from ..design import Design
from ..metrics import METRIC_NAMES, ON_CURRENT_A, supply_energy_j
from ..trace import Trace
from . import compiled
from .drivetrain import Drivetrain, design_backlash_deg, handwheel_accel_rad_s2
from .problem import AllocationProblem, brake_signs
from .ratings import exceeds, motor_limits, rating_violations
from .result import AllocationResult
from .separable import (
    IllinoisBracket,
    SeparableSolution,
    _take,
    bracketing_step,
    largest_share_within,
    least_error,
    least_error_rms,
    least_error_rows,
    regime_candidates,
    residual_rate,
    solve_separable,
    zero_current_allocation,
)

__all__ = [
    "build_group",
    "solve_group",
    "allocate_optimal_group",
    "allocate_optimal_group_rows",
    "GroupRows",
]

#: the settling window, the aim and the step count of :func:`solve_separable`
_PI_RTOL = 1e-10
_SETTLE_RTOL = 1e-12
_AIM_RTOL = 1e-14
_MAX_ITER = 200
#: the least-error allocation may be the answer where its PI is this close to the budget
_LEAST_ERROR_RTOL = 1e-6
#: motors per pass array (motors × samples × segments small enough for the caches)
_CHUNK_MOTORS = 8

_Sol = tuple[np.ndarray, np.ndarray]
#: a search's solution at one μ: brake magnitudes, motor torques, brake currents
_Probe = tuple[np.ndarray, np.ndarray, np.ndarray]
_Search = Generator[float, tuple[float, float, _Probe, float], dict]


@dataclass(frozen=True, eq=False)
class _Pass:
    """What one pass of :meth:`_Motors.step` finds per motor (samples in the search's order).

    ``m``, ``t``, ``ib``: brake magnitudes (N·m), motor torques (N·m), brake
    currents (A), motors × samples; ``pi``: PI per motor, (N·m)²; ``slope``:
    d log PI/d log μ per motor (NaN where the PI is 0); ``sums``: the piece model
    through this pass (:meth:`_Motors.piece_roots`), motors × 4 kinds × energy
    weights × segments, or None.
    """

    m: np.ndarray
    t: np.ndarray
    ib: np.ndarray
    pi: np.ndarray
    slope: np.ndarray
    sums: np.ndarray | None  # the piece model's sums of c² (None: not asked for)


def _rows(idx: np.ndarray) -> np.ndarray | slice:
    """``idx`` as a slice where it is a run of consecutive indices (rows as views, no copy)."""
    ids = idx.tolist()
    if ids and ids == list(range(ids[0], ids[0] + len(ids))):
        return slice(ids[0], ids[0] + len(ids))
    return idx


def _shares_arrays(p: AllocationProblem, ref: AllocationProblem) -> bool:
    """Whether ``p`` has the signs, weights and brake of ``ref`` (its demand may be its
    own: :class:`_Motors` carries one row per motor where they differ)."""
    return (
        p.n == ref.n
        and p.pi_max_nm2 == ref.pi_max_nm2
        and p.m_hi == ref.m_hi
        and p.r_brake == ref.r_brake
        and p.has_brake == ref.has_brake
        and all(
            getattr(p, k) is getattr(ref, k) or np.array_equal(getattr(p, k), getattr(ref, k))
            for k in ("s", "w", "m_lo", "seg_lo", "seg_hi", "seg_a", "seg_sigma")
        )
    )


def _covered(p: AllocationProblem) -> bool:
    """Whether the batched path covers ``p`` (given it shares the group's arrays)."""
    return (
        p.has_motor
        and not p.halves
        and p.side_alpha is None
        and p.output_rms_limit_nm is None
        and np.isscalar(p.alpha)
    )


class _Motors:
    """Arrays of problems that share e, s, w and the brake: motors × samples × segments.

    The search works on the samples in an order of their own (``perm``): first
    those where the brake stays at its drag while the motor is unbounded
    (s·e <= m_lo), then those with one candidate segment, then the others
    (:meth:`_pack`), so that each kind is a slice of every array.
    """

    def __init__(self, problems: Sequence[AllocationProblem]):
        p0 = self.p0 = problems[0]
        self.n = p0.n
        self.budget = float(p0.pi_max_nm2)
        self.alpha = np.array([float(p.alpha) for p in problems])
        self.t_lo = np.stack([p.t_lo for p in problems])
        self.t_hi = np.stack([p.t_hi for p in problems])
        # the demand e: one row shared by every motor, or one per motor (a motor's
        # rotor inertia adds its own J·α); ``rows_e`` picks a pass's rows of it
        same = all(p.e is p0.e or np.array_equal(p.e, p0.e) for p in problems[1:])
        self.per_motor = not same
        self.e_all = np.stack([p.e for p in problems]) if self.per_motor else p0.e[None, :]
        self.prepared = False
        self._kernel: tuple | None = None

    def rows_e(self, rows) -> np.ndarray | slice:
        """The rows of the demand arrays for motors ``rows`` (all of one shared row)."""
        return rows if self.per_motor else slice(None)

    def e_of(self, idx) -> np.ndarray:
        """The demand of motors ``idx`` in the samples' order, (motors or 1) × samples."""
        return self.e_all[self.rows_e(idx)]

    def prepare(self) -> None:
        """The arrays of the passes (:meth:`step`): the samples' order and the
        candidate segments, built once and only where a search needs a pass (a
        group whose budgets are all out of reach or met at μ = 0 needs none)."""
        if self.prepared:
            return
        self.prepared = True
        p0 = self.p0
        self.rss = p0.r_brake * p0.seg_sigma * p0.seg_sigma  # a_b/w per segment
        self.knots = np.unique(np.concatenate([p0.seg_lo, p0.seg_hi, [p0.m_hi]]))
        s, w = p0.s[:, None], p0.w[:, None]
        a, sig = p0.seg_a[None, :], p0.seg_sigma[None, :]
        lo_i = np.maximum(p0.seg_lo[None, :], p0.m_lo[:, None])
        hi_i = np.broadcast_to(np.minimum(p0.seg_hi[None, :], p0.m_hi), lo_i.shape)
        valid = lo_i <= hi_i
        wr = w * p0.r_brake
        wrss, wrsa = wr * sig * sig, wr * sig * a
        # the largest s·e over the motors decides a sample's kind for all of them
        se_top = np.max(p0.s * self.e_all, axis=0)
        perm, n_off, n_one, keep = self._pack(se_top, lo_i, hi_i, valid)
        self.perm, self.inv = perm, np.argsort(perm)
        self.n_off, self.n_one = n_off, n_one
        # every per-sample array in the search's order; the demand's rows as e_all's
        shape = lo_i.shape
        self.s, self.w, self.wr = s[perm], w[perm], wr[perm]
        self.e_p = np.take(self.e_all, perm, axis=1)
        self.se_p = self.e_p * p0.s[perm]
        self.m_lo = p0.m_lo[perm]
        self.a, self.sig = np.broadcast_to(a, shape)[perm], np.broadcast_to(sig, shape)[perm]
        self.lo_i, self.hi_i, self.valid = (
            lo_i[perm],
            np.ascontiguousarray(hi_i[perm]),
            valid[perm],
        )
        self.wrss = np.broadcast_to(wrss, shape)[perm]
        self.wrsa = np.broadcast_to(wrsa, shape)[perm]
        self.s_p, self.w_p = p0.s[perm], p0.w[perm]
        # np.take keeps rows contiguous (x[:, perm] would give a column-major array)
        self.t_lo_p = np.take(self.t_lo, perm, axis=1)
        self.t_hi_p = np.take(self.t_hi, perm, axis=1)
        # the motor's cost per sample, w·α (the RMS multiplier ν is 0 here)
        self.wa = self.w_p[None, :] * self.alpha[:, None]
        # the brake at its drag: r = e − s·m_lo
        off = slice(0, n_off)
        self.r_off = self.e_p[:, off] - self.s_p[off] * self.m_lo[off]
        self.i_off = p0.brake_current(self.m_lo[off])
        # one candidate segment: its column
        one = slice(n_off, n_off + n_one)
        col = np.argmax(keep[perm][one], axis=1)
        rows = np.arange(n_one)
        self.one = tuple(
            x[one][rows, col]
            for x in (self.lo_i, self.hi_i, self.a, self.sig, self.wrss, self.wrsa)
        )
        # more candidates: packed into the first columns, in their order
        multi = slice(n_off + n_one, self.n)
        kp = keep[perm]
        k_m = kp[multi]
        width = max(int(k_m.sum(axis=1).max()) if k_m.size else 1, 1)
        order = np.argsort(~k_m, axis=1, kind="stable")[:, :width]
        self.multi = tuple(
            np.take_along_axis(x[multi], order, axis=1)
            for x in (self.lo_i, self.hi_i, kp, self.a, self.sig, self.wrss, self.wrsa)
        )
        self.multi_off = np.where(self.multi[2], 0.0, np.inf)
        # the piece model of PI(μ) (:meth:`piece_roots`): samples by energy weight
        # (two values: the trapezoid's ends and the rest) and by segment
        self.w_vals, w_id = np.unique(self.w_p, return_inverse=True)
        self.n_seg = p0.seg_lo.size
        self.key0 = w_id.reshape(-1) * self.n_seg  # motor free, brake at a knot
        self.one_seg = col
        self.multi_seg = order
        self.piece_model = self.w_vals.size <= 4

    def _pack(self, se_top, lo_i, hi_i, valid) -> tuple[np.ndarray, int, int, np.ndarray]:
        """The search's order of the samples and the segments that can hold their minimiser.

        With the motor unbounded a sample's value is wr·G(m)² + β·(s·e − m)²,
        β > 0.  Where G is non-negative and non-decreasing, every m above
        M = max(m_lo, s·e) is worse than M itself, so only the segments that
        start at or below M can hold the minimiser (the pass then takes the
        first least value over them, as over all segments; a segment cut to the
        point where the next one starts is left out, which can only change
        which of two equal values is taken); where s·e <= m_lo the
        minimiser is m_lo itself (the brake at its drag).  Elsewhere every
        segment is a candidate.  ``se_top`` is the largest s·e over the motors
        per sample: a segment that may hold any motor's minimiser is kept, and a
        sample is at the drag only where it is for every motor (the other kinds
        are exact for any sample; they only cost more).

        Returns
        -------
        perm : ndarray
            The samples at the drag, then those with one candidate, then the rest.
        n_off, n_one : int
            How many of the first two kinds.
        keep : ndarray
            Candidate segments per sample (samples × segments, the original order).
        """
        p0 = self.p0
        cur_lo = p0.seg_a + p0.seg_sigma * p0.seg_lo
        every = np.arange(self.n)
        if not (np.all(p0.seg_sigma >= 0.0) and np.all(cur_lo >= -1e-12)):
            return every, 0, 0, valid  # a map that falls somewhere: every segment stays
        m_top = np.maximum(p0.m_lo, se_top)
        keep = valid & (p0.seg_lo[None, :] <= m_top[:, None])
        # a segment cut to one point (the standstill segment [0, drag] while the wheel
        # turns) that starts the next candidate too adds nothing but a tie
        point = keep & (lo_i == hi_i)
        point[:, :-1] &= keep[:, 1:] & (lo_i[:, 1:] == hi_i[:, :-1])
        point[:, -1] = False
        keep = keep & ~point
        count = keep.sum(axis=1)
        if not count.all():
            return every, 0, 0, valid
        off = se_top <= p0.m_lo
        one = ~off & (count == 1)
        perm = np.concatenate([every[off], every[one], every[~off & ~one]])
        return perm, int(off.sum()), int(one.sum()), keep

    # ------------------------------------------------------ in the samples' order
    def pi(self, m: np.ndarray, t: np.ndarray, idx=slice(None)) -> np.ndarray:
        """PI per motor of (motors ``idx`` × samples) allocations, (N·m)²."""
        r = self.e_of(idx) - self.p0.s * m - t
        return np.mean(r * r, axis=-1)

    def energy(self, idx: np.ndarray, m: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Energy per motor ``idx`` of (motors × samples) allocations, J."""
        i_b = self.p0.brake_current(m)
        per = self.p0.r_brake * i_b**2 + self.alpha[idx, None] * t**2
        return per @ self.p0.w

    def least_error_pi(self) -> np.ndarray:
        """The least-error PI per motor in closed form, (N·m)²."""
        p0 = self.p0
        b_lo = np.where(p0.s > 0, p0.m_lo, -p0.m_hi)
        b_hi = np.where(p0.s > 0, p0.m_hi, -p0.m_lo)
        e = self.e_all
        gap = e - np.clip(e, b_lo + self.t_lo, b_hi + self.t_hi)
        return np.mean(gap * gap, axis=1)

    def least_error(self, idx: np.ndarray) -> _Sol:
        """:func:`~sbwopt.allocation.separable.least_error` for motors ``idx`` at once."""
        return least_error_rows(
            self.p0, self.t_lo[idx], self.t_hi[idx], self.alpha[idx], self.e_of(idx)
        )

    # --------------------------------------------------------- in the search's order
    def energy_p(self, idx: np.ndarray, ib: np.ndarray, t: np.ndarray) -> np.ndarray:
        """:meth:`energy` of allocations in the search's order, from their brake currents."""
        per = self.p0.r_brake * ib**2 + self.alpha[idx, None] * t**2
        return per @ self.w_p

    def _kernel_group(self, er) -> tuple:
        """The pass arrays as the compiled loops take them (``grp`` of
        :func:`~sbwopt.allocation.kernels.chunk_pass`), with the demand rows ``er``;
        the parts that do not depend on the rows are built once per group."""
        c = np.ascontiguousarray
        return (c(self.e_p[er]), c(self.se_p[er]), c(self.r_off[er]), *self._kernel_arrays())

    def _kernel_arrays(self) -> tuple:
        """The row-independent part of :meth:`_kernel_group` (built once per group)."""
        if self._kernel is None:
            a1 = self.n_off + self.n_one
            one = np.ascontiguousarray(np.stack(self.one)) if self.n_one else np.zeros((6, 0))
            if self.n > a1:
                lo_i, hi_i, _, a, sig, wrss, wrsa = self.multi
                multi = np.ascontiguousarray(
                    np.stack([lo_i, hi_i, a, sig, wrss, wrsa, self.multi_off])
                )
                multi_seg = np.ascontiguousarray(self.multi_seg, np.int64)
            else:
                multi, multi_seg = np.zeros((7, 0, 1)), np.zeros((0, 1), np.int64)
            p0 = self.p0
            full = np.ascontiguousarray(
                np.stack(
                    [
                        self.a,
                        self.sig,
                        self.lo_i,
                        self.hi_i,
                        self.valid.astype(float),
                        self.wrss,
                        self.wrsa,
                    ]
                )  # fmt: skip
            )
            brake = (
                bool(p0.has_brake),
                np.ascontiguousarray(self.knots, float),
                np.ascontiguousarray(p0.seg_hi, float),
                np.ascontiguousarray(p0.seg_a, float),
                np.ascontiguousarray(p0.seg_sigma, float),
                np.ascontiguousarray(self.rss, float),
            )
            self._kernel = (
                np.ascontiguousarray(self.s_p, float),
                np.ascontiguousarray(self.m_lo, float),
                np.ascontiguousarray(np.broadcast_to(self.i_off, (self.n_off,)), float),
                one,
                np.ascontiguousarray(self.one_seg, np.int64),
                multi,
                multi_seg,
                np.ascontiguousarray(self.wr.reshape(-1), float),
                np.ascontiguousarray(self.key0, np.int64),
                full,
                brake,
                np.ascontiguousarray(self.w_p, float),
            )
        return self._kernel

    def search(self, ids, x0, budget, pi_min, pi0, sol0, model_every_pass) -> dict[int, dict]:
        """Each motor's search (:func:`_search`'s steps, every probe a pass) by the
        compiled loop (:func:`~sbwopt.allocation.kernels.search_motors`).

        ``ids`` the motors, ``x0`` their first log μ, ``pi_min`` and ``pi0`` (every
        motor's) the least-error PI and the PI at μ = 0, ``sol0`` the μ = 0
        allocations of ``ids`` (brake magnitudes, motor torques, brake currents) in
        the search's order.  Returns ``_search``'s end state per motor.
        """
        from . import kernels

        self.prepare()
        c = np.ascontiguousarray
        grp = self._kernel_group(slice(None))
        idx = np.asarray(ids, np.int64)
        k, n = idx.size, self.n
        lo_sol, hi_sol, state = np.empty((3, k, n)), np.empty((3, k, n)), np.empty((k, 6))
        h = c(self.w_vals[:, None] * self.rss[None, :])
        kernels.search_motors(
            idx, c(x0, float), float(budget), c(pi_min[idx], float), c(pi0[idx], float),
            bool(self.piece_model), bool(self.piece_model and model_every_pass), c(self.wa),
            c(self.t_lo_p), c(self.t_hi_p), grp, self.w_vals.size * self.n_seg, self.n_off,
            self.n_one, c(self.w_vals, float), h, c(self.alpha, float),
            c(np.stack(sol0), float), lo_sol, hi_sol, state,
        )  # fmt: skip
        return {
            int(m): {
                "lo_mu": float(state[j, 0]),
                "lo_sol": (lo_sol[0, j], lo_sol[1, j], lo_sol[2, j]),
                "lo_pi": float(state[j, 1]),
                "hi_mu": float(state[j, 2]),
                "hi_sol": (hi_sol[0, j], hi_sol[1, j], hi_sol[2, j]) if state[j, 5] else None,
                "hi_pi": float(state[j, 3]),
                "iterations": int(state[j, 4]),
            }
            for j, m in enumerate(idx.tolist())
        }

    def step(self, idx: np.ndarray, mu: np.ndarray, model: bool = False) -> _Pass:
        """One pass of the search (see :meth:`step_numpy`), by the compiled loop of
        :mod:`sbwopt.allocation.kernels` where it is used."""
        if not compiled.enabled():
            return self.step_numpy(idx, mu, model)
        from . import kernels

        self.prepare()
        q = mu / self.n
        rows = _rows(idx)
        wa = np.ascontiguousarray(self.wa[rows])
        shape = wa.shape
        model = model and self.piece_model
        m, r, ib, d, t = (np.empty(shape) for _ in range(5))
        ws = self.w_vals.size * self.n_seg
        key = np.empty(shape if model else (1, 1), np.int64)
        c = np.empty(shape if model else (1, 1))
        sums = np.zeros((shape[0], 4 * ws) if model else (1, 1))
        pi_sum, slope_sum = np.empty(shape[0]), np.empty(shape[0])
        grp = self._kernel_group(self.rows_e(rows))
        kernels.chunk_pass(
            np.ascontiguousarray(q, float), wa, np.ascontiguousarray(self.t_lo_p[rows]),
            np.ascontiguousarray(self.t_hi_p[rows]), grp, ws, model, self.n_off, self.n_one,
            (m, r, ib, d, t, key, c, sums), pi_sum, slope_sum,
        )  # fmt: skip
        pi = pi_sum / self.n
        with np.errstate(divide="ignore", invalid="ignore"):
            slope = -2.0 * q * slope_sum / (self.n * pi)
        out = sums.reshape(shape[0], 4, self.w_vals.size, self.n_seg) if model else None
        return _Pass(m, t, ib, pi, np.where(pi > 0.0, slope, np.nan), out)

    def step_numpy(self, idx: np.ndarray, mu: np.ndarray, model: bool = False) -> _Pass:
        """One pass of the search for motors ``idx`` at multipliers ``mu`` > 0.

        The per-sample minimisers of the Lagrangian
        (:func:`~sbwopt.allocation.separable.solve_for_multiplier`, one array
        over motors, in the search's order of the samples), with the brake's
        current, the PI and d log PI/d log μ
        (:func:`~sbwopt.allocation.separable._pi_log_slope`) taken from the
        same arrays: every sample is solved with the motor unbounded (the
        brake at its drag, on its one candidate segment, or the least of its
        candidates), whose segment then gives the current and the slope's
        brake term; only the (motor, sample) pairs whose motor torque leaves
        its bounds are solved again with the three motor regimes.  With
        ``model``, also the sums of the piece model of PI(μ) through this pass
        (:meth:`piece_roots`).
        """
        self.prepare()
        q = (mu / self.n)[:, None]
        rows = _rows(idx)
        wa = self.wa[rows]
        er = self.rows_e(rows)
        e_p, se_p, r_off = self.e_p[er], self.se_p[er], self.r_off[er]
        inv = 1.0 / (wa + q)
        kappa = q * inv  # q/(w·α + q)
        ratio = wa * inv  # 1 − κ
        beta = wa * kappa
        shape = wa.shape
        m, r, ib = np.empty(shape), np.empty(shape), np.empty(shape)
        d = inv.copy()  # −(dρ/dq)/ρ: 1/(w·α + q) with the brake at a knot
        a0, a1 = self.n_off, self.n_off + self.n_one
        model = model and self.piece_model
        # the piece model's entries: each sample's group (key) and its constant c
        key = np.broadcast_to(self.key0, shape).copy() if model else None
        c = np.empty(shape) if model else None
        ws = self.w_vals.size * self.n_seg
        m[:, :a0] = self.m_lo[:a0]
        r[:, :a0] = r_off
        ib[:, :a0] = self.i_off
        if a1 > a0:
            lo1, hi1, a_1, sig1, wrss1, wrsa1 = self.one
            b = beta[:, a0:a1]
            den = wrss1 + b
            m1 = m[:, a0:a1]
            np.multiply(b, se_p[:, a0:a1], out=m1)
            m1 -= wrsa1
            m1 /= den
            free = (m1 > lo1) & (m1 < hi1)
            np.maximum(m1, lo1, out=m1)
            np.minimum(m1, hi1, out=m1)
            np.subtract(e_p[:, a0:a1], self.s_p[a0:a1] * m1, out=r[:, a0:a1])
            np.add(a_1, sig1 * m1, out=ib[:, a0:a1])
            # the brake's term β'/(a_b + β), β' = (1 − κ)², where it is inside its segment
            x = ratio[:, a0:a1] * ratio[:, a0:a1]
            x /= den
            x *= free
            d[:, a0:a1] += x
            if key is not None and c is not None:  # a free brake: r = c/(a_b + β)
                key[:, a0:a1] += free * (ws + self.one_seg)
                np.multiply(r[:, a0:a1], np.where(free, den, 1.0), out=c[:, a0:a1])
        if self.n > a1:
            lo_i, hi_i, _, a, sig, wrss, wrsa = self.multi  # validity: multi_off
            n_m, width = lo_i.shape
            b = beta[:, a1:, None]
            den = wrss + b
            m_c = b * se_p[:, a1:, None] - wrsa
            m_c /= den
            np.maximum(m_c, lo_i, out=m_c)
            np.minimum(m_c, hi_i, out=m_c)
            r_c = e_p[:, a1:, None] - self.s[a1:] * m_c
            cur = a + sig * m_c
            f = self.wr[a1:] * cur * cur
            f += (b * r_c) * r_c
            f += self.multi_off  # inf on the columns a sample does not use
            # the first least value per (motor, sample): one flat gather per array
            k = np.argmin(f, axis=-1)
            at = k + width * np.arange(k.size).reshape(k.shape)
            mk = m_c.reshape(-1)[at]
            m[:, a1:] = mk
            np.subtract(e_p[:, a1:], self.s_p[a1:] * mk, out=r[:, a1:])
            ib[:, a1:] = cur.reshape(-1)[at]
            col = k + width * np.arange(n_m)  # the segment's entries of (samples × width)
            free = (mk > lo_i.reshape(-1)[col]) & (mk < hi_i.reshape(-1)[col])
            rm = ratio[:, a1:]
            x = rm * rm
            den_k = den.reshape(-1)[at]
            x /= den_k
            x *= free
            d[:, a1:] += x
            if key is not None and c is not None:
                key[:, a1:] += free * (ws + self.multi_seg.reshape(-1)[col])
                np.multiply(r[:, a1:], np.where(free, den_k, 1.0), out=c[:, a1:])
        np.maximum(ib, 0.0, out=ib)
        if c is not None:
            c[:, :a0] = r_off
        t = kappa * r
        lo, hi = self.t_lo_p[rows], self.t_hi_p[rows]
        pi_, ii = np.nonzero((t < lo) | (t > hi))
        if pi_.size:
            pe = pi_ if self.per_motor else np.zeros_like(pi_)  # the pairs' rows of e_p
            self._bounded_pairs(
                q, wa, kappa, lo, hi, pi_, ii, m, t, r, ib, d, key, c, (e_p, r_off, pe)
            )
        res = r - t
        res *= res
        pi = res.sum(axis=1) / self.n
        with np.errstate(divide="ignore", invalid="ignore"):
            slope = -2.0 * q[:, 0] * np.einsum("ij,ij->i", res, d) / (self.n * pi)
        sums = None
        if key is not None and c is not None:
            k_all = 4 * ws
            key += (np.arange(shape[0]) * k_all)[:, None]
            sums = np.bincount(key.ravel(), weights=(c * c).ravel(), minlength=shape[0] * k_all)
            sums = sums.reshape(shape[0], 4, self.w_vals.size, self.n_seg)
        return _Pass(m, t, ib, pi, np.where(pi > 0.0, slope, np.nan), sums)

    def piece_roots(self, sums, idx, mu, pi0) -> np.ndarray:
        """:meth:`piece_roots_numpy`, by the compiled loop where it is used
        (:func:`~sbwopt.allocation.kernels.piece_roots`: each motor's Newton steps
        stop where its own settle, so its root may differ in the last places)."""
        if not compiled.enabled():
            return self.piece_roots_numpy(sums, idx, mu, pi0)
        from . import kernels

        alpha = np.ascontiguousarray(self.alpha[idx], float)
        q0 = np.ascontiguousarray(np.asarray(mu, float) / self.n)
        h = np.ascontiguousarray(self.w_vals[:, None] * self.rss[None, :])
        out = np.empty(alpha.size)
        kernels.piece_roots(
            np.ascontiguousarray(sums, float), alpha, q0, np.ascontiguousarray(pi0, float),
            np.ascontiguousarray(self.w_vals, float), h, self.budget * (1.0 - _AIM_RTOL),
            float(self.n), out,
        )  # fmt: skip
        return out + np.log(self.n)

    def piece_roots_numpy(self, sums, idx, mu, pi0) -> np.ndarray:
        """log μ where the piece model of PI through a pass meets the budget's aim.

        On the piece of μ where no sample changes regime, each sample's residual
        is a closed form in q = μ/n with a constant c of its own (:meth:`step`):
        (1 − κ)·c with the motor free and the brake at a knot, (1 − κ)·c/(a_b + β)
        with both free, c at a motor bound, c/(a_b + q) at a motor bound with the
        brake free (κ = q/(w·α + q), β = w·α·κ, a_b = w·R_b·σ² of the segment).
        Samples of one energy weight w and segment share everything but c, so
        ``sums`` (motors × 4 kinds × weights × segments, the sums of c²) is the
        whole model, and its root is found by Newton's method on log PI against
        log q, a few operations per motor.  Exact where no sample changes regime
        between the pass and the root: the next pass then settles.  NaN where
        the model does not give the pass's own PI back (to 1e-9) or its Newton
        steps do not settle.  ``idx``, ``mu``, ``pi0``: the motors, their
        multipliers and PIs at the pass (any number of passes' rows at once).
        """
        alpha, q0 = self.alpha[idx], np.asarray(mu, float) / self.n
        w = self.w_vals
        h = w[:, None] * self.rss[None, :]  # a_b per weight and segment
        wa = alpha[:, None] * w[None, :]  # motors × weights
        s0, s1 = sums[:, 0, :, 0], sums[:, 1]
        s2, s3 = sums[:, 2].sum(axis=(1, 2)), sums[:, 3]
        target = self.budget * (1.0 - _AIM_RTOL)

        def model(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            qc = q[:, None]
            inv = 1.0 / (wa + qc)
            ratio = wa * inv
            r2 = ratio * ratio
            d1 = h[None, :, :] + (qc * ratio)[:, :, None]
            d3 = h[None, :, :] + qc[:, :, None]
            t1 = s1 / (d1 * d1)
            t3 = s3 / (d3 * d3)
            inner = s0 + t1.sum(axis=-1)
            pi = ((r2 * inner).sum(axis=-1) + s2 + t3.sum(axis=(1, 2))) / self.n
            dpi = (
                (-2.0 * r2 * inv * inner).sum(axis=-1)
                - 2.0 * (r2 * r2 * (t1 / d1).sum(axis=-1)).sum(axis=-1)
                - 2.0 * (t3 / d3).sum(axis=(1, 2))
            ) / self.n
            return pi, dpi

        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            x = np.log(q0)
            pi, dpi = model(q0)
            ok = np.isfinite(pi) & (pi0 > 0.0) & (np.abs(pi - pi0) <= 1e-9 * pi0)
            for _ in range(30):
                f = np.log(pi) - np.log(target)
                g = np.exp(x) * dpi / pi  # d log PI/d log q (< 0)
                ok &= np.isfinite(f) & np.isfinite(g) & (g < 0.0)
                if not ok.any() or np.all(np.abs(f[ok]) <= 1e-14):
                    break
                x = np.where(ok, x - np.clip(f / g, -2.0, 2.0), x)
                pi, dpi = model(np.exp(x))
            f = np.log(pi) - np.log(target)  # at the x returned
            ok &= np.abs(f) <= 1e-13
        return np.where(ok, x + np.log(self.n), np.nan)

    def _bounded_pairs(self, q, wa, kappa, lo, hi, pi_, ii, m, t, r, ib, d, key, c, dem) -> None:
        """Solve again, in place, the (motor ``pi_``, sample ``ii``) pairs whose motor
        torque left its bounds, with the motor's bounds as three regimes.

        ``dem``: the pass's demand rows e_p, the residuals at the drag r_off, and
        each pair's row of them.

        The same argument as :meth:`_pack`'s, with the motor's best torque for a
        given brake magnitude clipped to its bounds: the value
        wr·G(m)² + ψ(e − s·m), ψ(ρ) = min over t in [lo, hi] of w·α·t² + q·(ρ − t)²
        (convex, least at ρ = clip(0, lo, hi)), cannot fall above
        M = max(m_lo, s·(e − clip(0, lo, hi))).  Where 0 is within the motor's
        bounds M is the unbounded motor's, so a sample at the brake's drag stays
        there (the motor torque κ·r clipped) and a sample with one candidate
        segment keeps it (the three regimes on that segment alone); the pairs of
        the other samples, or with bounds that exclude 0, take every segment.
        """
        a0, a1 = self.n_off, self.n_off + self.n_one
        e_p, r_off, pe = dem
        lo_p, hi_p = lo[pi_, ii], hi[pi_, ii]
        zero_in = (lo_p <= 0.0) & (hi_p >= 0.0) if self.n_one or self.n_off else None
        rest = np.ones(pi_.size, bool)
        if zero_in is not None:
            off = zero_in & (ii < a0)
            if off.any():
                po, io = pi_[off], ii[off]
                r_io = r_off[pe[off], io]
                m[po, io] = self.m_lo[io]
                t[po, io] = np.minimum(np.maximum(kappa[po, io] * r_io, lo_p[off]), hi_p[off])
                r[po, io] = r_io
                ib[po, io] = self.i_off[io]
                d[po, io] = 0.0  # the motor at a bound, the brake at its drag
                if key is not None and c is not None:  # a constant residual
                    key[po, io] = self.key0[io] + 2 * self.w_vals.size * self.n_seg
                    c[po, io] = r_io - t[po, io]
                rest &= ~off
            one = zero_in & (ii >= a0) & (ii < a1)
            if one.any():
                po, io = pi_[one], ii[one]
                j1 = io - a0
                cols = [x[j1, None] for x in self.one]  # lo, hi, a, σ, wr·σ², wr·σ·a
                lo1, hi1, a_1, sig1, wrss1, wrsa1 = cols
                e_io = e_p[pe[one], io]
                mb, tb = self._regimes(
                    q[po], wa[po, io, None], lo_p[one, None], hi_p[one, None], io, e_io,
                    (a_1, sig1, lo1, hi1, np.ones(lo1.shape, bool), wrss1, wrsa1),
                )  # fmt: skip
                self._put(
                    po, io, e_io, mb, tb, q, wa, lo_p[one], hi_p[one], m, t, r, ib, d, key, c
                )
                rest &= ~one
        if rest.any():
            po, io = pi_[rest], ii[rest]
            e_io = e_p[pe[rest], io]
            mb, tb = self._three_regimes(
                q[po], wa[po, io, None], lo_p[rest, None], hi_p[rest, None], io, e_io
            )
            self._put(po, io, e_io, mb, tb, q, wa, lo_p[rest], hi_p[rest], m, t, r, ib, d, key, c)

    def _put(self, po, io, e_io, mb, tb, q, wa, lo_p, hi_p, m, t, r, ib, d, key, c) -> None:
        """Write the solutions (mb, tb) of pairs (po, io), demands ``e_io``, into a
        pass's arrays.

        With ``key`` and ``c``, also their entries of the piece model: the
        residual is (1 − κ)·c/(a_b + β) with the motor free (β = w·α·κ), c/(a_b + q)
        at a bound, c/a_b's limit (a constant) with the brake at a knot.
        """
        m[po, io], t[po, io] = mb, tb
        r_new = e_io - self.s_p[io] * mb
        r[po, io] = r_new
        ib[po, io] = self.p0.brake_current(mb)
        qp = q[po, 0]
        d[po, io], motor_free, brake_free, seg, ab = self._pair_slope(
            qp, wa[po, io], lo_p, hi_p, mb, tb, io
        )
        if key is not None and c is not None:
            w_all = self.w_vals.size * self.n_seg
            cat = np.where(motor_free, 0, 2) + brake_free
            key[po, io] = self.key0[io] + cat * w_all + np.where(brake_free, seg, 0)
            beta = wa[po, io] * qp / (wa[po, io] + qp)
            base = np.where(motor_free, r_new, r_new - tb)
            c[po, io] = base * np.where(brake_free, ab + np.where(motor_free, beta, qp), 1.0)

    def _pair_slope(self, q, wa, lo, hi, m, t, rows) -> tuple[np.ndarray, ...]:
        """−(dρ/dq)/ρ of (motor, sample) pairs solved with the three regimes.

        As :func:`~sbwopt.allocation.separable._pi_log_slope` takes it: the
        motor free where its torque is inside its bounds (and not 0), the brake
        free where its magnitude is at no knot of the map and not at its drag.
        Returns it with those two flags, the brake's segment and its a_b = w·R_b·σ².
        """
        p0 = self.p0
        motor_free = (t > lo) & (t < hi) & (t != 0.0)
        if p0.has_brake:
            knots = self.knots
            at = np.clip(np.searchsorted(knots, m), 0, knots.size - 1)
            brake_free = (knots[at] != m) & (m != self.m_lo[rows])
            k = np.clip(np.searchsorted(p0.seg_hi, m, side="left"), 0, len(p0.seg_hi) - 1)
            ab = self.w_p[rows] * self.rss[k]
        else:
            brake_free = np.zeros(m.shape, bool)
            k = np.zeros(m.shape, int)
            ab = np.zeros(m.shape)
        d = residual_rate(motor_free, brake_free, wa, q, ab)
        return d, motor_free, brake_free, k, ab

    def _three_regimes(self, q, wa, lo, hi, rows, e) -> tuple[np.ndarray, np.ndarray]:
        """Exact minimisers of (motor, sample) pairs with the motor bounds as three regimes.

        ``q`` (μ/n), ``wa``, ``lo``, ``hi`` are columns (pairs × 1); ``rows`` the
        samples, ``e`` the pairs' demands.  Every segment of the map is a candidate.
        """
        return self._regimes(
            q, wa, lo, hi, rows, e,
            (
                self.a[rows], self.sig[rows], self.lo_i[rows], self.hi_i[rows],
                self.valid[rows], self.wrss[rows], self.wrsa[rows],
            ),
        )  # fmt: skip

    def _regimes(self, q, wa, lo, hi, rows, e, segs) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`_three_regimes` on the candidate segments ``segs`` of each pair:
        (a, σ, start, end, valid, wr·σ², wr·σ·a), pairs × segments."""
        a, sig, lo_i, hi_i, valid, wrss, wrsa = segs
        best_f = np.full(len(rows), np.inf)
        best_m = np.zeros(len(rows))
        best_t = np.zeros(len(rows))
        for f, m_c, t_c in regime_candidates(
            e[:, None], self.s[rows], lo, hi, wa, q, a, sig, lo_i, hi_i, valid,
            self.wr[rows], wrss, wrsa,
        ):  # fmt: skip
            k = np.argmin(f, axis=-1)
            fk, mk, tk = _take(f, k, f), _take(f, k, m_c), _take(f, k, t_c)
            better = fk < best_f
            best_f = np.where(better, fk, best_f)
            best_m = np.where(better, mk, best_m)
            best_t = np.where(better, tk, best_t)
        return best_m, best_t


def _search(budget: float, pi_min: float, pi0: float, sol0: _Probe, x0: float) -> _Search:
    """One motor's search on x = log μ, as :func:`solve_separable` makes it.

    A generator: it yields the x to probe next and is sent back the PI there,
    d log PI/d log μ, the per-sample minimisers and the piece model's root (NaN
    where there is none); it returns the bracket's state when the search ends
    (``hi_sol`` None: no μ met the budget).  Before a bracket is found, a root
    that lies toward the budget is the next probe instead of the Newton step;
    every probe is a pass of its own, so the answer is the one the steps of
    :func:`solve_separable` settle on, whichever point they probe.
    """
    target = float(np.log(budget) + np.log1p(-_AIM_RTOL))
    lo_mu, lo_sol, lo_pi = 0.0, sol0, pi0
    hi_mu, hi_sol, hi_pi = np.inf, None, -np.inf
    x_root = float("nan")  # the piece model's root from the last pass, if any

    def settled() -> bool:
        return hi_sol is not None and hi_pi >= budget * (1 - _SETTLE_RTOL)

    def probe(x: float, answer: tuple[float, float, _Probe, float]) -> tuple[float, bool, float]:
        nonlocal lo_mu, lo_sol, lo_pi, hi_mu, hi_sol, hi_pi, x_root
        val, slope, sol, x_root = answer
        mu_x = float(np.exp(x))
        above = val > budget
        if above and mu_x > lo_mu:
            lo_mu, lo_sol, lo_pi = mu_x, sol, val
        elif not above and mu_x < hi_mu:
            hi_mu, hi_sol, hi_pi = mu_x, sol, val
        return float(np.log(max(val, 1e-300)) - target), above, slope

    x = x0
    fx, _, slope = probe(x, (yield x))
    last = (x, fx, slope)
    it = 1
    while it < _MAX_ITER and not settled() and (lo_mu == 0.0 or hi_sol is None):
        toward = x_root > x if hi_sol is None else x_root < x  # where the budget lies
        if np.isfinite(x_root) and toward:
            x = x_root  # the piece model's root: exact where no sample changes regime
        else:
            x = bracketing_step(last, hi_sol is None, lo_pi, hi_pi, budget, pi_min)
        if x > 690.0 or x < -690.0:
            break
        fx, _, slope = probe(x, (yield x))
        last = (x, fx, slope)
        it += 1
    if hi_sol is not None and lo_mu > 0.0 and not settled():
        # the safeguarded Newton and Illinois steps of separable._illinois
        xa, fa = float(np.log(lo_mu)), float(np.log(lo_pi) - target)
        xb, fb = float(np.log(hi_mu)), float(np.log(max(hi_pi, 1e-300)) - target)
        br = IllinoisBracket(xa, fa, xb, fb, count=it, bisect_every=4, last=last)
        for _ in range(_MAX_ITER - it):
            if not ((br.xb - br.xa) > 1e-13 * max(1.0, abs(br.xb))) or settled():
                break
            x = br.next_x()
            fx, above, slope = probe(x, (yield x))
            br.update(x, fx, above, slope)
        it = br.count
    return {
        "lo_mu": lo_mu,
        "lo_sol": lo_sol,
        "lo_pi": lo_pi,
        "hi_mu": hi_mu,
        "hi_sol": hi_sol,
        "hi_pi": hi_pi,
        "iterations": it,
    }


def _solution(
    p: AllocationProblem, m, t, mu, met, active, it, pi_nm2, energy_j, bound=-np.inf
) -> SeparableSolution:
    """A :class:`SeparableSolution` as :func:`solve_separable` records it."""
    return SeparableSolution(
        m=m,
        tau_m=t,
        multiplier=float(mu),
        pi_nm2=float(pi_nm2),
        energy_j=float(energy_j),
        pi_budget_met=bool(met),
        budget_active=bool(active),
        iterations=int(it),
        dual_bound_j=float(energy_j) if bound == -np.inf and not active else float(bound),
    )


def _model_x(g: _Motors, k: int, budget: float) -> float:
    """log μ where an unbounded motor alone would meet the budget (a first guess).

    With τ_m = κ·e, κ = q/(w·α + q), the PI is mean(e²)·(w·α/(w·α + q))².
    """
    p0, e = g.p0, g.e_of([k])
    ratio = np.sqrt(max(float(np.mean(e * e)) / budget, 1.0)) - 1.0
    q = float(np.mean(p0.w)) * g.alpha[k] * max(ratio, 1e-6)
    return float(np.log(q * g.n))


def _solve_shared(
    problems: Sequence[AllocationProblem], x_hint: float | None
) -> list[SeparableSolution]:
    """:func:`solve_separable` for problems that share e, s, w and the brake (no RMS)."""
    g = _Motors(problems)
    budget = problems[0].pi_max_nm2
    k_all = len(problems)
    out: list[SeparableSolution | None] = [None] * k_all
    pi_min = g.least_error_pi()
    # where the least-error allocation may be the answer
    near = np.flatnonzero(pi_min >= budget * (1 - _LEAST_ERROR_RTOL))
    if near.size:
        # the numpy split in chunks whose arrays stay in cache; the compiled loop at once
        chunk = near.size if compiled.enabled() else _CHUNK_MOTORS
        parts = [g.least_error(near[c : c + chunk]) for c in range(0, near.size, chunk)]
        m_le = np.concatenate([x[0] for x in parts])
        t_le = np.concatenate([x[1] for x in parts])
        pi_le = g.pi(m_le, t_le, near)
        e_le = g.energy(near, m_le, t_le)
        for j, k in enumerate(near.tolist()):
            pi_min[k] = pi_le[j]
            if pi_le[j] > budget or pi_le[j] >= budget * (1 - _PI_RTOL):
                met = not pi_le[j] > budget
                out[k] = _solution(
                    problems[k], m_le[j], t_le[j], np.inf, met, True, 0, pi_le[j], e_le[j]
                )
    # μ = 0: no current at all (the limit μ → 0+, as solve_for_multiplier takes it)
    m0, t0 = zero_current_allocation(problems[0], g.e_all, g.t_lo, g.t_hi)
    pi0 = g.pi(m0, t0)
    zero = [k for k in range(k_all) if out[k] is None and pi0[k] <= budget]
    if zero:
        e0 = g.energy(np.asarray(zero), m0[zero], t0[zero])
        for j, k in enumerate(zero):
            out[k] = _solution(problems[k], m0[k], t0[k], 0.0, True, False, 0, pi0[k], e0[j])
    todo = [k for k in range(k_all) if out[k] is None]
    ends: dict[int, dict] = {}

    def run(ids: list[int], x0: np.ndarray, model_every_pass: bool = False) -> None:
        """Every search of ``ids`` to its end, one pass over all of them per step.

        Each search's first pass also gives the piece model's root; with
        ``model_every_pass`` every pass does (the pilot's: one motor, far from
        its answer, where each piece's root saves passes for little).
        """
        # the μ = 0 allocations in the search's order, with their brake currents: none
        # where the coil costs anything (the brake gives only what it holds without
        # current), G(m) itself where R_b = 0 (any magnitude is free)
        m0_p, t0_p = (np.take(x[ids], g.perm, axis=1) for x in (m0, t0))
        i0_p = np.zeros(m0_p.shape) if g.p0.r_brake > 0.0 else g.p0.brake_current(m0_p)
        if compiled.enabled():  # every search in the compiled loop, probe by probe the same
            ends.update(
                g.search(ids, x0, budget, pi_min, pi0, (m0_p, t0_p, i0_p), model_every_pass)
            )
            return
        searches = {
            k: _search(
                budget, float(pi_min[k]), float(pi0[k]), (m0_p[j], t0_p[j], i0_p[j]), float(x)
            )
            for j, (k, x) in enumerate(zip(ids, x0, strict=True))
        }
        pending = {k: next(gen) for k, gen in searches.items()}
        first = g.piece_model  # each search's first pass also gives the piece model's root
        while pending:
            ids_now = list(pending)
            x_now = np.fromiter(pending.values(), float, len(pending))
            pending = {}
            passes = []
            for c in range(0, len(ids_now), _CHUNK_MOTORS):  # arrays that stay in cache
                idx = np.asarray(ids_now[c : c + _CHUNK_MOTORS])
                mu = np.exp(x_now[c : c + _CHUNK_MOTORS])
                passes.append((idx, mu, g.step(idx, mu, model=first)))
            roots = np.full(len(ids_now), np.nan)
            if first:  # the roots of every chunk's models at once
                roots = g.piece_roots(
                    np.concatenate([got.sums for _, _, got in passes]),
                    np.concatenate([idx for idx, _, _ in passes]),
                    np.concatenate([mu for _, mu, _ in passes]),
                    np.concatenate([got.pi for _, _, got in passes]),
                )
            at = 0
            for idx, _, got in passes:
                pi, slope = got.pi.tolist(), got.slope.tolist()
                for j, k in enumerate(idx.tolist()):
                    try:
                        pending[k] = searches[k].send(
                            (pi[j], slope[j], (got.m[j], got.t[j], got.ib[j]), float(roots[at]))
                        )
                    except StopIteration as stop:
                        ends[k] = stop.value
                    at += 1
            first = g.piece_model and model_every_pass

    if todo:
        g.prepare()
        # μ scales with the motor's cost coefficient α (the PI of an unbounded motor
        # depends on μ/α only): one pilot motor's search, then every other motor from
        # its μ scaled by α
        alpha = g.alpha[todo]
        pilot = todo[int(np.argmin(np.abs(np.log(alpha) - np.median(np.log(alpha)))))]
        x_pilot = x_hint if x_hint is not None else _model_x(g, pilot, budget)
        run([pilot], np.array([x_pilot]), model_every_pass=True)
        mu_p = ends[pilot]["hi_mu"] if ends[pilot]["hi_sol"] is not None else np.nan
        rest = [k for k in todo if k != pilot]
        if rest:
            if np.isfinite(mu_p) and mu_p > 0.0:
                x0 = np.log(mu_p) + np.log(g.alpha[rest] / g.alpha[pilot])
            else:
                x0 = np.array([_model_x(g, k, budget) for k in rest])
            run(rest, x0)
    done: list[int] = []
    for k, st in ends.items():
        p = problems[k]
        if st["hi_sol"] is None:  # only the limit μ → ∞ meets the budget
            m_inf, t_inf = least_error(p)
            out[k] = _solution(
                p, m_inf, t_inf, np.inf, True, True, st["iterations"], p.pi(m_inf, t_inf),
                p.energy(m_inf, t_inf),
            )  # fmt: skip
        elif st["hi_pi"] < budget * (1 - 1e-6):  # a duality gap to fill: the per-design path
            out[k] = solve_separable(p, mu_hint=st["hi_mu"])
        else:
            done.append(k)
    if done:
        # the energies and the dual bound D(μ) = E + μ·(PI − B) <= E* of both ends at once
        idx = np.asarray(done)
        hi_m = np.stack([ends[k]["hi_sol"][0] for k in done])
        hi_t = np.stack([ends[k]["hi_sol"][1] for k in done])
        hi_ib = np.stack([ends[k]["hi_sol"][2] for k in done])
        lo_t = np.stack([ends[k]["lo_sol"][1] for k in done])
        lo_ib = np.stack([ends[k]["lo_sol"][2] for k in done])
        hi_e, lo_e = g.energy_p(idx, hi_ib, hi_t), g.energy_p(idx, lo_ib, lo_t)
        # back to the samples' order
        hi_m, hi_t, hi_ib = (np.take(x, g.inv, axis=1) for x in (hi_m, hi_t, hi_ib))
        for j, k in enumerate(done):
            st = ends[k]
            bound = hi_e[j] + st["hi_mu"] * (st["hi_pi"] - budget)
            if st["lo_mu"] > 0.0:
                bound = max(bound, lo_e[j] + st["lo_mu"] * (st["lo_pi"] - budget))
            out[k] = replace(
                _solution(
                    problems[k], hi_m[j], hi_t[j], st["hi_mu"], True, True, st["iterations"],
                    st["hi_pi"], hi_e[j], bound,
                ),
                brake_current_a=hi_ib[j],
            )  # fmt: skip
    assert all(s is not None for s in out), "every problem of the group has its solution"
    return [s for s in out if s is not None]


def _rms(p: AllocationProblem, tau_m: np.ndarray) -> float:
    """RMS of the electromagnetic torque of handwheel-side motor torques, N·m."""
    te = p.em_torque(tau_m)
    return float(np.sqrt(np.mean(te * te)))


def solve_group(
    problems: Sequence[AllocationProblem],
    mu_hint: float | None = None,
) -> list[SeparableSolution | None]:
    """The fast path's solution of several problems on one trace, solved together.

    The problems the batched path covers (see the module docstring) are solved
    in classes that share their signs, weights and brake arrays (the designs of
    one spring and brake: one class; each motor with its own demand where its
    rotor inertia changes it), one array per pass;
    each solution is that of :func:`~sbwopt.allocation.separable.solve_separable`
    (for a motor with an RMS limit, the answer ``allocate_optimal`` reaches:
    the budget's solution where it keeps the limit, the least error under the
    limit where the budget is out of reach) to the fast path's tolerance.

    Parameters
    ----------
    problems : sequence of AllocationProblem
        The problems, each for one design on the same trace and PI budget.
    mu_hint : float, optional
        A PI multiplier to start the first motor's search from (e.g. that of
        another group); the others start from its μ scaled by their cost
        coefficient α.  Only speed depends on it.

    Returns
    -------
    list of SeparableSolution or None
        In the order of ``problems``; None for a problem this path does not
        cover (solve it with :func:`~sbwopt.allocation.optimal.allocate_optimal`):
        a lossy stage, no motor, an output RMS limit, or an RMS limit that binds
        while the budget stays within reach under it.
    """
    out: list[SeparableSolution | None] = [None] * len(problems)
    cand = [k for k, p in enumerate(problems) if _covered(p)]
    if not cand:
        return out
    x_hint = (
        float(np.log(mu_hint))
        if mu_hint is not None and np.isfinite(mu_hint) and mu_hint > 0
        else None
    )
    while cand:  # classes of problems that share their arrays (usually one)
        ref = problems[cand[0]]
        same = [k for k in cand if problems[k] is ref or _shares_arrays(problems[k], ref)]
        cand = [k for k in cand if k not in same]
        short: list[int] = []  # where the limit may put the budget out of reach
        known: dict[int, _Sol] = {}  # their least-error allocations, where solved already
        for k, sol in zip(same, _solve_shared([problems[k] for k in same], x_hint), strict=True):
            p = problems[k]
            limit = p.rms_limit_nm
            if limit is not None and sol.pi_budget_met:
                # solve_separable_rms: the budget's solution is the answer where it keeps
                # the limit; where the limit binds, the least error under the limit may
                # miss the budget (that is the answer), else it is the per-design path's
                if exceeds(_rms(p, sol.tau_m), limit):
                    if _direct(p):
                        short.append(k)
                    continue
            elif limit is not None:
                # least_error_rms: the least-error allocation where it keeps the limit,
                # the answer where even that misses the budget
                if not _rms(p, sol.tau_m) <= limit:
                    if _direct(p):
                        short.append(k)
                        known[k] = (sol.m, sol.tau_m)
                    continue
                if not p.pi_max_nm2 < p.pi(sol.m, sol.tau_m) * (1 - _PI_RTOL):
                    continue
            out[k] = sol
        if short:
            sub = [problems[k] for k in short]
            least = [known.get(k) for k in short]
            for k, p, (m, t) in zip(short, sub, _least_error_rms_shared(sub, least), strict=True):
                pi = p.pi(m, t)
                if p.pi_max_nm2 < pi * (1 - _PI_RTOL):  # out of reach under the limit too
                    out[k] = _solution(p, m, t, np.inf, False, True, 0, pi, p.energy(m, t))
    return out


def _direct(p: AllocationProblem) -> bool:
    """Whether the motor's handwheel torque is its electromagnetic torque (τ_e = u)."""
    train = p.train
    return train is None or (train.ratio == 1.0 and train.efficiency == 1.0)


def _least_error_rms_shared(
    problems: Sequence[AllocationProblem], least: Sequence[_Sol | None] | None = None
) -> list[_Sol]:
    """:func:`~sbwopt.allocation.separable.least_error_rms` for problems that share
    e, s and the brake, each with an RMS limit and τ_e = u.

    ``least``: the problems' least-error allocations where the caller has them
    (computed here where any is missing).

    The same steps for every problem at once: the least-error allocation, the
    full share of the brake's shortfall (u = 1), the least motor torque (u = 0),
    else the largest share u that keeps the limit (:func:`~sbwopt.allocation.separable.largest_share_within`), to adjacent floats.
    """
    p0 = problems[0]
    limit = np.array([float(p.rms_limit_nm) for p in problems])  # type: ignore[arg-type]
    t_lo = np.stack([p.t_lo for p in problems])
    t_hi = np.stack([p.t_hi for p in problems])
    e = np.stack([p.e for p in problems])  # a motor's rotor inertia gives it its own
    b_lo = np.where(p0.s > 0, p0.m_lo, -p0.m_hi)
    b_hi = np.where(p0.s > 0, p0.m_hi, -p0.m_lo)
    gap = e - np.clip(e, b_lo, b_hi)

    def share(u: np.ndarray) -> _Sol:
        t = np.clip(u[:, None] * gap, t_lo, t_hi)
        if p0.has_brake:
            return np.clip(p0.s * (e - t), p0.m_lo, p0.m_hi), t
        return np.zeros(t.shape), t

    def rms(t: np.ndarray) -> np.ndarray:
        return np.sqrt(np.mean(t * t, axis=1))

    alpha = np.array([float(p.alpha) for p in problems])
    if least is not None and all(x is not None for x in least):
        m = np.stack([x[0] for x in least if x is not None])
        t = np.stack([x[1] for x in least if x is not None])
    else:
        m, t = least_error_rows(p0, t_lo, t_hi, alpha, e)
    done = rms(t) <= limit
    k = len(problems)
    for u, keep in ((1.0, lambda r: r <= limit), (0.0, lambda r: r > limit)):
        m_u, t_u = share(np.full(k, u))
        take = ~done & keep(rms(t_u))
        m = np.where(take[:, None], m_u, m)
        t = np.where(take[:, None], t_u, t)
        done |= take

    def probe(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t_u = np.clip(u[:, None] * gap, t_lo, t_hi)
        return rms(t_u), t_u

    # rms(u = 0) <= limit < rms(u = 1) where not done; τ_e = u, so ρ = 1
    share_u = largest_share_within(probe, limit, gap, t_lo, t_hi, 1.0, share(np.ones(k))[1], ~done)
    m_b, t_b = share(share_u)
    m = np.where(done[:, None], m, m_b)
    t = np.where(done[:, None], t, t_b)
    return [(m[j], t[j]) for j in range(k)]


def build_group(
    designs: Sequence[Design], trace: Trace, pi_max_nm2: float
) -> list[AllocationProblem]:
    """:meth:`AllocationProblem.build` for every design, the shared part built once.

    A design whose motor drives the handwheel directly (η = 1, N = 1) without
    rotor inertia or stage friction, with the spring, brake and brake stage of
    an earlier such design, takes that design's demand, signs, weights and brake
    arrays; only its motor's cost coefficient and torque bounds (peak, voltage,
    the stage's output limit) are its own.  One with a rotor inertia J (and
    otherwise the same) takes the weights and brake arrays too, with a demand
    of its own: the passive torque J·α on its path, the signs at rest that
    follow from that demand, and the output limit on u + J·α.  Every other
    design is built by ``AllocationProblem.build``.  Each problem equals the
    one ``AllocationProblem.build`` gives.

    Parameters
    ----------
    designs : sequence of Design
        The designs.
    trace : Trace
        The demand.
    pi_max_nm2 : float
        PI budget, (N·m)².
    """
    out: list[AllocationProblem | None] = [None] * len(designs)
    bases: list[AllocationProblem] = []
    derived: list[tuple[int, AllocationProblem]] = []  # (design, the base it shares)
    inertial: list[tuple[int, AllocationProblem]] = []  # the same, with a rotor inertia
    for j, d in enumerate(designs):
        base = None
        if _simple_motor(d):
            base = next((b for b in bases if _same_brake_path(b.design, d)), None)
            if base is None:
                base = AllocationProblem.build(d, trace, pi_max_nm2)
                bases.append(base)
                out[j] = base
                continue
            derived.append((j, base))
        elif _simple_motor(d, inertia=True) and (
            base := next((b for b in bases if _same_brake_path(b.design, d)), None)
        ):
            inertial.append((j, base))
        else:
            out[j] = AllocationProblem.build(d, trace, pi_max_nm2)
    if inertial:
        accel = handwheel_accel_rad_s2(trace)  # the same α for every motor's J·α
        while inertial:  # the designs of one base at once
            base = inertial[0][1]
            rows = [j for j, b in inertial if b is base]
            inertial = [(j, b) for j, b in inertial if b is not base]
            built = _with_rotor_inertia(base, [designs[j] for j in rows], trace, accel)
            for j, p in zip(rows, built, strict=True):
                out[j] = p
    if derived:
        # the interval on u = τ_e from the peak, voltage and output limits, every motor at once
        motors: list[Motor] = [m for j, _ in derived if (m := designs[j].motor) is not None]
        assert len(motors) == len(derived), "a derived design has a motor"
        tops = [designs[j].motor_stage.max_output_torque_nm for j, _ in derived]
        omega = np.asarray(trace.steer_rate_rad_s, float)
        lo, hi = _direct_bounds(motors, omega, tops)
        empty = lo > hi
        if empty.any():
            lo[empty] = 0.0
            hi[empty] = 0.0
        for row, (j, base) in enumerate(derived):
            d, mo, train = designs[j], motors[row], base.train
            assert mo is not None and train is not None, "a derived design has a drivetrain"
            if d.motor_stage is not train.motor_stage:
                train = replace(train, motor_stage=d.motor_stage)
            out[j] = _derive(
                base,
                design=d,
                t_lo=lo[row],
                t_hi=hi[row],
                motor_bounds_empty=empty[row],
                train=train,
                **_motor_fields(mo, d.motor_stage),
            )
    assert all(p is not None for p in out), "every design has its problem"
    return [p for p in out if p is not None]


def _simple_motor(d: Design, inertia: bool = False) -> bool:
    """Whether ``d``'s motor drives the handwheel as if directly: a stage of N = 1 and
    η = 1, no friction and no inertia on the motor's path (p_M ≡ 0, u = τ_e); with
    ``inertia``, the same but with an inertia (p_M = J·α)."""
    mo, st = d.motor, d.motor_stage
    if mo is None:
        return False
    j = float(st.reflected_inertia_kg_m2(mo.rotor_inertia_kg_m2 or 0.0))
    return (
        float(st.ratio) == 1.0
        and float(st.efficiency) == 1.0
        and st.friction_nm == 0.0
        and ((j > 0.0) if inertia else (j == 0.0))
    )


def _motor_fields(mo: Motor, stage) -> dict[str, float | None]:
    """A derived problem's fields of its motor and stage: α = R/K_t², the continuous
    torque and the stage's continuous output torque (None where not given)."""
    return {
        "alpha": mo.resistance_ohm / mo.torque_constant_nm_per_a**2,
        "rms_limit_nm": mo.continuous_torque_nm,
        "output_rms_limit_nm": stage.continuous_output_torque_nm,
    }


def _direct_bounds(
    motors: Sequence[Motor],
    omega: np.ndarray,
    tops: Sequence[float | None],
    passive: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The interval on u = τ_e of motors that drive the handwheel as at N = 1 and η = 1,
    one row each (:func:`~sbwopt.allocation.problem.motor_bounds`' operations): the
    peak, the voltage |R·i − K_e·ω| <= V where the catalogue gives both, and the
    stage's output limit |u + p_M| <= T_out (``tops``, None where there is none;
    ``passive``: p_M per motor and sample, None where it is 0), N·m."""
    k, n = len(motors), omega.shape[0]
    peak = np.asarray([mo.peak_torque_nm for mo in motors], dtype=np.float64)[:, None]
    lo = np.broadcast_to(-peak, (k, n)).copy()
    hi = np.broadcast_to(peak, (k, n)).copy()
    volt = [
        (row, mo.torque_constant_nm_per_a / mo.resistance_ohm, mo.voltage_v, ke)
        for row, mo in enumerate(motors)
        if mo.voltage_v is not None and (ke := mo.back_emf_constant) is not None
    ]
    if volt:
        rows_v = np.array([v[0] for v in volt])
        kr, v_v, ke_v = (np.array([v[c] for v in volt], float)[:, None] for c in (1, 2, 3))
        back = ke_v * omega[None, :]
        lo[rows_v] = np.maximum(lo[rows_v], kr * (-v_v + back))
        hi[rows_v] = np.minimum(hi[rows_v], kr * (v_v + back))
    capped = [row for row, top in enumerate(tops) if top is not None]
    if capped:
        top_c = np.array([tops[row] for row in capped], float)[:, None]
        if passive is None:  # |u| <= T_out
            lo[capped] = np.maximum(lo[capped], -top_c)
            hi[capped] = np.minimum(hi[capped], top_c)
        else:
            lo[capped] = np.maximum(lo[capped], -top_c - passive[capped])
            hi[capped] = np.minimum(hi[capped], top_c - passive[capped])
    return lo, hi


def _with_rotor_inertia(
    base: AllocationProblem, designs: Sequence[Design], trace: Trace, accel: np.ndarray
) -> list[AllocationProblem]:
    """The problems of ``designs`` (each :func:`_simple_motor` with ``inertia``) from
    ``base``, a problem of the same spring, brake and brake stage without motor
    passive torque: the arrays ``AllocationProblem.build`` computes, in its order of
    operations, every motor at once (one row each).  ``accel``: the trace's
    handwheel acceleration (:func:`handwheel_accel_rad_s2`)."""
    assert base.train is not None, "motors on a built brake path"
    motors: list[Motor] = [d.motor for d in designs if d.motor is not None]
    assert len(motors) == len(designs), "a motor each"
    stages = [d.motor_stage for d in designs]
    j = np.array(
        [float(st.reflected_inertia_kg_m2(mo.rotor_inertia_kg_m2 or 0.0))
         for st, mo in zip(stages, motors, strict=True)]
    )  # fmt: skip
    omega = base.train.omega
    n = omega.shape[0]
    p_m = np.zeros((len(designs), n)) + j[:, None] * accel[None, :]  # J·α, a row each
    # part_demand_nm: the demand less k·θ, each motor's J·α, the brake path's terms
    d0 = designs[0]
    theta = np.asarray(trace.steer_angle_rad, float)
    e = np.asarray(trace.torque_nm, float) - d0.spring_rate_nm_per_rad * theta
    moving = p_m.any(axis=1)
    e = np.where(moving[:, None], e[None, :] - p_m, e[None, :])
    if d0.brake is not None and base.train.brake_passive_nm.any():
        e = e - base.train.brake_passive_nm
    s = brake_signs(omega, e)
    # motor_bounds at N = 1 (u = τ_e), the stage's output limit on u + J·α
    lo, hi = _direct_bounds(motors, omega, [st.max_output_torque_nm for st in stages], p_m)
    empty = lo > hi
    t_lo, t_hi = np.where(empty, 0.0, lo), np.where(empty, 0.0, hi)
    out: list[AllocationProblem] = []
    for row, (d, mo, st) in enumerate(zip(designs, motors, stages, strict=True)):
        assert mo is not None
        train = replace(
            base.train, motor_stage=st, motor_passive_nm=p_m[row], motor_inertia_kg_m2=j[row]
        )
        out.append(
            _derive(
                base,
                design=d,
                e=e[row],
                s=s[row],
                t_lo=t_lo[row],
                t_hi=t_hi[row],
                motor_bounds_empty=empty[row],
                train=train,
                rho=1.0,
                **_motor_fields(mo, st),
            )
        )
    return out


def _same_brake_path(a: Design, b: Design) -> bool:
    """Whether two designs have the same spring, brake and brake stage."""
    return all(
        x is y or x == y
        for x, y in (
            (a.spring, b.spring),
            (a.brake, b.brake),
            (a.brake_stage, b.brake_stage),
        )
    )


def _derive(base: AllocationProblem, **changes) -> AllocationProblem:
    """``dataclasses.replace(base, **changes)`` without its ``__init__``: a shallow copy
    with the changed fields (every field of a derived problem is set here or shared,
    and :class:`AllocationProblem` has no ``__post_init__`` to run)."""
    p = object.__new__(type(base))
    p.__dict__.update(base.__dict__)
    p.__dict__.update(changes)
    return p


def _group_solutions(
    designs: Sequence[Design],
    trace: Trace,
    pi_max_nm2: float,
    method: str,
    mu_hint: float | None,
) -> tuple[list[AllocationProblem | None], list[SeparableSolution | None]]:
    """The designs' problems and the batched solutions ``allocate_optimal`` would reach.

    None where the batched path does not cover a design (see :func:`allocate_optimal_group`);
    a design it cannot cover whatever its problem (no motor, a lossy motor stage, an
    output RMS limit) is not built at all, and its problem is None too.
    """
    problems: list[AllocationProblem | None] = [None] * len(designs)
    if method not in ("auto", "fast") or not designs:
        return problems, [None] * len(designs)
    which = [j for j, d in enumerate(designs) if _may_cover(d)]
    built = build_group([designs[j] for j in which], trace, pi_max_nm2) if which else []
    for j, b in zip(which, built, strict=True):
        problems[j] = b
    sols = dict(zip(which, solve_group(built, mu_hint), strict=True))
    out: list[SeparableSolution | None] = []
    for j, p in enumerate(problems):
        sol = sols.get(j)
        if sol is None or p is None:
            out.append(None)
            continue
        if sol is not None and (
            sol.pi_budget_met
            and p.rms_limit_nm is not None
            and _rms(p, sol.tau_m) > p.rms_limit_nm
        ):
            # within the rating check's tolerance but above the limit: allocate_optimal
            # first asks whether the least error under the limit reaches the budget (a
            # solution within the limit shows that it does)
            reach = least_error_rms(p)
            if not pi_max_nm2 >= p.pi(*reach) * (1 - _PI_RTOL):
                sol = None
        out.append(sol)
    return problems, out


def _may_cover(d: Design) -> bool:
    """Whether the batched path may cover ``d`` (:func:`_covered` asks of its problem):
    a motor behind a stage of η = 1 without an output RMS limit."""
    if d.motor is None:
        return False
    st = d.motor_stage
    return float(st.efficiency) == 1.0 and st.continuous_output_torque_nm is None


def _result(p: AllocationProblem, sol: SeparableSolution) -> AllocationResult:
    """The :class:`AllocationResult` of a batched solution, as ``allocate_optimal`` gives it."""
    info = sol.info()
    return p.to_result(
        p.s * sol.m if p.has_brake else np.zeros(p.n),
        p.brake_current(sol.m) if p.has_brake else np.zeros(p.n),
        sol.tau_m,
        status="optimal",
        pi_budget_met=bool(sol.pi_budget_met),
        info=info,
    )


@overload
def allocate_optimal_group(
    designs: Sequence[Design],
    trace: Trace,
    pi_max_nm2: float,
    method: str = ...,
    mu_hint: float | None = ...,
    *,
    as_rows: Literal[False] = ...,
) -> list[AllocationResult | None]: ...


@overload
def allocate_optimal_group(
    designs: Sequence[Design],
    trace: Trace,
    pi_max_nm2: float,
    method: str = ...,
    mu_hint: float | None = ...,
    *,
    as_rows: Literal[True],
) -> GroupRows: ...


def allocate_optimal_group(
    designs: Sequence[Design],
    trace: Trace,
    pi_max_nm2: float,
    method: str = "auto",
    mu_hint: float | None = None,
    *,
    as_rows: bool = False,
) -> list[AllocationResult | None] | GroupRows:
    """:func:`~sbwopt.allocation.optimal.allocate_optimal` for designs of one spring and brake.

    The designs' problems on ``trace`` are solved together by :func:`solve_group`.

    Parameters
    ----------
    designs : sequence of Design
        The designs (typically one spring, one brake, different motors).
    trace : Trace
        The demand.
    pi_max_nm2 : float
        PI budget, (N·m)².
    method : {"auto", "fast", "casadi"}
        As for ``allocate_optimal``; ``casadi`` leaves every design to it.
    mu_hint : float, optional
        A PI multiplier to start from (:func:`solve_group`).
    as_rows : bool
        Return the results' metrics, statuses and sentences as arrays
        (:func:`allocate_optimal_group_rows`) instead of the results.

    Returns
    -------
    list of AllocationResult or None, or GroupRows
        In the order of ``designs``: the result ``allocate_optimal`` gives (to
        the fast path's tolerance), or None for a design the batched path does
        not cover, to be allocated with ``allocate_optimal``.

    Raises
    ------
    UsageError
        For a negative or non-finite budget.
    """
    if as_rows:
        return allocate_optimal_group_rows(designs, trace, pi_max_nm2, method, mu_hint)
    problems, sols = _group_solutions(designs, trace, pi_max_nm2, method, mu_hint)
    return [
        _result(p, sol) if sol is not None and p is not None else None
        for p, sol in zip(problems, sols, strict=True)
    ]


@dataclass(frozen=True, eq=False)
class GroupRows:
    """What :func:`allocate_optimal_group`'s results say, per design, as arrays (one trace).

    Attributes
    ----------
    covered : ndarray of bool
        Per design: whether the batched path allocated it (the other entries
        are NaN, False, None or empty where it did not).
    values : ndarray
        Metrics per design, shape (designs, metrics), in the order of
        :data:`~sbwopt.metrics.METRIC_NAMES` (units as there).
    status : tuple of str or None
        The result's ``status``.
    pi_budget_met, feasible : ndarray of bool
        The result's ``pi_budget_met`` and ``feasible``.
    violations : tuple of tuple of str
        The result's ``violations``.
    multiplier : ndarray
        The PI multiplier μ (``info["pi_multiplier"]``), J/(N·m)² (inf for
        the least-error allocation).
    """

    covered: np.ndarray
    values: np.ndarray
    status: tuple[str | None, ...]
    pi_budget_met: np.ndarray
    feasible: np.ndarray
    violations: tuple[tuple[str, ...], ...]
    multiplier: np.ndarray

    @classmethod
    def of(cls, got: GroupRows | Sequence[AllocationResult | None]) -> GroupRows:
        """``got`` itself, or the rows of results (None where a design is not covered).

        So that anything that gives :func:`allocate_optimal_group`'s results
        can stand for ``allocate_optimal_group(..., as_rows=True)``.
        """
        if isinstance(got, GroupRows):
            return got
        k = len(got)
        values = np.full((k, len(METRIC_NAMES)), np.nan)
        mu = np.full(k, np.nan)
        for j, r in enumerate(got):
            if r is not None:
                values[j] = [r.metrics[name] for name in METRIC_NAMES]
                x = r.info.get("pi_multiplier")
                mu[j] = np.nan if x is None else float(x)
        return cls(
            covered=np.array([r is not None for r in got], bool),
            values=values,
            status=tuple(r.status if r is not None else None for r in got),
            pi_budget_met=np.array([r is not None and bool(r.pi_budget_met) for r in got], bool),
            feasible=np.array([r is not None and r.feasible for r in got], bool),
            violations=tuple(r.violations if r is not None else () for r in got),
            multiplier=mu,
        )


def allocate_optimal_group_rows(
    designs: Sequence[Design],
    trace: Trace,
    pi_max_nm2: float,
    method: str = "auto",
    mu_hint: float | None = None,
) -> GroupRows:
    """:func:`allocate_optimal_group` without its results: their metrics as arrays.

    The designs are solved as there; then the metrics, the rating checks and
    the statuses of the designs it covers are computed at once, as arrays over
    designs × samples from the solutions (brake magnitudes m, motor torques u)
    and the problems' arrays, instead of one :class:`AllocationResult` per
    design: τ_b = s·m + p_B, i_b = G(m), τ_e = u/N, i = τ_e/K_t, the motor
    path's torque u + p_M, then every metric of
    :func:`~sbwopt.metrics.compute_metrics` (the copper and supply energies of
    both drives, the peaks, the RMS, the on-percentages).  The rating checks
    of :func:`~sbwopt.allocation.ratings.rating_violations` are evaluated on
    the same arrays; a design that breaks one (rare: the bounds of the
    optimisation keep the ratings) gets its sentences from
    ``rating_violations`` itself.  A design with a metric that is not a finite
    number, or an unusual problem (no drivetrain, an empty trace), gets
    ``AllocationProblem.to_result``'s values.  Every entry equals what the
    :class:`AllocationResult` of :func:`allocate_optimal_group` gives (to
    rounding in the sums).

    Parameters
    ----------
    designs : sequence of Design
        The designs (typically one spring, one brake, different motors).
    trace : Trace
        The demand.
    pi_max_nm2 : float
        PI budget, (N·m)².
    method : {"auto", "fast", "casadi"}
        As for :func:`allocate_optimal_group`.
    mu_hint : float, optional
        A PI multiplier to start from (:func:`solve_group`).

    Returns
    -------
    GroupRows
        One entry per design, in the order of ``designs``.

    Raises
    ------
    UsageError
        For a negative or non-finite budget.
    """
    k = len(designs)
    problems, sols = _group_solutions(designs, trace, pi_max_nm2, method, mu_hint)
    values = np.full((k, len(METRIC_NAMES)), np.nan)
    status: list[str | None] = [None] * k
    met = np.zeros(k, bool)
    feasible = np.zeros(k, bool)
    violations: list[tuple[str, ...]] = [()] * k
    mu = np.full(k, np.nan)
    solved = [
        (j, p, sol)
        for j, (p, sol) in enumerate(zip(problems, sols, strict=True))
        if sol is not None and p is not None
    ]
    plain = [(j, p, sol) for j, p, sol in solved if _plain(p)]
    if plain:
        vals, bad = _metric_rows([p for _, p, _ in plain], [sol for _, _, sol in plain], trace)
        finite = np.isfinite(vals).all(axis=1)
        for q, (j, p, sol) in enumerate(plain):
            if not finite[q]:
                continue  # to_result below: its status and sentence
            values[j] = vals[q]
            status[j] = "optimal"
            met[j] = bool(sol.pi_budget_met)
            violations[j] = bad.get(q, ()) + _empty_bounds(p)
            feasible[j] = not violations[j]
            mu[j] = float(sol.multiplier)
    for j, p, sol in solved:
        if status[j] is None:  # an unusual problem or a metric that overflows
            r = _result(p, sol)
            values[j] = [r.metrics[name] for name in METRIC_NAMES]
            status[j] = r.status
            met[j] = bool(r.pi_budget_met)
            feasible[j] = r.feasible
            violations[j] = r.violations
            mu[j] = r.info["pi_multiplier"]
    covered = np.zeros(k, bool)
    covered[[j for j, _, _ in solved]] = True
    return GroupRows(
        covered=covered,
        values=values,
        status=tuple(status),
        pi_budget_met=met,
        feasible=feasible,
        violations=tuple(violations),
        multiplier=mu,
    )


def _plain(p: AllocationProblem) -> bool:
    """Whether :func:`_metric_rows` covers ``p``: a motor behind a lossless stage (τ_e = u/N)."""
    return (
        p.design.motor is not None
        and p.train is not None
        and p.train.efficiency == 1.0
        and not p.halves
        and p.n > 0
    )


def _train(p: AllocationProblem) -> Drivetrain:
    """The problem's drivetrain terms (every problem :func:`_plain` covers has them)."""
    assert p.train is not None, "a built problem has its drivetrain"
    return p.train


def _empty_bounds(p: AllocationProblem) -> tuple[str, ...]:
    """``to_result``'s sentence for samples where the motor's bounds do not meet."""
    if not p.motor_bounds_empty.any():
        return ()
    k = int(np.flatnonzero(p.motor_bounds_empty)[0])
    tr = p.trace
    assert p.design.motor is not None, "only a motor has torque bounds"
    return (
        f"motor {p.design.motor.id}: back-EMF at {tr.steer_rate_rad_s[k]:.2f} rad/s (t = "
        f"{tr.time_s[k]:.2f} s) exceeds what its supply and peak torque allow",
    )


def _rows_of(problems: Sequence[AllocationProblem], get) -> np.ndarray:
    """``get(p)`` stacked over the problems (designs × samples), one row where all are one."""
    first = get(problems[0])
    if all(get(p) is first for p in problems[1:]):
        return np.asarray(first, float)[None, :]
    return np.stack([np.asarray(get(p), float) for p in problems])


def _trapezoid_rows(y: np.ndarray, dt_s: float) -> np.ndarray:
    """:func:`~sbwopt.metrics.trapezoid` of each row of ``y``."""
    if y.shape[-1] < 2:
        return np.zeros(y.shape[:-1])
    return np.asarray(dt_s * (y.sum(axis=-1) - 0.5 * (y[..., 0] + y[..., -1])))


def _abs_peak(y: np.ndarray) -> np.ndarray:
    """max |y| per row (0 for rows of no samples), without an array of |y|.

    ``+ 0.0`` turns the −0.0 that ``maximum`` may return for a row of zeros into 0.0,
    as ``abs`` gives.
    """
    if y.shape[-1] == 0:
        return np.zeros(y.shape[:-1])
    return np.maximum(y.max(axis=-1), -y.min(axis=-1)) + 0.0


def _row_dots(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Σ a·b per row, without an array of the products."""
    return np.einsum("ij,ij->i", a, b)


def _count_beyond(y: np.ndarray, limit: float) -> np.ndarray:
    """How many samples per row have |y| > ``limit`` (> 0)."""
    return np.count_nonzero(y > limit, axis=-1) + np.count_nonzero(y < -limit, axis=-1)


@np.errstate(over="ignore", invalid="ignore", divide="ignore")  # the caller checks finiteness
def _metric_rows(
    problems: Sequence[AllocationProblem], sols: Sequence[SeparableSolution], trace: Trace
) -> tuple[np.ndarray, dict[int, tuple[str, ...]]]:
    """Metrics (designs × METRIC_NAMES) and broken ratings of solutions, as ``to_result``.

    Every array is designs × samples, each step the elementwise operation of
    ``to_result``, :func:`~sbwopt.metrics.compute_metrics` and
    :func:`~sbwopt.allocation.ratings.rating_violations`.  Returns the metrics
    and, for the designs that break a rating, the sentences of
    ``rating_violations`` (by position).
    """
    k = len(problems)
    designs = [p.design for p in problems]
    motors: list[Motor] = [d.motor for d in designs if d.motor is not None]
    assert len(motors) == k, "every problem here has a motor"
    dt = trace.dt_s
    omega = np.asarray(trace.steer_rate_rad_s, float)
    theta = np.asarray(trace.steer_angle_rad, float)
    n = omega.shape[0]

    # the parts' catalogue values (_part_values), one entry per design
    parts = np.array([_part_values_of(d) for d in designs], float)
    kt, r_m, ke_supply, eta_m, standby_m, ke = parts[:, :6].T
    r_b, eta_b, standby_b, i_max, top, top_rms, cost, mass, backlash = parts[:, 6:].T
    # the spring's torque k·θ (the same row for every design of one spring)
    springs = [d.spring for d in designs]
    if all(s is springs[0] for s in springs):
        s0 = springs[0]
        tau_s = (s0.torque_nm(theta) if s0 is not None else np.zeros(n))[None, :]
    else:
        tau_s = np.stack([s.torque_nm(theta) if s is not None else np.zeros(n) for s in springs])
    # the brake: its torque s·m plus its path's passive terms, its current G(m)
    trains = [_train(p) for p in problems]
    m = np.stack([sol.m for sol in sols])
    has_brake = np.array([p.has_brake for p in problems], bool)
    tau_b = np.zeros((k, n))
    i_b = np.zeros((k, n))
    if has_brake.any():
        sign = _rows_of(problems, lambda p: p.s)
        tau_b = np.where(has_brake[:, None], sign * m, 0.0)
        for j, p in enumerate(problems):
            if p.has_brake and trains[j].brake_passive_nm.any():
                tau_b[j] = tau_b[j] + trains[j].brake_passive_nm
        # the solver's currents where it kept them, else G(m) of the brake's map
        todo = []
        for j in np.flatnonzero(has_brake).tolist():
            if sols[j].brake_current_a is not None:
                i_b[j] = sols[j].brake_current_a
            else:
                todo.append(j)
        while todo:  # designs that share the brake's map: one array each
            ref = problems[todo[0]]
            sel = [
                j
                for j in todo
                if problems[j].seg_hi is ref.seg_hi
                and problems[j].seg_a is ref.seg_a
                and problems[j].seg_sigma is ref.seg_sigma
            ]
            i_b[sel] = ref.brake_current(m[sel])
            todo = [j for j in todo if j not in sel]
    # the motor: u = N·τ_e on a lossless stage, the path's torque u + p_M, i = τ_e/K_t
    u = np.stack([sol.tau_m for sol in sols])
    ratio = np.array([t.ratio for t in trains], float)
    geared = bool((ratio != 1.0).any())
    tau_e = u / ratio[:, None] if geared else u
    i_m = tau_e / kt[:, None]
    tau_m = u
    if any(t.motor_passive_nm.any() for t in trains):
        tau_m = u.copy()
        for j, t in enumerate(trains):
            if t.motor_passive_nm.any():
                tau_m[j] = u[j] + t.motor_passive_nm
    speed = ratio[:, None] * omega[None, :] if geared else omega[None, :]  # N·ω
    if compiled.enabled():
        sums = _metric_sums(trace, tau_s, tau_b, tau_m, tau_e, i_m, i_b, r_m, ke_supply, ke, speed)
    else:
        sums = _metric_sums_numpy(
            trace, tau_s, tau_b, tau_m, tau_e, i_m, i_b, r_m, ke_supply, ke, speed
        )
    peak_e, peak_m, peak_ib = sums["peak_em"], sums["peak_motor"], sums["peak_brake_current"]
    peak_im = peak_e / kt
    sq_m = sums["sq_motor"]
    rms_m = np.sqrt(sq_m / n)
    e_m = sums["motor_copper_j"]
    supply_m = sums["motor_supply_j"] / eta_m + standby_m * (dt * max(n - 1, 0))
    # the brake's supply power is its copper power (a coil returns none): the
    # trapezoid of max(0, R·i²)/η plus the standby, from the copper energy
    e_b = r_b * sums["brake_sq_current_a2s"]
    supply_b = e_b / eta_b + standby_b * (dt * max(n - 1, 0))
    cols = {
        "pi_nm2": sums["sq_err"] / n,
        "energy_j": e_m + e_b,
        "supply_energy_j": supply_m + supply_b,
        "motor_energy_j": e_m,
        "brake_energy_j": e_b,
        "peak_spring_torque_nm": sums["peak_spring"],
        "peak_brake_torque_nm": sums["peak_brake"],
        "peak_motor_torque_nm": peak_m,
        "peak_sbw_torque_nm": sums["peak_sbw"],
        "peak_brake_current_a": peak_ib,
        "peak_motor_current_a": peak_im,
        "peak_brake_power_w": r_b * (peak_ib * peak_ib),
        "peak_motor_power_w": r_m * (peak_im * peak_im),
        "rms_motor_torque_nm": rms_m,
        "brake_on_pct": 100.0 * sums["brake_on"] / n,
        "motor_on_pct": 100.0 * sums["motor_on"] / n,
        "cost_usd": cost,
        "mass_kg": mass,
        "backlash_deg": backlash,
    }
    values = np.stack([np.broadcast_to(cols[name], (k,)) for name in METRIC_NAMES], axis=1)
    # rating_violations' checks on the same arrays: τ_e's peak and RMS, the terminal
    # voltage |R·i − K_e·N·ω|, the stage's output limits on u + p_M, the brake's current
    # (a check against no rating, inf, cannot fail: only the rated motors are checked)
    peak_nm, cont_nm, volt_v = motor_limits(motors)
    bad = exceeds(peak_e, peak_nm)
    if tau_e is tau_m:
        bad |= exceeds(rms_m, cont_nm)
    else:
        bad |= exceeds(np.sqrt(sums["sq_em"] / n), cont_nm)
    bad |= exceeds(sums["peak_volts"], volt_v)
    bad |= exceeds(peak_m, top)
    bad |= exceeds(rms_m, top_rms)  # the RMS of u + p_M
    bad |= has_brake & exceeds(peak_ib, i_max)
    sentences = {
        int(j): rating_violations(
            designs[j], trace, tau_m[j], i_m[j], i_b[j], em_torque_nm=tau_e[j]
        )
        for j in np.flatnonzero(bad)
    }
    return values, sentences


def _metric_sums(trace, tau_s, tau_b, tau_m, tau_e, i_m, i_b, r_m, ke_supply, ke, speed):
    """The sums and peaks of :func:`_metric_rows`, by the compiled loop
    (:func:`~sbwopt.allocation.kernels.metric_sums`), by name, one entry per design."""
    from . import kernels

    k, n = tau_m.shape
    out = np.empty((k, len(kernels.METRIC_SUMS)))
    c = np.ascontiguousarray
    kernels.metric_sums(
        c(np.asarray(trace.torque_nm, float)), c(tau_s), c(tau_b), c(tau_m), c(tau_e), c(i_m),
        c(i_b), c(r_m), c(ke_supply), c(ke), c(speed), float(trace.dt_s), ON_CURRENT_A, out,
    )  # fmt: skip
    return dict(zip(kernels.METRIC_SUMS, out.T, strict=True))


def _metric_sums_numpy(trace, tau_s, tau_b, tau_m, tau_e, i_m, i_b, r_m, ke_supply, ke, speed):
    """:func:`_metric_sums` as numpy arrays (designs × samples), with as few of them as
    the sums allow: a peak of a power is R·(peak current)² and a peak current the
    peak torque over K_t, the same floats as the peaks of those arrays (rounding is
    monotone), and the squares' sums are row dot products."""
    k, n = tau_m.shape
    dt = trace.dt_s
    sbw = tau_s + tau_b + tau_m
    err = np.asarray(trace.torque_nm, float)[None, :] - sbw
    peak_e = _abs_peak(tau_e)
    # the copper powers R·i², the motor's also in its supply power R·i² − K_e·N·ω·i
    p_m = i_m * i_m
    p_m *= r_m[:, None]
    supply = supply_energy_j(
        i_m, r_m, dt, back_emf_v_s_per_rad=ke_supply, speed_rad_s=speed, copper_power_w=p_m
    )
    volts = r_m[:, None] * i_m - ke[:, None] * np.broadcast_to(speed, i_m.shape)
    return {
        "sq_err": _row_dots(err, err),
        "peak_sbw": _abs_peak(sbw),
        "peak_spring": np.broadcast_to(_abs_peak(tau_s), (k,)),
        "peak_brake": _abs_peak(tau_b),
        "peak_em": peak_e,
        "peak_motor": peak_e if tau_e is tau_m else _abs_peak(tau_m),
        "peak_brake_current": _abs_peak(i_b),
        "sq_motor": _row_dots(tau_m, tau_m),
        "sq_em": _row_dots(tau_e, tau_e),
        "motor_copper_j": _trapezoid_rows(p_m, dt),
        "motor_supply_j": supply,
        "brake_sq_current_a2s": _trapezoid_rows(i_b * i_b, dt),
        "brake_on": _count_beyond(i_b, ON_CURRENT_A),
        "motor_on": _count_beyond(i_m, ON_CURRENT_A),
        "peak_volts": _abs_peak(volts),
    }


#: :func:`_part_values` of the designs seen last, by id, with the design itself (so an
#: id is not reused while its entry lives): a search evaluates each design on every
#: problem, and these values do not depend on the problem
_PART_VALUES: dict[int, tuple[Design, tuple[float, ...]]] = {}
_PART_VALUES_MAX = 4096


def _part_values_of(d: Design) -> tuple[float, ...]:
    """:func:`_part_values` of ``d`` (which has a motor), kept for the next problems."""
    hit = _PART_VALUES.get(id(d))
    if hit is not None and hit[0] is d:
        return hit[1]
    if len(_PART_VALUES) >= _PART_VALUES_MAX:
        _PART_VALUES.clear()
    assert d.motor is not None, "every design here has a motor"
    values = _part_values(d, d.motor)
    _PART_VALUES[id(d)] = (d, values)
    return values


def _part_values(d: Design, mo: Motor) -> tuple[float, ...]:
    """The catalogue values :func:`_metric_rows` reads of a design with motor ``mo``.

    K_t, R, K_e (the supply's), the drive's η and standby power, K_e (the
    voltage check's, 0 without one); the brake's R, drive η, standby power and
    current cap; the motor stage's output limits (inf where not given); the
    design's cost, mass and backlash.
    """
    br, st = d.brake, d.motor_stage
    return (
        mo.torque_constant_nm_per_a,
        mo.resistance_ohm,
        mo.emf_constant_v_s_per_rad,
        mo.drive_efficiency,
        mo.standby_power_w,
        mo.back_emf_constant or 0.0,
        br.coil_resistance_ohm if br is not None else 0.0,
        br.drive_efficiency if br is not None else 1.0,
        br.standby_power_w if br is not None else 0.0,
        br.max_current_a if br is not None else np.inf,
        _or_inf(st.max_output_torque_nm),
        _or_inf(st.continuous_output_torque_nm),
        d.cost_usd,
        d.mass_kg,
        design_backlash_deg(d),
    )


def _or_inf(x: float | None) -> float:
    """A rating, inf where the catalogue gives none."""
    return np.inf if x is None else float(x)
