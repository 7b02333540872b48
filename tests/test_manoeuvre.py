"""Courses, the preview driver, closed-loop runs, open-loop inputs and ``sbwopt simulate``."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sbwopt.cli import main
from sbwopt.errors import InputFileError, ManoeuvreError, UsageError
from sbwopt.manoeuvre import (
    PreviewDriver,
    Variability,
    draw_run,
    get_manoeuvre,
    highway_lane_change_course,
    iso3888_1_course,
    read_steer_input,
    simulate_manoeuvre,
    sine_input,
    step_input,
)
from sbwopt.trace import load_trace
from sbwopt.vehicle import VehicleParams, simulate_open_loop
from sbwopt.vehicle.params import kph_to_m_s


@pytest.fixture
def car() -> VehicleParams:
    return VehicleParams()


@pytest.fixture(scope="module")
def run48():
    return simulate_manoeuvre(VehicleParams(), "iso3888-1", kph_to_m_s(48), seed=3)


# ---------------------------------------------------------------------- course
def test_iso3888_1_geometry_matches_thesis_table_3():
    course = iso3888_1_course(1.694)
    s1, s3, s56 = course.lanes
    assert [(lane.x_start_m, lane.x_end_m) for lane in course.lanes] == [
        (0.0, 15.0),
        (45.0, 70.0),
        (95.0, 125.0),
    ]
    assert [round(lane.width_m, 2) for lane in course.lanes] == [2.11, 2.28, 2.45]
    assert s1.width_m == pytest.approx(1.1 * 1.694 + 0.25)
    assert s3.width_m == pytest.approx(1.2 * 1.694 + 0.25)
    assert s56.width_m == pytest.approx(1.3 * 1.694 + 0.25)
    # offset 3.5 m between the right-hand boundaries of lanes 1 and 3
    assert s3.right_m - s1.right_m == pytest.approx(3.5)
    assert s3.centre_m == pytest.approx(3.585, abs=1e-3)
    # lanes 5-6 share their right-hand boundary with lane 1
    assert s56.right_m == pytest.approx(s1.right_m)
    assert course.length_m == 125.0


def test_offset_is_a_parameter():
    assert iso3888_1_course(1.694, offset_m=4.0).lanes[1].centre_m == pytest.approx(
        iso3888_1_course(1.694).lanes[1].centre_m + 0.5
    )


def test_reference_path_holds_lane_centres_and_is_smooth():
    course = iso3888_1_course(1.694)
    x = np.linspace(-20.0, 150.0, 17001)
    y = course.reference_path(x)
    for lane in course.lanes:
        inside = (x >= lane.x_start_m) & (x <= lane.x_end_m)
        np.testing.assert_allclose(y[inside], lane.centre_m, atol=1e-12)
    slope = np.diff(y) / np.diff(x)
    assert np.max(np.abs(np.diff(slope))) < 1e-3  # no kinks


def test_outside_sides_point_away_from_the_lane_change():
    assert iso3888_1_course(1.694).outside_sides() == (-1, 1, -1)
    assert highway_lane_change_course().outside_sides() == (-1, 1, -1)


def test_highway_course_changes_lane_and_back():
    course = highway_lane_change_course(lane_width_m=3.7)
    assert [lane.centre_m for lane in course.lanes] == [0.0, 3.7, 0.0]
    with pytest.raises(ManoeuvreError, match="transition_m must be > 0"):
        highway_lane_change_course(transition_m=0.0)


def test_clearance_sees_a_cone_hit():
    course = iso3888_1_course(1.694)
    x = np.array([5.0, 50.0])
    assert course.clearance_m(x, np.array([0.0, 3.585]), 1.694) == pytest.approx(0.2097, 1e-3)
    assert course.clearance_m(x, np.array([0.5, 3.585]), 1.694) < 0


# ------------------------------------------------------------------ closed loop
def test_same_seed_is_bit_identical_and_seeds_differ(car):
    a = simulate_manoeuvre(car, "iso3888-1", kph_to_m_s(48), seed=7)
    b = simulate_manoeuvre(car, "iso3888-1", kph_to_m_s(48), seed=7)
    c = simulate_manoeuvre(car, "iso3888-1", kph_to_m_s(48), seed=8)
    for key, val in a.trace.channels().items():
        np.testing.assert_array_equal(val, b.trace.channels()[key])
    assert not np.array_equal(a.trace.steer_angle_rad[:1500], c.trace.steer_angle_rad[:1500])


def test_driver_follows_the_course(run48):
    err = np.abs(run48.y_m - run48.target_y_m)
    assert np.max(err) < 0.6
    assert run48.clearance_m > -0.05
    # starts and ends driving straight
    theta = run48.trace.steer_angle_rad
    assert theta[0] == 0.0
    assert np.max(np.abs(np.rad2deg(theta[-100:]))) < 3.0


def test_handwheel_motion_is_smooth(run48):
    resp = run48.response
    assert np.max(np.abs(resp.steer_rate_rad_s)) < np.deg2rad(250.0)
    assert np.max(np.abs(resp.steer_accel_rad_s2)) < 15.0
    assert np.max(np.abs(resp.steer_accel_rad_s2[:100])) < 2.0  # no start-up spike


def test_manoeuvre_trace_is_the_open_loop_response_of_its_angle(car, run48):
    tr = run48.trace
    again = simulate_open_loop(car, tr.time_s, tr.steer_angle_rad, kph_to_m_s(48))
    for key in ("torque_nm", "lat_accel_m_s2", "yaw_rate_rad_s", "steer_rate_rad_s"):
        np.testing.assert_array_equal(getattr(again, key), getattr(tr, key))


def test_trace_is_sampled_at_100_hz_with_all_channels(run48):
    tr = run48.trace
    assert tr.dt_s == pytest.approx(0.01)
    assert 1500 <= tr.n <= 2000
    assert np.all(tr.speed_m_s == kph_to_m_s(48))


def test_draws_stay_in_their_ranges():
    man = get_manoeuvre("iso3888-1", VehicleParams())
    var = man.variability
    for seed in range(20):
        d = draw_run(man, seed)
        assert abs(d.driver.preview_time_s / man.driver.preview_time_s - 1) <= var.preview_spread
        assert var.delay_range_s[0] <= d.driver.delay_s <= var.delay_range_s[1]
        assert all(abs(a) <= var.aim_spread_m for a in d.aim_offsets_m)
        assert abs(d.start_offset_m) <= var.start_spread_m


def test_driver_bridges_his_delay_with_his_internal_model(car):
    man = get_manoeuvre("iso3888-1", car)
    quiet = Variability(
        preview_spread=0.0,
        aim_spread_m=0.0,
        start_spread_m=0.0,
        noise_rms_deg=0.0,
        delay_range_s=(0.15, 0.15),
    )
    fast = replace(man, variability=quiet)
    slow = replace(man, variability=replace(quiet, delay_range_s=(0.3, 0.3)))
    a = simulate_manoeuvre(car, fast, kph_to_m_s(48)).trace.steer_angle_rad
    b = simulate_manoeuvre(car, slow, kph_to_m_s(48)).trace.steer_angle_rad
    # without noise the prediction is exact: the delay changes nothing
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)
    # with noise the later correction shows
    noisy = replace(man.variability, preview_spread=0.0, aim_spread_m=0.0, start_spread_m=0.0)
    c = simulate_manoeuvre(
        car, replace(man, variability=replace(noisy, delay_range_s=(0.15, 0.15))), kph_to_m_s(48)
    ).trace.steer_angle_rad
    d = simulate_manoeuvre(
        car, replace(man, variability=replace(noisy, delay_range_s=(0.3, 0.3))), kph_to_m_s(48)
    ).trace.steer_angle_rad
    assert np.max(np.abs(c - d)) > 1e-4


def test_window_preview_driver_also_drives(car):
    man = get_manoeuvre("highway-lane-change", car)
    man = replace(man, driver=replace(man.driver, preview_time_s=1.5, preview_points=10))
    run = simulate_manoeuvre(car, man, kph_to_m_s(97), seed=1)
    assert np.max(np.abs(run.y_m - run.target_y_m)) < 1.5
    assert run.clearance_m > 0


def test_bad_driver_and_seed_and_name(car):
    with pytest.raises(ManoeuvreError, match="preview_time_s must be > 0"):
        PreviewDriver(preview_time_s=0.0)
    with pytest.raises(UsageError, match="seed"):
        simulate_manoeuvre(car, "iso3888-1", 13.0, seed=-1)
    with pytest.raises(UsageError, match="unknown manoeuvre 'slalom'"):
        simulate_manoeuvre(car, "slalom", 13.0)


# ---------------------------------------------------------------- open loop
def test_sine_input_starts_and_ends_at_rest():
    s = sine_input(np.deg2rad(40.0), 0.4, duration_s=10.0)
    assert len(s.time_s) == 1001
    assert s.steer_angle_rad[0] == 0.0 and abs(s.steer_angle_rad[-1]) < 1e-12
    assert np.rad2deg(np.max(np.abs(s.steer_angle_rad))) == pytest.approx(40.0, abs=0.05)


def test_step_input_rises_to_its_amplitude():
    s = step_input(np.deg2rad(20.0), duration_s=5.0, rise_time_s=0.3)
    assert s.steer_angle_rad[0] == 0.0
    assert s.steer_angle_rad[-1] == pytest.approx(np.deg2rad(20.0))
    assert np.all(np.diff(s.steer_angle_rad) >= 0)


def test_read_steer_input_in_degrees(tmp_path):
    path = tmp_path / "angle.csv"
    path.write_text("time_s,steer_angle_deg,other\n0,0,1\n0.01,1,1\n0.02,2,1\n")
    s = read_steer_input(path)
    np.testing.assert_allclose(s.steer_angle_rad, np.deg2rad([0, 1, 2]))


@pytest.mark.parametrize(
    "text, words",
    [
        (
            "time_s,angle\n0,0\n0.01,1\n0.02,2\n",
            "missing required column steer_angle_rad or steer_angle_deg",
        ),
        ("time_s,steer_angle_rad\n0,0\n0.01,x\n0.02,2\n", "line 3: column steer_angle_rad"),
        (
            "time_s,steer_angle_rad\n0,0\n0.01,1\n0.03,2\n0.04,2\n",
            "line 4: column time_s must have",
        ),
    ],
)
def test_read_steer_input_errors_name_file_and_line(tmp_path, text, words):
    path = tmp_path / "angle.csv"
    path.write_text(text)
    with pytest.raises(InputFileError) as exc:
        read_steer_input(path)
    assert str(exc.value).startswith(str(path)) and words in str(exc.value)


# ------------------------------------------------------------------------- CLI
def test_cli_closed_loop(tmp_path, capsys):
    out = tmp_path / "trace.csv"
    code = main(
        [
            "simulate",
            "--manoeuvre",
            "iso3888-1",
            "--speed-kph",
            "48",
            "--seed",
            "1",
            "-o",
            str(out),
        ]
    )
    assert code == 0
    line = capsys.readouterr().out.strip()
    assert line.startswith(f"wrote {out}: iso3888-1 seed 1 at 48 km/h")
    assert "peak |torque|" in line and "peak |a_y|" in line and "peak |angle|" in line
    tr = load_trace(out)
    assert tr.lat_accel_m_s2 is not None and tr.yaw_rate_rad_s is not None


def test_cli_open_loop_from_file_reproduces_the_model(tmp_path, capsys, car):
    angle = tmp_path / "angle.csv"
    t = np.arange(0.0, 5.0, 0.01)
    theta = np.deg2rad(30.0) * np.sin(2 * np.pi * 0.5 * t)
    np.savetxt(
        angle,
        np.column_stack([t, np.rad2deg(theta)]),
        delimiter=",",
        header="time_s,steer_angle_deg",
        comments="",
    )
    out = tmp_path / "trace.csv"
    assert (
        main(["simulate", "--steer-input", str(angle), "--speed-kph", "64", "-o", str(out)]) == 0
    )
    assert "open loop (angle)" in capsys.readouterr().out
    tr = load_trace(out)
    direct = simulate_open_loop(car, t, theta, kph_to_m_s(64))
    np.testing.assert_allclose(tr.torque_nm, direct.torque_nm, rtol=1e-8, atol=1e-9)


@pytest.mark.parametrize(
    "argv",
    [
        ["--manoeuvre", "sine", "--amplitude-deg", "30", "--frequency-hz", "0.5"],
        ["--manoeuvre", "step", "--amplitude-deg", "10", "--rise-time-s", "0.3"],
        ["--manoeuvre", "highway-lane-change", "--seed", "2"],
    ],
)
def test_cli_other_manoeuvres(tmp_path, capsys, argv):
    out = tmp_path / "t.csv"
    assert main(["simulate", *argv, "--speed-kph", "97", "-o", str(out)]) == 0
    assert out.is_file() and capsys.readouterr().out.startswith("wrote")


def test_cli_vehicle_override(tmp_path, capsys):
    car = tmp_path / "car.yaml"
    car.write_text("steering_ratio: 18\n")
    out = tmp_path / "t.csv"
    assert (
        main(
            [
                "simulate",
                "--manoeuvre",
                "sine",
                "--speed-kph",
                "48",
                "--vehicle",
                str(car),
                "-o",
                str(out),
            ]
        )
        == 0
    )
    capsys.readouterr()
    default = tmp_path / "d.csv"
    assert main(["simulate", "--manoeuvre", "sine", "--speed-kph", "48", "-o", str(default)]) == 0
    assert np.max(np.abs(load_trace(out).lat_accel_m_s2)) < np.max(
        np.abs(load_trace(default).lat_accel_m_s2)
    )


@pytest.mark.parametrize(
    "argv, words",
    [
        (
            ["--steer-input", "a.csv", "--manoeuvre", "iso3888-1", "--speed-kph", "48"],
            "error: command line: --steer-input and --manoeuvre both given (give one:",
        ),
        (["--speed-kph", "48"], "error: command line: no input given (add --manoeuvre"),
        (["--manoeuvre", "iso3888-1", "--speed-kph", "0"], "error: --speed-kph: must be > 0"),
        (["--manoeuvre", "iso3888-1", "--speed-kph", "-10"], "error: --speed-kph: must be > 0"),
        (
            ["--manoeuvre", "slalom", "--speed-kph", "48"],
            "error: --manoeuvre: unknown manoeuvre 'slalom' (use one of iso3888-1, "
            "highway-lane-change, sine, step)",
        ),
        (
            ["--manoeuvre", "step", "--seed", "3", "--speed-kph", "48"],
            "error: --seed: does not apply to --manoeuvre step (drop --seed)",
        ),
        (
            ["--manoeuvre", "iso3888-1", "--frequency-hz", "1", "--speed-kph", "48"],
            "error: --frequency-hz: does not apply",
        ),
        (
            ["--manoeuvre", "highway-lane-change", "--offset-m", "3", "--speed-kph", "97"],
            "error: --offset-m: applies to iso3888-1 only",
        ),
        (
            ["--steer-input", "missing.csv", "--speed-kph", "48"],
            "missing.csv: steering input file not found",
        ),
    ],
)
def test_cli_usage_errors_exit_2(tmp_path, capsys, argv, words):
    code = main(["simulate", *argv, "-o", str(tmp_path / "t.csv")])
    assert code == 2
    err = capsys.readouterr().err
    assert words in err and err.count("\n") == 1
    assert not (tmp_path / "t.csv").exists()


def test_cli_bad_vehicle_file_exits_2(tmp_path, capsys):
    car = tmp_path / "car.yaml"
    car.write_text("mass_kg: -5\n")
    code = main(
        [
            "simulate",
            "--manoeuvre",
            "sine",
            "--speed-kph",
            "48",
            "--vehicle",
            str(car),
            "-o",
            str(tmp_path / "t.csv"),
        ]
    )
    assert code == 2
    assert f"error: {car}: mass_kg: mass_kg must be > 0" in capsys.readouterr().err


def test_cli_lists_the_manoeuvres_the_library_has():
    from sbwopt.commands.simulate import CLOSED_LOOP
    from sbwopt.manoeuvre.simulate import MANOEUVRE_NAMES

    assert CLOSED_LOOP == MANOEUVRE_NAMES
