"""Brake lag and supply voltage: the recursion, the lagged optimal program and the heuristic."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import make_trace
from scipy.signal import lfilter

from sbwopt.allocation import allocate_heuristic, allocate_optimal
from sbwopt.allocation.lag import (
    allocate_lagged_heuristic,
    allocate_lagged_optimal,
    brake_current_cap_a,
    lag_coefficient,
    lag_free_bound_j,
    lag_response,
)
from sbwopt.components import Motor, MRBrake
from sbwopt.design import Design
from sbwopt.errors import UsageError

DT = 0.01


def _brake(**kw) -> MRBrake:
    """A saturating brake (convex current of torque): 1.5 N·m at 0.5 A, 2 N·m at 1 A, R 10 Ω."""
    args = {
        "id": "sat",
        "coil_resistance_ohm": 10.0,
        "max_current_a": 1.0,
        "curve": {"current_a": [0.0, 0.5, 1.0], "torque_nm": [0.0, 1.5, 2.0]},
        "mass_kg": 1.0,
        "cost_usd": 50.0,
    }
    args.update(kw)
    return MRBrake(**args)


def _linear_brake(**kw) -> MRBrake:
    """2 N·m/A, R 10 Ω, 1 A maximum, no drag."""
    return _brake(curve={"current_a": [0.0, 1.0], "torque_nm": [0.0, 2.0]}, **kw)


MOTOR = Motor(
    id="m",
    peak_torque_nm=3.0,
    torque_constant_nm_per_a=0.05,
    resistance_ohm=0.1,
    mass_kg=2.0,
    cost_usd=200.0,
)


def _trace(n: int = 300, seed: int = 0):
    """A smooth random manoeuvre of n samples at 100 Hz, starting and ending at rest."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * DT
    f = rng.uniform(0.3, 1.5, 3)
    ph = rng.uniform(0, 2 * np.pi, 3)
    fade = np.sin(np.pi * t / t[-1]) ** 2
    theta = fade * np.sum(0.3 * np.sin(2 * np.pi * f[:, None] * t + ph[:, None]), axis=0)
    omega = np.gradient(theta, DT)
    tau = 2.0 * theta + 0.4 * omega + 0.3 * np.sign(omega) * fade
    return make_trace(theta, omega, tau, dt=DT)


# ----------------------------------------------------------------------------- the recursion
def test_recursion_hand_computed():
    # dt = T·ln 2 gives a = 1/2: m_k = m_{k-1}/2 + c_k/2 from m_{-1} = 1
    a = lag_coefficient(0.1 * math.log(2.0), 0.1)
    assert a == pytest.approx(0.5, rel=1e-15)
    m = lag_response([2.0, 0.0, 4.0], 0.1 * math.log(2.0), 0.1, m0=1.0)
    np.testing.assert_allclose(m, [1.5, 0.75, 2.375], rtol=1e-14)


def test_step_response_closed_form():
    tc = 0.05
    a = math.exp(-DT / tc)
    m = lag_response(np.ones(200), DT, tc)
    k = np.arange(200)
    # the magnitude after k + 1 steps of a unit command from rest: 1 − a^(k+1)
    np.testing.assert_allclose(m, 1.0 - a ** (k + 1), rtol=1e-12, atol=1e-15)


def test_recursion_matches_a_plain_loop():
    rng = np.random.default_rng(3)
    c = rng.uniform(0, 5, 50)
    a = math.exp(-DT / 0.02)
    ref = np.empty(50)
    prev = 0.7
    for k in range(50):
        prev = a * prev + (1 - a) * c[k]
        ref[k] = prev
    np.testing.assert_allclose(lag_response(c, DT, 0.02, m0=0.7), ref, rtol=1e-13)


@pytest.mark.parametrize("tc", [None, 0.0, 1e-9])
def test_recursion_without_lag_is_the_command(tc):
    c = np.array([0.3, 2.0, 0.0, 1.25])
    assert np.array_equal(lag_response(c, DT, tc, m0=5.0), c)


def test_lag_coefficient_refuses_bad_values():
    with pytest.raises(UsageError, match="time_constant_s"):
        lag_coefficient(DT, -1.0)
    with pytest.raises(UsageError, match="dt_s"):
        lag_coefficient(0.0, 0.1)


def test_trapezoid_contraction_identity():
    # Σ w x² − Σ w (Lx)² equals the telescoped sum of squares of the module docstring
    rng = np.random.default_rng(1)
    n, a = 9, 0.6
    x = rng.normal(size=n)
    w = np.full(n, DT)
    w[[0, -1]] *= 0.5
    y = lfilter([1 - a], [1, -a], x)
    lhs = np.dot(w, x * x) - np.dot(w, y * y)
    d = np.diff(y)
    rhs = (
        a
        * DT
        / (1 - a) ** 2
        * (
            a * y[0] ** 2 / 2
            + np.sum(d[:-1] ** 2)
            + d[-1] ** 2 / 2
            + (1 - a) * (y[-2] ** 2 + y[-1] ** 2) / 2
        )
    )
    assert lhs == pytest.approx(rhs, rel=1e-12)
    assert lhs > 0


# ------------------------------------------------------------------------ optimal under lag
def test_vanishing_lag_reproduces_the_lag_free_optimum():
    trace = _trace(200)
    design = Design(brake=_brake(), motor=MOTOR)
    free = allocate_optimal(design, trace, 1e-3)
    lagged = allocate_lagged_optimal(design, trace, 1e-3, time_constant_s=1e-9)
    assert lagged.info["lag"] == 0.0
    assert lagged.pi_budget_met and free.pi_budget_met
    assert lagged.feasible
    assert lagged.metrics.energy_j == pytest.approx(free.metrics.energy_j, rel=1e-4)
    assert lagged.metrics.pi_nm2 <= 1e-3 * (1 + 1e-6)
    # a convex map: the program's value is the exact energy of its currents
    assert lagged.info["convex_energy_j"] == pytest.approx(lagged.metrics.energy_j, rel=1e-6)


def test_lag_free_bound_is_the_lag_free_optimum_for_a_convex_map():
    trace = _trace(200, seed=2)
    design = Design(brake=_brake(), motor=MOTOR)
    free = allocate_optimal(design, trace, 2e-3)
    assert lag_free_bound_j(design, trace, 2e-3) == pytest.approx(free.metrics.energy_j, rel=1e-6)


def _contraction_margin(n: int, a1: float, a2: float) -> float:
    """Largest eigenvalue of HᵀWH − W for the filter taking T2's commands to T1's."""
    theta = (1 - a2) / (1 - a1)
    eye = np.eye(n)
    h = lfilter([theta, -theta * a1], [1.0, -a2], eye, axis=0)
    w = np.full(n, 1.0)
    w[[0, -1]] = 0.5
    return float(np.linalg.eigvalsh(h.T @ (w[:, None] * h) - np.diag(w)).max())


@pytest.mark.parametrize(("seed", "n"), [(0, 100), pytest.param(4, 300, marks=pytest.mark.slow)])
def test_lagged_energy_is_bounded_below_and_grows_with_the_time_constant(seed, n):
    trace = _trace(n, seed=seed)
    design = Design(brake=_brake(), motor=MOTOR)
    budget = 1e-3
    free = allocate_optimal(design, trace, budget).metrics.energy_j
    bound = lag_free_bound_j(design, trace, budget)
    taus = [0.0, 0.005, 0.02, 0.05, 0.15, 0.5]
    energies = []
    for tc in taus:
        r = allocate_lagged_optimal(design, trace, budget, time_constant_s=tc)
        assert r.pi_budget_met, tc
        energies.append(r.metrics.energy_j)
        # the lower bound: proved for every time constant (Jensen + trapezoid contraction)
        assert r.metrics.energy_j >= free * (1 - 1e-6), tc
        assert r.metrics.energy_j >= bound * (1 - 1e-6), tc
    # monotone in T: H averages (Jensen) and contracts the weighted norm for this n
    poles = [lag_coefficient(DT, tc) for tc in taus]
    for a1, a2 in zip(poles, poles[1:], strict=False):
        assert _contraction_margin(trace.n, a1, a2) <= 0.0
    assert np.all(np.diff(energies) >= -1e-6 * max(energies)), energies
    assert energies[-1] > 1.2 * energies[0]  # the lag costs, here by a wide margin


@pytest.mark.slow
def test_lag_costs_energy_on_a_non_convex_map_but_not_below_the_envelope_bound(root):
    import sbwopt

    cat = sbwopt.load_catalogs(root / "catalogs/thesis.yaml")
    design = Design.from_catalog(cat, brake="LORD-RD-2069-01", motor="BN34-25EN-01LH")
    trace = _trace(200, seed=5)
    bound = lag_free_bound_j(design, trace, 1e-3)
    free = allocate_optimal(design, trace, 1e-3).metrics.energy_j
    r = allocate_lagged_optimal(design, trace, 1e-3, time_constant_s=0.05)
    assert r.pi_budget_met
    assert bound <= free * (1 + 1e-9)
    assert r.info["convex_energy_j"] >= bound * (1 - 1e-6)
    assert r.metrics.energy_j >= r.info["convex_energy_j"] * (1 - 1e-6)
    assert r.info["relaxation_gap_j"] == pytest.approx(
        r.metrics.energy_j - r.info["convex_energy_j"], abs=1e-9
    )


def test_default_time_constant_is_the_catalogue_response_time():
    trace = _trace(120, seed=6)
    design = Design(brake=_brake(response_time_s=0.04), motor=MOTOR)
    r = allocate_lagged_optimal(design, trace, 1e-3)
    assert r.info["time_constant_s"] == 0.04
    assert r.info["lag"] == pytest.approx(math.exp(-DT / 0.04), rel=1e-15)
    # the brake's torque is the lag of its commanded static torque, signed by ω
    c = r.info["commanded_brake_torque_nm"]
    m = lag_response(c, DT, 0.04, m0=0.0)
    moving = np.asarray(trace.steer_rate_rad_s) != 0
    np.testing.assert_allclose(
        r.brake_torque_nm[moving], np.sign(trace.steer_rate_rad_s[moving]) * m[moving], atol=1e-12
    )


# ------------------------------------------------------------------------- supply voltage
def test_supply_voltage_cap_binds_hand_case():
    # 5 V over 10 Ω: 0.5 A < 1 A, so at most 1 N·m; the demand (1.5 N·m, ω > 0) is out
    # of reach, every command at the cap is the unique least error, m_k = 1 − a^(k+1)
    n, tc = 40, 0.05
    brake = _linear_brake(supply_voltage_v=5.0)
    assert brake_current_cap_a(brake) == 0.5
    trace = make_trace(np.zeros(n), np.ones(n), np.full(n, 1.5), dt=DT)
    design = Design(brake=brake)
    a = math.exp(-DT / tc)
    k = np.arange(n)
    r = allocate_lagged_optimal(design, trace, 1e-3, time_constant_s=tc)
    assert r.pi_budget_met is False
    assert r.brake_current_a.max() <= 0.5 * (1 + 1e-12)  # the cap is never exceeded
    # the least energy within 1e-7 (relative) of the least error: commands within ~1e-5 of it
    np.testing.assert_allclose(r.brake_current_a, 0.5, atol=2e-5)
    np.testing.assert_allclose(r.brake_torque_nm, 1.0 - a ** (k + 1), atol=4e-5)
    assert r.metrics.energy_j == pytest.approx(10.0 * 0.25 * (n - 1) * DT, rel=1e-4)
    assert r.feasible
    # without lag the cap still holds the torque at 1 N·m
    r0 = allocate_lagged_optimal(design, trace, 1e-3, time_constant_s=0.0)
    np.testing.assert_allclose(r0.brake_torque_nm, 1.0, atol=1e-6)
    # the heuristic asks for 0.75 A; the supply gives 0.5 A
    h = allocate_lagged_heuristic(design, trace, time_constant_s=tc)
    np.testing.assert_allclose(h.brake_current_a, 0.5, rtol=1e-15)
    np.testing.assert_allclose(h.brake_torque_nm, 1.0 - a ** (k + 1), rtol=1e-12)


def test_supply_above_max_current_changes_nothing():
    brake = _linear_brake(supply_voltage_v=50.0)  # 5 A > 1 A
    assert brake_current_cap_a(brake) == 1.0


# ------------------------------------------------------------------------ heuristic under lag
def test_heuristic_without_lag_is_the_thesis_rule_exactly():
    trace = _trace(300, seed=7)
    design = Design(
        brake=_brake(curve={"current_a": [0.0, 1.0], "torque_nm": [0.2, 2.0]}), motor=MOTOR
    )
    base = allocate_heuristic(design, trace)
    lagged = allocate_lagged_heuristic(design, trace, time_constant_s=1e-9)
    for name in (
        "brake_torque_nm",
        "motor_torque_nm",
        "spring_torque_nm",
        "brake_current_a",
        "motor_current_a",
    ):
        assert np.array_equal(getattr(lagged, name), getattr(base, name)), name
    assert lagged.metrics.to_dict() == base.metrics.to_dict()


def test_heuristic_under_lag_keeps_its_currents_and_pays_in_pi():
    trace = _trace(300, seed=8)
    design = Design(brake=_brake(), motor=MOTOR)
    base = allocate_heuristic(design, trace)
    lagged = allocate_lagged_heuristic(design, trace, time_constant_s=0.1)
    assert np.array_equal(lagged.brake_current_a, base.brake_current_a)
    assert np.array_equal(lagged.motor_torque_nm, base.motor_torque_nm)
    assert lagged.metrics.energy_j == base.metrics.energy_j
    assert base.metrics.pi_nm2 < 1e-20  # the rule renders the demand exactly without lag
    assert lagged.metrics.pi_nm2 > 1e-3
    # the brake's torque is sgn(ω)·lag(map(i)) while the wheel turns
    m = lag_response(design.brake.torque_at_current_nm(base.brake_current_a), DT, 0.1)
    moving = np.asarray(trace.steer_rate_rad_s) != 0
    np.testing.assert_allclose(
        lagged.brake_torque_nm[moving],
        np.sign(trace.steer_rate_rad_s[moving]) * m[moving],
        rtol=1e-14,
    )


# ------------------------------------------------------------------------ without a brake
def test_no_brake_gives_the_lag_free_results():
    trace = _trace(200, seed=9)
    design = Design(motor=MOTOR)
    free = allocate_optimal(design, trace, 1e-3)
    lagged = allocate_lagged_optimal(design, trace, 1e-3, time_constant_s=0.2)
    assert np.array_equal(lagged.motor_torque_nm, free.motor_torque_nm)
    assert lagged.metrics.to_dict() == free.metrics.to_dict()
    h0 = allocate_heuristic(design, trace)
    h = allocate_lagged_heuristic(design, trace, time_constant_s=0.2)
    assert h.metrics.to_dict() == h0.metrics.to_dict()


# -------------------------------------------------- the supply's cap in the lag-free strategies
def _supplied_brake(volts: float | None = 5.0) -> MRBrake:
    """2 N·m/A up to 2 A, R 5 Ω: a 5 V supply caps it at 1 A, so at 2 N·m."""
    return MRBrake(
        id="supplied",
        coil_resistance_ohm=5.0,
        max_current_a=2.0,
        curve={"current_a": [0.0, 2.0], "torque_nm": [0.0, 4.0]},
        mass_kg=1.0,
        cost_usd=50.0,
        supply_voltage_v=volts,
    )


#: K_t 1 N·m/A, R 10 Ω: a motor torque costs 10 W per (N·m)²
DEAR_MOTOR = Motor(
    id="dear",
    peak_torque_nm=5.0,
    torque_constant_nm_per_a=1.0,
    resistance_ohm=10.0,
    mass_kg=1.0,
    cost_usd=1.0,
)


def _steady(n: int = 11, dt: float = 0.1):
    """3 N·m while the wheel turns at 1 rad/s for (n − 1)·dt = 1 s: the brake's quadrant."""
    return make_trace(np.zeros(n), np.ones(n), np.full(n, 3.0), dt=dt)


def test_supply_caps_the_heuristic_by_hand():
    # the rule asks 3 N·m (1.5 A); the supply gives 1 A, so 2 N·m: PI 1, energy 5·1²·1 s
    trace = _steady()
    r = allocate_heuristic(Design(brake=_supplied_brake()), trace)
    np.testing.assert_array_equal(r.brake_current_a, 1.0)
    np.testing.assert_array_equal(r.brake_torque_nm, 2.0)
    assert r.metrics.pi_nm2 == pytest.approx(1.0, rel=1e-15)
    assert r.metrics.energy_j == pytest.approx(5.0, rel=1e-14)
    assert r.feasible
    # without the supply the brake makes the demand: 1.5 A, 5·2.25·1 s
    free = allocate_heuristic(Design(brake=_supplied_brake(None)), trace)
    assert free.metrics.pi_nm2 == 0.0
    assert free.metrics.energy_j == pytest.approx(11.25, rel=1e-14)


@pytest.mark.parametrize("method", ["fast", "casadi"])
def test_supply_caps_the_optimal_allocation_by_hand(method):
    # unconstrained, 1.25·m² + 10·(3 − m)² is least at m = 8/3 N·m; the cap holds the brake
    # at 2 N·m (1 A) and the motor makes the other 1 N·m: 5 J + 10 J over 1 s (budget 0)
    trace = _steady()
    design = Design(brake=_supplied_brake(), motor=DEAR_MOTOR)
    if method == "fast":
        r = allocate_optimal(design, trace, 0.0, method="fast")
        np.testing.assert_allclose(r.motor_torque_nm, 1.0, rtol=1e-12)
        assert r.metrics.motor_energy_j == pytest.approx(10.0, rel=1e-12)
    fast = allocate_optimal(design, trace, 1e-4, method="fast")
    r = allocate_optimal(design, trace, 1e-4, method=method)
    assert r.info["method"] == method and r.pi_budget_met
    np.testing.assert_allclose(r.brake_current_a, 1.0, rtol=1e-7)
    np.testing.assert_allclose(r.brake_torque_nm, 2.0, rtol=1e-7)
    assert r.metrics.brake_energy_j == pytest.approx(5.0, rel=1e-7)
    assert r.metrics.energy_j == pytest.approx(fast.metrics.energy_j, rel=1e-7)
    # without the supply the brake takes more: well below 15 J
    free = allocate_optimal(Design(brake=_supplied_brake(None), motor=DEAR_MOTOR), trace, 1e-4)
    assert free.brake_torque_nm.max() > 2.5
    assert free.metrics.energy_j < 0.7 * r.metrics.energy_j


def test_the_lag_free_bound_respects_the_supply():
    # the bound is the capped lag-free optimum (convex map): the lagged program at T → 0
    trace = _steady()
    design = Design(brake=_supplied_brake(), motor=DEAR_MOTOR)
    bound = lag_free_bound_j(design, trace, 1e-4)
    assert bound == pytest.approx(allocate_optimal(design, trace, 1e-4).metrics.energy_j, rel=1e-6)
    lagged = allocate_lagged_optimal(design, trace, 1e-4, time_constant_s=0.0)
    assert lagged.metrics.energy_j == pytest.approx(bound, rel=1e-5)


# ------------------------------------------------------------------------ the dispatcher
def test_allocate_routes_a_lagging_brake_to_the_lag_module():
    from sbwopt.allocation import allocate

    trace = _trace(150, seed=11)
    design = Design(brake=_brake(response_time_s=0.05), motor=MOTOR)
    h = allocate(design, trace, "heuristic", brake_lag=True)
    ref_h = allocate_lagged_heuristic(design, trace)
    assert h.info["time_constant_s"] == 0.05
    np.testing.assert_array_equal(h.brake_torque_nm, ref_h.brake_torque_nm)
    assert h.metrics.pi_nm2 > allocate(design, trace, "heuristic").metrics.pi_nm2 + 1e-4
    o = allocate(design, trace, "optimal", 1e-3, brake_lag=True)
    ref_o = allocate_lagged_optimal(design, trace, 1e-3)
    assert o.info["method"] == "lagged_convex"
    assert o.metrics.to_dict() == ref_o.metrics.to_dict()
    # brake_lag=False, or a brake without a response time: the lag-free strategies
    assert allocate(design, trace, "optimal", 1e-3).info["method"] == "fast"
    plain = Design(brake=_brake(), motor=MOTOR)
    a = allocate(plain, trace, "heuristic", brake_lag=True)
    assert a.metrics.to_dict() == allocate_heuristic(plain, trace).metrics.to_dict()
    b = allocate(plain, trace, "optimal", 1e-3, brake_lag=True)
    assert b.info["method"] == "fast"
    with pytest.raises(UsageError, match="brake_lag"):
        allocate(design, trace, "heuristic", brake_lag="yes")  # type: ignore[arg-type]


# ---------------------------------------------------------------------- the study's setting
LAG_CATALOG = """
springs:
  - {id: k1, rate_nm_per_rad: 1.0, mass_kg: 0.5, cost_usd: 1.0}
brakes:
  - id: slow
    coil_resistance_ohm: 10.0
    max_current_a: 1.0
    curve: {current_a: [0.0, 0.5, 1.0], torque_nm: [0.0, 1.5, 2.0]}
    mass_kg: 1.0
    cost_usd: 50.0
    response_time_s: 0.05
  - id: quick
    coil_resistance_ohm: 10.0
    max_current_a: 1.0
    curve: {current_a: [0.0, 1.0], torque_nm: [0.0, 2.0]}
    mass_kg: 1.0
    cost_usd: 40.0
motors:
  - {id: m, peak_torque_nm: 3.0, torque_constant_nm_per_a: 0.05, resistance_ohm: 0.1,
     mass_kg: 2.0, cost_usd: 200.0}
"""


def _lag_study(tmp_path, allocation: str):
    import pandas as pd

    (tmp_path / "p").mkdir(exist_ok=True)
    for seed in (12, 13):
        tr = _trace(120, seed=seed)
        pd.DataFrame(
            {
                "time_s": tr.time_s,
                "steer_angle_rad": tr.steer_angle_rad,
                "steer_rate_rad_s": tr.steer_rate_rad_s,
                "torque_nm": tr.torque_nm,
            }
        ).to_csv(tmp_path / "p" / f"run{seed}.csv", index=False, float_format="%.17g")
    (tmp_path / "cat.yaml").write_text(LAG_CATALOG)
    path = tmp_path / "study.yaml"
    path.write_text(
        "name: lag\nproblems: [p/*.csv]\ncatalogs: [cat.yaml]\n"
        "design_space: {springs: all, brakes: all, motors: all}\n"
        f"allocation: {allocation}\n"
        "objectives: [cost_usd, energy_j, pi_nm2]\n"
    )
    return path


@pytest.mark.parametrize(
    ("strategy", "extra"),
    [("heuristic", ""), pytest.param("optimal", ", pi_max_nm2: 2.0e-3", marks=pytest.mark.slow)],
)
def test_a_study_with_brake_lag_equals_allocating_each_design_with_lag(tmp_path, strategy, extra):
    from sbwopt.allocation import allocate
    from sbwopt.metrics import aggregate_metrics
    from sbwopt.search.run import run_search
    from sbwopt.search.space import DesignSpace
    from sbwopt.study import load_study

    study = load_study(_lag_study(tmp_path, f"{{strategy: {strategy}{extra}, brake_lag: true}}"))
    assert study.config.allocation.brake_lag is True
    res = run_search(study)
    df = res.designs.set_index("design_id")
    space = DesignSpace.from_study(study)
    kw = {"pi_max_nm2": 2e-3} if strategy == "optimal" else {}
    # the optimal search starts each multiplier search from the previous motor's (1e-12 apart)
    rel = 1e-12 if strategy == "heuristic" else 1e-9
    lagged_ids = []
    for i in range(len(space)):
        design = space.design_at(i)
        if design.spring is None and design.brake is None and design.motor is None:
            continue
        results = [allocate(design, tr, strategy, **kw, brake_lag=True) for tr in study.traces]
        agg = aggregate_metrics([r.metrics for r in results], study.problem_weights)
        row = df.loc[design.design_id]
        for name in ("energy_j", "pi_nm2", "brake_energy_j", "motor_energy_j"):
            assert row[name] == pytest.approx(getattr(agg, name), rel=rel, abs=1e-15), (
                design.design_id,
                name,
            )
        if design.brake is not None and design.brake.id == "slow":
            lagged_ids.append(design.design_id)
    # the setting matters: without it, the slow brake's designs render the demand better
    plain = run_search(load_study(_lag_study(tmp_path, f"{{strategy: {strategy}{extra}}}")))
    p = plain.designs.set_index("design_id")
    assert len(lagged_ids) == 4
    if strategy == "heuristic":
        assert all(df.loc[d, "pi_nm2"] > p.loc[d, "pi_nm2"] + 1e-4 for d in lagged_ids)
    else:
        assert all(df.loc[d, "energy_j"] > p.loc[d, "energy_j"] for d in lagged_ids)
    quick = [d for d in df.index if "quick" in d]
    np.testing.assert_array_equal(df.loc[quick, "energy_j"], p.loc[quick, "energy_j"])


def test_brake_lag_is_in_the_study_and_its_journal_fingerprint(tmp_path):
    from sbwopt.search.run import _fingerprint, _spec
    from sbwopt.study import load_study
    from sbwopt.study.errors import StudyError

    off = load_study(_lag_study(tmp_path, "{strategy: heuristic}"))
    assert off.config.allocation.brake_lag is False and _spec(off, 1).brake_lag is False
    key_off = _fingerprint(off)
    on = load_study(_lag_study(tmp_path, "{strategy: optimal, brake_lag: true}"))
    assert _spec(on, 1).brake_lag is True and _spec(on, 1).strategy == "optimal"
    assert _fingerprint(on) != key_off
    # the same file read twice binds the same journal; only the setting differs here
    again = load_study(_lag_study(tmp_path, "{strategy: heuristic, brake_lag: false}"))
    assert again.config.model_dump(mode="json") == off.config.model_dump(mode="json")
    with pytest.raises(StudyError, match="brake_lag"):
        load_study(_lag_study(tmp_path, "{strategy: heuristic, brake_lag: sometimes}"))
