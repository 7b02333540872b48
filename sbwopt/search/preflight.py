"""What a search is in for, known before any evaluation: size, time, and designs ruled out.

:func:`preflight` counts the designs of a study by kind, estimates the time of
the search from a quick timing of a few designs on one problem, and finds the
designs that provably cannot meet a ``pi_nm2`` maximum of the study's
constraints (or the optimal allocation's PI budget) from the parts alone.

The bound
---------
Per sample, the demand the spring and the drivetrain's passive terms leave is
e = τ_req − k·θ − p_M − p_B (docs/drivetrain.md).  A brake adds s·m at the
handwheel with s = sign(ω) while the wheel turns and m between its (scaled)
drag and its (scaled) largest torque, and any sign with m in [0, T_b] at
standstill; the residual of the best brake torque per sample is

    r*_i = e_i − s_i·clip(s_i·e_i, m_lo,i, T_b)

the least |e_i − τ_b,i| there is.  Whatever the allocation, the error is
r − u with |r_i| ≥ |r*_i| and u = N·κ·τ_e the motor's torque at the handwheel
(κ ≤ 1/η), so a motor that holds its continuous rating RMS(τ_e) ≤ c on a trace
has RMS(u) ≤ N·c/η and, by the triangle inequality,

    PI ≥ max(0, ‖r*‖ − N·c/η)²        (‖·‖ the RMS over the trace)

on that trace (without a motor, c = 0; a motor with no continuous rating gets
no bound).  A design is *ruled out* when the weighted mean of this bound over
the study's problems exceeds the ``pi_nm2`` maximum: it is infeasible whatever
the allocation, since a feasible design holds every rating on every problem.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..allocation.drivetrain import drivetrain, handwheel_accel_rad_s2
from ..allocation.problem import brake_signs, brake_table, part_demand_nm
from ..allocation.ratings import RATING_RTOL
from ..design import Design
from ..trace import Trace
from .progress import format_duration
from .space import DesignSpace, design_of, option_parts

__all__ = [
    "Preflight",
    "PIBound",
    "preflight",
    "passive_residual_nm",
    "pi_lower_bound",
    "BOUND_RTOL",
    "RULED_OUT",
    "RuledOut",
    "ruled_out",
    "study_pi_bound",
    "TIMED_DESIGNS",
]

#: a design is ruled out only when its bound exceeds the limit by more than this share, so
#: that rounding in an evaluated PI can never contradict the bound
BOUND_RTOL = 1e-6
#: designs timed on one problem for the estimate, at most: one spring and brake's motors
#: are evaluated together, so the time per design falls with their number
TIMED_DESIGNS = 32
#: seconds local worker processes take to start (spawned, importing numpy and sbwopt)
_WORKER_START_S = 0.5
#: designs × problems above which the bound is not computed (memory: 8 bytes each)
_BOUND_LIMIT = 20_000_000


def passive_residual_nm(design: Design, trace: Trace) -> np.ndarray:
    """r*: per sample, the least demand error the spring, the brake and the passive terms leave.

    Parameters
    ----------
    design : Design
        The parts and their transmissions (the motor counts only through its
        path's passive terms: reflected inertia and transmission friction).
    trace : Trace
        The demand.

    Returns
    -------
    ndarray
        r*_i, N·m, per sample (module docstring).
    """
    train = drivetrain(design, trace)
    e = part_demand_nm(design, trace, train)
    if design.brake is None:
        return e
    tq, _ = brake_table(design.brake)
    lo, hi = float(tq[0]) * train.brake_scale, float(tq[-1]) * train.brake_scale
    return _brake_residual(e, train.omega, lo, hi)


def _brake_residual(e: np.ndarray, omega: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """e − s·clip(s·e, m_lo, hi), along the last axis; ``e`` may carry leading axes."""
    s = brake_signs(omega, e)
    m_lo = np.where(omega != 0.0, lo, 0.0)
    return e - s * np.clip(s * e, m_lo, hi)


def _rms(x: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean(x * x, axis=-1))


def _motor_cap_nm(option: Any) -> float:
    """N·c/η·(1 + RATING_RTOL): the largest RMS handwheel torque the motor's rating allows."""
    motor, stage = option_parts(option)
    if motor is None:
        return 0.0
    c = motor.continuous_torque_nm
    if c is None:
        return math.inf
    ratio, eta = (1.0, 1.0) if stage is None else (float(stage.ratio), float(stage.efficiency))
    return ratio * float(c) / eta * (1.0 + RATING_RTOL)


def _normalised(weights: Sequence[float] | np.ndarray) -> np.ndarray:
    w = np.asarray(weights, float)
    w = w / w.max()
    return w / w.sum()


@dataclass(frozen=True, eq=False)
class PIBound:
    """The PI lower bound of every design of a space (module docstring).

    Attributes
    ----------
    per_trace_nm2 : ndarray, shape (designs, problems)
        max(0, ‖r*‖ − N·c/η)² per design (in design-index order) and problem, (N·m)².
    mean_nm2 : ndarray, shape (designs,)
        Its weighted mean over the problems (the weights of ``pi_nm2``), (N·m)².
    residual_rms_nm : ndarray, shape (designs, problems)
        ‖r*‖, N·m.
    """

    per_trace_nm2: np.ndarray
    mean_nm2: np.ndarray
    residual_rms_nm: np.ndarray


def pi_lower_bound(
    space: DesignSpace, traces: Sequence[Trace], weights: Sequence[float] | None = None
) -> PIBound:
    """The PI lower bound of every design of ``space`` on ``traces``, vectorised.

    Parameters
    ----------
    space : DesignSpace
        The designs.
    traces : sequence of Trace
        The problems.
    weights : sequence of float, optional
        Per-problem weights (equal by default), normalised as ``pi_nm2``'s are.

    Returns
    -------
    PIBound
        Agrees with :func:`passive_residual_nm` design by design.
    """
    w = _normalised(np.ones(len(traces)) if weights is None else weights)
    ns, nb, nm = space.shape
    k = np.array([0.0 if s is None else s.rate_nm_per_rad for s in space.springs])
    # each motor option's passive path: (reflected inertia, stage) -> one residual per key
    keys: dict[tuple, int] = {}
    motor_key = np.zeros(nm, int)
    key_terms: list[tuple[float, Any]] = []
    for j, opt in enumerate(space.motors):
        motor, stage = option_parts(opt)
        if motor is None:
            term: tuple[float, Any] = (0.0, None)
        else:
            ms = design_of(None, None, opt).motor_stage
            jm = float(ms.reflected_inertia_kg_m2(motor.rotor_inertia_kg_m2 or 0.0))
            term = (jm, ms if ms.friction_nm > 0.0 else None)
        key = (term[0], None if term[1] is None else term[1].id)
        if key not in keys:
            keys[key] = len(key_terms)
            key_terms.append(term)
        motor_key[j] = keys[key]
    brake_terms: list[tuple[float, float, float, Any] | None] = [None]
    for opt in space.brakes[1:]:
        brake, stage = option_parts(opt)
        bs = design_of(None, opt, None).brake_stage
        jb = float(bs.reflected_inertia_kg_m2(brake.rotor_inertia_kg_m2 or 0.0))
        tq, _ = brake_table(brake)
        c_b = float(bs.ratio / bs.efficiency)
        brake_terms.append(
            (jb, float(tq[0]) * c_b, float(tq[-1]) * c_b, bs if bs.friction_nm > 0.0 else None)
        )
    resid = np.empty((ns, nb, len(key_terms), len(traces)))
    for t, tr in enumerate(traces):
        theta = np.asarray(tr.steer_angle_rad, float)
        omega = np.asarray(tr.steer_rate_rad_s, float)
        alpha = handwheel_accel_rad_s2(tr)
        base = np.asarray(tr.torque_nm, float)[None, :] - k[:, None] * theta[None, :]
        for q, (jm, mstage) in enumerate(key_terms):
            e_q = base
            if jm > 0.0:
                e_q = e_q - jm * alpha
            if mstage is not None:
                e_q = e_q - mstage.friction_torque_nm(omega)
            for b, bt in enumerate(brake_terms):
                if bt is None:
                    resid[:, b, q, t] = _rms(e_q)
                    continue
                jb, lo, hi, bstage = bt
                e = e_q
                if jb > 0.0:
                    e = e - jb * alpha
                if bstage is not None:
                    e = e - bstage.friction_torque_nm(omega)
                resid[:, b, q, t] = _rms(_brake_residual(e, omega, lo, hi))
    cap = np.array([_motor_cap_nm(opt) for opt in space.motors])
    r = resid[:, :, motor_key, :]  # (ns, nb, nm, T)
    bound = np.maximum(r - cap[None, None, :, None], 0.0) ** 2
    per_trace = bound.reshape(-1, len(traces))[1:]  # design i is combination i + 1
    keep = w > 0
    mean = per_trace[:, keep] @ w[keep]
    return PIBound(
        per_trace_nm2=per_trace, mean_nm2=mean, residual_rms_nm=r.reshape(-1, len(traces))[1:]
    )


@dataclass(frozen=True)
class Preflight:
    """A study's search before it runs.

    Attributes
    ----------
    study_name : str
    designs : int
        Designs in the space.
    spring_options, brake_options, motor_options : int
        Options of each kind, the absent one included.
    springs, brakes, motors : int
        Parts of each kind.
    motor_drives, brake_drives : int
        Options of a motor (brake) behind a transmission.
    problems, samples : int
        Problems and their samples in all (each design is evaluated on every sample).
    workers : int or None
        Worker processes the estimate assumes (None: a Dask cluster, estimate per worker).
    estimate_s : float or None
        Estimated wall time of the evaluation, s (None: not timed).
    seconds_per_design_sample : float or None
        The timing it comes from.
    timed_designs : int
        Designs timed.
    pi_limit_nm2 : float or None
        The ``pi_nm2`` maximum of the constraints (None: none).
    ruled_out : tuple of str
        Design ids whose PI bound exceeds ``pi_limit_nm2``.
    ruled_out_motors : tuple of str
        Motors (part ids) every design of which is ruled out.
    ruled_out_without_motor : int
        Ruled-out designs with no motor.
    ruled_out_of_motors : int
        Designs of the motors in ``ruled_out_motors``.
    without_motor : int
        Designs with no motor.
    pi_budget_nm2 : float or None
        The optimal allocation's PI budget (None: the heuristic).
    budget_out_of_reach : int
        Designs whose bound exceeds the budget on some problem.
    bound_computed : bool
        False when the space was too large for the bound.
    envelope_excluded : tuple of (str, str)
        Motors and brakes the study's envelope left out of the space, with why.
    skip_ruled_out : bool
        Whether the search skips the ruled-out designs (``search.ruled_out: skip``).
    """

    study_name: str
    designs: int
    spring_options: int
    brake_options: int
    motor_options: int
    springs: int
    brakes: int
    motors: int
    motor_drives: int
    brake_drives: int
    problems: int
    samples: int
    workers: int | None
    estimate_s: float | None
    seconds_per_design_sample: float | None
    timed_designs: int
    pi_limit_nm2: float | None
    ruled_out: tuple[str, ...] = field(default=())
    ruled_out_motors: tuple[str, ...] = field(default=())
    ruled_out_without_motor: int = 0
    without_motor: int = 0
    ruled_out_of_motors: int = 0
    pi_budget_nm2: float | None = None
    budget_out_of_reach: int = 0
    bound_computed: bool = True
    envelope_excluded: tuple[tuple[str, str], ...] = field(default=())
    skip_ruled_out: bool = False

    def text(self) -> str:
        """The one-paragraph summary ``sbwopt pareto`` prints before it evaluates."""
        out = [
            f"{self.study_name}: {self.designs} designs = "
            f"{_options(self.spring_options, self.springs, 'spring', 0)} × "
            f"{_options(self.brake_options, self.brakes, 'brake', self.brake_drives)} × "
            f"{_options(self.motor_options, self.motors, 'motor', self.motor_drives)}, less "
            f"the empty design; each on {self.problems} problems ({self.samples} samples)."
        ]
        if self.envelope_excluded:
            shown = ", ".join(f"{pid} ({why})" for pid, why in self.envelope_excluded[:8])
            more = len(self.envelope_excluded) - 8
            out.append(
                f"The envelope leaves out {len(self.envelope_excluded)} parts: {shown}"
                + (f" and {more} more." if more > 0 else ".")
            )
        if self.estimate_s is not None and self.seconds_per_design_sample is not None:
            on = (
                f"on {self.workers} worker{'s' if self.workers != 1 else ''}"
                if self.workers is not None
                else "per Dask worker"
            )
            out.append(
                f"Estimated time about {format_duration(self.estimate_s)} {on} (timed on "
                f"{self.timed_designs} designs on one problem: "
                f"{self.seconds_per_design_sample * 1e6:.2g} µs per design and sample)."
            )
        if not self.bound_computed:
            out.append("The design space is too large for the PI bound; nothing ruled out.")
        elif self.pi_limit_nm2 is not None:
            n = len(self.ruled_out)
            if n:
                whole = (
                    f"every design of {len(self.ruled_out_motors)} of the {self.motors} "
                    f"motors ({', '.join(self.ruled_out_motors)}), "
                    if self.ruled_out_motors
                    else "no motor in all its designs, "
                )
                rest = n - self.ruled_out_of_motors - self.ruled_out_without_motor
                out.append(
                    f"The constraint pi_nm2 <= {self.pi_limit_nm2:g} provably rules out {n} "
                    f"designs (continuous-rating bound, docs/study.md): {whole}"
                    f"{self.ruled_out_without_motor} of the {self.without_motor} designs "
                    f"without a motor, and {rest} others; "
                    + (
                        "they are skipped (search.ruled_out: skip)."
                        if self.skip_ruled_out
                        else "they are evaluated anyway (search: {ruled_out: skip} skips them)."
                    )
                )
            else:
                out.append(
                    f"The continuous-rating bound rules out no design for pi_nm2 <= "
                    f"{self.pi_limit_nm2:g}."
                )
        if self.pi_budget_nm2 is not None and self.bound_computed and self.budget_out_of_reach:
            out.append(
                f"{self.budget_out_of_reach} designs cannot meet the PI budget of "
                f"{self.pi_budget_nm2:g} (N·m)² on every problem."
            )
        if self.designs and len(self.ruled_out) == self.designs:
            out.append("No design can meet the constraint: change the parts or the constraint.")
        return " ".join(out)

    def to_dict(self) -> dict[str, Any]:
        """The pre-flight as plain data (JSON-ready)."""
        from dataclasses import asdict

        d = asdict(self)
        d["ruled_out"] = list(self.ruled_out)
        d["ruled_out_motors"] = list(self.ruled_out_motors)
        d["envelope_excluded"] = [list(e) for e in self.envelope_excluded]
        return d


def _options(n_options: int, n: int, kind: str, drives: int) -> str:
    if n == 0:
        return f"1 {kind} option (none)"
    return f"{n_options} {kind} options ({_parts(n, kind, drives)}, or none)"


def _parts(n: int, kind: str, drives: int) -> str:
    text = f"{n} {kind}{'s' if n != 1 else ''}"
    if drives:
        text += f" and {drives} behind transmissions"
    return text


def _timing(study, space: DesignSpace, spec, n: int = TIMED_DESIGNS) -> tuple[float, int]:
    """Seconds per design and sample, from up to ``n`` designs of one group (motors spread
    over the catalogue's) on the median problem."""
    from .evaluate import evaluate_group

    traces = sorted(study.traces, key=lambda tr: tr.n)
    trace = traces[len(traces) // 2]
    springs: list[Any] = [s for s in space.springs if s is not None] or [None]
    spring = springs[len(springs) // 2]
    brakes: list[Any] = [b for b in space.brakes if b is not None] or [None]
    brake = brakes[len(brakes) // 2]
    options = list(space.motors[1:]) or [None]
    pick = sorted({round(x) for x in np.linspace(0, len(options) - 1, min(n, len(options)))})
    motors = [options[i] for i in pick]
    if spring is None and brake is None and motors == [None]:
        return 0.0, 0
    evaluate_group(spring, brake, motors[:1], [0], [trace], [1.0], spec)  # warm-up
    t0 = time.perf_counter()
    evaluate_group(spring, brake, motors, list(range(len(motors))), [trace], [1.0], spec)
    dt = time.perf_counter() - t0
    return dt / (len(motors) * trace.n), len(motors)


def study_pi_bound(study, space: DesignSpace) -> PIBound | None:
    """:func:`pi_lower_bound` of a study's space on the demand its parts render.

    None where the space is too large for the bound (more than 2e7 design-problems).
    """
    if len(space) * len(study.traces) > _BOUND_LIMIT:
        return None
    from ..allocation.drivetrain import rendered_demand  # the parts render τ_req − J_hw·α

    j_hw = study.config.allocation.handwheel_inertia_kg_m2
    rendered = [rendered_demand(tr, j_hw) for tr in study.traces]
    return pi_lower_bound(space, rendered, study.problem_weights)


@dataclass(frozen=True)
class RuledOut:
    """The designs a study's ``pi_nm2`` maximum provably rules out (the PI lower bound).

    Attributes
    ----------
    mask : ndarray of bool, shape (designs,)
        True where the bound exceeds the maximum, in design-index order.
    bound_nm2 : ndarray, shape (designs,)
        The weighted-mean PI bound of every design, (N·m)².
    limit_nm2 : float
        The maximum, (N·m)².
    """

    mask: np.ndarray
    bound_nm2: np.ndarray
    limit_nm2: float

    def row(self, index: int, design: Design) -> dict[str, Any]:
        """The ``designs.csv`` row of a design skipped for its bound: no metric, not rated."""
        from ..metrics import METRIC_NAMES

        row: dict[str, Any] = {
            "design_index": int(index),
            "design_id": design.design_id,
            "spring_id": design.spring.id if design.spring is not None else "",
            "brake_id": design.brake.id if design.brake is not None else "",
            "motor_id": design.motor.id if design.motor is not None else "",
            "transmission_id": design.transmission_id,
            "transmission_ratio": design.transmission_ratio,
            "spring_rate_nm_per_rad": design.spring_rate_nm_per_rad,
        }
        row.update({name: math.nan for name in METRIC_NAMES})
        row.update(
            rated=False,
            pi_budget_met=None,
            status=RULED_OUT,
            violations=(
                f"not evaluated: its PI is at least {self.bound_nm2[index]:.4g} (N·m)² "
                f"(continuous-rating bound), above the constraint pi_nm2 <= "
                f"{self.limit_nm2:g}"
            ),
        )
        return row


#: the status of a design the search skipped because a bound rules it out
RULED_OUT = "ruled_out"


def ruled_out(study, space: DesignSpace) -> RuledOut | None:
    """The designs the ``pi_nm2`` constraint provably rules out, or None.

    None where the study has no ``pi_nm2`` maximum or the space is too large
    for the bound.  A design is ruled out when its PI lower bound exceeds the
    maximum by more than :data:`BOUND_RTOL` relative: whatever the allocation,
    it cannot be feasible.
    """
    cfg = study.constraints.get("pi_nm2")
    if cfg is None or cfg.max is None:
        return None
    bound = study_pi_bound(study, space)
    if bound is None:
        return None
    limit = float(cfg.max)
    return RuledOut(bound.mean_nm2 > limit * (1.0 + BOUND_RTOL), bound.mean_nm2, limit)


def preflight(
    study,
    workers: int | None = None,
    *,
    scheduler: Any = None,
    timing: bool = True,
) -> Preflight:
    """Count, time and bound a study's search without running it.

    Parameters
    ----------
    study : Study
        A loaded study.
    workers : int, optional
        Worker processes of the run to estimate (default: the study's executor,
        else 2 or the cores there are).
    scheduler : optional
        A Dask scheduler: the estimate is then per worker.
    timing : bool
        Time a few designs (:data:`TIMED_DESIGNS`) on one problem for the
        estimate; no file is written.

    Returns
    -------
    Preflight
    """
    from .run import _spec

    space = DesignSpace.from_study(study)
    ex = study.config.executor
    n_workers: int | None
    if scheduler is not None or (workers is None and ex is not None and ex.kind == "dask"):
        n_workers = None
    elif workers is not None:
        n_workers = int(workers)
    elif ex is not None and ex.workers is not None:
        n_workers = int(ex.workers)
    else:
        n_workers = min(2, os.cpu_count() or 1)
    spec = _spec(study, len(space))
    samples = int(sum(tr.n for tr in study.traces))
    per_sample, timed = _timing(study, space, spec) if timing else (None, 0)
    estimate = None
    if per_sample is not None:
        w = n_workers or 1
        estimate = per_sample * len(space) * samples / w + (_WORKER_START_S if w > 1 else 0.0)
    limit_cfg = study.constraints.get("pi_nm2")
    limit = None if limit_cfg is None or limit_cfg.max is None else float(limit_cfg.max)
    a = study.config.allocation
    budget = a.pi_max_nm2 if a.strategy == "optimal" else None
    counts = dict(
        study_name=study.name,
        designs=len(space),
        spring_options=space.shape[0],
        brake_options=space.shape[1],
        motor_options=space.shape[2],
        springs=space.shape[0] - 1,
        brakes=len(study.brakes),
        motors=len(study.motors),
        motor_drives=space.shape[2] - 1 - len(study.motors),
        brake_drives=space.shape[1] - 1 - len(study.brakes),
        problems=len(study.traces),
        samples=samples,
        workers=n_workers,
        estimate_s=estimate,
        seconds_per_design_sample=per_sample,
        timed_designs=timed,
        pi_limit_nm2=limit,
        pi_budget_nm2=budget,
        envelope_excluded=study.envelope_excluded,
        skip_ruled_out=study.config.search.ruled_out == "skip",
    )
    if len(space) * len(study.traces) > _BOUND_LIMIT:
        return Preflight(**counts, bound_computed=False)
    bound = study_pi_bound(study, space)
    assert bound is not None, "the space is within the bound's limit"
    _, _, m_opt = space.choice_at(np.arange(len(space)))
    motor_ids = np.array(
        [
            "" if opt is None else option_parts(opt)[0].id
            for opt in space.motors  # the motor part of each option
        ]
    )[m_opt]
    ruled = np.zeros(len(space), bool)
    if limit is not None:
        ruled = bound.mean_nm2 > limit * (1.0 + BOUND_RTOL)
    out_motors = tuple(
        mid
        for mid in dict.fromkeys(m.id for m in study.motors)
        if ruled[motor_ids == mid].all() and (motor_ids == mid).any()
    )
    no_motor = motor_ids == ""
    reach = 0
    if budget is not None:
        reach = int((bound.per_trace_nm2 > budget * (1.0 + BOUND_RTOL)).any(axis=1).sum())
    ids = [d.design_id for d in space.designs(np.flatnonzero(ruled))]
    return Preflight(
        **counts,
        ruled_out=tuple(ids),
        ruled_out_motors=out_motors,
        ruled_out_without_motor=int((ruled & no_motor).sum()),
        ruled_out_of_motors=int(np.isin(motor_ids, out_motors).sum()),
        without_motor=int(no_motor.sum()),
        budget_out_of_reach=reach,
    )
