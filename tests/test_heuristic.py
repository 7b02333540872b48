"""The thesis sign-of-power heuristic on hand-computed traces."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import make_trace
from hypothesis import given, settings
from hypothesis import strategies as st

from sbwopt.allocation import allocate_heuristic
from sbwopt.design import Design
from sbwopt.errors import UsageError


def test_empty_design_is_refused():
    with pytest.raises(UsageError, match="at least one part"):
        Design()


def test_spring_only_by_hand(simple_parts):
    spring, _, _ = simple_parts
    tr = make_trace([0.0, 0.1, 0.2], [1.0, 1.0, 1.0], [0.0, 1.0, 1.0])
    r = allocate_heuristic(Design(spring=spring), tr)
    np.testing.assert_allclose(r.spring_torque_nm, [0.0, 0.5, 1.0])
    assert r.metrics.pi_nm2 == pytest.approx(0.25 / 3)
    assert r.metrics.energy_j == 0.0 and r.feasible and r.status == "ok"
    assert r.metrics.peak_spring_torque_nm == 1.0
    assert (r.metrics.cost_usd, r.metrics.mass_kg) == (1.0, 0.5)


def test_motor_only_currents_powers_energy(simple_parts):
    _, _, motor = simple_parts
    tau = [0.5, -1.0, 2.0, 0.0]
    tr = make_trace([0, 0, 0, 0], [1.0, 1.0, -1.0, 0.0], tau, dt=0.01)
    r = allocate_heuristic(Design(motor=motor), tr)
    np.testing.assert_array_equal(r.motor_torque_nm, tau)  # renders all torque
    np.testing.assert_allclose(r.motor_current_a, np.array(tau) / 0.05)  # i = τ/K_t
    np.testing.assert_allclose(r.motor_power_w, 0.1 * (np.array(tau) / 0.05) ** 2)  # P = R·i²
    p = 0.1 * (np.array(tau) / 0.05) ** 2
    # trapezoid: Δt·(Σp − (p0 + pn)/2)
    assert r.metrics.motor_energy_j == pytest.approx(0.01 * (p.sum() - 0.5 * (p[0] + p[-1])))
    assert r.metrics.pi_nm2 == 0.0 and r.metrics.motor_on_pct == 75.0


def test_brake_and_motor_quadrants_by_hand(simple_parts):
    _, brake, motor = simple_parts
    # samples: P>0 (brake), P<0 (motor), P>0 saturating the 2 N·m brake, ω=0 (brake holds)
    tr = make_trace([0, 0, 0, 0], [1.0, -1.0, -2.0, 0.0], [1.0, 0.5, -3.0, 0.4])
    r = allocate_heuristic(Design(brake=brake, motor=motor), tr)
    np.testing.assert_allclose(r.brake_torque_nm, [1.0, 0.0, -2.0, 0.4])
    np.testing.assert_allclose(r.motor_torque_nm, [0.0, 0.5, 0.0, 0.0])
    np.testing.assert_allclose(r.brake_current_a, [0.5, 0.0, 1.0, 0.2])  # τ/2 N·m/A
    np.testing.assert_allclose(r.brake_power_w, 10.0 * np.array([0.25, 0.0, 1.0, 0.04]))
    # only the saturated sample misses: (−3 − (−2))² / 4
    assert r.metrics.pi_nm2 == pytest.approx(0.25)
    assert r.metrics.brake_on_pct == 75.0 and r.metrics.motor_on_pct == 25.0
    assert r.feasible


def test_spring_brake_motor_by_hand(simple_parts):
    spring, brake, motor = simple_parts
    # θ = 0.2 rad → τ_s = 1; τ_aug = τ_req − 1
    tr = make_trace([0.2, 0.2, 0.2], [1.0, 1.0, -1.0], [1.5, 0.5, 2.0])
    r = allocate_heuristic(Design(spring=spring, brake=brake, motor=motor), tr)
    # τ_aug = 0.5 (P>0: brake), −0.5 (P<0: motor), 1.0 (P<0: motor)
    np.testing.assert_allclose(r.brake_torque_nm, [0.5, 0.0, 0.0])
    np.testing.assert_allclose(r.motor_torque_nm, [0.0, -0.5, 1.0])
    np.testing.assert_allclose(r.sbw_torque_nm, tr.torque_nm)
    assert r.metrics.pi_nm2 == pytest.approx(0.0, abs=1e-15)
    assert r.metrics.cost_usd == 251.0 and r.metrics.mass_kg == 3.5


def test_brake_only_leaves_negative_power_uncovered(simple_parts):
    _, brake, _ = simple_parts
    tr = make_trace([0, 0], [1.0, -1.0], [1.0, 1.0])
    r = allocate_heuristic(Design(brake=brake), tr)
    np.testing.assert_allclose(r.brake_torque_nm, [1.0, 0.0])
    assert r.metrics.pi_nm2 == pytest.approx(0.5)


def test_motor_over_its_peak_is_infeasible(simple_parts):
    _, _, motor = simple_parts
    tr = make_trace([0, 0, 0], [1.0, 1.0, 1.0], [1.0, -3.5, 2.0])
    r = allocate_heuristic(Design(motor=motor), tr)
    assert not r.feasible
    assert r.motor_torque_nm[1] == -3.5  # the thesis rule does not clamp
    assert "peak torque 3.500 N·m" in r.violations[0] and "3 N·m rating" in r.violations[0]
    assert r.to_dict()["feasible"] is False


def test_drag_brake(simple_parts):
    from sbwopt.components import MRBrake

    _, _, motor = simple_parts
    drag = MRBrake(
        id="d",
        coil_resistance_ohm=10.0,
        max_current_a=1.0,
        curve={"current_a": [0.0, 1.0], "torque_nm": [0.2, 2.2]},
        mass_kg=1.0,
        cost_usd=1.0,
    )
    # P>0 small demand (drag floor), P<0 (brake off but drags), ω=0 (holds exactly)
    tr = make_trace([0, 0, 0], [1.0, -1.0, 0.0], [0.1, 1.0, 0.1])
    r = allocate_heuristic(Design(brake=drag), tr)
    np.testing.assert_allclose(r.brake_torque_nm, [0.2, -0.2, 0.1])
    np.testing.assert_allclose(r.brake_current_a, [0.0, 0.0, 0.0])
    # with a motor, the motor covers the drag where it runs
    r2 = allocate_heuristic(Design(brake=drag, motor=motor), tr)
    np.testing.assert_allclose(r2.motor_torque_nm, [0.0, 1.2, 0.0])
    np.testing.assert_allclose(r2.sbw_torque_nm, [0.2, 1.0, 0.1])


def test_timeseries_columns(simple_parts):
    spring, brake, motor = simple_parts
    tr = make_trace([0.1, 0.2], [1.0, -1.0], [1.0, 1.0])
    df = allocate_heuristic(Design(spring=spring, brake=brake, motor=motor), tr).to_pandas()
    assert list(df.columns) == [
        "time_s",
        "torque_nm",
        "spring_torque_nm",
        "brake_torque_nm",
        "motor_torque_nm",
        "brake_current_a",
        "motor_current_a",
        "sbw_torque_nm",
    ]


finite = st.floats(-10, 10, allow_nan=False, allow_infinity=False)


@st.composite
def traces(draw):
    n = draw(st.integers(2, 40))
    theta = draw(st.lists(st.floats(-1, 1, allow_nan=False), min_size=n, max_size=n))
    omega = draw(st.lists(st.one_of(st.just(0.0), finite), min_size=n, max_size=n))
    tau = draw(st.lists(finite, min_size=n, max_size=n))
    return make_trace(theta, omega, tau)


@st.composite
def designs(draw, parts):
    spring, brake, motor = parts
    pick = draw(st.tuples(st.booleans(), st.booleans(), st.booleans()).filter(any))
    return Design(
        spring=spring if pick[0] else None,
        brake=brake if pick[1] else None,
        motor=motor if pick[2] else None,
    )


@settings(max_examples=150, deadline=None)
@given(data=st.data())
@pytest.mark.slow
def test_properties_exact_where_no_limit_binds_and_passive_brake(simple_parts, data):
    tr = data.draw(traces())
    design = data.draw(designs(simple_parts))
    r = allocate_heuristic(design, tr)
    omega = np.asarray(tr.steer_rate_rad_s)
    tau_aug = tr.torque_nm - design.spring_rate_nm_per_rad * tr.steer_angle_rad
    power = np.sign(tau_aug) * np.sign(omega)
    # the brake is passive and within its rating, always
    assert np.all(r.brake_torque_nm * omega >= 0.0)
    if design.brake is not None:
        assert np.all(np.abs(r.brake_torque_nm) <= design.brake.max_torque_nm + 1e-12)
        assert np.all(r.brake_current_a >= 0.0)
    # τ_sbw = τ_req wherever no limit binds
    if design.motor is not None and design.brake is None:
        exact = np.ones(tr.n, bool)
    elif design.motor is not None:
        exact = (power < 0) | (np.abs(tau_aug) <= design.brake.max_torque_nm)
    elif design.brake is not None:
        exact = (power >= 0) & (np.abs(tau_aug) <= design.brake.max_torque_nm)
    else:
        exact = np.zeros(tr.n, bool)
    np.testing.assert_allclose(r.sbw_torque_nm[exact], tr.torque_nm[exact], atol=1e-9)
    # motor currents are τ/K_t, powers R·i², row by row
    if design.motor is not None:
        np.testing.assert_allclose(r.motor_current_a, r.motor_torque_nm / 0.05)
        np.testing.assert_allclose(r.motor_power_w, 0.1 * r.motor_current_a**2)
    assert r.metrics.energy_j >= 0.0 and r.metrics.pi_nm2 >= 0.0
