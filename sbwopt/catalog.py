"""Component catalogues: load, validate and look up springs, MR brakes and motors.

A catalogue is either

* a YAML file with the top-level lists ``motors``, ``brakes`` and ``springs``
  (any other top-level key is an error), each entry a mapping of the
  component's fields (:mod:`sbwopt.components`); or
* a CSV file with one kind of component per file, one entry per row and the
  same field names as columns.  The kind comes from the file name (it contains
  ``motor``, ``brake`` or ``spring``) or, for a name that does not say it,
  from ``kind=`` / ``--kind``.  A brake's curve is given by the two columns
  ``curve_current_a`` and ``curve_torque_nm``, each cell holding the curve's
  numbers separated by spaces or semicolons (``"0 0.15 0.25"``); the poly5
  coefficient cells ``torque_from_current`` / ``current_from_torque`` use the
  same encoding.  Blank lines and lines starting with ``#`` are skipped.

Ids are unique across every file loaded together.  Every problem is a
:class:`~sbwopt.errors.CatalogError` whose message names the file and the entry
(``catalogs/x.yaml: motors[3] 'BN23': resistance_ohm must be > 0.0, got -0.1``);
list indices are 0-based, CSV lines are the file's line numbers (header = 1
when it is the first line).  See ``docs/catalogs.md``.
"""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any, cast

import pandas as pd
from pydantic import ValidationError

from ._io import load_yaml
from ._suggest import closest_first, did_you_mean
from ._validation import describe_error, excerpt, not_a_mapping, reported_error
from .components import COMPONENT_TYPES, Component, Motor, MRBrake, Spring
from .errors import CatalogError, InputFileError, UsageError

__all__ = [
    "Catalog",
    "load_catalog",
    "load_catalogs",
    "component_from_mapping",
    "KINDS",
    "CSV_LIST_COLUMNS",
]

#: component kinds in the order summaries list them
KINDS: tuple[str, ...] = ("spring", "brake", "motor")
#: kind -> top-level YAML key
_PLURAL: dict[str, str] = {"spring": "springs", "brake": "brakes", "motor": "motors"}
_KIND_OF_KEY: dict[str, str] = {v: k for k, v in _PLURAL.items()}
#: CSV columns whose cells hold several numbers (separated by spaces or semicolons)
CSV_LIST_COLUMNS: tuple[str, ...] = (
    "curve_current_a",
    "curve_torque_nm",
    "torque_from_current",
    "current_from_torque",
)
_CSV_CURVE_COLUMNS = {"curve_current_a": "current_a", "curve_torque_nm": "torque_nm"}
_LIST_SEPARATORS = re.compile(r"[;\s]+")
_YAML_SUFFIXES = (".yaml", ".yml")
_CSV_SUFFIXES = (".csv",)
#: most ids listed in an "unknown id" message
_MAX_LISTED_IDS = 20

#: summary() columns after kind and id
_SUMMARY_COLUMNS = (
    "vendor",
    "rate_nm_per_rad",
    "rate_nm_per_deg",
    "max_torque_nm",
    "drag_torque_nm",
    "max_current_a",
    "resistance_ohm",
    "torque_constant_nm_per_a",
    "continuous_torque_nm",
    "voltage_v",
    "mass_kg",
    "cost_usd",
    "file",
)


def _count(n: int, kind: str) -> str:
    """``"1 spring"``, ``"3 motors"``."""
    return f"{n} {kind if n == 1 else _PLURAL[kind]}"


@dataclass(frozen=True)
class _Entry:
    component: Component
    file: str
    location: str


def _normalise_kind(kind: str | None) -> str | None:
    if kind is None:
        return None
    name = str(kind).strip().lower()
    name = _KIND_OF_KEY.get(name, name)
    if name not in KINDS:
        raise UsageError(
            f"unknown component kind {excerpt(kind)}", "kind", "use motor, brake or spring"
        )
    return name


def _field_order(kind: str) -> list[str]:
    """Field names of a kind: id, the kind's own fields, then the common ones."""
    common = [f for f in Component.model_fields if f != "id"]
    own = [f for f in COMPONENT_TYPES[kind].model_fields if f not in Component.model_fields]
    return ["id", *own, *common]


def component_from_mapping(kind: str, data: Mapping[str, Any], where: str) -> Component:
    """Validate one catalogue entry.

    Parameters
    ----------
    kind : {"spring", "brake", "motor"}
        Kind of the entry.
    data : mapping
        The entry's fields as read from the file.
    where : str
        Location for messages, e.g. ``"catalogs/x.yaml: motors[3] 'BN23'"``.

    Returns
    -------
    Component
        The validated :class:`~sbwopt.components.Spring`,
        :class:`~sbwopt.components.MRBrake` or :class:`~sbwopt.components.Motor`.

    Raises
    ------
    CatalogError
        With ``where`` and the first broken rule, e.g. ``resistance_ohm must be
        > 0.0, got -0.1``.
    """
    cls = COMPONENT_TYPES[_normalise_kind(kind) or ""]
    try:
        return cls.model_validate(dict(data))
    except ValidationError as exc:
        err = reported_error(exc, unknown_depth=1)
        loc = tuple(err.get("loc", ()))
        if err.get("type") == "extra_forbidden" and len(loc) == 1:  # nested: described below
            key = str(loc[0])
            raise CatalogError(
                f"unknown key {excerpt(key)}",
                where,
                did_you_mean(key, _field_order(cls.kind), f"keys of a {cls.kind}", n=1),
            ) from None
        if err.get("type") == "model_type":
            key = ".".join(str(p) for p in loc)
            raise CatalogError(
                f"{key} {not_a_mapping(err.get('input'))}",
                where,
                "write it like {current_a: [0, 1.0], torque_nm: [0, 5.0]}"
                if key == "curve"
                else None,
            ) from None
        raise CatalogError(describe_error(err), where) from None


# ---------------------------------------------------------------------- catalogue
class Catalog:
    """An immutable collection of springs, MR brakes and motors with unique ids.

    Parameters
    ----------
    components : iterable of Component
        The parts, in the order they should be listed.
    source : str
        Name recorded as the file of every part (default ``"<python>"``).

    Raises
    ------
    CatalogError
        If two parts share an id.

    Notes
    -----
    ``springs``, ``brakes`` and ``motors`` are read-only mappings id -> part in
    insertion (file) order.  Catalogues loaded from files are built by
    :func:`load_catalog` / :func:`load_catalogs`.
    """

    __slots__ = ("_entries", "_by_kind", "_files")

    def __init__(self, components: Iterable[Component] = (), source: str = "<python>"):
        entries = []
        for index, comp in enumerate(components):
            if not isinstance(comp, Component):
                raise UsageError(
                    f"catalogue item {index} is a {type(comp).__name__}, not a "
                    "Spring, MRBrake or Motor",
                    source,
                )
            entries.append(_Entry(comp, source, f"{source}: item {index} {comp.id!r}"))
        self._build(entries)

    @classmethod
    def _from_entries(cls, entries: Iterable[_Entry]) -> Catalog:
        self = cls.__new__(cls)
        self._build(entries)
        return self

    def _build(self, entries: Iterable[_Entry]) -> None:
        by_id: dict[str, _Entry] = {}
        by_kind: dict[str, dict[str, Component]] = {k: {} for k in KINDS}
        files: dict[str, None] = {}
        for entry in entries:
            cid = entry.component.id
            if cid in by_id:
                first = by_id[cid]
                raise CatalogError(
                    f"duplicate id {cid!r}",
                    entry.location,
                    f"already used by {first.location}; ids must be unique "
                    "across every catalogue loaded together",
                )
            by_id[cid] = entry
            by_kind[entry.component.kind][cid] = entry.component
            files.setdefault(entry.file)
        self._entries = MappingProxyType(by_id)
        self._by_kind = {k: MappingProxyType(v) for k, v in by_kind.items()}
        self._files = tuple(files)

    # -------------------------------------------------------------- contents
    # each table of ``_by_kind`` holds the components whose ``kind`` is its key, so the
    # "spring" table holds Spring objects only (and so on)
    @property
    def springs(self) -> Mapping[str, Spring]:
        """Springs by id (read-only, file order)."""
        return cast("Mapping[str, Spring]", self._by_kind["spring"])

    @property
    def brakes(self) -> Mapping[str, MRBrake]:
        """MR brakes by id (read-only, file order)."""
        return cast("Mapping[str, MRBrake]", self._by_kind["brake"])

    @property
    def motors(self) -> Mapping[str, Motor]:
        """Motors by id (read-only, file order)."""
        return cast("Mapping[str, Motor]", self._by_kind["motor"])

    @property
    def files(self) -> tuple[str, ...]:
        """The catalogue files the entries came from, in load order."""
        return self._files

    @property
    def ids(self) -> tuple[str, ...]:
        """Every id, springs first, then brakes, then motors."""
        return tuple(cid for k in KINDS for cid in self._by_kind[k])

    def __len__(self) -> int:
        return len(self._entries)

    def __contains__(self, cid: object) -> bool:
        return cid in self._entries

    def __iter__(self) -> Iterator[Component]:
        for kind in KINDS:
            yield from self._by_kind[kind].values()

    def __repr__(self) -> str:
        counts = ", ".join(_count(len(self._by_kind[k]), k) for k in KINDS)
        return f"Catalog({counts}; files: {', '.join(self._files) or 'none'})"

    def counts(self) -> dict[str, int]:
        """Number of entries per kind, ``{"spring": n, "brake": n, "motor": n}``."""
        return {k: len(self._by_kind[k]) for k in KINDS}

    # --------------------------------------------------------------- look-up
    def _require(self, kind: str, cid: str) -> None:
        """Return if the ``kind`` table holds ``cid``; else raise the CatalogError naming it."""
        table = self._by_kind[kind]
        if cid in table:
            return
        where = ", ".join(self._files) or "catalogue"
        plural = _PLURAL[kind]
        if cid in self._entries:
            other = self._entries[cid].component.kind
            raise CatalogError(
                f"{excerpt(cid)} is a {other}, not a {kind}",
                where,
                f"pick one of the {plural}: {self._listing(kind, cid)}"
                if table
                else f"the catalogue has no {plural}",
            )
        if not table:
            raise CatalogError(
                f"unknown {kind} id {excerpt(cid)}",
                where,
                f"the catalogue has no {plural}; add a catalogue that has some",
            )
        raise CatalogError(
            f"unknown {kind} id {excerpt(cid)}",
            where,
            f"known {plural}: {self._listing(kind, cid)}",
        )

    def _listing(self, kind: str, cid: str) -> str:
        ordered = closest_first(str(cid), list(self._by_kind[kind]))
        shown = ", ".join(ordered[:_MAX_LISTED_IDS])
        if len(ordered) > _MAX_LISTED_IDS:
            shown += f", ... and {len(ordered) - _MAX_LISTED_IDS} more"
        return shown

    def spring(self, id: str) -> Spring:
        """The spring with id ``id``.

        Raises
        ------
        CatalogError
            Unknown id; the message names the catalogue file(s) and lists the
            known springs, close matches first.
        """
        self._require("spring", id)
        return self.springs[id]

    def brake(self, id: str) -> MRBrake:
        """The MR brake with id ``id`` (unknown id: :class:`CatalogError`)."""
        self._require("brake", id)
        return self.brakes[id]

    def motor(self, id: str) -> Motor:
        """The motor with id ``id`` (unknown id: :class:`CatalogError`)."""
        self._require("motor", id)
        return self.motors[id]

    def get(self, id: str) -> Component:
        """The part with id ``id`` of any kind (unknown id: :class:`CatalogError`)."""
        if id in self._entries:
            return self._entries[id].component
        where = ", ".join(self._files) or "catalogue"
        ordered = closest_first(str(id), list(self._entries))
        raise CatalogError(
            f"unknown id {excerpt(id)}",
            where,
            f"known ids: {', '.join(ordered[:_MAX_LISTED_IDS])}"
            if ordered
            else "the catalogue is empty",
        )

    def source_of(self, id: str) -> str:
        """The catalogue file the entry ``id`` came from."""
        return self._entries[self.get(id).id].file

    def location_of(self, id: str) -> str:
        """File and entry of ``id``, e.g. ``"catalogs/thesis.yaml: motors[1] 'BN34-35EN-01LH'"``."""
        return self._entries[self.get(id).id].location

    # --------------------------------------------------------------- summary
    def summary(self) -> pd.DataFrame:
        """One row per entry with its key ratings.

        Returns
        -------
        pandas.DataFrame
            Columns ``kind, id, vendor, rate_nm_per_rad, rate_nm_per_deg,
            max_torque_nm, drag_torque_nm, max_current_a, resistance_ohm,
            torque_constant_nm_per_a, continuous_torque_nm, voltage_v, mass_kg,
            cost_usd, file`` (NaN where a rating does not apply).  For a brake
            ``max_torque_nm`` is T_b and ``max_current_a`` its max current;
            for a motor they are the peak torque and the peak current T/K_t.
        """
        rows = []
        for comp in self:
            row: dict[str, Any] = {c: math.nan for c in _SUMMARY_COLUMNS}
            row.update(comp.ratings())
            row.update(
                kind=comp.kind,
                id=comp.id,
                vendor=comp.vendor,
                mass_kg=comp.mass_kg,
                cost_usd=comp.cost_usd,
                file=self._entries[comp.id].file,
            )
            rows.append(row)
        return pd.DataFrame(rows, columns=["kind", "id", *_SUMMARY_COLUMNS])


# ---------------------------------------------------------------------- loading
def _check_file(path: Path, shown: str) -> str:
    """Return "yaml" or "csv" for an existing catalogue file, else raise."""
    if not path.exists():
        raise CatalogError("catalogue file not found", shown, "check the path")
    if not path.is_file():
        raise CatalogError("not a file", shown, "give a .yaml, .yml or .csv catalogue file")
    suffix = path.suffix.lower()
    if suffix in _YAML_SUFFIXES:
        return "yaml"
    if suffix in _CSV_SUFFIXES:
        return "csv"
    raise CatalogError(
        f"not a catalogue file: expected a .yaml, .yml or .csv file, got {path.name!r}",
        shown,
        "save the catalogue as YAML or CSV (see docs/catalogs.md)",
    )


def _entry_where(base: str, data: Any) -> str:
    cid = data.get("id") if isinstance(data, Mapping) else None
    if isinstance(cid, str) and cid.strip():
        return f"{base} {excerpt(cid.strip())}"
    if isinstance(cid, int) and not isinstance(cid, bool):
        return f"{base} {str(cid)!r}"
    return base


def _yaml_entries(path: Path, shown: str) -> list[_Entry]:
    try:
        data = load_yaml(path, "catalogue")
    except CatalogError:
        raise
    except InputFileError as exc:
        raise CatalogError(exc.what, exc.where, exc.fix) from None
    fix_layout = "a catalogue holds the lists motors, brakes and springs (see docs/catalogs.md)"
    if data is None:
        raise CatalogError("the catalogue is empty", shown, fix_layout)
    if not isinstance(data, Mapping):
        raise CatalogError(
            f"the top level must be a mapping of motors, brakes and springs "
            f"lists, got a {type(data).__name__}",
            shown,
            fix_layout,
        )
    entries: list[_Entry] = []
    for key, items in data.items():
        if key not in _KIND_OF_KEY:
            raise CatalogError(
                f"unknown top-level key {excerpt(key)}",
                shown,
                did_you_mean(str(key), list(_KIND_OF_KEY), "top-level keys of a catalogue", n=1),
            )
        kind = _KIND_OF_KEY[key]
        if items is None:
            continue
        if not isinstance(items, list):
            raise CatalogError(
                f"{key} must be a list of entries, got a {type(items).__name__}",
                f"{shown}: {key}",
                f"write each entry as an item '- id: ...' under '{key}:'",
            )
        for index, item in enumerate(items):
            where = _entry_where(f"{shown}: {key}[{index}]", item)
            if not isinstance(item, Mapping):
                raise CatalogError(
                    f"an entry must be a mapping of keys to values, got {excerpt(item)}",
                    where,
                    "write the entry as 'id: ...' followed by its keys",
                )
            entries.append(_Entry(component_from_mapping(kind, item, where), shown, where))
    if not entries:
        raise CatalogError(
            "the catalogue has no entries",
            shown,
            "add at least one entry to motors, brakes or springs",
        )
    return entries


def _csv_kind(path: Path, shown: str, kind: str | None) -> str:
    name = path.stem.lower()
    named = [k for k in KINDS if k in name]
    if len(named) == 1:
        if kind is not None and kind != named[0]:
            raise CatalogError(
                f"the file name says the entries are {_PLURAL[named[0]]}, but --kind says {kind}",
                shown,
                "rename the file or drop --kind",
            )
        return named[0]
    if kind is not None:
        return kind
    said = f" (it names {' and '.join(named)})" if named else ""
    raise CatalogError(
        f"cannot tell the kind of the entries of this CSV file from its name{said}",
        shown,
        "put motor, brake or spring in the file name, as in vendor_motors.csv, "
        "or pass --kind motor|brake|spring",
    )


def _csv_columns(kind: str) -> list[str]:
    fields = _field_order(kind)
    if kind == "brake":
        i = fields.index("curve")
        fields[i : i + 1] = list(_CSV_CURVE_COLUMNS)
    return fields


def _split_numbers(cell: str, column: str, where: str) -> list[float]:
    parts = [p for p in _LIST_SEPARATORS.split(cell.strip()) if p]
    plain = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"  # no nan, inf, 1_000 or 0x10
    for p in parts:
        if not re.fullmatch(plain, p) or not math.isfinite(float(p)):
            raise CatalogError(
                f"{column} must be numbers separated by spaces or semicolons, "
                f"got {excerpt(cell)}, where {excerpt(p)} is not a finite "
                "decimal number",
                where,
                "write the cell like '0 0.15 0.25'",
            )
    return [float(p) for p in parts]


def _csv_entries(path: Path, shown: str, kind: str | None) -> list[_Entry]:
    kind = _csv_kind(path, shown, kind)
    plural = _PLURAL[kind]
    known = _csv_columns(kind)
    try:
        raw = path.read_bytes().replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    except OSError as exc:
        raise CatalogError(
            f"cannot read the CSV file ({exc.strerror or type(exc).__name__})",
            shown,
            "check the path and its permissions",
        ) from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise CatalogError(
            "cannot read the CSV file: the line is not UTF-8 text",
            f"{shown}: line {line}",
            "export the spreadsheet as CSV UTF-8",
        ) from None
    if "\x00" in text:
        line = text.count("\n", 0, text.index("\x00")) + 1
        raise CatalogError(
            "the line holds a NUL byte: the file is binary (or UTF-16), not CSV text",
            f"{shown}: line {line}",
            "export the spreadsheet as CSV UTF-8",
        )
    # comment lines become blank ones, so that every record keeps its physical line number
    lines = re.sub(r"(?m)^[ \t]*#[^\n]*", "", text).split("\n")
    if lines[-1] == "":
        lines.pop()
    records: list[tuple[int, list[str]]] = []
    reader = csv.reader((ln + "\n" for ln in lines), strict=True)
    start = 1  # the physical line the record being read starts on
    try:
        for row in reader:
            if reader.line_num > start:
                raise CatalogError(
                    f"a quoted cell opened on this line runs on to line {reader.line_num}",
                    f"{shown}: line {start}",
                    "close the quote on the line it opens; a cell cannot hold a line break",
                )
            records.append((start, row))
            start = reader.line_num + 1
    except csv.Error as exc:
        quoting = (
            "close every quote on the line it opens; write a quote inside a quoted cell "
            "as two quotes"
        )
        what, fix = (
            ("a quote opened on this line is never closed", quoting)
            if "end of data" in str(exc)
            else (f"a cell is longer than {csv.field_size_limit()} characters", "shorten the cell")
            if "field limit" in str(exc)
            else (f"broken quoting: {exc}", quoting)
        )
        raise CatalogError(what, f"{shown}: line {start}", fix) from None
    rows = [(n, row) for n, row in records if any(c.strip() for c in row)]
    if not rows:
        raise CatalogError(
            "the CSV file is empty",
            shown,
            f"write a header line with the {kind} field names, then one {kind} per line",
        )
    header_line, header_cells = rows[0]
    header = [c.strip() for c in header_cells]
    hwhere = f"{shown}: line {header_line} (header)"
    for col_index, col in enumerate(header):
        if not col:
            raise CatalogError(
                f"column {col_index + 1} has no name",
                hwhere,
                "name every column or delete the empty one",
            )
        if col not in known:
            raise CatalogError(
                f"unknown column {excerpt(col)} for {plural}",
                hwhere,
                did_you_mean(col, known, f"columns of {plural}", n=1),
            )
        if header.index(col) != col_index:
            raise CatalogError(f"column {excerpt(col)} appears twice", hwhere, "keep one of them")
    entries: list[_Entry] = []
    for line, cells in rows[1:]:
        cells = [c.strip() for c in cells]
        cid = (
            cells[header.index("id")] if "id" in header and len(cells) > header.index("id") else ""
        )
        where = f"{shown}: line {line}" + (f" {excerpt(cid)}" if cid else "")
        if len(cells) != len(header):
            raise CatalogError(
                f"the line has {len(cells)} cells but the header has {len(header)} columns",
                where,
                "remove the extra cells or quote cells that contain commas"
                if len(cells) > len(header)
                else "add the missing cells; leave a cell empty between two commas",
            )
        data: dict[str, Any] = {}
        curve: dict[str, list[float]] = {}
        for col, cell in zip(header, cells, strict=True):
            if not cell:
                continue
            if col in CSV_LIST_COLUMNS:
                numbers = _split_numbers(cell, col, where)
                if col in _CSV_CURVE_COLUMNS:
                    curve[_CSV_CURVE_COLUMNS[col]] = numbers
                else:
                    data[col] = numbers
            else:
                data[col] = cell
        if kind == "brake":
            missing = [c for c, k in _CSV_CURVE_COLUMNS.items() if k not in curve]
            if missing:
                raise CatalogError(
                    f"missing {' and '.join(missing)} (the brake's torque-current curve)",
                    where,
                    "give the curve's currents and torques as numbers separated "
                    "by spaces, e.g. '0 0.5 1.0' and '0 2.5 5.0'",
                )
            data["curve"] = curve
        entries.append(_Entry(component_from_mapping(kind, data, where), shown, where))
    if not entries:
        raise CatalogError(
            "the catalogue has no entries: the CSV file has a header but no rows",
            shown,
            f"add one {kind} per line below the header",
        )
    return entries


def _file_entries(path: str | Path, kind: str | None) -> list[_Entry]:
    shown = str(path)
    p = Path(path)
    fmt = _check_file(p, shown)
    if fmt == "yaml":
        return _yaml_entries(p, shown)
    return _csv_entries(p, shown, kind)


def load_catalog(path: str | Path, kind: str | None = None) -> Catalog:
    """Load and validate one catalogue file.

    Parameters
    ----------
    path : str or Path
        A ``.yaml``/``.yml`` catalogue (top-level lists ``motors``, ``brakes``,
        ``springs``) or a ``.csv`` catalogue of one kind.
    kind : {"motor", "brake", "spring"}, optional
        Kind of the entries of a CSV file whose name does not contain one of
        the kinds.  Ignored for YAML files.

    Returns
    -------
    Catalog
        The validated entries.

    Raises
    ------
    CatalogError
        For a missing file, a file that is not YAML/CSV, and every invalid,
        duplicated or misplaced entry; the message names the file and entry.
    """
    return load_catalogs([path], kind=kind)


def load_catalogs(paths: Iterable[str | Path] | str | Path, kind: str | None = None) -> Catalog:
    """Load several catalogue files into one catalogue.

    Parameters
    ----------
    paths : iterable of str or Path
        Catalogue files (see :func:`load_catalog`), in the order their entries
        are listed.
    kind : {"motor", "brake", "spring"}, optional
        Kind of the entries of CSV files whose name does not say it.

    Returns
    -------
    Catalog
        All entries; ids are unique across the files.

    Raises
    ------
    CatalogError
        As :func:`load_catalog`, and for an id used twice (within one file or
        across files), naming both places.
    UsageError
        For no paths or an unknown ``kind``.
    """
    if isinstance(paths, str | Path):
        paths = [paths]
    paths = list(paths)
    norm_kind = _normalise_kind(kind)
    if not paths:
        raise UsageError(
            "no catalogue files given",
            None,
            "name at least one catalogue, e.g. catalogs/thesis.yaml",
        )
    entries: list[_Entry] = []
    for path in paths:
        entries.extend(_file_entries(path, norm_kind))
    return Catalog._from_entries(entries)
