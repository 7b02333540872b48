"""The lagged allocation polished on the brake's exact (non-convex) map with CasADi/IPOPT."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import make_trace
from test_lag import DEAR_MOTOR, MOTOR, _brake, _trace

from sbwopt.allocation.lag import allocate_lagged_optimal, lag_response
from sbwopt.components import MRBrake
from sbwopt.design import Design

DT = 0.01


def _wiggly_brake() -> MRBrake:
    """A brake whose current rises slower, then faster, then slower again with torque."""
    return _brake(
        id="wiggly",
        curve={
            "current_a": [0.0, 0.3, 0.4, 0.7, 0.8, 1.0],
            "torque_nm": [0.0, 0.6, 1.0, 1.4, 1.8, 2.0],
        },
    )


def _poly5_brake() -> MRBrake:
    """τ(i) = 4i − 6i² + 4i³ on [0, 1] A: convex above 0.5 A, so its inverse is not."""
    return MRBrake(
        id="p5",
        coil_resistance_ohm=10.0,
        max_current_a=1.0,
        curve={"current_a": [0.0, 0.5, 1.0], "torque_nm": [0.0, 1.0, 2.0]},
        model="poly5",
        torque_from_current=[0.0, 0.0, 4.0, -6.0, 4.0, 0.0],
        current_from_torque=[0.0, 0.0, 0.0, 0.0, 0.5, 0.0],
        mass_kg=1.0,
        cost_usd=50.0,
    )


def _check_polished(design: Design, trace, budget: float, tc: float) -> None:
    r = allocate_lagged_optimal(design, trace, budget, time_constant_s=tc)
    plain = allocate_lagged_optimal(design, trace, budget, time_constant_s=tc, polish=False)
    info = r.info
    assert info["polish"] == "improved"
    assert plain.info["polish"] == "skipped: not asked"
    # the unpolished allocation is the convex program's, read on the true map
    assert info["unpolished_energy_j"] == pytest.approx(plain.metrics.energy_j, rel=1e-12)
    assert plain.metrics.energy_j > info["convex_energy_j"] * (1 + 1e-4)  # a real gap
    # convex value <= polished exact energy < unpolished exact energy
    assert r.metrics.energy_j == pytest.approx(info["polished_energy_j"], rel=1e-12)
    assert r.metrics.energy_j < info["unpolished_energy_j"]
    assert r.metrics.energy_j >= info["convex_energy_j"] * (1 - 1e-6)
    assert info["relaxation_gap_j"] == pytest.approx(
        r.metrics.energy_j - info["convex_energy_j"], abs=1e-9
    )
    assert r.pi_budget_met and r.feasible
    assert r.metrics.pi_nm2 <= budget * (1 + 1e-6)
    # the brake's torque is the lag of the commanded torques, signed by ω, on the output
    c = info["commanded_brake_torque_nm"]
    m = lag_response(c, trace.dt_s, tc, m0=design.brake.drag_torque_nm)
    moving = np.asarray(trace.steer_rate_rad_s) != 0
    np.testing.assert_allclose(
        r.brake_torque_nm[moving], np.sign(trace.steer_rate_rad_s[moving]) * m[moving], atol=1e-12
    )
    still = ~moving
    assert np.all(np.abs(r.brake_torque_nm[still]) <= m[still] + 1e-12)
    # the currents are the true map's at the commanded torques (pwl: the curve's inverse)
    if design.brake.model == "pwl":
        cur = np.interp(c, design.brake.curve.torque_array, design.brake.curve.current_array)
        np.testing.assert_allclose(r.brake_current_a, cur, atol=1e-12)
    # bounds
    assert np.all(c >= design.brake.drag_torque_nm - 1e-12)
    assert np.all(c <= design.brake.max_torque_nm + 1e-12)
    assert np.all(np.abs(r.motor_torque_nm) <= MOTOR.peak_torque_nm + 1e-9)


def test_polish_improves_a_wiggly_pwl_map():
    trace = _trace(120, seed=21)
    _check_polished(Design(brake=_wiggly_brake(), motor=MOTOR), trace, 1e-3, 0.05)


def test_polish_improves_a_non_convex_poly5_map():
    trace = _trace(120, seed=22)
    _check_polished(Design(brake=_poly5_brake(), motor=MOTOR), trace, 1e-3, 0.05)


def test_polish_respects_the_rms_rating():
    # a continuous rating that binds for the convex solution binds for the polish too
    trace = _trace(120, seed=21)
    loose = allocate_lagged_optimal(Design(brake=_wiggly_brake(), motor=MOTOR), trace, 1e-3, 0.05)
    rms = float(np.sqrt(np.mean(loose.motor_torque_nm**2)))
    motor = MOTOR.model_copy(update={"continuous_torque_nm": 0.8 * rms})
    design = Design(brake=_wiggly_brake(), motor=motor)
    _check_polished(design, trace, 1e-3, 0.05)
    r = allocate_lagged_optimal(design, trace, 1e-3, time_constant_s=0.05)
    assert np.sqrt(np.mean(r.motor_torque_nm**2)) <= 0.8 * rms * (1 + 1e-6)


def test_a_convex_map_is_not_polished_and_the_result_is_unchanged():
    trace = _trace(150, seed=23)
    design = Design(brake=_brake(), motor=MOTOR)  # saturating: current convex in torque
    r = allocate_lagged_optimal(design, trace, 1e-3, time_constant_s=0.05)
    plain = allocate_lagged_optimal(design, trace, 1e-3, time_constant_s=0.05, polish=False)
    assert r.info["polish"] == "skipped: convex map"
    assert r.info["polished_energy_j"] is None
    for name in ("brake_torque_nm", "motor_torque_nm", "brake_current_a", "motor_current_a"):
        assert np.array_equal(getattr(r, name), getattr(plain, name)), name
    assert r.metrics.to_dict() == plain.metrics.to_dict()
    assert r.info["exact_energy_j"] == r.info["unpolished_energy_j"]


def test_hand_case_without_lag_at_zero_budget():
    # without lag and with the demand rendered exactly, each sample minimises
    # f(c) = R·G(c)² + α·(e − c)² alone (R = α = 10, e = 1.5 N·m, the wheel turning).
    # G: 0.5 A/(N·m) up to 1 N·m (0.5 A), then 0.1 A/(N·m) up to 2 N·m (0.6 A): not convex.
    # Envelope Ĝ(c) = 0.3·c: c* = α·e/(0.09·R + α) = 15/10.9.
    # On G, the second segment: 0.2·R·(0.4 + 0.1·c) = 2·α·(e − c), c = 29.2/20.2 (in [1, 2]);
    # the first segment's stationary point 15/12.5 = 1.2 lies beyond it, so its best is c = 1
    # with f = 5, above the second's.
    n, dt = 3, 0.1
    brake = _brake(
        id="kinked",
        max_current_a=0.6,
        curve={"current_a": [0.0, 0.5, 0.6], "torque_nm": [0.0, 1.0, 2.0]},
    )
    trace = make_trace(np.zeros(n), np.ones(n), np.full(n, 1.5), dt=dt)
    design = Design(brake=brake, motor=DEAR_MOTOR)
    r = allocate_lagged_optimal(design, trace, 0.0, time_constant_s=0.0)
    weight = (n - 1) * dt  # trapezoid weights dt/2, dt, dt/2

    def f_exact(c: float) -> float:
        g = 0.5 * c if c <= 1.0 else 0.4 + 0.1 * c
        return 10.0 * g * g + 10.0 * (1.5 - c) ** 2

    c_env = 15.0 / 10.9
    c_opt = 29.2 / 20.2
    convex = weight * (10.0 * (0.3 * c_env) ** 2 + 10.0 * (1.5 - c_env) ** 2)
    assert r.info["convex_energy_j"] == pytest.approx(convex, rel=1e-6)
    assert r.info["unpolished_energy_j"] == pytest.approx(weight * f_exact(c_env), rel=1e-6)
    assert r.info["polish"] == "improved"
    # the NLP smooths the kink at 1 N·m over ε = 0.05 N·m: near c_opt its G is off by about
    # 0.4·ε²/(4·0.45) = 6e-4 A, which moves c by ~1e-3 N·m and the energy by its square
    assert r.metrics.energy_j == pytest.approx(weight * f_exact(c_opt), rel=1e-5)
    assert r.metrics.energy_j < weight * f_exact(c_env) * (1 - 1e-2)
    np.testing.assert_allclose(r.info["commanded_brake_torque_nm"], c_opt, atol=2e-3)
    np.testing.assert_allclose(r.brake_torque_nm + r.motor_torque_nm, 1.5, atol=1e-9)
    assert r.metrics.pi_nm2 <= 1e-12


def test_a_polish_ipopt_does_not_finish_keeps_the_convex_allocation(monkeypatch):
    from sbwopt.allocation import lag_polish

    monkeypatch.setitem(lag_polish.POLISH_OPTIONS, "ipopt.max_iter", 1)
    trace = _trace(120, seed=21)
    design = Design(brake=_wiggly_brake(), motor=MOTOR)
    r = allocate_lagged_optimal(design, trace, 1e-3, time_constant_s=0.05)
    plain = allocate_lagged_optimal(design, trace, 1e-3, time_constant_s=0.05, polish=False)
    assert r.info["polish"] == "failed: Maximum_Iterations_Exceeded"
    assert r.info["polished_energy_j"] is None
    for name in ("brake_torque_nm", "motor_torque_nm", "brake_current_a"):
        assert np.array_equal(getattr(r, name), getattr(plain, name)), name
    assert r.metrics.energy_j == plain.metrics.energy_j
