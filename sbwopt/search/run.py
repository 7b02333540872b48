"""Run a study's catalogue search in memory: evaluate its design space, find the exact front.

``run_search(study)`` returns a :class:`~sbwopt.search.result.SearchResult`
and writes nothing unless given a journal folder:

1. enumerate the design space in groups that share a spring and a brake;
2. evaluate the groups (in this process, in worker processes, or on a Dask
   cluster); with a journal folder, the groups not yet in its journal, each
   recorded as it finishes, so a killed run started again repeats no
   finished evaluation;
3. mark designs feasible (every rating held on every problem, every study
   constraint met) and find the exact non-dominated set of the feasible ones
   over the study's objectives (all minimised; equal vectors all kept);
4. place the study's reference designs against the front where the study covers
   their parts, and summarise.

Writing ``designs.csv``, ``pareto.csv``, ``summary.json`` and the report is the
separate step :meth:`SearchResult.write`; :func:`run_study` does both, as
``sbwopt pareto`` does.

Only per-design metrics are kept (a few dozen numbers per design), never the
time series, so memory grows with the number of designs, not with samples.
Each finished group is kept as columns (a
:class:`~sbwopt.search.journal.RowBlock`), and the table of every design is
built from them once, column by column: about 1.3 KiB per design at the peak
(the violation sentences are most of it), ~1.6 GB for 10^6 designs.
"""

from __future__ import annotations

import json
import tempfile
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .. import __version__
from .._validation import excerpt
from ..allocation import compiled
from ..errors import InputFileError, UsageError
from ..reference import NO_REFERENCES
from .compare import comparable, objective_floors
from .evaluate import AllocationSpec
from .executors import GroupTask, check_scheduler_address, make_executor
from .journal import Journal, RowBlock, fingerprint, rows_frame
from .placement import place_references
from .progress import Progress
from .result import (
    ALL_COLUMNS,
    DESIGN_COLUMNS,
    OUTPUT_FILES,
    OutputFolder,
    SearchResult,
    check_output_folder,
)

__all__ = [
    "SearchResult",
    "OutputFolder",
    "run_search",
    "run_study",
    "DESIGN_COLUMNS",
    "OUTPUT_FILES",
    "check_output_folder",
    "SOLVER_FAILED",
]

#: the status (``solver_failed`` or ``solver_failed:<solver's word>``) of a design whose
#: solve failed on some problem: never feasible
SOLVER_FAILED = "solver_failed"


def _spec(study, n_designs: int) -> AllocationSpec:
    """The study's allocation settings, for a space of ``n_designs`` designs: the
    compiled loops only where they repay their start-up
    (:func:`~sbwopt.allocation.compiled.for_search`)."""
    a = study.config.allocation
    if a.strategy == "heuristic":
        return AllocationSpec(
            "heuristic", brake_lag=a.brake_lag, handwheel_inertia_kg_m2=a.handwheel_inertia_kg_m2
        )
    return AllocationSpec(
        "optimal",
        a.pi_max_nm2,
        a.method or "auto",
        brake_lag=a.brake_lag,
        handwheel_inertia_kg_m2=a.handwheel_inertia_kg_m2,
        minimise=a.minimise or "energy_j",
        compiled=compiled.for_search(n_designs * len(study.traces)),
    )


#: packages whose version can change the numbers of an evaluation
_NUMERIC_PACKAGES = ("numpy", "scipy", "casadi", "cvxpy", "clarabel", "numba")


def _code_identity() -> list[str]:
    """sbwopt's version and sources, and the versions of the numeric packages it uses."""
    from importlib import metadata

    src = Path(__file__).resolve().parents[1]
    digest = fingerprint(f.read_bytes() for f in sorted(src.rglob("*.py")))
    out = [__version__, digest]
    for name in _NUMERIC_PACKAGES:
        try:
            out.append(f"{name}=={metadata.version(name)}")
        except metadata.PackageNotFoundError:
            out.append(f"{name} absent")
    return out


def _fingerprint(study) -> str:
    """What the journal is bound to: every input that changes the numbers.

    The study file, every problem trace and catalogue (path and content), the
    validated settings, and the code (:func:`_code_identity`).
    """
    try:
        parts: list[bytes | str] = [*_code_identity(), Path(study.path).read_bytes()]
        for p in (*study.problem_paths, *study.catalog_paths):
            parts += [str(p), Path(p).read_bytes()]
    except OSError as exc:
        raise InputFileError(
            f"cannot read an input again ({exc.strerror or exc})",
            str(getattr(exc, "filename", None) or study.path),
            "check that the study's files are still there",
        ) from None
    parts.append(json.dumps(study.config.model_dump(mode="json"), sort_keys=True))
    return fingerprint(parts)


def _group_key(spring, brake) -> str:
    return f"{spring.id if spring is not None else '-'}|{brake.id if brake is not None else '-'}"


#: the rule that picks the design the report and the terminal show (``chosen_rule``)
CHOSEN_RULE = (
    "the front design nearest the ideal point (each objective scaled to the front's range) "
    "among the front designs that meet the PI budget on every problem"
)


@dataclass(frozen=True)
class _Choice:
    """The chosen design, the rule as applied, and a warning when the rule had to fall back."""

    design_id: str | None
    rule: str
    no_design_meets_budget: bool
    warning: str | None


def _met(column: pd.Series) -> np.ndarray:
    return column.map(lambda x: x is True or x == "True" or x == 1).to_numpy(bool)


def _choose(
    df: pd.DataFrame, objectives, pi_budget_nm2: float | None = None, floors=None
) -> _Choice:
    """The design the report shows by default: among the front designs that meet the PI
    budget (else the whole front), the one nearest the ideal point in normalised objectives.

    A design meets the budget when its allocation's PI is within ``pi_budget_nm2`` on every
    problem (the optimal allocation's budget; the heuristic has none, and then the whole front
    is ranked).  Objectives are ranked as the front compares them (``comparable`` with
    ``floors``): values that tie there (the PI of designs that all meet the budget) span
    nothing, so round-off in their last digits cannot decide the choice.
    """
    front = df[df["pareto"]]
    feasible = df["feasible"].to_numpy(bool) if "feasible" in df else df["pareto"].to_numpy(bool)
    if pi_budget_nm2 is None:
        rule = (
            "the front design nearest the ideal point (each objective scaled to the front's "
            "range); the allocation has no PI budget"
        )
        no_budget = False
    else:
        rule = CHOSEN_RULE
        no_budget = not bool((_met(df["pi_budget_met"]) & feasible).any())
    if front.empty:
        warning = (
            "no design meets the study's ratings and constraints, so none was chosen; "
            "see the violations column of designs.csv"
        )
        return _Choice(None, rule, no_budget, warning)
    fallback: str | None = None
    if pi_budget_nm2 is not None:
        met = _met(front["pi_budget_met"])
        if met.any():
            front = front[met]
        else:
            rule = (
                "the front design nearest the ideal point (each objective scaled to the "
                "front's range), from the whole front: no front design meets the PI budget"
            )
            fallback = (
                f"no {'feasible ' if no_budget else 'front '}design meets the PI budget of "
                f"{pi_budget_nm2:g} (N·m)² on every problem, so the chosen design does not "
                "render the feel within it; a stronger motor, another spring or brake, or a "
                "larger budget may"
            )
    v = front[list(objectives)].to_numpy(float)
    if floors is not None:
        v = comparable(v, floors)
    span = v.max(axis=0) - v.min(axis=0)
    z = (v - v.min(axis=0)) / np.where(span > 0, span, 1.0)
    chosen = str(front["design_id"].iloc[int(np.argmin(np.linalg.norm(z, axis=1)))])
    return _Choice(chosen, rule, no_budget, fallback)


def _check_workers(workers: Any) -> None:
    if workers is None:
        return
    if isinstance(workers, bool) or not isinstance(workers, int | np.integer) or workers < 1:
        raise UsageError(
            f"must be a whole number >= 1 (or None), got {excerpt(workers)}",
            "workers",
            "give e.g. workers=2 for two processes, or 1 to evaluate in this process",
        )


def run_search(
    study,
    workers: int | None = 1,
    *,
    scheduler: Any = None,
    journal: str | Path | OutputFolder | None = None,
    progress: Any = None,
) -> SearchResult:
    """Evaluate a study's design space and find its exact Pareto front, in memory.

    Parameters
    ----------
    study : Study
        A loaded study (:func:`sbwopt.load_study`).
    workers : int or None
        Local worker processes; 1 (default) evaluates in this process; None
        takes the study file's ``executor`` (else 2, or the cores there are).
    scheduler : str or distributed.Client, optional
        A Dask scheduler address (``tcp://HOST:PORT``) or client; overrides ``workers``.
    journal : str, Path or OutputFolder, optional
        A folder for the evaluation journal (``evaluations.jsonl``; optuna's
        ``optuna.db`` and ``exhaustive.jsonl``).  Without one nothing is
        written.  With one, the folder is checked against the study's inputs
        and locked for the run, every finished spring/brake group is recorded
        as it finishes, and a run that was killed or failed resumes from the
        groups recorded; a journal of other inputs or code is set aside
        (``*.stale``).
    progress : text stream, optional
        Where progress goes: a bar with rate and time left on a terminal,
        else a plain line at least every 10 s (:mod:`sbwopt.search.progress`);
        None (default) writes nothing.

    Returns
    -------
    SearchResult
        ``designs`` and ``front`` (DataFrames with the columns of
        ``designs.csv``), ``summary`` (what ``summary.json`` holds) and
        :meth:`~SearchResult.write`.

    Raises
    ------
    UsageError
        For ``workers`` that is not a whole number >= 1, a malformed
        ``scheduler`` address, a journal folder another search holds, or an
        executor that fails (the groups finished are kept in the journal).
    InputFileError
        For a journal folder that overlaps the study's inputs, is a file or
        cannot be written.
    """
    from ..study import Study

    if not isinstance(study, Study):
        raise UsageError(
            f"must be a loaded study, got a {type(study).__name__}",
            "study",
            "load one with sbwopt.load_study('studies/thesis.yaml')",
        )
    _check_workers(workers)
    if isinstance(scheduler, str):
        check_scheduler_address(scheduler, "scheduler")
    if journal is None:
        return _search(study, None, workers, scheduler, progress)
    folder = journal if isinstance(journal, OutputFolder) else OutputFolder(study, journal)
    if folder.held:
        return _search(study, folder.path, workers, scheduler, progress)
    with folder:
        return _search(study, folder.path, workers, scheduler, progress)


def run_study(
    study,
    out_dir: str | Path | None = None,
    workers: int | None = None,
    scheduler: Any = None,
    progress_stream=None,
    design_id: str | None = None,
    report: bool = True,
) -> SearchResult:
    """Search a study with its journal in the output folder, then write the outputs there.

    What ``sbwopt pareto`` does: :func:`run_search` with the output folder as
    journal, then :meth:`SearchResult.write`, under one lock of the folder.

    Parameters
    ----------
    study : Study
        A loaded study.
    out_dir : path, optional
        Output folder (default: the study's ``output``, else ``out/<name>`` beside it).
    workers : int, optional
        Local worker processes (default: the study's executor, else 2 or the
        cores there are); 1 evaluates in this process.
    scheduler : str or distributed.Client, optional
        A Dask scheduler address or client; overrides ``workers``.
    progress_stream : text stream, optional
        Where progress goes (as ``progress`` of :func:`run_search`; None: nowhere).
    design_id : str, optional
        The design whose time series the report shows (default: the summary's
        ``chosen_design``).
    report : bool
        Write the HTML report and its figures.

    Raises
    ------
    InputFileError, UsageError
        As :func:`run_search` and :meth:`SearchResult.write`; outputs of an
        earlier run are left as they were.
    """
    with OutputFolder(study, out_dir) as folder:
        res = run_search(
            study, workers, scheduler=scheduler, journal=folder, progress=progress_stream
        )
        res.write(folder, report=report, design_id=design_id)
    return res


def _search(study, out: Path | None, workers, scheduler, progress_stream) -> SearchResult:
    from .pareto import non_dominated
    from .space import DesignSpace

    t_start = time.perf_counter()
    ex_cfg = study.config.executor
    if scheduler is None and workers is None and ex_cfg is not None:
        if ex_cfg.kind == "dask":
            scheduler = ex_cfg.scheduler
        else:
            workers = ex_cfg.workers
    space = DesignSpace.from_study(study)
    spec = _spec(study, len(space))
    key = _fingerprint(study)
    objectives = list(study.objectives)
    floors = objective_floors(study, objectives)
    t_eval = time.perf_counter()
    search_info: dict[str, Any] = {"method": study.config.search.method}
    if study.config.search.method == "optuna":
        rows, info = _optuna(study, space, spec, out, key, progress_stream)
        search_info.update(info)
        ev = _Evaluation(rows_frame([rows]), info["designs_evaluated_this_run"], 0, "inline", 1)
        if len(space) <= EXACT_FRONT_LIMIT:
            exact = _exhaustive(
                study,
                space,
                spec,
                _journal_file(out, "exhaustive.jsonl"),
                key,
                workers,
                scheduler,
                progress_stream,
            )
            search_info["exact_front"] = _hypervolume_share(study, rows, exact.frame, floors)
    else:
        ev = _exhaustive(
            study,
            space,
            spec,
            _journal_file(out, "evaluations.jsonl"),
            key,
            workers,
            scheduler,
            progress_stream,
        )
    t_eval = time.perf_counter() - t_eval
    # ---- table, feasibility, front
    df = ev.take_frame()
    if df.empty:
        raise UsageError(
            "the design space produced no evaluation",
            study.where("design_space"),
            "check the design space",
        )
    if not df["design_index"].is_monotonic_increasing:  # groups finish in any order
        df = df.sort_values("design_index", kind="stable")
    df = df.reset_index(drop=True)
    for col in ("spring_id", "brake_id", "motor_id", "transmission_id", "violations", "status"):
        df[col] = df[col].fillna("").astype(str)
    rated = df["rated"].astype(bool).to_numpy()
    df["feasible"] = _feasible(df, study, objectives)
    values = comparable(df[objectives].to_numpy(float), floors)
    df["pareto"] = non_dominated(values, df["feasible"].to_numpy())
    df = df[list(ALL_COLUMNS)]
    front = df[df["pareto"]]
    statuses: dict[str, int] = {}
    for s in df["status"]:
        for part in str(s).split(";"):
            if part:
                statuses[part] = statuses.get(part, 0) + 1
    a = study.config.allocation
    choice = _choose(df, objectives, a.pi_max_nm2 if a.strategy == "optimal" else None, floors)
    summary: dict[str, Any] = {
        "study": {"name": study.name, "file": str(study.path)},
        "sbwopt_version": __version__,
        "objectives": objectives,
        "constraints": {k: v.model_dump(exclude_none=True) for k, v in study.constraints.items()},
        "allocation": {
            "strategy": a.strategy,
            "pi_max_nm2": a.pi_max_nm2,
            "method": a.method,
            "minimise": a.minimise,
        },
        "search": {**study.config.search.model_dump(exclude_none=True), **search_info},
        "problems": [
            {"file": str(p), "weight": w, "samples": tr.n}
            for p, w, tr in zip(
                study.problem_paths, study.problem_weights, study.traces, strict=True
            )
        ],
        "counts": {
            "designs": int(len(df)),
            "evaluated_this_run": int(ev.evaluated),
            "resumed": int(ev.resumed),
            "rated": int(rated.sum()),
            "feasible": int(df["feasible"].sum()),
            "pareto": int(len(front)),
            "skipped_ruled_out": int((df["status"] == "ruled_out").sum()),
        },
        "executor": {"kind": ev.executor, "workers": ev.workers},
        "envelope_excluded": [
            {"id": pid, "reason": why} for pid, why in getattr(study, "envelope_excluded", ())
        ],
        "comparison_floors": {k: float(f) for k, f in zip(objectives, floors, strict=True)},
        "front": [str(x) for x in front["design_id"]],
        "references": place_references(
            df, objectives, getattr(study, "references", NO_REFERENCES), floors
        ),
        "solver_statuses": dict(sorted(statuses.items())),
        "chosen_design": choice.design_id,
        "chosen_rule": choice.rule,
        "rule_chosen_design": choice.design_id,
        "no_design_meets_budget": choice.no_design_meets_budget,
        "decision_warning": choice.warning,
        # "search" spans this function (evaluation, table, front, references);
        # `sbwopt pareto` adds "pre_flight" and reports its wall time beside them
        "timings_s": {"evaluation": t_eval, "search": time.perf_counter() - t_start},
    }
    return SearchResult(designs=df, summary=summary, study=study, spec=spec)


def _journal_file(out: Path | None, name: str) -> Path | None:
    return None if out is None else out / name


def _optuna(study, space, spec, out: Path | None, key: str, progress_stream):
    """The optuna search's rows and counts; its trials kept in ``out``, or in a temporary folder."""
    from .optuna_search import run_optuna

    bar = Progress(study.config.search.trials, progress_stream, label="trials")
    try:
        if out is not None:
            return run_optuna(study, space, spec, out, key, progress=bar)
        with tempfile.TemporaryDirectory(prefix="sbwopt-optuna-") as tmp:
            rows, info = run_optuna(study, space, spec, Path(tmp), key, progress=bar)
        return rows, {**info, "storage": None}
    finally:
        bar.close()


def _feasible(df: pd.DataFrame, study, objectives) -> np.ndarray:
    """Rated, within every constraint, no failed solve, every objective finite."""
    ok = df["rated"].astype(bool).to_numpy() & study.satisfies_constraints(df)
    failed = (
        df["status"]
        .str.split(";")
        .map(lambda parts: any(x.split(":", 1)[0] == SOLVER_FAILED for x in parts))
    )
    ok &= ~failed.to_numpy(bool)
    ok &= np.isfinite(df[list(objectives)].to_numpy(float)).all(axis=1)
    return ok


#: design spaces up to this size get their exact front computed too when optuna searches them
EXACT_FRONT_LIMIT = 20_000


@dataclass
class _Evaluation:
    """Rows of every design evaluated (one table), and how the run went."""

    frame: pd.DataFrame | None
    evaluated: int  # designs evaluated by this run
    resumed: int  # designs taken from the journal
    executor: str  # "inline", "processes", "dask", or "none" (nothing to evaluate)
    workers: int

    def take_frame(self) -> pd.DataFrame:
        """The table, handed over (the evaluation holds it no longer, so it is not kept twice)."""
        frame, self.frame = self.frame, None
        if frame is None:
            raise ValueError("the evaluation's table was already taken")
        return frame


class _MemoryJournal:
    """The :class:`~sbwopt.search.journal.Journal` interface, kept in memory (a run without one)."""

    def __init__(self) -> None:
        self._groups: dict[str, RowBlock] = {}

    def done(self, group: str) -> bool:
        return group in self._groups

    def append(self, group: str, rows, line: bytes | None = None) -> None:
        self._groups[group] = rows if isinstance(rows, RowBlock) else RowBlock(rows)

    def take_frame(self, extra=()) -> pd.DataFrame:
        return rows_frame([*self._groups.values(), RowBlock(extra)])

    def __enter__(self) -> _MemoryJournal:
        return self

    def __exit__(self, *exc: object) -> None:
        pass


class _ExpectedDesigns(Mapping[str, list[tuple[int, str]]]):
    """Group key -> the ``(design_index, design_id)`` of its designs, built when asked.

    The journal asks for the groups it finds in its file only; a table of every
    design's id built up front would cost ~150 bytes per design for nothing on a
    fresh run.
    """

    def __init__(self, tasks: list[GroupTask], space) -> None:
        self._tasks = {t.key: t for t in tasks}
        self._space = space

    def __getitem__(self, key: str) -> list[tuple[int, str]]:
        t = self._tasks[key]
        designs = self._space.designs(t.indices)
        return [(int(i), d.design_id) for i, d in zip(t.indices, designs, strict=True)]

    def __iter__(self) -> Iterator[str]:
        return iter(self._tasks)

    def __len__(self) -> int:
        return len(self._tasks)


def _exhaustive(
    study, space, spec, journal_path: Path | None, key: str, workers, scheduler, progress_stream
) -> _Evaluation:
    """Evaluate every design not yet in the journal (all of them without one)."""
    if workers is None and scheduler is None and spec.strategy == "heuristic":
        # the heuristic costs ~0.1 ms per design and problem: starting worker processes
        # (a second or two each) would take longer than the work
        samples = sum(tr.n for tr in study.traces)
        if len(space) * samples < 5e7:
            workers = 1
    tasks = [
        GroupTask(
            _group_key(g.spring, g.brake), g.spring, g.brake, tuple(g.motors), tuple(g.indices)
        )
        for g in space.by_spring_brake()
    ]
    skipped: list[dict[str, Any]] = []
    if study.config.search.ruled_out == "skip":
        tasks, skipped = _skip_ruled_out(study, space, tasks)
    expected = _ExpectedDesigns(tasks, space)
    store = _MemoryJournal() if journal_path is None else Journal(journal_path, key, expected)
    with store as journal:
        pending = [t for t in tasks if not journal.done(t.key)]
        n_pending = sum(len(t.indices) for t in pending)
        resumed = sum(len(t.indices) for t in tasks) - n_pending
        kind, n_workers = "none", 0
        if pending:
            executor = make_executor(study.traces, study.problem_weights, spec, workers, scheduler)
            bar = Progress(n_pending, progress_stream, label="designs")
            try:
                for gkey, block, line in executor.run(pending, progress=bar.advance):
                    journal.append(gkey, block, line)
                    bar.update(max(len(block), 1))
            finally:
                bar.close()
                executor.close()
            kind, n_workers = executor.kind, executor.workers
        frame = journal.take_frame(skipped)
        return _Evaluation(frame, n_pending, resumed, kind, n_workers)


def _skip_ruled_out(study, space, tasks: list[GroupTask]):
    """The tasks without the designs the pre-flight bound rules out, and those designs' rows."""
    from .preflight import ruled_out

    out = ruled_out(study, space)
    if out is None or not out.mask.any():
        return tasks, []
    kept: list[GroupTask] = []
    for t in tasks:
        keep = [j for j, i in enumerate(t.indices) if not out.mask[i]]
        if len(keep) == len(t.indices):
            kept.append(t)
        elif keep:
            kept.append(
                GroupTask(
                    t.key,
                    t.spring,
                    t.brake,
                    tuple(t.motors[j] for j in keep),
                    tuple(t.indices[j] for j in keep),
                )
            )
    idx = np.flatnonzero(out.mask)
    rows = [out.row(int(i), d) for i, d in zip(idx, space.designs(idx), strict=True)]
    return kept, rows


def _hypervolume_share(study, found_rows, exact_rows, floors) -> dict[str, Any]:
    """Hypervolume of a searched front as a share of the exact front's (normalised objectives)."""
    from .pareto import hypervolume, non_dominated

    obj = list(study.objectives)

    def front(rows):
        d = rows.copy() if isinstance(rows, pd.DataFrame) else pd.DataFrame(rows)
        d["status"] = d["status"].fillna("").astype(str)
        ok = _feasible(d, study, obj)
        v = comparable(d[obj].to_numpy(float), floors)
        return v[non_dominated(v, ok)]

    ex, fo = front(exact_rows), front(found_rows)
    if len(ex) == 0:
        return {"designs": len(exact_rows), "exact_front": 0, "hypervolume_share": None}
    lo, hi = ex.min(axis=0), ex.max(axis=0)
    span = np.where(hi > lo, hi - lo, 1.0)
    ref = np.full(len(obj), 1.1)
    hv_ex = hypervolume((ex - lo) / span, ref)
    hv_fo = hypervolume(np.minimum((fo - lo) / span, ref), ref) if len(fo) else 0.0
    return {
        "designs": len(exact_rows),
        "exact_front": int(len(ex)),
        "found_front": int(len(fo)),
        "hypervolume_share": float(hv_fo / hv_ex) if hv_ex > 0 else None,
        "reference_point": "1.1 × the exact front's range per objective",
    }
