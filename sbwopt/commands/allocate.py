"""``sbwopt allocate TRACE --catalog CAT [--spring ID | --spring-rate K] [--brake ID
[--brake-transmission ID]] [--motor ID [--transmission ID]] [--brake-lag]
[--handwheel-inertia J]``.

``--brake-lag`` models the brake's response time (docs/brake-lag.md): the
heuristic then commands the currents it would command without lag, and the
optimal strategy solves the lagged convex program; the output says
``brake_lag`` (true where the brake has a ``response_time_s``).

``--handwheel-inertia J`` gives the SBW handwheel rim's own inertia, kg·m²
(default 0): the parts render τ_req − J·α and the PI compares the torque the
driver feels, τ_sbw + J·α, with τ_req; the output says
``handwheel_inertia_kg_m2``.

An allocation that could not be computed (IPOPT did not finish: status
``solver_failed:<word>``) or whose numbers overflow (``non_finite``) is not a
mistake in the user's input: the command still prints the result, with that
``status`` and ``feasible`` false, writes the time series, prints one
``warning:`` line on stderr and exits 0.
"""

from __future__ import annotations

import argparse
import sys

from ..errors import UsageError
from ._common import (
    add_design_flags,
    check_range,
    design_from_args,
    dump_json,
    ensure_parent,
    format_metrics_table,
)

HELP = "allocate a trace's torque between a design's spring, brake and motor"


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register the command."""
    from ..allocation import DEFAULT_PI_MAX_NM2, METHODS, STRATEGIES

    p = sub.add_parser("allocate", help=HELP, description=HELP + ".")
    p.add_argument("trace", metavar="TRACE", help="demand trace CSV (format: docs/traces.md)")
    add_design_flags(p)
    p.add_argument(
        "--strategy",
        choices=STRATEGIES,
        default="heuristic",
        help="heuristic: the thesis's sign-of-power rule (default); optimal: least "
        "electrical energy within the PI budget",
    )
    p.add_argument(
        "--pi-max",
        type=float,
        metavar="X",
        help=f"PI budget in (N·m)², optimal strategy only (default {DEFAULT_PI_MAX_NM2:g})",
    )
    p.add_argument(
        "--method",
        choices=METHODS,
        default="auto",
        help="optimal strategy's solver: auto (fast exact path unless the motor has "
        "an RMS limit), fast, or casadi (IPOPT)",
    )
    p.add_argument(
        "--minimise",
        choices=("energy_j", "supply_energy_j"),
        default="energy_j",
        help="what the optimal strategy minimises: energy_j, the copper energy (default), "
        "or supply_energy_j, what the drives draw from the supply (docs/drivetrain.md)",
    )
    p.add_argument(
        "--brake-lag",
        action="store_true",
        help="the brake's torque follows its current through a first-order lag of its "
        "catalogue response_time_s (docs/brake-lag.md)",
    )
    p.add_argument(
        "--handwheel-inertia",
        type=float,
        default=0.0,
        metavar="J",
        help="inertia of the handwheel's own rim in kg·m², 0 to 1 (default 0): the driver "
        "supplies J·α, the parts render the rest (docs/drivetrain.md)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object of metrics")
    p.add_argument(
        "--timeseries",
        metavar="OUT.csv",
        help="write time, torques and currents of every part to this CSV",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the command."""
    from .._io import atomic_write_text
    from ..allocation import DEFAULT_PI_MAX_NM2, allocate, check_handwheel_inertia, lags
    from ..allocation.nlp import FAILED_PREFIX
    from ..allocation.result import NON_FINITE
    from ..trace import load_trace

    if args.strategy == "heuristic":
        if args.pi_max is not None:
            raise UsageError(
                "--pi-max applies to the optimal strategy only",
                "--pi-max",
                "drop --pi-max, or use --strategy optimal",
            )
        if args.method != "auto":
            raise UsageError(
                "--method applies to the optimal strategy only",
                "--method",
                "drop --method, or use --strategy optimal",
            )
        if args.minimise != "energy_j":
            raise UsageError(
                "--minimise applies to the optimal strategy only",
                "--minimise",
                "drop --minimise, or use --strategy optimal",
            )
    if args.pi_max is not None:
        check_range(args.pi_max, "--pi-max", 0.0, fix="give the PI budget in (N·m)², e.g. 1e-3")
    j_hw = check_handwheel_inertia(args.handwheel_inertia, "--handwheel-inertia")
    design = design_from_args(args)
    trace = load_trace(args.trace)
    lagged = bool(args.brake_lag) and lags(design)
    if args.brake_lag and not lagged:
        what = (
            f"brake {design.brake.id} has no response_time_s"
            if design.brake is not None
            else "the design has no brake"
        )
        print(f"warning: --brake-lag: {what}, so nothing lags", file=sys.stderr)
    if args.strategy == "optimal":
        pi_max = DEFAULT_PI_MAX_NM2 if args.pi_max is None else args.pi_max
        try:
            result = allocate(
                design,
                trace,
                "optimal",
                pi_max,
                method=args.method,
                brake_lag=lagged,
                handwheel_inertia_kg_m2=j_hw,
                minimise=args.minimise,
            )
        except UsageError as exc:
            if exc.where != "method":
                raise
            # the library names its parameter; the command line knows it as a flag
            raise UsageError(exc.what, "--method", "use --method casadi or auto") from None
    else:
        result = allocate(
            design, trace, "heuristic", brake_lag=lagged, handwheel_inertia_kg_m2=j_hw
        )
    if args.timeseries:
        path = ensure_parent(args.timeseries)
        text = result.to_pandas().to_csv(index=False, float_format="%.10g", lineterminator="\n")
        atomic_write_text(path, text)
    d = _with_transmission(result.to_dict(), design)
    d = _after(d, "strategy", {"brake_lag": lagged})
    if result.status.startswith(FAILED_PREFIX) or result.status == NON_FINITE:
        print(
            f"warning: {result.design.design_id} on {trace.name}: allocation status "
            f"{result.status}, so the design counts as infeasible (its numbers are not a "
            "solved allocation)",
            file=sys.stderr,
        )
    if args.json:
        print(dump_json(d))
    else:
        print(format_metrics_table(d))
    return 0


def _after(d: dict, key: str, extra: dict) -> dict:
    """``d`` with the entries of ``extra`` right after ``key``."""
    out: dict = {}
    for k, v in d.items():
        out[k] = v
        if k == key:
            out.update(extra)
    return out


def _with_transmission(d: dict, design) -> dict:
    """The result's fields with ``transmission_id`` and ``transmission_ratio`` after ``motor_id``
    (the motor's transmission: ``direct`` for a direct drive, None without a motor)."""
    has_motor = design.motor is not None
    extra = {
        "transmission_id": design.transmission_id if has_motor else None,
        "transmission_ratio": design.transmission_ratio if has_motor else None,
    }
    out: dict = {}
    for key, value in d.items():
        if key in extra:
            continue
        out[key] = value
        if key == "motor_id":
            out.update(extra)
    if "transmission_id" not in out:
        out.update(extra)
    return out
