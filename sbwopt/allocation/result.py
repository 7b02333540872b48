"""The result of allocating a trace's torque between a design's parts."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import pandas as pd

from ..design import Design
from ..metrics import Metrics, compute_metrics
from ..trace import Trace
from .drivetrain import design_backlash_deg, rendered_demand

__all__ = ["AllocationResult", "TIMESERIES_COLUMNS", "NON_FINITE"]

#: status of an allocation whose torques, currents or metrics are not all finite numbers
NON_FINITE = "non_finite"

#: columns of ``sbwopt allocate --timeseries`` (docs/traces.md, allocation output)
TIMESERIES_COLUMNS = (
    "time_s",
    "torque_nm",
    "spring_torque_nm",
    "brake_torque_nm",
    "motor_torque_nm",
    "brake_current_a",
    "motor_current_a",
    "sbw_torque_nm",
)


@dataclass(frozen=True, eq=False)
class AllocationResult:
    """Torques and currents of every part, sample by sample, with their metrics.

    Attributes
    ----------
    design : Design
        The parts.
    trace : Trace
        The demand that was allocated.
    strategy : str
        ``"heuristic"`` or ``"optimal"``.
    spring_torque_nm, brake_torque_nm, motor_torque_nm : ndarray
        Part torques, N·m (zeros for absent parts).
    brake_current_a, motor_current_a : ndarray
        Currents, A.
    status : str
        How the allocation ended (``"ok"`` for the heuristic; the solver's
        status for optimisation, ``"solver_failed:<word>"`` where it did not
        finish); ``"non_finite"`` whenever a torque, a current or a metric is
        not a finite number (overflow), whatever the strategy said.
    feasible : bool
        Whether every part stayed within its ratings (always false for a
        ``non_finite`` or ``solver_failed`` result).
    violations : tuple of str
        One sentence per broken rating (empty when feasible).
    pi_budget_met : bool or None
        Whether the PI budget was met (None where no budget applies).
    info : dict
        Solver details (method, iterations, multiplier or relaxation gap).
    handwheel_inertia_kg_m2 : float
        Inertia J_hw of the handwheel's own rim, kg·m² (default 0): the parts
        rendered τ_req − J_hw·α (:attr:`rendered_demand_nm`), and ``pi_nm2``
        compares τ_sbw + J_hw·α, the torque the driver feels, with τ_req.
    metrics : Metrics
        The metrics of this allocation (docs/allocation.md).
    """

    design: Design
    trace: Trace
    strategy: str
    spring_torque_nm: np.ndarray
    brake_torque_nm: np.ndarray
    motor_torque_nm: np.ndarray
    brake_current_a: np.ndarray
    motor_current_a: np.ndarray
    status: str = "ok"
    feasible: bool = True
    violations: tuple[str, ...] = ()
    pi_budget_met: bool | None = None
    info: dict[str, Any] = field(default_factory=dict)
    handwheel_inertia_kg_m2: float = 0.0
    metrics: Metrics = field(init=False)

    def __post_init__(self) -> None:
        d = self.design
        mo, br = d.motor, d.brake
        m = compute_metrics(
            self.rendered_demand_nm,
            self.spring_torque_nm,
            self.brake_torque_nm,
            self.motor_torque_nm,
            self.brake_current_a,
            self.motor_current_a,
            self.trace.dt_s,
            brake_resistance_ohm=d.brake.coil_resistance_ohm if d.brake is not None else 0.0,
            motor_resistance_ohm=d.motor.resistance_ohm if d.motor is not None else 0.0,
            cost_usd=d.cost_usd,
            mass_kg=d.mass_kg,
            backlash_deg=design_backlash_deg(d),
            motor_speed_rad_s=(
                d.motor_stage.motor_speed_rad_s(self.trace.steer_rate_rad_s)
                if mo is not None
                else None
            ),
            motor_back_emf_v_s_per_rad=0.0 if mo is None else mo.emf_constant_v_s_per_rad,
            motor_drive_efficiency=mo.drive_efficiency if mo is not None else 1.0,
            motor_standby_power_w=mo.standby_power_w if mo is not None else 0.0,
            brake_drive_efficiency=br.drive_efficiency if br is not None else 1.0,
            brake_standby_power_w=br.standby_power_w if br is not None else 0.0,
        )
        object.__setattr__(self, "metrics", m)
        bad = [k for k, v in m.to_dict().items() if not np.isfinite(v)]
        arrays = (
            self.spring_torque_nm,
            self.brake_torque_nm,
            self.motor_torque_nm,
            self.brake_current_a,
            self.motor_current_a,
        )
        if bad or not all(np.isfinite(a).all() for a in arrays):
            what = ", ".join(bad[:3]) if bad else "a torque or current"
            object.__setattr__(self, "status", NON_FINITE)
            object.__setattr__(self, "feasible", False)
            if self.pi_budget_met is not None:
                object.__setattr__(self, "pi_budget_met", False)
            sentence = (
                f"{what} is not a finite number (the demand or a part's values overflow "
                "double precision)"
            )
            if sentence not in self.violations:  # a result rebuilt from one says it once
                object.__setattr__(self, "violations", tuple(self.violations) + (sentence,))

    @property
    def rendered_demand_nm(self) -> np.ndarray:
        """The torque the parts are to render, τ_req − J_hw·α, N·m (τ_req for J_hw = 0)."""
        return np.asarray(
            rendered_demand(self.trace, self.handwheel_inertia_kg_m2).torque_nm, float
        )

    @property
    def sbw_torque_nm(self) -> np.ndarray:
        """Rendered torque τ_sbw = τ_s + τ_b + τ_m, N·m."""
        return self.spring_torque_nm + self.brake_torque_nm + self.motor_torque_nm

    @property
    def brake_power_w(self) -> np.ndarray:
        """Coil power R·i², W."""
        r = self.design.brake.coil_resistance_ohm if self.design.brake is not None else 0.0
        return r * self.brake_current_a**2

    @property
    def motor_power_w(self) -> np.ndarray:
        """Copper power R·i², W."""
        r = self.design.motor.resistance_ohm if self.design.motor is not None else 0.0
        return r * self.motor_current_a**2

    def to_pandas(self) -> pd.DataFrame:
        """The time series with the ``--timeseries`` columns."""
        import pandas as pd  # on first use: workers that only allocate never load it

        return pd.DataFrame(
            {
                "time_s": np.asarray(self.trace.time_s),
                "torque_nm": np.asarray(self.trace.torque_nm),
                "spring_torque_nm": self.spring_torque_nm,
                "brake_torque_nm": self.brake_torque_nm,
                "motor_torque_nm": self.motor_torque_nm,
                "brake_current_a": self.brake_current_a,
                "motor_current_a": self.motor_current_a,
                "sbw_torque_nm": self.sbw_torque_nm,
            },
            columns=list(TIMESERIES_COLUMNS),
        )

    def to_dict(self) -> dict[str, Any]:
        """Every metric plus ``feasible``, ``strategy``, ``pi_budget_met``, the design and the
        solver's scalar details (``solver``)."""
        d = self.design
        out: dict[str, Any] = {
            "trace": self.trace.name,
            "design_id": d.design_id,
            "spring_id": d.spring.id if d.spring is not None else None,
            "brake_id": d.brake.id if d.brake is not None else None,
            "motor_id": d.motor.id if d.motor is not None else None,
            "spring_rate_nm_per_rad": d.spring_rate_nm_per_rad,
            "strategy": self.strategy,
            "status": self.status,
            "feasible": bool(self.feasible),
            "violations": list(self.violations),
            "pi_budget_met": self.pi_budget_met,
            "handwheel_inertia_kg_m2": float(self.handwheel_inertia_kg_m2),
            # per-sample arrays of the solver (a lagged brake's commands) are not metrics
            "solver": {k: v for k, v in self.info.items() if not isinstance(v, np.ndarray)},
        }
        out.update(self.metrics.to_dict())
        return out

    def __repr__(self) -> str:
        m = self.metrics
        return (
            f"AllocationResult(design={self.design.design_id!r}, strategy={self.strategy!r}, "
            f"feasible={self.feasible}, pi_nm2={m.pi_nm2:.4g}, energy_j={m.energy_j:.4g})"
        )
