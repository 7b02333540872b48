"""How the whole ``sbwopt pareto`` command grows with the design space: time and peak memory.

The heuristic on the synthetic catalogue of ``bench_search.py`` (springs × brakes ×
motors, each with its "none" option; 4 problems of 2,000 samples), from 10^3 to
10^6 designs.  Each size runs the command in a fresh output folder, outputs and
report included, ``--workers 2``, through a small wrapper that reports the peak
resident memory of the search process itself (``getrusage(RUSAGE_SELF)``) and of
its largest worker process (``RUSAGE_CHILDREN``: the workers have been joined).

The times are fitted with t = a + b·n^p (``scipy.optimize.curve_fit``, a ≥ 0,
started from a = the smallest size's time), and the peak memory with
m = m0 + c·n (least squares): p says how the time grows, c is the memory each
design costs.

    python benchmarks/bench_growth.py                       # 10^3 .. 10^6, 3 runs each below 10^6
    python benchmarks/bench_growth.py --max-designs 200000  # skip 10^6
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

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_search import setup  # noqa: E402

#: springs, brakes, motors per size (each plus its "none" option)
SIZES = [(10, 6, 13), (10, 6, 129), (20, 12, 110), (30, 16, 200), (40, 20, 350), (50, 25, 800)]

#: runs the command in this process and prints the peak memory of it and of its workers, KiB
_WRAPPER = """
import resource, sys, json
from sbwopt.cli import main
try:
    code = main(sys.argv[1:])
finally:
    self_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    kids_kib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    print("PEAK " + json.dumps({"self_kib": self_kib, "workers_kib": kids_kib}), file=sys.stderr)
sys.exit(code)
"""


def designs_of(size: tuple[int, int, int]) -> int:
    s, b, m = size
    return (s + 1) * (b + 1) * (m + 1) - 1


def run_once(study: Path, out: Path, workers: int) -> dict:
    """Wall time (s) and peak memory (MiB) of one ``sbwopt pareto`` run."""
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-c", _WRAPPER, "pareto", str(study), "--out", str(out)]
        + ["--workers", str(workers), "--quiet"],
        capture_output=True,
        text=True,
    )
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(proc.stderr[-2000:])
    peak = next(
        json.loads(line[5:]) for line in proc.stderr.splitlines() if line.startswith("PEAK ")
    )
    summary = json.loads((out / "summary.json").read_text())
    return {
        "wall_s": wall,
        "evaluation_s": summary["timings_s"]["evaluation"],
        "main_mib": peak["self_kib"] / 1024,
        "worker_mib": peak["workers_kib"] / 1024,
    }


def fit_power(n: np.ndarray, t: np.ndarray) -> tuple[float, float, float]:
    """a, b, p of t = a + b·n^p (least squares, a >= 0)."""
    from scipy.optimize import curve_fit

    def model(x, a, b, p):
        return a + b * x**p

    p0 = (float(t[0]) * 0.9, float(t[-1] / n[-1]), 1.0)
    (a, b, p), _ = curve_fit(
        model, n, t, p0=p0, bounds=([0.0, 0.0, 0.1], [np.inf, np.inf, 3.0]), maxfev=20000
    )
    return float(a), float(b), float(p)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs per size below 10^6 (median)")
    ap.add_argument("--repeat-largest", type=int, default=1, help="runs at 10^6")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--max-designs", type=int, default=2_000_000)
    args = ap.parse_args()
    sizes = [s for s in SIZES if designs_of(s) <= args.max_designs]
    rows = []
    print(f"load average before: {os.getloadavg()[0]:.2f}", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        for size in sizes:
            folder = Path(tmp) / "x".join(map(str, size))
            folder.mkdir()
            study = setup(folder, *size, "heuristic")
            n = designs_of(size)
            reps = args.repeat_largest if n >= 500_000 else args.repeat
            runs = [run_once(study, folder / f"out-{k}", args.workers) for k in range(reps)]
            row = {
                "n": n,
                "size": size,
                "runs": len(runs),
                **{k: statistics.median(r[k] for r in runs) for k in runs[0]},
            }
            rows.append(row)
            print(json.dumps(row), flush=True)
            for k in range(reps):  # a 10^6 folder holds ~2 GB; free the disk as we go
                for f in (folder / f"out-{k}").glob("*"):
                    if f.is_file():
                        f.unlink()
    n = np.array([r["n"] for r in rows], float)
    t = np.array([r["wall_s"] for r in rows], float)
    mem = np.array([r["main_mib"] for r in rows], float)
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    print()
    print(
        "| designs | springs × brakes × motors | runs | whole command (s, median) "
        "| of it evaluation (s) | peak RSS, search process (MiB) | peak RSS, one worker (MiB) |"
    )
    print("|---:|---|---:|---:|---:|---:|---:|")
    for r in rows:
        s, b, m = r["size"]
        print(
            f"| {r['n']:,} | {s} × {b} × {m} | {r['runs']} | {r['wall_s']:.1f} "
            f"| {r['evaluation_s']:.1f} | {r['main_mib']:.0f} | {r['worker_mib']:.0f} |"
        )
    if len(rows) >= 3:
        a, b, p = fit_power(n, t)
        c, m0 = np.polyfit(n, mem, 1)
        print()
        print(f"time fit t = a + b·n^p: a = {a:.2f} s, b = {b:.3g} s, p = {p:.2f}")
        marginal = b * p * n[-1] ** (p - 1)
        print(f"marginal time per design at {int(n[-1]):,} designs: {1e3 * marginal:.3f} ms")
        print(
            f"memory fit m = m0 + c·n: m0 = {m0:.0f} MiB, "
            f"c = {c * 1024**2 / 1024:.2f} KiB per design"
        )


if __name__ == "__main__":
    main()
