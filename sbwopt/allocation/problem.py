"""The optimal-allocation problem of one design on one trace, as arrays.

Decision variables per sample i: the brake torque *magnitude* m_i ≥ 0 (its sign
s_i is known: sign(ω_i) while the wheel turns, which is the passivity bound
τ_b·ω ≥ 0, and the sign of the residual demand where ω_i = 0) and the motor
torque τ_m,i.  With e_i = τ_req,i − k·θ_i the demand left after the spring:

    minimise   E = Σ_i w_i·[R_b·G(m_i)² + (R_m/K_t²)·τ_m,i²]        (J)
    subject to (1/n)·Σ_i (e_i − s_i·m_i − τ_m,i)² ≤ PI_max          [(N·m)²]
               m_lo,i ≤ m_i ≤ T_b                                    (passivity, drag)
               τ_lo,i ≤ τ_m,i ≤ τ_hi,i                               (peak torque, voltage)
               (1/n)·Σ_i τ_m,i² ≤ T_cont²                            (RMS, where given)

w_i are the trapezoid weights of the energy integral (Δt, halved at both ends),
so E is exactly the ``energy_j`` metric.  G is the brake's torque→current map as
a piecewise-linear table (the catalogue curve for ``pwl`` brakes; for the
thesis ``poly5`` model, a fine table of its torque-of-current fit).  m_lo,i is
the off-state drag while the wheel turns and 0 at standstill (where the brake
holds torque below the drag without current).  The map, and T_b with it, end
at the brake's current cap (its supply's V/R where that is below
``max_current_a``; :mod:`sbwopt.allocation.supply`).  Voltage: |R·i − K_e·ω| ≤ V with
i = τ_m/K_t is a per-sample interval on τ_m.

Drivetrain (:mod:`sbwopt.allocation.drivetrain`, docs/drivetrain.md): τ_m is
the motor's torque at the handwheel *without* its path's passive terms,
u = N·κ·τ_e; the passive terms p_M + p_B (reflected inertia, transmission
friction) are moved into the demand, e = τ_req − k·θ − p_M − p_B.  The brake's
map is that at the handwheel (torques × N_b/η_b).  The copper cost of u is
(R/(K_t²·N²))·η²·u² where u·ω ≥ 0 and (R/(K_t²·N²))/η²·u² otherwise, and the
motor bounds (peak |τ_e| ≤ T_peak, voltage |R·i − K_e·N·ω| ≤ V, the
transmission's output limit |u + p_M| ≤ T_out) differ on the two sides of
u = 0.  With η < 1 the problem carries the two sides as :class:`MotorHalf`
entries (``halves``); with η = 1 one coefficient and one interval serve.
The RMS limit is on τ_e: (1/n)·Σ ρ_i·u_i² ≤ T_cont², ρ_i = 1/(N·κ_i)².
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..design import Design
from ..errors import UsageError
from ..trace import Trace
from .drivetrain import Drivetrain, drivetrain
from .ratings import rating_violations
from .result import AllocationResult
from .supply import supply_limited

__all__ = [
    "AllocationProblem",
    "MotorHalf",
    "brake_table",
    "brake_envelope",
    "lower_convex_envelope",
    "motor_bounds",
    "part_demand_nm",
    "brake_signs",
    "POLY5_TABLE_POINTS",
]

#: points of the piecewise-linear table that stands for a poly5 brake in optimisation
POLY5_TABLE_POINTS = 129


def brake_table(brake) -> tuple[np.ndarray, np.ndarray]:
    """Torque grid (N·m) and current grid (A) of the brake's map up to its current cap.

    The cap is ``max_current_a``, or V/R where the brake's supply voltage
    allows less (:func:`~sbwopt.allocation.supply.supply_limited`).  The first
    point is (drag, 0 A); the last is (T_b at the cap, the cap).
    """
    brake = supply_limited(brake)
    if brake.model == "pwl":
        cur = np.asarray(brake.curve.current_a, float)
        tq = np.asarray(brake.curve.torque_nm, float)
        keep = cur < brake.max_current_a
        cur = np.append(cur[keep], brake.max_current_a)
        tq = np.append(tq[keep], brake.max_torque_nm)
    else:
        cur = np.linspace(0.0, brake.max_current_a, POLY5_TABLE_POINTS)
        tq = np.maximum.accumulate(brake.torque_at_current_nm(cur))
        tq[0] = brake.drag_torque_nm
        # strictly increasing grid for the inverse map
        keep = np.concatenate([[True], np.diff(tq) > 0])
        cur, tq = cur[keep], tq[keep]
    return tq, cur


def _segments(
    tq: np.ndarray, cur: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Segments of the brake's map from its table (:func:`brake_table`).

    Returns the torque at each segment's start and end (N·m) and the current
    a + σ·m on it (a in A, σ in A/(N·m)); below a non-zero drag, a first
    segment of zero current (standstill, held without current).
    """
    drag = float(tq[0])
    sig = np.diff(cur) / np.diff(tq)
    a = cur[:-1] - sig * tq[:-1]
    seg_lo, seg_hi = tq[:-1], tq[1:]
    if drag > 0:  # standstill below the drag: held without current
        seg_lo = np.concatenate([[0.0], seg_lo])
        seg_hi = np.concatenate([[drag], seg_hi])
        a = np.concatenate([[0.0], a])
        sig = np.concatenate([[0.0], sig])
    return seg_lo, seg_hi, a, sig


def _segment_current(
    seg_hi: np.ndarray, seg_a: np.ndarray, seg_sigma: np.ndarray, m: np.ndarray
) -> np.ndarray:
    """Current (A) of the piecewise-linear map at brake magnitudes m (N·m), never below 0."""
    k = np.clip(np.searchsorted(seg_hi, m, side="left"), 0, len(seg_hi) - 1)
    return np.maximum(seg_a[k] + seg_sigma[k] * m, 0.0)


def lower_convex_envelope(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices of the lower convex envelope of the points (x, y), x increasing.

    A monotone-chain scan: a point is dropped while it lies on or above the
    chord from its predecessor to the next point.
    """
    hull: list[int] = []
    for j in range(len(x)):
        while len(hull) >= 2:
            i0, i1 = hull[-2], hull[-1]
            cross = (x[i1] - x[i0]) * (y[j] - y[i0]) - (y[i1] - y[i0]) * (x[j] - x[i0])
            if cross <= 0:
                hull.pop()
            else:
                break
        hull.append(j)
    return x[hull], y[hull]


def brake_envelope(brake) -> tuple[np.ndarray, np.ndarray, float]:
    """The lower convex envelope Ĝ of the brake's torque→current map G.

    Parameters
    ----------
    brake : MRBrake
        The brake.

    Returns
    -------
    torque_nm, current_a : ndarray
        Vertices of Ĝ on [0, T_b] (piecewise linear between them, convex,
        non-decreasing, Ĝ(0) = 0; the off-state drag, if any, is the vertex
        (drag, 0 A)).
    ratio : float
        max over m > 0 of G(m)/Ĝ(m) (1 for a convex map): the true coil power
        is at most ``ratio**2`` times the envelope's, the a-priori bound of the
        brake-cost model's error.
    """
    seg_lo, seg_hi, a, sig = _segments(*brake_table(brake))
    xs = np.concatenate([seg_lo, seg_hi[-1:]])
    ys = _segment_current(seg_hi, a, sig, xs)
    ys[0] = 0.0
    ex, ey = lower_convex_envelope(xs, ys)
    env = np.interp(xs, ex, ey)
    pos = env > 0
    ratio = float(np.max(ys[pos] / env[pos])) if np.any(pos) else 1.0
    return ex, ey, max(ratio, 1.0)


def _bounds_for(
    design: Design, train: Drivetrain, ratio: float, gain: float | np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Interval on u = gain·τ_e (gain = N·κ) from the peak, voltage and output limits."""
    mo = design.motor
    assert mo is not None, "only a motor has torque bounds"
    omega = train.omega
    n = omega.shape[0]
    lo = np.full(n, -mo.peak_torque_nm) * gain
    hi = np.full(n, mo.peak_torque_nm) * gain
    ke = mo.back_emf_constant
    if mo.voltage_v is not None and ke is not None:
        kr = mo.torque_constant_nm_per_a / mo.resistance_ohm
        speed = omega if ratio == 1.0 else ratio * omega
        # |R·i − K_e·ω_m| <= V with i = τ_e/K_t (the motor's own current is −i)
        lo = np.maximum(lo, kr * (-mo.voltage_v + ke * speed) * gain)
        hi = np.minimum(hi, kr * (mo.voltage_v + ke * speed) * gain)
    top = train.motor_stage.max_output_torque_nm
    if top is not None:  # |u + p_M| <= T_out
        lo = np.maximum(lo, -top - train.motor_passive_nm)
        hi = np.minimum(hi, top - train.motor_passive_nm)
    return lo, hi


def part_demand_nm(design: Design, trace: Trace, train: Drivetrain) -> np.ndarray:
    """e: what brake and motor must render per sample, N·m: the demand less the
    spring's k·θ and the drivetrain's passive torques on the paths the design has."""
    theta = np.asarray(trace.steer_angle_rad, float)
    e = np.asarray(trace.torque_nm, float) - design.spring_rate_nm_per_rad * theta
    if design.motor is not None and train.motor_passive_nm.any():
        e = e - train.motor_passive_nm
    if design.brake is not None and train.brake_passive_nm.any():
        e = e - train.brake_passive_nm
    return e


def brake_signs(omega: np.ndarray, e: np.ndarray) -> np.ndarray:
    """s: the sign of the brake's torque per sample (±1): that of ω while the wheel
    turns, that of the demand e at rest (+1 for e = 0); ``e`` may carry leading axes."""
    return np.where(omega != 0.0, np.sign(omega), np.where(e < 0, -1.0, 1.0))


def motor_bounds(design: Design, train: Drivetrain, ratio: float) -> tuple[np.ndarray, np.ndarray]:
    """The motor's interval on u where η = 1 (κ = 1, u = N·τ_e), N·m per sample."""
    return _bounds_for(design, train, ratio, ratio)


def _motor_halves(design: Design, train: Drivetrain, alpha: float) -> tuple[MotorHalf, MotorHalf]:
    """The two sides of u = 0 (u ≤ 0 first) where η < 1, each with its κ per sample."""
    stage = train.motor_stage
    ratio, eta = float(stage.ratio), float(stage.efficiency)
    out = []
    for sign in (-1.0, 1.0):
        # κ = 1/η where u·ω >= 0 (u of this side's sign; ω = 0 counts as absorbing)
        absorbs = sign * train.omega >= 0.0
        kappa = np.where(absorbs, 1.0 / eta, eta)
        gain = ratio * kappa
        lo, hi = _bounds_for(design, train, ratio, gain)
        if sign > 0:
            lo = np.maximum(lo, 0.0)
        else:
            hi = np.minimum(hi, 0.0)
        empty = lo > hi
        out.append(
            MotorHalf(
                sign=sign,
                alpha=alpha / kappa**2,
                rho=1.0 / gain**2,
                t_lo=np.where(empty, 0.0, lo),
                t_hi=np.where(empty, 0.0, hi),
                empty=empty,
            )
        )
    return out[0], out[1]


@dataclass(frozen=True, eq=False)
class MotorHalf:
    """One side of u = 0 of the motor's handwheel torque (u ≥ 0 or u ≤ 0).

    On it the copper cost is ``alpha·u²`` and the RMS weight ``rho`` (both per
    sample, since whether u·ω ≥ 0 depends on the sign of ω), and u lies in
    [t_lo, t_hi]; ``empty`` marks samples where this side holds no allowed u.
    """

    sign: float
    alpha: np.ndarray
    rho: np.ndarray
    t_lo: np.ndarray
    t_hi: np.ndarray
    empty: np.ndarray


@dataclass(frozen=True, eq=False)
class AllocationProblem:
    """Arrays of the allocation NLP for one design and trace (see module docstring).

    Build with :meth:`build`.
    """

    design: Design
    trace: Trace
    pi_max_nm2: float
    e: np.ndarray  # demand after the spring, N·m
    s: np.ndarray  # brake torque sign per sample (±1)
    w: np.ndarray  # energy weights (trapezoid), s
    m_lo: np.ndarray  # brake magnitude lower bound, N·m
    m_hi: float  # brake magnitude upper bound T_b, N·m (0 without a brake)
    seg_lo: np.ndarray  # brake map segments: torque at segment start, N·m
    seg_hi: np.ndarray  # torque at segment end, N·m
    seg_a: np.ndarray  # current = seg_a + seg_sigma·m on the segment, A
    seg_sigma: np.ndarray  # A/(N·m)
    r_brake: float  # coil resistance, Ω (0 without a brake)
    t_lo: np.ndarray  # motor torque bounds, N·m (0 without a motor)
    t_hi: np.ndarray
    alpha: float  # R_m/(K_t²·N²), W/(N·m)² (0 without a motor)
    rms_limit_nm: float | None
    motor_bounds_empty: np.ndarray  # samples where peak and voltage bounds do not meet
    train: Drivetrain | None = None  # the drivetrain terms (None: a bare problem)
    rho: float | np.ndarray = 1.0  # RMS weight: τ_e² = ρ·u², ρ = 1/(N·κ)²
    halves: tuple[MotorHalf, ...] = ()  # the two sides of u = 0 where η < 1
    output_rms_limit_nm: float | None = None  # transmission's continuous output torque
    brake_scale: float = 1.0  # N_b/η_b: handwheel torque per brake-shaft torque
    side_alpha: np.ndarray | None = None  # on one side of u = 0: the copper cost per sample

    @classmethod
    def build(cls, design: Design, trace: Trace, pi_max_nm2: float) -> AllocationProblem:
        """Assemble the arrays from a design, a trace and the PI budget [(N·m)²]."""
        if not np.isfinite(pi_max_nm2) or pi_max_nm2 < 0:
            raise UsageError(
                f"the PI budget must be a number >= 0, got {float(pi_max_nm2):g}",
                "pi_max_nm2",
                "give a budget in (N·m)², e.g. 1e-3",
            )
        n = trace.n
        omega = np.asarray(trace.steer_rate_rad_s, float)
        train = drivetrain(design, trace)
        e = part_demand_nm(design, trace, train)
        moving = omega != 0.0
        s = brake_signs(omega, e)
        w = np.full(n, trace.dt_s)
        w[0] *= 0.5
        w[-1] *= 0.5
        b = design.brake
        if b is not None:
            tq, cur = brake_table(b)
            if train.brake_scale != 1.0:
                tq = tq * train.brake_scale
            drag = float(tq[0])
            m_lo = np.where(moving, drag, 0.0)
            seg_lo, seg_hi, a, sig = _segments(tq, cur)
            m_hi, r_b = float(tq[-1]), float(b.coil_resistance_ohm)
        else:
            m_lo = np.zeros(n)
            seg_lo = seg_hi = a = sig = np.zeros(1)
            m_hi, r_b = 0.0, 0.0
        mo = design.motor
        halves: tuple[MotorHalf, ...] = ()
        rho: float | np.ndarray = 1.0
        out_rms = None
        if mo is not None:
            st = train.motor_stage
            ratio, eta = float(st.ratio), float(st.efficiency)
            alpha = mo.resistance_ohm / mo.torque_constant_nm_per_a**2
            if ratio != 1.0:
                alpha = alpha / ratio**2
            rms = mo.continuous_torque_nm
            out_rms = st.continuous_output_torque_nm
            if eta == 1.0:
                lo, hi = motor_bounds(design, train, ratio)
                empty = lo > hi
                lo = np.where(empty, 0.0, lo)
                hi = np.where(empty, 0.0, hi)
                rho = 1.0 / ratio**2
            else:
                halves = _motor_halves(design, train, alpha)
                neg, pos = halves
                empty = neg.empty & pos.empty
                lo = np.where(neg.empty, pos.t_lo, neg.t_lo)
                hi = np.where(pos.empty, neg.t_hi, pos.t_hi)
                lo = np.where(empty, 0.0, lo)
                hi = np.where(empty, 0.0, hi)
                if empty.any():  # no allowed torque at all: the motor stays off there
                    halves = tuple(
                        replace(
                            h,
                            t_lo=np.where(empty, 0.0, h.t_lo),
                            t_hi=np.where(empty, 0.0, h.t_hi),
                            empty=h.empty & ~empty,
                        )
                        for h in halves
                    )
                rho = 1.0 / ratio**2  # at η = 1; each side carries its own (halves)
        else:
            lo = hi = np.zeros(n)
            empty = np.zeros(n, bool)
            alpha, rms = 0.0, None
        return cls(
            design=design,
            trace=trace,
            pi_max_nm2=float(pi_max_nm2),
            e=e,
            s=s,
            w=w,
            m_lo=m_lo,
            m_hi=m_hi,
            seg_lo=seg_lo,
            seg_hi=seg_hi,
            seg_a=a,
            seg_sigma=sig,
            r_brake=r_b,
            t_lo=lo,
            t_hi=hi,
            alpha=alpha,
            rms_limit_nm=rms,
            motor_bounds_empty=empty,
            train=train,
            rho=rho,
            halves=halves,
            output_rms_limit_nm=out_rms,
            brake_scale=train.brake_scale,
        )

    # ------------------------------------------------------------ properties
    @property
    def n(self) -> int:
        """Number of samples."""
        return len(self.e)

    @property
    def has_brake(self) -> bool:
        """Whether the design has a brake."""
        return self.design.brake is not None

    @property
    def has_motor(self) -> bool:
        """Whether the design has a motor."""
        return self.design.motor is not None

    @property
    def coupled(self) -> bool:
        """Whether a constraint couples samples beyond the PI budget (an RMS limit)."""
        return self.rms_limit_nm is not None or self.output_rms_limit_nm is not None

    def half(self, h: MotorHalf) -> AllocationProblem:
        """The problem with the motor restricted to one side of u = 0 (its cost and bounds)."""
        return replace(self, side_alpha=h.alpha, rho=h.rho, t_lo=h.t_lo, t_hi=h.t_hi, halves=())

    @property
    def cost_coefficient(self) -> float | np.ndarray:
        """The motor's copper cost per u², W/(N·m)²: per sample on one side of u = 0."""
        return self.alpha if self.side_alpha is None else self.side_alpha

    def motor_alpha(self, tau_m: np.ndarray) -> float | np.ndarray:
        """Copper cost per u², W/(N·m)², per sample: its side's coefficient (η < 1)."""
        if not self.halves:
            return self.cost_coefficient
        neg, pos = self.halves
        return np.where(tau_m >= 0.0, pos.alpha, neg.alpha)

    def em_torque(self, tau_m: np.ndarray) -> np.ndarray:
        """The electromagnetic torque τ_e = u/(N·κ) of handwheel-side motor torques u, N·m."""
        train = self.train
        if train is None or (train.ratio == 1.0 and train.efficiency == 1.0):
            return tau_m
        return train.em_torque_nm(tau_m)

    def motor_path_torque(self, tau_m: np.ndarray) -> np.ndarray:
        """The motor path's torque at the handwheel, u + p_M, N·m."""
        if self.train is None or not self.train.motor_passive_nm.any():
            return tau_m
        return tau_m + self.train.motor_passive_nm

    def brake_path_torque(self, m: np.ndarray) -> np.ndarray:
        """The brake path's torque at the handwheel, s·m + p_B, N·m."""
        return self._with_brake_passive(self.s * m)

    def _with_brake_passive(self, tau: np.ndarray) -> np.ndarray:
        """The brake's own torque at the handwheel plus its path's passive terms p_B, N·m."""
        if self.train is None or not self.train.brake_passive_nm.any():
            return tau
        return tau + self.train.brake_passive_nm

    def to_result(
        self,
        brake_nm: np.ndarray,
        brake_current_a: np.ndarray,
        tau_m: np.ndarray,
        *,
        status: str,
        pi_budget_met: bool,
        info: dict[str, Any],
        failure: str | None = None,
    ) -> AllocationResult:
        """The :class:`AllocationResult` of a solution of this problem (every optimal solver's).

        From the solver's variables to the result's arrays: the spring's torque,
        the paths' torques at the handwheel with their passive terms, the
        motor's electromagnetic torque τ_e = u/(N·κ) and current τ_e/K_t, and
        the rating checks (with the samples where the motor's bounds are empty).

        Parameters
        ----------
        brake_nm : ndarray
            The brake's own torque at the handwheel (s·m, or a held torque at
            standstill), without its path's passive terms, N·m (zeros without a brake).
        brake_current_a : ndarray
            Its coil current, A.
        tau_m : ndarray
            The motor's controllable torque at the handwheel u, N·m.
        status : str
            The solver's status.
        pi_budget_met : bool
            Whether the PI budget was met.
        info : dict
            Solver details.
        failure : str, optional
            Why the solver did not finish, one sentence (added to the violations).
        """
        design, trace, n = self.design, self.trace, self.n
        tau_s = (
            design.spring.torque_nm(trace.steer_angle_rad)
            if design.spring is not None
            else np.zeros(n)
        )
        tau_b = self._with_brake_passive(brake_nm) if self.has_brake else np.zeros(n)
        i_b = brake_current_a if self.has_brake else np.zeros(n)
        if design.motor is not None:
            tau_e = self.em_torque(tau_m)
            i_m = design.motor.current_a(tau_e)
            tau_m = self.motor_path_torque(tau_m)
        else:
            tau_e = i_m = np.zeros(n)
        violations = rating_violations(design, trace, tau_m, i_m, i_b, em_torque_nm=tau_e)
        if self.motor_bounds_empty.any():
            k = int(np.flatnonzero(self.motor_bounds_empty)[0])
            assert design.motor is not None, "only a motor has torque bounds"
            violations = violations + (
                f"motor {design.motor.id}: back-EMF at "
                f"{trace.steer_rate_rad_s[k]:.2f} rad/s (t = "
                f"{trace.time_s[k]:.2f} s) exceeds what its supply and "
                "peak torque allow",
            )
        if failure is not None:
            violations = violations + (failure,)
        return AllocationResult(
            design=design,
            trace=trace,
            strategy="optimal",
            spring_torque_nm=np.asarray(tau_s, float),
            brake_torque_nm=np.asarray(tau_b, float),
            motor_torque_nm=np.asarray(tau_m, float),
            brake_current_a=np.asarray(i_b, float),
            motor_current_a=np.asarray(i_m, float),
            status=status,
            feasible=not violations,
            violations=violations,
            pi_budget_met=bool(pi_budget_met),
            info=info,
        )

    # ------------------------------------------------------------- evaluation
    def brake_current(self, m: np.ndarray) -> np.ndarray:
        """Coil current G(m) for brake magnitudes m (N·m), A."""
        if not self.has_brake:
            return np.zeros_like(m)
        return _segment_current(self.seg_hi, self.seg_a, self.seg_sigma, m)

    def energy(self, m: np.ndarray, tau_m: np.ndarray) -> float:
        """Total electrical energy E, J."""
        i_b = self.brake_current(m)
        return float(np.dot(self.w, self.r_brake * i_b**2 + self.motor_alpha(tau_m) * tau_m**2))

    def pi(self, m: np.ndarray, tau_m: np.ndarray) -> float:
        """Performance index mean((e − s·m − τ_m)²), (N·m)²."""
        r = self.e - self.s * m - tau_m
        return float(np.mean(r * r))

    def total_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Per-sample interval [L, U] of the torque brake and motor can add together, N·m."""
        b_lo = np.where(self.s > 0, self.m_lo, -self.m_hi)
        b_hi = np.where(self.s > 0, self.m_hi, -self.m_lo)
        return b_lo + self.t_lo, b_hi + self.t_hi
