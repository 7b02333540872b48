"""Optimal allocation: known answers, invariants, fast path against CasADi."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import make_trace
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from sbwopt.allocation import allocate_heuristic, allocate_optimal
from sbwopt.components import Motor, MRBrake
from sbwopt.design import Design
from sbwopt.errors import UsageError

# simple_parts: spring 5 N·m/rad; brake 2 N·m/A, 10 Ω, 1 A (T_b = 2 N·m);
# motor K_t 0.05 N·m/A, 0.1 Ω (α = R/K_t² = 40 W/(N·m)²), peak 3 N·m.
# Three samples of Δt = 0.1 s with zero demand at both ends: only the middle sample
# (trapezoid weight 0.1 s) costs energy, and PI = (e − τ)²/3.


def test_motor_only_known_answer(simple_parts):
    _, _, motor = simple_parts
    tr = make_trace([0, 0, 0], [1, 1, 1], [0.0, 2.0, 0.0])
    r = allocate_optimal(Design(motor=motor), tr, pi_max_nm2=0.12)
    # min 0.1·40·τ² s.t. (2 − τ)²/3 <= 0.12  →  τ = 2 − √0.36 = 1.4, E = 4·1.96
    assert r.motor_torque_nm[1] == pytest.approx(1.4, rel=1e-9)
    assert r.metrics.energy_j == pytest.approx(7.84, rel=1e-9)
    assert r.metrics.pi_nm2 == pytest.approx(0.12, rel=1e-9)
    assert r.pi_budget_met and r.status == "optimal" and r.strategy == "optimal"


def test_brake_only_known_answer(simple_parts):
    _, brake, _ = simple_parts
    tr = make_trace([0, 0, 0], [1, 1, 1], [0.0, 1.5, 0.0])
    r = allocate_optimal(Design(brake=brake), tr, pi_max_nm2=0.0012)
    # current m/2, energy 0.1·10·(m/2)²; (1.5 − m)²/3 <= 0.0012 → m = 1.44, E = 0.25·1.44²
    assert r.brake_torque_nm[1] == pytest.approx(1.44, rel=1e-9)
    assert r.brake_current_a[1] == pytest.approx(0.72, rel=1e-9)
    assert r.metrics.energy_j == pytest.approx(0.25 * 1.44**2, rel=1e-9)


def test_saturating_brake_known_answers(simple_parts):
    _, brake, _ = simple_parts
    tr = make_trace([0, 0, 0], [1, 1, 1], [0.0, 3.0, 0.0])
    # T_b = 2 N·m: the least error is (3 − 2)²/3 = 1/3 (N·m)²
    short = allocate_optimal(Design(brake=brake), tr, pi_max_nm2=0.1)
    assert not short.pi_budget_met and short.status == "optimal"
    assert short.brake_torque_nm[1] == pytest.approx(2.0)
    assert short.metrics.pi_nm2 == pytest.approx(1 / 3)
    assert short.metrics.energy_j == pytest.approx(0.25 * 4.0)
    enough = allocate_optimal(Design(brake=brake), tr, pi_max_nm2=0.5)
    m = 3.0 - np.sqrt(1.5)
    assert enough.pi_budget_met and enough.brake_torque_nm[1] == pytest.approx(m, rel=1e-9)


def test_brake_and_motor_share_by_their_costs(simple_parts):
    _, brake, motor = simple_parts
    # sample 1: P > 0, both can act; sample 2: ω < 0 with positive demand, motor only
    tr = make_trace([0, 0, 0, 0], [1, 1, -1, 1], [0.0, 1.0, 1.0, 0.0])
    r = allocate_optimal(Design(brake=brake, motor=motor), tr, pi_max_nm2=0.0)
    # pi_max = 0: render exactly; min (R/4)·m² + α·(1 − m)² → m = α/(R/4 + α) = 40/42.5
    assert r.brake_torque_nm[1] == pytest.approx(40 / 42.5, rel=1e-9)
    assert r.motor_torque_nm[1] == pytest.approx(2.5 / 42.5, rel=1e-9)
    assert r.brake_torque_nm[2] == 0.0 and r.motor_torque_nm[2] == pytest.approx(1.0)
    assert r.metrics.pi_nm2 == pytest.approx(0.0, abs=1e-20)


def test_loose_budget_needs_no_current(simple_parts):
    spring, brake, motor = simple_parts
    tr = make_trace([0.1, 0.2, 0.1], [1, 1, -1], [0.3, 0.9, 0.2])
    r = allocate_optimal(Design(spring=spring, brake=brake, motor=motor), tr, pi_max_nm2=10.0)
    assert r.metrics.energy_j == 0.0 and r.pi_budget_met
    assert r.info["budget_active"] is False


def _drag_brake() -> MRBrake:
    """A linear 2 N·m/A brake with 0.2 N·m of drag (10 Ω, 1 A)."""
    return MRBrake(
        id="d",
        coil_resistance_ohm=10.0,
        max_current_a=1.0,
        curve={"current_a": [0.0, 1.0], "torque_nm": [0.2, 2.2]},
        mass_kg=1.0,
        cost_usd=1.0,
    )


def test_drag_brake_bounds(simple_parts):
    _, _, motor = simple_parts
    drag = _drag_brake()
    tr = make_trace([0, 0, 0, 0], [1.0, -1.0, 0.0, 1.0], [0.0, 1.0, 0.1, 0.0])
    r = allocate_optimal(Design(brake=drag, motor=motor), tr, pi_max_nm2=0.0)
    # moving: the brake drags 0.2 N·m against ω; at rest it holds 0.1 N·m without current
    np.testing.assert_allclose(r.brake_torque_nm, [0.2, -0.2, 0.1, 0.2], atol=1e-12)
    np.testing.assert_allclose(r.brake_current_a, 0.0, atol=1e-12)
    np.testing.assert_allclose(r.sbw_torque_nm, tr.torque_nm, atol=1e-12)


def test_at_rest_the_brake_holds_within_its_drag_for_free(simple_parts):
    """μ → 0+: of the allocations without current, the one of least error.  Moving,
    the brake drags 0.2 N·m (errors 0.2); at rest it holds 0.1 N·m exactly and 0.2 of
    a 0.5 N·m demand without current, and the motor stays off: PI = (0.04 + 0 + 0.09 +
    0.04)/4 = 0.0425 at zero energy, within a 0.05 budget (with the brake released at
    rest the PI would be 0.085, above it).  The batched path gives the same."""
    from sbwopt.allocation.batched import allocate_optimal_group

    _, _, motor = simple_parts
    drag = _drag_brake()
    tr = make_trace([0, 0, 0, 0], [1.0, 0.0, 0.0, 1.0], [0.0, 0.1, 0.5, 0.0])
    design = Design(brake=drag, motor=motor)
    alone = allocate_optimal(design, tr, pi_max_nm2=0.05)
    (group,) = allocate_optimal_group([design], tr, 0.05)
    for r in (alone, group):
        assert r is not None and r.pi_budget_met and r.status == "optimal"
        np.testing.assert_allclose(r.brake_torque_nm, [0.2, 0.1, 0.2, 0.2], atol=1e-15)
        np.testing.assert_allclose(r.motor_torque_nm, 0.0, atol=0.0)
        np.testing.assert_allclose(r.brake_current_a, 0.0, atol=1e-15)
        assert r.metrics.energy_j == pytest.approx(0.0, abs=1e-15)
        assert r.metrics.pi_nm2 == pytest.approx(0.0425, rel=1e-12)
        assert r.info["pi_multiplier"] == 0.0


def test_rms_limit_out_of_reach_gives_the_exact_least_error():
    motor = Motor(
        id="m",
        peak_torque_nm=3.0,
        torque_constant_nm_per_a=0.05,
        resistance_ohm=0.1,
        continuous_torque_nm=0.5,
        mass_kg=1.0,
        cost_usd=1.0,
    )
    t = np.arange(200) * 0.01
    e = np.sin(2 * t)
    tr = make_trace(np.zeros(200), np.ones(200), e, dt=0.01)
    rms_e = float(np.sqrt(np.mean(e**2)))  # 0.66 N·m > 0.5: the budget is out of reach
    # least error under mean(τ²) <= 0.5²: τ = c·e with c = 0.5/rms(e), PI = (rms(e) − 0.5)²
    for method in ("auto", "fast", "casadi"):
        r = allocate_optimal(Design(motor=motor), tr, pi_max_nm2=1e-3, method=method)
        assert not r.pi_budget_met and r.status == "optimal" and r.feasible
        assert r.info["method"] == "fast"
        np.testing.assert_allclose(r.motor_torque_nm, 0.5 / rms_e * e, rtol=1e-12, atol=1e-15)
        assert r.metrics.pi_nm2 == pytest.approx((rms_e - 0.5) ** 2, rel=1e-12)


def test_voltage_limit_bounds_the_motor():
    # K_e = K_t = 0.05 V·s/rad, R 0.1 Ω, 1 V.  With i = τ/K_t the motor's own current
    # is −i and its terminal voltage −R·i + K_e·ω, so |2·τ − 0.05·ω| <= 1:
    # back-driven (τ·ω > 0) the back-EMF helps, τ <= 0.5 + 0.025·ω; driving, it opposes
    motor = Motor(
        id="v",
        peak_torque_nm=3.0,
        torque_constant_nm_per_a=0.05,
        resistance_ohm=0.1,
        voltage_v=1.0,
        mass_kg=1.0,
        cost_usd=1.0,
    )
    # ω = 4 rad/s, demand 2 N·m: the driver back-drives the motor, τ <= 0.5 + 0.1 = 0.6
    tr = make_trace([0, 0, 0], [0.0, 4.0, 0.0], [0.0, 2.0, 0.0])
    r = allocate_optimal(Design(motor=motor), tr, pi_max_nm2=0.0)
    assert r.motor_torque_nm[1] == pytest.approx(0.6)
    assert not r.pi_budget_met and r.feasible
    # ω = −4 rad/s with the same demand: the motor drives the wheel, τ <= 0.5 − 0.1 = 0.4
    tr = make_trace([0, 0, 0], [0.0, -4.0, 0.0], [0.0, 2.0, 0.0])
    r = allocate_optimal(Design(motor=motor), tr, pi_max_nm2=0.0)
    assert r.motor_torque_nm[1] == pytest.approx(0.4)
    # the heuristic asks the full demand of a motor alone and is held to the same rule
    h = allocate_heuristic(Design(motor=motor), tr)
    assert any("terminal voltage" in v for v in h.violations)


def test_bad_budget_and_method(simple_parts):
    _, _, motor = simple_parts
    tr = make_trace([0, 0], [1, 1], [1, 1])
    with pytest.raises(UsageError, match="PI budget must be a number >= 0"):
        allocate_optimal(Design(motor=motor), tr, -1.0)
    with pytest.raises(UsageError, match="unknown method"):
        allocate_optimal(Design(motor=motor), tr, 1.0, method="magic")


# ---------------------------------------------------------------- properties
CONVEX = MRBrake(
    id="convex",
    coil_resistance_ohm=21.0,
    max_current_a=1.5,
    curve={"current_a": [0, 0.2, 0.45, 0.75, 1.1, 1.5], "torque_nm": [0, 1, 2, 3, 4, 5]},
    mass_kg=1.0,
    cost_usd=1.0,
)
LUMPY = MRBrake(
    id="lumpy",
    coil_resistance_ohm=21.0,
    max_current_a=1.2,
    curve={
        "current_a": [0, 0.15, 0.25, 0.35, 0.425, 0.6, 1.0, 1.5],
        "torque_nm": [0.1, 1.0, 1.5, 2.0, 2.5, 3.5, 5.0, 5.75],
    },
    mass_kg=1.0,
    cost_usd=1.0,
)
MOTOR = Motor(
    id="mot",
    peak_torque_nm=2.0,
    torque_constant_nm_per_a=0.03,
    resistance_ohm=0.07,
    voltage_v=24.0,
    mass_kg=1.0,
    cost_usd=1.0,
)


@st.composite
def demand(draw, n_max=60):
    n = draw(st.integers(3, n_max))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.01
    f = draw(st.floats(0.2, 3.0))
    theta = 0.6 * np.sin(2 * np.pi * f * t) + 0.05 * rng.standard_normal(n)
    omega = rng.standard_normal(n) * 3.0
    omega[rng.random(n) < 0.1] = 0.0
    tau = draw(st.floats(0.5, 4.0)) * np.sin(
        2 * np.pi * f * t + draw(st.floats(0, 3))
    ) + 0.3 * rng.standard_normal(n)
    return make_trace(theta, omega, tau, dt=0.01)


def _check_constraints(r, design, budget):
    om = np.asarray(r.trace.steer_rate_rad_s)
    tb, tm = r.brake_torque_nm, r.motor_torque_nm
    assert np.all(tb * om >= 0.0)  # passivity
    if design.brake is not None:
        b = design.brake
        assert np.all(np.abs(tb) <= b.max_torque_nm * (1 + 1e-12))
        moving = om != 0
        assert np.all(np.abs(tb[moving]) >= b.drag_torque_nm - 1e-12)  # drag while moving
        np.testing.assert_allclose(r.brake_current_a, b.current_for_torque_a(tb), atol=1e-9)
    else:
        assert np.all(tb == 0.0)
    if design.motor is not None:
        mo = design.motor
        assert np.all(np.abs(tm) <= mo.peak_torque_nm * (1 + 1e-12))
        volts = np.abs(mo.resistance_ohm * r.motor_current_a + mo.back_emf_constant * om)
        assert np.all(volts <= mo.voltage_v * (1 + 1e-9))
    else:
        assert np.all(tm == 0.0)
    if r.pi_budget_met:
        assert r.metrics.pi_nm2 <= budget * (1 + 1e-9) + 1e-15


designs = st.sampled_from(
    [
        Design(brake=CONVEX),
        Design(motor=MOTOR),
        Design(brake=CONVEX, motor=MOTOR),
        Design(brake=LUMPY),
        Design(brake=LUMPY, motor=MOTOR),
    ]
)


@pytest.mark.slow
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tr=demand(), design=designs, frac=st.floats(0.0, 1.5))
def test_every_constraint_holds_sample_by_sample(tr, design, frac):
    budget = frac * float(np.mean(tr.torque_nm**2))
    r = allocate_optimal(design, tr, budget)
    _check_constraints(r, design, budget)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tr=demand(), design=designs, slack=st.floats(1.0, 3.0))
@pytest.mark.slow
def test_never_worse_than_the_heuristic(tr, design, slack):
    h = allocate_heuristic(design, tr)
    assume(h.feasible)
    budget = h.metrics.pi_nm2 * slack
    r = allocate_optimal(design, tr, budget)
    assert r.pi_budget_met
    assert r.metrics.energy_j <= h.metrics.energy_j * (1 + 1e-9) + 1e-12
    assert r.metrics.pi_nm2 <= budget * (1 + 1e-9) + 1e-15


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    tr=demand(n_max=40),
    design=st.sampled_from(
        [Design(brake=CONVEX), Design(motor=MOTOR), Design(brake=CONVEX, motor=MOTOR)]
    ),
    frac=st.floats(0.02, 0.9),
)
@pytest.mark.slow
def test_fast_path_equals_casadi(tr, design, frac):
    # both exact on a convex current map: energies agree and the same constraints bind
    fast0 = allocate_optimal(design, tr, 0.0, method="fast")
    top = float(np.mean(tr.torque_nm**2))
    budget = fast0.metrics.pi_nm2 + frac * (top - fast0.metrics.pi_nm2)
    fast = allocate_optimal(design, tr, budget, method="fast")
    nlp = allocate_optimal(design, tr, budget, method="casadi")
    assert nlp.status == "optimal"
    e_f, e_n = fast.metrics.energy_j, nlp.metrics.energy_j
    assert abs(e_f - e_n) <= 1e-4 * max(e_f, e_n) + 1e-9
    active_f = fast.metrics.pi_nm2 >= budget * (1 - 1e-6)
    active_n = nlp.metrics.pi_nm2 >= budget * (1 - 1e-6)
    assert active_f == active_n == fast.info["budget_active"]
    if design.motor is not None:
        at_peak_f = np.abs(fast.motor_torque_nm) >= MOTOR.peak_torque_nm * (1 - 1e-6)
        at_peak_n = np.abs(nlp.motor_torque_nm) >= MOTOR.peak_torque_nm * (1 - 1e-4)
        assert at_peak_f.sum() == at_peak_n.sum()


@pytest.mark.slow
def test_fast_path_on_the_thesis_lord_curve_is_no_worse_than_casadi(root):
    from sbwopt.catalog import load_catalogs
    from sbwopt.trace import load_trace

    cat = load_catalogs([root / "catalogs/thesis.yaml"])
    tr = load_trace(root / "problems/thesis/iso3888-1_48kph_run2.csv")
    d = Design(
        spring=cat.spring("spring-0.102"),
        brake=cat.brake("LORD-RD-2069-01"),
        motor=cat.motor("BN34-25EN-01LH"),
    )
    fast = allocate_optimal(d, tr, 1e-3, method="fast")
    nlp = allocate_optimal(d, tr, 1e-3, method="casadi")
    # the NLP works on the convex envelope of the LORD map; the fast path is exact
    assert fast.metrics.energy_j <= nlp.metrics.energy_j * (1 + 1e-6)
    assert nlp.metrics.energy_j - fast.metrics.energy_j <= nlp.info["relaxation_gap_j"] + 1e-6
    assert fast.metrics.energy_j < allocate_heuristic(d, tr).metrics.energy_j


def _rms_motor(limit_nm: float) -> Motor:
    return Motor(
        id="rms",
        peak_torque_nm=2.0,
        torque_constant_nm_per_a=0.03,
        resistance_ohm=0.07,
        voltage_v=24.0,
        continuous_torque_nm=limit_nm,
        mass_kg=1.0,
        cost_usd=1.0,
    )


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tr=demand(n_max=40), frac=st.floats(0.05, 0.9), tight=st.floats(0.6, 0.99))
@pytest.mark.slow
def test_fast_path_with_an_rms_limit_equals_casadi(tr, frac, tight):
    # the RMS limit set below what the unlimited optimum uses, so that it binds
    top = float(np.mean(tr.torque_nm**2))
    free0 = allocate_optimal(Design(brake=CONVEX, motor=MOTOR), tr, 0.0, method="fast")
    budget = free0.metrics.pi_nm2 + frac * (top - free0.metrics.pi_nm2)
    free = allocate_optimal(Design(brake=CONVEX, motor=MOTOR), tr, budget, method="fast")
    assume(free.metrics.rms_motor_torque_nm > 2e-4)  # a rating of at least 1e-4 N·m
    design = Design(brake=CONVEX, motor=_rms_motor(tight * free.metrics.rms_motor_torque_nm))
    auto = allocate_optimal(design, tr, budget)
    nlp = allocate_optimal(design, tr, budget, method="casadi")
    assert auto.pi_budget_met == nlp.pi_budget_met
    assert auto.metrics.rms_motor_torque_nm <= design.motor.continuous_torque_nm * (1 + 1e-7)
    if nlp.pi_budget_met:
        assert auto.info["method"] == "fast"
        e_f, e_n = auto.metrics.energy_j, nlp.metrics.energy_j
        assert abs(e_f - e_n) <= 1e-4 * max(e_f, e_n) + 1e-9


def test_illinois_root_loop_known_answer():
    """f(x) = 2 − x³ on [0, 2]: the root is 2^(1/3).  Plain regula falsi keeps the end x = 0
    for dozens of steps on this convex f; the Illinois halving gets within 1e-13 in few."""
    from sbwopt.allocation.separable import _illinois

    seen: list[float] = []

    def probe(x):
        seen.append(x)
        fx = 2.0 - x**3
        return fx, fx > 0

    steps = _illinois(
        probe,
        0.0,
        2.0,
        2.0,
        -6.0,
        settled=lambda: bool(seen) and abs(2.0 - seen[-1] ** 3) < 1e-13,
        narrow=lambda xa, xb: xb - xa < 1e-15,
        max_steps=100,
    )
    assert seen[-1] == pytest.approx(2.0 ** (1 / 3), rel=1e-13)
    assert steps == len(seen) and steps < 15


def test_illinois_stops_where_the_probe_gives_up():
    from sbwopt.allocation.separable import _illinois

    calls = []

    def probe(x):
        calls.append(x)
        return None if len(calls) == 2 else (1.0 - x, x < 1.0)

    out = _illinois(
        probe, 0.0, 1.0, 3.0, -2.0, settled=lambda: False, narrow=lambda a, b: False, max_steps=50
    )
    assert out is None and len(calls) == 2


@pytest.mark.parametrize("eta", [1.0, 0.8])
@pytest.mark.parametrize("with_brake", [True, False])
def test_analytic_pi_slope_matches_finite_differences(simple_parts, eta, with_brake):
    """d log PI/d log μ from the closed forms against a central difference of PI(μ).

    A linear brake map and a motor whose bounds bind on some samples: PI(μ) is
    smooth between the μ where a sample changes regime, and h = 1e-6 in log μ
    stays inside one such piece here.
    """
    from sbwopt.allocation.problem import AllocationProblem
    from sbwopt.allocation.separable import _pi_log_slope, _Prepared, solve_for_multiplier
    from sbwopt.components import Transmission

    _, brake, motor = simple_parts
    rng = np.random.default_rng(11)
    n = 50
    omega = rng.normal(0.0, 2.0, n)
    tau = rng.normal(0.0, 2.5, n)
    tr = make_trace(np.cumsum(omega) * 0.01, omega, tau, dt=0.01)
    gear = Transmission(id="g", ratio=1.0, efficiency=eta)
    d = Design(brake=brake if with_brake else None, motor=motor, transmission=gear)
    p = AllocationProblem.build(d, tr, 1e-3)
    prep = _Prepared(p)
    h = 1e-6
    for mu in (0.3, 3.0, 40.0):
        m, t = solve_for_multiplier(p, mu, prep)
        got = _pi_log_slope(prep, mu / p.n, m, t, p.pi(m, t))
        up = p.pi(*solve_for_multiplier(p, mu * np.exp(h), prep))
        down = p.pi(*solve_for_multiplier(p, mu * np.exp(-h), prep))
        want = (np.log(up) - np.log(down)) / (2 * h)
        assert got < 0.0
        assert got == pytest.approx(want, rel=1e-5)


def test_least_error_only_where_the_budget_may_be_out_of_reach(simple_parts, monkeypatch):
    """Its PI is the demand's distance to what brake and motor add together, in closed
    form: a reachable budget is solved without computing the least-error allocation."""
    from sbwopt.allocation import separable
    from sbwopt.allocation.problem import AllocationProblem

    _, brake, motor = simple_parts
    tr = make_trace([0.0, 0.0, 0.0, 0.0], [1.0, -1.0, 1.0, 0.5], [0.0, 3.0, -4.0, 0.0])
    d = Design(brake=brake, motor=motor)
    calls = []
    real = separable.least_error
    monkeypatch.setattr(separable, "least_error", lambda p: calls.append(1) or real(p))
    # sample 1 asks 3 N·m, within the motor's 3 N·m; sample 2 asks −4 N·m while ω > 0,
    # where the passive brake can only add torque >= 0: −3 at best, least PI = 1²/4
    ok = separable.solve_separable(AllocationProblem.build(d, tr, 0.5))
    assert ok.pi_budget_met and ok.pi_nm2 <= 0.5 and not calls
    out = separable.solve_separable(AllocationProblem.build(d, tr, 0.2))
    assert calls and not out.pi_budget_met
    assert out.pi_nm2 == pytest.approx(0.25, rel=1e-12)


@pytest.mark.parametrize("eta", [None, 0.9])
def test_the_search_settles_close_to_the_budget_with_a_tiny_gap(root, eta):
    """Newton steps on log μ end with PI within 1e-12 of the budget and a certified gap
    below 1e-12 of the energy, on the thesis parts and LORD curve, direct and behind an
    N = 3, η = 0.9 stage (the two-sided case)."""
    from sbwopt.allocation.problem import AllocationProblem
    from sbwopt.allocation.separable import solve_separable
    from sbwopt.catalog import load_catalogs
    from sbwopt.components import Transmission
    from sbwopt.trace import load_trace

    cat = load_catalogs([root / "catalogs/thesis.yaml"])
    d = Design(
        spring=cat.spring("spring-0.102"),
        brake=cat.brake("LORD-RD-2069-01"),
        motor=cat.motor("BN34-25EN-01LH"),
        transmission=None if eta is None else Transmission(id="g", ratio=3.0, efficiency=eta),
    )
    for name in ("iso3888-1_48kph_run1", "iso3888-1_64kph_run2"):
        tr = load_trace(root / f"problems/thesis/{name}.csv")
        sol = solve_separable(AllocationProblem.build(d, tr, 1e-3))
        assert sol.pi_budget_met and sol.budget_active
        assert 1e-3 * (1 - 1e-12) <= sol.pi_nm2 <= 1e-3
        assert sol.duality_gap_j <= 1e-12 * sol.energy_j
