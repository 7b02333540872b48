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
- ``evaluate_group optimal`` (today's: the batched solver's rows, aggregated as
  arrays) and ``evaluate_group optimal (results)`` (the batched solver with one
  ``AllocationResult`` per design and problem, aggregated design by design), and
- ``evaluate_group heuristic``, for the ratio.

Scenarios: ``plain`` (the catalogue as it is: no RMS limits, a reachable
budget for most motors) and ``hard`` (every other motor with a continuous
torque of 0.1× its peak and a budget the weakest motors cannot reach).

    python benchmarks/bench_batched.py                 # the group benchmark
    python benchmarks/bench_batched.py --whole-command # also sbwopt pareto, 3,156 designs

``--whole-command`` times ``sbwopt pareto`` (optimal, 3,156 designs × 4 problems ×
2,000 samples, 2 workers) with ``evaluate_group`` as it is and with its optimal
branch building one result per design and problem (the workers load that branch
through a ``sitecustomize`` on ``PYTHONPATH``; only this benchmark does that).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from bench_allocation import long_trace  # noqa: E402
from bench_search import catalog, setup  # noqa: E402

from sbwopt.allocation import allocate_optimal  # noqa: E402
from sbwopt.allocation.batched import allocate_optimal_group  # noqa: E402
from sbwopt.allocation.lag import allocate_lagged_optimal  # noqa: E402
from sbwopt.catalog import Catalog  # noqa: E402
from sbwopt.catalog.loading import entries_from_data  # noqa: E402
from sbwopt.design import Design  # noqa: E402
from sbwopt.errors import SolverError, UsageError  # noqa: E402
from sbwopt.search import evaluate as ev  # noqa: E402
from sbwopt.search.space import design_of  # noqa: E402

#: designs per batched call in the optimal branch of evaluate_group
CHUNK = 64


def evaluate_group_results(
    spring, brake, motors, indices, traces, weights, spec, progress=None
) -> list:
    """``evaluate_group`` with one ``AllocationResult`` per batched design and problem."""
    out: list = []
    pairs = [
        (i, m)
        for i, m in zip(indices, motors, strict=True)
        if not (spring is None and brake is None and m is None)
    ]
    if not pairs:
        return out
    traces = [ev.rendered_demand(tr, spec.handwheel_inertia_kg_m2) for tr in traces]
    lagged = ev._lagged(brake, spec)
    if spec.strategy == "heuristic":
        return ev._heuristic_group(
            spring, brake, pairs, traces, weights, brake_lag=lagged, progress=progress
        )
    budget = spec.pi_max_nm2
    if budget is None:
        raise UsageError(
            "the optimal strategy needs a PI budget, got none",
            "pi_max_nm2",
            "give a budget in (N·m)², e.g. 1e-3",
        )
    hints: list[float | None] = [None] * len(traces)
    designs = [design_of(spring, brake, motor) for _, motor in pairs]
    for start in range(0, len(pairs), CHUNK):
        chunk = range(start, min(start + CHUNK, len(pairs)))
        # the group's designs on each problem at once; None where a design is its own
        batched = [
            [None] * len(chunk)
            if lagged
            else allocate_optimal_group(
                [designs[k] for k in chunk], tr, budget, method=spec.method, mu_hint=hints[j]
            )
            for j, tr in enumerate(traces)
        ]
        for c, k in enumerate(chunk):
            idx, design = pairs[k][0], designs[k]
            results, failed = [], None
            for j, tr in enumerate(traces):
                r = batched[j][c]
                if r is None:
                    try:
                        if lagged:
                            r = allocate_lagged_optimal(design, tr, budget)
                        else:
                            r = allocate_optimal(
                                design, tr, budget, method=spec.method, mu_hint=hints[j]
                            )
                    except SolverError as exc:  # this design's failure, not the group's
                        failed = ev._failed_record(idx, design, tr, exc, len(traces))
                        break
                mu = r.info.get("pi_multiplier")
                if mu is not None and np.isfinite(mu) and mu > 0:
                    hints[j] = mu
                results.append(r)
            out.append(failed if failed is not None else ev._record(idx, design, results, weights))
            if progress is not None:
                progress(1)
    return out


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
        "evaluate_group optimal (today: rows)": lambda: ev.evaluate_group(
            spring, brake, motors, idx, [tr], [1.0], opt
        ),
        "evaluate_group optimal (results)": lambda: evaluate_group_results(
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


SITE = """
import sbwopt.search.executors as _ex
import sys
sys.path.insert(0, {here!r})
from bench_batched import evaluate_group_results as _results
_ex.evaluate_group = _results
"""


def bench_command(repeat: int) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        study = setup(folder, 10, 6, 40, "optimal")
        site = folder / "site"
        site.mkdir()
        (site / "sitecustomize.py").write_text(SITE.format(here=str(HERE)))
        envs = {
            "today": dict(os.environ),
            "results": {
                **os.environ,
                "PYTHONPATH": os.pathsep.join(
                    [str(site)]
                    + ([os.environ["PYTHONPATH"]] if "PYTHONPATH" in os.environ else [])
                ),
            },
        }
        times: dict[str, list[float]] = {k: [] for k in envs}
        line: dict[str, str] = {}
        for k in range(repeat):
            for name, env in envs.items():
                out = folder / f"out-{name}-{k}"
                t0 = time.perf_counter()
                proc = subprocess.run(
                    [sys.executable, "-m", "sbwopt", "pareto", str(study), "--out", str(out)]
                    + ["--workers", "2"],
                    capture_output=True,
                    text=True,
                    check=True,
                    env=env,
                )
                times[name].append(time.perf_counter() - t0)
                line[name] = proc.stdout.splitlines()[0]
        print(
            f"\n**sbwopt pareto**, optimal, 3,156 designs × 4 × 2,000; load {os.getloadavg()[0]:.2f}\n"
        )
        print("| optimal branch | whole command (s, median) | output |")
        print("|---|---|---|")
        for name, ts in times.items():
            print(f"| {name} | {statistics.median(ts):.2f} | {line[name]} |")
        compare(folder / "out-today-0" / "designs.csv", folder / "out-results-0" / "designs.csv")


def compare(today: Path, results_csv: Path) -> None:
    """The two runs' designs.csv: the same designs, flags and statuses; metrics to 1e-9."""
    import pandas as pd

    a = pd.read_csv(today).sort_values("design_index").reset_index(drop=True)
    b = pd.read_csv(results_csv).sort_values("design_index").reset_index(drop=True)
    same = ["design_index", "design_id", "rated", "pi_budget_met", "status", "pareto"]
    flags = all(a[c].equals(b[c]) for c in same if c in a)
    worst = {}
    for c in ("energy_j", "pi_nm2"):
        x, y = a[c].to_numpy(float), b[c].to_numpy(float)
        ok = np.isfinite(x) & np.isfinite(y)
        worst[c] = float(np.max(np.abs(x[ok] - y[ok]) / np.maximum(np.abs(x[ok]), 1e-300)))
    print(
        f"\ndesigns.csv today vs results: {len(a)} designs, ids/flags/statuses/pareto "
        f"{'equal' if flags else 'DIFFER'}; max relative difference energy_j "
        f"{worst['energy_j']:.1e}, pi_nm2 {worst['pi_nm2']:.1e}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--whole-command", action="store_true")
    ap.add_argument("--scenarios", nargs="+", default=["plain", "hard"])
    args = ap.parse_args()
    for scenario in args.scenarios:
        bench_group(scenario, args.repeat)
    if args.whole_command:
        bench_command(max(3, args.repeat // 2))


if __name__ == "__main__":
    main()
