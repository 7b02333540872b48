"""The study file (docs/study.md): schema, path and glob resolution, loading.

A study names the demand (``problems``: trace files or globs, with optional
weights), the parts to choose from (``catalogs`` and ``design_space``), how a
design's parts share the torque (``allocation``), the question
(``objectives``, all minimised, and ``constraints``), how to search
(``search``), where to write (``output``) and how to run (``executor``).

:func:`load_study` validates the file against a strict schema (unknown keys are
errors), resolves every path and glob relative to the study file, loads the
traces and catalogues, resolves the design space to part lists and rejects
constraints no design can meet where that is known without evaluating any
design (cost and mass bounds, negative bounds on non-negative metrics).  Every
problem raises :class:`StudyError` (or the trace/catalogue error of the file at
fault) with ``where`` = ``"<study file>: <key path>"``, e.g.
``studies/x.yaml: design_space.motors[2]``.  See ``docs/study.md``.
"""

from __future__ import annotations

import glob
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Annotated, Any, Literal, get_args

import numpy as np
from numpy.typing import ArrayLike
from pydantic import (
    BaseModel,
    BeforeValidator,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from . import _validation
from ._io import load_yaml
from ._suggest import close_matches, closest_first, did_you_mean, quote_list
from ._validation import (
    StrictModel,
    _loc_str,
    describe_error,
    excerpt,
    is_scheduler_address,
    not_a_mapping,
    reported_error,
)
from .allocation import DEFAULT_PI_MAX_NM2
from .catalog import Catalog, load_catalogs
from .components import Motor, MRBrake, Spring
from .errors import InputFileError
from .metrics import METRIC_NAMES
from .trace import Trace, load_trace
from .units import parse_number, to_si

__all__ = [
    "StudyError",
    "Study",
    "StudyConfig",
    "ProblemEntry",
    "DesignSpaceConfig",
    "AllocationConfig",
    "Bound",
    "SearchConfig",
    "ExecutorConfig",
    "load_study",
    "validate_study_config",
    "spring_id_for_rate",
    "DEFAULT_OBJECTIVES",
    "SAMPLERS",
]


class StudyError(InputFileError):
    """A study file that breaks the study schema (docs/study.md) or cannot be resolved."""


#: the objectives of the thesis study (docs/study.md), for examples and templates
DEFAULT_OBJECTIVES: tuple[str, ...] = ("cost_usd", "mass_kg", "energy_j", "pi_nm2")
#: optuna samplers a study may name
SAMPLERS: tuple[str, ...] = ("nsga2", "tpe", "random")

_KINDS = ("springs", "brakes", "motors")
_SINGULAR = {"springs": "spring", "brakes": "brake", "motors": "motor"}
#: most ids listed in an "unknown id" message
_MAX_LISTED = 20
#: pydantic error type of the custom errors of this module
_ERR = "sbwopt_study"
#: characters that make a problems/catalogs entry a glob
_GLOB_CHARS = frozenset("*?[")
#: metric-name suffix -> pint unit of quantity strings in constraints (None: plain numbers)
_METRIC_UNITS = {
    "nm2": "N**2*m**2",
    "j": "J",
    "nm": "N*m",
    "a": "A",
    "w": "W",
    "pct": "percent",
    "usd": None,
    "kg": "kg",
}
#: metrics that are shares in percent (0..100)
_PCT_METRICS = frozenset(m for m in METRIC_NAMES if m.endswith("_pct"))
#: metrics fixed by the parts alone (known without evaluating a design)
_PART_METRICS = ("cost_usd", "mass_kg")


# ---------------------------------------------------------------------- helpers
def _invalid(what: str, sub: tuple[Any, ...] = (), fix: str | None = None) -> PydanticCustomError:
    """A located validation error; ``sub`` extends the location pydantic gives."""
    return PydanticCustomError(_ERR, "{what}", {"what": what, "sub": tuple(sub), "fix": fix or ""})


def _not_bool(value: Any) -> Any:
    if isinstance(value, bool):
        raise PydanticCustomError("float_type", "must be a number")
    if isinstance(value, float) and not np.isfinite(value):
        raise PydanticCustomError("finite_number", "must be a finite number")
    return value


def _strict_int(value: Any) -> Any:
    if isinstance(value, bool) or not isinstance(value, int):
        raise PydanticCustomError("int_type", "must be a whole number")
    return value


def _unknown_keys(cls: type[BaseModel], data: Mapping[Any, Any]) -> bool:
    """Whether ``data`` has keys the model does not know (pydantic then reports them)."""
    return any(key not in cls.model_fields for key in data)


def _loc_text(loc: Sequence[Any]) -> str:
    return _loc_str(tuple(loc))


def _where(shown: str, loc: Sequence[Any] = ()) -> str:
    key = _loc_text(loc)
    return f"{shown}: {key}" if key else shown


def _metric_fix(name: str) -> str:
    word = str(name).strip()
    close = close_matches(word, METRIC_NAMES)
    if not close and len(word) >= 2:
        close = [m for m in METRIC_NAMES if m.startswith(word)][:3]
    if close:
        return f"did you mean {quote_list(close)}?"
    return f"the metrics are: {', '.join(METRIC_NAMES)}"


def _as_list(value: Any, what: str, example: str) -> list[Any]:
    """A list from a list or a single string; anything else is an error."""
    if isinstance(value, str):
        return [value]
    if value is None:
        raise _invalid(f"is empty: give at least one {what}", fix=f"write it like {example}")
    if not isinstance(value, list | tuple):
        raise _invalid(
            f"must be a list of {what}s, got {excerpt(value)}", fix=f"write it like {example}"
        )
    if not value:
        raise _invalid(
            f"is an empty list: give at least one {what}", fix=f"write it like {example}"
        )
    return list(value)


def _number_or_quantity(value: Any, unit: str | None, sub: tuple[Any, ...]) -> Any:
    """A float from a number, a numeric string or (with a unit) a quantity string."""
    if isinstance(value, bool):
        raise _invalid(f"must be a number, got {excerpt(value)}", sub)
    if isinstance(value, int | float):
        return float(value)
    if isinstance(value, str):
        number = parse_number(value)
        if number is not None:
            return number
        if unit is None:
            raise _invalid(f"must be a number, got {excerpt(value)}", sub)
        try:
            return to_si(value, unit)
        except InputFileError as exc:
            if exc.what.startswith("cannot parse"):
                raise _invalid(
                    f"must be a number or a quantity string in {unit}, got {excerpt(value)}",
                    sub,
                    f"write a number, or e.g. '1.5 {unit}'",
                ) from None
            raise _invalid(exc.what, sub, exc.fix) from None
    return value


def spring_id_for_rate(rate_nm_per_rad: float) -> str:
    """Id of the ad-hoc spring of a rate, ``rate-<k>`` (k in N·m/rad, 6 digits).

    The same ids as ``sbwopt allocate --spring-rate`` gives its springs.  An
    exponent is written without ``+`` (``rate-1e06``): ``+`` joins design ids.
    """
    return f"rate-{rate_nm_per_rad:.6g}".replace("e+", "e")


# ---------------------------------------------------------------------- schema
#: the shared number aliases, refusing true/false (YAML reads ``yes`` as true)
FiniteFloat = Annotated[_validation.FiniteFloat, BeforeValidator(_not_bool)]
NonNegativeFloat = Annotated[_validation.NonNegativeFloat, BeforeValidator(_not_bool)]
PositiveInt = Annotated[int, BeforeValidator(_strict_int), Field(gt=0)]
NonNegativeInt = Annotated[int, BeforeValidator(_strict_int), Field(ge=0)]
#: largest problem weight; weights are relative, so a wider span only invites overflow
MAX_WEIGHT = 1e6
#: smallest problem weight
MIN_WEIGHT = 1e-6
#: largest PI budget, N²·m² (a PI is a mean square of torques of at most 1e4 N·m)
MAX_PI_NM2 = 1e8
#: largest magnitude of a constraint bound
MAX_BOUND = 1e15
#: most trials of an optuna search
MAX_TRIALS = 10_000_000
#: largest sampler seed (numpy and optuna take 32-bit seeds)
MAX_SEED = 2**32 - 1
#: most local worker processes
MAX_WORKERS = 1024
#: longest study name, characters (it names the output folder)
MAX_NAME_CHARS = 64
#: longest path or glob in a study file, characters
MAX_PATH_CHARS = 1024
_NAME = re.compile(rf"[A-Za-z0-9][A-Za-z0-9._-]{{0,{MAX_NAME_CHARS - 1}}}")
Weight = Annotated[_validation.PositiveFloat, BeforeValidator(_not_bool), Field(le=MAX_WEIGHT)]
PathText = Annotated[str, Field(min_length=1, max_length=MAX_PATH_CHARS)]
Selection = Literal["all", "none"] | tuple[str, ...]


class ProblemEntry(StrictModel):
    """One ``problems`` entry: a path or glob relative to the study file, and its weight.

    Parameters
    ----------
    path : str
        Trace file or glob (``*``, ``?``, ``[...]``, ``**`` for any folder depth).
    weight : float
        Weight (1e-6 to 1e6, default 1) of each trace it matches in the study's means.
    """

    path: PathText
    weight: Weight = 1.0

    @field_validator("weight")
    @classmethod
    def _weight_floor(cls, value: float) -> float:
        if value < MIN_WEIGHT:
            raise _invalid(
                f"must be within {MIN_WEIGHT:g}..{MAX_WEIGHT:g}, got {excerpt(value)}",
                fix="weights are relative: give e.g. 1 and 2",
            )
        return value

    @model_validator(mode="before")
    @classmethod
    def _from_string(cls, data: Any) -> Any:
        if isinstance(data, str):
            return {"path": data}
        if isinstance(data, Mapping):
            return data
        raise _invalid(
            f"a problem must be a path or glob, or a mapping {{path, weight}}, got "
            f"{excerpt(data)}",
            fix="write it like ../problems/run*.csv or {path: ../problems/run1.csv, weight: 2}",
        )


class DesignSpaceConfig(StrictModel):
    """The ``design_space`` mapping: which parts of the catalogues may be chosen.

    Each of ``springs``, ``brakes`` and ``motors`` is ``"all"`` (every part of
    that kind in the catalogues, in catalogue order), ``"none"`` (never that
    part) or a list of ids.  The absent part is always an option as well.
    ``spring_rates_nm_per_rad`` adds ad-hoc springs of the given rates (N·m/rad,
    or quantity strings), with ids ``rate-<k>``, mass 0 and cost 0.
    """

    springs: Selection = "all"
    brakes: Selection = "all"
    motors: Selection = "all"
    spring_rates_nm_per_rad: tuple[float, ...] = ()

    @field_validator("springs", "brakes", "motors", mode="before")
    @classmethod
    def _selection(cls, value: Any, info: Any) -> Any:
        kind = info.field_name
        example = f"{kind}: all, {kind}: none or {kind}: [ID1, ID2]"
        if isinstance(value, str):
            text = value.strip().lower()
            if text in ("all", "none"):
                return text
            raise _invalid(
                f"must be all, none or a list of {_SINGULAR[kind]} ids, got {excerpt(value)}",
                fix=f"write it like {example}",
            )
        if not isinstance(value, list | tuple):
            raise _invalid(
                f"must be all, none or a list of {_SINGULAR[kind]} ids, got {excerpt(value)}",
                fix=f"write it like {example}",
            )
        ids: list[str] = []
        for index, item in enumerate(value):
            if isinstance(item, int) and not isinstance(item, bool):
                item = str(item)
            if not isinstance(item, str) or not item.strip():
                raise _invalid(
                    f"must be a {_SINGULAR[kind]} id, got {excerpt(item)}",
                    (index,),
                    f"write each id as it appears in the catalogue, e.g. {kind}: [ID1, ID2]",
                )
            item = item.strip()
            if item in ids:
                raise _invalid(
                    f"{_SINGULAR[kind]} id {excerpt(item)} is listed twice",
                    (index,),
                    "list each id once",
                )
            ids.append(item)
        return tuple(ids)

    @field_validator("spring_rates_nm_per_rad", mode="before")
    @classmethod
    def _rates(cls, value: Any) -> Any:
        if value is None:
            return ()
        if not isinstance(value, list | tuple):
            raise _invalid(
                f"must be a list of spring rates, got {excerpt(value)}",
                fix="write it like [5.84, '0.1 N*m/deg']",
            )
        rates: list[float] = []
        for index, item in enumerate(value):
            rate = _number_or_quantity(item, "N*m/rad", (index,))
            if not isinstance(rate, float) or not np.isfinite(rate) or rate <= 0.0:
                raise _invalid(
                    f"must be a spring rate > 0 N·m/rad, got {excerpt(item)}",
                    (index,),
                    "give a number in N·m/rad or a quantity string such as '0.102 N*m/deg'",
                )
            lo, hi = Spring.field_ranges["rate_nm_per_rad"]
            if not lo <= rate <= hi:
                raise _invalid(
                    f"must be a spring rate within {lo:g}..{hi:g} N·m/rad, got {excerpt(item)}",
                    (index,),
                    "check the value and its unit",
                )
            if spring_id_for_rate(rate) in (spring_id_for_rate(r) for r in rates):
                raise _invalid(
                    f"rate {excerpt(item)} repeats an earlier rate (same id "
                    f"{spring_id_for_rate(rate)!r})",
                    (index,),
                    "list each rate once",
                )
            rates.append(rate)
        return tuple(rates)


class AllocationConfig(StrictModel):
    """The ``allocation`` mapping: how each design's parts share the torque.

    Parameters
    ----------
    strategy : {"heuristic", "optimal"}
        The thesis's sign-of-power rule, or least energy under a PI budget.
    pi_max_nm2 : float, optional
        PI budget of ``optimal``, N·m² (0 to 1e8; default 1e-3, as ``sbwopt
        allocate``).  Not allowed with ``heuristic``.
    method : {"auto", "fast", "casadi"}, optional
        Solver path of ``optimal`` (default ``auto``).  Not allowed with ``heuristic``.
    """

    strategy: Literal["heuristic", "optimal"]
    pi_max_nm2: Annotated[NonNegativeFloat, Field(le=MAX_PI_NM2)] | None = None
    method: Literal["auto", "fast", "casadi"] | None = None

    @model_validator(mode="before")
    @classmethod
    def _per_strategy(cls, data: Any) -> Any:
        if not isinstance(data, Mapping) or _unknown_keys(cls, data):
            return data
        data = dict(data)
        strategy = data.get("strategy")
        if strategy == "heuristic":
            for key in ("pi_max_nm2", "method"):
                if key in data:
                    raise _invalid(
                        f"{key} applies only to strategy: optimal",
                        (key,),
                        f"remove {key}, or use strategy: optimal",
                    )
        elif strategy == "optimal":
            if data.get("pi_max_nm2") is None:
                data["pi_max_nm2"] = DEFAULT_PI_MAX_NM2
            if data.get("method") is None:
                data["method"] = "auto"
        return data


class Bound(StrictModel):
    """A constraint on one metric: ``min <= value <= max`` (either may be absent).

    Bounds are in the unit the metric's name carries; in the study file they
    may also be quantity strings (``mass_kg: {max: "2500 g"}``).
    """

    min: Annotated[FiniteFloat, Field(ge=-MAX_BOUND, le=MAX_BOUND)] | None = None
    max: Annotated[FiniteFloat, Field(ge=-MAX_BOUND, le=MAX_BOUND)] | None = None

    @model_validator(mode="after")
    def _check(self) -> Bound:
        if self.min is None and self.max is None:
            raise _invalid(
                "a constraint needs min, max or both",
                fix="write it like {max: 0.05} or {min: 1, max: 2}",
            )
        if self.min is not None and self.max is not None and self.min > self.max:
            raise _invalid(
                f"impossible constraint: min {self.min:g} > max {self.max:g}",
                fix="swap the bounds or widen the range",
            )
        return self

    @property
    def lower(self) -> float:
        """The lower bound, -inf when absent."""
        return -np.inf if self.min is None else float(self.min)

    @property
    def upper(self) -> float:
        """The upper bound, +inf when absent."""
        return np.inf if self.max is None else float(self.max)

    def satisfied(self, values: ArrayLike) -> np.ndarray:
        """Which values meet the bound (NaN never does).

        Parameters
        ----------
        values : array_like
            Metric values, in the metric's unit.

        Returns
        -------
        ndarray of bool
            ``lower <= values <= upper``, same shape as ``values``.
        """
        v = np.asarray(values, dtype=float)
        return (v >= self.lower) & (v <= self.upper)

    def describe(self, metric: str) -> str:
        """``"0 <= pi_nm2 <= 0.05"``, ``"cost_usd <= 300"``."""
        if self.min is not None and self.max is not None:
            return f"{self.min:g} <= {metric} <= {self.max:g}"
        if self.max is not None:
            return f"{metric} <= {self.max:g}"
        return f"{metric} >= {self.min:g}"


class SearchConfig(StrictModel):
    """The ``search`` mapping.

    Parameters
    ----------
    method : {"exhaustive", "optuna"}
        Every design of the space (default), or an optuna study.
    trials : int, optional
        Designs optuna evaluates (1 to 1e7; required for ``optuna``).
    seed : int, optional
        Sampler seed (0 to 2**32 - 1; default 1; ``optuna`` only).
    sampler : {"nsga2", "tpe", "random"}, optional
        Optuna sampler (default ``nsga2``; ``optuna`` only).
    """

    method: Literal["exhaustive", "optuna"] = "exhaustive"
    trials: Annotated[PositiveInt, Field(le=MAX_TRIALS)] | None = None
    seed: Annotated[NonNegativeInt, Field(le=MAX_SEED)] | None = None
    sampler: Literal["nsga2", "tpe", "random"] | None = None

    @model_validator(mode="before")
    @classmethod
    def _per_method(cls, data: Any) -> Any:
        if not isinstance(data, Mapping) or _unknown_keys(cls, data):
            return data
        data = dict(data)
        method = data.get("method", "exhaustive")
        if method == "exhaustive":
            for key in ("trials", "seed", "sampler"):
                if key in data:
                    raise _invalid(
                        f"{key} applies only to method: optuna",
                        (key,),
                        f"remove {key}, or use method: optuna",
                    )
        elif method == "optuna":
            if data.get("trials") is None:
                raise _invalid(
                    "missing required key 'trials' (method: optuna)",
                    fix="give the number of designs to evaluate, e.g. trials: 2000",
                )
            if data.get("seed") is None:
                data["seed"] = 1
            if data.get("sampler") is None:
                data["sampler"] = "nsga2"
        return data


class ExecutorConfig(StrictModel):
    """The ``executor`` mapping: where designs are evaluated.

    Parameters
    ----------
    kind : {"local", "dask"}
        Worker processes on this machine, or a dask.distributed cluster.
    workers : int, optional
        Local worker processes (1 to 1024; ``local`` only; None: the evaluator's default).
    scheduler : str, optional
        Dask scheduler address ``tcp://host:port`` (required for ``dask``).
    """

    kind: Literal["local", "dask"]
    workers: Annotated[PositiveInt, Field(le=MAX_WORKERS)] | None = None
    scheduler: str | None = None

    @model_validator(mode="before")
    @classmethod
    def _per_kind(cls, data: Any) -> Any:
        if not isinstance(data, Mapping) or _unknown_keys(cls, data):
            return data
        kind = data.get("kind")
        if kind == "local" and "scheduler" in data:
            raise _invalid(
                "scheduler applies only to kind: dask",
                ("scheduler",),
                "remove scheduler, or use kind: dask",
            )
        if kind == "dask":
            if "workers" in data:
                raise _invalid(
                    "workers applies only to kind: local (the dask cluster has its own workers)",
                    ("workers",),
                    "remove workers",
                )
            if data.get("scheduler") is None:
                raise _invalid(
                    "missing required key 'scheduler' (kind: dask)",
                    fix="give the scheduler address, e.g. scheduler: tcp://10.0.0.5:8786",
                )
        return data

    @field_validator("scheduler")
    @classmethod
    def _address(cls, value: str | None) -> str | None:
        if value is None:
            return value
        if not is_scheduler_address(value):
            raise _invalid(
                f"must be a scheduler address tcp://host:port, got {excerpt(value)}",
                fix="write it like tcp://10.0.0.5:8786",
            )
        return value


class StudyConfig(StrictModel):
    """The validated content of a study file (paths not yet resolved).

    See ``docs/study.md`` for every key.  Build with :func:`validate_study_config`
    (one-line :class:`StudyError` messages) or :func:`load_study` (also resolves
    and loads the files).
    """

    name: Annotated[str, Field(min_length=1)]
    problems: tuple[ProblemEntry, ...]
    catalogs: tuple[PathText, ...]
    design_space: DesignSpaceConfig = Field(default_factory=DesignSpaceConfig)
    allocation: AllocationConfig
    objectives: tuple[str, ...]
    constraints: dict[str, Bound] = Field(default_factory=dict)
    search: SearchConfig = Field(default_factory=SearchConfig)
    output: PathText | None = None
    executor: ExecutorConfig | None = None

    @field_validator("name")
    @classmethod
    def _folder_name(cls, value: str) -> str:
        if not _NAME.fullmatch(value):
            raise _invalid(
                f"must be a plain name of 1 to {MAX_NAME_CHARS} letters, digits, '.', "
                f"'_' or '-', starting with a letter or digit (it names the output "
                f"folder out/<name>), got {excerpt(value)}",
                fix="e.g. name: thesis-48kph",
            )
        return value

    @field_validator("problems", mode="before")
    @classmethod
    def _problem_list(cls, value: Any) -> Any:
        return _as_list(value, "trace file or glob", "problems: [../problems/thesis/*.csv]")

    @field_validator("catalogs", mode="before")
    @classmethod
    def _catalog_list(cls, value: Any) -> Any:
        items = _as_list(value, "catalogue file or glob", "catalogs: [../catalogs/thesis.yaml]")
        for index, item in enumerate(items):
            if not isinstance(item, str):
                raise _invalid(
                    f"must be a catalogue path or glob, got {excerpt(item)}",
                    (index,),
                    "write it like ../catalogs/thesis.yaml",
                )
        return items

    @field_validator("objectives", mode="before")
    @classmethod
    def _objectives(cls, value: Any) -> Any:
        items = _as_list(value, "metric name", "objectives: [cost_usd, mass_kg, energy_j, pi_nm2]")
        for index, item in enumerate(items):
            if not isinstance(item, str):
                raise _invalid(
                    f"must be a metric name, got {excerpt(item)}", (index,), _metric_fix("")
                )
            name = item.strip()
            if name not in METRIC_NAMES:
                raise _invalid(f"unknown metric {excerpt(item)}", (index,), _metric_fix(name))
            if name in [str(i).strip() for i in items[:index]]:
                raise _invalid(
                    f"objective {name!r} is listed twice", (index,), "list each objective once"
                )
        return [str(i).strip() for i in items]

    @field_validator("constraints", mode="before")
    @classmethod
    def _constraints(cls, value: Any) -> Any:
        if value is None:
            return {}
        if not isinstance(value, Mapping):
            raise _invalid(
                f"must be a mapping of metric names to bounds, got {excerpt(value)}",
                fix="write it like {pi_nm2: {max: 0.05}, cost_usd: {max: 300}}",
            )
        out: dict[Any, Any] = {}
        for metric, spec in value.items():
            if not isinstance(metric, str) or metric.strip() not in METRIC_NAMES:
                raise _invalid(
                    f"unknown metric {excerpt(metric)}", (metric,), _metric_fix(str(metric))
                )
            metric = metric.strip()
            if isinstance(spec, Mapping):
                unit = _METRIC_UNITS.get(metric.rsplit("_", 1)[-1])
                spec = {
                    key: (
                        _number_or_quantity(val, unit, (metric, key))
                        if key in ("min", "max")
                        else val
                    )
                    for key, val in spec.items()
                }
            else:
                raise _invalid(
                    f"must be a bound {{max: x}}, {{min: x}} or {{min: a, max: b}}, "
                    f"got {excerpt(spec)}",
                    (metric,),
                    f"write it like {metric}: {{max: 1}}",
                )
            out[metric] = spec
        return out


def _submodel(annotation: Any) -> type[BaseModel] | None:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in get_args(annotation):
        found = _submodel(arg)
        if found is not None:
            return found
    return None


def _keys_at(loc: Sequence[Any]) -> list[str]:
    """The keys allowed in the mapping at ``loc`` of a study file."""
    cls: type[BaseModel] = StudyConfig
    for part in loc:
        if isinstance(part, str) and part in cls.model_fields:
            sub = _submodel(cls.model_fields[part].annotation)
            if sub is None:
                return []
            cls = sub
    return list(cls.model_fields)


_MAPPING_EXAMPLES = {
    "design_space": "{springs: all, brakes: all, motors: all}",
    "allocation": "{strategy: optimal, pi_max_nm2: 1.0e-3}",
    "search": "{method: exhaustive}",
    "executor": "{kind: local, workers: 4}",
}


def _study_error(exc: ValidationError, shown: str) -> StudyError:
    """The first problem of a validation error as a located :class:`StudyError`."""
    err = reported_error(exc)
    loc = tuple(err.get("loc", ()))
    etype = err.get("type", "")
    ctx = err.get("ctx") or {}
    if etype == "extra_forbidden":
        parent, key = loc[:-1], str(loc[-1])
        section = f"keys of {_loc_text(parent)}" if parent else "top-level keys of a study"
        return StudyError(
            f"unknown key {excerpt(key)}",
            _where(shown, parent),
            did_you_mean(key, _keys_at(parent), section),
        )
    if etype == "missing":
        parent, key = loc[:-1], str(loc[-1])
        fix = {
            "name": "name the study, e.g. name: thesis-48kph",
            "problems": "list the trace files, e.g. problems: [../problems/thesis/*.csv]",
            "catalogs": "list the catalogues, e.g. catalogs: [../catalogs/thesis.yaml]",
            "allocation": "e.g. allocation: {strategy: optimal, pi_max_nm2: 1.0e-3}",
            "strategy": "give strategy: heuristic or strategy: optimal",
            "objectives": "e.g. objectives: [cost_usd, mass_kg, energy_j, pi_nm2]",
            "kind": "give kind: local or kind: dask",
            "path": "give the trace file or glob as path: ...",
        }.get(key)
        return StudyError(f"missing required key {excerpt(key)}", _where(shown, parent), fix)
    if etype == _ERR:
        return StudyError(
            str(ctx.get("what")),
            _where(shown, loc + tuple(ctx.get("sub", ()))),
            ctx.get("fix") or None,
        )
    if etype in ("model_type", "model_attributes_type", "dict_type"):
        example = _MAPPING_EXAMPLES.get(str(loc[0]) if loc else "")
        return StudyError(
            not_a_mapping(err.get("input")),
            _where(shown, loc),
            f"write it like {example}" if example else None,
        )
    if etype in ("tuple_type", "list_type"):
        return StudyError(f"must be a list, got {excerpt(err.get('input'))}", _where(shown, loc))
    return StudyError(describe_error(err, prefix=loc), _where(shown, loc))


def validate_study_config(data: Any, source: str = "<study>") -> StudyConfig:
    """Validate the parsed content of a study file.

    Parameters
    ----------
    data : object
        The mapping read from the YAML file.
    source : str
        The file's name as shown in messages.

    Returns
    -------
    StudyConfig
        The validated, defaulted configuration (paths unresolved).

    Raises
    ------
    StudyError
        For the first broken rule, located as ``"<source>: <key path>"``.
    """
    layout = (
        "a study is a mapping with name, problems, catalogs, allocation and objectives "
        "(see docs/study.md)"
    )
    if data is None:
        raise StudyError("the study file is empty", source, layout)
    if not isinstance(data, Mapping):
        raise StudyError(
            f"the top level must be a mapping of keys to values, got a {type(data).__name__}",
            source,
            layout,
        )
    for key in data:
        if not isinstance(key, str):
            raise StudyError(f"keys must be names, got {excerpt(key)}", source, layout)
    try:
        return StudyConfig.model_validate(dict(data))
    except ValidationError as exc:
        raise _study_error(exc, source) from None


# ---------------------------------------------------------------------- resolution
def _resolve_entry(text: str, base: Path, where: str, what: str) -> list[Path]:
    """Files a path or glob (relative to ``base``) names, sorted; at least one."""
    path = Path(text)
    full = Path(os.path.normpath(path if path.is_absolute() else base / path))
    if _GLOB_CHARS.intersection(text):
        found = sorted(
            {Path(m).resolve() for m in glob.glob(str(full), recursive=True) if Path(m).is_file()}
        )
        if not found:
            raise StudyError(
                f"{what} pattern {excerpt(text)} matches no file (looked for {full})",
                where,
                "check the pattern; paths are relative to the study file",
            )
        return found
    if not full.exists():
        raise StudyError(
            f"{what} file {excerpt(text)} not found (looked for {full})",
            where,
            "check the path; paths are relative to the study file",
        )
    if not full.is_file():
        raise StudyError(
            f"{what} path {excerpt(text)} is not a file (looked for {full})",
            where,
            "name a file, or a glob such as dir/*.csv",
        )
    return [full.resolve()]


def _resolve_problems(
    config: StudyConfig, base: Path, shown: str
) -> tuple[tuple[Path, ...], tuple[float, ...]]:
    weight_of: dict[Path, tuple[float, int]] = {}
    for index, entry in enumerate(config.problems):
        where = _where(shown, ("problems", index))
        for file in _resolve_entry(entry.path, base, where, "problem"):
            if file in weight_of and weight_of[file][0] != entry.weight:
                first_weight, first_index = weight_of[file]
                raise StudyError(
                    f"{file} is matched by problems[{first_index}] with weight "
                    f"{first_weight:g} and by problems[{index}] with weight "
                    f"{entry.weight:g}",
                    where,
                    "give each trace one weight: narrow one of the patterns",
                )
            weight_of.setdefault(file, (entry.weight, index))
    files = tuple(sorted(weight_of, key=str))
    return files, tuple(weight_of[f][0] for f in files)


def _resolve_catalogs(config: StudyConfig, base: Path, shown: str) -> tuple[Path, ...]:
    files: dict[Path, None] = {}
    for index, text in enumerate(config.catalogs):
        for file in _resolve_entry(text, base, _where(shown, ("catalogs", index)), "catalogue"):
            files.setdefault(file)
    return tuple(files)


def _listing(word: str, known: Sequence[str]) -> str:
    ordered = closest_first(word, known)
    shown = ", ".join(ordered[:_MAX_LISTED])
    if len(ordered) > _MAX_LISTED:
        shown += f", ... and {len(ordered) - _MAX_LISTED} more"
    return shown


def _resolve_kind(
    kind: str, selection: str | tuple[str, ...], catalog: Catalog, shown: str
) -> list[str]:
    table: Mapping[str, Any] = getattr(catalog, kind)
    if selection == "all":
        return list(table)
    if selection == "none":
        return []
    singular = _SINGULAR[kind]
    for index, cid in enumerate(selection):
        if cid in table:
            continue
        where = _where(shown, ("design_space", kind, index))
        files = ", ".join(catalog.files)
        if cid in catalog:
            other = catalog.get(cid).kind
            raise StudyError(
                f"{excerpt(cid)} is a {other}, not a {singular}",
                where,
                f"list it under design_space.{other}s"
                + (f"; known {kind}: {_listing(cid, list(table))}" if table else ""),
            )
        if not table:
            raise StudyError(
                f"unknown {singular} id {excerpt(cid)}",
                where,
                f"the catalogues ({files}) have no {kind}",
            )
        raise StudyError(
            f"unknown {singular} id {excerpt(cid)}",
            where,
            f"known {kind} in {files}: {_listing(cid, list(table))}",
        )
    return list(selection)


def _adhoc_springs(config: StudyConfig, catalog: Catalog, shown: str) -> list[Spring]:
    springs = []
    for index, rate in enumerate(config.design_space.spring_rates_nm_per_rad):
        sid = spring_id_for_rate(rate)
        if sid in catalog:
            raise StudyError(
                f"the ad-hoc spring id {sid!r} is already a catalogue id "
                f"({catalog.location_of(sid)})",
                _where(shown, ("design_space", "spring_rates_nm_per_rad", index)),
                "list that spring by its id under design_space.springs instead",
            )
        springs.append(
            Spring(
                id=sid,
                rate_nm_per_rad=rate,
                mass_kg=0.0,
                cost_usd=0.0,
                notes=f"from spring_rates_nm_per_rad in {shown}; mass and cost unknown (0)",
            )
        )
    return springs


def _empty_reason(kind: str, selection: str | tuple[str, ...], rates: int) -> str:
    if selection == "none":
        text = f"{kind}: none"
    elif selection == "all":
        text = f"{kind}: all, but the catalogues have no {kind}"
    else:
        text = f"{kind}: []"
    if kind == "springs" and rates == 0 and selection != "none":
        text += " and no spring_rates_nm_per_rad"
    return text


# ------------------------------------------------------------- impossible bounds
def _first_index(base: np.ndarray, values: np.ndarray, bound: float, strict: bool) -> np.ndarray:
    """Per ``base`` entry, the first j with ``base + values[j] >= bound`` (``> bound`` if strict).

    ``values`` is sorted ascending; floating-point sums are monotone in
    ``values``, so the searchsorted guess is corrected until it is exact.
    """
    n = len(values)
    j = np.searchsorted(values, bound - base, side="right" if strict else "left")
    if n == 0:
        return j

    def meets(idx: np.ndarray) -> np.ndarray:
        total = base + values[np.clip(idx, 0, n - 1)]
        return total > bound if strict else total >= bound

    while True:
        back = (j > 0) & meets(j - 1)
        if not back.any():
            break
        j = j - back
    while True:
        ahead = (j < n) & ~meets(j)
        if not ahead.any():
            break
        j = j + ahead
    return j


def _sum_extent(
    values: Sequence[np.ndarray], lo: float, hi: float
) -> tuple[bool, float | None, float | None]:
    """Over every non-empty design: does a sum lie in [lo, hi], and the nearest outside.

    Parameters
    ----------
    values : three ndarrays
        Per kind, the values of its options (springs, brakes, motors; the
        absent part is added here as 0).

    Returns
    -------
    (bool, float or None, float or None)
        Whether some design's total lies in [lo, hi], the largest total below
        ``lo`` and the smallest above ``hi`` (None where there is none).
    """
    s = np.concatenate([[0.0], values[0]])
    b = np.concatenate([[0.0], values[1]])
    m_all = np.unique(np.concatenate([[0.0], values[2]]))
    m_some = np.unique(values[2])
    found, below, above = False, -np.inf, np.inf
    step = max(1, 2**20 // max(len(b), 1))
    for start in range(0, len(s), step):
        sb = (s[start : start + step, None] + b[None, :]).ravel()
        groups = [(sb, m_all)]
        if start == 0:  # (no spring, no brake) must take a motor: the empty design is excluded
            groups = [(sb[1:], m_all), (sb[:1], m_some)]
        for base, m in groups:
            if base.size == 0 or m.size == 0:
                continue
            j_lo = _first_index(base, m, lo, strict=False)
            j_hi = _first_index(base, m, hi, strict=True)
            found = found or bool(np.any(j_hi > j_lo))
            has_below = j_lo > 0
            if has_below.any():
                below = max(below, float(np.max((base + m[np.maximum(j_lo - 1, 0)])[has_below])))
            has_above = j_hi < len(m)
            if has_above.any():
                above = min(
                    above, float(np.min((base + m[np.minimum(j_hi, len(m) - 1)])[has_above]))
                )
    return (found, below if np.isfinite(below) else None, above if np.isfinite(above) else None)


def _check_bounds(config: StudyConfig, parts: Sequence[Sequence[Any]], shown: str) -> None:
    """Reject constraints no design can meet, where that is known without evaluation."""
    for metric, bound in config.constraints.items():
        loc = ("constraints", metric)
        if bound.max is not None and bound.max < 0.0:
            raise StudyError(
                f"impossible constraint: {metric} is never negative, but max is {bound.max:g}",
                _where(shown, (*loc, "max")),
                "give a max >= 0 or remove the constraint",
            )
        if metric in _PCT_METRICS and bound.min is not None and bound.min > 100.0:
            raise StudyError(
                f"impossible constraint: {metric} is a share of at most 100 %, but "
                f"min is {bound.min:g}",
                _where(shown, (*loc, "min")),
                "give a min <= 100 or remove the constraint",
            )
        if metric not in _PART_METRICS:
            continue
        unit, low_word, high_word, adjective = (
            ("USD", "cheapest", "dearest", "cheaper")
            if metric == "cost_usd"
            else ("kg", "lightest", "heaviest", "lighter")
        )
        values = [np.array([getattr(p, metric) for p in kind], dtype=float) for kind in parts]
        found, below, above = _sum_extent(values, bound.lower, bound.upper)
        if found:
            continue
        if below is None:  # every design is above the max
            least = min((p for kind in parts for p in kind), key=lambda p: getattr(p, metric))
            value = getattr(least, metric)
            raise StudyError(
                f"impossible constraint: {metric} max {bound.max:g} is below the "
                f"{low_word} design, {value:g} {unit} ({least.id} alone)",
                _where(shown, (*loc, "max")),
                f"raise the max to at least {value:g} or add {adjective} parts",
            )
        if above is None:  # every design is below the min
            raise StudyError(
                f"impossible constraint: {metric} min {bound.min:g} is above the "
                f"{high_word} design, {below:g} {unit}",
                _where(shown, (*loc, "min")),
                f"lower the min to at most {below:g}",
            )
        raise StudyError(
            f"impossible constraint: no design has {bound.describe(metric)}; the "
            f"nearest designs have {below:g} and {above:g} {unit}",
            _where(shown, loc),
            "widen the range",
        )


# ---------------------------------------------------------------------- the study
@dataclass(frozen=True, eq=False)
class Study:
    """A loaded study: the validated file with its paths resolved and files loaded.

    Attributes
    ----------
    path : Path
        The study file, as given.
    config : StudyConfig
        The validated content (``config.allocation``, ``config.search``, ...).
    problem_paths : tuple of Path
        The trace files, absolute, sorted and de-duplicated.
    problem_weights : tuple of float
        The weight of each trace (same order; not normalised).
    traces : tuple of Trace
        The loaded traces (same order).
    catalog_paths : tuple of Path
        The catalogue files, absolute, in the order given, de-duplicated.
    catalog : Catalog
        Every part of the catalogues.
    spring_ids, brake_ids, motor_ids : tuple of str
        The design space's choices of each kind (the absent part not listed;
        it is always an option), in catalogue order for ``all``, else in the
        order listed.  ``spring_ids`` ends with the ad-hoc ``rate-<k>`` springs.
    springs, brakes, motors : tuple
        The parts of those ids (:class:`Spring`, :class:`MRBrake`, :class:`Motor`).
    output_dir : Path
        Where results go: ``output`` relative to the study file, else
        ``<study dir>/out/<name>``.
    """

    path: Path
    config: StudyConfig
    problem_paths: tuple[Path, ...]
    problem_weights: tuple[float, ...]
    traces: tuple[Trace, ...]
    catalog_paths: tuple[Path, ...]
    catalog: Catalog
    spring_ids: tuple[str, ...]
    brake_ids: tuple[str, ...]
    motor_ids: tuple[str, ...]
    springs: tuple[Spring, ...]
    brakes: tuple[MRBrake, ...]
    motors: tuple[Motor, ...]
    output_dir: Path

    @property
    def name(self) -> str:
        """The study's name."""
        return self.config.name

    @property
    def directory(self) -> Path:
        """The folder of the study file (absolute); relative paths start here."""
        return Path(os.path.abspath(self.path)).parent

    @property
    def objectives(self) -> tuple[str, ...]:
        """Metric names to minimise, in the order given."""
        return self.config.objectives

    @property
    def constraints(self) -> Mapping[str, Bound]:
        """Metric name -> :class:`Bound` (read-only)."""
        return MappingProxyType(self.config.constraints)

    @property
    def n_designs(self) -> int:
        """Number of designs in the space (every combination but the empty one)."""
        return (len(self.springs) + 1) * (len(self.brakes) + 1) * (len(self.motors) + 1) - 1

    def where(self, *key: str | int) -> str:
        """``"<study file>: <key path>"`` for messages, e.g. ``study.where("search", "trials")``."""
        return _where(str(self.path), key)

    def satisfies_constraints(self, table: Mapping[str, ArrayLike]) -> np.ndarray:
        """Which designs meet every constraint.

        Parameters
        ----------
        table : mapping of str to array_like, or pandas.DataFrame
            Metric name -> values of n designs (or a DataFrame with metric columns).

        Returns
        -------
        ndarray of bool, shape (n,)
            True where every constrained metric lies within its bounds (NaN fails).
        """
        mask: np.ndarray | None = None
        for metric, bound in self.config.constraints.items():
            ok = bound.satisfied(table[metric])
            mask = ok if mask is None else mask & ok
        if mask is not None:
            return np.asarray(mask, dtype=bool)
        if isinstance(table, Mapping):  # no constraints: as many rows as the columns have
            first = next(iter(table.values()), None)
            return np.ones(0 if first is None else len(np.asarray(first)), dtype=bool)
        return np.ones(len(table), dtype=bool)  # a DataFrame

    def __repr__(self) -> str:
        return (
            f"Study(name={self.name!r}, traces={len(self.traces)}, springs="
            f"{len(self.springs)}, brakes={len(self.brakes)}, motors={len(self.motors)}, "
            f"designs={self.n_designs})"
        )


def load_study(path: str | Path) -> Study:
    """Load, validate and resolve a study file (docs/study.md).

    Parameters
    ----------
    path : str or Path
        The study YAML file.  Paths and globs inside it are relative to its folder.

    Returns
    -------
    Study
        The configuration with its traces, catalogue and design space resolved.

    Raises
    ------
    StudyError
        For a missing or unreadable file, a YAML syntax error, and every broken
        rule of the schema, missing file, glob that matches nothing, unknown id,
        empty design space or impossible constraint; ``where`` is
        ``"<study file>: <key path>"``.
    TraceError, CatalogError
        For a trace or catalogue file that is itself invalid (named by its file).
    """
    path = Path(path)
    shown = str(path)
    try:
        data = load_yaml(path, "study file")
    except InputFileError as exc:
        raise StudyError(exc.what, exc.where, exc.fix) from None
    config = validate_study_config(data, shown)
    base = Path(os.path.abspath(path)).parent

    problem_paths, weights = _resolve_problems(config, base, shown)
    catalog_paths = _resolve_catalogs(config, base, shown)
    traces = tuple(load_trace(p) for p in problem_paths)
    catalog = load_catalogs(list(catalog_paths))

    space = config.design_space
    ids = {kind: _resolve_kind(kind, getattr(space, kind), catalog, shown) for kind in _KINDS}
    adhoc = _adhoc_springs(config, catalog, shown)
    springs = tuple([catalog.spring(i) for i in ids["springs"]] + adhoc)
    brakes = tuple(catalog.brake(i) for i in ids["brakes"])
    motors = tuple(catalog.motor(i) for i in ids["motors"])
    if not (springs or brakes or motors):
        reasons = "; ".join(_empty_reason(k, getattr(space, k), len(adhoc)) for k in _KINDS)
        raise StudyError(
            f"the design space has no design ({reasons})",
            _where(shown, ("design_space",)),
            "allow at least one spring, brake or motor, e.g. motors: all",
        )
    _check_bounds(config, (springs, brakes, motors), shown)

    if config.output is not None:
        out = Path(config.output)
        output_dir = out if out.is_absolute() else base / out
    else:
        output_dir = base / "out" / config.name
    return Study(
        path=path,
        config=config,
        problem_paths=problem_paths,
        problem_weights=weights,
        traces=traces,
        catalog_paths=catalog_paths,
        catalog=catalog,
        spring_ids=tuple(s.id for s in springs),
        brake_ids=tuple(b.id for b in brakes),
        motor_ids=tuple(m.id for m in motors),
        springs=springs,
        brakes=brakes,
        motors=motors,
        output_dir=Path(os.path.normpath(output_dir)),
    )
