"""The evaluation journal: what a search has finished, so a killed run resumes.

One JSON line per finished group of designs, appended and flushed to the
operating system as each group completes, so a search that is killed (even by
SIGKILL) or crashes loses no finished group; the first line is a header with
the study's fingerprint.  The file is synced to the disk (``fsync``) with the
first group, then at most once every :data:`SYNC_INTERVAL_S` seconds and when
the journal is closed, not after every group (a sync costs milliseconds, a
group of the heuristic about as much): a crash of the whole machine or a power
cut may lose the groups of the last interval, which a new run evaluates again.  On restart, finished groups are read back and not evaluated
again.  Every line is checked before it is trusted: a line cut short by a
kill, a line that is not a group record, or a group whose rows do not match
the designs of the current design space (keys, types, indices, ids, finite
metrics of rated designs) is dropped, and that group is evaluated again.  A
journal written for a different study (other files, other settings) is set
aside as ``<name>.stale`` and the search starts over.

The journal is written through one open handle for the whole run, so a
journal file replaced under it (by hand or by another program) never receives
this run's records.  :func:`lock_output` keeps a second search out of an
output folder while one runs there.

A worker encodes a group's line itself (:func:`record_line`) and hands it to
:meth:`Journal.append` with the group's rows as a :class:`RowBlock` (one array
or list per column, a few hundred bytes per design instead of a dict's few
kilobytes); the journal writes the line as it is and keeps the block.
:meth:`Journal.take_frame` builds the table of every finished row from the
blocks once, handing each column over as it goes.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputFileError, UsageError
from ..metrics import METRIC_NAMES

if TYPE_CHECKING:
    import pandas as pd

#: columns of designs.csv that hold text (ids, status, violations)
TEXT_COLUMNS = (
    "design_id",
    "spring_id",
    "brake_id",
    "motor_id",
    "transmission_id",
    "status",
    "violations",
)

__all__ = [
    "Journal",
    "RowBlock",
    "fingerprint",
    "lock_output",
    "record_line",
    "row_problem",
    "rows_frame",
    "LOCK_NAME",
]

_VERSION = 1
#: the lock file :func:`lock_output` holds in an output folder
LOCK_NAME = ".sbwopt.lock"
#: seconds a search waits for another one to release the folder before it refuses
LOCK_WAIT_S = 0.5
#: seconds between two syncs of the journal to the disk while groups are appended
SYNC_INTERVAL_S = 1.0

_TEXT_KEYS = TEXT_COLUMNS
#: the keys of one journal row (a ``designs.csv`` row without ``feasible``/``pareto``)
ROW_KEYS = frozenset(
    (
        "design_index",
        "spring_rate_nm_per_rad",
        "transmission_ratio",
        "rated",
        "pi_budget_met",
        *_TEXT_KEYS,
        *METRIC_NAMES,
    )
)


def fingerprint(parts: Iterable[bytes | str]) -> str:
    """SHA-256 over the given byte strings (file contents, settings), hex."""
    h = hashlib.sha256()
    for part in parts:
        data = part.encode() if isinstance(part, str) else part
        h.update(len(data).to_bytes(8, "little"))
        h.update(data)
    return h.hexdigest()


def _is_number(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)


def row_problem(row: Any, index: int, design_id: str) -> str | None:
    """What is wrong with a journal row for design ``index`` / ``design_id`` (None: nothing).

    A row must have exactly the keys of :data:`ROW_KEYS`; text columns are
    strings, ``rated`` a bool, ``pi_budget_met`` a bool or null, metrics, the
    spring rate and the transmission ratio numbers; a rated design has every
    metric finite (an unrated one may carry NaN where a solve failed); the
    transmission ratio is NaN exactly when the design has no motor (an empty
    ``transmission_id``), else at least 1.
    """
    if not isinstance(row, dict):
        return "not a record"
    if set(row) != ROW_KEYS:
        return "wrong keys"
    if not (
        isinstance(row["design_index"], int)
        and not isinstance(row["design_index"], bool)
        and row["design_index"] == index
    ):
        return "wrong design index"
    if row["design_id"] != design_id:
        return "wrong design id"
    if not all(isinstance(row[k], str) for k in _TEXT_KEYS):
        return "text column of the wrong type"
    if not isinstance(row["rated"], bool) or row["pi_budget_met"] not in (True, False, None):
        return "flag of the wrong type"
    numbers = [row[k] for k in ("spring_rate_nm_per_rad", *METRIC_NAMES)]
    if not all(_is_number(x) for x in numbers):
        return "metric of the wrong type"
    if not math.isfinite(row["spring_rate_nm_per_rad"]):
        return "spring rate not finite"
    ratio = row["transmission_ratio"]
    if not _is_number(ratio):
        return "transmission ratio of the wrong type"
    if (row["motor_id"] == "") != (row["transmission_id"] == ""):
        return "transmission without a motor, or a motor without one"
    if row["motor_id"] == "":
        if not math.isnan(ratio):
            return "transmission ratio without a motor"
    elif not (math.isfinite(ratio) and ratio >= 1.0):
        return "transmission ratio not a finite number >= 1"
    if row["rated"] and not all(math.isfinite(x) for x in numbers):
        return "rated design with a metric that is not finite"
    return None


def record_line(group: str, rows: Sequence[Mapping[str, Any]]) -> bytes:
    """The journal line of a finished group: ``{"group", "rows"}`` as JSON, newline-ended.

    NaN is written as ``NaN`` (read back by :func:`json.loads`).  A worker
    encodes its group's line with this, so the search process only writes it.
    """
    return json.dumps({"group": group, "rows": list(rows)}, allow_nan=True).encode() + b"\n"


class RowBlock:
    """The rows of one group as columns: a numpy array per number or flag column, else a list.

    A column whose values are all floats (ints among them) is a float64
    array, all ints an int64 array, all bools a bool array; any other column
    (text, flags with None) a list, its repeated strings shared.  Rows whose
    keys differ are kept as they are.

    Parameters
    ----------
    rows : sequence of dict
        The group's rows (``designs.csv`` rows without ``feasible``/``pareto``).
    """

    __slots__ = ("columns", "n", "_rows")

    def __init__(self, rows: Sequence[Mapping[str, Any]]):
        self.n = len(rows)
        self.columns: dict[str, np.ndarray | list[Any]] = {}
        self._rows: list[dict[str, Any]] | None = None
        if not rows:
            return
        keys = list(rows[0])
        if any(list(r) != keys for r in rows):
            self._rows = [dict(r) for r in rows]
            return
        for k in keys:
            self.columns[k] = _column([r[k] for r in rows])

    def __len__(self) -> int:
        return self.n

    def to_rows(self) -> list[dict[str, Any]]:
        """The rows as dicts again (Python numbers, in the order given)."""
        if self._rows is not None:
            return [dict(r) for r in self._rows]
        cols = {
            k: v.tolist() if isinstance(v, np.ndarray) else list(v)
            for k, v in self.columns.items()
        }
        return [{k: cols[k][i] for k in cols} for i in range(self.n)]

    def take_columns(self) -> dict[str, np.ndarray | list[Any]]:
        """The columns, handed over: the block holds nothing afterwards."""
        if self._rows is not None:
            rows, self._rows = self._rows, None
            keys: dict[str, None] = {}
            for r in rows:
                keys.update(dict.fromkeys(r))
            out = {k: _column([r.get(k) for r in rows]) for k in keys}
        else:
            out, self.columns = self.columns, {}
        return out


def _column(values: list[Any]) -> np.ndarray | list[Any]:
    """One column of a :class:`RowBlock` (see there)."""
    if values and all(type(v) is bool for v in values):
        return np.array(values, dtype=bool)
    if values and all(type(v) in (int, float) for v in values):
        if all(type(v) is int for v in values):
            try:
                return np.array(values, dtype=np.int64)
            except OverflowError:
                return values
        return np.array(values, dtype=np.float64)
    if values and all(type(v) is str for v in values):
        shared: dict[str, str] = {}
        return [shared.setdefault(v, v) for v in values]
    return values


def rows_frame(blocks: Iterable[RowBlock | Sequence[Mapping[str, Any]]]) -> pd.DataFrame:
    """One table of the rows of every block (in block order), each column built once.

    The blocks' columns are handed over as the table is built (a
    :class:`RowBlock` is empty afterwards), so the rows are never held twice.
    Dtypes are those ``pd.DataFrame(rows)`` infers for the same rows: a column
    of the same numpy dtype in every block is concatenated, any other is read
    from its values; a column missing in a block is missing (NaN) there.
    """
    as_blocks = (x if isinstance(x, RowBlock) else RowBlock(x) for x in blocks)
    taken = [(b.n, b.take_columns()) for b in as_blocks]
    names: dict[str, None] = {}
    for _, cols in taken:
        names.update(dict.fromkeys(cols))
    n_rows = sum(n for n, _ in taken)
    import pandas as pd  # here: a worker that only encodes rows never loads it

    data: dict[str, pd.Series] = {}
    for name in names:
        parts = [(n, cols.pop(name, None)) for n, cols in taken]
        arrays = [p for _, p in parts if isinstance(p, np.ndarray)]
        kinds = {a.dtype for a in arrays}
        col: Any
        if len(arrays) == len(parts) and (
            len(kinds) == 1 or kinds <= {np.dtype(np.int64), np.dtype(np.float64)}
        ):
            # ints among floats become floats, as pandas infers them from the rows
            col = np.concatenate(arrays) if arrays else np.array([], dtype=np.float64)
        else:
            col = []
            for n, p in parts:
                if p is None:
                    col.extend([math.nan] * n)  # as pd.DataFrame(rows) fills a missing key
                else:
                    col.extend(p.tolist() if isinstance(p, np.ndarray) else p)
        del parts, arrays
        # one column at a time: its values inferred, the list given up before the next
        data[name] = pd.Series(col, index=pd.RangeIndex(n_rows), copy=False)
        del col
    if not data:
        return pd.DataFrame()
    return pd.DataFrame(data, copy=False)


def _write_error(path: Path, exc: OSError) -> InputFileError:
    reason = exc.strerror or type(exc).__name__
    return InputFileError(
        f"cannot write the evaluation journal ({reason})",
        str(path),
        "free disk space or make the output folder writable; finished "
        "groups are kept and a new run resumes from them",
    )


class Journal:
    """Append-only record of finished groups, written through one handle.

    Parameters
    ----------
    path : Path
        The journal file (``evaluations.jsonl`` in the output folder).
    key : str
        Fingerprint of the study; a journal with another one is set aside.
    expected : mapping of str to sequence of (int, str), optional
        Group key -> the ``(design_index, design_id)`` of its designs, in
        order.  When given, only groups of these keys whose rows pass
        :func:`row_problem` for exactly these designs are trusted; the others
        are dropped and evaluated again.

    Raises
    ------
    InputFileError
        If the journal cannot be read or written (a folder in its place, no
        permission, a full disk).

    Use as a context manager, or call :meth:`close`.
    """

    def __init__(
        self,
        path: str | Path,
        key: str,
        expected: Mapping[str, Sequence[tuple[int, str]]] | None = None,
    ):
        self.path = Path(path)
        self.key = key
        self.stale: Path | None = None
        self.dropped = 0
        self._expected = expected
        self._groups: dict[str, RowBlock] = {}
        self._fh = None
        self._last_sync = -math.inf  # the first group is synced at once
        self._unsynced = False
        try:
            self._load()
            self._fh = open(self.path, "ab")  # held open for the whole run
        except OSError as exc:
            raise _write_error(self.path, exc) from None

    # ----------------------------------------------------------------- read
    def _trusted(self, obj: Any) -> bool:
        if not (
            isinstance(obj, dict)
            and set(obj) == {"group", "rows"}
            and isinstance(obj["group"], str)
            and isinstance(obj["rows"], list)
        ):
            return False
        if self._expected is None:
            return True
        want = self._expected.get(obj["group"])
        rows = obj["rows"]
        if want is None or len(rows) != len(want):
            return False
        return all(row_problem(r, i, d) is None for r, (i, d) in zip(rows, want, strict=True))

    def _load(self) -> None:
        if not self.path.exists():
            self._start()
            return
        if not self.path.is_file():
            raise InputFileError(
                "the evaluation journal is not a file",
                str(self.path),
                "remove it or choose another output folder",
            )
        # line by line: the file is never held whole (a journal of 10^6 designs is ~1 GB)
        with open(self.path, "rb") as fh:
            lines = (raw.rstrip(b"\n") for raw in fh)
            lines = (raw for raw in lines if raw.strip())
            first = next(lines, None)
            header: Any = None
            if first is not None:
                try:
                    header = json.loads(first)
                except (json.JSONDecodeError, UnicodeDecodeError):
                    header = None
            if not (
                isinstance(header, dict)
                and header.get("fingerprint") == self.key
                and header.get("version") == _VERSION
            ):
                fh.close()
                self.stale = self.path.with_name(self.path.name + ".stale")
                os.replace(self.path, self.stale)
                self._start()
                return
            assert first is not None
            good: list[int] = []  # positions of the trusted lines among the group lines
            total = 0
            for k, raw in enumerate(lines):
                total += 1
                try:
                    obj = json.loads(raw)
                except (json.JSONDecodeError, UnicodeDecodeError):
                    obj = None  # a line cut short by a kill, or damaged
                if self._trusted(obj):
                    self._groups[obj["group"]] = RowBlock(obj["rows"])
                    good.append(k)
                del obj
        self.dropped = total - len(good)
        if self.dropped:
            self._rewrite(self._kept_lines(first, good))

    def _kept_lines(self, header: bytes, good: list[int]) -> Iterator[bytes]:
        """The header and the trusted group lines (positions ``good``), read again from the file."""
        keep = set(good)
        yield header
        with open(self.path, "rb") as fh:
            lines = (raw.rstrip(b"\n") for raw in fh)
            lines = (raw for raw in lines if raw.strip())
            next(lines, None)
            for k, raw in enumerate(lines):
                if k in keep:
                    yield raw

    def _start(self) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        header = json.dumps({"version": _VERSION, "fingerprint": self.key}).encode()
        self._rewrite([header])

    def _rewrite(self, lines: Iterable[bytes]) -> None:
        tmp = self.path.with_name(self.path.name + ".tmp")
        try:
            with open(tmp, "wb") as fh:
                for line in lines:
                    fh.write(line + b"\n")
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, self.path)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise

    # ---------------------------------------------------------------- query
    def done(self, group: str) -> bool:
        """Whether the group was finished by this or an earlier run."""
        return group in self._groups

    @property
    def groups(self) -> dict[str, list[dict[str, Any]]]:
        """Finished groups: key -> rows (dicts, built from the stored columns)."""
        return {k: b.to_rows() for k, b in self._groups.items()}

    def rows(self) -> list[dict[str, Any]]:
        """Every finished row, in no particular order."""
        return [r for b in self._groups.values() for r in b.to_rows()]

    def take_frame(self, extra: Sequence[Mapping[str, Any]] = ()) -> pd.DataFrame:
        """Every finished row (and the rows ``extra``) as one table, in no particular order.

        Built with :func:`rows_frame` from the stored columns, which are handed
        over: the journal holds no rows afterwards (:meth:`done` still answers).
        """
        return rows_frame([*self._groups.values(), RowBlock(extra)])

    # ---------------------------------------------------------------- write
    def append(
        self,
        group: str,
        rows: Sequence[Mapping[str, Any]] | RowBlock,
        line: bytes | None = None,
    ) -> None:
        """Record a finished group: one line, flushed; synced to the disk if one is due.

        The line is handed to the operating system at once (it survives the
        search being killed); the file is synced with the first group, then when
        :data:`SYNC_INTERVAL_S` seconds have passed since the last sync, and on
        :meth:`close`.

        Parameters
        ----------
        group : str
            The group's key.
        rows : list of dict, or RowBlock
            Its rows.
        line : bytes, optional
            ``record_line(group, rows)`` already encoded (by the worker that
            evaluated the group); written as it is.
        """
        if self._fh is None:
            raise ValueError("the journal is closed")
        block = rows if isinstance(rows, RowBlock) else RowBlock(rows)
        if line is None:
            line = record_line(group, block.to_rows())
        try:
            self._fh.write(line)
            self._fh.flush()
        except OSError as exc:
            raise _write_error(self.path, exc) from None
        self._groups[group] = block
        self._unsynced = True
        if time.monotonic() - self._last_sync >= SYNC_INTERVAL_S:
            self.sync()

    def sync(self) -> None:
        """Sync the groups appended so far to the disk (``fsync``; nothing when none is new)."""
        if self._fh is None or not self._unsynced:
            return
        try:
            os.fsync(self._fh.fileno())
        except OSError as exc:
            raise _write_error(self.path, exc) from None
        self._unsynced = False
        self._last_sync = time.monotonic()

    def close(self) -> None:
        """Sync what is not yet on the disk and close the handle (idempotent).

        Raises
        ------
        InputFileError
            If the last sync fails (a full disk); the handle is closed anyway.
        """
        if self._fh is not None:
            try:
                self.sync()
            finally:
                fh, self._fh = self._fh, None
                try:
                    fh.close()
                except OSError:
                    pass  # every record was flushed; a failed sync was reported above

    def __enter__(self) -> Journal:
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        if exc_type is None:
            self.close()
            return
        try:
            self.close()
        except InputFileError:
            pass  # the error already on its way is the one to report


def lock_output(folder: Path, wait_s: float = LOCK_WAIT_S):
    """Hold the advisory lock of an output folder (a ``filelock.FileLock``, acquired).

    One search at a time may use a folder: a second one waits at most
    ``wait_s`` seconds and is then refused.  The lock is the operating
    system's (``flock`` on Linux), so a killed search releases it at once.

    Raises
    ------
    UsageError
        If another search holds the folder.
    InputFileError
        If the lock file cannot be created.
    """
    from filelock import FileLock, Timeout

    lock = FileLock(str(folder / LOCK_NAME), timeout=wait_s)
    try:
        lock.acquire()
    except Timeout:
        raise UsageError(
            "another search is running in this output folder",
            str(folder),
            "wait for it to finish or choose another output folder",
        ) from None
    except OSError as exc:
        raise InputFileError(
            f"cannot lock the output folder ({exc.strerror or exc})",
            str(folder),
            "make the output folder writable or choose another one",
        ) from None
    return lock
