"""``sbwopt pareto STUDY.yaml [--out DIR] [--workers N] [--scheduler tcp://HOST:PORT]``:
the catalogue search of a study."""

from __future__ import annotations

import argparse
import sys

HELP = "evaluate a study's design space and write the Pareto front, tables and report"


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register the command."""
    p = sub.add_parser("pareto", help=HELP, description=HELP + ".")
    p.add_argument("study", metavar="STUDY.yaml", help="study file (docs/study.md)")
    p.add_argument(
        "--out",
        metavar="DIR",
        help="output folder (default: the study's output, else out/<name> beside it)",
    )
    p.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="local worker processes (default 2; 1 evaluates in this process)",
    )
    p.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        help="evaluate on this Dask distributed scheduler instead",
    )
    p.add_argument(
        "--design",
        metavar="ID",
        help="design whose time series the report shows (default: the front "
        "design nearest the ideal point)",
    )
    p.add_argument("--no-report", action="store_true", help="skip the HTML report and figures")
    p.add_argument(
        "--dry-run",
        action="store_true",
        help="print the design count, the estimated time and the designs the PI bound rules "
        "out, then stop without evaluating or writing anything",
    )
    p.add_argument(
        "--quiet",
        action="store_true",
        help="no progress and no pre-flight summary; only the result lines",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the command: search with the journal in the output folder, then write there."""
    import time

    from ..errors import UsageError
    from ..search.run import OutputFolder, run_search
    from ..study import load_study

    if args.workers is not None and args.workers < 1:
        raise UsageError(
            f"--workers must be >= 1, got {args.workers}", "--workers", "use e.g. --workers 2"
        )
    if args.workers is not None and args.scheduler:
        raise UsageError(
            "--workers and --scheduler both given",
            "command line",
            "give one: local processes or a Dask scheduler",
        )
    if args.scheduler is not None:
        from ..search.executors import check_scheduler_address

        check_scheduler_address(args.scheduler, "--scheduler")
    from ..search.executors import tune_malloc

    tune_malloc()  # this process is the command's own: evaluate in it as a worker would
    study = load_study(args.study)
    if args.design is not None:
        _check_design(study, args.design)
    t_start = time.perf_counter()
    t_pre: float | None = None
    if args.dry_run or not args.quiet:
        from ..search.preflight import preflight

        pre = preflight(study, args.workers, scheduler=args.scheduler)
        t_pre = time.perf_counter() - t_start
        print(pre.text(), flush=True)
        if args.dry_run:
            print("dry run: nothing evaluated, nothing written")
            return 0
    with OutputFolder(study, args.out) as folder:
        res = run_search(
            study,
            args.workers,
            scheduler=args.scheduler,
            journal=folder,
            progress=None if args.quiet else sys.stderr,
        )
        if args.design is not None and args.design not in set(res.designs["design_id"]):
            raise UsageError(
                f"design {args.design[:60]!r} is not in the study's design space",
                "--design",
                "give a design_id from designs.csv",
            )
        from ..thesis.power_flow import POWER_FLOW_NOTE, thesis_power_flow

        verdict = thesis_power_flow(study)
        if verdict is not None:
            res.summary.setdefault("notes", []).append({"title": POWER_FLOW_NOTE, "text": verdict})
        if t_pre is not None:
            res.summary["timings_s"] = {"pre_flight": t_pre, **res.summary["timings_s"]}
        res.write(folder, report=not args.no_report, design_id=args.design)
    c = res.summary["counts"]
    print(
        f"{study.name}: {c['designs']} designs ({c['evaluated_this_run']} evaluated, "
        f"{c['resumed']} from an earlier run), {c['feasible']} feasible, {c['pareto']} on "
        f"the front"
    )
    print("  " + _timing_line(res.summary["timings_s"], time.perf_counter() - t_start))
    for entry in res.summary["references"]["designs"]:
        if not entry["in_space"]:
            continue
        if entry["on_front"]:
            where = "on the front"
        elif entry["dominated_by"]:
            where = f"dominated by {entry['dominated_by'][0]}"
            if entry["n_dominating"] > 1:
                where += f" and {entry['n_dominating'] - 1} more"
        else:
            where = f"off the front by ε = {entry['epsilon_to_front']:.3g}"
        if not entry["feasible"]:
            where += " (infeasible)"
        print(f"  reference {entry['short']:<6} {entry['design_id']}: {where}")
    for note in res.summary.get("notes", ()):
        print(f"  {note['title']}: {note['text']}")
    _print_decision(res.summary, args.design)
    print(
        f"wrote {folder.path}/designs.csv, pareto.csv (.json, .md), "
        + ("chosen/*.csv, " if args.design or res.summary.get("chosen_design") else "")
        + "summary.json"
        + ("" if args.no_report else ", report.html")
    )
    return 0


def _timing_line(timings_s, wall_s: float) -> str:
    """The wall time, and the parts of it that ``summary.json``'s ``timings_s`` holds."""
    parts = []
    if "pre_flight" in timings_s:
        parts.append(f"pre-flight {timings_s['pre_flight']:.1f} s")
    if "search" in timings_s:
        parts.append(
            f"search {timings_s['search']:.1f} s, of it evaluation "
            f"{timings_s.get('evaluation', float('nan')):.1f} s"
        )
    return (
        f"time: {wall_s:.1f} s wall ({'; '.join(parts)}, as summary.json's timings_s; "
        "the rest loads the study and writes the outputs)"
    )


def _check_design(study, design_id: str) -> None:
    """Refuse a ``--design`` outside the study's design space before anything is evaluated."""
    from .._suggest import close_matches
    from ..errors import SbwoptError, UsageError
    from ..search.space import DesignSpace

    space = DesignSpace.from_study(study)
    try:
        space.index_of(design_id)
    except SbwoptError:
        close = close_matches(design_id, [d.design_id for d in space], n=3, cutoff=0.6)
        fix = (
            ("did you mean " + ", ".join(repr(c) for c in close) + "?")
            if close
            else (
                "give a design_id of the study: its part ids joined by '+', spring, brake, "
                "motor, a part behind a transmission written <part id>@<transmission id>"
            )
        )
        raise UsageError(
            f"design {design_id[:60]!r} is not in the study's design space", "--design", fix
        ) from None


def _print_decision(summary, given: str | None = None) -> None:
    """The chosen design, the rule that chose it, and a loud line when the rule fell back."""
    chosen = summary.get("chosen_design")
    if given is not None and given != chosen:
        print(f"chosen design: {given} (given with --design; the rule picks {chosen})")
    elif chosen:
        print(f"chosen design: {chosen}")
        print(f"  by the rule: {summary.get('chosen_rule')}")
    else:
        print("chosen design: none")
    warning = summary.get("decision_warning")
    if warning:
        print(f"WARNING: {warning}")
