"""Metrics of an allocation (docs/allocation.md): per trace, then aggregated.

Given τ_s, τ_b, τ_m on n samples of step Δt and τ_sbw = τ_s + τ_b + τ_m:

- ``pi_nm2`` = mean((τ_req − τ_sbw)²), the thesis performance index (eq. 19);
- ``peak_*_torque_nm`` = max |τ|, ``peak_*_current_a`` = max |i|,
  ``peak_*_power_w`` = max R·i²;
- ``*_energy_j`` = trapezoidal integral of R·i² over the trace,
  ``energy_j`` = motor + brake;
- ``*_on_pct`` = 100 × share of samples with |i| > 1e-6 A;
- ``cost_usd``, ``mass_kg`` = sums over the parts present.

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
    "compute_metrics",
    "aggregate_metrics",
]

#: a part counts as "on" in a sample when |i| exceeds this, A
ON_CURRENT_A = 1e-6


#: every metric name, in report order (docs/allocation.md, "Metrics")
METRIC_NAMES: tuple[str, ...] = (
    "pi_nm2",
    "energy_j",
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


#: how each metric aggregates over traces
_MEAN = {"pi_nm2", "energy_j", "motor_energy_j", "brake_energy_j", "brake_on_pct", "motor_on_pct"}
_SAME = {"cost_usd", "mass_kg"}
_RMS = {"rms_motor_torque_nm"}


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
) -> Metrics:
    """Metrics of one allocation on one trace.

    Parameters
    ----------
    torque_req_nm : ndarray
        Required torque τ_req, N·m.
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
    """
    sbw = spring_torque_nm + brake_torque_nm + motor_torque_nm
    err = torque_req_nm - sbw
    p_b = brake_resistance_ohm * brake_current_a**2
    p_m = motor_resistance_ohm * motor_current_a**2
    e_b = trapezoid(p_b, dt_s)
    e_m = trapezoid(p_m, dt_s)
    n = max(len(torque_req_nm), 1)
    return Metrics(
        pi_nm2=float(np.mean(err**2)),
        energy_j=e_m + e_b,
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
    )


def _weighted_mean(w: np.ndarray, vals: np.ndarray) -> float:
    """Σ w·v for weights summing to 1, with zero-weight entries left out (0·inf is not 0)."""
    keep = w > 0
    return float(np.dot(w[keep], vals[keep]))


def aggregate_metrics(items: Sequence[Metrics], weights: Sequence[float] | None = None) -> Metrics:
    """Aggregate per-trace metrics over the traces of a study (docs/allocation.md).

    Energies, ``pi_nm2`` and ``*_on_pct`` are weighted means; peaks are maxima;
    ``rms_motor_torque_nm`` is the weighted root-mean-square of the per-trace
    values; cost and mass are those of the design.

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
        if name in _MEAN:
            out[name] = _weighted_mean(w, vals)
        elif name in _RMS:
            top = float(np.max(np.abs(vals)))  # scaled by the largest: no overflow in v²
            if np.isfinite(top) and top > 0:
                out[name] = top * float(np.sqrt(_weighted_mean(w, (vals / top) ** 2)))
            else:
                out[name] = float(np.sqrt(_weighted_mean(w, vals**2)))
        elif name in _SAME:
            out[name] = float(vals[0])
        else:
            out[name] = float(vals.max())
    return Metrics(**out)
