"""Allocation strategies: how a design's parts share the demanded torque over time."""

from __future__ import annotations

import math
from dataclasses import replace
from numbers import Real
from typing import TYPE_CHECKING, Literal

from ..errors import UsageError
from .drivetrain import MAX_HANDWHEEL_INERTIA_KG_M2, rendered_demand
from .heuristic import allocate_heuristic
from .optimal import METHODS, allocate_optimal
from .result import TIMESERIES_COLUMNS, AllocationResult
from .supply_cost import OBJECTIVES

if TYPE_CHECKING:
    from ..design import Design
    from ..trace import Trace

__all__ = [
    "allocate",
    "lags",
    "allocate_heuristic",
    "allocate_optimal",
    "AllocationResult",
    "TIMESERIES_COLUMNS",
    "STRATEGIES",
    "METHODS",
    "OBJECTIVES",
    "DEFAULT_PI_MAX_NM2",
    "MAX_HANDWHEEL_INERTIA_KG_M2",
    "check_handwheel_inertia",
]

#: strategy names of :func:`allocate` (and ``sbwopt allocate --strategy``)
STRATEGIES = ("heuristic", "optimal")

#: PI budget of the optimal strategy when none is given, (N·m)²
DEFAULT_PI_MAX_NM2 = 1e-3


def allocate(
    design: Design,
    trace: Trace,
    strategy: Literal["heuristic", "optimal"] = "heuristic",
    pi_max_nm2: float | None = None,
    *,
    method: Literal["auto", "fast", "casadi"] = "auto",
    brake_lag: bool = False,
    handwheel_inertia_kg_m2: float = 0.0,
    minimise: Literal["energy_j", "supply_energy_j"] = "energy_j",
) -> AllocationResult:
    """Allocate a trace's torque between a design's spring, brake and motor.

    Parameters
    ----------
    design : Design
        The parts (:meth:`sbwopt.Design.from_catalog`).
    trace : Trace
        The demand (:func:`sbwopt.load_trace`).
    strategy : {"heuristic", "optimal"}
        ``heuristic``: the thesis's sign-of-power rule; ``optimal``: least
        electrical energy with the PI at most ``pi_max_nm2``.
    pi_max_nm2 : float, optional
        PI budget of the optimal strategy, (N·m)² (default
        :data:`DEFAULT_PI_MAX_NM2`, 1e-3; 0 asks for the least-error allocation).
        The heuristic takes none.
    method : {"auto", "fast", "casadi"}
        The optimal strategy's solver (:func:`allocate_optimal`) for a lag-free
        allocation; a lagged one is always the convex program.
    brake_lag : bool
        Whether the brake's torque lags its current (docs/brake-lag.md): with
        True and a brake that has a ``response_time_s``, the heuristic is
        :func:`~sbwopt.allocation.lag.allocate_lagged_heuristic` and the optimal
        strategy :func:`~sbwopt.allocation.lag.allocate_lagged_optimal`; without
        a brake, without a response time or with False, the lag-free strategies.
    handwheel_inertia_kg_m2 : float
        Inertia J_hw of the SBW handwheel's own rim, kg·m² (0 to 1, default 0).
        The driver holding the rim supplies J_hw·α, so the parts render
        τ_req − J_hw·α (α the handwheel's acceleration from the trace) and
        ``pi_nm2`` compares the torque the driver feels, τ_sbw + J_hw·α, with
        τ_req.  Every strategy allocates that demand; 0 leaves every number
        unchanged.
    minimise : {"energy_j", "supply_energy_j"}
        What the optimal strategy minimises: the copper energy (default), or
        the energy the drives draw from the supply, with the delivered work and
        the drives' efficiency and standby power
        (:func:`~sbwopt.allocation.supply_optimal.allocate_supply_optimal`, a
        convex program per design and trace).  The heuristic takes only the default.

    Returns
    -------
    AllocationResult
        ``metrics`` (every metric of the allocation), ``status``, ``feasible``,
        ``pi_budget_met`` and ``to_pandas()`` (the time series).

    Raises
    ------
    UsageError
        Naming the parameter: an unknown ``strategy`` or ``method``, a
        ``pi_max_nm2`` given to the heuristic, or one that is not a number >= 0,
        or a ``brake_lag`` that is not a bool, or a ``handwheel_inertia_kg_m2``
        that is not a number in [0, 1] kg·m², or an unknown ``minimise`` (or one
        given to the heuristic).
    """
    j_hw = check_handwheel_inertia(handwheel_inertia_kg_m2)
    if minimise not in OBJECTIVES:
        raise UsageError(
            f"unknown quantity {_short(minimise)}",
            "minimise",
            f"use one of {', '.join(OBJECTIVES)}",
        )
    if j_hw == 0.0:
        return _allocate(design, trace, strategy, pi_max_nm2, method, brake_lag, minimise)
    inner = _allocate(
        design, rendered_demand(trace, j_hw), strategy, pi_max_nm2, method, brake_lag, minimise
    )
    # the same allocation, told against the driver's τ_req (its metrics do not change)
    return replace(inner, trace=trace, handwheel_inertia_kg_m2=j_hw)


def check_handwheel_inertia(value: object, name: str = "handwheel_inertia_kg_m2") -> float:
    """A handwheel inertia J_hw as a float, kg·m², or a :class:`UsageError` naming ``name``.

    Parameters
    ----------
    value : object
        A real number in [0, :data:`MAX_HANDWHEEL_INERTIA_KG_M2`].
    name : str
        The parameter (or option) named in the error.
    """
    ok = isinstance(value, Real) and not isinstance(value, bool)
    number = float(value) if ok else math.nan  # type: ignore[arg-type]
    if not (math.isfinite(number) and 0.0 <= number <= MAX_HANDWHEEL_INERTIA_KG_M2):
        raise UsageError(
            f"must be a number from 0 to {MAX_HANDWHEEL_INERTIA_KG_M2:g} kg·m², got "
            f"{_short(value)}",
            name,
            "give the handwheel rim's inertia in kg·m², e.g. 0.02 (0: none)",
        )
    return number


def _allocate(
    design: Design,
    trace: Trace,
    strategy: str,
    pi_max_nm2: float | None,
    method: Literal["auto", "fast", "casadi"],
    brake_lag: bool,
    minimise: str = "energy_j",
) -> AllocationResult:
    """:func:`allocate` for a demand the parts render whole (no handwheel inertia)."""
    if not isinstance(brake_lag, bool):
        raise UsageError(
            f"must be True or False, got {_short(brake_lag)}",
            "brake_lag",
            "give brake_lag=True to model the brake's response time",
        )
    lagged = brake_lag and lags(design)
    if strategy not in STRATEGIES:
        raise UsageError(
            f"unknown strategy {_short(strategy)}", "strategy", "use 'heuristic' or 'optimal'"
        )
    if strategy == "heuristic":
        if pi_max_nm2 is not None:
            raise UsageError(
                "applies to the optimal strategy only",
                "pi_max_nm2",
                "drop pi_max_nm2, or use strategy='optimal'",
            )
        if method != "auto":
            raise UsageError(
                "applies to the optimal strategy only",
                "method",
                "drop method, or use strategy='optimal'",
            )
        if minimise != "energy_j":
            raise UsageError(
                "applies to the optimal strategy only",
                "minimise",
                "drop minimise, or use strategy='optimal'",
            )
        if lagged:
            from .lag import allocate_lagged_heuristic

            return allocate_lagged_heuristic(design, trace)
        return allocate_heuristic(design, trace)
    if pi_max_nm2 is None:
        pi_max_nm2 = DEFAULT_PI_MAX_NM2
    if isinstance(pi_max_nm2, bool) or not isinstance(pi_max_nm2, Real):
        raise UsageError(
            f"must be a number >= 0, got {_short(pi_max_nm2)}",
            "pi_max_nm2",
            "give a budget in (N·m)², e.g. 1e-3",
        )
    if method not in METHODS:
        raise UsageError(
            f"unknown method {_short(method)}", "method", f"use one of {', '.join(METHODS)}"
        )
    if minimise == "supply_energy_j":
        from .supply_optimal import allocate_supply_optimal

        return allocate_supply_optimal(design, trace, float(pi_max_nm2), brake_lag=lagged)
    if lagged:
        from .lag import allocate_lagged_optimal

        return allocate_lagged_optimal(design, trace, float(pi_max_nm2))
    return allocate_optimal(design, trace, float(pi_max_nm2), method=method)


def lags(design: Design) -> bool:
    """Whether a design's brake has a response time, so that ``brake_lag=True`` changes it."""
    return design.brake is not None and design.brake.response_time_s is not None


def _short(value: object) -> str:
    text = repr(value) if isinstance(value, str) else str(value)
    return text if len(text) <= 60 else text[:57] + "..."
