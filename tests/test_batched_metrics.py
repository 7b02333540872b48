"""The batched fast path's metrics as arrays, against the results of the same solutions.

``allocate_optimal_group(..., as_rows=True)`` computes the metrics, statuses and
rating sentences of the designs it covers from the solutions' arrays; the
reference is ``allocate_optimal_group`` itself, whose results go through
``AllocationProblem.to_result``, ``compute_metrics`` and ``rating_violations``
one design at a time.  The search's optimal branch aggregates those rows as
arrays; its reference is the same solutions aggregated result by result
(``aggregate_metrics``).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import make_trace
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sbwopt.allocation.batched import GroupRows, allocate_optimal_group
from sbwopt.components import Motor, MRBrake, Spring, Transmission
from sbwopt.design import Design
from sbwopt.metrics import METRIC_NAMES, aggregate_metrics
from sbwopt.search import evaluate
from sbwopt.search.evaluate import AllocationSpec, evaluate_group
from sbwopt.search.space import Drive

RTOL = 1e-12


def _brake(rng, drag: float, tb: float, convex: bool, **extra) -> MRBrake:
    shape = [0.0, 0.45, 0.75, 1.0] if convex else [0.0, 0.2, 0.7, 1.0]
    return MRBrake(
        id="b",
        coil_resistance_ohm=float(rng.uniform(5.0, 25.0)),
        max_current_a=1.0,
        curve={
            "current_a": [0.0, 0.3, 0.6, 1.0],
            "torque_nm": (drag + (tb - drag) * np.array(shape)).tolist(),
        },
        mass_kg=1.0,
        cost_usd=10.0,
        **extra,
    )


def _motor(rng, i: int, omega_max: float) -> Motor:
    """A random motor: some RMS-limited, some with a supply voltage (some so low that the
    back-EMF leaves no torque at the trace's top speed), a catalogue K_e, rotor inertia,
    a lossy drive with standby power."""
    peak = float(rng.uniform(0.2, 4.0))
    kt = float(rng.uniform(0.02, 0.2))
    volt = None
    if rng.random() < 0.5:
        # tight: K_e·ω_max above V, so that at the top speed no torque is allowed
        tight = max(float(rng.uniform(0.3, 0.9) * kt * omega_max), 0.05)
        volt = tight if rng.random() < 0.4 else 24.0
    return Motor(
        id=f"m{i}",
        peak_torque_nm=peak,
        torque_constant_nm_per_a=kt,
        resistance_ohm=float(rng.uniform(0.05, 1.5)),
        continuous_torque_nm=float(rng.uniform(0.05, 1.0) * peak) if rng.random() < 0.4 else None,
        voltage_v=volt,
        back_emf_v_s_per_rad=float(kt * rng.uniform(0.8, 1.2)) if rng.random() < 0.3 else None,
        rotor_inertia_kg_m2=float(rng.uniform(1e-6, 1e-4)) if rng.random() < 0.2 else None,
        drive_efficiency=float(rng.uniform(0.8, 1.0)) if rng.random() < 0.3 else 1.0,
        standby_power_w=float(rng.uniform(0.01, 2.0)) if rng.random() < 0.3 else 0.0,
        mass_kg=1.0,
        cost_usd=10.0 + i,
    )


def _stage(rng, i: int) -> Transmission | None:
    """None, a lossless gear (with friction, an output limit, backlash), or a lossy stage."""
    kind = rng.random()
    if kind < 0.15:  # lossy: the two sides of u = 0, left to allocate_optimal
        return Transmission(id=f"g{i}", ratio=1.0, efficiency=0.85)
    if kind < 0.45:
        return Transmission(
            id=f"g{i}",
            ratio=float(rng.choice([1.0, 2.0, 3.0])),
            efficiency=1.0,
            friction_nm=float(rng.uniform(0.0, 0.05)) if rng.random() < 0.5 else 0.0,
            max_output_torque_nm=float(rng.uniform(0.5, 3.0)) if rng.random() < 0.4 else None,
            backlash_deg=float(rng.uniform(0.1, 1.0)) if rng.random() < 0.5 else None,
            cost_usd=3.0,
            mass_kg=0.2,
        )
    return None


def _case(seed: int, n: int, fast: bool, with_spring: bool, geared_brake: bool):
    """A trace, a spring, a brake (perhaps behind a lossy stage with friction), 2–7 motors."""
    rng = np.random.default_rng(seed)
    dt = 0.01
    t = np.arange(n) * dt
    f = float(rng.uniform(0.3, 3.0))
    omega_max = float(rng.uniform(20.0, 40.0) if fast else rng.uniform(0.5, 6.0))
    omega = omega_max * np.sin(2 * np.pi * f * t + float(rng.uniform(0, 3)))
    omega[rng.random(n) < 0.1] = 0.0  # some samples at standstill
    theta = np.cumsum(omega) * dt
    tau = float(rng.uniform(0.5, 5.0)) * np.sin(2 * np.pi * 0.7 * f * t) + rng.normal(0, 0.3, n)
    tr = make_trace(theta, omega, tau, dt=dt)
    brake = _brake(
        rng,
        float(rng.uniform(0.0, 0.3)),
        float(rng.uniform(0.5, 4.0)),
        bool(rng.random() < 0.5),
        drive_efficiency=float(rng.uniform(0.8, 1.0)),
        standby_power_w=float(rng.uniform(0.01, 1.0)),
    )
    brake_stage = (
        Transmission(
            id="bg", ratio=1.5, efficiency=0.9, friction_nm=0.02, input_inertia_kg_m2=1e-5
        )
        if geared_brake
        else None
    )
    spring = (
        Spring(id="k", rate_nm_per_rad=float(rng.uniform(0.5, 10.0)), mass_kg=0.1, cost_usd=1.0)
        if with_spring
        else None
    )
    motors = [_motor(rng, i, omega_max) for i in range(int(rng.integers(2, 8)))]
    designs = [
        Design(
            spring=spring,
            brake=brake,
            motor=mo,
            transmission=_stage(rng, i),
            brake_transmission=brake_stage,
        )
        for i, mo in enumerate(motors)
    ]
    e2 = float(np.mean(np.asarray(tr.torque_nm) ** 2))
    budget = e2 * float(rng.choice([1e-4, 1e-3, 1e-2, 0.1, 0.5, 2.0]))
    return designs, tr, budget


def _rows_equal_results(designs, tr, budget, hint=None) -> GroupRows:
    """Every entry of the rows equals the result's (metrics to RTOL, the rest exactly)."""
    rows = allocate_optimal_group(designs, tr, budget, mu_hint=hint, as_rows=True)
    results = allocate_optimal_group(designs, tr, budget, mu_hint=hint)
    assert isinstance(rows, GroupRows)
    assert rows.values.shape == (len(designs), len(METRIC_NAMES))
    for j, r in enumerate(results):
        assert bool(rows.covered[j]) is (r is not None)
        if r is None:
            assert np.isnan(rows.values[j]).all() and rows.status[j] is None
            continue
        want = np.array([r.metrics[k] for k in METRIC_NAMES])
        np.testing.assert_allclose(rows.values[j], want, rtol=RTOL, atol=0.0)
        zero = want == 0.0  # a zero keeps its sign (a CSV would print -0 otherwise)
        np.testing.assert_array_equal(np.signbit(rows.values[j][zero]), np.signbit(want[zero]))
        assert rows.status[j] == r.status
        assert bool(rows.pi_budget_met[j]) is r.pi_budget_met
        assert bool(rows.feasible[j]) is r.feasible
        assert rows.violations[j] == r.violations
        np.testing.assert_array_equal(rows.multiplier[j], r.info["pi_multiplier"])
    return rows


@pytest.mark.slow
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(20, 300),
    fast=st.booleans(),
    with_spring=st.booleans(),
    geared_brake=st.booleans(),
    hint=st.sampled_from([None, 1e-3, 1.0, 1e3]),
)
def test_rows_equal_the_results(seed, n, fast, with_spring, geared_brake, hint):
    """Random groups (passive terms on both paths, gears, output limits, voltage and RMS
    limits, drives with losses and standby power): the rows are the results' values."""
    designs, tr, budget = _case(seed, n, fast, with_spring, geared_brake)
    _rows_equal_results(designs, tr, budget, hint)


def test_rows_of_broken_ratings_and_empty_bounds():
    """A 0.5 V motor (K_t = K_e = 0.1, R = 0.5 Ω, 0.3 N·m peak) on a trace that reaches
    30 rad/s: its voltage interval (K_t/R)·(±V + K_e·ω) lies above the peak for
    0.2·(0.1·ω − 0.5) > 0.3, i.e. ω > 20 rad/s (and below it for ω < −20), so the motor
    stays off there and its terminal voltage K_e·|ω| peaks at 3 V against the 0.5 V
    supply.  Behind a stage with 0.5 N·m of friction and a 0.3 N·m output limit, u must
    also lie in [−0.8, −0.2] while the wheel turns forward, which the voltage interval
    misses already at t = 0.01 s (ω = 30·sin(0.02π) = 1.88 rad/s, lower end
    0.2·(0.188 − 0.5) = −0.062): the motor stays off and the path's torque is the
    friction alone, 0.5 N·m, from then on.  The rows carry rating_violations' sentences
    and to_result's back-EMF one; the same motor without a voltage breaks nothing."""
    n = 80
    t = np.arange(n) * 0.01
    omega = 30.0 * np.sin(2 * np.pi * t)
    tr = make_trace(np.cumsum(omega) * 0.01, omega, 2.0 * np.sin(2 * np.pi * t), dt=0.01)
    brake = _brake(np.random.default_rng(0), 0.1, 2.0, True)
    weak = Motor(
        id="v",
        peak_torque_nm=0.3,
        torque_constant_nm_per_a=0.1,
        resistance_ohm=0.5,
        voltage_v=0.5,
        mass_kg=1.0,
        cost_usd=1.0,
    )
    free = weak.model_copy(update={"id": "f", "voltage_v": None})
    stage = Transmission(
        id="c", ratio=1.0, efficiency=1.0, friction_nm=0.5, max_output_torque_nm=0.3
    )
    # without a voltage, friction above the output limit plus the peak (0.5 > 0.1 + 0.3)
    # leaves no torque wherever the wheel turns: only the output limit is broken
    tight = Transmission(
        id="c2", ratio=1.0, efficiency=1.0, friction_nm=0.5, max_output_torque_nm=0.1
    )
    designs = [
        Design(brake=brake, motor=weak),
        Design(brake=brake, motor=free),
        Design(brake=brake, motor=weak, transmission=stage),
        Design(brake=brake, motor=free, transmission=tight),
    ]
    rows = _rows_equal_results(designs, tr, 0.5)
    assert rows.covered.all()
    volts = "motor v: terminal voltage 3.00 V exceeds its 0.5 V supply"
    text = rows.violations[0]
    assert len(text) == 2 and not rows.feasible[0]
    assert text[0] == volts
    assert text[1].startswith("motor v: back-EMF at ")
    assert rows.violations[1] == () and rows.feasible[1]
    text = rows.violations[2]
    assert len(text) == 3 and not rows.feasible[2]
    assert text[0] == volts
    assert text[1] == (
        "transmission c: output torque 0.500 N·m at t = 0.01 s exceeds its 0.3 N·m maximum"
    )
    assert text[2].startswith("motor v: back-EMF at ")
    text = rows.violations[3]
    assert len(text) == 2 and not rows.feasible[3]
    assert text[0] == (
        "transmission c2: output torque 0.500 N·m at t = 0.01 s exceeds its 0.1 N·m maximum"
    )
    assert text[1].startswith("motor f: back-EMF at ")


def test_rows_of_motors_without_a_brake_have_positive_zeros(simple_parts):
    """Motor-only designs: every brake metric is 0.0 (not −0.0), as the results'."""
    spring, _, motor = simple_parts
    n = 60
    t = np.arange(n) * 0.01
    omega = 2.0 * np.sin(2 * np.pi * t)
    tr = make_trace(np.cumsum(omega) * 0.01, omega, np.sin(2 * np.pi * t), dt=0.01)
    designs = [Design(spring=spring, motor=motor), Design(motor=motor)]
    rows = _rows_equal_results(designs, tr, 1e-3)
    assert rows.covered.all()
    for name in ("peak_brake_torque_nm", "peak_brake_current_a", "brake_energy_j"):
        col = rows.values[:, METRIC_NAMES.index(name)]
        assert (col == 0.0).all() and not np.signbit(col).any(), name
    spring_col = rows.values[:, METRIC_NAMES.index("peak_spring_torque_nm")]
    assert spring_col[0] > 0.0 and spring_col[1] == 0.0 and not np.signbit(spring_col[1])


def test_rows_of_an_overflowing_demand_are_non_finite(simple_parts):
    """A demand of 1e160 N·m (past the trace's checks): its error squared overflows, so
    the row is to_result's, status non_finite with its sentence, not feasible."""
    _, brake, motor = simple_parts
    tr = make_trace([0, 0.1, 0.2], [1, 1, 1], [0.0, 1.0, 0.0])
    tr = dataclasses.replace(tr, torque_nm=np.array([0.0, 1e160, 0.0]))
    with np.errstate(over="ignore", invalid="ignore"):  # the solver's sums overflow too
        rows = _rows_equal_results([Design(brake=brake, motor=motor)], tr, 1e-3)
    assert rows.covered[0] and rows.status[0] == "non_finite"
    assert np.isinf(rows.values[0, METRIC_NAMES.index("pi_nm2")])
    assert not rows.feasible[0] and not rows.pi_budget_met[0]
    assert rows.violations[0][-1].startswith("pi_nm2 is not a finite number")


def test_rows_cover_nothing_for_casadi(simple_parts):
    """``method="casadi"`` leaves every design to allocate_optimal: no row is covered."""
    spring, brake, motor = simple_parts
    tr = make_trace([0, 0, 0], [1, 1, 1], [0.0, 2.0, 0.0])
    rows = allocate_optimal_group(
        [Design(spring=spring, brake=brake, motor=motor)], tr, 0.1, "casadi", as_rows=True
    )
    assert not rows.covered.any() and np.isnan(rows.values).all()


def test_rows_of_results_keep_what_the_results_say(simple_parts):
    """GroupRows.of a list of results: each entry as the result gives it (None: uncovered),
    here a motor-only design whose budget is met (E = 0.1 s·40 W/(N·m)²·1.4² J)."""
    _, _, motor = simple_parts
    tr = make_trace([0, 0, 0], [1, 1, 1], [0.0, 2.0, 0.0])
    results = allocate_optimal_group([Design(motor=motor)], tr, 0.12)
    rows = GroupRows.of([*results, None])
    assert rows.covered.tolist() == [True, False]
    assert rows.values[0, METRIC_NAMES.index("energy_j")] == pytest.approx(0.1 * 40 * 1.96)
    assert rows.status == ("optimal", None) and rows.pi_budget_met.tolist() == [True, False]
    assert np.isnan(rows.values[1]).all()


def _two_problems(seed: int):
    """Two traces of one case (renamed, the second one faster), the designs and budget."""
    designs, tr, budget = _case(seed, 150, False, True, seed % 2 == 1)
    _, fast, _ = _case(seed + 1, 120, True, True, False)
    a = dataclasses.replace(tr, name="slow")
    b = dataclasses.replace(fast, name="fast")
    return designs, [a, b], budget


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_evaluate_group_optimal_equals_the_results_path(monkeypatch, seed):
    """evaluate_group's optimal branch (rows aggregated as arrays) against the same
    solutions as results: (1) evaluate_group fed the results instead of rows, every field
    to RTOL / exactly, designs left to allocate_optimal included (a lossy stage, no
    motor); (2) for every design covered on both problems, aggregate_metrics of its
    results and the record built from them as before."""
    designs, traces, budget = _two_problems(seed)
    d0 = designs[0]
    spring = d0.spring
    brake = Drive(d0.brake, d0.brake_transmission) if d0.brake_transmission else d0.brake
    # a part behind a stage is the design space's option (part, stage)
    options = [
        Drive(d.motor, d.transmission) if d.transmission is not None else d.motor for d in designs
    ] + [None]
    idx = list(range(len(options)))
    weights = [1.0, 3.0]
    spec = AllocationSpec("optimal", budget)
    got = evaluate_group(spring, brake, options, idx, traces, weights, spec)
    real = evaluate.allocate_optimal_group

    def results_only(ds, tr, b, method="auto", mu_hint=None, as_rows=False):
        return real(ds, tr, b, method=method, mu_hint=mu_hint)

    monkeypatch.setattr(evaluate, "allocate_optimal_group", results_only)
    want = evaluate_group(spring, brake, options, idx, traces, weights, spec)
    assert len(got) == len(want) == len(options)
    for g, w in zip(got, want, strict=True):
        a, b = g.to_row(), w.to_row()
        for key in METRIC_NAMES:
            np.testing.assert_allclose(a.pop(key), b.pop(key), rtol=RTOL, atol=0.0, err_msg=key)
        # the rest exactly (a design without a motor holds the one NaN ratio object)
        assert a == b
    # (2) the records of the designs covered on both problems, aggregated result by result
    per_trace = [real(designs, tr, budget) for tr in traces]
    checked = 0
    for c in range(len(designs)):
        results = [per_trace[j][c] for j in range(len(traces))]
        if any(r is None for r in results):
            continue
        checked += 1
        agg = aggregate_metrics([r.metrics for r in results], weights)
        ev = got[c]
        for key in METRIC_NAMES:
            np.testing.assert_allclose(ev.metrics[key], agg[key], rtol=RTOL, atol=0.0)
        assert ev.statuses == tuple(r.status for r in results)
        assert ev.pi_budget_met is all(r.pi_budget_met for r in results)
        assert ev.rated is all(r.feasible for r in results)
        assert ev.violations == tuple(
            f"{r.trace.name}: {v}" for r in results for v in r.violations
        )
    assert checked > 0
