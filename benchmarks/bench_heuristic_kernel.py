"""The heuristic's design evaluation against a minimal group-vectorised numpy kernel.

The design space is the largest of ``bench_search.py --scaling``: 30 springs × 16
brakes × 200 motors of the synthetic catalogue (each with its "none" option,
105,926 designs), on 4 problems of 2,000 samples.  Timed, interleaved, in this
process on one core:

- ``kernel``: the arithmetic bound, written here without sbwopt's evaluation:
  per spring and brake the sign-of-power split (spring k·θ, brake clamp and its
  coil current by inverse interpolation of its curve), then per motor, as
  arrays over motors × samples, the copper energy, the supply energy (with the
  back-EMF term) and the peak, RMS and voltage checks; a (designs,) array of
  energies and a feasibility flag, no records;
- ``sbwopt``: :func:`sbwopt.search.evaluate.evaluate_group` on the same groups
  and each design's ``designs.csv`` row (what a worker returns), metrics,
  statuses and violation sentences included.

Then the whole ``sbwopt pareto`` command on the study (fresh output folder,
report included, ``--workers``).  Every figure is the median of ``--repeat``
runs.

    python benchmarks/bench_heuristic_kernel.py
    python benchmarks/bench_heuristic_kernel.py --repeat 5 --no-command
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_search import setup, time_command  # noqa: E402

from sbwopt.search.evaluate import AllocationSpec, evaluate_group  # noqa: E402
from sbwopt.search.space import DesignSpace  # noqa: E402
from sbwopt.study import load_study  # noqa: E402

#: springs, brakes, motors of the 10^5-design space (each plus its "none" option)
SIZE = (30, 16, 200)


def kernel_group(spring, brake, motors, traces) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Copper energy (J), supply energy (J) and feasibility per motor, mean over the problems.

    The minimal arithmetic of the heuristic for one spring and brake: direct
    motors only, no records, no messages.
    """
    real = [m for m in motors if m is not None]
    kt = np.array([m.torque_constant_nm_per_a for m in real])
    res = np.array([m.resistance_ohm for m in real])
    ke = np.array([m.emf_constant_v_s_per_rad for m in real])
    peak = np.array([m.peak_torque_nm for m in real])
    cont = np.array([m.continuous_torque_nm or np.inf for m in real])
    volt = np.array([m.voltage_v if m.voltage_v is not None else np.inf for m in real])
    energy = np.zeros(len(real))
    supply = np.zeros(len(real))
    feasible = np.ones(len(real), bool)
    for tr in traces:
        theta, omega, tau = tr.steer_angle_rad, tr.steer_rate_rad_s, tr.torque_nm
        dt = tr.dt_s
        aug = tau - spring.rate_nm_per_rad * theta if spring is not None else tau
        w = np.ones(aug.size)  # trapezoid weights
        w[0] = w[-1] = 0.5
        if brake is not None:
            on = np.sign(aug) * np.sign(omega) >= 0.0
            cur_a, cur_t = brake.curve.current_array, brake.curve.torque_array
            i_b = np.where(on, np.interp(np.minimum(np.abs(aug), cur_t[-1]), cur_t, cur_a), 0.0)
            moving = omega != 0.0
            sign = np.where(moving, np.sign(omega), np.sign(aug))
            tau_b = np.where(on | moving, sign * np.interp(i_b, cur_a, cur_t), 0.0)
            r = np.where(on, 0.0, aug - tau_b)
            energy += brake.coil_resistance_ohm * dt * np.dot(w, i_b * i_b)
        else:
            r = aug
        energy += res / kt**2 * (dt * np.dot(w, r * r))
        # v = R·i − K_e·ω (i = r/K_t) and K_t·i·v in two motors × samples buffers
        v = np.multiply.outer(res / kt, r)
        buf = np.multiply.outer(ke, omega)
        np.subtract(v, buf, out=v)
        np.abs(v, out=buf)
        feasible &= np.max(buf, axis=1) <= volt
        np.multiply(v, r[None, :], out=buf)
        np.maximum(buf, 0.0, out=buf)
        supply += dt * (buf @ w) / kt  # ∫ max(0, R·i² − K_e·ω·i) dt
        rms = np.sqrt(np.mean(r * r))
        feasible &= (np.max(np.abs(r)) <= peak) & (rms <= cont)
    n = len(traces)
    return energy / n, supply / n, feasible


def groups_of(study):
    """The spring/brake groups of the study's design space, as the search forms them."""
    space = DesignSpace.from_study(study)
    return [
        (g.spring, g.brake, tuple(g.motors), tuple(g.indices)) for g in space.by_spring_brake()
    ]


def time_kernel(groups, traces) -> float:
    t0 = time.perf_counter()
    for spring, brake, motors, _ in groups:
        if spring is None and brake is None:
            motors = tuple(m for m in motors if m is not None)
        if motors and any(m is not None for m in motors):
            kernel_group(spring, brake, motors, traces)
    return time.perf_counter() - t0


def time_sbwopt(groups, traces, weights) -> float:
    spec = AllocationSpec("heuristic")
    t0 = time.perf_counter()
    for spring, brake, motors, indices in groups:
        rows = [
            e.to_row()
            for e in evaluate_group(spring, brake, motors, indices, traces, weights, spec)
        ]
        del rows
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--no-command", action="store_true", help="skip the whole-command timing")
    ap.add_argument(
        "--every", type=int, default=1, help="time every k-th group only (a quicker estimate)"
    )
    ap.add_argument(
        "--worker-malloc",
        action="store_true",
        help="time in-process with the worker processes' malloc settings (executors.tune_malloc)",
    )
    args = ap.parse_args()
    if args.worker_malloc:
        from sbwopt.search import executors

        print(f"worker malloc settings: {executors.tune_malloc()}")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        study_file = setup(folder, *SIZE, "heuristic")
        study = load_study(study_file)
        groups = groups_of(study)[:: args.every]
        traces, weights = list(study.traces), list(study.problem_weights)
        n = sum(len(g[3]) for g in groups)
        print(
            f"{n} designs in {len(groups)} groups, {len(traces)} problems × {traces[0].n} samples"
        )
        print(f"load average before: {os.getloadavg()[0]:.2f}")
        kern, sbw = [], []
        for _ in range(args.repeat):  # interleaved: each round times both
            kern.append(time_kernel(groups, traces))
            sbw.append(time_sbwopt(groups, traces, weights))
        k, s = statistics.median(kern), statistics.median(sbw)
        print("| evaluation, one core | median (s) | runs (s) |")
        print("|---|---|---|")
        print(f"| numpy kernel | {k:.2f} | {', '.join(f'{t:.2f}' for t in kern)} |")
        print(f"| sbwopt evaluate_group + rows | {s:.2f} | {', '.join(f'{t:.2f}' for t in sbw)} |")
        print(f"ratio sbwopt / kernel: {s / k:.2f}")
        if not args.no_command:
            t, line = time_command(study_file, args.repeat, args.workers)
            print(f"whole `sbwopt pareto`, --workers {args.workers}: {t:.2f} s (median)")
            print(f"  {line}")
        print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
