"""The reference vehicle model: closed forms, torque terms, options and vehicle files."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from sbwopt.errors import UsageError, VehicleError
from sbwopt.vehicle import (
    HydraulicAssist,
    VehicleParams,
    handwheel_torque,
    load_vehicle,
    modes,
    respond,
    simulate_open_loop,
    state_space,
    steady_state,
)
from sbwopt.vehicle.params import kph_to_m_s

SPEEDS_KPH = (48, 64, 97)


@pytest.fixture
def car() -> VehicleParams:
    return VehicleParams()


def ramp_hold_closed_form(ss, t, slope_rad_s, t_hold):
    """[p_v, p_J] for θ = slope·t up to t_hold, then held (superposed ramps, expm)."""
    a = ss.vehicle_matrix
    b = ss.steer_column
    a_inv = np.linalg.inv(a)

    def ramp(tt):
        out = np.zeros((len(tt), 2))
        for i, x in enumerate(tt):
            if x > 0:
                out[i] = slope_rad_s * (a_inv @ a_inv @ (expm(a * x) - np.eye(2)) - a_inv * x) @ b
        return out

    return ramp(t) - ramp(t - t_hold)


# ------------------------------------------------------------------ parameters
def test_defaults_are_thesis_table_2(car):
    assert (car.wheelbase_m, car.cg_to_front_axle_m, car.cg_to_rear_axle_m) == (2.60, 1.01, 1.59)
    assert (car.mass_kg, car.yaw_inertia_kg_m2) == (1270.0, 673.6)
    assert (car.handwheel_inertia_kg_m2, car.road_wheel_inertia_kg_m2) == (0.088, 1.91)
    assert car.trail_m == 0.047
    assert car.cornering_stiffness_front_n_per_rad == 50863.0
    assert car.cornering_stiffness_rear_n_per_rad == 38906.0
    assert (car.steering_ratio, car.width_m) == (16.0, 1.694)
    assert not car.assist.enabled


def test_default_vehicle_file_matches_the_code(root, car):
    from_file = load_vehicle(root / "problems/vehicles/accord-1987.yaml")
    for key in VehicleParams.model_fields:
        if key == "assist":
            continue
        got, want = getattr(from_file, key), getattr(car, key)
        if isinstance(want, float):
            assert got == pytest.approx(want, rel=1e-12), key
        else:
            assert got == want, key
    assert from_file.assist == car.assist


@pytest.mark.parametrize(
    "kph, expected",
    [(30, 375.0), (48, 375.0), (64, 375.0), (80.5, 437.5), (97, 500.0), (130, 500.0)],
)
def test_steering_damping_is_linear_in_speed_between_64_and_97_kph(car, kph, expected):
    assert car.steering_damping_nm_s_per_rad(kph_to_m_s(kph)) == pytest.approx(expected)


# ---------------------------------------------------------------- closed forms
def test_understeer_gradient(car):
    k = (car.mass_kg / car.wheelbase_m) * (1.59 / 50863.0 - 1.01 / 38906.0)
    assert car.understeer_gradient_rad_per_m_s2 == pytest.approx(k, rel=1e-12)
    assert k == pytest.approx(2.589e-3, rel=1e-3)
    assert steady_state(car, 20.0).characteristic_speed_m_s == pytest.approx(31.7, abs=0.05)


@pytest.mark.parametrize("kph, gain", [(48, 58.1), (64, 92.5), (97, 162.1)])
def test_steady_state_lateral_acceleration_gain(car, kph, gain):
    u = kph_to_m_s(kph)
    ss = steady_state(car, u)
    closed = u**2 / (car.wheelbase_m + car.understeer_gradient_rad_per_m_s2 * u**2)
    assert ss.lat_accel_per_road_wheel_angle_m_s2_per_rad == pytest.approx(closed, rel=1e-12)
    assert closed == pytest.approx(gain, abs=0.05)
    # the simulation settles on the same gain, with F_yf = m·b·a_y/L
    t = np.arange(0.0, 8.0, 0.01)
    theta = np.deg2rad(30.0) * np.clip(t / 0.5, 0.0, 1.0)
    resp = respond(car, t, theta, u)
    delta = theta[-1] / car.steering_ratio
    assert resp.lat_accel_m_s2[-1] / delta == pytest.approx(gain, abs=0.05)
    ay = resp.lat_accel_m_s2[-1]
    front = car.mass_kg * car.cg_to_rear_axle_m / car.wheelbase_m * ay
    assert resp.front_force_n[-1] == pytest.approx(front, rel=1e-9)
    assert resp.yaw_rate_rad_s[-1] == pytest.approx(ay / u, rel=1e-9)


def test_bare_model_gives_about_9_nm_at_0_4_g(car):
    # g·c·F_yf with F_yf = m·b·a_y/L: the over-prediction that motivates the assist
    ss = steady_state(car, kph_to_m_s(48))
    torque = car.steering_gain * car.trail_m * ss.front_force_per_lat_accel_kg * 0.4 * 9.80665
    assert torque == pytest.approx(8.9, abs=0.1)


@pytest.mark.parametrize("kph, expected", [(48, (-15.2, -6.8)), (64, (-10.0, -6.5))])
def test_real_eigenvalues_at_low_speed(car, kph, expected):
    m = modes(car, kph_to_m_s(kph))
    got = sorted(ev.real for ev in m.eigenvalues)
    assert got == pytest.approx(expected, abs=0.05)
    assert all(ev.imag == 0 for ev in m.eigenvalues)
    assert not m.oscillatory and m.stable


def test_complex_eigenvalues_at_97_kph(car):
    m = modes(car, kph_to_m_s(97))
    ev = m.eigenvalues
    assert ev[0].real == pytest.approx(-5.45, abs=0.01)
    assert sorted(abs(e.imag) for e in ev) == pytest.approx([2.72, 2.72], abs=0.01)
    assert m.oscillatory
    assert m.natural_frequency_rad_s**2 == pytest.approx(abs(ev[0]) ** 2, rel=1e-9)


def test_realistic_yaw_inertia_option_makes_modes_complex(car):
    real_j = car.model_copy(update={"yaw_inertia_kg_m2": 2040.0})
    ev = modes(real_j, kph_to_m_s(48)).eigenvalues
    assert ev[0].real == pytest.approx(-5.4, abs=0.1)
    assert abs(ev[0].imag) == pytest.approx(2.2, abs=0.1)


def test_state_matrix_has_the_thesis_form(car):
    u = 20.0
    ss = state_space(car, u)
    m, j, a, b = 1270.0, 673.6, 1.01, 1.59
    cf, cr, g = 50863.0, 38906.0, 1 / 16
    assert ss.a[0, 0] == pytest.approx(-(cf + cr) / (m * u))
    assert ss.a[0, 1] == pytest.approx((b * cr - a * cf) / (j * u) - m * u / j)
    assert ss.a[1, 0] == pytest.approx((b * cr - a * cf) / (m * u))
    assert ss.a[1, 1] == pytest.approx(-(a**2 * cf + b**2 * cr) / (j * u))
    assert ss.steer_column == pytest.approx([cf * g, a * cf * g])
    np.testing.assert_array_equal(ss.b, [0.0, 0.0, 1.0])


# --------------------------------------------------------------- simulation
@pytest.mark.parametrize("kph", SPEEDS_KPH)
def test_ramp_hold_response_matches_the_closed_form(car, kph):
    u = kph_to_m_s(kph)
    t = np.arange(0.0, 4.0, 0.01)
    slope, t_hold = 0.5, 1.0
    theta = slope * np.minimum(t, t_hold)
    resp = respond(car, t, theta, u)
    every = slice(None, None, 8)  # the closed form costs one expm per point
    exact = ramp_hold_closed_form(state_space(car, u), t[every], slope, t_hold)
    scale = np.max(np.abs(exact), axis=0)
    assert np.max(np.abs(resp.lateral_momentum_kg_m_s[every] - exact[:, 0])) / scale[0] < 1e-10
    assert np.max(np.abs(resp.yaw_momentum_kg_m2_s[every] - exact[:, 1])) / scale[1] < 1e-10


@pytest.mark.slow
def test_open_loop_matches_an_ode_solver_for_a_piecewise_linear_angle(car):
    u = kph_to_m_s(64)
    t = np.arange(0.0, 6.0, 0.02)
    rng = np.random.default_rng(0)
    theta = np.cumsum(rng.normal(0.0, 0.01, len(t)))
    theta -= theta[0]
    ss = state_space(car, u)

    def rhs(tt, x):
        return ss.vehicle_matrix @ x + ss.steer_column * np.interp(tt, t, theta)

    sol = solve_ivp(rhs, (t[0], t[-1]), [0.0, 0.0], t_eval=t, rtol=1e-11, atol=1e-9, max_step=0.02)
    resp = respond(car, t, theta, u)
    np.testing.assert_allclose(resp.lateral_momentum_kg_m_s, sol.y[0], atol=1e-5)
    np.testing.assert_allclose(resp.yaw_momentum_kg_m2_s, sol.y[1], atol=1e-5)


def test_run_starting_off_centre_starts_in_its_steady_state(car):
    t = np.arange(0.0, 2.0, 0.01)
    theta = np.full_like(t, np.deg2rad(20.0))
    resp = respond(car, t, theta, kph_to_m_s(48))
    assert np.ptp(resp.lat_accel_m_s2) < 1e-9
    assert resp.lat_accel_m_s2[0] == pytest.approx(
        steady_state(car, kph_to_m_s(48)).lat_accel_per_handwheel_angle_m_s2_per_rad * theta[0],
        rel=1e-9,
    )


def test_torque_formula_terms_on_a_hand_case(car):
    u = kph_to_m_s(48)
    out = handwheel_torque(car, u, np.array([1.0]), np.array([2.0]), np.array([1000.0]))
    assert out.handwheel_inertia_nm[0] == pytest.approx(0.088 * 2.0)
    assert out.road_wheel_inertia_nm[0] == pytest.approx(1.91 / 256.0 * 2.0)
    assert out.damping_nm[0] == pytest.approx(375.0 / 256.0 * 1.0)
    assert out.aligning_nm[0] == pytest.approx(0.047 / 16.0 * 1000.0)
    assert out.driver_nm[0] == pytest.approx(0.190921875 + 1.46484375 + 2.9375)
    assert out.assist_nm[0] == 0.0


def test_trace_torque_is_eq_11_of_its_own_channels(car):
    u = kph_to_m_s(97)
    t = np.arange(0.0, 6.0, 0.01)
    theta = np.deg2rad(15.0) * np.sin(2 * np.pi * 0.4 * t)
    resp = respond(car, t, theta, u)
    g = 1 / 16
    expected = (
        (0.088 + g**2 * 1.91) * resp.steer_accel_rad_s2
        + g**2 * 500.0 * resp.steer_rate_rad_s
        + g * 0.047 * resp.front_force_n
    )
    np.testing.assert_array_equal(resp.torque_nm, expected)
    np.testing.assert_array_equal(resp.steer_rate_rad_s, np.gradient(theta, 0.01, edge_order=2))


def test_simulate_open_loop_returns_a_trace_with_vehicle_channels(car):
    t = np.arange(0.0, 3.0, 0.01)
    trace = simulate_open_loop(car, t, 0.3 * np.sin(t), 15.0, name="sine")
    assert trace.name == "sine"
    assert list(trace.channels()) == [
        "time_s",
        "steer_angle_rad",
        "steer_rate_rad_s",
        "torque_nm",
        "speed_m_s",
        "lat_accel_m_s2",
        "yaw_rate_rad_s",
    ]
    assert np.all(trace.speed_m_s == 15.0)


@pytest.mark.parametrize("speed", [0.0, -3.0, float("nan")])
def test_speed_must_be_positive(car, speed):
    with pytest.raises(UsageError, match="speed"):
        respond(car, [0.0, 0.1, 0.2], [0.0, 0.1, 0.2], speed)


def test_non_uniform_time_is_refused(car):
    with pytest.raises(UsageError, match="uniform"):
        respond(car, [0.0, 0.1, 0.3, 0.4], [0.0, 0.1, 0.2, 0.3], 10.0)


# -------------------------------------------------------------------- assist
def sine_run(vehicle, kph=48):
    t = np.arange(0.0, 8.0, 0.01)
    theta = np.deg2rad(40.0) * np.sin(2 * np.pi * 0.4 * t)
    return respond(vehicle, t, theta, kph_to_m_s(kph))


def test_assist_off_is_the_reference_bit_for_bit(car):
    tuned_but_off = car.model_copy(
        update={
            "assist": HydraulicAssist(
                enabled=False, valve_saturation_torque_nm=3.0, boost_exponent=1.5
            )
        }
    )
    ref, off = sine_run(car), sine_run(tuned_but_off)
    np.testing.assert_array_equal(ref.torque_nm, off.torque_nm)
    np.testing.assert_array_equal(ref.lat_accel_m_s2, off.lat_accel_m_s2)


def test_vanishing_assist_converges_to_the_reference(car):
    tiny = car.with_assist(True, relief_pressure_pa=1e-6)
    np.testing.assert_allclose(sine_run(tiny).torque_nm, sine_run(car).torque_nm, atol=1e-9)


def test_assist_lightens_the_torque_but_not_the_vehicle(car):
    ref, on = sine_run(car), sine_run(car.with_assist(True))
    np.testing.assert_array_equal(ref.lat_accel_m_s2, on.lat_accel_m_s2)
    np.testing.assert_array_equal(ref.torque.load_nm, on.torque.load_nm)
    assert np.max(np.abs(on.torque_nm)) < 0.85 * np.max(np.abs(ref.torque_nm))
    # the handwheel inertia stays on the driver's side of the torsion bar
    bar = on.torque_nm - on.torque.handwheel_inertia_nm
    assist = car.with_assist(True).assist
    np.testing.assert_allclose(
        bar + assist.assist_torque_nm(bar, kph_to_m_s(48)), on.torque.load_nm, rtol=0, atol=1e-12
    )


@pytest.mark.parametrize("exponent", [1.0, 2.5, 3.5, 6.0])
def test_boost_curve_inverse_is_exact_and_odd(exponent):
    assist = HydraulicAssist(enabled=True, boost_exponent=exponent, speed_gain_min=0.4)
    load = np.linspace(-120.0, 120.0, 2001)
    bar = assist.bar_torque_nm(load, 25.0)
    np.testing.assert_allclose(bar + assist.assist_torque_nm(bar, 25.0), load, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(bar, -assist.bar_torque_nm(-load, 25.0))
    assert np.all(np.diff(bar) > 0)


def test_speed_sensitive_gain(car):
    assist = HydraulicAssist(speed_gain_min=0.5, speed_gain_ref_m_s=10.0)
    assert assist.speed_gain(0.0) == 1.0
    assert assist.speed_gain(10.0) == pytest.approx(0.5 + 0.5 * np.exp(-1.0))
    assert car.assist.speed_gain(40.0) == 1.0


# -------------------------------------------------------------- vehicle files
def write(tmp_path, text):
    path = tmp_path / "car.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_vehicle_file_overrides_and_accepts_quantity_strings(tmp_path):
    car = load_vehicle(
        write(
            tmp_path,
            'mass_kg: "2800 lb"\nsteering_ratio: 18\n'
            'assist: {enabled: true, relief_pressure_pa: "80 bar"}\n',
        )
    )
    assert car.mass_kg == pytest.approx(1270.06, abs=0.01)
    assert car.steering_ratio == 18.0
    assert car.assist.enabled and car.assist.relief_pressure_pa == pytest.approx(8e6)
    assert car.wheelbase_m == 2.60


def test_empty_vehicle_file_gives_the_defaults(tmp_path):
    assert load_vehicle(write(tmp_path, "")) == VehicleParams()


def test_unknown_key_names_file_and_key(tmp_path):
    path = write(tmp_path, "mass_kg: 1270\nwheel_base_m: 2.6\n")
    with pytest.raises(VehicleError) as exc:
        load_vehicle(path)
    msg = str(exc.value)
    assert msg.startswith(f"{path}: wheel_base_m: unknown key 'wheel_base_m'")
    assert "spelling" in msg


def test_unknown_assist_key(tmp_path):
    with pytest.raises(VehicleError, match=r"assist\.boost: unknown key 'boost'"):
        load_vehicle(write(tmp_path, "assist: {boost: 2}\n"))


def test_negative_mass_names_the_rule_and_value(tmp_path):
    path = write(tmp_path, "mass_kg: -1270\n")
    with pytest.raises(VehicleError) as exc:
        load_vehicle(path)
    assert str(exc.value).startswith(f"{path}: mass_kg: mass_kg must be > 0")
    assert "got -1270" in str(exc.value)


@pytest.mark.parametrize(
    "value, words",
    [
        ("'12 parsecs'", "cannot be converted to kg"),
        ("'heavy kg'", "cannot parse quantity"),
        ("'1270 m'", "cannot be converted to kg"),
    ],
)
def test_bad_quantity_string(tmp_path, value, words):
    path = write(tmp_path, f"mass_kg: {value}\n")
    with pytest.raises(VehicleError) as exc:
        load_vehicle(path)
    msg = str(exc.value)
    assert msg.startswith(f"{path}: mass_kg: ") and words in msg
    assert "quantity string such as '1.5 kg'" in msg


def test_axle_distances_must_add_up_to_the_wheelbase(tmp_path):
    path = write(tmp_path, "wheelbase_m: 2.70\n")
    with pytest.raises(VehicleError) as exc:
        load_vehicle(path)
    msg = str(exc.value)
    assert msg.startswith(f"{path}: cg_to_front_axle_m, cg_to_rear_axle_m, wheelbase_m:")
    assert "= 2.6 m must equal wheelbase_m = 2.7 m" in msg
    assert "(change one of the three so they add up)" in msg


def test_damping_speeds_must_be_ordered(tmp_path):
    with pytest.raises(VehicleError, match="must be below"):
        load_vehicle(write(tmp_path, "steering_damping_low_speed_m_s: '120 km/h'\n"))


def test_missing_file_and_bad_yaml(tmp_path):
    with pytest.raises(VehicleError, match="vehicle file not found"):
        load_vehicle(tmp_path / "nope.yaml")
    with pytest.raises(VehicleError, match=r"car.yaml: line \d+: YAML syntax error"):
        load_vehicle(write(tmp_path, "mass_kg: [1\n"))
    with pytest.raises(VehicleError, match="must be a mapping"):
        load_vehicle(write(tmp_path, "- 1\n- 2\n"))
