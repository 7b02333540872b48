"""The demand trace: what the actuator must render, sample by sample.

A trace is a uniformly sampled record of the handwheel angle θ, its rate ω and
the torque τ_req the driver applies, optionally with the vehicle's speed,
lateral acceleration and yaw rate.  Files are CSV with a header; every column
name carries its unit (``torque_nm``, ``steer_angle_deg``).  Loading refuses,
with the file's own line number, whatever would be lost or misread silently:
ragged rows, broken quotes, text that is not UTF-8, numbers that are not finite
or lie beyond the physical limits of :data:`LIMITS`.
"""

from __future__ import annotations

import codecs
import csv
import io
import stat
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Literal, overload

import numpy as np

if TYPE_CHECKING:
    import pandas as pd

from ._validation import excerpt
from .errors import TraceError

__all__ = ["Trace", "load_trace", "read_channels", "derive_rate"]

#: quantity -> {accepted suffix: factor to SI}
_COLUMNS: dict[str, dict[str, float]] = {
    "time": {"s": 1.0, "ms": 1e-3},
    "steer_angle": {"rad": 1.0, "deg": np.pi / 180.0},
    "steer_rate": {"rad_s": 1.0, "deg_s": np.pi / 180.0},
    "torque": {"nm": 1.0},
    "speed": {"m_s": 1.0, "kph": 1.0 / 3.6},
    "lat_accel": {"m_s2": 1.0, "g": 9.80665},
    "yaw_rate": {"rad_s": 1.0, "deg_s": np.pi / 180.0},
}
_SI_NAME = {
    "time": "time_s",
    "steer_angle": "steer_angle_rad",
    "steer_rate": "steer_rate_rad_s",
    "torque": "torque_nm",
    "speed": "speed_m_s",
    "lat_accel": "lat_accel_m_s2",
    "yaw_rate": "yaw_rate_rad_s",
}
_REQUIRED = ("time", "steer_angle", "torque")
_OPTIONAL = ("speed", "lat_accel", "yaw_rate")
#: relative tolerance on the time step for a trace to count as uniform
UNIFORM_RTOL = 1e-4
#: SI channel -> largest magnitude accepted, in the channel's SI unit: far beyond any
#: handwheel or car, so that only a wrong unit, a corrupt cell or an overflow trips it
LIMITS: dict[str, float] = {
    "time_s": 1e7,  # s, about 116 days
    "steer_angle_rad": 100.0,  # rad, about 16 turns of the handwheel
    "steer_rate_rad_s": 1e3,  # rad/s, about 160 turns per second
    "torque_nm": 1e4,  # N·m
    "speed_m_s": 200.0,  # m/s, 720 km/h
    "lat_accel_m_s2": 200.0,  # m/s², about 20 g
    "yaw_rate_rad_s": 100.0,  # rad/s
}
_SI_UNIT = {
    "time_s": "s",
    "steer_angle_rad": "rad",
    "steer_rate_rad_s": "rad/s",
    "torque_nm": "N·m",
    "speed_m_s": "m/s",
    "lat_accel_m_s2": "m/s²",
    "yaw_rate_rad_s": "rad/s",
}
#: shortest accepted time step, s (a 1 MHz record)
MIN_STEP_S = 1e-6
#: most samples of a trace, and most lines of a trace file (comment and blank lines included)
MAX_SAMPLES = 10_000_000
#: longest accepted line of a trace file, bytes
MAX_LINE_BYTES = 65_536
#: largest accepted trace file, bytes
MAX_FILE_BYTES = 1 << 30


def derive_rate(time_s: np.ndarray, angle_rad: np.ndarray) -> np.ndarray:
    """Steering rate from a uniformly sampled angle.

    Second-order central differences inside, second-order one-sided
    differences at both ends (``numpy.gradient`` with ``edge_order=2``; first
    order for two samples).

    Parameters
    ----------
    time_s : ndarray
        Uniform sample times, s.
    angle_rad : ndarray
        Handwheel angle, rad.

    Returns
    -------
    ndarray
        Handwheel rate, rad/s.
    """
    dt = (time_s[-1] - time_s[0]) / (len(time_s) - 1)
    edge: Literal[1, 2] = 2 if len(time_s) >= 3 else 1
    return np.gradient(np.asarray(angle_rad, float), dt, edge_order=edge)


@overload
def _frozen(a: np.ndarray) -> np.ndarray: ...
@overload
def _frozen(a: None) -> None: ...
def _frozen(a: np.ndarray | None) -> np.ndarray | None:
    if a is None:
        return None
    a = np.array(a, dtype=float)  # copy
    a.setflags(write=False)
    return a


def _required(arrs: dict[str, np.ndarray | None], key: str) -> np.ndarray:
    """Channel ``key`` of ``arrs``, which a trace cannot do without."""
    a = arrs[key]
    if a is None:
        raise TypeError(f"a trace needs {key}, got None")
    return a


@dataclass(frozen=True, eq=False)
class Trace:
    """A uniformly sampled torque-demand trace (SI units).

    Build one with :meth:`from_arrays` (validates) or :func:`load_trace`.

    Attributes
    ----------
    time_s : ndarray
        Sample times, s, uniform step.
    steer_angle_rad : ndarray
        Handwheel angle θ, rad, positive to the left.
    steer_rate_rad_s : ndarray
        Handwheel rate ω, rad/s.
    torque_nm : ndarray
        Torque the driver applies, N·m, positive in the sense of θ.
    speed_m_s, lat_accel_m_s2, yaw_rate_rad_s : ndarray or None
        Optional vehicle channels.
    name : str
        Short name (the file stem for loaded traces).
    source : str or None
        Where the trace came from (file path), used in messages.
    """

    time_s: np.ndarray
    steer_angle_rad: np.ndarray
    steer_rate_rad_s: np.ndarray
    torque_nm: np.ndarray
    speed_m_s: np.ndarray | None = None
    lat_accel_m_s2: np.ndarray | None = None
    yaw_rate_rad_s: np.ndarray | None = None
    name: str = "trace"
    source: str | None = field(default=None, compare=False)

    # ------------------------------------------------------------------ build
    @classmethod
    def from_arrays(
        cls,
        time_s,
        steer_angle_rad,
        torque_nm,
        steer_rate_rad_s=None,
        *,
        speed_m_s=None,
        lat_accel_m_s2=None,
        yaw_rate_rad_s=None,
        name: str = "trace",
        source: str | None = None,
    ) -> Trace:
        """Validate arrays and build a trace; a missing rate is derived.

        Raises
        ------
        TraceError
            On fewer than 2 or more than :data:`MAX_SAMPLES` samples, mismatched
            lengths, non-finite values, values beyond :data:`LIMITS`, non-increasing
            or non-uniform time, or a step below :data:`MIN_STEP_S`.
        """
        where = source or name
        cols = {
            "time_s": time_s,
            "steer_angle_rad": steer_angle_rad,
            "torque_nm": torque_nm,
            "steer_rate_rad_s": steer_rate_rad_s,
            "speed_m_s": speed_m_s,
            "lat_accel_m_s2": lat_accel_m_s2,
            "yaw_rate_rad_s": yaw_rate_rad_s,
        }
        arrs: dict[str, np.ndarray | None] = {}
        for key, val in cols.items():
            if val is None:
                arrs[key] = None
                continue
            a = np.asarray(val, dtype=float)
            if a.ndim != 1:
                raise TraceError(
                    f"column {key} must be one-dimensional, got shape {a.shape}", where
                )
            arrs[key] = a
        n = len(_required(arrs, "time_s"))
        for key, col in arrs.items():
            if col is not None and len(col) != n:
                raise TraceError(f"column {key} has {len(col)} samples but time_s has {n}", where)
        return cls._checked(arrs, name, source, _sample_locator(where))

    @classmethod
    def _checked(
        cls,
        arrs: dict[str, np.ndarray | None],
        name: str,
        source: str | None,
        loc: Callable[[int], str],
    ) -> Trace:
        """Check equal-length SI arrays, derive a missing rate and build the trace.

        ``loc(i)`` names sample ``i`` in messages (a sample index or a file line).
        """
        where = source or name
        time_s = _required(arrs, "time_s")
        n = len(time_s)
        if n < 2:
            raise TraceError(
                f"a trace needs at least 2 samples, got {n}", where, "record a longer run"
            )
        if n > MAX_SAMPLES:
            raise TraceError(
                f"a trace holds at most {MAX_SAMPLES} samples, got {n}",
                where,
                "split the record or resample it onto a coarser time grid",
            )
        for key, a in arrs.items():
            if a is None:
                continue
            bad = ~np.isfinite(a)
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                raise TraceError(
                    f"column {key}: value {float(a[i])} is not finite",
                    loc(i),
                    "remove or fill the gap in the record",
                )
            _check_range(key, a, loc)
        _check_time(time_s, loc)
        angle = _required(arrs, "steer_angle_rad")
        rate = arrs["steer_rate_rad_s"]
        if rate is None:
            rate = derive_rate(time_s, angle)
            _check_range("steer_rate_rad_s", rate, loc, derived=True)
        return cls(
            time_s=_frozen(time_s),
            steer_angle_rad=_frozen(angle),
            steer_rate_rad_s=_frozen(rate),
            torque_nm=_frozen(_required(arrs, "torque_nm")),
            speed_m_s=_frozen(arrs["speed_m_s"]),
            lat_accel_m_s2=_frozen(arrs["lat_accel_m_s2"]),
            yaw_rate_rad_s=_frozen(arrs["yaw_rate_rad_s"]),
            name=name,
            source=source,
        )

    # --------------------------------------------------------------- queries
    @property
    def n(self) -> int:
        """Number of samples."""
        return len(self.time_s)

    @property
    def dt_s(self) -> float:
        """Sample step, s."""
        return float((self.time_s[-1] - self.time_s[0]) / (self.n - 1))

    @property
    def duration_s(self) -> float:
        """Time span from first to last sample, s."""
        return float(self.time_s[-1] - self.time_s[0])

    @property
    def mechanical_power_w(self) -> np.ndarray:
        """Mechanical power at the handwheel P = τ·ω, W (P ≥ 0: the driver does work)."""
        return self.torque_nm * self.steer_rate_rad_s

    def channels(self) -> dict[str, np.ndarray]:
        """The present columns, SI-named, in file order."""
        out = {
            "time_s": self.time_s,
            "steer_angle_rad": self.steer_angle_rad,
            "steer_rate_rad_s": self.steer_rate_rad_s,
            "torque_nm": self.torque_nm,
        }
        for key in ("speed_m_s", "lat_accel_m_s2", "yaw_rate_rad_s"):
            val = getattr(self, key)
            if val is not None:
                out[key] = val
        return out

    def to_pandas(self) -> pd.DataFrame:
        """The trace as a DataFrame with SI-named columns."""
        import pandas as pd  # on first use: workers that only allocate never load it

        return pd.DataFrame({k: np.asarray(v) for k, v in self.channels().items()})

    def save_csv(self, path: str | Path, float_format: str = "%.10g") -> Path:
        """Write the trace as CSV with SI-named columns (atomically).

        Parameters
        ----------
        path : str or Path
            Output file.
        float_format : str
            printf format of the numbers; the default keeps 10 significant digits.
        """
        from ._io import atomic_write_text

        text = self.to_pandas().to_csv(index=False, float_format=float_format, lineterminator="\n")
        return atomic_write_text(path, text)

    def __repr__(self) -> str:
        return (
            f"Trace(name={self.name!r}, n={self.n}, dt_s={self.dt_s:.4g}, "
            f"duration_s={self.duration_s:.4g})"
        )


# ------------------------------------------------------------------ checks
def _sample_locator(where: str) -> Callable[[int], str]:
    return lambda i: f"{where}: sample {i}"


def _check_range(
    key: str,
    a: np.ndarray,
    loc: Callable[[int], str],
    shown: Callable[[int], str] | None = None,
    derived: bool = False,
    column: str | None = None,
) -> None:
    """Refuse the first sample of SI channel ``key`` beyond its limit in :data:`LIMITS`.

    ``loc(i)`` names sample ``i``; ``shown(i)``, if given, quotes it as the user wrote it
    in the file's ``column``.
    """
    limit = LIMITS[key]
    over = np.abs(a) > limit
    if not over.any():
        return
    i = int(np.flatnonzero(over)[0])
    unit = _SI_UNIT[key]
    si = f"{float(a[i]):.6g} {unit}"
    said = f"{shown(i)} ({si})" if shown is not None else si
    what = (
        f"column {column or key}{' (derived from the angle)' if derived else ''}: value "
        f"{said} is beyond the physical limit |{key}| <= {limit:g} {unit}"
    )
    fix = (
        "check the angle's unit and smoothness; a jump in the angle makes a huge rate"
        if derived
        else "check the column's unit suffix and the record"
    )
    raise TraceError(what, loc(i), fix)


def _check_time(t: np.ndarray, loc: Callable[[int], str]) -> None:
    """Time strictly increasing with a uniform step of at least :data:`MIN_STEP_S`."""
    d = np.diff(t)
    bad = np.flatnonzero(d <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise TraceError(
            f"column time_s must increase, but {float(t[i])!r} follows {float(t[i - 1])!r}",
            loc(i),
            "sort the rows by time and drop repeated samples",
        )
    dt = float(np.median(d))
    if dt < MIN_STEP_S:
        raise TraceError(
            f"column time_s: the time step is {dt:.3g} s, below the shortest "
            f"accepted step of {MIN_STEP_S:g} s",
            loc(1),
            "check the time column's unit: time_s or time_ms",
        )
    dev = np.abs(d - dt)
    if np.any(dev > UNIFORM_RTOL * dt):
        i = int(np.argmax(dev > UNIFORM_RTOL * dt)) + 1
        raise TraceError(
            f"column time_s must have a uniform step; the step to "
            f"{float(t[i])!r} s is {float(d[i - 1]):.6g} s but the typical step "
            f"is {dt:.6g} s",
            loc(i),
            "resample the record onto a uniform time grid",
        )


# ------------------------------------------------------------------ reading
def _parse_header(
    columns: list[str], where: str, required: tuple[str, ...], wanted: tuple[str, ...]
) -> dict[str, tuple[int, str, float]]:
    """Map quantity -> (column index, column name, factor to SI); unknown suffixes are errors."""
    found: dict[str, tuple[int, str, float]] = {}
    for index, name in enumerate(columns):
        for qty in sorted(_COLUMNS, key=len, reverse=True):
            if name == qty or name.startswith(qty + "_"):
                suffix = name[len(qty) + 1 :]
                units = _COLUMNS[qty]
                accepted = ", ".join(f"{qty}_{s}" for s in units)
                if not suffix:
                    raise TraceError(
                        f"column {excerpt(name)} has no unit suffix",
                        where,
                        f"use one of {accepted}",
                    )
                if suffix not in units:
                    raise TraceError(
                        f"column {excerpt(name)} has unknown unit suffix {excerpt(suffix)}",
                        where,
                        f"use one of {accepted}",
                    )
                if qty in found:
                    first = found[qty][1]
                    what = (
                        f"column {name!r} appears twice"
                        if first == name
                        else f"columns {first!r} and {name!r} both give {qty}"
                    )
                    raise TraceError(what, where, "keep one of them")
                if qty in wanted:
                    found[qty] = (index, name, units[suffix])
                break
    need = ", ".join(" or ".join(f"{q}_{s}" for s in _COLUMNS[q]) for q in required)
    for qty in required:
        if qty not in found:
            accepted = " or ".join(f"{qty}_{s}" for s in _COLUMNS[qty])
            raise TraceError(
                f"missing required column {accepted}", where, f"the header needs {need}"
            )
    return found


def _read_bytes(path: Path, where: str) -> bytes:
    """The file's bytes, BOM dropped, ``\\n`` line ends; refuses what is not small UTF-8 text."""
    try:
        info = path.stat()
    except FileNotFoundError:
        raise TraceError("file not found", where, "check the path") from None
    except OSError as exc:
        raise TraceError(
            f"cannot read the file ({exc.strerror or type(exc).__name__})",
            where,
            "check the path and its permissions",
        ) from None
    if stat.S_ISDIR(info.st_mode):
        raise TraceError(
            "this is a directory, not a trace file", where, "give the path of a trace CSV file"
        )
    if not stat.S_ISREG(info.st_mode):
        raise TraceError("not a regular file", where, "give the path of a trace CSV file")
    if info.st_size > MAX_FILE_BYTES:
        raise TraceError(
            f"the file has {info.st_size} bytes; a trace file has at most {MAX_FILE_BYTES}",
            where,
            "split the record or resample it onto a coarser time grid",
        )
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise TraceError(
            f"cannot read the file ({exc.strerror or type(exc).__name__})",
            where,
            "check the file's permissions",
        ) from None
    if data.startswith(codecs.BOM_UTF8):
        data = data[len(codecs.BOM_UTF8) :]
    if b"\r" in data:
        data = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    nul = data.find(b"\x00")
    if nul >= 0:
        line = data.count(b"\n", 0, nul) + 1
        raise TraceError(
            "the line holds a NUL byte: the file is binary (or UTF-16), not CSV text",
            f"{where}: line {line}",
            "export the record as UTF-8 comma-separated text",
        )
    try:
        if not data.isascii():
            data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise TraceError(
            f"the line is not UTF-8 text (byte {data[exc.start]:#04x})",
            f"{where}: line {line}",
            "export the record as UTF-8 comma-separated text",
        ) from None
    return data


def _split_quoted(line: str, where: str) -> list[str]:
    """Fields of one line that holds a quote character (``csv`` rules, strict)."""
    try:
        return next(csv.reader([line], strict=True))
    except csv.Error as exc:
        what = (
            "a quote opened on this line is never closed"
            if "end of data" in str(exc)
            else f"broken quoting: {exc}"
        )
        raise TraceError(
            what,
            where,
            "close the quote on the line it opens or remove the stray "
            "'\"'; a cell cannot hold a line break",
        ) from None


def _positions(buf: np.ndarray, byte: bytes, chunk: int = 1 << 23) -> np.ndarray:
    """Sorted offsets of ``byte`` in ``buf`` (int32: files are below 2 GiB), found chunk by
    chunk so that no file-sized temporary is made."""
    parts = [
        np.flatnonzero(buf[a : a + chunk] == ord(byte)).astype(np.int32) + np.int32(a)
        for a in range(0, len(buf), chunk)
    ]
    return np.concatenate(parts) if parts else np.empty(0, np.int32)


def _count_in(positions: np.ndarray, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """How many of the sorted ``positions`` fall in each ``[start, end)``."""
    return np.searchsorted(positions, ends) - np.searchsorted(positions, starts)


class _Table:
    """The rows of a trace CSV located in its bytes: header, data rows, physical lines.

    Blank lines and lines whose first non-blank character is ``#`` are skipped
    but counted; every data row must have one field per header column.
    """

    def __init__(self, data: bytes, where: str):
        self.where = where
        self.data = data
        buf = np.frombuffer(data, np.uint8)
        ends = _positions(buf, b"\n").astype(np.int64)
        if not data.endswith(b"\n"):
            ends = np.append(ends, len(data))
        if ends.size > MAX_SAMPLES:
            raise TraceError(
                f"the file has {ends.size} lines; a trace file has at most {MAX_SAMPLES}",
                where,
                "split the record or resample it onto a coarser time grid",
            )
        starts = np.zeros_like(ends)
        starts[1:] = ends[:-1] + 1
        lengths = ends - starts
        if lengths.size and int(lengths.max()) > MAX_LINE_BYTES:
            i = int(np.argmax(lengths > MAX_LINE_BYTES))
            raise TraceError(
                f"the line has {int(lengths[i])} bytes; a trace line has at most {MAX_LINE_BYTES}",
                f"{where}: line {i + 1}",
                "split the file into lines of one sample each",
            )
        first = np.zeros(ends.size, np.uint8)
        first[lengths > 0] = buf[starts[lengths > 0]]
        skip = (lengths == 0) | (first == ord("#"))
        blank = np.isin(first, np.frombuffer(b" \t\x0b\x0c", np.uint8))
        for i in np.flatnonzero(blank).tolist():
            rest = data[starts[i] : ends[i]].lstrip()  # rare: a line opening with blanks
            skip[i] = not rest or rest.startswith(b"#")
        rows = np.flatnonzero(~skip)
        if not rows.size:
            what = (
                "file is empty"
                if not data.strip()
                else "the file has comment lines only, no header"
            )
            raise TraceError(what, where, "a trace CSV needs a header and data rows")
        self.header_line = int(rows[0]) + 1
        self.hwhere = f"{where}: line {self.header_line} (header)"
        header = data[starts[rows[0]] : ends[rows[0]]].decode("utf-8")
        cells = _split_quoted(header, self.hwhere) if '"' in header else header.split(",")
        self.header = [c.strip() for c in cells]
        rows = rows[1:]
        #: physical line number (1-based) of each data row
        self.line_no = rows + 1
        self.starts, self.ends = starts[rows], ends[rows]
        counts = _count_in(_positions(buf, b","), self.starts, self.ends) + 1
        #: data row with quotes -> its fields
        self.quoted: dict[int, list[str]] = {}
        quoted = _count_in(_positions(buf, b'"'), self.starts, self.ends) > 0
        for j in np.flatnonzero(quoted).tolist():
            self.quoted[j] = _split_quoted(self.line(j), self.at(j))
            counts[j] = len(self.quoted[j])
        ragged = np.flatnonzero(counts != len(self.header))
        if ragged.size:
            j = int(ragged[0])
            k, m = int(counts[j]), len(self.header)
            fix = (
                "name every column in the header, or remove the extra fields; a trailing "
                "comma adds an empty one"
                if k > m
                else "fill the missing fields or remove the row"
            )
            raise TraceError(
                f"the row has {k} fields but the header (line {self.header_line}) "
                f"names {m} columns",
                self.at(j),
                fix,
            )

    @property
    def n(self) -> int:
        """Number of data rows."""
        return len(self.line_no)

    def at(self, j: int) -> str:
        """Location of data row ``j``."""
        return f"{self.where}: line {int(self.line_no[j])}"

    def row(self, j: int) -> bytes:
        """Data row ``j`` as the number parser reads it: quotes removed, and commas inside
        quoted fields made ``;`` (such a field is no number, so it stays one)."""
        if j in self.quoted:
            return ",".join(f.replace(",", ";") for f in self.quoted[j]).encode("utf-8")
        return self.data[self.starts[j] : self.ends[j]]

    def line(self, j: int) -> str:
        """Data row ``j`` as written."""
        return self.data[self.starts[j] : self.ends[j]].decode("utf-8")

    def cell(self, j: int, col: int) -> str:
        """The text of data row ``j``, column ``col`` (stripped)."""
        if j in self.quoted:
            return self.quoted[j][col].strip()
        return self.line(j).split(",")[col].strip()

    def payload(self) -> tuple[bytes, int]:
        """Bytes holding the data rows, one per line, as the number parser reads them, and
        how many lines to skip before the first (the file itself when the rows are contiguous,
        so that nothing is copied)."""
        contiguous = int(self.line_no[-1] - self.line_no[0]) == self.n - 1
        if contiguous and not self.quoted:
            return self.data, int(self.line_no[0]) - 1
        return b"\n".join(self.row(j) for j in range(self.n)), 0

    def numbers(self, cols: list[int]) -> dict[int, np.ndarray]:
        """Columns ``cols`` as floats; a cell that is not a number is an error naming its line."""
        if not self.n:
            return {c: np.empty(0) for c in cols}
        import pandas as pd  # on first use: workers that only allocate never load it

        payload, skip = self.payload()
        text = io.BytesIO(payload)

        def read(dtype: type[float] | type[str], keep_default_na: bool = True) -> pd.DataFrame:
            return pd.read_csv(
                text,
                dtype=dtype,
                keep_default_na=keep_default_na,
                header=None,
                usecols=cols,
                na_filter=False,
                skipinitialspace=True,
                quoting=csv.QUOTE_NONE,
                skip_blank_lines=False,
                engine="c",
                encoding="utf-8",
                skiprows=skip,
                nrows=self.n,
            )

        try:
            df = read(float)
            return {c: df[c].to_numpy(dtype=float) for c in cols}
        except ValueError:
            text.seek(0)
        raw = read(str, keep_default_na=False)
        out: dict[int, np.ndarray] = {}
        for c in cols:
            out[c] = pd.to_numeric(raw[c].str.strip(), errors="coerce").to_numpy(dtype=float)
        return out

    def not_a_number(self, j: int, col: int) -> TraceError:
        return TraceError(
            f"column {self.header[col]}: value {excerpt(self.cell(j, col))} is "
            "not a finite number",
            self.at(j),
            "fill or remove the row; values must be finite numbers",
        )


def _first_flagged(flags: dict[str, np.ndarray], order: dict[str, int]) -> tuple[str, int] | None:
    """The earliest flagged sample over several channels (ties: lower column first)."""
    first = {key: int(np.argmax(f)) for key, f in flags.items() if f.any()}
    if not first:
        return None
    key = min(first, key=lambda k: (first[k], order[k]))
    return key, first[key]


def _read_table(
    path: str | Path, required: tuple[str, ...], optional: tuple[str, ...], min_rows: int
) -> tuple[dict[str, np.ndarray], _Table]:
    """The checked SI channels of a trace CSV, and the table they came from."""
    path = Path(path)
    where = str(path)
    table = _Table(_read_bytes(path, where), where)
    found = _parse_header(table.header, table.hwhere, required, required + optional)
    if table.n < min_rows:
        raise TraceError(
            f"a trace needs at least {min_rows} data rows, got {table.n}",
            where,
            "record a longer run",
        )
    column = {_SI_NAME[qty]: index for qty, (index, _, _) in found.items()}
    values = table.numbers(sorted(column.values()))
    raw = {key: values[index] for key, index in column.items()}
    bad = _first_flagged({key: ~np.isfinite(v) for key, v in raw.items()}, column)
    if bad is not None:
        raise table.not_a_number(bad[1], column[bad[0]])
    arrs = {_SI_NAME[qty]: raw[_SI_NAME[qty]] * factor for qty, (_, _, factor) in found.items()}
    over = _first_flagged({key: np.abs(a) > LIMITS[key] for key, a in arrs.items()}, column)
    if over is not None:
        key = over[0]
        _check_range(
            key,
            arrs[key],
            table.at,
            lambda j: excerpt(table.cell(j, column[key])),
            column=table.header[column[key]],
        )
    _check_time(arrs["time_s"], table.at)
    return arrs, table


def read_channels(
    path: str | Path,
    required: tuple[str, ...] = _REQUIRED,
    optional: tuple[str, ...] = ("steer_rate",) + _OPTIONAL,
    min_rows: int = 2,
) -> dict[str, np.ndarray]:
    """Read and check the uniformly sampled channels of a CSV, converted to SI.

    Parameters
    ----------
    path : str or Path
        The CSV file (header required; lines starting with ``#`` and blank
        lines are skipped but counted, so messages give the file's own line
        numbers).
    required, optional : tuple of str
        Quantities (``"time"``, ``"steer_angle"``, ``"torque"``, ...) that must or
        may be present; columns of other quantities are ignored.
    min_rows : int
        Fewest data rows accepted.

    Returns
    -------
    dict
        SI column name (``"time_s"``, ``"steer_angle_rad"``, ...) -> values.

    Raises
    ------
    TraceError
        With the file, line and column named: for a file that cannot be read
        or is not UTF-8 text, a row with more or fewer fields than the header,
        broken quoting, a cell that is not a finite number, a value beyond
        :data:`LIMITS`, and time that is not increasing and uniform with a step
        of at least :data:`MIN_STEP_S`.
    """
    return _read_table(path, required, optional, min_rows)[0]


def load_trace(path: str | Path, name: str | None = None) -> Trace:
    """Load and validate a trace CSV (format: docs/traces.md).

    Columns ``time_s``, ``steer_angle_rad`` (or ``_deg``) and ``torque_nm`` are
    required; ``steer_rate_rad_s`` (or ``_deg_s``) is derived from the angle if
    missing; ``speed_m_s``, ``lat_accel_m_s2`` and ``yaw_rate_rad_s`` are kept
    when present.  Columns of other quantities are ignored.

    Parameters
    ----------
    path : str or Path
        The CSV file.
    name : str, optional
        Trace name; the file stem by default.

    Raises
    ------
    TraceError
        With the file, line and column named (see :func:`read_channels`).
    """
    arrs, table = _read_table(path, _REQUIRED, ("steer_rate",) + _OPTIONAL, 2)
    full = {key: arrs.get(key) for key in _SI_NAME.values()}
    return Trace._checked(full, name or Path(path).stem, str(path), table.at)
