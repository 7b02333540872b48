"""The reference vehicle model: linear bicycle with a steering column (thesis eqs. 2–13).

States x = [p_v, p_J, θ_sw] (lateral momentum, yaw momentum, handwheel angle),
input ω_sw, constant forward speed U, linear axle tyres (thesis eq. 10–12)::

    V = p_v/m,  r = p_J/J,  δ = g·θ_sw
    F_yf = C_f·(δ − (V + a·r)/U),   F_yr = C_r·(b·r − V)/U        (eqs. 3–6)
    dp_v/dt = F_yf + F_yr − m·U·r,   dp_J/dt = a·F_yf − b·F_yr      (eqs. 7, 10)
    a_y = (F_yf + F_yr)/m                                           (eqs. 12–13)

and the handwheel torque of eq. 11 (:mod:`sbwopt.vehicle.steering`).

Open-loop simulation is exact for a piecewise-linear handwheel angle (first-
order hold on θ, i.e. zero-order hold on the thesis input ω_sw): the discrete
model comes from one matrix exponential and the recurrence runs as a linear
filter (:func:`scipy.signal.lfilter`), with no per-sample Python loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from ..errors import UsageError, VehicleError
from ..trace import Trace, derive_rate
from .params import VehicleParams
from .steering import TorqueBreakdown, handwheel_torque

__all__ = [
    "BicycleStateSpace",
    "Modes",
    "SteadyState",
    "FirstOrderHold",
    "BicycleResponse",
    "state_space",
    "modes",
    "steady_state",
    "first_order_hold",
    "respond",
    "simulate_open_loop",
    "check_speed",
    "G0",
    "SPEED_LIMITS_M_S",
    "MODEL_SPEED_RANGE_M_S",
    "MAX_STEER_ANGLE_RAD",
    "MAX_RUN_SAMPLES",
]

#: standard gravity, m/s² (used to express a_y in g)
G0 = 9.80665
#: relative tolerance on a uniform time step (as for traces)
_UNIFORM_RTOL = 1e-4


#: forward speeds the model refuses outside, m/s: below 1 km/h its tyre forces (∝ 1/U)
#: describe standstill, where a rolling model does not apply; above 500 km/h no road
#: vehicle is steered
SPEED_LIMITS_M_S = (1.0 / 3.6, 500.0 / 3.6)
#: speeds the linear model is meant for, m/s (linear tyres at constant speed; the thesis
#: drove 48–97 km/h): outside, a trace is an extrapolation
MODEL_SPEED_RANGE_M_S = (10.0 / 3.6, 200.0 / 3.6)
#: largest handwheel angle, rad (3 turns each way: beyond the lock of any road car)
MAX_STEER_ANGLE_RAD = 6.0 * np.pi
#: most samples of one run (80 MB per channel)
MAX_RUN_SAMPLES = 10_000_000


def check_speed(speed_m_s: float) -> float:
    """The speed as a float, m/s, refused outside :data:`SPEED_LIMITS_M_S` (UsageError)."""
    try:
        u = float(speed_m_s)
    except (TypeError, ValueError):
        u = float("nan")
    if not np.isfinite(u) or u <= 0.0:
        raise UsageError(
            f"speed must be a finite number > 0 m/s, got {u:g}",
            "speed_m_s",
            "the bicycle model needs a forward speed",
        )
    lo, hi = SPEED_LIMITS_M_S
    if not lo <= u <= hi:
        raise UsageError(
            f"speed must be between {lo * 3.6:g} and {hi * 3.6:g} km/h "
            f"({lo:.4g}–{hi:.4g} m/s), got {u:g} m/s",
            "speed_m_s",
            "give a road speed",
        )
    return u


@dataclass(frozen=True, eq=False)
class BicycleStateSpace:
    """Linear state space of eq. 10 at one speed.

    Attributes
    ----------
    speed_m_s : float
        Forward speed U, m/s.
    a : ndarray, shape (3, 3)
        State matrix for x = [p_v (kg·m/s), p_J (kg·m²/s), θ_sw (rad)].
    b : ndarray, shape (3,)
        Input vector for u = ω_sw (rad/s): [0, 0, 1].
    c_lat_accel : ndarray, shape (3,)
        a_y = c_lat_accel · x, m/s².
    c_front_force, c_rear_force : ndarray, shape (3,)
        F_yf and F_yr = c · x, N.
    c_yaw_rate, c_lateral_velocity : ndarray, shape (3,)
        r (rad/s) and V (m/s) = c · x.
    """

    speed_m_s: float
    a: np.ndarray
    b: np.ndarray
    c_lat_accel: np.ndarray
    c_front_force: np.ndarray
    c_rear_force: np.ndarray
    c_yaw_rate: np.ndarray
    c_lateral_velocity: np.ndarray

    @property
    def vehicle_matrix(self) -> np.ndarray:
        """The 2×2 block of ``a`` acting on [p_v, p_J] (the vehicle's own dynamics)."""
        return self.a[:2, :2]

    @property
    def steer_column(self) -> np.ndarray:
        """d[p_v, p_J]/dt per rad of handwheel angle: [C_f·g, a·C_f·g]."""
        return self.a[:2, 2]


def state_space(vehicle: VehicleParams, speed_m_s: float) -> BicycleStateSpace:
    """Matrices of eq. 10 (and the output rows of eqs. 5, 6, 12, 13) at one speed.

    Parameters
    ----------
    vehicle : VehicleParams
        Vehicle parameters.
    speed_m_s : float
        Forward speed U > 0, m/s.

    Returns
    -------
    BicycleStateSpace
    """
    u = check_speed(speed_m_s)
    m, j = vehicle.mass_kg, vehicle.yaw_inertia_kg_m2
    a_, b_ = vehicle.cg_to_front_axle_m, vehicle.cg_to_rear_axle_m
    cf, cr = (
        vehicle.cornering_stiffness_front_n_per_rad,
        vehicle.cornering_stiffness_rear_n_per_rad,
    )
    g = vehicle.steering_gain
    a = np.array(
        [
            [-(cf + cr) / (m * u), (b_ * cr - a_ * cf) / (j * u) - m * u / j, cf * g],
            [(b_ * cr - a_ * cf) / (m * u), -(a_**2 * cf + b_**2 * cr) / (j * u), a_ * cf * g],
            [0.0, 0.0, 0.0],
        ]
    )
    b = np.array([0.0, 0.0, 1.0])
    c_front = np.array([-cf / (m * u), -a_ * cf / (j * u), cf * g])
    c_rear = np.array([-cr / (m * u), b_ * cr / (j * u), 0.0])
    return BicycleStateSpace(
        speed_m_s=u,
        a=a,
        b=b,
        c_lat_accel=(c_front + c_rear) / m,
        c_front_force=c_front,
        c_rear_force=c_rear,
        c_yaw_rate=np.array([0.0, 1.0 / j, 0.0]),
        c_lateral_velocity=np.array([1.0 / m, 0.0, 0.0]),
    )


@dataclass(frozen=True)
class Modes:
    """The two vehicle modes (eigenvalues of the [p_v, p_J] block of A).

    Attributes
    ----------
    speed_m_s : float
        Forward speed, m/s.
    eigenvalues : tuple of complex
        λ₁, λ₂, 1/s, sorted by real part then imaginary part.
    natural_frequency_rad_s : float
        ω_n = sqrt(λ₁·λ₂), rad/s.
    damping_ratio : float
        ζ = −(λ₁ + λ₂)/(2·ω_n); > 1 for two real modes.
    """

    speed_m_s: float
    eigenvalues: tuple[complex, complex]
    natural_frequency_rad_s: float
    damping_ratio: float

    @property
    def oscillatory(self) -> bool:
        """True when the modes are a complex pair (ζ < 1)."""
        return self.damping_ratio < 1.0

    @property
    def stable(self) -> bool:
        """True when both eigenvalues have negative real part."""
        return all(ev.real < 0.0 for ev in self.eigenvalues)


def modes(vehicle: VehicleParams, speed_m_s: float) -> Modes:
    """Eigenvalues, natural frequency and damping ratio of the vehicle at one speed.

    Parameters
    ----------
    vehicle : VehicleParams
        Vehicle parameters.
    speed_m_s : float
        Forward speed U > 0, m/s.
    """
    a2 = state_space(vehicle, speed_m_s).vehicle_matrix
    ev = sorted(np.linalg.eigvals(a2).astype(complex), key=lambda z: (round(z.real, 12), z.imag))
    det = float(np.linalg.det(a2))
    trace = float(np.trace(a2))
    wn = float(np.sqrt(abs(det)))
    zeta = float(-trace / (2.0 * wn)) if wn > 0 else float("inf")
    return Modes(
        speed_m_s=float(speed_m_s),
        eigenvalues=(complex(ev[0]), complex(ev[1])),
        natural_frequency_rad_s=wn,
        damping_ratio=zeta,
    )


@dataclass(frozen=True)
class SteadyState:
    """Steady-state cornering gains at one speed (closed forms; Gillespie ch. 6).

    Attributes
    ----------
    speed_m_s : float
        Forward speed U, m/s.
    understeer_gradient_rad_per_m_s2 : float
        K = (m/L)·(b/C_f − a/C_r), rad of road-wheel angle per m/s².
    characteristic_speed_m_s : float
        sqrt(L/K) (inf for a neutral or oversteering car).
    lat_accel_per_road_wheel_angle_m_s2_per_rad : float
        a_y/δ = U²/(L + K·U²).
    yaw_rate_per_road_wheel_angle_per_s : float
        r/δ = U/(L + K·U²), 1/s.
    lat_accel_per_handwheel_angle_m_s2_per_rad : float
        a_y/θ_sw = g·a_y/δ.
    front_force_per_lat_accel_kg : float
        F_yf/a_y = m·b/L, kg.
    rear_force_per_lat_accel_kg : float
        F_yr/a_y = m·a/L, kg.
    aligning_torque_per_handwheel_angle_nm_per_rad : float
        g·c·F_yf/θ_sw, N·m/rad: the in-phase spring rate of the bare model.
    """

    speed_m_s: float
    understeer_gradient_rad_per_m_s2: float
    characteristic_speed_m_s: float
    lat_accel_per_road_wheel_angle_m_s2_per_rad: float
    yaw_rate_per_road_wheel_angle_per_s: float
    lat_accel_per_handwheel_angle_m_s2_per_rad: float
    front_force_per_lat_accel_kg: float
    rear_force_per_lat_accel_kg: float
    aligning_torque_per_handwheel_angle_nm_per_rad: float


def steady_state(vehicle: VehicleParams, speed_m_s: float) -> SteadyState:
    """Steady-state gains of the linear bicycle at one speed.

    Parameters
    ----------
    vehicle : VehicleParams
        Vehicle parameters.
    speed_m_s : float
        Forward speed U > 0, m/s.

    Raises
    ------
    VehicleError
        Above the critical speed of an oversteering vehicle (no steady state).
    """
    u = check_speed(speed_m_s)
    wheelbase, m = vehicle.wheelbase_m, vehicle.mass_kg
    k = vehicle.understeer_gradient_rad_per_m_s2
    denom = wheelbase + k * u**2
    if denom <= 0.0:
        raise VehicleError(
            f"the vehicle oversteers (K = {k:.4g} rad/(m/s^2)) and has no steady "
            f"state at {u * 3.6:.4g} km/h, above its critical speed "
            f"{np.sqrt(-wheelbase / k) * 3.6:.4g} km/h",
            "vehicle",
            "check cg_to_front_axle_m and the cornering stiffnesses",
        )
    ay_delta = u**2 / denom
    g = vehicle.steering_gain
    front_per_ay = m * vehicle.cg_to_rear_axle_m / wheelbase
    return SteadyState(
        speed_m_s=u,
        understeer_gradient_rad_per_m_s2=k,
        characteristic_speed_m_s=float(np.sqrt(wheelbase / k)) if k > 0 else float("inf"),
        lat_accel_per_road_wheel_angle_m_s2_per_rad=ay_delta,
        yaw_rate_per_road_wheel_angle_per_s=u / denom,
        lat_accel_per_handwheel_angle_m_s2_per_rad=g * ay_delta,
        front_force_per_lat_accel_kg=front_per_ay,
        rear_force_per_lat_accel_kg=m * vehicle.cg_to_front_axle_m / wheelbase,
        aligning_torque_per_handwheel_angle_nm_per_rad=g
        * vehicle.trail_m
        * front_per_ay
        * g
        * ay_delta,
    )


@dataclass(frozen=True, eq=False)
class FirstOrderHold:
    """Exact discretisation of [p_v, p_J] for a piecewise-linear handwheel angle.

    ``x[k+1] = phi @ x[k] + gamma0 * θ[k] + gamma1 * θ[k+1]``

    Attributes
    ----------
    dt_s : float
        Sample step, s.
    phi : ndarray, shape (2, 2)
        e^{A·dt}.
    gamma0, gamma1 : ndarray, shape (2,)
        Input vectors of the first-order hold, per rad of handwheel angle.
    """

    dt_s: float
    phi: np.ndarray
    gamma0: np.ndarray
    gamma1: np.ndarray


def first_order_hold(vehicle: VehicleParams, speed_m_s: float, dt_s: float) -> FirstOrderHold:
    """Discretise the vehicle exactly for a handwheel angle linear between samples.

    Parameters
    ----------
    vehicle : VehicleParams
        Vehicle parameters.
    speed_m_s : float
        Forward speed U > 0, m/s.
    dt_s : float
        Sample step, s.
    """
    ss = state_space(vehicle, speed_m_s)
    m = np.zeros((4, 4))
    m[:2, :2] = ss.vehicle_matrix * dt_s
    m[:2, 2] = ss.steer_column * dt_s
    m[2, 3] = 1.0
    e = expm(m)
    return FirstOrderHold(
        dt_s=float(dt_s), phi=e[:2, :2].copy(), gamma0=e[:2, 2] - e[:2, 3], gamma1=e[:2, 3].copy()
    )


@dataclass(frozen=True, eq=False)
class BicycleResponse:
    """Every channel of an open-loop run of the reference model (SI units).

    Attributes
    ----------
    time_s, steer_angle_rad, steer_rate_rad_s, steer_accel_rad_s2 : ndarray
        Time, handwheel angle, rate and acceleration.
    speed_m_s : float
        Constant forward speed.
    lateral_momentum_kg_m_s, yaw_momentum_kg_m2_s : ndarray
        The states p_v and p_J.
    lateral_velocity_m_s, yaw_rate_rad_s : ndarray
        V = p_v/m and r = p_J/J.
    front_force_n, rear_force_n : ndarray
        F_yf and F_yr.
    lat_accel_m_s2 : ndarray
        a_y = (F_yf + F_yr)/m.
    torque : TorqueBreakdown
        The terms of the handwheel torque; ``torque.driver_nm`` is τ_sw.
    """

    time_s: np.ndarray
    steer_angle_rad: np.ndarray
    steer_rate_rad_s: np.ndarray
    steer_accel_rad_s2: np.ndarray
    speed_m_s: float
    lateral_momentum_kg_m_s: np.ndarray
    yaw_momentum_kg_m2_s: np.ndarray
    lateral_velocity_m_s: np.ndarray
    yaw_rate_rad_s: np.ndarray
    front_force_n: np.ndarray
    rear_force_n: np.ndarray
    lat_accel_m_s2: np.ndarray
    torque: TorqueBreakdown

    @property
    def torque_nm(self) -> np.ndarray:
        """The driver's torque τ_sw, N·m."""
        return self.torque.driver_nm

    def to_trace(self, name: str = "open-loop", source: str | None = None) -> Trace:
        """The run as a demand :class:`~sbwopt.trace.Trace` with the vehicle channels."""
        return Trace.from_arrays(
            self.time_s,
            self.steer_angle_rad,
            self.torque.driver_nm,
            self.steer_rate_rad_s,
            speed_m_s=np.full(len(self.time_s), self.speed_m_s),
            lat_accel_m_s2=self.lat_accel_m_s2,
            yaw_rate_rad_s=self.yaw_rate_rad_s,
            name=name,
            source=source,
        )


def _check_input(time_s, steer_angle_rad) -> tuple[np.ndarray, np.ndarray, float]:
    t = np.asarray(time_s, dtype=float)
    theta = np.asarray(steer_angle_rad, dtype=float)
    if t.ndim != 1 or theta.ndim != 1 or len(t) != len(theta):
        raise UsageError(
            f"time_s and steer_angle_rad must be 1-D of equal length, got shapes "
            f"{t.shape} and {theta.shape}",
            "simulate_open_loop",
        )
    if len(t) < 3:
        raise UsageError(
            f"an open-loop run needs at least 3 samples, got {len(t)}",
            "simulate_open_loop",
            "give a longer input",
        )
    if len(t) > MAX_RUN_SAMPLES:
        raise UsageError(
            f"an open-loop run takes at most {MAX_RUN_SAMPLES} samples, got {len(t)}",
            "simulate_open_loop",
            "give a shorter input",
        )
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(theta))):
        raise UsageError("time_s and steer_angle_rad must be finite", "simulate_open_loop")
    peak = float(np.max(np.abs(theta)))
    if peak > MAX_STEER_ANGLE_RAD:
        raise UsageError(
            f"steer_angle_rad reaches {peak:.4g} rad ({np.rad2deg(peak):.4g} deg), "
            f"beyond the {MAX_STEER_ANGLE_RAD:.4g} rad (3 turns) of a handwheel",
            "simulate_open_loop",
            "check the angle's unit (rad or deg)",
        )
    d = np.diff(t)
    dt = (t[-1] - t[0]) / (len(t) - 1)
    if np.any(d <= 0.0) or np.any(np.abs(d - dt) > _UNIFORM_RTOL * dt):
        raise UsageError(
            "time_s must increase with a uniform step",
            "simulate_open_loop",
            "resample the input onto a uniform time grid",
        )
    return t, theta, float(dt)


def respond(vehicle: VehicleParams, time_s, steer_angle_rad, speed_m_s: float) -> BicycleResponse:
    """Open-loop response of the reference model to a handwheel-angle history.

    The angle is taken as linear between samples (first-order hold), for which
    the state update is exact.  The run starts in the steady state of the first
    sample's angle (straight running for an input that starts at 0).  The rate
    ω and acceleration dω/dt that enter the torque are second-order finite
    differences of the sampled angle (:func:`sbwopt.trace.derive_rate`, applied
    twice), consistent with the ``steer_rate_rad_s`` of the trace.
    The steering friction option follows the sampled angle itself from a
    relaxed start; it changes the torque only.

    Parameters
    ----------
    vehicle : VehicleParams
        Vehicle parameters (and options).
    time_s : array_like
        Uniform sample times, s.
    steer_angle_rad : array_like
        Handwheel angle θ_sw, rad, positive to the left.
    speed_m_s : float
        Constant forward speed U > 0, m/s.

    Returns
    -------
    BicycleResponse
    """
    u = check_speed(speed_m_s)
    t, theta, dt = _check_input(time_s, steer_angle_rad)
    ss = state_space(vehicle, u)
    hold = first_order_hold(vehicle, u, dt)
    # steady state of the first angle: 0 = A2·x + B2·θ0
    a2, b2 = ss.vehicle_matrix, ss.steer_column
    theta0 = float(theta[0])
    x0 = -np.linalg.solve(a2, b2 * theta0) if theta0 != 0.0 else np.zeros(2)
    # x̃[k] = x[k] − Γ1·θ[k] turns the first-order hold into a proper system:
    # x̃[k+1] = Φ·x̃[k] + (Φ·Γ1 + Γ0)·θ[k],  x[k] = x̃[k] + Γ1·θ[k]
    b_tilde = hold.phi @ hold.gamma1 + hold.gamma0
    from scipy.signal import lfilter, ss2tf  # on first use: scipy.signal takes about 1 s

    num, den = ss2tf(hold.phi, b_tilde[:, None], np.eye(2), hold.gamma1[:, None])
    du = theta - theta0
    states = np.vstack([lfilter(num[i], den, du) for i in range(2)]) + x0[:, None]
    p_v, p_j = states[0], states[1]
    full = np.vstack([p_v, p_j, theta])
    f_yf = ss.c_front_force @ full
    f_yr = ss.c_rear_force @ full
    omega = derive_rate(t, theta)
    omega_dot = derive_rate(t, omega)
    torque = handwheel_torque(vehicle, u, omega, omega_dot, f_yf, steer_angle_rad=theta)
    return BicycleResponse(
        time_s=t,
        steer_angle_rad=theta,
        steer_rate_rad_s=omega,
        steer_accel_rad_s2=omega_dot,
        speed_m_s=u,
        lateral_momentum_kg_m_s=p_v,
        yaw_momentum_kg_m2_s=p_j,
        lateral_velocity_m_s=p_v / vehicle.mass_kg,
        yaw_rate_rad_s=p_j / vehicle.yaw_inertia_kg_m2,
        front_force_n=f_yf,
        rear_force_n=f_yr,
        lat_accel_m_s2=(f_yf + f_yr) / vehicle.mass_kg,
        torque=torque,
    )


def simulate_open_loop(
    vehicle: VehicleParams,
    time_s,
    steer_angle_rad,
    speed_m_s: float,
    *,
    name: str = "open-loop",
    source: str | None = None,
) -> Trace:
    """Open-loop run of the reference model, as a demand trace.

    Parameters
    ----------
    vehicle : VehicleParams
        Vehicle parameters (and options, e.g. the hydraulic assist).
    time_s : array_like
        Uniform sample times, s.
    steer_angle_rad : array_like
        Handwheel angle θ_sw, rad, positive to the left.
    speed_m_s : float
        Constant forward speed U > 0, m/s.
    name, source : str
        Trace name and origin (for messages).

    Returns
    -------
    Trace
        With ``speed_m_s``, ``lat_accel_m_s2`` and ``yaw_rate_rad_s``.  See
        :func:`respond` for the channels behind it.
    """
    return respond(vehicle, time_s, steer_angle_rad, speed_m_s).to_trace(name=name, source=source)
