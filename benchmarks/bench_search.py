"""Time the whole ``sbwopt pareto`` command on synthetic catalogues of growing size.

The design space is springs × brakes × motors (each with its "none" option), on
4 problems of 2,000 samples (the assisted thesis Accord driven open loop at
48/64/97 km/h by band-limited random handwheel angles, 100 Hz, 20 s).  The
catalogue is synthetic: rates, curves and motor constants spread over the
ranges of the thesis's and the real-parts catalogue's parts (benchmark data, not parts).

    python benchmarks/bench_search.py                      # the targets: ~3,000 designs
    python benchmarks/bench_search.py --scaling            # 10^3 .. 10^5 designs, heuristic
    python benchmarks/bench_search.py --per-design         # evaluation per design, in-process

Each time is the median of ``--repeat`` runs of the command in a fresh output
folder, outputs and report included, with the command's own choice of workers
(``--workers N`` overrides it): two worker processes for the optimal allocation,
in-process for the heuristic on these sizes.  ``bench_growth.py``
takes the same catalogue on to 10^6 designs, with peak memory and a fitted
power law.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_allocation import long_trace  # noqa: E402


def catalog(n_springs: int, n_brakes: int, n_motors: int, seed: int = 1) -> dict:
    """A synthetic catalogue spread over realistic ranges."""
    rng = np.random.default_rng(seed)
    springs = [
        {
            "id": f"S{i:03d}",
            "rate_nm_per_rad": float(r),
            "mass_kg": 0.2 + 0.05 * i,
            "cost_usd": 1.0 + 0.5 * i,
        }
        for i, r in enumerate(np.linspace(2.0, 16.0, n_springs))
    ]
    brakes = []
    for i, tb in enumerate(np.linspace(3.0, 12.0, n_brakes)):
        cur = np.array([0.0, 0.3, 0.6, 0.9, 1.2, 1.5])
        tq = tb * (1 - np.exp(-1.6 * cur)) / (1 - np.exp(-1.6 * 1.5)) + 0.02 * i
        brakes.append(
            {
                "id": f"B{i:02d}",
                "coil_resistance_ohm": float(rng.uniform(12, 25)),
                "max_current_a": 1.5,
                "curve": {"current_a": cur.tolist(), "torque_nm": tq.tolist()},
                "mass_kg": float(0.6 + 0.12 * tb),
                "cost_usd": float(30 + 8 * tb),
            }
        )
    motors = []
    for i, tp in enumerate(np.geomspace(0.8, 12.0, n_motors)):
        kt = float(0.02 + 0.012 * tp * rng.uniform(0.8, 1.2))
        motors.append(
            {
                "id": f"M{i:04d}",
                "peak_torque_nm": float(tp),
                "torque_constant_nm_per_a": kt,
                "resistance_ohm": float(rng.uniform(0.05, 0.8)),
                "voltage_v": 24.0,
                "mass_kg": float(0.4 + 0.3 * tp),
                "cost_usd": float(80 + 35 * tp),
            }
        )
    return {"springs": springs, "brakes": brakes, "motors": motors}


def setup(folder: Path, n_springs: int, n_brakes: int, n_motors: int, strategy: str) -> Path:
    """Write traces, the catalogue and a study into ``folder``; return the study file."""
    probs = folder / "problems"
    if not probs.exists():
        probs.mkdir(parents=True)
        for j, kph in enumerate((48, 64, 97, 64)):
            tr = long_trace(duration_s=20.0, rate_hz=100.0, seed=10 + j)
            # long_trace drives at 64 km/h; keep it, the speeds only name the files
            tr.save_csv(probs / f"random_{kph}kph_run{j + 1}.csv")
    (folder / "cat.yaml").write_text(yaml.safe_dump(catalog(n_springs, n_brakes, n_motors)))
    alloc = (
        "{strategy: heuristic}"
        if strategy == "heuristic"
        else "{strategy: optimal, pi_max_nm2: 1.0e-3}"
    )
    study = folder / f"study-{strategy}.yaml"
    study.write_text(
        f"name: bench-{strategy}\nproblems: [problems/*.csv]\n"
        f"catalogs: [cat.yaml]\nallocation: {alloc}\n"
        "objectives: [cost_usd, mass_kg, energy_j, pi_nm2]\n"
    )
    return study


def run_command(
    study: Path, out: Path, workers: int | None, compiled: str | None = None
) -> tuple[float, float, str]:
    """One ``sbwopt pareto`` run into ``out``: its wall time, the evaluation's time
    (``summary.json`` ``timings_s.evaluation``, s) and the command's result line.
    ``compiled``: ``SBWOPT_COMPILED`` for the run (on, off; None: the command's choice)."""
    flags = [] if workers is None else ["--workers", str(workers)]
    env = dict(os.environ)
    env.pop("SBWOPT_COMPILED", None)
    if compiled is not None:
        env["SBWOPT_COMPILED"] = compiled
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-m", "sbwopt", "pareto", str(study), "--out", str(out), *flags],
        capture_output=True,
        text=True,
        check=True,
        env=env,
    )
    wall = time.perf_counter() - t0
    lines = proc.stdout.splitlines()
    line = next((x for x in lines if " evaluated, " in x), lines[0] if lines else "")
    evaluation = json.loads((out / "summary.json").read_text())["timings_s"]["evaluation"]
    return wall, float(evaluation), line


def time_command(study: Path, repeat: int, workers: int | None) -> tuple[float, str]:
    """Median wall time of ``sbwopt pareto`` in fresh output folders, and its result line.

    ``workers=None`` passes no ``--workers``: the command's default, which runs a
    small heuristic study in-process.
    """
    times, line = [], ""
    for k in range(repeat):
        wall, _, line = run_command(study, study.parent / f"out-{study.stem}-{k}", workers)
        times.append(wall)
    return statistics.median(times), line


def per_design(folder: Path, repeat: int) -> None:
    """The evaluation's time per design-trace, heuristic against optimal, in-process.

    Both studies run with ``--workers 1``, interleaved, ``repeat`` times each, the
    optimal one with the numpy loops and with the compiled ones (``SBWOPT_COMPILED``
    off and on; the command's own choice for this size is numpy); the time is the
    search's own ``timings_s.evaluation`` (no start-up, reading or report; the
    compiled run's includes the 0.35 s of loading its loops).
    """
    studies = {s: setup(folder, 10, 6, 40, s) for s in ("heuristic", "optimal")}
    runs = {
        "heuristic": (studies["heuristic"], None),
        "optimal, numpy loops": (studies["optimal"], "off"),
        "optimal, compiled loops": (studies["optimal"], "on"),
    }
    evals: dict[str, list[float]] = {s: [] for s in runs}
    for k in range(repeat):
        for j, (s, (study, comp)) in enumerate(runs.items()):
            out = folder / f"out-per-{j}-{k}"
            evals[s].append(run_command(study, out, 1, compiled=comp)[1])
    n = 3156 * 4
    med = {s: statistics.median(v) for s, v in evals.items()}
    print("| strategy | evaluation, in-process (s, median) | ms per design-trace | × heuristic |")
    print("|---|---|---|---|")
    for s, t in med.items():
        print(f"| {s} | {t:.3f} | {1e3 * t / n:.4f} | {t / med['heuristic']:.2f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument(
        "--workers",
        type=int,
        default=None,
        help="worker processes (default: the command's own choice, i.e. 2 for the optimal "
        "allocation and in-process for a heuristic study this small)",
    )
    ap.add_argument("--scaling", action="store_true", help="10^3..10^5 designs, heuristic")
    ap.add_argument("--strategies", nargs="+", default=["heuristic", "optimal"])
    ap.add_argument(
        "--per-design",
        action="store_true",
        help="the evaluation's time per design-trace, heuristic against optimal, in-process",
    )
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        if args.per_design:
            per_design(folder, args.repeat)
            return
        if args.scaling:
            sizes = [(10, 6, 13), (10, 6, 40), (10, 6, 129), (20, 12, 110), (30, 16, 200)]
            print("| springs | brakes | motors | designs | heuristic (s) | s per 1,000 designs |")
            print("|---|---|---|---|---|---|")
            for s, b, m in sizes:
                study = setup(folder, s, b, m, "heuristic")
                n = (s + 1) * (b + 1) * (m + 1) - 1
                t, _ = time_command(study, args.repeat, args.workers)
                print(f"| {s} | {b} | {m} | {n} | {t:.2f} | {1000 * t / n:.3f} |", flush=True)
            return
        print("| strategy | designs | problems × samples | whole command (s, median) | output |")
        print("|---|---|---|---|---|")
        for strategy in args.strategies:
            study = setup(folder, 10, 6, 40, strategy)
            t, line = time_command(study, args.repeat, args.workers)
            print(f"| {strategy} | 3156 | 4 × 2000 | {t:.2f} | {line} |", flush=True)


if __name__ == "__main__":
    main()
