"""Metrics of an allocation (docs/allocation.md): per trace, then aggregated.

Given τ_s, τ_b, τ_m on n samples of step Δt and τ_sbw = τ_s + τ_b + τ_m:

- ``pi_nm2`` = mean((τ_req − τ_sbw)²), the thesis performance index (eq. 19);
- ``peak_*_torque_nm`` = max |τ|, ``peak_*_current_a`` = max |i|,
  ``peak_*_power_w`` = max R·i²;
- ``*_energy_j`` = trapezoidal integral of R·i² over the trace,
  ``energy_j`` = motor + brake (the copper energy);
- ``supply_energy_j`` = what the supply delivers, per drive
  ∫ max(0, R·i² + P_mech)/η_drive dt + P_standby·T (trapezoid, T the trace's
  duration), motor plus brake, where P_mech = −K_e·ω_m·i is the mechanical
  power the motor delivers to the handwheel (positive where it drives it;
  where it absorbs power, the power it regenerates is not credited) and the
  brake has no such term (:func:`supply_energy_j`);
- ``*_on_pct`` = 100 × share of samples with |i| > 1e-6 A;
- ``cost_usd``, ``mass_kg`` = sums over the parts present;
- ``backlash_deg`` = the lash felt at the handwheel: the backlash of the
  motor's transmission plus that of the brake's (0 for direct drives).

``pi_nm2`` compares with τ_req the torque the driver feels, τ_sbw plus the
handwheel rim's own J_hw·α where the design has a handwheel inertia: the
demand the parts render is then τ_req − J_hw·α
(:func:`sbwopt.allocation.drivetrain.rendered_demand`), and that is the
``torque_req_nm`` given here.

Across traces, energies, ``pi_nm2`` and ``*_on_pct`` are (weighted) means and
peaks are maxima.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = [
    "Metrics",
    "METRIC_NAMES",
    "ON_CURRENT_A",
    "trapezoid",
    "supply_energy_j",
    "compute_metrics",
    "aggregate_metrics",
    "MEAN_METRICS",
    "SAME_METRICS",
    "RMS_METRICS",
]

#: a part counts as "on" in a sample when |i| exceeds this, A
ON_CURRENT_A = 1e-6


#: every metric name, in report order (docs/allocation.md, "Metrics")
METRIC_NAMES: tuple[str, ...] = (
    "pi_nm2",
    "energy_j",
    "supply_energy_j",
    "motor_energy_j",
    "brake_energy_j",
    "peak_spring_torque_nm",
    "peak_brake_torque_nm",
    "peak_motor_torque_nm",
    "peak_sbw_torque_nm",
    "peak_brake_current_a",
    "peak_motor_current_a",
    "peak_brake_power_w",
    "peak_motor_power_w",
    "rms_motor_torque_nm",
    "brake_on_pct",
    "motor_on_pct",
    "cost_usd",
    "mass_kg",
    "backlash_deg",
)


class Metrics(dict[str, float]):
    """The metrics of docs/allocation.md for one trace or aggregated over several.

    A read-only ``dict`` from metric name to value (so ``m["energy_j"]``,
    ``dict(m)`` and ``json.dumps(m)`` work) whose values are also attributes
    (``m.energy_j``).  Every name carries its unit; parts absent from the
    design contribute zeros.  Build it with every name of :data:`METRIC_NAMES`
    as a keyword.

    Raises
    ------
    TypeError
        If a name is missing or unknown, or on any attempt to change it.
    """

    __slots__ = ()

    def __init__(self, **values: float):
        missing = [k for k in METRIC_NAMES if k not in values]
        unknown = [k for k in values if k not in METRIC_NAMES]
        if missing or unknown:
            raise TypeError(
                f"Metrics needs exactly the names of METRIC_NAMES; missing "
                f"{missing}, unknown {unknown}"
            )
        super().__init__((k, float(values[k])) for k in METRIC_NAMES)

    def __getattr__(self, name: str) -> float:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(f"'Metrics' has no metric {name!r}") from None

    def _read_only(self, *args: object, **kwargs: object) -> None:
        raise TypeError("Metrics is read-only; build a new one instead")

    # a read-only mapping: every mutator raises (the signatures differ from dict's)
    __setitem__ = __delitem__ = __setattr__ = __delattr__ = _read_only
    clear = pop = popitem = setdefault = update = __ior__ = _read_only  # type: ignore[assignment]

    def __reduce__(self):
        return (_rebuild_metrics, (dict(self),))

    def __repr__(self) -> str:
        return "Metrics(" + ", ".join(f"{k}={v!r}" for k, v in self.items()) + ")"

    def to_dict(self) -> dict[str, float]:
        """The metrics as a plain ``{name: float}`` dict."""
        return dict(self)


def _rebuild_metrics(values: dict[str, float]) -> Metrics:
    return Metrics(**values)


#: how each metric aggregates over traces: weighted means (the rest are maxima, but for
#: :data:`SAME_METRICS`, the design's own values, and :data:`RMS_METRICS`)
MEAN_METRICS = frozenset(
    {
        "pi_nm2",
        "energy_j",
        "supply_energy_j",
        "motor_energy_j",
        "brake_energy_j",
        "brake_on_pct",
        "motor_on_pct",
    }
)
#: metrics of the design itself, the same on every trace
SAME_METRICS = frozenset({"cost_usd", "mass_kg", "backlash_deg"})
#: metrics aggregated as a weighted root mean square
RMS_METRICS = frozenset({"rms_motor_torque_nm"})


def trapezoid(y: np.ndarray, dt_s: float) -> float:
    """Trapezoidal integral of uniformly sampled ``y`` with step ``dt_s``.

    Parameters
    ----------
    y : ndarray
        Samples (e.g. power, W).
    dt_s : float
        Sample step, s.

    Returns
    -------
    float
        The integral (e.g. energy, J).
    """
    y = np.asarray(y, dtype=float)
    if y.size < 2:
        return 0.0
    return float(dt_s * (y.sum() - 0.5 * (y[0] + y[-1])))


@np.errstate(over="ignore", invalid="ignore")
def supply_energy_j(
    current_a: np.ndarray,
    resistance_ohm,
    dt_s: float,
    *,
    back_emf_v_s_per_rad=0.0,
    speed_rad_s: np.ndarray | None = None,
    drive_efficiency=1.0,
    standby_power_w=0.0,
    copper_power_w: np.ndarray | None = None,
) -> np.ndarray:
    """Energy one drive draws from the supply over a trace, J.

    ∫ max(0, R·i² − K_e·ω_m·i)/η_drive dt + P_standby·T, trapezoidal, T the
    trace's duration.  In sbwopt's sign convention (the torque the driver
    applies, so that τ·ω ≥ 0 is power into the part), K_e·ω_m·i is the
    mechanical power the motor absorbs: −K_e·ω_m·i is the work it delivers to
    the handwheel, added to the copper loss, and where it absorbs more than
    its copper loss (regeneration) the sample counts 0, not less.

    Parameters
    ----------
    current_a : ndarray
        Current, A, shape (n,) or (k, n) for k drives on one trace.
    resistance_ohm : float or ndarray
        Winding (coil) resistance, Ω, scalar or shape (k,).
    dt_s : float
        Sample step, s.
    back_emf_v_s_per_rad : float or ndarray
        Back-EMF constant K_e, V·s/rad (0 for a brake), scalar or (k,).
    speed_rad_s : ndarray, optional
        The drive's shaft speed ω_m (N·ω for a motor behind a ratio N), rad/s,
        shape (n,); None for a brake.
    drive_efficiency : float or ndarray
        η_drive in (0, 1] (default 1).
    standby_power_w : float or ndarray
        P_standby, W (default 0).
    copper_power_w : ndarray, optional
        R·i², W, where the caller has it already (the same shape as the current).

    Returns
    -------
    ndarray
        Energy, J, shape () or (k,).
    """
    i = np.asarray(current_a, float)
    r = np.asarray(resistance_ohm, float)
    if i.ndim == 2:
        r = r[..., None]
    power = r * i * i if copper_power_w is None else copper_power_w
    if speed_rad_s is not None:
        ke = np.asarray(back_emf_v_s_per_rad, float)
        if i.ndim == 2:
            ke = ke[..., None]
        power = power - ke * np.asarray(speed_rad_s, float) * i
    power = np.maximum(power, 0.0)
    n = i.shape[-1]
    integral = (
        dt_s * (power.sum(axis=-1) - 0.5 * (power[..., 0] + power[..., -1]))
        if n >= 2
        else np.zeros(i.shape[:-1])
    )
    duration = dt_s * max(n - 1, 0)
    eta = np.asarray(drive_efficiency, float)
    return np.asarray(integral / eta + np.asarray(standby_power_w, float) * duration)


def _peak(a: np.ndarray) -> float:
    return float(np.max(np.abs(a))) if a.size else 0.0


@np.errstate(over="ignore", invalid="ignore")  # overflow gives inf: callers check finiteness
def compute_metrics(
    torque_req_nm: np.ndarray,
    spring_torque_nm: np.ndarray,
    brake_torque_nm: np.ndarray,
    motor_torque_nm: np.ndarray,
    brake_current_a: np.ndarray,
    motor_current_a: np.ndarray,
    dt_s: float,
    *,
    brake_resistance_ohm: float = 0.0,
    motor_resistance_ohm: float = 0.0,
    cost_usd: float = 0.0,
    mass_kg: float = 0.0,
    backlash_deg: float = 0.0,
    motor_speed_rad_s: np.ndarray | None = None,
    motor_back_emf_v_s_per_rad: float = 0.0,
    motor_drive_efficiency: float = 1.0,
    motor_standby_power_w: float = 0.0,
    brake_drive_efficiency: float = 1.0,
    brake_standby_power_w: float = 0.0,
) -> Metrics:
    """Metrics of one allocation on one trace.

    Parameters
    ----------
    torque_req_nm : ndarray
        The torque the parts are to render, N·m: τ_req, or τ_req − J_hw·α
        for a handwheel of inertia J_hw.
    spring_torque_nm, brake_torque_nm, motor_torque_nm : ndarray
        Part torques, N·m (zeros for absent parts).
    brake_current_a, motor_current_a : ndarray
        Coil and motor currents, A.
    dt_s : float
        Sample step, s.
    brake_resistance_ohm, motor_resistance_ohm : float
        Coil and winding resistances, Ω (0 for absent parts).
    cost_usd, mass_kg : float
        Totals over the parts present.
    backlash_deg : float
        Backlash felt at the handwheel, deg (the design's transmissions).
    motor_speed_rad_s : ndarray, optional
        The motor's shaft speed N·ω, rad/s, for the back-EMF term of
        ``supply_energy_j`` (None: no such term).
    motor_back_emf_v_s_per_rad : float
        The motor's K_e, V·s/rad.
    motor_drive_efficiency, brake_drive_efficiency : float
        η_drive of each part's drive in (0, 1] (default 1).
    motor_standby_power_w, brake_standby_power_w : float
        Standby power of each drive, W (default 0; give 0 for an absent part).
    """
    sbw = spring_torque_nm + brake_torque_nm + motor_torque_nm
    err = torque_req_nm - sbw
    p_b = brake_resistance_ohm * brake_current_a**2
    p_m = motor_resistance_ohm * motor_current_a**2
    e_b = trapezoid(p_b, dt_s)
    e_m = trapezoid(p_m, dt_s)
    n = max(len(torque_req_nm), 1)
    supply = float(
        supply_energy_j(
            motor_current_a,
            motor_resistance_ohm,
            dt_s,
            back_emf_v_s_per_rad=motor_back_emf_v_s_per_rad,
            speed_rad_s=motor_speed_rad_s,
            drive_efficiency=motor_drive_efficiency,
            standby_power_w=motor_standby_power_w,
        )
    ) + float(
        supply_energy_j(
            brake_current_a,
            brake_resistance_ohm,
            dt_s,
            drive_efficiency=brake_drive_efficiency,
            standby_power_w=brake_standby_power_w,
        )
    )
    return Metrics(
        pi_nm2=float(np.mean(err**2)),
        energy_j=e_m + e_b,
        supply_energy_j=supply,
        motor_energy_j=e_m,
        brake_energy_j=e_b,
        peak_spring_torque_nm=_peak(spring_torque_nm),
        peak_brake_torque_nm=_peak(brake_torque_nm),
        peak_motor_torque_nm=_peak(motor_torque_nm),
        peak_sbw_torque_nm=_peak(sbw),
        peak_brake_current_a=_peak(brake_current_a),
        peak_motor_current_a=_peak(motor_current_a),
        peak_brake_power_w=float(np.max(p_b)) if p_b.size else 0.0,
        peak_motor_power_w=float(np.max(p_m)) if p_m.size else 0.0,
        rms_motor_torque_nm=float(np.sqrt(np.mean(motor_torque_nm**2))),
        brake_on_pct=100.0 * np.count_nonzero(np.abs(brake_current_a) > ON_CURRENT_A) / n,
        motor_on_pct=100.0 * np.count_nonzero(np.abs(motor_current_a) > ON_CURRENT_A) / n,
        cost_usd=float(cost_usd),
        mass_kg=float(mass_kg),
        backlash_deg=float(backlash_deg),
    )


def _weighted_mean(w: np.ndarray, vals: np.ndarray) -> float:
    """Σ w·v for weights summing to 1, with zero-weight entries left out (0·inf is not 0)."""
    keep = w > 0
    return float(np.dot(w[keep], vals[keep]))


def aggregate_metrics(items: Sequence[Metrics], weights: Sequence[float] | None = None) -> Metrics:
    """Aggregate per-trace metrics over the traces of a study (docs/allocation.md).

    Energies, ``pi_nm2`` and ``*_on_pct`` are weighted means; peaks are maxima;
    ``rms_motor_torque_nm`` is the weighted root-mean-square of the per-trace
    values; cost, mass and backlash are those of the design.

    Parameters
    ----------
    items : sequence of Metrics
        One per trace, all of the same design.
    weights : sequence of float, optional
        Non-negative, finite per-trace weights (equal by default); normalised to
        sum 1, first divided by their largest so that weights near the largest
        float cannot overflow the sum.

    Notes
    -----
    A non-finite per-trace value gives a non-finite aggregate (NaN or inf),
    never a finite number that hides it.
    """
    if not items:
        raise ValueError("aggregate_metrics needs at least one Metrics")
    w = np.ones(len(items)) if weights is None else np.asarray(weights, dtype=float)
    if w.shape != (len(items),) or np.any(w < 0) or not np.isfinite(w).all() or w.max() <= 0:
        raise ValueError(f"weights must be {len(items)} non-negative numbers with a positive sum")
    w = w / w.max()  # in [0, 1], the largest exactly 1: the sum below is in [1, n]
    w = w / w.sum()
    out: dict[str, float] = {}
    for name in METRIC_NAMES:
        vals = np.array([getattr(m, name) for m in items], dtype=float)
        if name in MEAN_METRICS:
            out[name] = _weighted_mean(w, vals)
        elif name in RMS_METRICS:
            top = float(np.max(np.abs(vals)))  # scaled by the largest: no overflow in v²
            if np.isfinite(top) and top > 0:
                out[name] = top * float(np.sqrt(_weighted_mean(w, (vals / top) ** 2)))
            else:
                out[name] = float(np.sqrt(_weighted_mean(w, vals**2)))
        elif name in SAME_METRICS:
            out[name] = float(vals[0])
        else:
            out[name] = float(vals.max())
    return Metrics(**out)
