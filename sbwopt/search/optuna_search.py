"""Catalogue search with optuna, for design spaces too large to enumerate.

Each trial picks one option per kind (spring, brake, motor; 0 = absent) as
three categorical parameters, so the samplers learn what each part does; the
design is evaluated like any other (:func:`evaluate_group`) and its row is kept
with the trial.  Designs that break a rating or a study constraint are told to
the samplers as infeasible (``constraints_func``); the empty design is
infeasible too.  Trials live in an SQLite file in the output folder, so a
study started again continues from its finished trials and never evaluates
one twice (a design drawn again is taken from the stored rows, each checked like a
journal row before it is trusted).  The samplers
do not store their random state: after a restart the remaining trials are
drawn from the sampler re-seeded, so an interrupted optuna search need not end
with the same trials as an uninterrupted one (the exhaustive search does).
"""

from __future__ import annotations

import math
import warnings
from typing import Any

from ..errors import InputFileError
from .evaluate import AllocationSpec, evaluate_group
from .journal import row_problem

__all__ = ["run_optuna", "make_sampler"]


def _trial_constraints() -> bool:
    """Whether this optuna records constraints on the trial (``Trial.set_constraint``, 5.0+)."""
    import optuna

    return hasattr(optuna.trial.Trial, "set_constraint")


def make_sampler(name: str, seed: int):
    """The optuna sampler of a study's ``search.sampler`` (``nsga2``, ``tpe``, ``random``).

    Feasibility reaches the samplers through ``Trial.set_constraint`` where
    optuna has it; older optuna gets a ``constraints_func`` instead.
    """
    import optuna

    def constraints(trial) -> tuple[float]:
        return (float(trial.user_attrs.get("violation", 1.0)),)

    if _trial_constraints():
        if name == "nsga2":
            return optuna.samplers.NSGAIISampler(seed=seed)
        if name == "tpe":
            return optuna.samplers.TPESampler(seed=seed, multivariate=True)
        return optuna.samplers.RandomSampler(seed=seed)
    if name == "nsga2":
        return optuna.samplers.NSGAIISampler(seed=seed, constraints_func=constraints)
    if name == "tpe":
        return optuna.samplers.TPESampler(
            seed=seed, constraints_func=constraints, multivariate=True
        )
    return optuna.samplers.RandomSampler(seed=seed)


def run_optuna(
    study, space, spec: AllocationSpec, out_dir, key: str, progress=None
) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Run (or continue) the optuna search of a study.

    Parameters
    ----------
    study : Study
        The loaded study (``search.method == "optuna"``).
    space : DesignSpace
        Its design space.
    spec : AllocationSpec
        The allocation strategy.
    out_dir : Path
        Output folder; the trials go to ``optuna.db`` there.
    key : str
        The study's fingerprint: trials of another study are not reused.
    progress : Progress, optional
        Updated once per trial.

    Returns
    -------
    rows, info
        One row per distinct design evaluated, and trial counts.
    """
    import optuna

    db = out_dir / "optuna.db"
    try:
        return _search(study, space, spec, db, key, progress)
    except (optuna.exceptions.StorageInternalError, _sql_error()) as exc:
        raise InputFileError(
            f"not a usable optuna trial store ({_first_line(exc)})",
            str(db),
            "delete it to start the optuna search over, or choose another output folder",
        ) from None


def _sql_error() -> type[BaseException]:
    try:
        from sqlalchemy.exc import SQLAlchemyError
    except ImportError:  # optuna always brings it; keep the except clause valid anyway
        return OSError
    return SQLAlchemyError


def _first_line(exc: BaseException) -> str:
    orig = getattr(exc, "orig", None)
    text = str(orig if orig is not None else exc).strip().splitlines()
    return (text[0] if text else type(exc).__name__)[:60]


def _search(study, space, spec: AllocationSpec, db, key: str, progress):
    import optuna
    from optuna.distributions import BaseDistribution, CategoricalDistribution
    from optuna.trial import TrialState

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    cfg = study.config.search
    objectives = list(study.objectives)
    if db.exists() and not db.is_file():
        raise InputFileError(
            "the optuna trial store is not a file",
            str(db),
            "remove it or choose another output folder",
        )
    storage = f"sqlite:///{db.resolve()}"
    ostudy = optuna.create_study(
        study_name=f"sbwopt-{key[:24]}",
        storage=storage,
        directions=["minimize"] * len(objectives),
        sampler=make_sampler(cfg.sampler or "nsga2", cfg.seed or 0),
        load_if_exists=True,
    )
    if ostudy.metric_names is None:
        # the objectives' names, as optuna-dashboard and ``study.metric_names`` show them;
        # optuna marks the call experimental, which says nothing about this use
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            ostudy.set_metric_names(objectives)
    on_trial = _trial_constraints()
    rows: dict[int, dict[str, Any]] = {}
    finished = 0
    for t in ostudy.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)):
        finished += 1
        stored = t.user_attrs.get("row")
        if not isinstance(stored, dict):
            continue
        idx = stored.get("design_index")
        # a stored row is trusted only if it is a valid row of this design space's design
        if (
            isinstance(idx, int)
            and not isinstance(idx, bool)
            and 0 <= idx < len(space)
            and row_problem(stored, idx, space.design_at(idx).design_id) is None
        ):
            rows[idx] = stored
    resumed = finished
    dists: dict[str, BaseDistribution] = {
        kind: CategoricalDistribution(list(range(size)))
        for kind, size in zip(("spring", "brake", "motor"), space.shape, strict=True)
    }
    constraints = study.constraints
    evaluated = 0
    while finished < cfg.trials:
        trial = ostudy.ask(dists)
        s, b, m = (int(trial.params[k]) for k in ("spring", "brake", "motor"))
        if s == b == m == 0:
            _violation(trial, 1.0, on_trial)
            ostudy.tell(trial, [math.inf] * len(objectives))
        else:
            idx = int(space.index_from_choice(s, b, m))
            row = rows.get(idx)
            if row is None:
                ev = evaluate_group(
                    space.springs[s],
                    space.brakes[b],
                    [space.motors[m]],
                    [idx],
                    study.traces,
                    study.problem_weights,
                    spec,
                )[0]
                row = ev.to_row()
                rows[idx] = row
                evaluated += 1
            values = [float(row[o]) for o in objectives]
            finite = all(math.isfinite(v) for v in values)
            ok = (
                finite
                and bool(row["rated"])
                and not any(
                    x.split(":", 1)[0] == "solver_failed"
                    for x in str(row.get("status", "")).split(";")
                )
                and all(bool(bd.satisfied([row[name]])[0]) for name, bd in constraints.items())
            )
            _violation(trial, 0.0 if ok else 1.0, on_trial)
            trial.set_user_attr("row", row)
            ostudy.tell(trial, values if finite else [math.inf] * len(objectives))
        finished += 1
        if progress is not None:
            progress.update(1)
    info = {
        "trials": int(cfg.trials),
        "trials_resumed": int(resumed),
        "designs_evaluated_this_run": int(evaluated),
        "distinct_designs": len(rows),
        "sampler": cfg.sampler or "nsga2",
        "seed": cfg.seed or 0,
        "storage": storage,
    }
    return list(rows.values()), info


def _violation(trial, value: float, on_trial: bool) -> None:
    """Tell the samplers whether a trial's design is feasible (0) or not (1)."""
    trial.set_user_attr("violation", value)
    if on_trial:
        trial.set_constraint("violation", value)
