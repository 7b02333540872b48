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

from .pareto import dominates, hypervolume, non_dominated
from .result import OutputFolder, SearchResult
from .run import run_search, run_study
from .space import DesignSpace, SpringBrakeGroup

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
