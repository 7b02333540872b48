"""Spelling suggestions for unknown keys, ids and names ("did you mean ...?").

Every message that rejects a name the user wrote offers the known names
closest to it, so a typo is fixed from the message alone.  Similarity is
:func:`difflib.get_close_matches`; words longer than
:data:`MAX_SUGGEST_CHARS` get no suggestion (the comparison is quadratic in
the word's length, and such a word is no typo).
"""

from __future__ import annotations

import difflib
from collections.abc import Sequence

__all__ = ["MAX_SUGGEST_CHARS", "close_matches", "closest_first", "did_you_mean", "quote_list"]

#: longest word spelling suggestions are looked for (difflib is quadratic in it)
MAX_SUGGEST_CHARS = 80


def close_matches(word: str, known: Sequence[str], n: int = 3, cutoff: float = 0.6) -> list[str]:
    """The known names most like ``word``, best first.

    Parameters
    ----------
    word : str
        What the user wrote.
    known : sequence of str
        The valid names.
    n : int
        Most names returned.
    cutoff : float
        Least similarity ratio (0..1) a name needs to be returned.

    Returns
    -------
    list of str
        At most ``n`` names; empty for a word longer than
        :data:`MAX_SUGGEST_CHARS`, for ``n < 1`` or when none is close enough.
    """
    if len(word) > MAX_SUGGEST_CHARS or n < 1:
        return []
    return difflib.get_close_matches(word, list(known), n=n, cutoff=cutoff)


def closest_first(word: str, known: Sequence[str]) -> list[str]:
    """All of ``known``, the names like ``word`` (ratio >= 0.5) first, best first.

    The others follow in their given order, so a listing of known ids leads
    with the likely intended one.
    """
    close = close_matches(word, known, n=len(known), cutoff=0.5)
    return close + [k for k in known if k not in close]


def quote_list(names: Sequence[str]) -> str:
    """Names quoted and joined for a sentence: ``'a'``, ``'a' or 'b'``, ``'a', 'b' or 'c'``."""
    quoted = [repr(n) for n in names]
    return quoted[0] if len(quoted) == 1 else ", ".join(quoted[:-1]) + " or " + quoted[-1]


def did_you_mean(word: str, known: Sequence[str], what: str, n: int = 3) -> str:
    """The fix for an unknown name: the close names, or else all of them.

    Parameters
    ----------
    word : str
        The unknown name.
    known : sequence of str
        The valid names.
    what : str
        What the valid names are, for the listing (``"keys of a motor"``).
    n : int
        Most close names offered.

    Returns
    -------
    str
        ``"did you mean 'rate_nm_per_rad'?"`` (up to ``n`` names, ratio >= 0.6)
        or, when none is close, ``"<what>: <every known name>"``.
    """
    close = close_matches(str(word), known, n=n, cutoff=0.6)
    if close:
        return f"did you mean {quote_list(close)}?"
    return f"{what}: {', '.join(known)}"
