"""The compiled loops of the batched fast path against its numpy implementation.

The two compute the same floating-point operations in the same order, so the
minimisers, motor torques and brake currents of a pass are equal float for
float, and so is the least-error split; the PI and its slope are sums taken in
another order (pairwise in numpy, in order in the loop), equal to a few units
in the last place.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import make_trace
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_batched import groups, least_error_group, saturating_brake

from sbwopt.allocation import compiled
from sbwopt.allocation.batched import _covered, _Motors, _shares_arrays, build_group
from sbwopt.allocation.separable import least_error_rows
from sbwopt.design import Design

pytestmark = pytest.mark.skipif(not compiled.available(), reason="numba is not installed")


def _classes(designs, tr, budget):
    """The covered problems of a group, in the classes the batched path solves together."""
    problems = [p for p in build_group(designs, tr, budget) if _covered(p)]
    out = []
    while problems:
        ref = problems[0]
        same = [p for p in problems if p is ref or _shares_arrays(p, ref)]
        problems = [p for p in problems if not any(p is q for q in same)]
        out.append(same)
    return out


def _close(a, b, rel=1e-12):
    """Equal to ``rel`` relative (NaN where the other is NaN)."""
    a, b = np.asarray(a), np.asarray(b)
    assert np.array_equal(np.isnan(a), np.isnan(b))
    ok = ~np.isnan(a)
    assert np.all(np.abs(a[ok] - b[ok]) <= rel * np.maximum(np.abs(b[ok]), 1e-300))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=groups(), log_mu=st.lists(st.floats(-8.0, 12.0), min_size=6, max_size=6))
def test_a_compiled_pass_equals_the_numpy_pass(case, log_mu):
    """Random groups (saturating and non-convex maps, drag, motors at their bounds, rotor
    inertias) at multipliers from 1e-8 to 1e12: the same minimisers, torques, currents
    and piece-model sums, the same PI and slope to 1e-12, the same piece-model roots."""
    designs, tr, budget, _ = case
    for problems in _classes(designs, tr, budget):
        g = _Motors(problems)
        g.prepare()
        k = len(problems)
        idx = np.arange(k)
        mu = np.exp(np.resize(np.asarray(log_mu), k))
        for model in (False, True):
            got = g.step(idx, mu, model=model)
            with compiled.disabled():
                want = g.step(idx, mu, model=model)
            for name in ("m", "t", "ib"):
                assert np.array_equal(getattr(got, name), getattr(want, name)), name
            _close(got.pi, want.pi)
            _close(got.slope, want.slope, rel=1e-9)
            if want.sums is None:
                assert got.sums is None
            else:
                _close(got.sums, want.sums)
                # the piece model's roots from the same sums: the same motors have one,
                # at the same log μ to 1e-9 (each loop stops where its own Newton settles)
                r_got = g.piece_roots(want.sums, idx, mu, want.pi)
                r_want = g.piece_roots_numpy(want.sums, idx, mu, want.pi)
                assert np.array_equal(np.isnan(r_got), np.isnan(r_want))
                ok = ~np.isnan(r_want)
                assert np.all(np.abs(r_got[ok] - r_want[ok]) <= 1e-9)


def test_compiled_pass_covers_every_kind_of_sample(simple_parts):
    """A group whose pass has samples at the drag, with one candidate segment and with
    several, and pairs at a motor bound: the compiled pass is the numpy pass there."""
    spring, _, motor = simple_parts
    brake = saturating_brake("b")
    weak = motor.model_copy(update={"id": "weak", "peak_torque_nm": 0.2})
    rng = np.random.default_rng(4)
    n = 400
    omega = rng.normal(0.0, 3.0, n)
    omega[::7] = 0.0
    tr = make_trace(np.cumsum(omega) * 0.01, omega, rng.normal(0.0, 3.0, n), dt=0.01)
    designs = [Design(spring=spring, brake=brake, motor=m) for m in (motor, weak)]
    (problems,) = _classes(designs, tr, 1e-3)
    g = _Motors(problems)
    g.prepare()
    assert g.n_off > 0 and g.n_one > 0 and g.n > g.n_off + g.n_one
    for mu in (1e-2, 1.0, 1e3, 1e6):
        got = g.step(np.arange(2), np.full(2, mu), model=True)
        with compiled.disabled():
            want = g.step(np.arange(2), np.full(2, mu), model=True)
        assert np.array_equal(got.m, want.m) and np.array_equal(got.t, want.t)
        assert np.array_equal(got.ib, want.ib)
        _close(got.pi, want.pi)
    # at μ = 1e6 the weak motor is at its peak on some samples (the re-solved pairs)
    assert np.any(np.abs(got.t[1]) >= 0.2 * (1 - 1e-12))


@pytest.mark.parametrize("torque", [[0.1, 1.2, 1.8, 2.0], [0.1, 0.4, 1.6, 2.0], [0.0, 2.0]])
@pytest.mark.parametrize("inertia", [False, True])
def test_compiled_least_error_equals_numpy(simple_parts, torque, inertia):
    """The least-error split of a group (candidate segments of a saturating, an S-shaped
    and a one-segment map; a demand row per motor where rotor inertias differ) is the
    numpy one float for float; trying every segment gives the same total and energy."""
    n = 120
    problems, _ = least_error_group(simple_parts, torque, inertia, n=n, rest_every=9)
    args = (
        problems[0],
        np.stack([p.t_lo for p in problems]),
        np.stack([p.t_hi for p in problems]),
        np.array([p.alpha for p in problems]),
        np.stack([p.e for p in problems]),
    )
    got = least_error_rows(*args)
    with compiled.disabled():
        want = least_error_rows(*args)
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])
    # every segment tried (the loop's ``every``) gives the same totals and energies
    from sbwopt.allocation import kernels

    p0 = problems[0]
    m, t = np.empty(args[1].shape), np.empty(args[1].shape)
    kernels.least_error_split(
        args[4], args[1], args[2], np.repeat(args[3][:, None], n, axis=1), p0.s,
        np.broadcast_to(p0.m_lo, (n,)).copy(), float(p0.m_hi), float(p0.r_brake),
        p0.seg_a, p0.seg_sigma, p0.seg_lo, p0.seg_hi, True, m, t,
    )  # fmt: skip
    s = p0.s
    assert s * m + t == pytest.approx(s * got[0] + got[1], abs=1e-12)
    for j, p in enumerate(problems):
        e_every = p.r_brake * p.brake_current(m[j]) ** 2 + p.alpha * t[j] ** 2
        e_cand = p.r_brake * p.brake_current(got[0][j]) ** 2 + p.alpha * got[1][j] ** 2
        assert e_cand == pytest.approx(e_every, rel=1e-12, abs=1e-15)


def test_the_search_uses_compiled_loops_from_its_threshold_on(root, tmp_path, monkeypatch):
    """The thesis study (15 designs × 12 runs) is below MIN_DESIGN_TRACES: every group
    runs the numpy loops; with the threshold at 1 every group runs the compiled ones,
    and the two give the same designs table (metrics to 1e-10 relative)."""
    from sbwopt.search import evaluate
    from sbwopt.search.run import run_study
    from sbwopt.study import load_study

    seen: list[bool] = []
    real = evaluate._optimal_group

    def spy(*args, **kwargs):
        seen.append(compiled.enabled())
        return real(*args, **kwargs)

    monkeypatch.setattr(evaluate, "_optimal_group", spy)
    monkeypatch.delenv(compiled.ENV_VAR, raising=False)
    study = load_study(root / "studies" / "thesis.yaml")
    assert 15 * 12 < compiled.MIN_DESIGN_TRACES
    numpy_run = run_study(study, out_dir=tmp_path / "a", workers=1, report=False).designs
    assert seen and not any(seen)
    seen.clear()
    monkeypatch.setattr(compiled, "MIN_DESIGN_TRACES", 1)
    compiled_run = run_study(study, out_dir=tmp_path / "b", workers=1, report=False).designs
    assert seen and all(seen)
    assert list(numpy_run["design_id"]) == list(compiled_run["design_id"])
    assert list(numpy_run["status"]) == list(compiled_run["status"])
    for col in ("energy_j", "pi_nm2", "supply_energy_j", "peak_motor_torque_nm"):
        a, b = numpy_run[col].to_numpy(float), compiled_run[col].to_numpy(float)
        assert a == pytest.approx(b, rel=1e-10, abs=1e-15), col


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=groups())
def test_compiled_metric_rows_equal_numpy(case):
    """A group's metric rows (every metric, status and rating sentence) by the compiled
    loops and by numpy: the same statuses and sentences, metrics to 1e-12 relative."""
    from sbwopt.allocation.batched import allocate_optimal_group
    from sbwopt.metrics import METRIC_NAMES

    designs, tr, budget, hint = case
    got = allocate_optimal_group(designs, tr, budget, mu_hint=hint, as_rows=True)
    with compiled.disabled():
        want = allocate_optimal_group(designs, tr, budget, mu_hint=hint, as_rows=True)
    assert np.array_equal(got.covered, want.covered)
    assert got.status == want.status and got.violations == want.violations
    assert np.array_equal(got.pi_budget_met, want.pi_budget_met)
    assert np.array_equal(got.feasible, want.feasible)
    rows = np.flatnonzero(want.covered)
    for j in range(len(METRIC_NAMES)):
        _close(got.values[rows, j], want.values[rows, j], rel=1e-10)
    # the rows of one set of solutions, both ways: the loop's sums against numpy's
    from sbwopt.allocation.batched import _metric_rows, solve_group

    problems = build_group(designs, tr, budget)
    sols = solve_group(problems)
    keep = [j for j, s in enumerate(sols) if s is not None]
    if keep:
        ps, ss = [problems[j] for j in keep], [sols[j] for j in keep]
        v_got, s_got = _metric_rows(ps, ss, tr)
        with compiled.disabled():
            v_want, s_want = _metric_rows(ps, ss, tr)
        assert s_got == s_want
        _close(v_got, v_want, rel=1e-13)


def test_the_environment_overrides_the_search_choice(monkeypatch):
    """SBWOPT_COMPILED: unset or auto, the threshold decides; on and off force it
    whatever the size; anything else is refused with the rule and the value."""
    from sbwopt.errors import UsageError

    big, small = compiled.MIN_DESIGN_TRACES, compiled.MIN_DESIGN_TRACES - 1
    monkeypatch.delenv(compiled.ENV_VAR, raising=False)
    assert compiled.for_search(big) and not compiled.for_search(small)
    monkeypatch.setenv(compiled.ENV_VAR, "auto")
    assert compiled.for_search(big) and not compiled.for_search(small)
    monkeypatch.setenv(compiled.ENV_VAR, "on")
    assert compiled.for_search(1)
    monkeypatch.setenv(compiled.ENV_VAR, "OFF")
    assert not compiled.for_search(10**9)
    monkeypatch.setenv(compiled.ENV_VAR, "fast")
    with pytest.raises(UsageError, match="SBWOPT_COMPILED must be auto, on or off, got 'fast'"):
        compiled.for_search(big)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=groups())
def test_compiled_search_takes_the_same_steps(case):
    """Each motor's search in the compiled loop probes what the Python search probes and
    ends where it ends: the same multiplier to 1e-9, PI to 1e-12 and energy to 1e-9.
    The probes differ only in the last places of exp, log and the sums, so a probe
    that lands within rounding of the budget can settle on one side and not on the
    other: the passes may differ by one or two (seen: 3 against 2, with the
    multipliers 5e-15 apart)."""
    from sbwopt.allocation.batched import solve_group

    designs, tr, budget, hint = case
    problems = build_group(designs, tr, budget)
    got = solve_group(problems, mu_hint=hint)
    with compiled.disabled():
        want = solve_group(problems, mu_hint=hint)
    for a, b in zip(got, want, strict=True):
        assert (a is None) == (b is None)
        if a is None:
            continue
        assert abs(a.iterations - b.iterations) <= 2
        assert a.pi_budget_met == b.pi_budget_met and a.budget_active == b.budget_active
        if np.isfinite(b.multiplier):
            assert a.multiplier == pytest.approx(b.multiplier, rel=1e-9, abs=1e-300)
        else:
            assert a.multiplier == b.multiplier
        assert a.pi_nm2 == pytest.approx(b.pi_nm2, rel=1e-12, abs=1e-300)
        assert a.energy_j == pytest.approx(b.energy_j, rel=1e-9, abs=1e-15)


def test_the_choice_holds_for_its_thread():
    """using() in one thread leaves another thread's choice alone (a Dask worker's
    threads may run groups of studies of different sizes at once)."""
    import threading

    seen: dict[str, bool] = {}
    inside, done = threading.Event(), threading.Event()

    def other():
        inside.wait(5)
        seen["other"] = compiled.enabled()
        done.set()

    t = threading.Thread(target=other)
    t.start()
    with compiled.disabled():
        inside.set()
        done.wait(5)
        seen["here"] = compiled.enabled()
    t.join(5)
    assert seen == {"other": True, "here": False}
    assert compiled.enabled()
