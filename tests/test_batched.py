"""The batched fast path: a group of motors on one spring and brake, against each design alone."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import make_trace
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sbwopt.allocation import allocate_optimal
from sbwopt.allocation.batched import allocate_optimal_group, build_group, solve_group
from sbwopt.allocation.problem import AllocationProblem
from sbwopt.components import Motor, MRBrake, Spring, Transmission
from sbwopt.design import Design


def _same_as_alone(got, want, budget: float) -> None:
    """A batched result equals allocate_optimal's to the fast path's tolerance."""
    assert got.status == want.status
    assert got.pi_budget_met == want.pi_budget_met
    assert got.info["method"] == want.info["method"] == "fast"
    assert got.info["budget_active"] == want.info["budget_active"]
    e_got, e_want = got.metrics.energy_j, want.metrics.energy_j
    assert e_got == pytest.approx(e_want, rel=1e-9, abs=1e-15)
    pi_got, pi_want = got.metrics.pi_nm2, want.metrics.pi_nm2
    if want.pi_budget_met:
        assert pi_got <= budget * (1 + 1e-12)
    if want.pi_budget_met and pi_want >= budget * (1 - 1e-11):
        # where the search settles in the window B·(1 − 1e-12) <= PI <= B, both do
        # (elsewhere PI(μ) jumps across the budget, or μ is 0 or infinite)
        assert pi_got >= budget * (1 - 1e-11)
    assert pi_got == pytest.approx(pi_want, rel=1e-9, abs=1e-15)
    assert got.feasible == want.feasible
    assert got.violations == want.violations


def test_motor_only_group_known_answer(simple_parts):
    """Motor only, one sample of demand 2 N·m: τ = 2 − √(3·0.12) = 1.4 whatever the motor,
    and E = 0.1 s·α·τ² with α = R/K_t² (40 and 160 W/(N·m)²)."""
    _, _, motor = simple_parts
    other = motor.model_copy(update={"id": "m2", "resistance_ohm": 0.4})
    tr = make_trace([0, 0, 0], [1, 1, 1], [0.0, 2.0, 0.0])
    out = allocate_optimal_group([Design(motor=motor), Design(motor=other)], tr, 0.12)
    for r, alpha in zip(out, (40.0, 160.0), strict=True):
        assert r is not None and r.pi_budget_met and r.status == "optimal"
        assert r.motor_torque_nm[1] == pytest.approx(1.4, rel=1e-9)
        assert r.metrics.energy_j == pytest.approx(0.1 * alpha * 1.96, rel=1e-9)


def test_budget_met_at_zero_and_out_of_reach(simple_parts):
    """μ = 0 where the demand is already within the budget; the least-error allocation
    (the motor at its 3 N·m peak, PI = 1²/3) where the demand of 4 N·m is out of reach."""
    _, _, motor = simple_parts
    weak = motor.model_copy(update={"id": "weak", "peak_torque_nm": 1.0})
    tr = make_trace([0, 0, 0], [1, 1, 1], [0.0, 4.0, 0.0])
    easy = allocate_optimal_group([Design(motor=motor)], tr, 16.0 / 3.0)[0]
    assert easy is not None and easy.pi_budget_met and easy.info["pi_multiplier"] == 0.0
    assert easy.metrics.energy_j == 0.0
    short = allocate_optimal_group([Design(motor=motor), Design(motor=weak)], tr, 0.1)
    assert short[0] is not None and short[1] is not None
    assert not short[0].pi_budget_met and not short[1].pi_budget_met
    assert short[0].metrics.pi_nm2 == pytest.approx(1.0 / 3.0, rel=1e-12)
    assert short[1].metrics.pi_nm2 == pytest.approx(9.0 / 3.0, rel=1e-12)


def test_group_build_equals_the_problem_build(simple_parts):
    """Every field of a group-built problem equals AllocationProblem.build's."""
    spring, brake, motor = simple_parts
    rng = np.random.default_rng(3)
    n = 60
    omega = rng.normal(0.0, 3.0, n)
    tr = make_trace(np.cumsum(omega) * 0.01, omega, rng.normal(0.0, 2.0, n), dt=0.01)
    volts = motor.model_copy(update={"id": "v", "voltage_v": 1.0, "continuous_torque_nm": 1.0})
    capped = Transmission(id="cap", ratio=1.0, efficiency=1.0, max_output_torque_nm=0.5)
    geared = Transmission(id="g", ratio=2.0, efficiency=0.9)
    heavy = motor.model_copy(update={"id": "j", "rotor_inertia_kg_m2": 2e-3})
    lossy_brake = Transmission(
        id="bg", ratio=1.5, efficiency=0.9, friction_nm=0.05, input_inertia_kg_m2=1e-4
    )
    heavy_volts = volts.model_copy(update={"id": "jv", "rotor_inertia_kg_m2": 5e-3})
    omega[10:14] = 0.0  # at rest, where a motor's own demand sets the brake's sign
    tr = make_trace(np.cumsum(omega) * 0.01, omega, rng.normal(0.0, 2.0, n), dt=0.01)
    designs = [
        Design(spring=spring, brake=brake, motor=motor),
        Design(spring=spring, brake=brake, motor=volts),
        Design(spring=spring, brake=brake, motor=volts, transmission=capped),
        Design(spring=spring, brake=brake, motor=motor, transmission=geared),
        Design(spring=spring, brake=brake),
        # a rotor inertia: the brake path's arrays with a demand of its own
        Design(spring=spring, brake=brake, motor=heavy),
        Design(spring=spring, brake=brake, motor=heavy_volts, transmission=capped),
        # and behind a brake stage with friction and inertia (the brake's passive torque)
        Design(spring=spring, brake=brake, motor=motor, brake_transmission=lossy_brake),
        Design(spring=spring, brake=brake, motor=heavy, brake_transmission=lossy_brake),
    ]
    built = build_group(designs, tr, 1e-3)
    # derived, not built: the brake path's arrays are the base's own
    assert built[5].w is built[0].w and built[6].seg_a is built[0].seg_a
    assert built[8].seg_a is built[7].seg_a and built[8].train.brake_passive_nm.any()
    assert not np.array_equal(built[5].e, built[0].e)
    for got, d in zip(built, designs, strict=True):
        want = AllocationProblem.build(d, tr, 1e-3)
        for f in dataclasses.fields(want):
            a, b = getattr(got, f.name), getattr(want, f.name)
            if f.name == "train":
                assert np.array_equal(a.motor_passive_nm, b.motor_passive_nm)
                assert np.array_equal(a.brake_passive_nm, b.brake_passive_nm)
                assert a.motor_stage == b.motor_stage and a.brake_scale == b.brake_scale
                assert a.motor_inertia_kg_m2 == b.motor_inertia_kg_m2
            elif f.name == "halves":
                assert len(a) == len(b)
                for ha, hb in zip(a, b, strict=True):
                    for g in dataclasses.fields(hb):
                        assert np.array_equal(getattr(ha, g.name), getattr(hb, g.name))
            elif isinstance(b, np.ndarray):
                assert np.array_equal(a, b), f.name
            else:
                assert a == b, f.name


@st.composite
def groups(draw):
    """A random trace, brake (with drag; a convex or non-convex map), spring and 2–6
    motors, some limited in RMS or voltage, some with a rotor inertia, some behind a
    lossy stage or a lossless gear, and a budget from reachable to out of reach."""
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    n = draw(st.integers(20, 300))
    dt = 0.01
    t = np.arange(n) * dt
    f = draw(st.floats(0.3, 3.0))
    omega = draw(st.floats(0.5, 6.0)) * np.sin(2 * np.pi * f * t + draw(st.floats(0, 3)))
    omega[rng.random(n) < 0.1] = 0.0  # some samples at standstill
    theta = np.cumsum(omega) * dt
    tau = draw(st.floats(0.5, 5.0)) * np.sin(2 * np.pi * 0.7 * f * t) + rng.normal(0, 0.3, n)
    tr = make_trace(theta, omega, tau, dt=dt)
    drag = draw(st.floats(0.0, 0.3))
    tb = draw(st.floats(0.5, 4.0))
    cur = np.array([0.0, 0.3, 0.6, 1.0])
    # saturating (a convex current map), or with a kink the wrong way (a non-convex one,
    # where PI(μ) can jump across the budget)
    shape = draw(st.sampled_from([[0.0, 0.45, 0.75, 1.0], [0.0, 0.2, 0.7, 1.0]]))
    tq = drag + (tb - drag) * np.array(shape)
    brake = MRBrake(
        id="b",
        coil_resistance_ohm=draw(st.floats(5.0, 25.0)),
        max_current_a=1.0,
        curve={"current_a": cur.tolist(), "torque_nm": tq.tolist()},
        mass_kg=1.0,
        cost_usd=10.0,
    )
    spring = (
        Spring(id="k", rate_nm_per_rad=draw(st.floats(0.5, 10.0)), mass_kg=0.1, cost_usd=1.0)
        if draw(st.booleans())
        else None
    )
    motors, stages = [], []
    for i in range(draw(st.integers(2, 6))):
        peak = float(rng.uniform(0.2, 4.0))
        cont = float(rng.uniform(0.05, 1.0) * peak) if rng.random() < 0.4 else None
        volt = float(rng.uniform(2.0, 24.0)) if rng.random() < 0.5 else None
        # a rotor inertia gives the motor a demand of its own (e + J·α)
        inertia = float(rng.uniform(1e-5, 2e-3)) if rng.random() < 0.4 else None
        motors.append(
            Motor(
                id=f"m{i}",
                peak_torque_nm=peak,
                torque_constant_nm_per_a=float(rng.uniform(0.02, 0.2)),
                resistance_ohm=float(rng.uniform(0.05, 1.5)),
                continuous_torque_nm=cont,
                voltage_v=volt,
                rotor_inertia_kg_m2=inertia,
                mass_kg=1.0,
                cost_usd=10.0,
            )
        )
        kind = rng.random()
        if kind < 0.2:  # lossy: the two sides of u = 0, left to allocate_optimal
            stages.append(Transmission(id=f"g{i}", ratio=1.0, efficiency=0.85))
        elif kind < 0.35:  # a lossless gear: covered
            stages.append(Transmission(id=f"g{i}", ratio=3.0, efficiency=1.0))
        else:
            stages.append(None)
    designs = [
        Design(spring=spring, brake=brake, motor=m, transmission=g)
        for m, g in zip(motors, stages, strict=True)
    ]
    p = AllocationProblem.build(designs[0], tr, 1.0)
    scale = float(np.mean(p.e**2))
    budget = scale * draw(st.sampled_from([1e-4, 1e-3, 1e-2, 0.1, 0.5, 2.0]))
    hint = draw(st.sampled_from([None, 1e-3, 1.0, 1e3, 1e6]))
    return designs, tr, budget, hint


@pytest.mark.slow
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=groups())
def test_group_equals_each_design_alone(case):
    """Each batched result is allocate_optimal's; the cases the batched path covers are
    covered (a motor without RMS limit and lossy stage always; a lossy stage never)."""
    designs, tr, budget, hint = case
    got = allocate_optimal_group(designs, tr, budget, mu_hint=hint)
    assert len(got) == len(designs)
    for d, r in zip(designs, got, strict=True):
        lossy = d.transmission is not None and d.transmission.efficiency < 1.0
        if lossy:
            assert r is None
            continue
        if d.motor.continuous_torque_nm is None:
            assert r is not None
        if r is None:  # an RMS limit that binds, or a budget out of reach under it
            assert d.motor.continuous_torque_nm is not None
            continue
        _same_as_alone(r, allocate_optimal(d, tr, budget), budget)


def test_solve_group_leaves_what_it_does_not_cover(simple_parts):
    """No motor and a lossy stage are left to allocate_optimal (None); a motor with rotor
    inertia (a demand of its own) is solved with the others, as it is alone."""
    spring, brake, motor = simple_parts
    rng = np.random.default_rng(5)
    n = 40
    omega = rng.normal(0.0, 2.0, n)
    tr = make_trace(np.cumsum(omega) * 0.01, omega, rng.normal(0.0, 2.0, n), dt=0.01)
    heavy = motor.model_copy(update={"id": "j", "rotor_inertia_kg_m2": 1e-3})
    lossy = Transmission(id="g", ratio=1.0, efficiency=0.8)
    designs = [
        Design(spring=spring, brake=brake),
        Design(spring=spring, brake=brake, motor=motor, transmission=lossy),
        Design(spring=spring, brake=brake, motor=motor),
        Design(spring=spring, brake=brake, motor=heavy),
    ]
    budget = 1e-2
    sols = solve_group([AllocationProblem.build(d, tr, budget) for d in designs])
    assert sols[0] is None and sols[1] is None
    results = allocate_optimal_group(designs, tr, budget)
    assert results[0] is None and results[1] is None
    for k in (2, 3):
        assert results[k] is not None
        _same_as_alone(results[k], allocate_optimal(designs[k], tr, budget), budget)


@pytest.mark.slow
@pytest.mark.parametrize("budget", [1e-4, 1e-3, 1e-2])
def test_thesis_parts_on_thesis_problems(root, budget):
    """Every thesis motor with the thesis brakes and a spring, on two thesis problems."""
    from sbwopt.catalog import load_catalogs
    from sbwopt.trace import load_trace

    cat = load_catalogs([root / "catalogs/thesis.yaml"])
    spring = next(iter(cat.springs.values()))
    covered = 0
    for brake in cat.brakes.values():
        designs = [Design(spring=spring, brake=brake, motor=m) for m in cat.motors.values()]
        for name in ("iso3888-1_48kph_run1", "highway-lane-change_97kph_run2"):
            tr = load_trace(root / f"problems/thesis/{name}.csv")
            got = allocate_optimal_group(designs, tr, budget)
            for d, r in zip(designs, got, strict=True):
                if r is None:
                    assert d.motor.continuous_torque_nm is not None
                    continue
                covered += 1
                _same_as_alone(r, allocate_optimal(d, tr, budget), budget)
    assert covered > 0


def test_group_slope_matches_finite_differences(simple_parts):
    """The batched d log PI/d log μ against a central difference of the batched PI(μ),
    for two motors (one whose bounds bind on some samples) with the linear brake."""
    from sbwopt.allocation.batched import _Motors

    spring, brake, motor = simple_parts
    weak = motor.model_copy(update={"id": "weak", "peak_torque_nm": 0.8})
    rng = np.random.default_rng(11)
    n = 50
    omega = rng.normal(0.0, 2.0, n)
    tr = make_trace(np.cumsum(omega) * 0.01, omega, rng.normal(0.0, 2.5, n), dt=0.01)
    problems = [
        AllocationProblem.build(Design(spring=spring, brake=brake, motor=m), tr, 1e-3)
        for m in (motor, weak)
    ]
    g = _Motors(problems)
    idx = np.arange(2)
    h = 1e-6
    for mu in (0.3, 3.0, 40.0):
        mus = np.full(2, mu)
        got = g.step(idx, mus).slope
        up = g.step(idx, mus * np.exp(h)).pi
        down = g.step(idx, mus * np.exp(-h)).pi
        want = (np.log(up) - np.log(down)) / (2 * h)
        assert np.all(got < 0.0)
        assert got == pytest.approx(want, rel=1e-5)


def saturating_brake(brake_id: str = "sat") -> MRBrake:
    """A 10 Ω brake with a 0.1 N·m drag whose torque saturates at 2 N·m (1 A)."""
    return MRBrake(
        id=brake_id,
        coil_resistance_ohm=10.0,
        max_current_a=1.0,
        curve={"current_a": [0.0, 0.3, 0.6, 1.0], "torque_nm": [0.1, 1.2, 1.8, 2.0]},
        mass_kg=1.0,
        cost_usd=50.0,
    )


def _four_motor_group(simple_parts, brake_model):
    """The spring, a linear or saturating brake (with drag), four motors of which two
    saturate at large multipliers, and a 60-sample random trace."""
    spring, brake, motor = simple_parts
    if brake_model == "saturating":
        brake = saturating_brake()
    motors = [
        motor.model_copy(update={"id": f"m{k}", "peak_torque_nm": pk, "resistance_ohm": r})
        for k, (pk, r) in enumerate([(3.0, 0.1), (0.5, 0.2), (0.9, 0.05), (2.0, 0.4)])
    ]
    rng = np.random.default_rng(3)
    n = 60
    omega = rng.normal(0.0, 2.0, n)
    tr = make_trace(np.cumsum(omega) * 0.01, omega, rng.normal(0.0, 2.0, n), dt=0.01)
    return spring, brake, motors, tr


@pytest.mark.parametrize("inertia", [False, True])
@pytest.mark.parametrize("brake_model", ["linear", "saturating"])
def test_group_pass_equals_each_design_alone(simple_parts, brake_model, inertia):
    """One batched pass against separable.solve_for_multiplier design by design, at
    multipliers where some motors saturate: the same minimisers, the PI and energy of
    each (from the pass's brake currents) equal p.pi and p.energy.  With ``inertia``
    the motors' rotor inertias differ, so each has a demand of its own (a row each
    in the pass's arrays)."""
    from sbwopt.allocation.batched import _Motors
    from sbwopt.allocation.separable import solve_for_multiplier

    spring, brake, motors, tr = _four_motor_group(simple_parts, brake_model)
    if inertia:
        motors = [
            m.model_copy(update={"rotor_inertia_kg_m2": j})
            for m, j in zip(motors, [0.0, 2e-3, 5e-3, 1e-2], strict=True)
        ]
    problems = build_group([Design(spring=spring, brake=brake, motor=m) for m in motors], tr, 1e-3)
    g = _Motors(problems)
    assert g.per_motor is inertia
    if inertia:  # the demands differ by J·α, α the handwheel's acceleration
        assert not np.array_equal(problems[0].e, problems[3].e)
    idx = np.arange(len(motors))
    for mu in (0.05, 2.0, 300.0):
        got = g.step(idx, np.full(len(motors), mu))
        kinds = np.zeros(3, int)  # saturated pairs at the brake's drag, one segment, more
        for j, p in enumerate(problems):
            m, t = solve_for_multiplier(p, mu)
            at = ((t <= p.t_lo) | (t >= p.t_hi))[g.perm]
            a0, a1 = g.n_off, g.n_off + g.n_one
            kinds += [at[:a0].sum(), at[a0:a1].sum(), at[a1:].sum()]
            m_j, t_j = got.m[j, g.inv], got.t[j, g.inv]
            assert m_j == pytest.approx(m, rel=1e-12, abs=1e-12)
            assert t_j == pytest.approx(t, rel=1e-12, abs=1e-12)
            assert got.pi[j] == pytest.approx(p.pi(m, t), rel=1e-12)
            e_pass = g.energy_p(idx[j : j + 1], got.ib[j : j + 1], got.t[j : j + 1])[0]
            assert e_pass == pytest.approx(p.energy(m, t), rel=1e-12)
        if mu == 300.0 and not inertia:  # every kind of the three-regime pairs is exercised
            want = [True, False, True] if brake_model == "saturating" else [True, True, False]
            assert list(kinds > 0) == want


def test_a_binding_rms_limit_is_left_to_allocate_optimal():
    """An expensive brake (200 Ω) and a cheap motor: for B = 0.2 the energy-optimal split
    asks more motor RMS than its 1 N·m, and the least error under the limit still meets
    the budget, so the answer needs the RMS multiplier (None here); for B = 0.4 the
    limit does not bind and the batched result is allocate_optimal's."""
    brake = MRBrake(
        id="b",
        coil_resistance_ohm=200.0,
        max_current_a=1.0,
        curve={"current_a": [0.0, 1.0], "torque_nm": [0.0, 2.0]},
        mass_kg=1.0,
        cost_usd=50.0,
    )
    motor = Motor(
        id="m",
        peak_torque_nm=3.0,
        torque_constant_nm_per_a=0.05,
        resistance_ohm=0.1,
        continuous_torque_nm=1.0,
        mass_kg=1.0,
        cost_usd=1.0,
    )
    rng = np.random.default_rng(5)
    n = 40
    omega = rng.normal(0.0, 2.0, n)
    tr = make_trace(np.cumsum(omega) * 0.01, omega, rng.normal(0.0, 2.0, n), dt=0.01)
    d = Design(brake=brake, motor=motor)
    alone = allocate_optimal(d, tr, 0.2)
    assert alone.pi_budget_met
    assert alone.metrics.rms_motor_torque_nm == pytest.approx(1.0, rel=1e-9)
    assert allocate_optimal_group([d], tr, 0.2) == [None]
    loose = allocate_optimal_group([d], tr, 0.4)[0]
    assert loose is not None and loose.metrics.rms_motor_torque_nm < 0.99
    _same_as_alone(loose, allocate_optimal(d, tr, 0.4), 0.4)


def _least_error_every_segment(p):
    """The least-error split tried on every segment of the map (the brute force)."""
    from sbwopt.allocation.separable import least_error_candidates

    lo_tot, hi_tot = p.total_bounds()
    f, m_c, t_c = least_error_candidates(
        p, np.clip(p.e, lo_tot, hi_tot)[:, None], p.t_lo[:, None], p.t_hi[:, None], p.alpha
    )
    k = np.argmin(f, axis=1)[:, None]
    t_c = np.broadcast_to(t_c, m_c.shape)
    return np.take_along_axis(m_c, k, axis=1)[:, 0], np.take_along_axis(t_c, k, axis=1)[:, 0]


def least_error_group(
    simple_parts, torque, inertia: bool, n: int = 80, rest_every: int = 0, current_a=None
):
    """Three motors (0.3, 0.6 and 1.5 N·m peak; with ``inertia`` rotor inertias 0, 3e-3
    and 1e-2 kg·m²) on a 10 Ω brake of the curve ``torque`` at ``current_a`` (evenly
    spaced up to 1 A by default), on a random trace of ``n`` samples (every ``rest_every``-th at rest):
    the group's problems at a budget of 1e-3, and the trace."""
    spring, _, motor = simple_parts
    brake = MRBrake(
        id="b",
        coil_resistance_ohm=10.0,
        max_current_a=1.0,
        curve={
            "current_a": np.linspace(0.0, 1.0, len(torque)).tolist()
            if current_a is None
            else current_a,
            "torque_nm": torque,
        },
        mass_kg=1.0,
        cost_usd=50.0,
    )
    motors = [
        motor.model_copy(
            update={
                "id": f"m{k}",
                "peak_torque_nm": pk,
                "resistance_ohm": r,
                "rotor_inertia_kg_m2": j if inertia else None,
            }
        )
        for k, (pk, r, j) in enumerate([(0.3, 0.1, 0.0), (0.6, 0.4, 3e-3), (1.5, 0.05, 1e-2)])
    ]
    rng = np.random.default_rng(8)
    omega = rng.normal(0.0, 2.0, n)
    if rest_every:
        omega[::rest_every] = 0.0
    tr = make_trace(np.cumsum(omega) * 0.01, omega, rng.normal(0.0, 3.0, n), dt=0.01)
    designs = [Design(spring=spring, brake=brake, motor=m) for m in motors]
    return build_group(designs, tr, 1e-3), tr


@pytest.mark.parametrize("inertia", [False, True])
@pytest.mark.parametrize("curve", ["saturating", "s-shaped"])
def test_group_least_error_equals_each_design_alone(simple_parts, curve, inertia):
    """The least-error split on the candidate segments only (a saturating map: the
    energy rises past max(L, m_lo, s·T)), for a group (least_error_rows, with a
    demand row per motor where rotor inertias differ) and design by design
    (least_error), against the split tried on every segment: per sample the same
    total torque and the same least energy."""
    from sbwopt.allocation.separable import least_error, least_error_rows

    torque = [0.1, 1.2, 1.8, 2.0] if curve == "saturating" else [0.1, 0.4, 1.6, 2.0]
    problems, tr = least_error_group(simple_parts, torque, inertia, current_a=[0.0, 0.3, 0.6, 1.0])
    assert np.array_equal(problems[0].e, problems[2].e) is not inertia
    m, t = least_error_rows(
        problems[0],
        np.stack([p.t_lo for p in problems]),
        np.stack([p.t_hi for p in problems]),
        np.array([p.alpha for p in problems]),
        np.stack([p.e for p in problems]),
    )
    for j, p in enumerate(problems):
        m_want, t_want = _least_error_every_segment(p)
        total_want = p.s * m_want + t_want
        i_want = p.brake_current(m_want)
        e_want = p.r_brake * i_want**2 + p.alpha * t_want**2
        for m_got, t_got in ((m[j], t[j]), least_error(p)):
            assert p.s * m_got + t_got == pytest.approx(total_want, abs=1e-12)
            i_got = p.brake_current(m_got)
            e_got = p.r_brake * i_got**2 + p.alpha * t_got**2
            assert e_got == pytest.approx(e_want, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("brake_model", ["linear", "saturating"])
def test_piece_model_root_lands_on_the_aim(simple_parts, brake_model):
    """The piece model through one pass (the sums of c² per kind, energy weight and
    segment) is exact on the piece: where no sample changes regime between the pass's
    μ and the model's root, a pass at the root gives PI = B·(1 − 1e-14) to 1e-12,
    saturated motors and the trapezoid's half-weight ends included; where the
    saturated samples alone exceed the budget the piece has no root (NaN)."""
    from sbwopt.allocation.batched import _Motors

    spring, brake, motors, tr = _four_motor_group(simple_parts, brake_model)
    budget = 2.5  # every motor reaches it, the weak ones saturated on many samples
    problems = build_group(
        [Design(spring=spring, brake=brake, motor=m) for m in motors], tr, budget
    )
    g = _Motors(problems)
    idx = np.arange(len(motors))

    def regimes(got):
        lo, hi = g.t_lo_p[idx], g.t_hi_p[idx]
        at_knot = np.isin(got.m, g.knots) | (got.m == g.m_lo)
        return (got.t > lo) & (got.t < hi), at_knot

    answer = np.array([sol.multiplier for sol in solve_group(problems)])
    assert np.all(np.isfinite(answer) & (answer > 0.0))
    landed = 0
    far = np.full(len(motors), 30.0)
    for mu, near in ((answer * 0.998, True), (answer * 1.003, True), (far, False)):
        got = g.step(idx, mu, model=True)
        assert got.sums is not None
        roots = g.piece_roots(got.sums, idx, mu, got.pi)
        # the saturated samples' residuals are constants on the piece: where they
        # alone exceed the budget, the piece has no root
        floor = got.sums[:, 2].sum(axis=(1, 2)) / tr.n
        assert not np.any(np.isfinite(roots) & (floor >= budget))
        if near:  # next to the answer, the piece holds the root
            assert np.all(np.isfinite(roots))
        again = g.step(idx, np.exp(np.where(np.isfinite(roots), roots, 0.0)))
        before, after = regimes(got), regimes(again)
        for j in np.flatnonzero(np.isfinite(roots)):
            if all(np.array_equal(x[j], y[j]) for x, y in zip(before, after, strict=True)):
                assert again.pi[j] == pytest.approx(budget * (1 - 1e-14), rel=1e-12)
                landed += 1
    assert landed >= 4  # most motors keep their regimes between the pass and the root
