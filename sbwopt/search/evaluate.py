"""Evaluate designs on every problem of a study and aggregate (docs/allocation.md, docs/study.md).

Designs are evaluated in groups that share a spring and a brake, because much
of the work is the same for every motor of a group:

- heuristic: the spring's and brake's torques and the motor torque the rule
  asks for do not depend on the motor at all (:func:`passive_share`), so a
  group costs one pass over the samples plus, per motor, array operations
  over motors × samples: the scaling of one torque history by its K_t and R,
  its supply energy and its rating checks, with the sentences of
  :func:`~sbwopt.allocation.ratings.rating_violations` built from those
  arrays; per-problem metrics are kept as designs × problems × metrics
  arrays and aggregated at once (:func:`aggregate_metric_arrays`);
- optimal: the group's motors solved together on each problem, in chunks
  (:func:`~sbwopt.allocation.batched.allocate_optimal_group`: one array over
  motors × samples per pass of the fast path, and the metrics and rating
  checks of the solutions as arrays too, aggregated as the heuristic's
  are); a design that path leaves (a lossy stage, an RMS limit that binds
  within reach, a lagging brake, the supply energy as objective) is
  allocated on its own, its search on the PI multiplier started from the
  multiplier of the group's previous motor.

A motor or brake option of the design space may be a
:class:`~sbwopt.search.space.Drive` (the part behind a transmission).  The
vectorised heuristic covers them too: a brake behind a transmission changes
only the group's passive share, and a motor behind one (or with rotor
inertia) cancels its path's passive torque where it runs and scales by its
ratio and efficiency, as arrays over its motors × samples.  A design whose
brake lags (``allocation: {brake_lag: true}`` and a brake with a
``response_time_s``) is allocated on its own with
:func:`~sbwopt.allocation.allocate` (the heuristic under lag, or the lagged
convex program of :mod:`sbwopt.allocation.lag` for the optimal strategy).
A heuristic group is evaluated in chunks of motors, and ``progress`` hears of
each chunk as it finishes (of each design for the other paths).

A design whose allocation could not be computed is one record among the
others, never the end of the group: a solve IPOPT did not finish is the
design's status (``solver_failed:<word>``), and a design whose metrics are
not all finite numbers is ``non_finite``; either is not ``rated``.

A handwheel inertia J_hw (``allocation: {handwheel_inertia_kg_m2: ...}``)
moves the same J_hw·α out of the demand for every design, so a group
subtracts it from each problem's torque once
(:func:`~sbwopt.allocation.drivetrain.rendered_demand`) and allocates that
demand by either path; the result is that of
:func:`~sbwopt.allocation.allocate` with ``handwheel_inertia_kg_m2``.

An evaluation is a plain, picklable record, so groups can run in worker
processes or on a Dask cluster.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal, TypedDict

import numpy as np

from ..allocation import allocate, allocate_optimal, compiled
from ..allocation.batched import GroupRows, allocate_optimal_group
from ..allocation.drivetrain import design_backlash_deg, handwheel_accel_rad_s2, rendered_demand
from ..allocation.heuristic import heuristic_result, passive_share
from ..allocation.lag import allocate_lagged_optimal
from ..allocation.nlp import FAILED_PREFIX
from ..allocation.ratings import exceeds, motor_limits
from ..allocation.result import NON_FINITE
from ..allocation.supply_optimal import allocate_supply_optimal
from ..components import DIRECT
from ..design import Design
from ..errors import SolverError, UsageError
from ..metrics import MEAN_METRICS as _MEAN_METRICS
from ..metrics import (
    METRIC_NAMES,
    ON_CURRENT_A,
    aggregate_metrics,
    compute_metrics,
    supply_energy_j,
    trapezoid,
)
from ..metrics import RMS_METRICS as _RMS_METRICS
from ..metrics import SAME_METRICS as _SAME_METRICS
from ..trace import Trace
from .space import design_of, option_parts

__all__ = ["AllocationSpec", "DesignEvaluation", "evaluate_group", "aggregate_metric_arrays"]


@dataclass(frozen=True)
class AllocationSpec:
    """How a study allocates: ``heuristic`` or ``optimal`` with a PI budget and method.

    ``brake_lag``: whether a brake with a ``response_time_s`` lags its current
    (:func:`~sbwopt.allocation.allocate` with ``brake_lag=True``); such a
    design is allocated on its own, never by the vectorised heuristic.
    ``handwheel_inertia_kg_m2``: the SBW handwheel rim's inertia J_hw, kg·m²
    (the parts render τ_req − J_hw·α).  ``minimise``: what ``optimal``
    minimises, the copper energy or the supply energy (one convex program per
    design and problem, :mod:`sbwopt.allocation.supply_optimal`).
    """

    strategy: str = "heuristic"
    pi_max_nm2: float | None = None
    method: Literal["auto", "fast", "casadi"] = "auto"
    brake_lag: bool = False
    handwheel_inertia_kg_m2: float = 0.0
    minimise: Literal["energy_j", "supply_energy_j"] = "energy_j"
    #: the fast path's compiled loops (:mod:`sbwopt.allocation.compiled`) or numpy's
    compiled: bool = True


@dataclass(frozen=True)
class DesignEvaluation:
    """One design evaluated on every problem: aggregated metrics and how it went.

    Attributes
    ----------
    index : int
        Position of the design in the design space.
    design_id, spring_id, brake_id, motor_id : str
        Ids ("" where a part is absent).
    transmission_id : str
        Id of the motor's transmission (``"direct"`` for a direct drive, ""
        without a motor).
    transmission_ratio : float
        Its ratio N (1 for a direct drive, NaN without a motor).
    spring_rate_nm_per_rad : float
        Spring rate (0 without a spring).
    metrics : dict
        Aggregated metrics (docs/allocation.md), ``{name: float}``.
    rated : bool
        Every part within its ratings on every problem.
    pi_budget_met : bool or None
        Optimal strategy: the budget met on every problem (None for the heuristic).
    statuses : tuple of str
        The allocation status per problem.
    violations : tuple of str
        Broken ratings, ``"<problem>: <sentence>"``.
    """

    index: int
    design_id: str
    spring_id: str
    brake_id: str
    motor_id: str
    transmission_id: str
    transmission_ratio: float
    spring_rate_nm_per_rad: float
    metrics: dict[str, float]
    rated: bool
    pi_budget_met: bool | None
    statuses: tuple[str, ...]
    violations: tuple[str, ...]

    def to_row(self) -> dict[str, Any]:
        """The row of ``designs.csv`` (without the study-level ``feasible``/``pareto``)."""
        row: dict[str, Any] = {
            "design_index": self.index,
            "design_id": self.design_id,
            "spring_id": self.spring_id,
            "brake_id": self.brake_id,
            "motor_id": self.motor_id,
            "transmission_id": self.transmission_id,
            "transmission_ratio": self.transmission_ratio,
            "spring_rate_nm_per_rad": self.spring_rate_nm_per_rad,
        }
        row.update({k: self.metrics[k] for k in METRIC_NAMES})
        row["rated"] = self.rated
        row["pi_budget_met"] = self.pi_budget_met
        row["status"] = ";".join(sorted(set(self.statuses)))
        row["violations"] = " | ".join(self.violations)
        return row


def _finite(metrics) -> bool:
    """Whether every value of a Metrics (or a ``{name: float}`` dict) is a finite number."""
    d = metrics if isinstance(metrics, dict) else metrics.to_dict()
    return bool(np.isfinite(np.fromiter(d.values(), float, len(d))).all())


class _Ids(TypedDict):
    """The id fields of a :class:`DesignEvaluation`."""

    design_id: str
    spring_id: str
    brake_id: str
    motor_id: str
    transmission_id: str
    transmission_ratio: float
    spring_rate_nm_per_rad: float


def _ids(design: Design) -> _Ids:
    """The id fields of a :class:`DesignEvaluation` ("" where a part is absent)."""
    return _Ids(
        design_id=design.design_id,
        spring_id=design.spring.id if design.spring is not None else "",
        brake_id=design.brake.id if design.brake is not None else "",
        motor_id=design.motor.id if design.motor is not None else "",
        transmission_id=design.transmission_id,
        transmission_ratio=design.transmission_ratio,
        spring_rate_nm_per_rad=design.spring_rate_nm_per_rad,
    )


def _record(index: int, design: Design, results, weights) -> DesignEvaluation:
    agg = aggregate_metrics([r.metrics for r in results], weights).to_dict()
    met = None
    if results and results[0].pi_budget_met is not None:
        met = all(bool(r.pi_budget_met) for r in results)
    statuses = tuple(r.status for r in results)
    violations = tuple(f"{r.trace.name}: {v}" for r in results for v in r.violations)
    rated = all(r.feasible for r in results)
    return _evaluation(index, design, agg, met, statuses, violations, rated)


def _evaluation(
    index: int,
    design: Design,
    agg: dict[str, float],
    met: bool | None,
    statuses: tuple[str, ...],
    violations: tuple[str, ...],
    rated: bool,
) -> DesignEvaluation:
    """The record of aggregated metrics; one not all finite is ``non_finite``, not rated."""
    if not _finite(agg):
        rated = False
        if met is not None:
            met = False
        if NON_FINITE not in statuses:
            statuses = statuses + (NON_FINITE,)
    return DesignEvaluation(
        index=index,
        **_ids(design),
        metrics=agg,
        rated=rated,
        pi_budget_met=met,
        statuses=statuses,
        violations=violations,
    )


def _failed_record(
    index: int, design: Design, trace: Trace, exc: SolverError, n_traces: int
) -> DesignEvaluation:
    """The record of a design whose allocation raised: metrics NaN, cost and mass its own."""
    metrics = {k: float("nan") for k in METRIC_NAMES}
    metrics.update(
        cost_usd=float(design.cost_usd),
        mass_kg=float(design.mass_kg),
        backlash_deg=design_backlash_deg(design),
    )
    word = exc.status or "error"
    status = word if word.startswith(FAILED_PREFIX) else FAILED_PREFIX + word
    return DesignEvaluation(
        index=index,
        **_ids(design),
        metrics=metrics,
        rated=False,
        pi_budget_met=False,
        statuses=(status,) * n_traces,
        violations=(f"{trace.name}: {exc.what}",),
    )


def _lagged(brake, spec: AllocationSpec) -> bool:
    """Whether the group's brake option lags its current under the study's allocation."""
    part, _ = option_parts(brake)
    return spec.brake_lag and part is not None and part.response_time_s is not None


#: column of each metric in the per-design arrays (the order of METRIC_NAMES)
_COL = {name: j for j, name in enumerate(METRIC_NAMES)}
_MEAN_COLS = [_COL[k] for k in METRIC_NAMES if k in _MEAN_METRICS]
_RMS_COLS = [_COL[k] for k in METRIC_NAMES if k in _RMS_METRICS]
_SAME_COLS = [_COL[k] for k in METRIC_NAMES if k in _SAME_METRICS]
_MAX_COLS = [
    _COL[k]
    for k in METRIC_NAMES
    if k not in _MEAN_METRICS and k not in _RMS_METRICS and k not in _SAME_METRICS
]
#: samples (designs × problem samples) one chunk of a heuristic group covers at most
_CHUNK_SAMPLES = 1_000_000
#: designs one chunk of a heuristic group covers at least
_CHUNK_MIN = 16
#: designs of an optimal group allocated together per problem (allocate_optimal_group)
_OPTIMAL_CHUNK = 64


def aggregate_metric_arrays(values: np.ndarray, weights: Sequence[float]) -> np.ndarray:
    """:func:`~sbwopt.metrics.aggregate_metrics` for many designs at once.

    Parameters
    ----------
    values : ndarray
        Per-trace metrics, shape (designs, traces, metrics), the metrics in
        the order of :data:`~sbwopt.metrics.METRIC_NAMES` (units as there).
    weights : sequence of float
        Non-negative, finite per-trace weights with a positive sum.

    Returns
    -------
    ndarray
        Aggregated metrics, shape (designs, metrics): weighted means of the
        energies, ``pi_nm2`` and ``*_on_pct`` (zero-weight traces left out),
        the weighted root-mean-square of ``rms_motor_torque_nm`` (scaled by its
        largest value), the first trace's cost, mass and backlash, and maxima of
        the peaks.  A non-finite input gives a non-finite aggregate.
    """
    v = np.asarray(values, float)
    w = np.asarray(weights, float)
    if v.ndim != 3 or w.shape != (v.shape[1],) or w.size == 0:
        raise ValueError(f"weights must be {v.shape[1]} numbers, one per trace")
    if np.any(w < 0) or not np.isfinite(w).all() or w.max() <= 0:
        raise ValueError(f"weights must be {len(w)} non-negative numbers with a positive sum")
    w = w / w.max()
    w = w / w.sum()
    keep = w > 0
    wk = w[keep]
    out = np.empty((v.shape[0], v.shape[2]))
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        out[:, _MEAN_COLS] = np.einsum("kti,t->ki", v[:, keep][:, :, _MEAN_COLS], wk)
        for c in _RMS_COLS:
            vals = v[:, :, c]
            top = np.max(np.abs(vals), axis=1)
            scaled = np.isfinite(top) & (top > 0)
            safe = np.where(scaled, top, 1.0)
            sq = np.where(scaled[:, None], (vals / safe[:, None]) ** 2, vals**2)
            root = np.sqrt(sq[:, keep] @ wk)
            out[:, c] = np.where(scaled, top * root, root)
        out[:, _SAME_COLS] = v[:, 0, _SAME_COLS]
        out[:, _MAX_COLS] = np.max(v[:, :, _MAX_COLS], axis=1)
    return out


def _chunk_size(n_designs: int, n_samples: int) -> int:
    """Designs per chunk of a heuristic group: about :data:`_CHUNK_SAMPLES` samples each."""
    return max(_CHUNK_MIN, _CHUNK_SAMPLES // max(n_samples, 1), 1)


def _trapezoid_rows(y: np.ndarray, dt_s: float) -> np.ndarray:
    """Trapezoidal integral of each row of ``y`` (samples on the last axis), step ``dt_s``."""
    if y.shape[-1] < 2:
        return np.zeros(y.shape[:-1])
    return np.asarray(dt_s * (y.sum(axis=-1) - 0.5 * (y[..., 0] + y[..., -1])))


def _metric_row(m) -> np.ndarray:
    """A Metrics as an array in the order of METRIC_NAMES."""
    return np.fromiter((m[k] for k in METRIC_NAMES), float, len(METRIC_NAMES))


class _Motors:
    """The catalogue values of a chunk of motor options as arrays (one entry per motor)."""

    def __init__(self, options: Sequence):
        parts = [option_parts(o) for o in options]
        motors = [p for p, _ in parts]
        stages = [t if t is not None else DIRECT for _, t in parts]
        self.motors = motors
        self.stages = stages
        self.kt = np.array([m.torque_constant_nm_per_a for m in motors], float)
        self.res = np.array([m.resistance_ohm for m in motors], float)
        self.peak, self.cont, self.volt = motor_limits(motors)
        self.ke = np.array([m.back_emf_constant or 0.0 for m in motors], float)
        self.ke_supply = np.array([m.emf_constant_v_s_per_rad for m in motors], float)
        self.eta_drive = np.array([m.drive_efficiency for m in motors], float)
        self.standby = np.array([m.standby_power_w for m in motors], float)
        self.ratio = np.array([t.ratio for t in stages], float)
        self.eta = np.array([t.efficiency for t in stages], float)
        self.inertia = np.array(
            [
                float(t.reflected_inertia_kg_m2(m.rotor_inertia_kg_m2 or 0.0))
                for m, t in zip(motors, stages, strict=True)
            ],
            float,
        )
        self.friction = np.array([t.friction_nm for t in stages], float)
        self.top = np.array(
            [
                t.max_output_torque_nm if t.max_output_torque_nm is not None else np.inf
                for t in stages
            ],
            float,
        )
        self.top_rms = np.array(
            [
                t.continuous_output_torque_nm
                if t.continuous_output_torque_nm is not None
                else np.inf
                for t in stages
            ],
            float,
        )

    def take(self, sel: np.ndarray) -> dict[str, np.ndarray]:
        """The arrays of the motors ``sel`` (an index array)."""
        names = (
            "kt res peak cont volt ke ke_supply eta_drive standby ratio eta inertia friction "
            "top top_rms"
        ).split()
        return {k: getattr(self, k)[sel] for k in names}


class _Problem:
    """What a heuristic group shares on one problem: the passive share and its metrics."""

    def __init__(self, base: Design, brake, trace: Trace):
        self.trace = trace
        self.share = sh = passive_share(base, trace)
        n = trace.n
        zeros = np.zeros(n)
        r_brake = brake.coil_resistance_ohm if brake is not None else 0.0
        eta_b = float(brake.drive_efficiency) if brake is not None else 1.0
        standby_b = float(brake.standby_power_w) if brake is not None else 0.0

        def metrics(motor_torque_nm: np.ndarray):
            return compute_metrics(
                trace.torque_nm,
                sh.spring_torque_nm,
                sh.brake_torque_nm,
                motor_torque_nm,
                sh.brake_current_a,
                zeros,
                trace.dt_s,
                brake_resistance_ohm=r_brake,
                brake_drive_efficiency=eta_b,
                brake_standby_power_w=standby_b,
            )

        self.without = metrics(zeros)  # the design without a motor
        # every direct motor renders the same torque r: its metrics but the motor's own
        self.with_r = metrics(sh.motor_torque_nm)
        self.without_row = _metric_row(self.without)
        self.with_row = _metric_row(self.with_r)
        r = np.asarray(sh.motor_torque_nm, float)
        self.r = r
        self.r2 = trapezoid(r * r, trace.dt_s)
        self.abs_sorted = np.sort(np.abs(r))
        self.omega = np.asarray(trace.steer_rate_rad_s, float)
        self.on = sh.motor_on if sh.motor_on is not None else np.ones(n, bool)
        self.sb = sh.spring_torque_nm + sh.brake_torque_nm
        #: trapezoid weights (½ at both ends), so that ∫y dt = dt·(y @ weights)
        self.trapezoid_weights = np.ones(n) if n >= 2 else np.zeros(n)
        if n >= 2:
            self.trapezoid_weights[[0, -1]] = 0.5
        self.duration_s = trace.dt_s * max(n - 1, 0)
        self._accel: np.ndarray | None = None
        self.brake_violation: str | None = None
        if brake is not None and sh.brake_current_a.size:
            imax = float(np.max(np.abs(sh.brake_current_a)))
            if exceeds(imax, brake.max_current_a):
                self.brake_violation = (
                    f"brake {brake.id}: current {imax:.3f} A exceeds its "
                    f"{brake.max_current_a:g} A maximum"
                )

    @property
    def accel(self) -> np.ndarray:
        """The handwheel's acceleration α, rad/s² (computed once)."""
        if self._accel is None:
            self._accel = handwheel_accel_rad_s2(self.trace)
        return self._accel


class _Group:
    """The heuristic for the designs of one spring and brake option, vectorised over motors.

    The spring's and brake's shares and the motor torque r the rule asks for are
    computed once per problem (:class:`_Problem`).  A direct motor j without
    rotor inertia only scales r: i = r/K_t,j, copper energy R_j/K_t,j²·∫r², and
    its peak and RMS torque are those of r.  A motor behind a transmission (or
    with rotor inertia) also cancels its path's passive torque
    p_M = J·α + F·sgn(ω) where it runs and makes τ_e = u/(N·κ): arrays over
    motors × samples.  The rating checks (peak, RMS, voltage, the stage's output
    limits, the brake's current) give the same sentences as
    :func:`~sbwopt.allocation.ratings.rating_violations`.  A design with a
    metric that is not a finite number is redone on its own
    (:func:`heuristic_result`) for its status and message.
    """

    def __init__(self, spring, brake, pairs, traces, weights):
        self.spring, self.brake_option = spring, brake
        self.brake, _ = option_parts(brake)
        base = (
            design_of(spring, brake, pairs[0][1])
            if spring is None and brake is None
            else design_of(spring, brake, None)
        )
        self.problems = [_Problem(base, self.brake, tr) for tr in traces]
        self.traces = traces
        self.weights = weights

    def evaluate(self, pairs) -> list[DesignEvaluation]:
        """The evaluations of ``pairs`` (index, motor option), in their order."""
        k, n_tr = len(pairs), len(self.problems)
        designs = [design_of(self.spring, self.brake_option, m) for _, m in pairs]
        values = np.empty((k, n_tr, len(METRIC_NAMES)))
        violations: list[list[str]] = [[] for _ in range(k)]
        has_motor = np.array([m is not None for _, m in pairs], bool)
        motor_rows = np.flatnonzero(has_motor)
        mot = _Motors([pairs[j][1] for j in motor_rows])
        plain = (
            (mot.ratio == 1.0)
            & (mot.eta == 1.0)
            & (mot.inertia == 0.0)
            & (mot.friction == 0.0)
            & np.isinf(mot.top)
            & np.isinf(mot.top_rms)
        )
        direct, geared = np.flatnonzero(plain), np.flatnonzero(~plain)
        for t, pb in enumerate(self.problems):
            values[~has_motor, t] = pb.without_row
            messages: list[list[str]] = [[] for _ in motor_rows]
            if direct.size:
                values[motor_rows[direct], t] = self._direct(pb, mot, direct, messages)
            if geared.size:
                values[motor_rows[geared], t] = self._geared(pb, mot, geared, messages)
            # per problem: the motor's sentences, then the brake's (rating_violations' order)
            for row, text in zip(motor_rows.tolist(), messages, strict=True):
                violations[row].extend(f"{pb.trace.name}: {v}" for v in text)
            if pb.brake_violation is not None:
                for sentences in violations:
                    sentences.append(f"{pb.trace.name}: {pb.brake_violation}")
        for j, design in enumerate(designs):
            values[j, :, _COL["cost_usd"]] = design.cost_usd
            values[j, :, _COL["mass_kg"]] = design.mass_kg
            values[j, :, _COL["backlash_deg"]] = design_backlash_deg(design)
        finite = np.asarray(np.isfinite(values).all(axis=(1, 2)), bool).tolist()
        agg = aggregate_metric_arrays(values, self.weights).tolist()
        statuses = ("ok",) * n_tr
        out: list[DesignEvaluation] = []
        for j, ((idx, _), design) in enumerate(zip(pairs, designs, strict=True)):
            if not finite[j]:  # the rare overflow: its status and messages, one by one
                results = [heuristic_result(design, pb.trace, pb.share) for pb in self.problems]
                out.append(_record(idx, design, results, self.weights))
                continue
            out.append(
                DesignEvaluation(
                    index=idx,
                    **_ids(design),
                    metrics=dict(zip(METRIC_NAMES, agg[j], strict=True)),
                    rated=not violations[j],
                    pi_budget_met=None,
                    statuses=statuses,
                    violations=tuple(violations[j]),
                )
            )
        return out

    @staticmethod
    def _motor_messages(pb, mot, sel, messages, peak, k_peak, rms, vmax, out=None) -> None:
        """Append the sentences of :func:`rating_violations` for the motors ``sel``."""
        bad_peak = exceeds(peak, mot.peak[sel])
        bad_rms = exceeds(rms, mot.cont[sel])
        bad_volt = exceeds(vmax, mot.volt[sel])
        bad = bad_peak | bad_rms | bad_volt
        if out is not None:
            out_peak, k_out, out_rms = out
            bad_top = exceeds(out_peak, mot.top[sel])
            bad_top_rms = exceeds(out_rms, mot.top_rms[sel])
            bad = bad | bad_top | bad_top_rms
        time_s = pb.trace.time_s
        peak_q = np.broadcast_to(peak, bad.shape)
        k_peak_q = np.broadcast_to(k_peak, bad.shape)
        rms_q = np.broadcast_to(rms, bad.shape)
        for q in np.flatnonzero(bad):
            j = int(sel[q])
            m, text = mot.motors[j], messages[j]
            if bad_peak[q]:
                text.append(
                    f"motor {m.id}: peak torque {float(peak_q[q]):.3f} N·m at t = "
                    f"{time_s[int(k_peak_q[q])]:.2f} s exceeds its {m.peak_torque_nm:g} N·m rating"
                )
            if bad_rms[q]:
                text.append(
                    f"motor {m.id}: RMS torque {float(rms_q[q]):.3f} N·m exceeds its continuous "
                    f"{m.continuous_torque_nm:g} N·m rating"
                )
            if bad_volt[q]:
                text.append(
                    f"motor {m.id}: terminal voltage {float(vmax[q]):.2f} V exceeds its "
                    f"{m.voltage_v:g} V supply"
                )
            if out is not None:
                stage = mot.stages[j]
                if bad_top[q]:
                    text.append(
                        f"transmission {stage.id}: output torque {float(out_peak[q]):.3f} N·m "
                        f"at t = {time_s[int(k_out[q])]:.2f} s exceeds its "
                        f"{stage.max_output_torque_nm:g} N·m maximum"
                    )
                if bad_top_rms[q]:
                    text.append(
                        f"transmission {stage.id}: RMS output torque {float(out_rms[q]):.3f} "
                        f"N·m exceeds its continuous {stage.continuous_output_torque_nm:g} "
                        "N·m rating"
                    )

    @np.errstate(over="ignore", invalid="ignore", divide="ignore")  # callers check finiteness
    def _direct(self, pb: _Problem, mot: _Motors, sel: np.ndarray, messages) -> np.ndarray:
        """Per-trace metrics of direct motors without rotor inertia: all scale r."""
        a = mot.take(sel)
        kt, res = a["kt"], a["res"]
        tr, r = pb.trace, pb.r
        n = tr.n
        on = 100.0 * (n - np.searchsorted(pb.abs_sorted, ON_CURRENT_A * kt, side="right")) / n
        e_m = res / kt**2 * pb.r2
        r_peak = float(np.max(np.abs(r))) if r.size else 0.0
        rms = float(np.sqrt(np.mean(r * r)))
        # v = R·i − K_e·ω with i = r/K_t, motors × samples, in two buffers: its largest |v|
        # is the terminal voltage, and i·v = (R·i² − K_e·ω·i) the drive's power
        # (supply_energy_j: the same K_e, the catalogue's or K_t; where the voltage is
        # rated the check's K_e is that one too, elsewhere no limit can be broken)
        v = np.multiply.outer(res / kt, r)
        buf = np.multiply.outer(a["ke_supply"], pb.omega)
        np.subtract(v, buf, out=v)
        np.abs(v, out=buf)
        vmax = np.max(buf, axis=1) if n else np.zeros(len(sel))
        np.multiply(v, r[None, :], out=buf)  # K_t·i·v
        np.maximum(buf, 0.0, out=buf)
        supply = (
            tr.dt_s * (buf @ pb.trapezoid_weights) / kt / a["eta_drive"]
            + a["standby"] * pb.duration_s
        )
        if r.size:
            k_peak = int(np.argmax(np.abs(r)))
            self._motor_messages(pb, mot, sel, messages, r_peak, k_peak, rms, vmax)
        rows = np.repeat(pb.with_row[None, :], len(sel), axis=0)
        w = pb.with_r
        rows[:, _COL["motor_energy_j"]] = e_m
        rows[:, _COL["energy_j"]] = e_m + w.brake_energy_j
        rows[:, _COL["supply_energy_j"]] = supply + w.supply_energy_j
        rows[:, _COL["peak_motor_torque_nm"]] = r_peak
        rows[:, _COL["peak_motor_current_a"]] = r_peak / kt
        rows[:, _COL["peak_motor_power_w"]] = res * (r_peak / kt) ** 2
        rows[:, _COL["rms_motor_torque_nm"]] = rms
        rows[:, _COL["motor_on_pct"]] = on
        return rows

    @np.errstate(over="ignore", invalid="ignore", divide="ignore")
    def _geared(self, pb: _Problem, mot: _Motors, sel: np.ndarray, messages) -> np.ndarray:
        """Per-trace metrics of motors behind a transmission or with rotor inertia.

        Where the rule runs the motor it makes u = r − p_M so that its path renders
        r; elsewhere u = 0 and the path still renders p_M; τ_e = u/(N·κ) and
        i = τ_e/K_t, all arrays over motors × samples.
        """
        a = mot.take(sel)
        tr, omega = pb.trace, pb.omega
        n = tr.n
        kt, res, ratio = a["kt"][:, None], a["res"][:, None], a["ratio"][:, None]
        passive = np.zeros((len(sel), n))
        if (a["inertia"] > 0.0).any():
            passive = passive + a["inertia"][:, None] * pb.accel[None, :]
        if (a["friction"] > 0.0).any():
            passive = passive + a["friction"][:, None] * np.sign(omega)[None, :]
        with np.errstate(over="ignore", invalid="ignore"):
            u = np.where(pb.on[None, :], pb.r[None, :] - passive, 0.0)
            absorbs = np.sign(u) * np.sign(omega)[None, :] >= 0.0
            eta = a["eta"][:, None]
            kappa = np.where(absorbs, 1.0 / eta, eta)
            tau_e = u / (ratio * kappa)
            tau_m = u + passive
            current = tau_e / kt
            speed = ratio * omega[None, :]
            peak_e = np.max(np.abs(tau_e), axis=1)
            k_peak = np.argmax(np.abs(tau_e), axis=1)
            rms_e = np.sqrt(np.mean(tau_e * tau_e, axis=1))
            vmax = np.max(np.abs(res * current - a["ke"][:, None] * speed), axis=1)
            abs_m = np.abs(tau_m)
            out_peak = np.max(abs_m, axis=1)
            k_out = np.argmax(abs_m, axis=1)
            out_rms = np.sqrt(np.mean(tau_m * tau_m, axis=1))
            self._motor_messages(
                pb,
                mot,
                sel,
                messages,
                peak_e,
                k_peak,
                rms_e,
                vmax,
                out=(out_peak, k_out, out_rms),
            )
            err = np.asarray(tr.torque_nm)[None, :] - (pb.sb[None, :] + tau_m)
            p_m = res * current**2
            e_m = _trapezoid_rows(p_m, tr.dt_s)
            supply = supply_energy_j(
                current,
                a["res"],
                tr.dt_s,
                back_emf_v_s_per_rad=a["ke_supply"],
                speed_rad_s=speed,
                drive_efficiency=a["eta_drive"],
                standby_power_w=a["standby"],
            )
            w = pb.without
            rows = np.repeat(pb.without_row[None, :], len(sel), axis=0)
            rows[:, _COL["pi_nm2"]] = np.mean(err**2, axis=1)
            rows[:, _COL["motor_energy_j"]] = e_m
            rows[:, _COL["energy_j"]] = e_m + w.brake_energy_j
            rows[:, _COL["supply_energy_j"]] = supply + w.supply_energy_j
            rows[:, _COL["peak_motor_torque_nm"]] = out_peak
            rows[:, _COL["peak_sbw_torque_nm"]] = np.max(np.abs(pb.sb[None, :] + tau_m), axis=1)
            rows[:, _COL["peak_motor_current_a"]] = np.max(np.abs(current), axis=1)
            rows[:, _COL["peak_motor_power_w"]] = np.max(p_m, axis=1)
            rows[:, _COL["rms_motor_torque_nm"]] = out_rms
            rows[:, _COL["motor_on_pct"]] = (
                100.0 * np.count_nonzero(np.abs(current) > ON_CURRENT_A, axis=1) / max(n, 1)
            )
        return rows


def _heuristic_group(
    spring, brake, pairs, traces, weights, brake_lag: bool = False, progress=None
) -> list[DesignEvaluation]:
    """The heuristic for every design of a group, in the order of ``pairs``.

    Without brake lag every design is vectorised (:class:`_Group`), in chunks
    of motors, and ``progress`` (a callable taking a number of designs) hears
    of each chunk as it finishes; a lagging brake (``brake_lag``) is allocated
    design by design with :func:`~sbwopt.allocation.allocate`.
    """
    out: list[DesignEvaluation] = []
    if brake_lag:
        for idx, motor in pairs:
            design = design_of(spring, brake, motor)
            results = [allocate(design, tr, "heuristic", brake_lag=True) for tr in traces]
            out.append(_record(idx, design, results, weights))
            if progress is not None:
                progress(1)
        return out
    group = _Group(spring, brake, pairs, traces, weights)
    size = _chunk_size(len(pairs), sum(tr.n for tr in traces))
    for start in range(0, len(pairs), size):
        chunk = pairs[start : start + size]
        out.extend(group.evaluate(chunk))
        if progress is not None:
            progress(len(chunk))
    return out


def evaluate_group(
    spring,
    brake,
    motors: Sequence,
    indices: Sequence[int],
    traces: Sequence[Trace],
    weights: Sequence[float],
    spec: AllocationSpec,
    progress: Callable[[int], None] | None = None,
) -> list[DesignEvaluation]:
    """Evaluate every design (spring, brake, motor) for ``motor`` in ``motors``.

    Parameters
    ----------
    spring : Spring or None
        The spring the group shares.
    brake : MRBrake, Drive or None
        The brake option the group shares (a :class:`~sbwopt.search.space.Drive`:
        the brake behind a transmission).
    motors : sequence of Motor, Drive or None
        One design per entry (None: no motor; a Drive: the motor behind a
        transmission).
    indices : sequence of int
        Design-space index of each design.
    traces, weights : sequences
        The study's problems and their weights.
    spec : AllocationSpec
        The allocation strategy (and the handwheel inertia, subtracted from
        every problem's demand once for the whole group).
    progress : callable, optional
        Called with a number of designs as they finish (a chunk of motors of
        the vectorised heuristic, else one design), so a long group reports
        progress before it ends; the counts add up to the designs returned.

    Returns
    -------
    list of DesignEvaluation
        In the order of ``motors``; the empty design is skipped.
    """
    out: list[DesignEvaluation] = []
    pairs = [
        (i, m)
        for i, m in zip(indices, motors, strict=True)
        if not (spring is None and brake is None and m is None)
    ]
    if not pairs:
        return out
    # the parts render τ_req − J_hw·α whatever the design: shift the demand once
    traces = [rendered_demand(tr, spec.handwheel_inertia_kg_m2) for tr in traces]
    lagged = _lagged(brake, spec)
    if spec.strategy == "heuristic":
        return _heuristic_group(
            spring, brake, pairs, traces, weights, brake_lag=lagged, progress=progress
        )
    budget = spec.pi_max_nm2
    if budget is None:
        raise UsageError(
            "the optimal strategy needs a PI budget, got none",
            "pi_max_nm2",
            "give a budget in (N·m)², e.g. 1e-3",
        )
    designs = [design_of(spring, brake, motor) for _, motor in pairs]
    with compiled.using(spec.compiled):
        return _optimal_group(pairs, designs, traces, weights, spec, budget, lagged, progress)


class _Rows:
    """One design's per-problem metrics, statuses and sentences, gathered problem by problem."""

    def __init__(self, n_problems: int):
        self.values = np.empty((n_problems, len(METRIC_NAMES)))
        self.statuses: list[str] = []
        self.met: list[bool | None] = []
        self.violations: list[str] = []
        self.rated = True


def _optimal_group(
    pairs, designs, traces, weights, spec: AllocationSpec, budget: float, lagged: bool, progress
) -> list[DesignEvaluation]:
    """The optimal strategy for the designs of a group, in the order of ``pairs``.

    The copper-energy fast path solves a chunk of designs on each problem at
    once (:func:`~sbwopt.allocation.batched.allocate_optimal_group` with
    ``as_rows``), which gives their per-problem metrics as arrays; a design
    it leaves on a problem is allocated on its own, started from the
    multiplier of the group's previous design.  The designs with at least
    one batched problem are aggregated together, per chunk
    (:func:`aggregate_metric_arrays`); the others from their results
    (:func:`_record`).  ``progress`` hears of each design as its record is
    made: at once for one allocated on its own or failed, at the end of its
    chunk for the aggregated ones.
    """
    n_tr = len(traces)
    hints: list[float | None] = [None] * n_tr
    together = not lagged and spec.minimise == "energy_j"
    out: list[DesignEvaluation] = []
    for start in range(0, len(pairs), _OPTIMAL_CHUNK):
        chunk = range(start, min(start + _OPTIMAL_CHUNK, len(pairs)))
        batched = [
            GroupRows.of(
                allocate_optimal_group(
                    [designs[k] for k in chunk],
                    tr,
                    budget,
                    method=spec.method,
                    mu_hint=hints[j],
                    as_rows=True,
                )
            )
            if together
            else None
            for j, tr in enumerate(traces)
        ]
        records: list[DesignEvaluation | None] = [None] * len(chunk)
        gathered: list[tuple[int, _Rows]] = []
        for c, k in enumerate(chunk):
            idx, design = pairs[k][0], designs[k]
            rows, results, record = _Rows(n_tr), [], None
            for j, tr in enumerate(traces):
                g = batched[j]
                mu: float | None
                if g is not None and g.covered[c]:
                    rows.values[j] = g.values[c]
                    rows.statuses.append(str(g.status[c]))
                    rows.met.append(bool(g.pi_budget_met[c]))
                    rows.violations.extend(f"{tr.name}: {v}" for v in g.violations[c])
                    rows.rated &= bool(g.feasible[c])
                    mu = float(g.multiplier[c])
                else:  # a design the batched path leaves to itself
                    try:
                        if spec.minimise == "supply_energy_j":
                            r = allocate_supply_optimal(design, tr, budget, brake_lag=lagged)
                        elif lagged:
                            r = allocate_lagged_optimal(design, tr, budget)
                        else:
                            r = allocate_optimal(
                                design, tr, budget, method=spec.method, mu_hint=hints[j]
                            )
                    except SolverError as exc:  # this design's failure, not the group's
                        record = _failed_record(idx, design, tr, exc, n_tr)
                        break
                    rows.values[j] = _metric_row(r.metrics)
                    rows.statuses.append(r.status)
                    rows.met.append(r.pi_budget_met)
                    rows.violations.extend(f"{tr.name}: {v}" for v in r.violations)
                    rows.rated &= bool(r.feasible)
                    results.append(r)
                    mu = r.info.get("pi_multiplier")
                if mu is not None and np.isfinite(mu) and mu > 0:
                    hints[j] = mu
            if record is None and len(results) == n_tr:  # every problem on its own
                record = _record(idx, design, results, weights)
            if record is not None:
                records[c] = record
                if progress is not None:
                    progress(1)
            else:
                gathered.append((c, rows))
        if gathered:
            values = np.stack([rows.values for _, rows in gathered])
            agg = aggregate_metric_arrays(values, weights).tolist()
            for (c, rows), row in zip(gathered, agg, strict=True):
                k = chunk[c]
                met = None if rows.met[0] is None else all(bool(v) for v in rows.met)
                records[c] = _evaluation(
                    pairs[k][0],
                    designs[k],
                    dict(zip(METRIC_NAMES, row, strict=True)),
                    met,
                    tuple(rows.statuses),
                    tuple(rows.violations),
                    rows.rated,
                )
                if progress is not None:
                    progress(1)
        out.extend(r for r in records if r is not None)
    return out
