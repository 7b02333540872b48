"""The exception hierarchy of sbwopt.

Every mistake a user can fix raises a subclass of :class:`SbwoptError`.  The
message is one line that names *where* (file, row, column or key), *what* is
wrong (the rule and the offending value) and *how to fix it*.  The CLI prints
``error: <message>`` and exits with status 2; library code never prints.
"""

from __future__ import annotations

__all__ = [
    "SbwoptError",
    "UsageError",
    "InputFileError",
    "TraceError",
    "CatalogError",
    "VehicleError",
    "ManoeuvreError",
    "SolverError",
    "format_error",
]


def format_error(where: str | None, what: str, fix: str | None = None) -> str:
    """Build the one-line message ``<where>: <what> (<fix>)``.

    Parameters
    ----------
    where : str or None
        File and row/key the problem was found in, e.g. ``"run1.csv: row 12"``.
    what : str
        The rule that is broken and the offending value.
    fix : str or None
        How the user can fix it.
    """
    msg = what if not where else f"{where}: {what}"
    if fix:
        msg = f"{msg} ({fix})"
    return msg


class SbwoptError(Exception):
    """Base class of every error the user can fix.

    Parameters
    ----------
    what : str
        The rule that is broken and the offending value.
    where : str, optional
        File and row/key/column the problem was found in.
    fix : str, optional
        How to fix it.
    """

    def __init__(self, what: str, where: str | None = None, fix: str | None = None):
        self.what = what
        self.where = where
        self.fix = fix
        super().__init__(format_error(where, what, fix))


class UsageError(SbwoptError):
    """A bad combination of command-line flags or function arguments."""


class InputFileError(SbwoptError):
    """A file that is missing, unreadable or not of the expected format."""


class TraceError(InputFileError):
    """A demand trace (CSV) that breaks the trace format (docs/traces.md)."""


class CatalogError(InputFileError):
    """A component catalogue entry that is invalid, duplicated or unknown."""


class VehicleError(InputFileError):
    """A vehicle parameter file or value that is invalid."""


class ManoeuvreError(SbwoptError):
    """A manoeuvre that cannot be set up or driven as asked."""


class SolverError(SbwoptError):
    """A numerical solve that failed; carries the solver's status."""

    def __init__(
        self,
        what: str,
        where: str | None = None,
        fix: str | None = None,
        status: str | None = None,
    ):
        self.status = status
        super().__init__(what, where, fix)
