"""The result of a catalogue search, and writing it to an output folder.

:func:`sbwopt.search.run.run_search` computes a :class:`SearchResult` in
memory; :meth:`SearchResult.write` is the separate step that puts
``designs.csv``, the front (``pareto.csv``, ``pareto.json``, ``pareto.md``), the
chosen design's time series (``chosen/<problem>.csv``), ``summary.json`` and the
report in a folder.
:class:`OutputFolder` is a folder checked against the study's inputs, created
and locked, so that one search at a time evaluates, journals and writes there.
"""

from __future__ import annotations

import errno
import fnmatch
import json
import math
import os
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, Protocol, cast

import numpy as np
import pandas as pd

from .._io import atomic_write_chunks, atomic_write_text
from .._validation import excerpt
from ..errors import InputFileError, UsageError
from ..metrics import METRIC_NAMES
from .journal import TEXT_COLUMNS  # columns of designs.csv that hold text

if TYPE_CHECKING:
    from ..allocation import AllocationResult
    from ..study import Study
    from .evaluate import AllocationSpec

__all__ = [
    "SearchResult",
    "OutputFolder",
    "DESIGN_COLUMNS",
    "TAIL_COLUMNS",
    "OUTPUT_FILES",
    "CHOSEN_FOLDER",
    "chosen_file_names",
    "check_output_folder",
    "TEXT_COLUMNS",
]

#: first columns of designs.csv; the metrics (``METRIC_NAMES`` order) and
#: :data:`TAIL_COLUMNS` follow
DESIGN_COLUMNS = (
    "design_id",
    "spring_id",
    "brake_id",
    "motor_id",
    "transmission_id",
    "transmission_ratio",
    "spring_rate_nm_per_rad",
    "feasible",
    "pareto",
)
#: last columns of designs.csv: how each design's evaluation went
TAIL_COLUMNS = ("rated", "pi_budget_met", "status", "violations", "design_index")
#: every column of designs.csv and pareto.csv, in order
ALL_COLUMNS = (*DESIGN_COLUMNS, *METRIC_NAMES, *TAIL_COLUMNS)

#: result files a search writes into its output folder (the report's figures included)
OUTPUT_FILES = (
    "designs.csv",
    "pareto.csv",
    "pareto.json",
    "pareto.md",
    "summary.json",
    "evaluations.jsonl",
    "exhaustive.jsonl",
    "optuna.db",
    "report.html",
    "pareto_pairs.png",
    "energy_bars.png",
    "torque_time.png",
    "torque_rate.png",
)
#: the folder of the chosen design's time series, one CSV per problem
CHOSEN_FOLDER = "chosen"


def chosen_file_names(problem_names: Sequence[str]) -> list[str]:
    """The file name of each problem's time series in ``chosen/``: ``<problem name>.csv``.

    Characters a file name cannot hold (path separators, control characters) become
    ``_``, leading dots are dropped, and a name already taken (letter case aside:
    two problems ``run1`` in different folders) gets ``-2``, ``-3``, ... in problem order.
    """
    out: list[str] = []
    seen: set[str] = set()
    for name in problem_names:
        base = re.sub(r'[\\/\x00-\x1f<>:"|?*]', "_", str(name)).lstrip(".").strip() or "problem"
        cand, k = base, 2
        while cand.casefold() in seen:
            cand, k = f"{base}-{k}", k + 1
        seen.add(cand.casefold())
        out.append(f"{cand}.csv")
    return out


@dataclass(frozen=True, eq=False)
class SearchResult:
    """What a catalogue search found: every design, the front and a summary.

    Attributes
    ----------
    designs : DataFrame
        One row per evaluated design, in design-space order, with the columns
        of ``designs.csv``: ``design_id``, ``spring_id``, ``brake_id``,
        ``motor_id`` (empty where absent), ``transmission_id`` (the motor's:
        ``direct`` for a direct drive, empty without a motor),
        ``transmission_ratio`` (its N; NaN without a motor),
        ``spring_rate_nm_per_rad`` (N·m/rad),
        ``feasible``, ``pareto``, every metric (``pi_nm2`` in (N·m)², energies
        in J, ...), then ``rated``, ``pi_budget_met``, ``status``,
        ``violations`` and ``design_index``.
    summary : dict
        What ``summary.json`` holds: the study, objectives, constraints,
        allocation, search, problems, counts, executor, comparison floors,
        the front's design ids, where the reference designs stand, solver
        statuses, the chosen design (the one the report's time series show)
        and timings in seconds.
    study : Study
        The study that was searched (the report allocates its chosen design
        on the study's problems again).
    """

    designs: pd.DataFrame
    summary: dict[str, Any]
    study: Study = field(repr=False)
    spec: AllocationSpec = field(repr=False)

    @property
    def front(self) -> pd.DataFrame:
        """The non-dominated feasible designs: the rows of :attr:`designs` with ``pareto`` true.

        The columns are those of ``designs`` (and of ``pareto.csv``); the index
        is the row's position in ``designs``.
        """
        return self.designs[self.designs["pareto"].to_numpy(bool)]

    def __repr__(self) -> str:
        c = self.summary.get("counts", {})
        return (
            f"SearchResult(study={self.summary.get('study', {}).get('name')!r}, "
            f"designs={len(self.designs)}, feasible={c.get('feasible')}, "
            f"front={len(self.front)})"
        )

    @property
    def objectives(self) -> list[str]:
        """The study's objectives (all minimised)."""
        return list(self.summary["objectives"])

    def allocations(self, design_id: str | None = None) -> list[AllocationResult]:
        """One design's allocation on every problem of the study, in problem order.

        Parameters
        ----------
        design_id : str, optional
            A ``design_id`` of :attr:`designs` (default: the summary's chosen design).

        Raises
        ------
        UsageError
            For an id that is not in :attr:`designs`, or no design to choose.
        """
        from ..allocation import allocate
        from .space import DesignSpace

        did = self._chosen(design_id)
        if did is None:
            raise UsageError(
                "the front is empty, so no design is chosen",
                "design_id",
                "give a design_id from designs",
            )
        space = DesignSpace.from_study(self.study)
        design = space.design_at(space.index_of(did))
        spec = self.spec
        kw: dict[str, Any] = {}
        if spec.strategy == "optimal":
            kw = {"pi_max_nm2": spec.pi_max_nm2, "method": spec.method}
        strategy = cast(Literal["heuristic", "optimal"], spec.strategy)
        return [
            allocate(
                design,
                tr,
                strategy,
                **kw,
                brake_lag=spec.brake_lag,
                handwheel_inertia_kg_m2=spec.handwheel_inertia_kg_m2,
            )
            for tr in self.study.traces
        ]

    def _chosen(self, design_id: str | None) -> str | None:
        if design_id is None:
            chosen = self.summary.get("chosen_design")
            return None if chosen is None else str(chosen)
        if not isinstance(design_id, str) or design_id not in set(self.designs["design_id"]):
            raise UsageError(
                f"design {excerpt(design_id)} is not in the study's design space",
                "design_id",
                "give a design_id from designs",
            )
        return design_id

    def write(
        self,
        directory: str | Path | OutputFolder,
        *,
        report: bool | ReportWriter = True,
        design_id: str | None = None,
    ) -> dict[str, Path]:
        """Write the tables, the front's exports, the chosen design's time series, the report.

        The files: ``designs.csv`` (every design), the front as ``pareto.csv``,
        ``pareto.json`` (the same rows and columns, full precision, NaN as null)
        and ``pareto.md`` (a Markdown table of the ids, parts and objectives,
        sorted by the objectives), ``chosen/<problem name>.csv`` (the chosen
        design's allocation on each problem, the columns of ``sbwopt allocate
        --timeseries``; a CSV of an earlier run that this run does not write is
        removed), ``summary.json`` and the report.  Each file is written
        atomically (an existing file is replaced whole or left as it was).
        ``summary.json`` holds :attr:`summary`, with ``chosen_design`` set to
        ``design_id`` where one is given.

        Parameters
        ----------
        directory : str, Path or OutputFolder
            The output folder.  A path is checked as
            :func:`check_output_folder` does, created if missing and locked
            while writing; an :class:`OutputFolder` already held is used as it is.
        report : bool or ReportWriter
            True: also write ``report.html`` and its figures
            (``pareto_pairs.png``, ``energy_bars.png``, ``torque_time.png``,
            ``torque_rate.png``) with :func:`sbwopt.write_report`; a callable
            with that signature writes a report of your own instead.  With an
            empty front the report is written too and says there is no feasible
            design (no chosen design, no torque figures).
        design_id : str, optional
            The design whose time series the report shows (default: the
            summary's ``chosen_design``).

        Returns
        -------
        dict of str to Path
            ``designs``, ``pareto``, ``pareto_json``, ``pareto_md``, ``summary``,
            ``chosen/<problem name>`` for each time series and, with the report,
            ``html`` and each figure drawn.

        Raises
        ------
        UsageError
            For a ``design_id`` not in :attr:`designs`, or a folder another
            search holds.
        InputFileError
            For a folder that overlaps the study's inputs, is a file or cannot
            be written (no permission, full disk).
        """
        chosen_id = self._chosen(design_id)
        if isinstance(directory, OutputFolder) and directory.held:
            return self._write(directory.path, report, chosen_id)
        folder = (
            directory
            if isinstance(directory, OutputFolder)
            else OutputFolder(self.study, directory)
        )
        with folder:
            return self._write(folder.path, report, chosen_id)

    def _write(
        self, out: Path, report: bool | ReportWriter, chosen_id: str | None
    ) -> dict[str, Path]:
        summary = {**self.summary, "chosen_design": chosen_id}
        files = {
            "designs": out / "designs.csv",
            "pareto": out / "pareto.csv",
            "pareto_json": out / "pareto.json",
            "pareto_md": out / "pareto.md",
            "summary": out / "summary.json",
        }
        name = str((self.summary.get("study") or {}).get("name", ""))
        try:
            _write_csv(files["designs"], self.designs)
            _write_csv(files["pareto"], self.front)
            atomic_write_text(files["pareto_json"], pareto_json(self.front, self.objectives, name))
            atomic_write_text(
                files["pareto_md"], pareto_markdown(self.front, self.objectives, name)
            )
            chosen = self.allocations(chosen_id) if chosen_id is not None else []
            files.update(_write_chosen(out, chosen))
            if report is not False:
                writer = default_report_writer() if report is True else report
                files.update(writer(out, self.designs, summary, chosen, self.objectives))
            atomic_write_text(
                files["summary"], json.dumps(summary, indent=2, default=_json_default) + "\n"
            )
        except OSError as exc:
            raise _output_error(out, exc) from None
        return files


class ReportWriter(Protocol):
    """What writes a study report into an output folder (:func:`sbwopt.write_report`)."""

    def __call__(
        self,
        out_dir: Path,
        designs: pd.DataFrame,
        summary: dict[str, Any],
        chosen: Sequence[AllocationResult],
        objectives: Sequence[str],
    ) -> dict[str, Path]: ...


def default_report_writer() -> ReportWriter:
    """The report writer the package publishes as :func:`sbwopt.write_report`.

    The search layer knows the report only through the package's public
    names, so the report can depend on search results and not the other way round.
    """
    import sbwopt

    writer: ReportWriter = sbwopt.write_report
    return writer


#: how ``designs.csv``, ``pareto.csv`` and ``chosen/*.csv`` write a float: 10 significant digits
FLOAT_FORMAT = "%.10g"
#: characters that make the csv module consider quoting a text cell (a superset of its rule)
_SPECIAL = re.compile(r'[,"\r\n]')
#: a float column with at most this share of distinct values is formatted once per value
_DISTINCT_SHARE = 0.25


def _float_cells(values: np.ndarray) -> list[str]:
    """Each value as ``FLOAT_FORMAT`` text, NaN as an empty cell (as pandas writes it).

    A column with few distinct values (catalogue parameters, zeros) formats each
    distinct bit pattern once (so ``-0.0`` stays ``-0``).
    """
    a = np.ascontiguousarray(values, dtype=np.float64)
    if a.size == 0:
        return []
    bits = a.view(np.int64)
    uniq, inverse = np.unique(bits, return_inverse=True)
    if uniq.size <= _DISTINCT_SHARE * a.size:
        texts = [FLOAT_FORMAT % v for v in uniq.view(np.float64).tolist()]
        table = np.array(["" if t == "nan" else t for t in texts], dtype=object)
        return table[inverse.ravel()].tolist()
    cells = [FLOAT_FORMAT % v for v in a.tolist()]
    for i in np.flatnonzero(np.isnan(a)).tolist():
        cells[i] = ""
    return cells


def _text_cells(values: list[Any]) -> list[str]:
    """Cells of a column of any other kind: ``str`` of each value, missing ones empty."""
    out: list[str] = []
    for v in values:
        if v is None or v is pd.NA or (isinstance(v, float) and math.isnan(v)):
            out.append("")
        else:
            out.append(str(v))
    return out


def _quoted(cells: list[str]) -> list[str]:
    """The cells as the csv module writes them: those with a comma, quote or newline quoted."""
    if not any(_SPECIAL.search(c) for c in cells):
        return cells
    import csv
    import io

    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    out = []
    for c in cells:
        if c and _SPECIAL.search(c):
            buf.seek(0)
            buf.truncate()
            writer.writerow([c])
            c = buf.getvalue()[:-1]
        out.append(c)
    return out


#: rows of a table formatted at a time (the text of one chunk is held, never the whole file's)
CSV_CHUNK_ROWS = 20_000


def _csv_chunks(df: pd.DataFrame, chunk_rows: int = CSV_CHUNK_ROWS) -> Iterator[str]:
    """``df.to_csv(index=False, float_format=FLOAT_FORMAT, lineterminator="\\n")`` in pieces.

    The same text, byte for byte, ``chunk_rows`` rows at a time: each float
    column formatted with ``%.10g`` at once (NaN empty), booleans
    ``True``/``False``, other cells ``str`` of the value (missing ones empty),
    quoted as the csv module quotes them; the rows joined in C.  A frame with
    a column of another kind (a categorical, a nullable number), duplicate
    names or a single column goes through pandas.
    """
    names = [str(c) for c in df.columns]
    kinds = []
    for name in df.columns:
        dtype = df[name].dtype
        if dtype in (np.float64, np.float32):
            kinds.append("f")
        elif dtype == np.bool_:
            kinds.append("b")
        elif dtype.kind in "iu":
            kinds.append("i")
        elif dtype.kind == "O" or isinstance(dtype, pd.StringDtype):
            kinds.append("t")
        else:
            kinds.append("")
    if len(set(names)) != len(names) or len(names) < 2 or "" in kinds:
        # one column: csv quotes an empty cell; the others are rare enough for pandas
        yield df.to_csv(index=False, float_format=FLOAT_FORMAT, lineterminator="\n")
        return
    yield ",".join(_quoted(names)) + "\n"
    for lo in range(0, len(df), chunk_rows):
        part = df.iloc[lo : lo + chunk_rows]
        columns: list[list[str]] = []
        for j, kind in enumerate(kinds):
            col = part.iloc[:, j]
            if kind == "f":
                columns.append(_float_cells(col.to_numpy()))
            elif kind == "b":
                columns.append(np.where(col.to_numpy(), "True", "False").tolist())
            elif kind == "i":
                columns.append([str(v) for v in col.to_numpy().tolist()])
            else:
                columns.append(_quoted(_text_cells(col.tolist())))
        yield "\n".join(map(",".join, zip(*columns, strict=True))) + "\n"


def _csv(df: pd.DataFrame) -> str:
    """The whole CSV text of ``df`` (:func:`_csv_chunks` joined)."""
    return "".join(_csv_chunks(df))


def _write_csv(path: Path, df: pd.DataFrame) -> Path:
    """Write ``df`` as CSV to ``path`` atomically, a chunk of rows at a time
    (:func:`~sbwopt._io.atomic_write_chunks`: never the whole text in memory)."""
    return atomic_write_chunks(path, (chunk.encode("utf-8") for chunk in _csv_chunks(df)))


def _write_chosen(out: Path, chosen: Sequence[AllocationResult]) -> dict[str, Path]:
    """The chosen design's time series, ``chosen/<problem name>.csv``; stale CSVs removed."""
    folder = out / CHOSEN_FOLDER
    names = chosen_file_names([r.trace.name for r in chosen])
    written: dict[str, Path] = {}
    if chosen:
        folder.mkdir(exist_ok=True)
    for r, fname in zip(chosen, names, strict=True):
        written[f"{CHOSEN_FOLDER}/{fname[:-4]}"] = atomic_write_text(
            folder / fname, _csv(r.to_pandas())
        )
    if folder.is_dir():
        for old in folder.glob("*.csv"):
            if old.name not in names:
                old.unlink(missing_ok=True)
        if not any(folder.iterdir()):
            folder.rmdir()
    return written


def _plain(value: Any) -> Any:
    """A cell as a JSON value: numpy scalars unwrapped, NaN and infinities as None."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def pareto_json(front: pd.DataFrame, objectives: Sequence[str], study_name: str = "") -> str:
    """The front as JSON: the rows and columns of ``pareto.csv``, in its order.

    ``{"study", "objectives", "columns", "designs": [{column: value}]}``; numbers
    in full precision, missing or non-finite values as null.
    """
    columns = [str(c) for c in front.columns]
    records = [
        {c: _plain(v) for c, v in zip(columns, row, strict=True)}
        for row in front.itertuples(index=False, name=None)
    ]
    doc = {
        "study": study_name,
        "objectives": list(objectives),
        "columns": columns,
        "designs": records,
    }
    return json.dumps(doc, indent=1, ensure_ascii=False, allow_nan=False) + "\n"


def _md_code(text: Any) -> str:
    """A Markdown table cell showing ``text`` literally (a code span; ``|`` escaped)."""
    t = "" if text is None else str(text)
    if not t:
        return ""
    t = t.replace("\r", " ").replace("\n", " ").replace("|", "\\|")
    fence = "`" * (max((len(m) for m in re.findall(r"`+", t)), default=0) + 1)
    pad = " " if t.startswith("`") or t.endswith("`") else ""
    return f"{fence}{pad}{t}{pad}{fence}"


def _md_number(value: Any) -> str:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return ""
    return f"{v:.6g}" if math.isfinite(v) else ""


def pareto_markdown(front: pd.DataFrame, objectives: Sequence[str], study_name: str = "") -> str:
    """The front as a Markdown table: design id, parts and objectives, sorted by the objectives.

    Numbers to 6 significant digits (``pareto.csv`` and ``pareto.json`` have them in
    full); ids as code spans, so no id is read as Markdown or HTML.
    """
    objectives = [str(o) for o in objectives]
    title = f"# Pareto front of {study_name}" if study_name else "# Pareto front"
    if front.empty:
        return f"{title}\n\nNo feasible design: the front is empty.\n"
    df = front.sort_values(objectives, kind="mergesort") if objectives else front
    parts = [c for c in ("spring_id", "brake_id", "motor_id", "transmission_id") if c in df]
    headers = ["#", "design", "parts", *(p[: -len("_id")] for p in parts), *objectives]
    align = ["---:", "---", "---", *(["---"] * len(parts)), *(["---:"] * len(objectives))]
    lines = [
        title,
        "",
        f"{len(df)} design{'s' if len(df) != 1 else ''} on the front, all objectives "
        f"minimised, sorted by {', then '.join(objectives)}.",
        "",
        "| " + " | ".join(headers) + " |",
        "|" + "|".join(align) + "|",
    ]
    ids = {p: df[p].fillna("").astype(str).tolist() for p in parts}
    kind_of = {"spring_id": "S", "brake_id": "B", "motor_id": "M"}
    for k in range(len(df)):
        kind = "+".join(kind_of[p] for p in kind_of if p in ids and ids[p][k].strip())
        cells = [str(k + 1), _md_code(df["design_id"].iloc[k]), kind]
        cells += [_md_code(ids[p][k]) for p in parts]
        cells += [_md_number(df[o].iloc[k]) for o in objectives]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def _output_error(out: Path, exc: OSError) -> InputFileError:
    reason = exc.strerror or type(exc).__name__
    if exc.errno == errno.ENOSPC:
        fix = "free disk space and run again; finished evaluations are kept"
    else:
        fix = "make the output folder writable or choose another one"
    return InputFileError(f"cannot write the results ({reason})", str(out), fix)


# ------------------------------------------------------------------ the output folder
def _inside(path: Path, folder: Path) -> bool:
    return path == folder or folder in path.parents


def check_output_folder(study: Study, out: str | Path, where: str) -> None:
    """Refuse an output folder that overlaps the study's inputs.

    The folder (symlinks resolved) may not be, or contain, the folder of a
    problem trace, a catalogue or the study file; it may not lie inside the
    folder of a problem trace; and no result file written into it may match
    a ``problems`` or ``catalogs`` pattern of the study.  Otherwise a later
    run would read results as inputs, or a search would write over them.

    Raises
    ------
    InputFileError
        Naming ``where`` (the ``output`` key or the folder given).
    """
    o = Path(os.path.realpath(out))
    inputs = (
        [("problem trace", Path(p)) for p in study.problem_paths]
        + [("catalogue", Path(p)) for p in study.catalog_paths]
        + [("study file", Path(study.path))]
    )
    reason = None
    for kind, file in inputs:
        folder = Path(os.path.realpath(file)).parent
        if _inside(folder, o):
            verb = "holds" if folder == o else "contains"
            reason = f"{verb} the {kind} {Path(file).name[:60]}"
        elif kind == "problem trace" and _inside(o, folder):
            reason = f"is inside the folder of the problem trace {Path(file).name[:60]}"
        if reason:
            break
    if reason is None:
        base = Path(os.path.realpath(study.directory))
        texts = [("problems", e.path) for e in study.config.problems] + [
            ("catalogs", t) for t in study.config.catalogs
        ]
        chosen = [
            f"{CHOSEN_FOLDER}/{n}"
            for n in chosen_file_names([t.name for t in getattr(study, "traces", ())])
        ]
        for key, text in texts:
            pattern = os.path.normpath(base / text)
            hit = next(
                (n for n in (*OUTPUT_FILES, *chosen) if fnmatch.fnmatchcase(str(o / n), pattern)),
                None,
            )
            if hit is not None:
                reason = f"would receive {hit}, which the {key} pattern {str(text)[:60]!r} matches"
                break
    if reason is not None:
        raise InputFileError(
            f"the output folder {o} {reason}: outputs may not overlap the study's inputs",
            where,
            "choose an output folder apart from the problem, catalogue and "
            "study folders, e.g. out/<name>",
        )


class OutputFolder:
    """A study's output folder: checked against its inputs, created, and locked while held.

    One search at a time may hold a folder (an advisory lock the operating
    system drops when the process dies).  Use as a context manager:

    >>> with OutputFolder(study, "out/thesis") as folder:        # doctest: +SKIP
    ...     result = run_search(study, journal=folder)
    ...     result.write(folder)

    Parameters
    ----------
    study : Study
        The study whose results go there.
    path : str or Path, optional
        The folder (default: the study's ``output``, else ``out/<name>`` beside it).
    where : str, optional
        How messages name the folder (default: the folder given, or the
        study's ``output`` key).

    Raises
    ------
    InputFileError
        On entry, for a folder that overlaps the study's inputs
        (:func:`check_output_folder`), is a file, or cannot be created or locked.
    UsageError
        On entry, if another search holds the folder.
    """

    def __init__(self, study: Study, path: str | Path | None = None, where: str | None = None):
        given = path is not None
        self.path = Path(path) if path is not None else Path(study.output_dir)
        self.where = where or (str(self.path) if given else study.where("output"))
        self.study = study
        self._lock: Any = None

    def __enter__(self) -> OutputFolder:
        from .journal import lock_output

        out, where = self.path, self.where
        check_output_folder(self.study, out, where)
        if out.exists() and not out.is_dir():
            raise InputFileError(
                f"the output folder {out} is not a folder",
                where,
                "name a folder; it is created if missing",
            )
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputFileError(
                f"cannot create the output folder {out} ({exc.strerror or type(exc).__name__})",
                where,
                "choose a folder you can write to",
            ) from None
        self._lock = lock_output(out)
        return self

    def __exit__(self, *exc: object) -> None:
        if self._lock is not None:
            lock, self._lock = self._lock, None
            lock.release()

    @property
    def held(self) -> bool:
        """Whether this object holds the folder's lock now."""
        return self._lock is not None

    def __repr__(self) -> str:
        return f"OutputFolder({str(self.path)!r}, held={self.held})"
