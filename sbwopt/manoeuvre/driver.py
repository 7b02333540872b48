"""A closed-loop driver: MacAdam's optimal preview with delay and neuromuscular lag.

MacAdam (1980, 1981) models the driver as a preview controller that knows the
vehicle's dynamics (an internal model): at each instant he chooses the
handwheel command which, held constant over the preview interval, best brings
the predicted lateral position onto the target path previewed ahead.  With
the arm–vehicle model ż = f·z + g·θ_cmd (z = [y, ψ, V, r, θ_sw]; the lateral
bicycle of :mod:`sbwopt.vehicle.bicycle` in path coordinates plus the
first-order neuromuscular lag θ_sw' = (θ_cmd − θ_sw)/T_n), a held command
gives at η after the decision::

    ŷ(η) = h(η)·z + g(η)·θ_cmd,   h(η) = e_yᵀ·e^{f·η},   g(η) = e_yᵀ·∫₀^η e^{f·s} ds·g

and MacAdam's cost Σ_i [y_ref(x + U·η_i) − ŷ(η_i)]² over preview points
η_i ∈ (0, T] is least for::

    θ_cmd = Σ_i g_i·(y_ref,i − h_i·z) / Σ_i g_i²

With one point (η = T) this is the single-point preview law
θ_cmd = (y_ref(x + U·T) − h_T·z)/g_T, the default here.  The driver acts
after a reaction (transport) delay τ; he bridges it with his internal model,
evaluating the law on the state predicted τ ahead from the commands already
in flight (without his own steering noise, which he does not know), and
previews from t + τ.  The delay therefore shifts a run in time without
destabilising it, and the lag keeps the handwheel rate continuous so that
dω/dt in the torque (eq. 11) stays bounded.

References
----------
C. C. MacAdam, "An optimal preview control for linear systems", J. Dyn. Sys.
Meas. Control 102(3):188–190, 1980.
C. C. MacAdam, "Application of an optimal preview control for simulation of
closed-loop automobile driving", IEEE Trans. Syst. Man Cybern. SMC-11(6):
393–399, 1981.
C. C. MacAdam, "Understanding and modeling the human driver", Vehicle System
Dynamics 40(1–3):101–134, 2003.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from ..errors import ManoeuvreError
from ..vehicle.bicycle import state_space
from ..vehicle.params import VehicleParams

__all__ = ["PreviewDriver", "PathModel", "path_model", "ArmVehicleModel", "PreviewLaw"]


@dataclass(frozen=True)
class PreviewDriver:
    """Parameters of the preview driver (MacAdam; see the module docstring).

    Attributes
    ----------
    preview_time_s : float
        T, how far ahead the driver aims, s.
    delay_s : float
        τ, reaction (transport) delay, s.
    neuromuscular_lag_s : float
        T_n, time constant of the arm–handwheel response, s.
    preview_points : int
        Points of the preview window (1: single-point preview at T; more: the
        window (0, T] of MacAdam's optimal preview, uniformly weighted).
    """

    preview_time_s: float = 0.9
    delay_s: float = 0.2
    neuromuscular_lag_s: float = 0.1
    preview_points: int = 1

    def __post_init__(self) -> None:
        for key in ("preview_time_s", "neuromuscular_lag_s"):
            val = getattr(self, key)
            if not (np.isfinite(val) and val > 0):
                raise ManoeuvreError(f"{key} must be > 0, got {val!r}", "driver")
        if not (np.isfinite(self.delay_s) and self.delay_s >= 0):
            raise ManoeuvreError(f"delay_s must be >= 0, got {self.delay_s!r}", "driver")
        if not (isinstance(self.preview_points, int) and 1 <= self.preview_points <= 100):
            raise ManoeuvreError(
                f"preview_points must be a whole number in 1..100, got {self.preview_points!r}",
                "driver",
            )

    def law(self, vehicle: VehicleParams, speed_m_s: float, dt_s: float) -> PreviewLaw:
        """The discrete control law of this driver for a vehicle, speed (m/s) and step (s)."""
        return PreviewLaw.build(self, vehicle, speed_m_s, dt_s)


@dataclass(frozen=True, eq=False)
class PathModel:
    """The linear vehicle in path coordinates s = [y, ψ, V, r] (small angles).

    ``ṡ = f @ s + g * δ`` with δ the road-wheel angle (rad); ẏ = V + U·ψ, ψ̇ = r.

    Attributes
    ----------
    speed_m_s : float
        Forward speed, m/s.
    f : ndarray, shape (4, 4)
        State matrix.
    g : ndarray, shape (4,)
        Input vector per rad of road-wheel angle.
    """

    speed_m_s: float
    f: np.ndarray
    g: np.ndarray


def path_model(vehicle: VehicleParams, speed_m_s: float) -> PathModel:
    """The bicycle of :mod:`sbwopt.vehicle.bicycle` with lateral position and heading.

    Parameters
    ----------
    vehicle : VehicleParams
        Vehicle parameters.
    speed_m_s : float
        Forward speed, m/s.
    """
    ss = state_space(vehicle, speed_m_s)
    scale = np.array([vehicle.mass_kg, vehicle.yaw_inertia_kg_m2])
    # [V, r] = [p_v/m, p_J/J]: d[V, r]/dt = D⁻¹·A·D·[V, r] + D⁻¹·B·δ
    a_vr = ss.vehicle_matrix * scale[None, :] / scale[:, None]
    b_vr = ss.steer_column / scale / vehicle.steering_gain
    u = ss.speed_m_s
    f = np.zeros((4, 4))
    f[0, 1] = u
    f[0, 2] = 1.0
    f[1, 3] = 1.0
    f[2:, 2:] = a_vr
    g = np.concatenate([[0.0, 0.0], b_vr])
    return PathModel(speed_m_s=u, f=f, g=g)


@dataclass(frozen=True, eq=False)
class ArmVehicleModel:
    """Vehicle in path coordinates plus the neuromuscular lag: z = [y, ψ, V, r, θ_sw].

    ``ż = f @ z + g * θ_cmd`` with θ' = (θ_cmd − θ)/T_n and δ = θ/ratio.  The
    driver knows this model (MacAdam's internal model); the simulation uses it
    too, so the driver's predictions are exact apart from his steering noise.

    Attributes
    ----------
    f : ndarray, shape (5, 5)
        State matrix.
    g : ndarray, shape (5,)
        Input vector per rad of commanded handwheel angle.
    """

    f: np.ndarray
    g: np.ndarray

    @classmethod
    def build(cls, vehicle: VehicleParams, speed_m_s: float, lag_s: float) -> ArmVehicleModel:
        """Assemble the model for a vehicle, speed (m/s) and neuromuscular lag (s)."""
        pm = path_model(vehicle, speed_m_s)
        f = np.zeros((5, 5))
        f[:4, :4] = pm.f
        f[:4, 4] = pm.g * vehicle.steering_gain
        f[4, 4] = -1.0 / lag_s
        g = np.zeros(5)
        g[4] = 1.0 / lag_s
        return cls(f=f, g=g)

    def _hold(self, horizon_s: float) -> tuple[np.ndarray, np.ndarray]:
        m = np.zeros((6, 6))
        m[:5, :5] = self.f * horizon_s
        m[:5, 5] = self.g * horizon_s
        e = expm(m)
        return e[:5, :5], e[:5, 5]

    def discrete(self, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Exact zero-order-hold discretisation (Φ, Γ) for a step dt_s (s)."""
        return self._hold(dt_s)

    def preview(
        self, preview_time_s: float, points: int = 1
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Preview of the lateral position for a command held over the window.

        ``ŷ(t + η_i) = h_i·z(t) + g_i·θ_cmd`` at η_i = T·i/points, i = 1 … points.

        Parameters
        ----------
        preview_time_s : float
            Preview time T, s.
        points : int
            Number of preview points (1: single-point preview at T).

        Returns
        -------
        tuple of ndarray
            ``(eta_s, h, g)``: the preview times (points,), the rows h_i
            (points, 5) and the gains g_i (points,), m per rad of command.
        """
        eta = preview_time_s * np.arange(1, points + 1) / points
        h = np.empty((points, 5))
        g = np.empty(points)
        for i, tau in enumerate(eta):
            e, gam = self._hold(float(tau))
            h[i] = e[0]
            g[i] = gam[0]
        if np.sum(g**2) <= 0.0 or g[-1] <= 0.0:
            raise ManoeuvreError(
                f"preview gain is {g[-1]:.3g} m/rad at a preview of {preview_time_s} s",
                "driver",
                "use a longer preview time",
            )
        return eta, h, g

    def predictor(self, dt_s: float, delay_steps: int) -> tuple[np.ndarray, np.ndarray]:
        """Matrices that predict the state ``delay_steps`` ahead from the commands in flight.

        ``z[k + d] = P @ z[k] + Q @ cmd[k:k + d]``.
        """
        phi, gam = self.discrete(dt_s)
        d = int(delay_steps)
        q = np.zeros((5, d))
        power = np.eye(5)
        for j in range(d - 1, -1, -1):
            q[:, j] = power @ gam
            power = phi @ power
        return power, q


@dataclass(frozen=True, eq=False)
class PreviewLaw:
    """The driver's control law at one speed and sample step.

    At step k the driver predicts the state ``delay_steps`` ahead from the
    commands already in flight (``z_ahead = pred_state @ z + pred_input @
    in_flight``) and issues ``θ_cmd = feed − k_row @ z_ahead``, where ``feed``
    is the weighted previewed target ``Σ_i weights_i · y_ref(x + U·(τ + η_i))``.

    Attributes
    ----------
    eta_s : ndarray
        Preview times η_i after the delay, s.
    weights : ndarray
        g_i / Σ g², rad of command per m of previewed target.
    k_row : ndarray, shape (5,)
        Σ g_i·h_i / Σ g², state feedback, rad per unit of each state.
    delay_steps : int
        Reaction delay in samples.
    pred_state : ndarray, shape (5, 5)
        Φ^d.
    pred_input : ndarray, shape (5, d)
        Effect of each in-flight command on the predicted state.
    phi : ndarray, shape (5, 5)
        One-step transition of the arm–vehicle model.
    gamma : ndarray, shape (5,)
        One-step input vector of the arm–vehicle model.
    """

    eta_s: np.ndarray
    weights: np.ndarray
    k_row: np.ndarray
    delay_steps: int
    pred_state: np.ndarray
    pred_input: np.ndarray
    phi: np.ndarray
    gamma: np.ndarray

    @classmethod
    def build(
        cls, driver: PreviewDriver, vehicle: VehicleParams, speed_m_s: float, dt_s: float
    ) -> PreviewLaw:
        """Assemble the law (see :class:`PreviewDriver` for the model)."""
        plant = ArmVehicleModel.build(vehicle, speed_m_s, driver.neuromuscular_lag_s)
        phi, gamma = plant.discrete(dt_s)
        eta, h, g = plant.preview(driver.preview_time_s, driver.preview_points)
        norm = float(np.sum(g**2))
        delay = int(round(driver.delay_s / dt_s))
        pred_state, pred_input = plant.predictor(dt_s, delay)
        return cls(
            eta_s=eta,
            weights=g / norm,
            k_row=(g @ h) / norm,
            delay_steps=delay,
            pred_state=pred_state,
            pred_input=pred_input,
            phi=phi,
            gamma=gamma,
        )
