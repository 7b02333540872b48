"""Rating checks shared by every allocation strategy: is a torque history buildable?"""

from __future__ import annotations

import numpy as np

from ..design import Design
from ..trace import Trace

__all__ = ["rating_violations", "RATING_RTOL"]

#: relative slack on ratings, so that a torque computed at the limit counts as within it
RATING_RTOL = 1e-9


def rating_violations(
    design: Design,
    trace: Trace,
    motor_torque_nm: np.ndarray,
    motor_current_a: np.ndarray,
    brake_current_a: np.ndarray,
) -> tuple[str, ...]:
    """Sentences naming every part rating a torque history breaks.

    Checked: motor |τ_m| ≤ T_peak; where the catalogue gives them, the motor's
    RMS torque over the trace ≤ its continuous torque and the terminal voltage
    |R·i + K_e·ω| ≤ V; the brake current ≤ its maximum current.

    Parameters
    ----------
    design : Design
        The parts.
    trace : Trace
        The demand (for ω).
    motor_torque_nm, motor_current_a, brake_current_a : ndarray
        The allocation's motor torque (N·m) and currents (A).

    Returns
    -------
    tuple of str
        Empty when every rating holds.
    """
    out: list[str] = []
    slack = 1.0 + RATING_RTOL
    m = design.motor
    if m is not None:
        peak = float(np.max(np.abs(motor_torque_nm))) if motor_torque_nm.size else 0.0
        if peak > m.peak_torque_nm * slack:
            k = int(np.argmax(np.abs(motor_torque_nm)))
            out.append(
                f"motor {m.id}: peak torque {peak:.3f} N·m at t = "
                f"{trace.time_s[k]:.2f} s exceeds its {m.peak_torque_nm:g} N·m rating"
            )
        if m.continuous_torque_nm is not None:
            rms = float(np.sqrt(np.mean(motor_torque_nm**2)))
            if rms > m.continuous_torque_nm * slack:
                out.append(
                    f"motor {m.id}: RMS torque {rms:.3f} N·m exceeds its continuous "
                    f"{m.continuous_torque_nm:g} N·m rating"
                )
        ke = m.back_emf_constant
        if m.voltage_v is not None and ke is not None:
            volts = np.abs(m.resistance_ohm * motor_current_a + ke * trace.steer_rate_rad_s)
            vmax = float(volts.max())
            if vmax > m.voltage_v * slack:
                out.append(
                    f"motor {m.id}: terminal voltage {vmax:.2f} V exceeds its "
                    f"{m.voltage_v:g} V supply"
                )
    b = design.brake
    if b is not None and brake_current_a.size:
        imax = float(np.max(np.abs(brake_current_a)))
        if imax > b.max_current_a * slack:
            out.append(
                f"brake {b.id}: current {imax:.3f} A exceeds its {b.max_current_a:g} A maximum"
            )
    return tuple(out)
