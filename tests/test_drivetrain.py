"""Drivetrain physics at the handwheel: known answers (docs/drivetrain.md).

(a) an explicit identity transmission (N = 1, η = 1, no inertia, no friction)
reproduces the drivetrain-free model exactly; (b) the least-copper ratio of a
motor-only design is N* = sqrt(rms τ_req/(J·rms α)); (c) η < 1 gives the
direction-dependent copper energy computed by hand; (d) the fast path equals
CasADi with random transmissions; (e) the supply energy by hand.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import make_trace
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from sbwopt.allocation import allocate_heuristic, allocate_optimal
from sbwopt.allocation.drivetrain import handwheel_accel_rad_s2
from sbwopt.components import Motor, MRBrake, Transmission
from sbwopt.design import Design
from sbwopt.metrics import METRIC_NAMES, supply_energy_j
from sbwopt.trace import Trace

IDENTITY = Transmission(id="one-to-one", ratio=1.0, efficiency=1.0)
SERIES = (
    "spring_torque_nm",
    "brake_torque_nm",
    "motor_torque_nm",
    "brake_current_a",
    "motor_current_a",
)


def _rated_motor() -> Motor:
    """A motor with every rating: peak, continuous (RMS), supply voltage and K_e."""
    return Motor(
        id="rated",
        peak_torque_nm=1.5,
        continuous_torque_nm=0.6,
        torque_constant_nm_per_a=0.05,
        resistance_ohm=0.1,
        voltage_v=24.0,
        back_emf_v_s_per_rad=0.05,
        mass_kg=1.0,
        cost_usd=100.0,
    )


def _hand_trace() -> Trace:
    rng = np.random.default_rng(3)
    n = 40
    omega = rng.normal(0.0, 2.0, n)
    omega[[0, 7, 20]] = 0.0
    theta = np.cumsum(omega) * 0.01
    tau = rng.normal(0.0, 1.0, n)
    return make_trace(theta, omega, tau, dt=0.01)


def _same_allocation(a, b) -> None:
    for name in SERIES:
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert a.metrics.to_dict() == b.metrics.to_dict()
    assert a.status == b.status and a.feasible == b.feasible
    assert a.violations == b.violations and a.pi_budget_met == b.pi_budget_met


def _identity_cases(parts, motor):
    spring, brake, _ = parts
    return [
        (Design(motor=motor), Design(motor=motor, transmission=IDENTITY)),
        (
            Design(spring=spring, brake=brake, motor=motor),
            Design(
                spring=spring,
                brake=brake,
                motor=motor,
                transmission=IDENTITY,
                brake_transmission=IDENTITY,
            ),
        ),
        (Design(brake=brake), Design(brake=brake, brake_transmission=IDENTITY)),
    ]


# ------------------------------------------------------------------ (a) identity is exact
@pytest.mark.parametrize("rated", [False, True])
def test_identity_transmission_reproduces_the_drivetrain_free_model(simple_parts, rated):
    motor = _rated_motor() if rated else simple_parts[2]
    tr = _hand_trace()
    for bare, geared in _identity_cases(simple_parts, motor):
        _same_allocation(allocate_heuristic(bare, tr), allocate_heuristic(geared, tr))
        for budget in (0.0, 0.05, 0.3):
            _same_allocation(
                allocate_optimal(bare, tr, budget), allocate_optimal(geared, tr, budget)
            )


@pytest.mark.slow
def test_identity_transmission_reproduces_the_thesis_numbers():
    from sbwopt.thesis.files import thesis_catalog, thesis_problem_traces

    cat = thesis_catalog()
    spring, brake = cat.spring("spring-0.102"), cat.brake("LORD-RD-2069-01")
    traces = [runs[0] for runs in thesis_problem_traces().values()]
    for mid in cat.motors:
        motor = cat.motor(mid)
        bare = Design(spring=spring, brake=brake, motor=motor)
        geared = Design(
            spring=spring,
            brake=brake,
            motor=motor,
            transmission=IDENTITY,
            brake_transmission=IDENTITY,
        )
        for tr in traces:
            _same_allocation(allocate_heuristic(bare, tr), allocate_heuristic(geared, tr))
            _same_allocation(allocate_optimal(bare, tr, 1e-3), allocate_optimal(geared, tr, 1e-3))
            _same_allocation(
                allocate_optimal(bare, tr, 1e-3, method="casadi"),
                allocate_optimal(geared, tr, 1e-3, method="casadi"),
            )


def test_direct_drive_design_ids_and_totals(simple_parts):
    spring, brake, motor = simple_parts
    belt = Transmission(id="belt", ratio=3.0, efficiency=0.9, mass_kg=0.25, cost_usd=12.0)
    plain = Design(spring=spring, brake=brake, motor=motor)
    assert plain.design_id == "k5+b2+m" and plain.transmission_id == "direct"
    assert plain.transmission_ratio == 1.0
    geared = Design(spring=spring, brake=brake, motor=motor, transmission=belt)
    assert geared.design_id == "k5+b2+m@belt" and geared.transmission_ratio == 3.0
    assert geared.cost_usd == plain.cost_usd + 12.0
    assert geared.mass_kg == pytest.approx(plain.mass_kg + 0.25)
    both = Design(brake=brake, brake_transmission=belt)
    assert both.design_id == "b2@belt" and both.transmission_id == ""
    assert np.isnan(both.transmission_ratio)


# --------------------------------------------------- (b) the least-copper ratio N*
def _sine_trace() -> tuple[Trace, float, float]:
    """Two periods of θ = A·sin(Ωt) with τ_req = T·sin(Ωt + 1): rms τ = T/√2, rms α = AΩ²/√2."""
    amp, big_omega, torque = 1.0, 2 * np.pi, 2.0
    t = np.linspace(0.0, 2.0, 4001)
    theta = amp * np.sin(big_omega * t)
    omega = amp * big_omega * np.cos(big_omega * t)
    tau = torque * np.sin(big_omega * t + 1.0)
    tr = Trace.from_arrays(t, theta, tau, omega, name="sine")
    return tr, torque / np.sqrt(2), amp * big_omega**2 / np.sqrt(2)


def test_copper_energy_against_ratio_is_least_at_the_pasch_seering_ratio():
    tr, rms_tau, rms_alpha = _sine_trace()
    j_rotor = 1e-3
    motor = Motor(
        id="m",
        peak_torque_nm=50.0,
        torque_constant_nm_per_a=0.05,
        resistance_ohm=0.1,
        rotor_inertia_kg_m2=j_rotor,
        mass_kg=1.0,
        cost_usd=100.0,
    )

    def energy(ratio: float, strategy: str) -> float:
        d = Design(motor=motor, transmission=Transmission(id="g", ratio=ratio, efficiency=1.0))
        if strategy == "heuristic":
            r = allocate_heuristic(d, tr)
        else:
            r = allocate_optimal(d, tr, 0.0)
        assert r.metrics.pi_nm2 < 1e-20  # the motor renders the demand exactly
        return r.metrics.energy_j

    n_star = np.sqrt(rms_tau / (j_rotor * rms_alpha))
    assert 5.0 < n_star < 10.0  # an interior optimum, not a bound
    for strategy in ("heuristic", "optimal"):
        best = minimize_scalar(
            lambda n, s=strategy: energy(n, s),
            bounds=(1.0, 40.0),
            method="bounded",
            options={"xatol": 1e-6},
        )
        assert best.x == pytest.approx(n_star, rel=2e-3)
        # the closed form on the samples (trapezoid weights, the trace's own α) is exact
        w = np.full(tr.n, tr.dt_s)
        w[[0, -1]] *= 0.5
        alpha = handwheel_accel_rad_s2(tr)
        n_exact = (np.dot(w, tr.torque_nm**2) / (j_rotor**2 * np.dot(w, alpha**2))) ** 0.25
        assert best.x == pytest.approx(n_exact, rel=1e-5)
    # and the energy rises on both sides
    assert energy(0.5 * n_star, "heuristic") > energy(n_star, "heuristic")
    assert energy(2.0 * n_star, "heuristic") > energy(n_star, "heuristic")


def test_handwheel_acceleration_is_the_derivative_of_the_rate():
    tr, _, _ = _sine_trace()
    alpha = handwheel_accel_rad_s2(tr)
    want = -((2 * np.pi) ** 2) * np.sin(2 * np.pi * tr.time_s)
    assert np.max(np.abs(alpha - want)) < 1e-3 * np.max(np.abs(want))


# ------------------------------------------------- (c) direction-dependent efficiency
def test_heuristic_energy_with_losses_by_hand(simple_parts):
    motor = simple_parts[2]  # K_t 0.05 N·m/A, R 0.1 Ω
    gear = Transmission(id="g", ratio=2.0, efficiency=0.8)
    tr = make_trace([0, 0, 0, 0], [1.0, 1.0, -1.0, 0.0], [0.0, 1.0, 1.0, -2.0])
    r = allocate_heuristic(Design(motor=motor, transmission=gear), tr)
    # τ_e = τ/(N·κ): sample 1 absorbs (κ = 1/η): 1/2.5 = 0.4; sample 2 drives (κ = η):
    # 1/1.6 = 0.625; sample 3 at standstill counts as absorbing: −2/2.5 = −0.8
    assert r.motor_current_a == pytest.approx([0.0, 8.0, 12.5, -16.0], rel=1e-12)
    # R·i² = 6.4, 15.625, 25.6 W; trapezoid weights 0.1, 0.1, 0.05 s
    assert r.metrics.energy_j == pytest.approx(0.64 + 1.5625 + 1.28, rel=1e-12)
    assert r.motor_torque_nm == pytest.approx(tr.torque_nm, abs=1e-15)
    assert r.metrics.pi_nm2 == pytest.approx(0.0, abs=1e-28)


@pytest.mark.parametrize("omega, energy", [(1.0, 0.1 * 6.4 * 1.96), (-1.0, 0.1 * 15.625 * 1.96)])
def test_optimal_energy_with_losses_by_hand(simple_parts, omega, energy):
    motor = simple_parts[2]
    gear = Transmission(id="g", ratio=2.0, efficiency=0.8)
    tr = make_trace([0, 0, 0], [omega] * 3, [0.0, 2.0, 0.0])
    r = allocate_optimal(Design(motor=motor, transmission=gear), tr, pi_max_nm2=0.12)
    # the budget fixes u = 1.4 N·m; the cost per u² is R/(K_t²·N²)·η² = 6.4 W/(N·m)² where
    # the motor absorbs (u·ω > 0) and R/(K_t²·N²)/η² = 15.625 W/(N·m)² where it drives
    assert r.motor_torque_nm[1] == pytest.approx(1.4, rel=1e-9)
    assert r.metrics.energy_j == pytest.approx(energy, rel=1e-9)
    cas = allocate_optimal(Design(motor=motor, transmission=gear), tr, 0.12, method="casadi")
    assert cas.metrics.energy_j == pytest.approx(energy, rel=1e-6)


def test_the_cheaper_side_is_taken(simple_parts):
    """With η < 1 the optimum may over- or under-shoot; each side's closed form decides."""
    _, brake, motor = simple_parts
    gear = Transmission(id="g", ratio=1.0, efficiency=0.5, friction_nm=0.2)
    tr = make_trace([0, 0, 0, 0, 0], [1, 1, -1, -1, 1], [0.0, 1.5, 0.8, -0.3, 0.0])
    d = Design(brake=brake, motor=motor, transmission=gear)
    fast = allocate_optimal(d, tr, 0.01)
    cas = allocate_optimal(d, tr, 0.01, method="casadi")
    assert fast.pi_budget_met and cas.pi_budget_met
    assert fast.metrics.energy_j == pytest.approx(cas.metrics.energy_j, rel=1e-6)
    # friction is felt: the motor path renders u + F·sgn(ω)
    assert fast.metrics.pi_nm2 == pytest.approx(0.01, rel=1e-6)


# --------------------------------------------------------- (d) fast path equals CasADi
@pytest.mark.slow
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    ratio=st.floats(1.0, 8.0),
    eta=st.floats(0.5, 1.0),
    j_in=st.sampled_from([0.0, 1e-5, 1e-4]),
    j_rotor=st.sampled_from([0.0, 2e-5]),
    friction=st.sampled_from([0.0, 0.05, 0.2]),
    brake_ratio=st.sampled_from([None, 1.5, 3.0]),
    frac=st.floats(0.05, 0.9),
    seed=st.integers(0, 2**16),
    cont=st.sampled_from([None, 0.05, 0.2]),
    top=st.sampled_from([None, 0.8]),
)
def test_fast_path_equals_casadi_with_transmissions(
    simple_parts, ratio, eta, j_in, j_rotor, friction, brake_ratio, frac, seed, cont, top
):
    spring, brake, _ = simple_parts
    motor = Motor(
        id="m",
        peak_torque_nm=3.0,
        continuous_torque_nm=cont,
        torque_constant_nm_per_a=0.05,
        resistance_ohm=0.1,
        rotor_inertia_kg_m2=j_rotor,
        mass_kg=1.0,
        cost_usd=100.0,
    )
    gear = Transmission(
        id="g",
        ratio=ratio,
        efficiency=eta,
        input_inertia_kg_m2=j_in,
        friction_nm=friction,
        max_output_torque_nm=top,
    )
    bgear = (
        None
        if brake_ratio is None
        else Transmission(id="bg", ratio=brake_ratio, efficiency=0.9, friction_nm=0.05)
    )
    rng = np.random.default_rng(seed)
    n = 14
    omega = rng.normal(0.0, 1.5, n)
    omega[rng.integers(0, n)] = 0.0
    theta = np.cumsum(omega) * 0.05
    tau = rng.normal(0.0, 1.2, n)
    tr = make_trace(theta, omega, tau, dt=0.05)
    d = Design(
        spring=spring, brake=brake, motor=motor, transmission=gear, brake_transmission=bgear
    )
    least = allocate_optimal(d, tr, 0.0).metrics.pi_nm2
    free = allocate_optimal(d, tr, 1e9).metrics.pi_nm2  # no current at all
    assume(free > least * 1.01 + 1e-9)
    budget = least + frac * (free - least)
    fast = allocate_optimal(d, tr, budget)  # the fast path, with ν on the RMS limit
    assert fast.info["method"] == "fast"
    cas = allocate_optimal(d, tr, budget, method="casadi")
    assert cas.status.startswith("optimal")
    assert fast.pi_budget_met == cas.pi_budget_met
    assert fast.metrics.energy_j == pytest.approx(cas.metrics.energy_j, rel=1e-4, abs=1e-9)
    # the fast path is exact: never above the NLP beyond its tolerance
    assert fast.metrics.energy_j <= cas.metrics.energy_j * (1 + 1e-6) + 1e-12


def test_fast_path_equals_casadi_on_one_geared_hybrid(simple_parts):
    spring, brake, motor = simple_parts
    gear = Transmission(id="g", ratio=3.0, efficiency=0.7, input_inertia_kg_m2=1e-4)
    bgear = Transmission(id="bg", ratio=2.0, efficiency=0.9, friction_nm=0.05)
    tr = _hand_trace()
    d = Design(
        spring=spring, brake=brake, motor=motor, transmission=gear, brake_transmission=bgear
    )
    fast = allocate_optimal(d, tr, 0.05, method="fast")
    cas = allocate_optimal(d, tr, 0.05, method="casadi")
    assert fast.pi_budget_met and cas.pi_budget_met
    assert fast.metrics.energy_j == pytest.approx(cas.metrics.energy_j, rel=1e-4)
    assert fast.metrics.pi_nm2 == pytest.approx(0.05, rel=1e-6)


# --------------------------------------------------------------- (e) supply energy
def test_supply_energy_by_hand():
    motor = Motor(
        id="m",
        peak_torque_nm=3.0,
        torque_constant_nm_per_a=0.05,
        resistance_ohm=0.1,
        back_emf_v_s_per_rad=0.05,
        drive_efficiency=0.5,
        standby_power_w=1.0,
        mass_kg=1.0,
        cost_usd=100.0,
    )
    gear = Transmission(id="g", ratio=2.0, efficiency=1.0)
    tr = make_trace([0, 0, 0, 0], [20.0, 20.0, -1.0, 0.0], [0.0, 0.1, 1.0, -2.0])
    r = allocate_heuristic(Design(motor=motor, transmission=gear), tr)
    # i = τ/(N·K_t) = 0, 1, 10, −20 A; R·i² = 0, 0.1, 10, 40 W; ω_m = N·ω = 40, 40, −2, 0
    assert r.motor_current_a == pytest.approx([0.0, 1.0, 10.0, -20.0], rel=1e-12)
    # sample 1 absorbs K_e·ω_m·i = 2 W > its 0.1 W copper loss: counts 0, no credit;
    # sample 2 delivers −K_e·ω_m·i = 1 W of work: 10 + 1 = 11 W; sample 3 at rest: 40 W
    drawn = 0.1 * 11.0 + 0.05 * 40.0  # trapezoid: 3.1 J
    want = drawn / 0.5 + 1.0 * 0.3  # drive efficiency 0.5, 1 W standby for 0.3 s
    assert r.metrics.supply_energy_j == pytest.approx(want, rel=1e-12)
    assert r.metrics.energy_j == pytest.approx(0.1 * 0.1 + 0.1 * 10.0 + 0.05 * 40.0, rel=1e-12)
    # the function itself, vectorised over two drives
    two = supply_energy_j(
        np.vstack([r.motor_current_a, r.motor_current_a]),
        np.array([0.1, 0.1]),
        tr.dt_s,
        back_emf_v_s_per_rad=np.array([0.05, 0.0]),
        speed_rad_s=2.0 * tr.steer_rate_rad_s,
    )
    assert two == pytest.approx([drawn, 0.01 + 1.0 + 2.0], rel=1e-12)


def test_brake_supply_energy_by_hand():
    brake = MRBrake(
        id="b",
        coil_resistance_ohm=10.0,
        max_current_a=1.0,
        curve={"current_a": [0.0, 1.0], "torque_nm": [0.0, 2.0]},
        drive_efficiency=0.8,
        standby_power_w=0.5,
        mass_kg=1.0,
        cost_usd=50.0,
    )
    tr = make_trace([0, 0, 0], [1.0, 1.0, 1.0], [0.0, 1.0, 0.0])
    r = allocate_heuristic(Design(brake=brake), tr)
    # 0.5 A in the middle sample: 2.5 W for 0.1 s, through an 80 % drive, plus 0.5 W for 0.2 s
    assert r.metrics.energy_j == pytest.approx(0.25, rel=1e-12)
    assert r.metrics.supply_energy_j == pytest.approx(0.25 / 0.8 + 0.1, rel=1e-12)


def test_supply_energy_follows_energy_in_the_metric_list():
    k = METRIC_NAMES.index("energy_j")
    assert METRIC_NAMES[k + 1] == "supply_energy_j"


# ------------------------------------------------------------ Design.from_catalog
CATALOG = """\
motors:
  - {id: m1, peak_torque_nm: 3, torque_constant_nm_per_a: 0.05, resistance_ohm: 0.1,
     mass_kg: 1, cost_usd: 100}
  - {id: m2, peak_torque_nm: 3, torque_constant_nm_per_a: 0.05, resistance_ohm: 0.1,
     mass_kg: 1, cost_usd: 100}
brakes:
  - id: b1
    coil_resistance_ohm: 10
    max_current_a: 1
    curve: {current_a: [0, 1], torque_nm: [0, 2]}
    mass_kg: 1
    cost_usd: 50
transmissions:
  - {id: belt-3, ratio: "3:1", efficiency: "90 %", mass_kg: 0.2, cost_usd: 15}
  - {id: head-6, ratio: 6, efficiency: 0.8, motors: [m1]}
"""


@pytest.fixture
def geared_catalog(tmp_path):
    from sbwopt import load_catalogs

    path = tmp_path / "parts.yaml"
    path.write_text(CATALOG)
    return load_catalogs([path])


def test_from_catalog_pairs_motor_and_transmission(geared_catalog):
    d = Design.from_catalog(
        geared_catalog, brake="b1", motor="m1", transmission="head-6", brake_transmission="belt-3"
    )
    assert d.design_id == "b1@belt-3+m1@head-6"
    assert d.transmission_id == "head-6" and d.transmission_ratio == 6.0
    assert d.cost_usd == pytest.approx(100 + 50 + 15)
    direct = Design.from_catalog(geared_catalog, motor="m2", transmission="direct")
    assert direct.design_id == "m2" and direct.transmission_id == "direct"


def test_from_catalog_errors_name_the_fix(geared_catalog):
    from sbwopt.errors import CatalogError, UsageError

    with pytest.raises(CatalogError, match="belt-3"):  # the close id is offered
        Design.from_catalog(geared_catalog, motor="m1", transmission="belt3")
    with pytest.raises(UsageError, match="without a motor"):
        Design.from_catalog(geared_catalog, brake="b1", transmission="belt-3")
    with pytest.raises(UsageError, match="without a brake"):
        Design.from_catalog(geared_catalog, motor="m1", brake_transmission="belt-3")
    with pytest.raises(CatalogError) as err:
        Design.from_catalog(geared_catalog, motor="m2", transmission="head-6")
    text = str(err.value)
    assert "motors list: m1" in text and "direct, belt-3" in text


# ------------------------------------------------------------ the brake's stage
def test_brake_behind_a_stage_by_hand(simple_parts):
    _, brake, _ = simple_parts  # 2 N·m/A, 10 Ω, 1 A
    stage = Transmission(id="bs", ratio=2.0, efficiency=0.8, friction_nm=0.1)
    tr = make_trace([0, 0, 0], [1.0, 1.0, 1.0], [0.0, 1.1, 0.0])
    r = allocate_heuristic(Design(brake=brake, brake_transmission=stage), tr)
    # c_b = N/η = 2.5: the stage's 0.1 N·m friction is felt, the brake adds the other
    # 1.0 N·m with 0.4 N·m at its shaft, i.e. 0.2 A
    assert r.brake_current_a[1] == pytest.approx(0.2, rel=1e-12)
    assert r.brake_torque_nm == pytest.approx([0.1, 1.1, 0.1], rel=1e-12)
    opt = allocate_optimal(Design(brake=brake, brake_transmission=stage), tr, 0.0)
    assert opt.brake_current_a == pytest.approx([0.0, 0.2, 0.0], abs=1e-12)
    assert opt.metrics.pi_nm2 == pytest.approx(0.01 * 2 / 3, rel=1e-9)  # friction at the ends


def _lagrangian_per_sample(p, half, mu, m, t):
    """Per sample, w·(R_b·G(m)² + a·u²) + (μ/n)·(e − s·m − u)² with the side's cost a."""
    i_b = p.brake_current(m)
    res = p.e - p.s * m - t
    return p.w * (p.r_brake * i_b**2 + half.alpha * t**2) + mu / p.n * res**2


@pytest.mark.parametrize("eta", [0.9, 0.6])
@pytest.mark.parametrize("mu", [1e-2, 1.0, 30.0, 1e4])
def test_two_sided_one_pass_is_the_better_of_the_two_sides(eta, mu):
    """Both sides of u = 0 in one pass equal each side solved on its own, better one kept.

    Each side's problem (its cost and bounds, :meth:`AllocationProblem.half`) is solved
    by the one-sided closed forms; per sample the side of least Lagrangian is the
    two-sided minimiser.  The thesis LORD curve (15 points, not convex) and a motor
    with a voltage limit make many samples switch sides and hit bounds.
    """
    from sbwopt.allocation.problem import AllocationProblem
    from sbwopt.allocation.separable import solve_for_multiplier
    from sbwopt.catalog import load_catalogs
    from sbwopt.trace import load_trace

    root = __import__("pathlib").Path(__file__).resolve().parents[1]
    cat = load_catalogs([root / "catalogs/thesis.yaml"])
    tr = load_trace(root / "problems/thesis/iso3888-1_64kph_run2.csv")
    d = Design(
        spring=cat.spring("spring-0.102"),
        brake=cat.brake("LORD-RD-2069-01"),
        motor=cat.motor("BN34-25EN-01LH"),
        transmission=Transmission(id="g", ratio=3.0, efficiency=eta),
    )
    p = AllocationProblem.build(d, tr, 1e-3)
    assert p.halves, "η < 1 makes a two-sided problem"
    m, t = solve_for_multiplier(p, mu)
    on_pos = t >= 0.0
    neg, pos = p.halves
    got = np.where(
        on_pos,
        _lagrangian_per_sample(p, pos, mu, m, t),
        _lagrangian_per_sample(p, neg, mu, m, t),
    )
    sides = []
    for h in p.halves:
        m_h, t_h = solve_for_multiplier(p.half(h), mu)
        v = _lagrangian_per_sample(p, h, mu, m_h, t_h)
        sides.append(np.where(h.empty, np.inf, v))
    want = np.minimum(*sides)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-15)
    # and the point is allowed: its side's bounds hold
    lo = np.where(on_pos, pos.t_lo, neg.t_lo)
    hi = np.where(on_pos, pos.t_hi, neg.t_hi)
    assert np.all((t >= lo - 1e-12) & (t <= hi + 1e-12))
    assert 0 < on_pos.mean() < 1  # both sides are used


# ------------------------------------------------------------ backlash as a design metric
def test_design_backlash_is_the_lash_of_both_stages(simple_parts):
    from sbwopt.allocation.drivetrain import design_backlash_deg

    spring, brake, motor = simple_parts
    lash = Transmission(id="lash", ratio=2.0, efficiency=1.0, backlash_deg=0.2)
    brake_lash = Transmission(id="blash", ratio=1.5, efficiency=1.0, backlash_deg="6 arcmin")
    tight = Transmission(id="tight", ratio=2.0, efficiency=1.0)  # no backlash figure
    assert design_backlash_deg(Design(spring=spring, brake=brake, motor=motor)) == 0.0
    assert design_backlash_deg(Design(motor=motor, transmission=tight)) == 0.0
    assert design_backlash_deg(Design(motor=motor, transmission=lash)) == 0.2
    both = Design(brake=brake, motor=motor, transmission=lash, brake_transmission=brake_lash)
    assert design_backlash_deg(both) == pytest.approx(0.2 + 0.1, rel=1e-12)
    # and every allocation reports it with the other design metrics
    tr = _hand_trace()
    assert allocate_heuristic(both, tr).metrics.backlash_deg == pytest.approx(0.3, rel=1e-12)
    assert allocate_heuristic(Design(motor=motor), tr).metrics.backlash_deg == 0.0
    assert METRIC_NAMES[-3:] == ("cost_usd", "mass_kg", "backlash_deg")


BACKLASH_CATALOG = """\
motors:
  - {id: m, peak_torque_nm: 5, torque_constant_nm_per_a: 0.05, resistance_ohm: 0.1,
     mass_kg: 1, cost_usd: 100}
brakes:
  - id: b
    coil_resistance_ohm: 10
    max_current_a: 1
    curve: {current_a: [0, 1], torque_nm: [0, 2]}
    mass_kg: 1
    cost_usd: 50
transmissions:
  - {id: lash, ratio: 2, efficiency: 1, backlash_deg: 0.2}
  - {id: blash, ratio: 1.5, efficiency: 1, backlash_deg: 0.1}
"""


@pytest.mark.parametrize("strategy", ["heuristic", "optimal"])
def test_backlash_in_designs_csv_and_as_a_constraint(tmp_path, strategy):
    import pandas as pd

    from sbwopt import load_study, run_search

    src = tmp_path / "in"
    src.mkdir()
    (src / "parts.yaml").write_text(BACKLASH_CATALOG)
    n = 21
    t = np.arange(n) * 0.01
    pd.DataFrame(
        {
            "time_s": t,
            "steer_angle_rad": np.sin(3 * t),
            "steer_rate_rad_s": 3 * np.cos(3 * t),
            "torque_nm": 0.5 * np.cos(5 * t) - 0.2,
        }
    ).to_csv(src / "p.csv", index=False)
    allocation = "{strategy: heuristic}" if strategy == "heuristic" else "{strategy: optimal}"
    (src / "s.yaml").write_text(
        "name: lash\nproblems: [p.csv]\ncatalogs: [parts.yaml]\n"
        "design_space: {springs: none, transmissions: [lash], brake_transmissions: [blash]}\n"
        f"allocation: {allocation}\nobjectives: [cost_usd, energy_j]\n"
        "constraints: {backlash_deg: {max: 0.1}}\n"
    )
    result = run_search(load_study(src / "s.yaml"))
    result.write(tmp_path / "out")
    df = pd.read_csv(tmp_path / "out" / "designs.csv").set_index("design_id")
    want = {
        "b": 0.0,
        "b@blash": 0.1,
        "m": 0.0,
        "m@lash": 0.2,
        "b+m": 0.0,
        "b+m@lash": 0.2,
        "b@blash+m": 0.1,
        "b@blash+m@lash": 0.3,
    }
    assert sorted(df.index) == sorted(want)
    for design_id, lash in want.items():
        assert df.loc[design_id, "backlash_deg"] == pytest.approx(lash, rel=1e-12, abs=0.0)
        # every design is rated here: the constraint alone decides feasibility
        assert bool(df.loc[design_id, "rated"])
        assert bool(df.loc[design_id, "feasible"]) == (lash <= 0.1), design_id
    assert not df.loc[list(df.index[df.backlash_deg > 0.1]), "pareto"].any()


# ------------------------------------------------------------ the SBW handwheel's inertia
def _ramp_trace(torque_nm: float, n: int = 101, dt: float = 0.01) -> Trace:
    """θ = (t + dt)², ω = 2(t + dt) > 0: α = 2 rad/s² exactly (the central and one-sided
    differences of a straight line are exact), with a constant τ_req."""
    t = np.arange(n) * dt + dt
    return make_trace(t**2, 2 * t, np.full(n, torque_nm), dt=dt)


@pytest.mark.parametrize("strategy", ["heuristic", "optimal"])
def test_handwheel_inertia_motor_only_energy_by_hand(simple_parts, strategy):
    from sbwopt import allocate

    _, _, motor = simple_parts  # K_t 0.05 N·m/A, R 0.1 Ω
    tr = _ramp_trace(1.04)
    pi = None if strategy == "heuristic" else 0.0
    d = Design(motor=motor)
    alpha = handwheel_accel_rad_s2(tr)
    np.testing.assert_allclose(alpha, 2.0, rtol=1e-12)
    duration = (tr.n - 1) * tr.dt_s  # 1 s
    # J_hw = 0.02 kg·m²: the rim takes 0.04 N·m, the motor renders 1.00 N·m: 20 A, 40 W
    r = allocate(d, tr, strategy, pi, handwheel_inertia_kg_m2=0.02)
    np.testing.assert_allclose(r.motor_current_a, 20.0, rtol=1e-12)
    assert r.metrics.energy_j == pytest.approx(0.1 * 20.0**2 * duration, rel=1e-12)
    assert r.metrics.pi_nm2 == pytest.approx(0.0, abs=1e-24)
    assert r.trace is tr and r.handwheel_inertia_kg_m2 == 0.02
    np.testing.assert_allclose(r.rendered_demand_nm, 1.0, rtol=1e-12)
    assert r.to_dict()["handwheel_inertia_kg_m2"] == 0.02
    # J_hw = 0 is today's model: 1.04 N·m, 20.8 A
    r0 = allocate(d, tr, strategy, pi)
    assert r0.metrics.energy_j == pytest.approx(0.1 * 20.8**2 * duration, rel=1e-12)
    assert allocate(d, tr, strategy, pi, handwheel_inertia_kg_m2=0.0).metrics == r0.metrics
    # τ_req = J_hw·α: the rim takes all of it and the motor has nothing to do
    rim = allocate(d, _ramp_trace(0.04), strategy, pi, handwheel_inertia_kg_m2=0.02)
    assert np.max(np.abs(rim.motor_current_a)) < 1e-12
    assert rim.metrics.energy_j < 1e-24 and rim.metrics.pi_nm2 < 1e-24


def test_handwheel_inertia_pi_compares_what_the_driver_feels(simple_parts):
    from sbwopt import allocate

    spring, brake, motor = simple_parts  # k 5 N·m/rad; brake 2 N·m/A
    tr = _ramp_trace(1.04)
    theta = np.asarray(tr.steer_angle_rad)
    # spring only: the driver feels k·θ + J_hw·α, against τ_req
    r = allocate(Design(spring=spring), tr, handwheel_inertia_kg_m2=0.02)
    assert r.metrics.pi_nm2 == pytest.approx(np.mean((1.04 - 5.0 * theta - 0.04) ** 2), 1e-12)
    # 0.03 N·m against a rim that takes 0.04 N·m: the parts must push 0.01 N·m while the
    # wheel turns (P < 0), so the rule runs the motor (−0.2 A) and not the brake
    d = Design(brake=brake, motor=motor)
    with_rim = allocate(d, _ramp_trace(0.03), handwheel_inertia_kg_m2=0.02)
    np.testing.assert_allclose(with_rim.motor_current_a, -0.2, rtol=1e-10)
    assert not with_rim.brake_current_a.any()
    # without the rim the brake makes all 0.03 N·m (0.015 A) and the motor rests
    bare = allocate(d, _ramp_trace(0.03))
    np.testing.assert_allclose(bare.brake_current_a, 0.015, rtol=1e-12)
    assert not bare.motor_current_a.any()


@pytest.mark.parametrize(
    "strategy, kwargs",
    [
        ("heuristic", {}),
        ("optimal", {"pi_max_nm2": 1e-3}),
        ("optimal", {"pi_max_nm2": 1e-3, "method": "casadi"}),
        ("heuristic", {"brake_lag": True}),
    ],
)
def test_handwheel_inertia_is_the_allocation_of_the_rendered_demand(
    simple_parts, strategy, kwargs
):
    """Every strategy allocates τ_req − J_hw·α, and the PI of the result is that of the
    driver's feel τ_sbw + J_hw·α against τ_req."""
    from sbwopt import allocate
    from sbwopt.allocation.drivetrain import rendered_demand

    spring, brake, motor = simple_parts
    brake = brake.model_copy(update={"response_time_s": 0.02})
    stage = Transmission(id="g", ratio=3.0, efficiency=0.9, input_inertia_kg_m2=1e-5)
    d = Design(spring=spring, brake=brake, motor=motor, transmission=stage)
    tr = _hand_trace()
    j_hw = 0.03
    got = allocate(d, tr, strategy, handwheel_inertia_kg_m2=j_hw, **kwargs)
    shifted = rendered_demand(tr, j_hw)
    np.testing.assert_array_equal(
        shifted.torque_nm, tr.torque_nm - j_hw * handwheel_accel_rad_s2(tr)
    )
    want = allocate(d, shifted, strategy, **kwargs)
    for name in SERIES:
        np.testing.assert_array_equal(getattr(got, name), getattr(want, name), err_msg=name)
    assert got.metrics == want.metrics
    assert (got.status, got.feasible, got.violations) == (
        want.status,
        want.feasible,
        want.violations,
    )
    felt = got.sbw_torque_nm + j_hw * handwheel_accel_rad_s2(tr)
    assert got.metrics.pi_nm2 == pytest.approx(np.mean((tr.torque_nm - felt) ** 2), rel=1e-12)
    assert got.metrics.pi_nm2 != allocate(d, tr, strategy, **kwargs).metrics.pi_nm2


@pytest.mark.parametrize("value", [-0.01, 1.5, float("nan"), True, "0.02"])
def test_handwheel_inertia_out_of_range_is_refused(simple_parts, value):
    from sbwopt import allocate
    from sbwopt.errors import UsageError

    with pytest.raises(UsageError, match="handwheel_inertia_kg_m2") as err:
        allocate(Design(motor=simple_parts[2]), _hand_trace(), handwheel_inertia_kg_m2=value)
    assert "0 to 1 kg·m²" in str(err.value)


def test_study_handwheel_inertia_reaches_every_design(tmp_path, root):
    from sbwopt import allocate, load_study, run_search
    from sbwopt.catalog import load_catalogs
    from sbwopt.errors import SbwoptError
    from sbwopt.trace import load_trace

    problem = root / "problems/thesis/iso3888-1_48kph_run1.csv"
    text = (
        f"name: rim\nproblems: [{problem}]\ncatalogs: [{root}/catalogs/thesis.yaml]\n"
        "design_space: {springs: none, brakes: none}\n"
        "allocation: {strategy: heuristic, handwheel_inertia_kg_m2: %s}\n"
        "objectives: [cost_usd, energy_j]\n"
    )
    (tmp_path / "s.yaml").write_text(text % "0.03")
    result = run_search(load_study(tmp_path / "s.yaml"))
    designs = result.designs.set_index("motor_id")
    cat = load_catalogs([root / "catalogs/thesis.yaml"])
    tr = load_trace(problem)
    for motor_id in cat.motors:
        want = allocate(Design(motor=cat.motor(motor_id)), tr, handwheel_inertia_kg_m2=0.03)
        bare = allocate(Design(motor=cat.motor(motor_id)), tr)
        got = designs.loc[motor_id, "energy_j"]
        assert got == pytest.approx(want.metrics.energy_j, rel=1e-12)
        assert got != pytest.approx(bare.metrics.energy_j, rel=1e-6)
    # the chosen design's time series (chosen/*.csv, the report) are allocated with the rim too
    (chosen,) = result.allocations()
    assert chosen.handwheel_inertia_kg_m2 == 0.03
    assert chosen.metrics.energy_j == pytest.approx(
        designs.loc[chosen.design.motor.id, "energy_j"], rel=1e-12
    )
    for bad, words in (("1.5", "must be <= 1"), ("-0.1", "must be >= 0"), ("true", "number")):
        (tmp_path / "s.yaml").write_text(text % bad)
        with pytest.raises(SbwoptError, match="allocation.handwheel_inertia_kg_m2") as err:
            load_study(tmp_path / "s.yaml")
        assert words in str(err.value)


# ------------------------------------------------------------ the brake's rotor inertia
def test_brake_rotor_inertia_is_felt_by_hand(simple_parts):
    """A brake alone cannot cancel its rotor's inertia: on a ramp (α = 2 rad/s², ω > 0) with
    τ_req = 0 the driver feels J_b·α and nothing else (the brake rests, its drag is 0)."""
    _, brake, _ = simple_parts
    heavy = brake.model_copy(update={"rotor_inertia_kg_m2": 0.01})
    tr = _ramp_trace(0.0)
    for strategy, pi in (("heuristic", None), ("optimal", 0.0)):
        from sbwopt import allocate

        r = allocate(Design(brake=heavy), tr, strategy, pi)
        np.testing.assert_allclose(r.sbw_torque_nm, 0.02, rtol=1e-12)
        assert r.metrics.pi_nm2 == pytest.approx(0.02**2, rel=1e-12)
        assert not r.brake_current_a.any()
        # without the inertia the same design renders the zero demand exactly
        assert allocate(Design(brake=brake), tr, strategy, pi).metrics.pi_nm2 == 0.0


def test_brake_rotor_inertia_is_reflected_through_its_stage(simple_parts):
    """N_b²·J_rotor at the handwheel: a 3:1 stage makes a rotor of J look like 9·J, the same
    as a direct brake of rotor 9·J, and the motor of a hybrid cancels it (PI 0 on a ramp)."""
    from sbwopt import allocate

    _, brake, motor = simple_parts
    stage = Transmission(id="b3", ratio=3.0, efficiency=1.0)
    geared = Design(
        brake=brake.model_copy(update={"rotor_inertia_kg_m2": 1e-3}), brake_transmission=stage
    )
    direct = Design(brake=brake.model_copy(update={"rotor_inertia_kg_m2": 9e-3}))
    tr = _ramp_trace(0.0)
    a = allocate(geared, tr)
    b = allocate(direct, tr)
    np.testing.assert_allclose(a.sbw_torque_nm, 9e-3 * 2.0, rtol=1e-12)
    np.testing.assert_allclose(a.sbw_torque_nm, b.sbw_torque_nm, rtol=1e-12)
    # a hybrid: the motor pushes −J·α so the driver feels the zero demand
    hybrid = Design(brake=brake.model_copy(update={"rotor_inertia_kg_m2": 9e-3}), motor=motor)
    for strategy, pi in (("heuristic", None), ("optimal", 0.0)):
        r = allocate(hybrid, tr, strategy, pi)
        assert r.metrics.pi_nm2 == pytest.approx(0.0, abs=1e-20)
        np.testing.assert_allclose(r.motor_torque_nm, -0.018, rtol=1e-9)


def test_brake_rotor_inertia_in_the_search_equals_allocate(simple_parts):
    """The search's group evaluation (vectorised over motors) sees the brake's inertia as
    allocate() does."""
    from sbwopt import allocate
    from sbwopt.search.evaluate import AllocationSpec, evaluate_group

    spring, brake, motor = simple_parts
    heavy = brake.model_copy(update={"rotor_inertia_kg_m2": 4e-3})
    tr = _hand_trace()
    spec = AllocationSpec(strategy="heuristic")
    (ev,) = evaluate_group(spring, heavy, [motor], [0], [tr], [1.0], spec)
    want = allocate(Design(spring=spring, brake=heavy, motor=motor), tr)
    for name, value in want.metrics.to_dict().items():
        assert ev.metrics[name] == pytest.approx(value, rel=1e-12, abs=1e-15), name
    assert ev.metrics["energy_j"] != pytest.approx(
        allocate(Design(spring=spring, brake=brake, motor=motor), tr).metrics.energy_j, rel=1e-6
    )


def test_brake_rotor_inertia_out_of_range_is_refused(simple_parts):
    from pydantic import ValidationError

    _, brake, _ = simple_parts
    data = brake.model_dump()
    data["rotor_inertia_kg_m2"] = -1e-3
    with pytest.raises(ValidationError, match="rotor_inertia_kg_m2"):
        MRBrake(**data)


def test_brake_rotor_inertia_under_lag_is_felt_too(simple_parts):
    """The lagged heuristic carries the brake path's inertia like the lag-free one: on the ramp
    with τ_req = 0 the brake rests and the driver feels J_b·α = 0.02 N·m."""
    from sbwopt import allocate

    _, brake, _ = simple_parts
    heavy = brake.model_copy(update={"rotor_inertia_kg_m2": 0.01, "response_time_s": 0.05})
    r = allocate(Design(brake=heavy), _ramp_trace(0.0), brake_lag=True)
    np.testing.assert_allclose(r.sbw_torque_nm, 0.02, rtol=1e-12)


@settings(
    max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    seed=st.integers(0, 10_000),
    ratio=st.floats(1.0, 8.0),
    eta=st.floats(0.5, 1.0),
    eta_drive=st.floats(0.3, 1.0),
    standby=st.floats(0.0, 2.0),
    strategy=st.sampled_from(["heuristic", "optimal"]),
)
def test_supply_energy_is_at_least_copper_where_no_drive_regenerates(
    simple_parts, seed, ratio, eta, eta_drive, standby, strategy
):
    """supply_energy_j ≥ energy_j holds wherever no motor sample returns power (the driver
    never back-drives the motor): each sample's draw R·i² − K_e·ω_m·i is then at least its
    copper loss, and the drives' efficiency ≤ 1 and standby ≥ 0 only add.  Checked on the
    result's own time series, with the back-driven samples, where the inequality may fail by
    design (docs/drivetrain.md), bounded by the work the driver puts in."""
    from sbwopt import allocate

    _, brake, _ = simple_parts
    rng = np.random.default_rng(seed)
    n = 60
    omega = rng.normal(0.0, 3.0, n)
    theta = np.cumsum(omega) * 0.01
    tau = rng.normal(0.0, 1.0, n)
    tr = make_trace(theta, omega, tau, dt=0.01)
    motor = _rated_motor().model_copy(
        update={"drive_efficiency": eta_drive, "standby_power_w": standby, "voltage_v": None}
    )
    brake = brake.model_copy(update={"drive_efficiency": eta_drive})
    stage = Transmission(id="g", ratio=ratio, efficiency=eta)
    d = Design(brake=brake, motor=motor, transmission=stage)
    pi = None if strategy == "heuristic" else 1e-2
    r = allocate(d, tr, strategy, pi)
    i = np.asarray(r.motor_current_a)
    mech = motor.emf_constant_v_s_per_rad * ratio * omega * i  # power into the motor, W
    w = np.full(n, 0.01)
    w[[0, -1]] *= 0.5
    absorbed = float(np.dot(w, np.maximum(mech, 0.0)))
    m = r.metrics
    # in general: the supply is short of the copper by at most the work absorbed
    assert m.supply_energy_j >= m.energy_j - absorbed - 1e-12 * (1 + m.energy_j)
    if absorbed == 0.0:
        assert m.supply_energy_j >= m.energy_j * (1 - 1e-12)
