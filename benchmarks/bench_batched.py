"""Time the optimal allocation of a design group: design by design against batched.

A group is one spring and one brake with every motor of the synthetic catalogue
of ``bench_search.py`` (40 motors), on a 2,000-sample problem (20 s at 100 Hz,
``bench_allocation.long_trace``).  Per design and problem, the median of
``--repeat`` interleaved runs of:

- ``per-design``: ``allocate_optimal`` design after design, each started from the
  previous design's multiplier (the optimal branch of ``evaluate_group`` today);
- ``batched``: :func:`sbwopt.allocation.batched.allocate_optimal_group` for the
  group, ``allocate_optimal`` for the designs it leaves;
- ``batched rows``: ``allocate_optimal_group(..., as_rows=True)``, the same
  solutions with their metrics and rating checks as arrays (no results);
- ``evaluate_group optimal`` (the search's optimal branch: the batched
  solver's rows, aggregated as arrays), and
- ``evaluate_group heuristic``, for the ratio.

Scenarios: ``plain`` (the catalogue as it is: no RMS limits, a reachable
budget for most motors) and ``hard`` (every other motor with a continuous
torque of 0.1× its peak and a budget the weakest motors cannot reach).

glibc's malloc is tuned first, as in every worker of the search and in
``sbwopt pareto`` (:func:`sbwopt.search.executors.tune_malloc`);
``--untuned-malloc`` measures a library caller's process as it is.

    python benchmarks/bench_batched.py

The whole ``sbwopt pareto`` command on the 3,156-design optimal study is
``bench_search.py``'s.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from bench_allocation import long_trace  # noqa: E402
from bench_search import catalog  # noqa: E402

from sbwopt.allocation import allocate_optimal  # noqa: E402
from sbwopt.allocation.batched import allocate_optimal_group  # noqa: E402
from sbwopt.catalog import Catalog  # noqa: E402
from sbwopt.catalog.loading import entries_from_data  # noqa: E402
from sbwopt.design import Design  # noqa: E402
from sbwopt.search import evaluate as ev  # noqa: E402
from sbwopt.search.executors import tune_malloc  # noqa: E402


def group(scenario: str):
    """Spring, brake, motors and the budget of the benchmark group."""
    cat = Catalog([e.component for e in entries_from_data(catalog(10, 6, 40), "bench")])
    springs, brakes = list(cat.springs.values()), list(cat.brakes.values())
    motors = list(cat.motors.values())
    budget = 1e-3
    if scenario == "hard":
        motors = [
            m.model_copy(update={"continuous_torque_nm": 0.1 * m.peak_torque_nm}) if k % 2 else m
            for k, m in enumerate(motors)
        ]
        budget = 2e-4
    return springs[4], brakes[3], motors, budget


def per_design(designs, tr, budget) -> list:
    """Today's optimal branch: design after design, the previous multiplier as hint."""
    hint, out = None, []
    for d in designs:
        r = allocate_optimal(d, tr, budget, mu_hint=hint)
        mu = r.info.get("pi_multiplier")
        if mu is not None and np.isfinite(mu) and mu > 0:
            hint = mu
        out.append(r)
    return out


def batched(designs, tr, budget) -> list:
    """The batched solver, allocate_optimal for the designs it leaves."""
    got = allocate_optimal_group(designs, tr, budget)
    return [
        r if r is not None else allocate_optimal(d, tr, budget)
        for d, r in zip(designs, got, strict=True)
    ]


def bench_group(scenario: str, repeat: int) -> None:
    spring, brake, motors, budget = group(scenario)
    tr = long_trace(duration_s=20.0, rate_hz=100.0, seed=10)
    designs = [Design(spring=spring, brake=brake, motor=m) for m in motors]
    idx = list(range(len(motors)))
    opt = ev.AllocationSpec("optimal", pi_max_nm2=budget)
    heur = ev.AllocationSpec("heuristic")
    runs = {
        "per-design allocate_optimal": lambda: per_design(designs, tr, budget),
        "batched allocate_optimal_group": lambda: batched(designs, tr, budget),
        "batched rows (as_rows=True)": lambda: allocate_optimal_group(
            designs, tr, budget, as_rows=True
        ),
        "evaluate_group optimal": lambda: ev.evaluate_group(
            spring, brake, motors, idx, [tr], [1.0], opt
        ),
        "evaluate_group heuristic": lambda: ev.evaluate_group(
            spring, brake, motors, idx, [tr], [1.0], heur
        ),
    }
    first = batched(designs, tr, budget)
    covered = sum(r is not None for r in allocate_optimal_group(designs, tr, budget))
    met = sum(bool(r.pi_budget_met) for r in first)
    times: dict[str, list[float]] = {k: [] for k in runs}
    for fn in runs.values():  # warm up
        fn()
    for _ in range(repeat):
        for name, fn in runs.items():
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    per = {k: 1e3 * statistics.median(v) / len(designs) for k, v in times.items()}
    h = per["evaluate_group heuristic"]
    print(
        f"\n**{scenario}**: {len(designs)} designs, {tr.n} samples, budget {budget:g} (N·m)²; "
        f"batched covers {covered}, budget met by {met}; load {os.getloadavg()[0]:.2f}\n"
    )
    print("| run | ms per design-trace (median) | × heuristic |")
    print("|---|---|---|")
    for k, v in per.items():
        print(f"| {k} | {v:.3f} | {v / h:.2f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument(
        "--untuned-malloc",
        action="store_true",
        help="leave glibc's malloc as it is (the search's workers and sbwopt pareto tune it)",
    )
    ap.add_argument("--scenarios", nargs="+", default=["plain", "hard"])
    args = ap.parse_args()
    if not args.untuned_malloc:
        tune_malloc()  # as in every worker of the search and in sbwopt pareto
    for scenario in args.scenarios:
        bench_group(scenario, args.repeat)


if __name__ == "__main__":
    main()
