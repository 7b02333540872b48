"""The exact Pareto front (all objectives minimised) and its hypervolume.

:func:`non_dominated` marks the rows of an objective table that no other
feasible row dominates: row ``a`` dominates row ``b`` when ``a <= b`` in every
column and ``a < b`` in at least one.  Equal rows do not dominate each other,
so ties are all kept.  :func:`hypervolume` measures a front
against a reference point, to compare an optuna front with the exact one.
"""

from __future__ import annotations

from bisect import bisect_left, bisect_right

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["non_dominated", "hypervolume", "dominates"]

#: most booleans of one dominance comparison block (bounds the memory per step)
_BLOCK_CELLS = 1 << 20
#: most rows of one block (the within-block comparison is quadratic in it)
_MAX_BLOCK = 1024
#: number of weighted-rank probes used to discard most dominated rows at once
_PROBES = 16


def dominates(a: ArrayLike, b: ArrayLike) -> bool:
    """Whether objective vector ``a`` dominates ``b`` (minimisation).

    Parameters
    ----------
    a, b : array_like, shape (k,)
        Objective vectors.

    Returns
    -------
    bool
        ``all(a <= b) and any(a < b)``.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return bool(np.all(a <= b) and np.any(a < b))


def _check_values(values: ArrayLike) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    if v.ndim != 2:
        raise ValueError(f"values must be a 2-D array (designs x objectives), got shape {v.shape}")
    if v.shape[1] == 0:
        raise ValueError("values must have at least one objective column")
    return v


def _dense_ranks(u: np.ndarray) -> np.ndarray:
    """Per column, the rank of each value among the column's distinct values."""
    ranks = np.empty(u.shape, dtype=np.float64)
    for j in range(u.shape[1]):
        ranks[:, j] = np.unique(u[:, j], return_inverse=True)[1].ravel()
    return ranks


def _dominated_by_earlier(front: np.ndarray, block: np.ndarray) -> np.ndarray:
    """Which rows of ``block`` some row of ``front`` dominates.

    Every row of ``front`` is lexicographically smaller than every row of
    ``block`` and no row equals another, so "<= in every column" is dominance;
    the first column needs no test (it is sorted).
    """
    out = np.zeros(len(block), dtype=bool)
    if len(front) == 0 or len(block) == 0:
        return out
    # a front row above the block's worst value in some column dominates none of it
    front = front[np.all(front[:, 1:] <= block[:, 1:].max(axis=0), axis=1)]
    if len(front) == 0:
        return out
    step = max(1, _BLOCK_CELLS // len(front))
    for start in range(0, len(block), step):
        part = block[start : start + step]
        le = front[None, :, 1] <= part[:, None, 1]
        for j in range(2, front.shape[1]):
            le &= front[None, :, j] <= part[:, None, j]
        out[start : start + step] = le.any(axis=1)
    return out


def _dominated_within(block: np.ndarray) -> np.ndarray:
    """Which rows of a lexicographically sorted block of distinct rows an earlier row dominates."""
    n = len(block)
    le = np.tri(n, k=-1, dtype=bool)  # only earlier rows (j < i) can dominate row i
    for j in range(1, block.shape[1]):
        le &= block[None, :, j] <= block[:, None, j]
    return np.any(le, axis=1)


def _front_of_sorted(u: np.ndarray) -> np.ndarray:
    """Non-dominated mask of lexicographically sorted, distinct rows."""
    n, k = u.shape
    keep = np.zeros(n, dtype=bool)
    if n == 0:
        return keep
    keep[0] = True  # the lexicographic minimum is never dominated
    if k == 1:
        return keep
    if k == 2:
        # a row is dominated iff an earlier row has a second objective <= its own
        prev_min = np.minimum.accumulate(u[:, 1])
        keep[1:] = u[1:, 1] < prev_min[:-1]
        return keep
    # Discard at once the rows that a few known front rows dominate.  The argmin
    # of a positively weighted sum of dense ranks is non-dominated (a dominator
    # has no larger rank anywhere and a smaller one somewhere).
    ranks = _dense_ranks(u)
    rng = np.random.default_rng(0)
    weights = np.vstack([np.ones(k), np.eye(k) + 1e-3, rng.random((_PROBES, k)) + 1e-3])
    probes = np.unique(np.argmin(ranks @ weights.T, axis=0))
    alive = np.ones(n, dtype=bool)
    for p in probes:
        dominated = np.all(u[p] <= u, axis=1)
        dominated[p] = False
        alive &= ~dominated
    idx = np.flatnonzero(alive)
    rows = u[idx]
    # Sweep in lexicographic order: a row is on the front iff no front row found
    # so far dominates it (its dominators all come earlier, and a dominated row
    # is always dominated by a front row).
    front = np.empty((0, k))
    start = 0
    while start < len(rows):
        size = int(min(_MAX_BLOCK, max(32, _BLOCK_CELLS // max(len(front), 1))))
        block = rows[start : start + size]
        survivors = np.flatnonzero(~_dominated_by_earlier(front, block))
        cand = block[survivors]
        on_front = ~_dominated_within(cand)
        keep[idx[start + survivors[on_front]]] = True
        front = np.vstack([front, cand[on_front]])
        start += size
    return keep


def non_dominated(values: ArrayLike, feasible: ArrayLike | None = None) -> np.ndarray:
    """Mask of the rows on the exact Pareto front (every column minimised).

    Parameters
    ----------
    values : array_like, shape (n, k)
        Objective values, one row per design, in the objectives' units.
    feasible : array_like of bool, shape (n,), optional
        Rows that may be on the front (default: all); 0/1 is accepted too.  Infeasible rows are
        never on it and do not dominate anything.

    Returns
    -------
    ndarray of bool, shape (n,)
        True for every feasible row without NaN that no other such row
        dominates.  Equal rows are all kept or all dropped together.  The
        result does not depend on the order of the rows.

    Notes
    -----
    Rows are sorted lexicographically and equal rows merged.  For k = 2 a
    single sweep of the running minimum decides; for k >= 3 a few front rows
    found from weighted ranks first discard most dominated rows, then the rest
    are swept in blocks against the front found so far.  Cost O(n log n) plus
    O(n·f·k) for a front of f rows; ±inf are ordinary values.
    """
    v = _check_values(values)
    n = v.shape[0]
    ok = ~np.isnan(v).any(axis=1)
    if feasible is not None:
        f = np.asarray(feasible)
        if f.shape != (n,):
            raise ValueError(f"feasible must have shape ({n},), got {f.shape}")
        if f.dtype != bool:
            try:
                flags = f.astype(bool)
                exact = bool(np.all(flags == f))
            except (TypeError, ValueError):
                exact = False
            if not exact:
                raise ValueError("feasible must be booleans (or 0/1)")
            f = flags
        ok &= f
    mask = np.zeros(n, dtype=bool)
    cand = np.flatnonzero(ok)
    if cand.size == 0:
        return mask
    x = v[cand]
    x = np.where(x == 0.0, 0.0, x)  # -0.0 and 0.0 are the same value
    order = np.lexsort(x.T[::-1])  # first column is the primary key
    xs = x[order]
    first = np.ones(len(xs), dtype=bool)
    first[1:] = np.any(xs[1:] != xs[:-1], axis=1)
    group = np.cumsum(first) - 1
    keep = _front_of_sorted(xs[first])
    mask[cand[order]] = keep[group]
    return mask


# ---------------------------------------------------------------------- hypervolume
def _hv2(p: np.ndarray, ref: np.ndarray) -> float:
    """Area dominated by 2-D points (all strictly below ``ref``)."""
    order = np.lexsort((p[:, 1], p[:, 0]))
    q = p[order]
    keep = np.ones(len(q), dtype=bool)
    keep[1:] = q[1:, 1] < np.minimum.accumulate(q[:, 1])[:-1]
    q = q[keep]
    x_next = np.append(q[1:, 0], ref[0])
    return float(np.sum((x_next - q[:, 0]) * (ref[1] - q[:, 1])))


def _hv3(p: np.ndarray, ref: np.ndarray) -> float:
    """Volume dominated by 3-D points: sweep in z over an incremental 2-D staircase."""
    order = np.argsort(p[:, 2], kind="stable")
    q = p[order]
    xs: list[float] = []  # staircase, x ascending
    ys: list[float] = []  # and y descending
    rx, ry, rz = (float(c) for c in ref)
    area = 0.0
    volume = 0.0
    for i in range(len(q)):
        x, y, z = (float(c) for c in q[i])
        right = bisect_right(xs, x) - 1
        if not (right >= 0 and ys[right] <= y):  # not dominated in (x, y)
            pos = bisect_left(xs, x)
            cover = ys[pos - 1] if pos > 0 else ry  # height covered left of the old points
            end = pos
            while end < len(xs) and ys[end] >= y:
                end += 1
            # added area: strip by strip from x to the first point that stays
            edges = [x, *xs[pos:end], xs[end] if end < len(xs) else rx]
            covers = [cover, *ys[pos:end]]
            area += sum((edges[s + 1] - edges[s]) * (covers[s] - y) for s in range(len(covers)))
            xs[pos:end] = [x]
            ys[pos:end] = [y]
        z_next = float(q[i + 1, 2]) if i + 1 < len(q) else rz
        volume += (z_next - z) * area
    return volume


def _hv(p: np.ndarray, ref: np.ndarray) -> float:
    k = p.shape[1]
    if k == 1:
        return float(ref[0] - p[:, 0].min())
    if k == 2:
        return _hv2(p, ref)
    if k == 3:
        return _hv3(p, ref)
    # slice along the last objective (HSO): slab i is covered by points 0..i
    order = np.argsort(p[:, -1], kind="stable")
    q = p[order]
    z = np.append(q[:, -1], ref[-1])
    volume = 0.0
    for i in range(len(q)):
        height = z[i + 1] - z[i]
        if height > 0:
            slab = q[: i + 1, :-1]
            volume += height * _hv(slab[non_dominated(slab)], ref[:-1])
    return volume


def hypervolume(front: ArrayLike, ref: ArrayLike) -> float:
    """Hypervolume dominated by a set of points, for minimisation.

    Parameters
    ----------
    front : array_like, shape (n, k)
        Objective vectors (need not be mutually non-dominated; dominated and
        repeated points add nothing).  Points not strictly below ``ref`` in
        every objective add nothing.
    ref : array_like, shape (k,)
        Reference point, worse than the points of interest in every objective.

    Returns
    -------
    float
        The volume of the union of the boxes ``[p, ref]``, in the product of
        the objectives' units.  Exact: a sweep for k <= 3 (an incremental
        staircase for k = 3), recursive slicing along the last objective
        (HSO) above; the cost grows exponentially with k (k <= 4 is quick for
        fronts of hundreds of points).

    Raises
    ------
    ValueError
        For mismatched shapes or non-finite values.
    """
    r = np.asarray(ref, dtype=float)
    if r.ndim != 1 or r.size == 0:
        raise ValueError(f"ref must be a 1-D point, got shape {r.shape}")
    p = np.asarray(front, dtype=float)
    if p.size == 0:
        return 0.0
    if p.ndim != 2 or p.shape[1] != r.size:
        raise ValueError(f"front must have shape (n, {r.size}), got {p.shape}")
    if not (np.isfinite(p).all() and np.isfinite(r).all()):
        raise ValueError("front and ref must be finite")
    p = p[np.all(p < r, axis=1)]
    if len(p) == 0:
        return 0.0
    p = np.unique(p[non_dominated(p)], axis=0)
    return float(_hv(p, r))
