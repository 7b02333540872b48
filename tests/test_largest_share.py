"""The largest share u of the brake's shortfall a motor can take within its RMS limit."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sbwopt.allocation.separable import largest_share_within


def _probe_for(gap, t_lo, t_hi, rho):
    def probe(u):
        t = np.clip(u[:, None] * gap, t_lo, t_hi)
        return np.sqrt(np.mean(rho * t * t, axis=-1)), t

    return probe


def _bisection(probe, limit, k):
    """Bisection on [0, 1] to adjacent floats, one row at a time (the reference)."""
    out = np.zeros(k)
    for j in range(k):
        lo, hi = 0.0, 1.0
        while True:
            mid = 0.5 * (lo + hi)
            if not lo < mid < hi:
                break
            u = np.zeros(k)
            u[j] = mid
            if probe(u)[0][j] <= limit[j]:
                lo = mid
            else:
                hi = mid
        out[j] = lo
    return out


def test_hand_known_answer():
    """g = (4, 1), τ ≤ 1 on the first sample: for u >= 1/4 the mean square is
    (1 + u²)/2, so a limit of √0.625 is met up to u = 1/2 exactly."""
    gap = np.array([[4.0, 1.0]])
    t_lo, t_hi = np.array([[-5.0, -5.0]]), np.array([[1.0, 5.0]])
    probe = _probe_for(gap, t_lo, t_hi, 1.0)
    limit = np.array([np.sqrt(0.625)])
    u = largest_share_within(probe, limit, gap, t_lo, t_hi, 1.0, probe(np.ones(1))[1], [True])
    assert u[0] == pytest.approx(0.5, rel=1e-15)
    assert probe(u)[0][0] <= limit[0] < probe(np.nextafter(u, 1.0))[0][0]


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), zero_inside=st.booleans())
def test_equals_bisection(seed, zero_inside):
    """Random shortfalls, bounds (with 0 inside them or not) and ρ: the same float u
    as bisection to adjacent floats, in a handful of probes."""
    rng = np.random.default_rng(seed)
    k, n = 5, int(rng.integers(3, 80))
    gap = rng.normal(0.0, 2.0, (k, n))
    width = rng.uniform(0.2, 3.0, (k, n))
    shift = 0.0 if zero_inside else rng.uniform(-0.5, 0.5, (k, n)) * width
    t_lo, t_hi = -width + shift, width + shift
    t_lo = np.minimum(t_lo, 0.0) if zero_inside else t_lo
    rho = rng.uniform(0.5, 2.0, (1, n))
    probe = _probe_for(gap, t_lo, t_hi, rho)
    r0, r1 = probe(np.zeros(k))[0], probe(np.ones(k))[0]
    limit = r0 + rng.uniform(0.05, 0.95, k) * (r1 - r0)
    active = r0 <= limit
    active &= limit < r1
    count = {"probes": 0}

    def counted(u):
        count["probes"] += 1
        return probe(u)

    got = largest_share_within(counted, limit, gap, t_lo, t_hi, rho, probe(np.ones(k))[1], active)
    want = np.where(active, _bisection(probe, limit, k), 0.0)
    assert np.array_equal(got, want)
    assert count["probes"] <= 20  # bisection takes about 53 (11 at most seen for 5 rows)
