"""Loading a study: the file validated, its paths resolved, its traces and catalogues read."""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike

from .._io import load_yaml
from .._suggest import did_you_mean
from .._validation import excerpt
from ..catalog import Catalog, load_catalogs
from ..components import Motor, MRBrake, Spring, Transmission
from ..errors import InputFileError
from ..reference import NO_REFERENCES, ReferenceDesign, ReferenceSet
from ..trace import Trace, load_trace
from .errors import StudyError, locate
from .feasibility import check_bounds
from .parts import resolve_parts
from .paths import resolve_catalogs, resolve_output, resolve_problems
from .schema import Bound, StudyConfig
from .validate import validate_study_config

__all__ = ["Study", "load_study"]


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
    transmission_ids, brake_transmission_ids : tuple of str
        The selected transmissions of motors and of brakes
        (``design_space.transmissions`` and ``brake_transmissions``), the
        built-in ``direct`` not listed (it is always an option).
    transmissions, brake_transmissions : tuple of Transmission
        The transmissions of those ids.  A motor is paired with each one that
        fits it (:meth:`~sbwopt.components.Transmission.fits`), a brake with each.
    output_dir : Path
        Where results go: ``output`` relative to the study file, else
        ``<study dir>/out/<name>``.
    envelope_excluded : tuple of (str, str)
        The motors and brakes ``design_space.envelope`` left out, with why.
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
    references: ReferenceSet = NO_REFERENCES
    transmissions: tuple[Transmission, ...] = ()
    brake_transmissions: tuple[Transmission, ...] = ()
    envelope_excluded: tuple[tuple[str, str], ...] = ()

    @property
    def transmission_ids(self) -> tuple[str, ...]:
        """Ids of the selected motor transmissions (``direct`` not listed)."""
        return tuple(t.id for t in self.transmissions)

    @property
    def brake_transmission_ids(self) -> tuple[str, ...]:
        """Ids of the selected brake transmissions (``direct`` not listed)."""
        return tuple(t.id for t in self.brake_transmissions)

    def motor_transmissions(self, motor: Motor) -> tuple[Transmission, ...]:
        """The selected transmissions that fit ``motor``, in selection order (``direct`` not
        listed)."""
        return tuple(t for t in self.transmissions if t.fits(motor.id))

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
        """Number of designs in the space (every combination but the empty one).

        A brake counts once per transmission option (``direct`` and each
        selected brake transmission), a motor once per transmission that fits it.
        """
        n_brake = len(self.brakes) * (1 + len(self.brake_transmissions))
        n_motor = sum(1 + len(self.motor_transmissions(m)) for m in self.motors)
        return (len(self.springs) + 1) * (n_brake + 1) * (n_motor + 1) - 1

    def where(self, *key: str | int) -> str:
        """``"<study file>: <key path>"`` for messages, e.g. ``study.where("search", "trials")``."""
        return locate(str(self.path), key)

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

    problem_paths, weights = resolve_problems(config, base, shown)
    catalog_paths = resolve_catalogs(config, base, shown)
    traces = tuple(load_trace(p) for p in problem_paths)
    catalog = load_catalogs(list(catalog_paths))

    parts = resolve_parts(config, catalog, shown)
    springs, brakes, motors = parts.springs, parts.brakes, parts.motors
    check_bounds(config, parts.options(), shown)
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
        output_dir=resolve_output(config, base),
        references=resolve_references(config, catalog, shown),
        transmissions=parts.transmissions,
        brake_transmissions=parts.brake_transmissions,
        envelope_excluded=parts.envelope_excluded,
    )


def resolve_references(config: StudyConfig, catalog: Catalog, shown: str) -> ReferenceSet:
    """The study's reference designs (``references``), their part ids checked.

    ``thesis`` is the thesis's seven designs, placed where the design space
    holds their parts; a listed design's ids must be in the catalogues.
    """
    refs = config.references
    if refs.named == "none":
        return NO_REFERENCES
    if refs.named == "thesis":
        from ..thesis.designs import THESIS_REFERENCES

        return THESIS_REFERENCES
    out = []
    kinds = {
        "spring": list(catalog.springs),
        "brake": list(catalog.brakes),
        "motor": list(catalog.motors),
    }
    for k, d in enumerate(refs.designs):
        for kind, known in kinds.items():
            pid = getattr(d, kind)
            if pid is not None and pid not in known:
                raise StudyError(
                    f"{kind} {excerpt(pid)} is in no catalogue of the study",
                    locate(shown, ("references", "designs", k, kind)),
                    did_you_mean(pid, known, f"{kind} ids"),
                )
        out.append(ReferenceDesign(d.label, d.short, d.spring, d.brake, d.motor))
    return ReferenceSet(title=refs.title, designs=tuple(out))
