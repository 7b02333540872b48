"""Time the lagged optimal allocation (cvxpy + Clarabel) per design and trace.

Case: the thesis problem ``iso3888-1_48kph_run1`` (1,786 samples at 100 Hz)
with the thesis parts (0.102 N·m/deg spring, LORD 5 N·m brake, BN34-25 motor),
PI budget 1e-3 (N·m)², brake time constants 0.02, 0.09 and 0.22 s (the range
of the real-parts catalogue's brakes).  Next to it, the lag-free fast path and
the lag-free bound on the same design.  The LORD brake's measured curve has
wiggles (its current is not convex in torque), so the convex program's
allocation is polished on the exact map with CasADi/IPOPT: timed alone (the
solver built once per structure and reused, as in a search over parts), its
first call (building the solver), and the whole allocation with and without
it.  Each timing is the median of several runs.  Run::

    python benchmarks/bench_lag.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from sbwopt.allocation import allocate_optimal
from sbwopt.allocation.lag import (
    allocate_lagged_heuristic,
    allocate_lagged_optimal,
    lag_coefficient,
    lag_free_bound_j,
    solve_lagged,
)
from sbwopt.allocation.lag_polish import clear_cache, polish_lagged
from sbwopt.allocation.problem import AllocationProblem
from sbwopt.catalog import load_catalogs
from sbwopt.design import Design
from sbwopt.trace import load_trace

ROOT = Path(__file__).resolve().parents[1]


def median_time(fn, repeat: int) -> tuple[float, object]:
    out = None
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    trace = load_trace(ROOT / "problems/thesis/iso3888-1_48kph_run1.csv")
    cat = load_catalogs(ROOT / "catalogs/thesis.yaml")
    design = Design.from_catalog(
        cat, spring="spring-0.102", brake="LORD-RD-2069-01", motor="BN34-25EN-01LH"
    )
    pi = 1e-3
    print(f"trace {trace.name}: {trace.n} samples, dt {trace.dt_s:g} s; PI budget {pi:g}")
    print("| case | time constant (s) | time (s, median) | energy (J) | PI ((N·m)²) |")
    print("|---|---|---|---|---|")
    t, r = median_time(lambda: allocate_optimal(design, trace, pi), args.repeat)
    print(
        f"| lag-free fast path | - | {t:.4f} | {r.metrics.energy_j:.2f} | {r.metrics.pi_nm2:.3g} |"
    )
    t, b = median_time(lambda: lag_free_bound_j(design, trace, pi), args.repeat)
    print(f"| lag-free bound (envelope) | - | {t:.4f} | {b:.2f} | - |")
    polish_rows = []
    for tc in (0.02, 0.09, 0.22):
        t, r = median_time(
            lambda tc=tc: allocate_lagged_optimal(
                design, trace, pi, time_constant_s=tc, polish=False
            ),
            args.repeat,
        )
        print(
            f"| lagged convex program | {tc:g} | {t:.3f} | {r.metrics.energy_j:.2f} "
            f"| {r.metrics.pi_nm2:.3g} |"
        )
        t, r = median_time(
            lambda tc=tc: allocate_lagged_optimal(design, trace, pi, time_constant_s=tc),
            args.repeat,
        )
        print(
            f"| lagged convex program + polish | {tc:g} | {t:.3f} | {r.metrics.energy_j:.2f} "
            f"| {r.metrics.pi_nm2:.3g} |"
        )
        polish_rows.append((tc, *_time_polish(design, trace, pi, tc, args.repeat), r.info))
        t, h = median_time(
            lambda tc=tc: allocate_lagged_heuristic(design, trace, time_constant_s=tc),
            args.repeat,
        )
        print(
            f"| heuristic under lag | {tc:g} | {t:.4f} | {h.metrics.energy_j:.2f} "
            f"| {h.metrics.pi_nm2:.3g} |"
        )
    print()
    print(
        "| time constant (s) | polish, solver reused (s, median) | polish, first call "
        "(s, median) | IPOPT iterations | convex value (J) | unpolished (J) | polished (J) |"
    )
    print("|---|---|---|---|---|---|---|")
    for tc, t_warm, t_cold, its, info in polish_rows:
        print(
            f"| {tc:g} | {t_warm:.3f} | {t_cold:.3f} | {its} | {info['convex_energy_j']:.3f} "
            f"| {info['unpolished_energy_j']:.3f} | {info['exact_energy_j']:.3f} |"
        )


def _time_polish(design, trace, pi: float, tc: float, repeat: int) -> tuple[float, float, int]:
    """Median times of the polish alone, with the solver reused and built anew, s."""
    lag = lag_coefficient(trace.dt_s, tc)
    p = AllocationProblem.build(design, trace, pi)
    sol = solve_lagged(p, lag)
    m0 = design.brake.drag_torque_nm * p.brake_scale

    def run():
        return polish_lagged(p, lag, m0, sol.commanded_nm, sol.brake_nm, sol.tau_m, pi)

    def cold():
        clear_cache()
        return run()

    t_cold, _ = median_time(cold, repeat)
    t_warm, out = median_time(run, repeat)
    return t_warm, t_cold, out.iterations


if __name__ == "__main__":
    main()
