"""Open-loop handwheel inputs: a sine, a (smoothed) step, or an angle file.

A handwheel cannot jump, and the torque of eq. 11 contains dω/dt, so the sine
fades in and out over half a cycle and the step rises along a minimum-jerk
curve; both start and end at rest.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputFileError, UsageError
from ..trace import read_channels
from ..vehicle.bicycle import MAX_STEER_ANGLE_RAD

__all__ = [
    "SteerInput",
    "sine_input",
    "step_input",
    "read_steer_input",
    "samples_for",
    "MAX_SAMPLE_RATE_HZ",
    "MAX_INPUT_SAMPLES",
    "BYTES_PER_SAMPLE",
]

#: highest sample rate of a generated input, Hz (a handwheel signal needs far less)
MAX_SAMPLE_RATE_HZ = 10_000.0
#: most samples of a generated input (1e6: about a minute and 300 MB to simulate and write)
MAX_INPUT_SAMPLES = 1_000_000
#: memory a run takes per sample while it is simulated and written, bytes (measured: 450 MB
#: peak for 1e6 samples, 200 MB of it the interpreter and libraries)
BYTES_PER_SAMPLE = 300


@dataclass(frozen=True, eq=False)
class SteerInput:
    """A handwheel-angle history.

    Attributes
    ----------
    time_s : ndarray
        Uniform sample times, s.
    steer_angle_rad : ndarray
        Handwheel angle, rad, positive to the left.
    name : str
        Short name (used for the trace).
    """

    time_s: np.ndarray
    steer_angle_rad: np.ndarray
    name: str


def _number(value: float, key: str) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        raise UsageError(f"{key} must be a number, got {type(value).__name__}", key) from None


def _positive(value: float, key: str) -> float:
    v = _number(value, key)
    if not np.isfinite(v) or v <= 0.0:
        raise UsageError(f"must be a number > 0, got {v:g}", key)
    return v


def _amplitude(amplitude_rad: float) -> float:
    a = _number(amplitude_rad, "amplitude_rad")
    if not (np.isfinite(a) and abs(a) <= MAX_STEER_ANGLE_RAD):
        raise UsageError(
            f"must be within ±{MAX_STEER_ANGLE_RAD:.4g} rad (3 turns of the "
            f"handwheel), got {a:g} rad",
            "amplitude_rad",
            "give the amplitude in rad (degrees at the command line)",
        )
    return a


def samples_for(duration_s: float, sample_rate_hz: float) -> int:
    """Samples of a record of ``duration_s`` at ``sample_rate_hz`` (both ends included)."""
    return int(round(duration_s * sample_rate_hz)) + 1


def _grid(duration_s: float, sample_rate_hz: float) -> np.ndarray:
    duration = _positive(duration_s, "duration_s")
    rate = _positive(sample_rate_hz, "sample_rate_hz")
    if rate > MAX_SAMPLE_RATE_HZ:
        raise UsageError(
            f"must be at most {MAX_SAMPLE_RATE_HZ:g} Hz, got {rate:g} Hz",
            "sample_rate_hz",
            "a handwheel signal needs 1 kHz at most",
        )
    if duration * rate > MAX_INPUT_SAMPLES:  # before rounding: no huge integers
        gib = duration * rate * BYTES_PER_SAMPLE / 2**30
        raise UsageError(
            f"{duration:g} s at {rate:g} Hz is {duration * rate:.4g} samples "
            f"(about {gib:.3g} GiB to simulate), more than {MAX_INPUT_SAMPLES:,}",
            "duration_s",
            "give a shorter duration or a lower sample rate",
        )
    n = samples_for(duration, rate)
    if n < 3:
        raise UsageError(
            f"{duration:g} s at {rate:g} Hz gives fewer than 3 samples",
            "duration_s",
            "give a longer duration or a higher sample rate",
        )
    return np.arange(n) / rate


def sine_input(
    amplitude_rad: float,
    frequency_hz: float,
    duration_s: float = 10.0,
    sample_rate_hz: float = 100.0,
    start_s: float = 1.0,
) -> SteerInput:
    """A sinusoidal handwheel angle, faded in and out over half a cycle.

    θ(t) = A·w(t)·sin(2πf·(t − t₀)) for t ≥ t₀, where w rises from 0 to 1
    along a raised cosine over the first half cycle and falls back over the
    last half cycle before the end; θ = 0 before t₀.

    Parameters
    ----------
    amplitude_rad : float
        Amplitude A, rad (sign sets the first direction).
    frequency_hz : float
        Frequency f, Hz.
    duration_s : float
        Length of the record, s.
    sample_rate_hz : float
        Sample rate, Hz.
    start_s : float
        Time t₀ the sine starts, s.

    Raises
    ------
    UsageError
        For an amplitude beyond 3 turns, a sample rate above
        :data:`MAX_SAMPLE_RATE_HZ`, more than :data:`MAX_INPUT_SAMPLES` samples,
        a frequency above half the sample rate or too low to complete half a
        cycle after ``start_s``.
    """
    amplitude_rad = _amplitude(amplitude_rad)
    f = _positive(frequency_hz, "frequency_hz")
    t = _grid(duration_s, sample_rate_hz)
    start_s = _number(start_s, "start_s")
    if not 0.0 <= start_s < t[-1]:
        raise UsageError(f"start time {start_s:g} s is outside the record", "start_s")
    if f > 0.5 * sample_rate_hz:
        raise UsageError(
            f"must be at most half the sample rate ({0.5 * sample_rate_hz:g} Hz), got {f:g} Hz",
            "frequency_hz",
            "give a lower frequency or a higher sample rate",
        )
    if f * (t[-1] - start_s) < 0.5:
        raise UsageError(
            f"{f:g} Hz does not complete half a cycle in the {t[-1] - start_s:g} s "
            "after the start",
            "frequency_hz",
            "give a higher frequency or a longer duration",
        )
    tau = t - start_s
    half = 0.5 / f
    rise = np.clip(tau / half, 0.0, 1.0)
    fall = np.clip((t[-1] - t) / half, 0.0, 1.0)
    w = (0.5 - 0.5 * np.cos(np.pi * rise)) * (0.5 - 0.5 * np.cos(np.pi * fall))
    theta = np.where(tau > 0.0, amplitude_rad * w * np.sin(2.0 * np.pi * f * tau), 0.0)
    return SteerInput(
        time_s=t, steer_angle_rad=theta, name=f"sine_{np.rad2deg(amplitude_rad):g}deg_{f:g}hz"
    )


def step_input(
    amplitude_rad: float,
    duration_s: float = 10.0,
    sample_rate_hz: float = 100.0,
    step_time_s: float = 1.0,
    rise_time_s: float = 0.2,
) -> SteerInput:
    """A handwheel step with a minimum-jerk rise.

    θ rises from 0 at ``step_time_s`` to A at ``step_time_s + rise_time_s``
    along 10s³ − 15s⁴ + 6s⁵ and holds.

    Parameters
    ----------
    amplitude_rad : float
        Final angle A, rad.
    duration_s : float
        Length of the record, s.
    sample_rate_hz : float
        Sample rate, Hz.
    step_time_s : float
        Start of the rise, s.
    rise_time_s : float
        Duration of the rise, s (> 0, ending inside the record).

    Raises
    ------
    UsageError
        For an amplitude beyond 3 turns, a bad record (as :func:`sine_input`)
        or a rise outside the record.
    """
    amplitude_rad = _amplitude(amplitude_rad)
    rise = _positive(rise_time_s, "rise_time_s")
    t = _grid(duration_s, sample_rate_hz)
    step_time_s = _number(step_time_s, "step_time_s")
    if not 0.0 <= step_time_s < t[-1]:
        raise UsageError(f"step time {step_time_s:g} s is outside the record", "step_time_s")
    if step_time_s + rise > t[-1]:
        raise UsageError(
            f"a rise of {rise:g} s from {step_time_s:g} s ends after the record ({t[-1]:g} s)",
            "rise_time_s",
            "give a shorter rise time or a longer duration",
        )
    s = np.clip((t - step_time_s) / rise, 0.0, 1.0)
    theta = amplitude_rad * s**3 * (10.0 + s * (-15.0 + 6.0 * s))
    return SteerInput(
        time_s=t, steer_angle_rad=theta, name=f"step_{np.rad2deg(amplitude_rad):g}deg"
    )


def read_steer_input(path: str | Path) -> SteerInput:
    """Read a handwheel-angle CSV: ``time_s`` and ``steer_angle_rad`` or ``steer_angle_deg``.

    Other columns are ignored.  Time must increase with a uniform step.

    Parameters
    ----------
    path : str or Path
        The CSV file.

    Raises
    ------
    InputFileError
        With the file, line and column named.
    """
    path = Path(path)
    if not path.exists():
        raise InputFileError("steering input file not found", str(path), "check the path")
    arrays = read_channels(path, required=("time", "steer_angle"), optional=(), min_rows=3)
    return SteerInput(
        time_s=arrays["time_s"], steer_angle_rad=arrays["steer_angle_rad"], name=path.stem
    )
