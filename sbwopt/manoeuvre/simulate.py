"""Closed-loop manoeuvres: a preview driver steers the bicycle through a course.

One run: draw the driver's run-to-run variation from the seed (preview time,
reaction delay, aim in each lane, start position, band-limited steering
noise), drive the course at constant speed, and return the handwheel-angle
history as the open-loop response of the vehicle model
(:func:`sbwopt.vehicle.bicycle.respond`), so a manoeuvre trace and
``simulate --steer-input`` of its angle column agree exactly.  The same seed
gives bit-identical output.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import ManoeuvreError, UsageError
from ..trace import Trace
from ..vehicle.bicycle import MAX_STEER_ANGLE_RAD, BicycleResponse, check_speed, respond
from ..vehicle.params import VehicleParams
from .course import Course, highway_lane_change_course, iso3888_1_course
from .driver import PreviewDriver

__all__ = [
    "Variability",
    "RunDraw",
    "Manoeuvre",
    "ClosedLoopRun",
    "MANOEUVRE_NAMES",
    "NOMINAL_DRIVER",
    "DrivenRun",
    "get_manoeuvre",
    "draw_run",
    "simulate_manoeuvre",
    "drive",
]

#: names of the closed-loop manoeuvres
MANOEUVRE_NAMES = ("iso3888-1", "highway-lane-change")
#: the nominal driver of both manoeuvres (calibration: docs/problems.md)
NOMINAL_DRIVER = PreviewDriver(
    preview_time_s=0.87, delay_s=0.2, neuromuscular_lag_s=0.1, preview_points=1
)


@dataclass(frozen=True)
class Variability:
    """Ranges of the run-to-run variation (physics-notes s4; uniform draws).

    Attributes
    ----------
    preview_spread : float
        Relative half-range of the preview time (0.15: ±15 %).
    delay_range_s : tuple of float
        Range of the reaction delay, s.
    aim_spread_m : float
        Half-range of the lateral aim offset in each lane, m.
    start_spread_m : float
        Half-range of the start position along the road, m.
    noise_rms_deg : float
        RMS of the band-limited handwheel noise, deg.
    noise_band_hz : tuple of float
        Pass band of the noise, Hz.
    """

    preview_spread: float = 0.035
    delay_range_s: tuple[float, float] = (0.15, 0.30)
    aim_spread_m: float = 0.07
    start_spread_m: float = 2.0
    noise_rms_deg: float = 0.8
    noise_band_hz: tuple[float, float] = (0.5, 2.0)


@dataclass(frozen=True)
class Manoeuvre:
    """A closed-loop manoeuvre: course, nominal driver, variation and timing.

    Attributes
    ----------
    name : str
        Manoeuvre name.
    course : Course
        Lanes to drive through.
    driver : PreviewDriver
        Nominal driver (the variation is drawn around it).
    variability : Variability
        Run-to-run variation.
    transition_stretch_m : float
        How far the driver's target path cuts into the lanes at each lane
        change, m (see :meth:`Course.reference_path`).
    aim_bias : float
        Fraction of each lane's slack by which the driver keeps to the side
        away from the neighbouring lanes (:meth:`Course.outside_sides`), so
        his corner cutting stays inside the cones.
    lead_in_s, lead_out_s : float
        Straight running before the first lane and after the last, s.
    sample_rate_hz : float
        Output sample rate, Hz.
    """

    name: str
    course: Course
    driver: PreviewDriver
    variability: Variability = field(default_factory=Variability)
    transition_stretch_m: float = 0.0
    aim_bias: float = 0.0
    lead_in_s: float = 4.0
    lead_out_s: float = 4.5
    sample_rate_hz: float = 100.0


def get_manoeuvre(name: str, vehicle: VehicleParams, *, offset_m: float = 3.5) -> Manoeuvre:
    """A closed-loop manoeuvre by name, set up for a vehicle.

    Parameters
    ----------
    name : str
        ``"iso3888-1"`` or ``"highway-lane-change"``.
    vehicle : VehicleParams
        The vehicle (its width sizes the ISO lanes).
    offset_m : float
        ISO 3888-1 lateral offset of section 3, m.

    Raises
    ------
    UsageError
        For an unknown name.
    """
    if name == "iso3888-1":
        return Manoeuvre(
            name=name,
            course=iso3888_1_course(vehicle.width_m, offset_m),
            driver=NOMINAL_DRIVER,
            aim_bias=0.2,
        )
    if name == "highway-lane-change":
        return Manoeuvre(name=name, course=highway_lane_change_course(), driver=NOMINAL_DRIVER)
    raise UsageError(
        f"unknown manoeuvre {name!r}", "manoeuvre", f"use one of {', '.join(MANOEUVRE_NAMES)}"
    )


@dataclass(frozen=True)
class RunDraw:
    """The variation of one run, drawn from its seed.

    Attributes
    ----------
    seed : int
        Seed of :func:`numpy.random.default_rng`.
    driver : PreviewDriver
        The driver of this run.
    aim_offsets_m : tuple of float
        Lateral aim offset per lane, m.
    start_offset_m : float
        Extra distance before the course entrance, m.
    noise_white : ndarray
        Standard-normal samples behind the steering noise (filtered in :func:`drive`).
    """

    seed: int
    driver: PreviewDriver
    aim_offsets_m: tuple[float, ...]
    start_offset_m: float
    noise_white: np.ndarray = field(repr=False, compare=False)


#: length of the white-noise record drawn per run (longer than any run)
_NOISE_SAMPLES = 20000
#: the steering noise fades in over this time at the start of a run, s
_NOISE_FADE_S = 1.0


def draw_run(manoeuvre: Manoeuvre, seed: int) -> RunDraw:
    """Draw the run-to-run variation of one run.

    The draws come in a fixed order from ``numpy.random.default_rng(seed)``:
    preview factor, delay, one aim per lane, start offset, then the noise record.

    Parameters
    ----------
    manoeuvre : Manoeuvre
        The manoeuvre (nominal driver and ranges).
    seed : int
        Seed, ≥ 0.
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise UsageError(f"seed must be a whole number >= 0, got {seed!r}", "seed")
    var = manoeuvre.variability
    rng = np.random.default_rng(int(seed))
    factor = 1.0 + var.preview_spread * rng.uniform(-1.0, 1.0)
    delay = rng.uniform(*var.delay_range_s)
    aims = rng.uniform(-var.aim_spread_m, var.aim_spread_m, size=len(manoeuvre.course.lanes))
    start = rng.uniform(-var.start_spread_m, var.start_spread_m)
    white = rng.standard_normal(_NOISE_SAMPLES)
    driver = replace(
        manoeuvre.driver,
        preview_time_s=manoeuvre.driver.preview_time_s * factor,
        delay_s=float(delay),
    )
    return RunDraw(
        seed=int(seed),
        driver=driver,
        aim_offsets_m=tuple(float(a) for a in aims),
        start_offset_m=float(start),
        noise_white=white,
    )


def _band_noise(
    white: np.ndarray, n: int, rate_hz: float, band_hz: tuple[float, float], rms: float
) -> np.ndarray:
    if rms <= 0.0:
        return np.zeros(n)
    if n + 400 > len(white):
        raise ManoeuvreError(f"run of {n} samples is longer than the noise record", "noise")
    from scipy.signal import butter, sosfiltfilt  # on first use: about 1 s to import

    sos = butter(2, band_hz, btype="bandpass", fs=rate_hz, output="sos")
    x = sosfiltfilt(sos, white[: n + 400])[200 : 200 + n]
    x = x * (rms / np.sqrt(np.mean(x**2)))
    # fade in over the first second so the run starts from rest
    ramp = np.minimum(np.arange(n) / rate_hz / _NOISE_FADE_S, 1.0)
    return x * (0.5 - 0.5 * np.cos(np.pi * ramp))


@dataclass(frozen=True, eq=False)
class ClosedLoopRun:
    """The result of one closed-loop run.

    Attributes
    ----------
    trace : Trace
        The demand trace (``time_s, steer_angle_rad, steer_rate_rad_s,
        torque_nm, speed_m_s, lat_accel_m_s2, yaw_rate_rad_s``).
    response : BicycleResponse
        Every vehicle channel behind the trace.
    draw : RunDraw
        The run's variation.
    x_m, y_m : ndarray
        Path of the vehicle's centre of mass along and across the road, m.
    target_y_m : ndarray
        The driver's target path at x_m, m.
    clearance_m : float
        Smallest margin between the body and the lane boundaries, m
        (negative: a cone would be hit).
    """

    trace: Trace
    response: BicycleResponse
    draw: RunDraw
    x_m: np.ndarray
    y_m: np.ndarray
    target_y_m: np.ndarray
    clearance_m: float


@dataclass(frozen=True, eq=False)
class DrivenRun:
    """What the driver did in one run (before the torque is computed).

    Attributes
    ----------
    time_s : ndarray
        Sample times from the run start, s.
    steer_angle_rad : ndarray
        Handwheel angle, rad.
    x_m, y_m : ndarray
        Position of the centre of mass along and across the road, m.
    target_y_m : ndarray
        The driver's target path at x_m, m.
    """

    time_s: np.ndarray
    steer_angle_rad: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    target_y_m: np.ndarray


def drive(
    vehicle: VehicleParams, manoeuvre: Manoeuvre, speed_m_s: float, draw: RunDraw
) -> DrivenRun:
    """Drive one run: the preview driver in the loop with the vehicle.

    The loop runs at the output sample rate.  Vehicle and neuromuscular lag
    are discretised exactly for a command held between samples; the command
    at each sample is the preview law of :class:`PreviewDriver` plus noise,
    delayed by the reaction delay (rounded to whole samples).

    Parameters
    ----------
    vehicle : VehicleParams
        Vehicle (also the driver's internal model).
    manoeuvre : Manoeuvre
        Course, timing and sample rate.
    speed_m_s : float
        Constant forward speed, m/s.
    draw : RunDraw
        The run's variation.

    Returns
    -------
    DrivenRun
    """
    u = float(speed_m_s)
    dt = 1.0 / manoeuvre.sample_rate_hz
    course = manoeuvre.course
    driver = draw.driver
    x_start = course.lanes[0].x_start_m - manoeuvre.lead_in_s * u - draw.start_offset_m
    x_end = course.lanes[-1].x_end_m + manoeuvre.lead_out_s * u
    steps = (x_end - x_start) / (u * dt)
    if not steps + 401 <= len(draw.noise_white):  # before any array of n samples is made
        longest = (x_end - x_start) / ((len(draw.noise_white) - 401) * dt)
        raise ManoeuvreError(
            f"at {u * 3.6:.4g} km/h the run would take {steps * dt:.4g} s "
            f"({steps:.4g} samples), longer than the {len(draw.noise_white)} "
            "samples of the noise record",
            manoeuvre.name,
            f"drive at least {longest * 3.6:.2g} km/h",
        )
    n = int(np.floor(steps)) + 1
    t = np.arange(n) * dt
    x = x_start + u * t
    bias = np.array(course.outside_sides()) * np.array(course.slack_m(vehicle.width_m))
    aims = manoeuvre.aim_bias * bias + np.array(draw.aim_offsets_m)
    lanes = (aims, manoeuvre.transition_stretch_m)
    target = course.reference_path(x, *lanes)
    law = driver.law(vehicle, u, dt)
    delay = law.delay_steps
    # the command issued at step k acts from step k + delay: preview from there
    feed = np.zeros(n)
    for w_i, eta_i in zip(law.weights, law.eta_s, strict=True):
        feed += w_i * course.reference_path(x + u * (delay * dt + eta_i), *lanes)
    noise = np.deg2rad(
        _band_noise(
            draw.noise_white,
            n,
            manoeuvre.sample_rate_hz,
            manoeuvre.variability.noise_band_hz,
            manoeuvre.variability.noise_rms_deg,
        )
    )
    planned = np.zeros(n + delay)  # commands as the driver intends them
    applied = np.zeros(n + delay)  # the same plus his steering noise
    z = np.zeros(5)
    z[0] = target[0]  # straight running on the target line
    states = np.empty((n, 5))
    for k in range(n):
        states[k] = z
        z_ahead = law.pred_state @ z + law.pred_input @ planned[k : k + delay] if delay else z
        planned[k + delay] = feed[k] - law.k_row @ z_ahead
        applied[k + delay] = planned[k + delay] + noise[k]
        z = law.phi @ z + law.gamma * applied[k]
    return DrivenRun(
        time_s=t,
        steer_angle_rad=states[:, 4].copy(),
        x_m=x,
        y_m=states[:, 0].copy(),
        target_y_m=target,
    )


def simulate_manoeuvre(
    vehicle: VehicleParams,
    manoeuvre: str | Manoeuvre,
    speed_m_s: float,
    seed: int = 1,
    *,
    name: str | None = None,
) -> ClosedLoopRun:
    """Run a closed-loop manoeuvre at constant speed.

    Parameters
    ----------
    vehicle : VehicleParams
        Vehicle and options (the hydraulic assist changes only the torque).
    manoeuvre : str or Manoeuvre
        A name of :data:`MANOEUVRE_NAMES` or a :class:`Manoeuvre`.
    speed_m_s : float
        Forward speed, m/s (> 0).
    seed : int
        Seed of the run-to-run variation.
    name : str, optional
        Trace name (default ``<manoeuvre>_<speed>kph_seed<seed>``).

    Returns
    -------
    ClosedLoopRun
    """
    u = check_speed(speed_m_s)
    man = get_manoeuvre(manoeuvre, vehicle) if isinstance(manoeuvre, str) else manoeuvre
    draw = draw_run(man, seed)
    run = drive(vehicle, man, u, draw)
    peak = float(np.max(np.abs(run.steer_angle_rad)))
    if not peak <= MAX_STEER_ANGLE_RAD:
        raise ManoeuvreError(
            f"the driver needed {np.rad2deg(peak):.4g} deg of handwheel angle "
            f"at {u * 3.6:.4g} km/h, beyond the 3 turns of a handwheel",
            man.name,
            "drive a speed and course a car can follow",
        )
    response = respond(vehicle, run.time_s, run.steer_angle_rad, u)
    label = name or f"{man.name}_{u * 3.6:.0f}kph_seed{draw.seed}"
    trace = response.to_trace(name=label, source=label)
    clearance = man.course.clearance_m(run.x_m, run.y_m, vehicle.width_m)
    return ClosedLoopRun(
        trace=trace,
        response=response,
        draw=draw,
        x_m=run.x_m,
        y_m=run.y_m,
        target_y_m=run.target_y_m,
        clearance_m=clearance,
    )
