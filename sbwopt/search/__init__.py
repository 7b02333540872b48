"""Catalogue search: the design space, the exact Pareto front, and the search in memory.

- :mod:`sbwopt.search.space`: :class:`DesignSpace`, every (spring, brake, motor)
  choice of a study numbered 0..len-1, streamed in chunks or spring/brake groups;
- :mod:`sbwopt.search.pareto`: :func:`non_dominated` (exact front, ties kept)
  and :func:`hypervolume`;
- :mod:`sbwopt.search.run`: :func:`run_search` (evaluate, front, summary, in
  memory; resumable with a journal folder) and :func:`run_study` (search and write);
- :mod:`sbwopt.search.result`: :class:`SearchResult` and its ``write``, and
  :class:`OutputFolder` (checked, created, locked).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .pareto import dominates, hypervolume, non_dominated
    from .result import OutputFolder, SearchResult
    from .run import run_search, run_study
    from .space import DesignSpace, SpringBrakeGroup

#: where each public name lives, imported on first use (a worker process that
#: imports only sbwopt.search.executors does not load pandas and the writers)
_HOMES = {
    "DesignSpace": "space",
    "SpringBrakeGroup": "space",
    "non_dominated": "pareto",
    "hypervolume": "pareto",
    "dominates": "pareto",
    "SearchResult": "result",
    "OutputFolder": "result",
    "run_search": "run",
    "run_study": "run",
}

__all__ = [
    "DesignSpace",
    "SpringBrakeGroup",
    "non_dominated",
    "hypervolume",
    "dominates",
    "SearchResult",
    "OutputFolder",
    "run_search",
    "run_study",
]


def __getattr__(name: str) -> Any:
    if name in _HOMES:
        value = getattr(importlib.import_module(f".{_HOMES[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
