"""``sbwopt problems thesis --out DIR``: (re)generate the thesis demand problems.

Writes the twelve runs of :mod:`sbwopt.manoeuvre.thesis` (4 each at 48, 64 and
97 km/h) and prints their envelope.  ``--check DIR`` regenerates them in
memory instead and verifies that the numbers in DIR match it to a relative 1e-9
(never bytes: newer numpy/scipy releases move the last digits) and sit in the
thesis envelope (exit status 2 if not).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import InputFileError, UsageError

HELP = "generate the thesis demand problems (problems/thesis) and print their envelope"


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register the command."""
    p = sub.add_parser("problems", help=HELP, description=HELP + ".")
    p.add_argument("set", metavar="SET", help="problem set to generate: thesis")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--out", metavar="DIR", help="folder to write the trace CSVs to")
    g.add_argument("--check", metavar="DIR",
                   help="verify the CSVs in DIR against a fresh generation (relative 1e-9) and the "
                   "envelope")
    p.add_argument("--vehicle", metavar="FILE",
                   help="vehicle YAML (default: the thesis Accord with the calibrated assist)")
    p.set_defaults(func=run)


def _span(measures: list, attr: str, fmt: str) -> str:
    vals = [getattr(m, attr) for m in measures]
    return f"{min(vals):{fmt}}–{max(vals):{fmt}}"


def envelope_table(measures) -> str:
    """The per-run and per-speed envelope as a Markdown table."""
    import numpy as np

    from ..manoeuvre.thesis import TABLE4_RATE_NM_PER_DEG

    head = ("| run | samples | peak torque (N·m) | peak a_y (g) | peak angle (deg) | "
            "peak rate (deg/s) | rate (N·m/deg) |\n|---|---|---|---|---|---|---|")
    rows = [head]
    for run, m in measures.items():
        rows.append(f"| {run.filename.removesuffix('.csv')} | {m.samples} | "
                    f"{m.peak_torque_nm:.2f} | {m.peak_lat_accel_g:.3f} | {m.peak_angle_deg:.1f} "
                    f"| {m.peak_rate_deg_s:.0f} | {m.regression_rate_nm_per_deg:.4f} |")
    rows.append("")
    rows.append("| speed (km/h) | peak torque (N·m) | peak a_y (g) | peak angle (deg) | "
                "mean rate (N·m/deg) | Table 4 | deviation |\n|---|---|---|---|---|---|---|")
    for kph in sorted({r.speed_kph for r in measures}):
        ms = [m for r, m in measures.items() if r.speed_kph == kph]
        rate = float(np.mean([m.regression_rate_nm_per_deg for m in ms]))
        ref = TABLE4_RATE_NM_PER_DEG[kph]
        rows.append(f"| {kph} | {_span(ms, 'peak_torque_nm', '.2f')} | "
                    f"{_span(ms, 'peak_lat_accel_g', '.3f')} | "
                    f"{_span(ms, 'peak_angle_deg', '.1f')} | "
                    f"{rate:.4f} | {ref:g} | {rate / ref - 1:+.1%} |")
    return "\n".join(rows)


def run(args: argparse.Namespace) -> int:
    """Run the command."""
    from ..manoeuvre.thesis import (
        REGENERATION_RTOL,
        THESIS_RUNS,
        envelope_violations,
        measure,
        regeneration_mismatch,
        thesis_trace,
        thesis_vehicle,
        write_thesis_problems,
    )
    from ..trace import load_trace
    from ..vehicle.params import load_vehicle

    if args.set != "thesis":
        raise UsageError(f"unknown problem set {args.set!r}", "SET", "use: thesis")
    vehicle = thesis_vehicle() if args.vehicle is None else load_vehicle(args.vehicle)
    if args.out:
        traces = write_thesis_problems(args.out, vehicle)
        measures = {run: measure(tr) for run, tr in traces.items()}
        print(f"wrote {len(traces)} traces to {args.out}")
        print(envelope_table(measures))
        bad = envelope_violations(measures)
        for line in bad:
            print(f"outside the thesis envelope: {line}")
        return 0
    folder = Path(args.check)
    for run in THESIS_RUNS:
        mine = folder / run.filename
        if not mine.is_file():
            raise InputFileError("problem file missing", str(mine),
                                 "check the folder, or write a new set to another folder with "
                                 "sbwopt problems thesis --out DIR")
        stored = load_trace(mine)
        diff = regeneration_mismatch(stored, thesis_trace(run, vehicle))
        if diff is not None:
            raise InputFileError(f"differs from a fresh generation: {diff}", str(mine),
                                 "the model or its settings changed; write a new set to "
                                 "another folder with sbwopt problems thesis --out DIR and "
                                 "compare it (docs/problems.md)")
    measures = {run: measure(load_trace(folder / run.filename)) for run in THESIS_RUNS}
    print(envelope_table(measures))
    bad = envelope_violations(measures)
    if bad:
        raise InputFileError(f"{len(bad)} envelope violation(s), first: {bad[0]}", str(folder),
                             "recalibrate the driver or the assist (docs/problems.md)")
    print(f"{folder}: {len(THESIS_RUNS)} runs match a fresh generation (relative "
          f"{REGENERATION_RTOL:g}) and sit inside the thesis envelope")
    return 0
