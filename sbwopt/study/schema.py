"""The schema of a study file (docs/study.md): one pydantic model per mapping.

:class:`StudyConfig` is the whole file; :class:`ProblemEntry`,
:class:`DesignSpaceConfig`, :class:`AllocationConfig`, :class:`Bound`,
:class:`SearchConfig` and :class:`ExecutorConfig` its mappings.  Unknown keys
are errors; a rule the schema adds to pydantic's raises
:func:`~sbwopt.study.errors.invalid`, which
:func:`~sbwopt.study.validate.validate_study_config` turns into a located
:class:`~sbwopt.study.errors.StudyError`.  Numbers may be quantity strings
where the key names a unit (``spring_rates_nm_per_rad``, constraint bounds);
costs and counts take plain numbers.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Annotated, Any, Literal

import numpy as np
from numpy.typing import ArrayLike
from pydantic import (
    BaseModel,
    BeforeValidator,
    Field,
    StrictBool,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from .. import _validation
from .._suggest import close_matches, quote_list
from .._validation import StrictModel, excerpt, is_scheduler_address
from ..allocation import DEFAULT_PI_MAX_NM2, MAX_HANDWHEEL_INERTIA_KG_M2
from ..components import Spring
from ..errors import InputFileError
from ..metrics import METRIC_NAMES
from ..units import QuantitySyntaxError, read_quantity, unit_of_key
from .errors import invalid

__all__ = [
    "StudyConfig",
    "ProblemEntry",
    "DesignSpaceConfig",
    "EnvelopeConfig",
    "AllocationConfig",
    "Bound",
    "SearchConfig",
    "ExecutorConfig",
    "spring_id_for_rate",
    "DEFAULT_OBJECTIVES",
    "SAMPLERS",
    "KINDS",
    "TRANSMISSION_KEYS",
    "SINGULAR",
]

#: the objectives of the thesis study (docs/study.md), for examples and templates
DEFAULT_OBJECTIVES: tuple[str, ...] = ("cost_usd", "mass_kg", "energy_j", "pi_nm2")
#: optuna samplers a study may name
SAMPLERS: tuple[str, ...] = ("nsga2", "tpe", "random")
#: the part kinds of a design space, in design order
KINDS = ("springs", "brakes", "motors")
#: the design space's transmission selections: between the motor, and the brake, and the
#: handwheel (the built-in ``direct`` is always an option of each)
TRANSMISSION_KEYS = ("transmissions", "brake_transmissions")
#: selection key -> the word for one part
SINGULAR = {
    "springs": "spring",
    "brakes": "brake",
    "motors": "motor",
    "transmissions": "transmission",
    "brake_transmissions": "transmission",
}


# ---------------------------------------------------------------------- helpers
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
        raise invalid(f"is empty: give at least one {what}", fix=f"write it like {example}")
    if not isinstance(value, list | tuple):
        raise invalid(
            f"must be a list of {what}s, got {excerpt(value)}", fix=f"write it like {example}"
        )
    if not value:
        raise invalid(
            f"is an empty list: give at least one {what}", fix=f"write it like {example}"
        )
    return list(value)


def _number_or_quantity(value: Any, unit: str | None, sub: tuple[Any, ...]) -> Any:
    """A float from a number, a numeric string or (with a unit) a quantity string.

    The reading is :func:`sbwopt.units.read_quantity`'s; ``unit=None`` takes
    plain numbers only.
    """
    if isinstance(value, bool):
        raise invalid(f"must be a number, got {excerpt(value)}", sub)
    try:
        number = read_quantity(value, unit)
    except QuantitySyntaxError:
        raise invalid(
            f"must be a number or a quantity string in {unit}, got {excerpt(value)}",
            sub,
            f"write a number, or e.g. '1.5 {unit}'",
        ) from None
    except InputFileError as exc:
        raise invalid(exc.what, sub, exc.fix) from None
    if isinstance(number, str):  # neither a number nor, without a unit, a quantity
        raise invalid(f"must be a number, got {excerpt(value)}", sub)
    return number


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
#: largest PI budget, (N·m)² (a PI is a mean square of torques of at most 1e4 N·m)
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
            raise invalid(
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
        raise invalid(
            f"a problem must be a path or glob, or a mapping {{path, weight}}, got "
            f"{excerpt(data)}",
            fix="write it like ../problems/run*.csv or {path: ../problems/run1.csv, weight: 2}",
        )


#: smallest and largest envelope limit, mm (the catalogue fields' range)
ENVELOPE_RANGE_MM = (0.1, 1e4)


class EnvelopeConfig(StrictModel):
    """The ``design_space.envelope`` mapping: the space the actuator's parts must fit.

    A motor or brake whose catalogue ``diameter_mm`` exceeds ``max_diameter_mm``,
    or whose ``length_mm`` exceeds ``max_length_mm``, is left out of the design
    space (each part on its own: the limits are per part, as a steering column
    fixes the bore each part sits in).  A part without the dimension a limit
    needs is kept or dropped as ``unknown`` says; with neither given and such a
    part selected, the study is refused, so a missing datasheet number is never
    a silent pass.

    Parameters
    ----------
    max_diameter_mm, max_length_mm : float, optional
        Limits, mm (0.1 to 1e4; numbers or quantity strings such as "4 in").
    unknown : {"keep", "drop"}, optional
        What to do with a part that lacks a limited dimension.
    """

    max_diameter_mm: float | None = None
    max_length_mm: float | None = None
    unknown: Literal["keep", "drop"] | None = None

    @field_validator("max_diameter_mm", "max_length_mm", mode="before")
    @classmethod
    def _limit(cls, value: Any) -> Any:
        if value is None:
            return None
        number = _number_or_quantity(value, "mm", ())
        lo, hi = ENVELOPE_RANGE_MM
        if not isinstance(number, float) or not np.isfinite(number) or not lo <= number <= hi:
            raise invalid(
                f"must be a length within {lo:g}..{hi:g} mm, got {excerpt(value)}",
                fix="give a number in mm or a quantity string such as '4 in'",
            )
        return number

    @model_validator(mode="after")
    def _some_limit(self) -> EnvelopeConfig:
        if self.max_diameter_mm is None and self.max_length_mm is None:
            raise invalid(
                "an envelope needs max_diameter_mm, max_length_mm or both",
                fix="give a limit, e.g. max_diameter_mm: 100, or remove envelope",
            )
        return self


class DesignSpaceConfig(StrictModel):
    """The ``design_space`` mapping: which parts of the catalogues may be chosen.

    Each of ``springs``, ``brakes`` and ``motors`` is ``"all"`` (every part of
    that kind in the catalogues, in catalogue order), ``"none"`` (never that
    part) or a list of ids.  The absent part is always an option as well.
    ``spring_rates_nm_per_rad`` adds ad-hoc springs of the given rates (N·m/rad,
    or quantity strings), with ids ``rate-<k>``, mass 0 and cost 0.

    ``envelope`` (:class:`EnvelopeConfig`, optional) keeps only the motors and
    brakes whose catalogue dimensions fit.

    ``transmissions`` selects the transmissions a motor may drive the handwheel
    through, in the same way (default ``all``), and ``brake_transmissions`` those
    of a brake (default ``none``).  The built-in ``direct`` (no transmission) is
    always an option, so ``none`` means direct drives only; a motor is paired
    with every selected transmission that fits it (a transmission's ``motors``
    list), a brake with every selected one.
    """

    springs: Selection = "all"
    brakes: Selection = "all"
    motors: Selection = "all"
    transmissions: Selection = "all"
    brake_transmissions: Selection = "none"
    spring_rates_nm_per_rad: tuple[float, ...] = ()
    envelope: EnvelopeConfig | None = None

    @field_validator(
        "springs", "brakes", "motors", "transmissions", "brake_transmissions", mode="before"
    )
    @classmethod
    def _selection(cls, value: Any, info: Any) -> Any:
        kind = info.field_name
        example = f"{kind}: all, {kind}: none or {kind}: [ID1, ID2]"
        if isinstance(value, str):
            text = value.strip().lower()
            if text in ("all", "none"):
                return text
            raise invalid(
                f"must be all, none or a list of {SINGULAR[kind]} ids, got {excerpt(value)}",
                fix=f"write it like {example}",
            )
        if not isinstance(value, list | tuple):
            raise invalid(
                f"must be all, none or a list of {SINGULAR[kind]} ids, got {excerpt(value)}",
                fix=f"write it like {example}",
            )
        ids: list[str] = []
        for index, item in enumerate(value):
            if isinstance(item, int) and not isinstance(item, bool):
                item = str(item)
            if not isinstance(item, str) or not item.strip():
                raise invalid(
                    f"must be a {SINGULAR[kind]} id, got {excerpt(item)}",
                    (index,),
                    f"write each id as it appears in the catalogue, e.g. {kind}: [ID1, ID2]",
                )
            item = item.strip()
            if item in ids:
                raise invalid(
                    f"{SINGULAR[kind]} id {excerpt(item)} is listed twice",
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
            raise invalid(
                f"must be a list of spring rates, got {excerpt(value)}",
                fix="write it like [5.84, '0.1 N*m/deg']",
            )
        rates: list[float] = []
        for index, item in enumerate(value):
            rate = _number_or_quantity(item, "N*m/rad", (index,))
            if not isinstance(rate, float) or not np.isfinite(rate) or rate <= 0.0:
                raise invalid(
                    f"must be a spring rate > 0 N·m/rad, got {excerpt(item)}",
                    (index,),
                    "give a number in N·m/rad or a quantity string such as '0.102 N*m/deg'",
                )
            lo, hi = Spring.field_ranges["rate_nm_per_rad"]
            if not lo <= rate <= hi:
                raise invalid(
                    f"must be a spring rate within {lo:g}..{hi:g} N·m/rad, got {excerpt(item)}",
                    (index,),
                    "check the value and its unit",
                )
            if spring_id_for_rate(rate) in (spring_id_for_rate(r) for r in rates):
                raise invalid(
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
        PI budget of ``optimal``, (N·m)² (0 to 1e8; default 1e-3, as ``sbwopt
        allocate``).  Not allowed with ``heuristic``.
    method : {"auto", "fast", "casadi"}, optional
        Solver path of ``optimal`` (default ``auto``).  Not allowed with ``heuristic``.
    minimise : {"energy_j", "supply_energy_j"}, optional
        What ``optimal`` minimises (default ``energy_j``, the copper energy):
        ``supply_energy_j`` is what the drives draw from the supply
        (docs/drivetrain.md), solved as one convex program per design and
        problem.  Not allowed with ``heuristic``.
    brake_lag : bool
        Whether a brake with a ``response_time_s`` lags its current
        (docs/brake-lag.md), with either strategy (default false).
    handwheel_inertia_kg_m2 : float
        Inertia J_hw of the SBW handwheel's own rim, kg·m² (0 to 1, default
        0): the rim the driver holds supplies J_hw·α, so every design's parts
        render τ_req − J_hw·α, and ``pi_nm2`` compares τ_sbw + J_hw·α with
        τ_req (docs/drivetrain.md).
    """

    strategy: Literal["heuristic", "optimal"]
    pi_max_nm2: Annotated[NonNegativeFloat, Field(le=MAX_PI_NM2)] | None = None
    method: Literal["auto", "fast", "casadi"] | None = None
    minimise: Literal["energy_j", "supply_energy_j"] | None = None
    brake_lag: StrictBool = False
    handwheel_inertia_kg_m2: Annotated[NonNegativeFloat, Field(le=MAX_HANDWHEEL_INERTIA_KG_M2)] = (
        0.0
    )

    @model_validator(mode="before")
    @classmethod
    def _per_strategy(cls, data: Any) -> Any:
        if not isinstance(data, Mapping) or _unknown_keys(cls, data):
            return data
        data = dict(data)
        strategy = data.get("strategy")
        if strategy == "heuristic":
            for key in ("pi_max_nm2", "method", "minimise"):
                if key in data:
                    raise invalid(
                        f"{key} applies only to strategy: optimal",
                        (key,),
                        f"remove {key}, or use strategy: optimal",
                    )
        elif strategy == "optimal":
            if data.get("pi_max_nm2") is None:
                data["pi_max_nm2"] = DEFAULT_PI_MAX_NM2
            if data.get("method") is None:
                data["method"] = "auto"
            if data.get("minimise") is None:
                data["minimise"] = "energy_j"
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
            raise invalid(
                "a constraint needs min, max or both",
                fix="write it like {max: 0.05} or {min: 1, max: 2}",
            )
        if self.min is not None and self.max is not None and self.min > self.max:
            raise invalid(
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
    ruled_out : {"evaluate", "skip"}
        What the exhaustive search does with the designs the pre-flight bound
        proves cannot meet the ``pi_nm2`` constraint: evaluate them anyway
        (default; their rows carry every metric) or skip them (their rows say
        ``ruled_out`` and carry no metric).  Either way none of them is feasible.
    """

    method: Literal["exhaustive", "optuna"] = "exhaustive"
    ruled_out: Literal["evaluate", "skip"] = "evaluate"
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
                    raise invalid(
                        f"{key} applies only to method: optuna",
                        (key,),
                        f"remove {key}, or use method: optuna",
                    )
        elif method == "optuna":
            if data.get("ruled_out", "evaluate") != "evaluate":
                raise invalid(
                    "ruled_out: skip applies only to method: exhaustive",
                    ("ruled_out",),
                    "remove ruled_out (optuna's sampler learns to avoid infeasible designs)",
                )
            if data.get("trials") is None:
                raise invalid(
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
            raise invalid(
                "scheduler applies only to kind: dask",
                ("scheduler",),
                "remove scheduler, or use kind: dask",
            )
        if kind == "dask":
            if "workers" in data:
                raise invalid(
                    "workers applies only to kind: local (the dask cluster has its own workers)",
                    ("workers",),
                    "remove workers",
                )
            if data.get("scheduler") is None:
                raise invalid(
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
            raise invalid(
                f"must be a scheduler address tcp://host:port, got {excerpt(value)}",
                fix="write it like tcp://10.0.0.5:8786",
            )
        return value


#: named reference sets a study can ask for by name (``references: thesis``)
NAMED_REFERENCES = ("thesis", "none")
#: most reference designs a study may list
MAX_REFERENCES = 100
ShortText = Annotated[str, Field(min_length=1, max_length=24)]
LabelText = Annotated[str, Field(min_length=1, max_length=200)]


class ReferenceEntry(StrictModel):
    """One listed reference design: its names and its part ids (each optional, not all absent).

    Parameters
    ----------
    short : str
        Short label for plots and tables (1 to 24 characters, e.g. ``P1``).
    label : str
        Long name (1 to 200 characters, e.g. ``Production actuator 2025``).
    spring, brake, motor : str, optional
        Catalogue ids of its parts.
    """

    short: ShortText
    label: LabelText
    spring: str | None = None
    brake: str | None = None
    motor: str | None = None

    @model_validator(mode="after")
    def _some_part(self) -> ReferenceEntry:
        if self.spring is None and self.brake is None and self.motor is None:
            raise invalid(
                "a reference design needs at least one of spring, brake, motor",
                fix="give its part ids, e.g. {short: P, label: Production, spring: K1, motor: M1}",
            )
        return self


class ReferencesConfig(StrictModel):
    """The ``references`` key: a title and the designs to place against the front.

    ``references: thesis`` stands for the thesis's seven designs (Tables 8–10)
    and ``references: none`` for no reference designs (the default); a list is
    the designs with the title "Reference designs".  ``named`` holds the name
    of a named set (None for listed designs).
    """

    named: Literal["thesis", "none"] | None = None
    title: LabelText = "Reference designs"
    designs: Annotated[tuple[ReferenceEntry, ...], Field(max_length=MAX_REFERENCES)] = ()

    @model_validator(mode="before")
    @classmethod
    def _shorthand(cls, data: Any) -> Any:
        if isinstance(data, str):
            if data not in NAMED_REFERENCES:
                raise invalid(
                    f"must be {quote_list(NAMED_REFERENCES)} or a list of designs, "
                    f"got {excerpt(data)}",
                    fix="e.g. references: thesis, or references: [{short: P, label: "
                    "Production, motor: M1}]",
                )
            return {"named": data}
        if isinstance(data, list | tuple):
            return {"designs": data}
        return data

    @model_validator(mode="after")
    def _distinct(self) -> ReferencesConfig:
        seen: set[str] = set()
        for k, d in enumerate(self.designs):
            if d.short in seen:
                raise invalid(
                    f"short label {excerpt(d.short)} is used twice",
                    ("designs", k, "short"),
                    "give each reference design its own short label",
                )
            seen.add(d.short)
        return self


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
    references: ReferencesConfig = Field(default_factory=lambda: ReferencesConfig(named="none"))

    @field_validator("name")
    @classmethod
    def _folder_name(cls, value: str) -> str:
        if not _NAME.fullmatch(value):
            raise invalid(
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
                raise invalid(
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
                raise invalid(
                    f"must be a metric name, got {excerpt(item)}", (index,), _metric_fix("")
                )
            name = item.strip()
            if name not in METRIC_NAMES:
                raise invalid(f"unknown metric {excerpt(item)}", (index,), _metric_fix(name))
            if name in [str(i).strip() for i in items[:index]]:
                raise invalid(
                    f"objective {name!r} is listed twice", (index,), "list each objective once"
                )
        return [str(i).strip() for i in items]

    @field_validator("constraints", mode="before")
    @classmethod
    def _constraints(cls, value: Any) -> Any:
        if value is None:
            return {}
        if not isinstance(value, Mapping):
            raise invalid(
                f"must be a mapping of metric names to bounds, got {excerpt(value)}",
                fix="write it like {pi_nm2: {max: 0.05}, cost_usd: {max: 300}}",
            )
        out: dict[Any, Any] = {}
        for metric, spec in value.items():
            if not isinstance(metric, str) or metric.strip() not in METRIC_NAMES:
                raise invalid(
                    f"unknown metric {excerpt(metric)}", (metric,), _metric_fix(str(metric))
                )
            metric = metric.strip()
            if isinstance(spec, Mapping):
                unit = None if metric.endswith("_usd") else unit_of_key(metric)
                spec = {
                    key: (
                        _number_or_quantity(val, unit, (metric, key))
                        if key in ("min", "max")
                        else val
                    )
                    for key, val in spec.items()
                }
            else:
                raise invalid(
                    f"must be a bound {{max: x}}, {{min: x}} or {{min: a, max: b}}, "
                    f"got {excerpt(spec)}",
                    (metric,),
                    f"write it like {metric}: {{max: 1}}",
                )
            out[metric] = spec
        return out
