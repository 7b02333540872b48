"""Whether the fast path's hot loops run compiled (:mod:`sbwopt.allocation.kernels`).

The batched search's passes, multiplier searches, least-error split and metric
rows have two implementations that give the same allocations: numpy array
expressions with the search's steps in Python (the reference) and loops
compiled by numba (docs/benchmarks.md, *Compiled loops*).  A process's first
compiled call costs about 0.35 s (numba's start-up and the load of the cached
machine code; the first call on a machine compiles them, about 6.5 s), paid by
every worker process, so a search uses them only from :data:`MIN_DESIGN_TRACES`
design-traces on (:func:`for_search`; the environment variable
``SBWOPT_COMPILED`` = ``on`` or ``off`` overrides that); the library uses them
by default.  :func:`using` runs a block with either (the tests compare the
two).  Without numba installed the numpy loops are used.
"""

from __future__ import annotations

import importlib.util
import os
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar

from ..errors import UsageError

__all__ = ["MIN_DESIGN_TRACES", "available", "enabled", "for_search", "using", "disabled"]

#: a search of fewer design-traces keeps the numpy loops.  Whole command on 2 workers,
#: numpy against compiled loops (docs/benchmarks.md): 12,624 design-traces 3.8 s
#: against 3.9 s, 15,348 (studies/real-parts-geared.yaml) 10.1 s against 9.2 s,
#: 17,268 (studies/real-parts.yaml) 6.2 s against 5.5 s, 121,208 18.3 s against
#: 13.1 s: the loops repay their start-up from about 14,000 design-traces.  The
#: first compiled run on a machine also compiles them (about 6.5 s, once), so the
#: shipped studies stay below the threshold.
MIN_DESIGN_TRACES = 20_000

#: the environment variable that overrides the search's choice: auto, on or off
ENV_VAR = "SBWOPT_COMPILED"

_AVAILABLE = importlib.util.find_spec("numba") is not None
#: the choice of :func:`using` in this context; None: the default (compiled where available)
_CHOICE: ContextVar[bool | None] = ContextVar("sbwopt_compiled", default=None)


def available() -> bool:
    """Whether numba is installed (the compiled loops can be used)."""
    return _AVAILABLE


def for_search(n_design_traces: int) -> bool:
    """Whether a search of ``n_design_traces`` design-traces uses the compiled loops.

    From :data:`MIN_DESIGN_TRACES` on, unless ``SBWOPT_COMPILED`` says ``on`` or
    ``off`` (``auto``, or unset, for this rule).
    """
    choice = os.environ.get(ENV_VAR, "auto").strip().lower()
    if choice not in ("auto", "on", "off"):
        raise UsageError(
            f"{ENV_VAR} must be auto, on or off, got {choice!r}",
            ENV_VAR,
            f"unset {ENV_VAR} or give it one of those values",
        )
    if choice == "auto":
        return _AVAILABLE and n_design_traces >= MIN_DESIGN_TRACES
    return _AVAILABLE and choice == "on"


def enabled() -> bool:
    """Whether the compiled loops are used now (in this thread and context)."""
    choice = _CHOICE.get()
    return _AVAILABLE if choice is None else choice


@contextmanager
def using(compiled: bool) -> Iterator[None]:
    """Run a block with the compiled loops (where numba is installed) or the numpy ones.

    The choice holds for the calling thread (a context variable), so threads of
    one process, e.g. a Dask worker's, may each run their own.
    """
    token = _CHOICE.set(bool(compiled) and _AVAILABLE)
    try:
        yield
    finally:
        _CHOICE.reset(token)


def disabled():
    """Run a block with the numpy implementations (``using(False)``)."""
    return using(False)
