"""Wall and CPU time of the catalogue search in this process, in 2 local worker processes
and on a 2-worker Dask ``LocalCluster`` (processes, 1 thread each).

The study is bench_search.py's synthetic catalogue on 4 problems of 2,000 samples,
heuristic allocation, in two shapes of the same size: 77 spring/brake groups of 41
designs (10 springs, 6 brakes, 40 motors: 3,156 designs) and 775 groups of 4
(30 springs, 24 brakes, 3 motors: 3,099 designs), so the cost per task shows.

    python benchmarks/bench_dask.py               # medians of 3 runs
    python benchmarks/bench_dask.py --repeat 5

Every run is a fresh Python process (the nanny of a LocalCluster writes
``MALLOC_TRIM_THRESHOLD_`` into the environment of the process that starts it,
so runs in one process would not be independent).  The cluster is started
before the clock starts, as a user's cluster would be running; the local worker
processes start within the timed search, as they do in ``sbwopt pareto``.
CPU time is user + system, per worker process: for the local processes it
includes their start-up (about a second of imports), for Dask workers it does not
(sbwopt is imported in them before the clock starts).

Modes: ``inline`` (1 worker, this process, glibc's default malloc settings);
``inline-tuned`` (the same after :func:`sbwopt.search.executors.tune_malloc`);
``local`` (``--workers 2``); ``dask-untuned`` (Dask's defaults, the workers'
malloc settings left as the nanny made them); ``dask-no-trim-env`` (the nanny's
``MALLOC_TRIM_THRESHOLD_`` removed by configuration, not tuned); ``dask`` (Dask's
defaults, sbwopt's tuning in each worker, small groups joined into tasks: what
``--scheduler`` does); ``dask-per-group`` (the same with one group a task).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

SHAPES = {"77x41": (10, 6, 40), "775x4": (30, 24, 3)}
MODES = (
    "inline",
    "inline-tuned",
    "local",
    "dask-untuned",
    "dask-no-trim-env",
    "dask-per-group",
    "dask",
)


def _cpu(proc) -> float:
    t = proc.cpu_times()
    return t.user + t.system


def one(mode: str, study_path: Path, out: Path) -> dict:
    """Run one search in ``mode``; wall time and CPU seconds per worker process."""
    from sbwopt.search import executors
    from sbwopt.search.run import run_study
    from sbwopt.study import load_study

    study = load_study(study_path)
    if mode.startswith("inline"):
        if mode == "inline-tuned":
            executors.tune_malloc()
        c0, t0 = time.process_time(), time.perf_counter()
        run_study(study, out_dir=out, workers=1, report=False)
        wall = time.perf_counter() - t0
        return {"wall_s": wall, "cpu_s": [time.process_time() - c0]}
    if mode == "local":
        r0, t0 = resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter()
        run_study(study, out_dir=out, workers=2, report=False)
        wall = time.perf_counter() - t0
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
        return {"wall_s": wall, "cpu_s": [cpu / 2, cpu / 2]}
    import dask
    import distributed
    import psutil

    settings = {}
    if mode == "dask-no-trim-env":
        settings["distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_"] = None
    with (
        dask.config.set(settings),
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        # import sbwopt in the workers before the clock starts (a running cluster has), and
        # for the untuned modes mark them as tuned so that tune_malloc leaves them be
        skip = mode not in ("dask", "dask-per-group")
        if mode == "dask-per-group":  # one group a task: no joining of small groups
            executors._DASK_TASKS_PER_THREAD = 10**9

        def _warm():
            executors._MALLOC_TUNED = executors._MALLOC_TUNED or skip

        client.run(_warm)
        env = client.run(lambda: os.environ.get("MALLOC_TRIM_THRESHOLD_"))
        procs = [psutil.Process(pid) for pid in client.run(os.getpid).values()]
        c0, t0 = [_cpu(p) for p in procs], time.perf_counter()
        run_study(study, out_dir=out, scheduler=cluster.scheduler_address, report=False)
        wall = time.perf_counter() - t0
        cpu = [_cpu(p) - c for p, c in zip(procs, c0, strict=True)]
    return {"wall_s": wall, "cpu_s": cpu, "trim_env": sorted(set(map(str, env.values())))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--modes", nargs="+", default=list(MODES), choices=MODES)
    ap.add_argument("--shapes", nargs="+", default=list(SHAPES), choices=list(SHAPES))
    ap.add_argument("--one", nargs=3, metavar=("MODE", "STUDY", "OUT"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        mode, study, out = args.one
        print(json.dumps(one(mode, Path(study), Path(out))))
        return
    from bench_search import setup

    print(f"load before: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f}")
    print(
        "| groups × designs | mode | wall (s, median) | CPU per worker (s, median) "
        "| CPU total (s) | MALLOC_TRIM_THRESHOLD_ in workers |"
    )
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for shape in args.shapes:
            folder = Path(tmp) / shape
            folder.mkdir()
            study = setup(folder, *SHAPES[shape], "heuristic")
            for mode in args.modes:
                runs = []
                for k in range(args.repeat):
                    out = folder / f"out-{mode}-{k}"
                    proc = subprocess.run(
                        [sys.executable, __file__, "--one", mode, str(study), str(out)],
                        capture_output=True,
                        text=True,
                        check=True,
                    )
                    runs.append(json.loads(proc.stdout.strip().splitlines()[-1]))
                wall = statistics.median(r["wall_s"] for r in runs)
                per = statistics.median(statistics.mean(r["cpu_s"]) for r in runs)
                total = statistics.median(sum(r["cpu_s"]) for r in runs)
                env = ",".join(runs[-1].get("trim_env", ["-"]))
                print(
                    f"| {shape} | {mode} | {wall:.2f} | {per:.2f} | {total:.2f} | {env} |",
                    flush=True,
                )
    print(f"load after: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f}")


if __name__ == "__main__":
    main()
