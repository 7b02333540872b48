"""Group evaluation: the vectorised heuristic path equals design-by-design allocation."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import make_trace

from sbwopt.allocation import allocate_heuristic, allocate_optimal
from sbwopt.allocation.ratings import exceeds, motor_loads
from sbwopt.catalog import load_catalogs
from sbwopt.components import Motor
from sbwopt.design import Design
from sbwopt.metrics import METRIC_NAMES, aggregate_metrics
from sbwopt.search.evaluate import AllocationSpec, evaluate_group
from sbwopt.trace import load_trace


@pytest.fixture(scope="module")
def setting():
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    cat = load_catalogs([root / "catalogs/thesis.yaml"])
    traces = [
        load_trace(root / "problems/thesis" / f)
        for f in ("iso3888-1_48kph_run1.csv", "highway-lane-change_97kph_run2.csv")
    ]
    extra = [
        Motor(
            id="rms",
            peak_torque_nm=9.0,
            torque_constant_nm_per_a=0.06,
            resistance_ohm=0.1,
            continuous_torque_nm=0.5,
            mass_kg=1.0,
            cost_usd=10.0,
        ),
        Motor(
            id="volt",
            peak_torque_nm=9.0,
            torque_constant_nm_per_a=0.06,
            resistance_ohm=0.5,
            voltage_v=2.0,
            mass_kg=1.0,
            cost_usd=10.0,
        ),
    ]
    return cat, traces, [None, *cat.motors.values(), *extra]


@pytest.mark.parametrize(
    "parts",
    [
        (None, None),
        ("spring-0.102", None),
        (None, "LORD-RD-2069-01"),
        ("spring-0.102", "LORD-RD-2069-01"),
    ],
)
def test_vectorised_heuristic_equals_one_by_one(setting, parts):
    cat, traces, motors = setting
    spring = cat.spring(parts[0]) if parts[0] else None
    brake = cat.brake(parts[1]) if parts[1] else None
    weights = [1.0, 3.0]
    got = evaluate_group(
        spring, brake, motors, range(len(motors)), traces, weights, AllocationSpec("heuristic")
    )
    pairs = [(i, m) for i, m in enumerate(motors) if not (spring is brake is m is None)]
    assert [e.index for e in got] == [i for i, _ in pairs]
    for ev, (_, motor) in zip(got, pairs, strict=True):
        design = Design(spring=spring, brake=brake, motor=motor)
        results = [allocate_heuristic(design, tr) for tr in traces]
        want = aggregate_metrics([r.metrics for r in results], weights).to_dict()
        for name in METRIC_NAMES:
            assert ev.metrics[name] == pytest.approx(want[name], rel=1e-12, abs=1e-12), name
        assert ev.rated == all(r.feasible for r in results)
        assert (len(ev.violations) > 0) == (not ev.rated)


def test_optimal_group_equals_one_by_one(setting):
    cat, traces, motors = setting
    spring, brake = cat.spring("spring-0.102"), cat.brake("LORD-RD-2069-01")
    got = evaluate_group(
        spring, brake, motors[:4], range(4), traces, [1.0, 1.0], AllocationSpec("optimal", 1e-3)
    )
    for ev, motor in zip(got, motors[:4], strict=True):
        design = Design(spring=spring, brake=brake, motor=motor)
        e = np.mean([allocate_optimal(design, tr, 1e-3).metrics.energy_j for tr in traces])
        assert ev.metrics["energy_j"] == pytest.approx(e, rel=1e-6)


def test_motor_loads_by_hand():
    """τ = (1, −2) N·m, ω = (10, 20) rad/s; K_t 0.1 and 0.2 N·m/A, R 0.5 and 1 Ω, K_e 0.05, 0.2.

    Terminal voltage |R·i − K_e·ω| (i = τ/K_t; the motor's own current is −i):
    motor 1 |0.5·10 − 0.05·10| = 4.5, |0.5·(−20) − 0.05·20| = 11 → 11 V;
    motor 2 |1·5 − 0.2·10| = 3, |1·(−10) − 0.2·20| = 14 → 14 V.  The first sample
    (τ·ω > 0) is back-driven, so the back-EMF lowers the voltage the drive needs.
    """
    tau = np.array([1.0, -2.0])
    kt = np.array([0.1, 0.2])
    peak, rms, volts = motor_loads(
        tau, tau[None, :] / kt[:, None], np.array([0.5, 1.0]), np.array([0.05, 0.2]), [10.0, 20.0]
    )
    assert peak == 2.0
    assert rms == pytest.approx(np.sqrt(2.5), rel=1e-15)
    np.testing.assert_allclose(volts, [11.0, 14.0], rtol=1e-14)


def test_one_rating_tolerance_in_both_paths():
    """A demand peaking at 2 N·m, served by the motor alone: a rating 0.5e-9 below the peak
    is within the relative tolerance RATING_RTOL = 1e-9 and 2e-9 below it is not, both in
    the one-design check and in the search's evaluation of a group of motors."""
    tr = make_trace([0.0, 0.1, 0.2, 0.3], [1.0, 1.0, 1.0, 1.0], [0.5, 2.0, -1.0, 0.0])

    def motor(name, peak):
        return Motor(
            id=name,
            peak_torque_nm=peak,
            torque_constant_nm_per_a=0.05,
            resistance_ohm=0.2,
            mass_kg=1.0,
            cost_usd=1.0,
        )

    motors = [motor("inside", 2.0 / (1 + 0.5e-9)), motor("outside", 2.0 / (1 + 2e-9))]
    one_by_one = [allocate_heuristic(Design(motor=m), tr).feasible for m in motors]
    grouped = evaluate_group(
        None, None, motors, range(2), [tr], [1.0], AllocationSpec("heuristic")
    )
    assert one_by_one == [True, False]
    assert [e.rated for e in grouped] == [True, False]
    assert "peak torque 2.000 N·m" in grouped[1].violations[0]
    assert exceeds(2.0, 2.0 / (1 + 2e-9)) and not exceeds(2.0, 2.0 / (1 + 0.5e-9))


def _one_by_one(design, traces, weights):
    results = [allocate_heuristic(design, tr) for tr in traces]
    return aggregate_metrics([r.metrics for r in results], weights).to_dict(), results


@pytest.mark.parametrize("brake_stage", [None, "G4"])
def test_heuristic_group_with_transmissions_equals_one_by_one(setting, brake_stage):
    """Motors behind transmissions (and, in one case, the brake behind one) in the same group
    as direct motors: every design gets what allocating it alone gives, in group order,
    with its transmission's id, ratio, cost and mass."""
    from sbwopt.components import Transmission
    from sbwopt.search.space import Drive, design_of

    cat, traces, _ = setting
    weights = [1.0, 3.0]
    g4 = Transmission(id="G4", ratio=4.0, efficiency=0.9, friction_nm=0.02, cost_usd=30.0)
    g2 = Transmission(id="G2", ratio=2.0, efficiency=1.0, input_inertia_kg_m2=1e-5, mass_kg=0.2)
    m25, m35 = cat.motor("BN34-25EN-01LH"), cat.motor("BN34-35EN-01LH")
    # a direct motor with a lossy drive and standby power (the vectorised path's supply
    # energy), and one with rotor inertia (vectorised with the geared ones)
    lossy = Motor(
        id="lossy",
        peak_torque_nm=9.0,
        torque_constant_nm_per_a=0.06,
        back_emf_v_s_per_rad=0.05,
        resistance_ohm=0.2,
        drive_efficiency=0.85,
        standby_power_w=2.0,
        mass_kg=1.0,
        cost_usd=10.0,
    )
    heavy = Motor(
        id="heavy",
        peak_torque_nm=9.0,
        torque_constant_nm_per_a=0.06,
        resistance_ohm=0.2,
        rotor_inertia_kg_m2=1e-4,
        mass_kg=1.0,
        cost_usd=10.0,
    )
    options = [None, m25, Drive(m25, g4), Drive(m25, g2), m35, Drive(m35, g4), lossy, heavy]
    spring = cat.spring("spring-0.102")
    brake = cat.brake("LORD-RD-2069-01")
    brake_option = brake if brake_stage is None else Drive(brake, g4)
    got = evaluate_group(
        spring, brake_option, options, range(10, 18), traces, weights, AllocationSpec("heuristic")
    )
    assert [e.index for e in got] == list(range(10, 18))
    for ev, option in zip(got, options, strict=True):
        design = design_of(spring, brake_option, option)
        want, results = _one_by_one(design, traces, weights)
        assert ev.design_id == design.design_id
        assert ev.transmission_id == design.transmission_id
        assert ev.transmission_ratio == design.transmission_ratio or option is None
        for name in METRIC_NAMES:
            assert ev.metrics[name] == pytest.approx(want[name], rel=1e-12, abs=1e-12), name
        assert ev.rated == all(r.feasible for r in results)
    ids = [(e.design_id, e.transmission_id, e.transmission_ratio) for e in got]
    b = "LORD-RD-2069-01" if brake_stage is None else "LORD-RD-2069-01@G4"
    assert ids[1:6] == [
        (f"spring-0.102+{b}+BN34-25EN-01LH", "direct", 1.0),
        (f"spring-0.102+{b}+BN34-25EN-01LH@G4", "G4", 4.0),
        (f"spring-0.102+{b}+BN34-25EN-01LH@G2", "G2", 2.0),
        (f"spring-0.102+{b}+BN34-35EN-01LH", "direct", 1.0),
        (f"spring-0.102+{b}+BN34-35EN-01LH@G4", "G4", 4.0),
    ]
    assert ids[0][1] == "" and np.isnan(ids[0][2])
    extra = 30.0 if brake_stage else 0.0
    assert got[2].metrics["cost_usd"] == pytest.approx(1 + 50 + 200 + 30 + extra)
    assert got[3].metrics["mass_kg"] == pytest.approx(
        design_of(spring, brake_option, options[3]).mass_kg
    )
    # the lossy drive: supply energy above the copper energy by at least standby × duration
    duration = np.mean([tr.dt_s * (tr.n - 1) for tr in traces])
    assert got[6].metrics["supply_energy_j"] > got[6].metrics["energy_j"] + 2.0 * duration * 0.99


@pytest.mark.parametrize("strategy", ["heuristic", "optimal"])
def test_group_with_a_handwheel_inertia_equals_one_by_one(setting, strategy):
    """The group subtracts J_hw·α once; every design, vectorised (direct motors) or on its
    own (geared), gets what ``allocate(..., handwheel_inertia_kg_m2=J_hw)`` gives it."""
    from sbwopt.allocation import allocate
    from sbwopt.components import Transmission
    from sbwopt.search.space import Drive, design_of

    cat, traces, _ = setting
    weights = [1.0, 3.0]
    j_hw = 0.02
    g3 = Transmission(id="G3", ratio=3.0, efficiency=0.9, backlash_deg=0.25)
    m25, m35 = cat.motor("BN34-25EN-01LH"), cat.motor("BN34-35EN-01LH")
    options = [None, m25, Drive(m25, g3), m35]
    spring, brake = cat.spring("spring-0.102"), cat.brake("LORD-RD-2069-01")
    pi = None if strategy == "heuristic" else 1e-3
    spec = AllocationSpec(strategy, pi, handwheel_inertia_kg_m2=j_hw)
    got = evaluate_group(spring, brake, options, range(4), traces, weights, spec)
    bare = evaluate_group(
        spring, brake, options, range(4), traces, weights, AllocationSpec(strategy, pi)
    )
    for ev, ev0, option in zip(got, bare, options, strict=True):
        design = design_of(spring, brake, option)
        results = [
            allocate(design, tr, strategy, pi, handwheel_inertia_kg_m2=j_hw) for tr in traces
        ]
        want = aggregate_metrics([r.metrics for r in results], weights).to_dict()
        for name in METRIC_NAMES:
            assert ev.metrics[name] == pytest.approx(want[name], rel=1e-9, abs=1e-12), name
        assert ev.rated == all(r.feasible for r in results)
        assert ev.metrics["pi_nm2"] != ev0.metrics["pi_nm2"]  # the rim changes the allocation
    assert [e.metrics["backlash_deg"] for e in got] == [0.0, 0.0, 0.25, 0.0]


def _reference(design, traces, weights):
    """What allocating a design alone on every problem gives: metrics, statuses, sentences."""
    from sbwopt.allocation import allocate

    results = [allocate(design, tr, "heuristic") for tr in traces]
    metrics = aggregate_metrics([r.metrics for r in results], weights).to_dict()
    statuses = tuple(r.status for r in results)
    violations = tuple(
        f"{tr.name}: {v}" for tr, r in zip(traces, results, strict=True) for v in r.violations
    )
    return metrics, statuses, violations, all(r.feasible for r in results)


def _rating_breakers():
    """Motors and transmissions that each break one rating on the thesis runs."""
    from sbwopt.components import Transmission
    from sbwopt.search.space import Drive

    def motor(name, **kw):
        base = dict(
            peak_torque_nm=9.0,
            torque_constant_nm_per_a=0.06,
            resistance_ohm=0.2,
            mass_kg=1.0,
            cost_usd=10.0,
        )
        base.update(kw)
        return Motor(id=name, **base)

    ok = motor("ok")
    small = motor("small-peak", peak_torque_nm=0.3)
    hot = motor("hot", continuous_torque_nm=0.2)
    low_v = motor("low-volt", voltage_v=0.5)
    all_three = motor("all-three", peak_torque_nm=0.3, continuous_torque_nm=0.2, voltage_v=0.5)
    heavy = motor("heavy", rotor_inertia_kg_m2=2e-4, continuous_torque_nm=0.1)
    weak_out = Transmission(id="weak-out", ratio=3.0, efficiency=0.9, max_output_torque_nm=0.4)
    weak_rms = Transmission(
        id="weak-rms", ratio=2.0, efficiency=1.0, friction_nm=0.05, continuous_output_torque_nm=0.1
    )
    unit = Transmission(
        id="unit", ratio=1.0, efficiency=1.0, max_output_torque_nm=0.4, backlash_deg=0.5
    )
    return [
        None,
        ok,
        small,
        hot,
        low_v,
        all_three,
        heavy,
        Drive(ok, weak_out),
        Drive(ok, weak_rms),
        Drive(small, weak_out),
        Drive(ok, unit),
    ]


@pytest.mark.parametrize(
    "parts",
    [(None, None), ("spring-0.102", None), (None, "brake"), ("spring-0.102", "geared-brake")],
)
def test_vectorised_ratings_and_messages_equal_one_by_one(setting, parts):
    """Every rating broken in turn (peak, RMS, voltage, a transmission's output peak and RMS,
    several at once), direct and geared, with and without spring and brake: the group gives
    each design the metrics (1e-9 relative), statuses, sentences and ``rated`` of allocating
    it alone."""
    from sbwopt.components import Transmission
    from sbwopt.search.space import Drive, design_of

    cat, traces, _ = setting
    weights = [2.0, 1.0]
    spring = cat.spring(parts[0]) if parts[0] else None
    brake = None
    if parts[1] == "brake":
        brake = cat.brake("LORD-RD-2069-01")
    elif parts[1] == "geared-brake":
        g = Transmission(id="Gb", ratio=2.0, efficiency=0.95, friction_nm=0.03)
        brake = Drive(cat.brake("LORD-RD-2069-01"), g)
    options = _rating_breakers()
    got = evaluate_group(
        spring, brake, options, range(len(options)), traces, weights, AllocationSpec("heuristic")
    )
    pairs = [o for o in options if not (spring is None and brake is None and o is None)]
    assert len(got) == len(pairs)
    broken = 0
    for ev, option in zip(got, pairs, strict=True):
        design = design_of(spring, brake, option)
        metrics, statuses, violations, rated = _reference(design, traces, weights)
        for name in METRIC_NAMES:
            assert ev.metrics[name] == pytest.approx(metrics[name], rel=1e-9, abs=1e-15), name
        assert ev.statuses == statuses
        assert ev.violations == violations, design.design_id
        assert ev.rated == rated
        broken += not rated
    assert broken >= 6  # the breakers do break their ratings
    kinds = " ".join(v for ev in got for v in ev.violations)
    for fragment in (
        "peak torque",
        "RMS torque",
        "terminal voltage",
        "output torque",
        "RMS output",
    ):
        assert fragment in kinds


def test_a_non_finite_design_in_a_group_says_so_like_one_by_one(setting):
    """A motor built without validation with K_t = 1e-300 N·m/A: i = τ/K_t ~ 1e300 A and R·i²
    overflows to inf, so its record says ``non_finite`` and names the metrics as allocating it
    alone does; the group's other designs keep their ``ok``."""
    cat, traces, _ = setting
    tr = traces[0]
    tiny = Motor.model_construct(
        id="tiny-kt",
        peak_torque_nm=1e308,
        torque_constant_nm_per_a=1e-300,
        resistance_ohm=1.0,
        mass_kg=1.0,
        cost_usd=1.0,
    )
    brake = cat.brake("LORD-RD-2069-01")
    options = [None, tiny, cat.motor("BN34-25EN-01LH")]
    got = evaluate_group(None, brake, options, range(3), [tr], [1.0], AllocationSpec("heuristic"))
    for ev, motor in zip(got, options, strict=True):
        metrics, statuses, violations, rated = _reference(
            Design(brake=brake, motor=motor), [tr], [1.0]
        )
        assert ev.statuses == statuses
        assert ev.violations == violations
        assert ev.rated == rated
        for name in METRIC_NAMES:
            assert ev.metrics[name] == pytest.approx(metrics[name], rel=1e-9, nan_ok=True), name
    assert got[1].statuses == ("non_finite",) and not got[1].rated
    assert "is not a finite number" in got[1].violations[-1]
    assert got[0].statuses == got[2].statuses == ("ok",)


def test_metric_arrays_aggregate_as_aggregate_metrics():
    """Weighted means, the weighted RMS, maxima and the design's own cost, mass and backlash,
    for random metrics with a zero weight, a zero RMS row, an inf and a NaN: the array
    aggregation equals aggregate_metrics design by design."""
    from sbwopt.metrics import Metrics
    from sbwopt.search.evaluate import aggregate_metric_arrays

    rng = np.random.default_rng(3)
    values = rng.uniform(0.0, 5.0, size=(6, 4, len(METRIC_NAMES)))
    rms = METRIC_NAMES.index("rms_motor_torque_nm")
    values[1, :, rms] = 0.0
    values[2, 1, METRIC_NAMES.index("energy_j")] = np.inf
    values[3, 2, METRIC_NAMES.index("peak_motor_torque_nm")] = np.nan
    values[4, 3, rms] = np.inf
    values[5, 0, rms] = 1e300  # the scaled RMS must not overflow
    for weights in ([1.0, 0.0, 2.0, 0.5], [1.0, 1.0, 1.0, 1.0]):
        got = aggregate_metric_arrays(values, weights)
        for k in range(values.shape[0]):
            items = [Metrics(**dict(zip(METRIC_NAMES, row, strict=True))) for row in values[k]]
            want = aggregate_metrics(items, weights)
            for j, name in enumerate(METRIC_NAMES):
                assert got[k, j] == pytest.approx(want[name], rel=1e-13, nan_ok=True), (k, name)
    with pytest.raises(ValueError):
        aggregate_metric_arrays(values, [1.0, -1.0, 1.0, 1.0])


def test_a_group_reports_progress_per_chunk_with_the_same_results(setting, monkeypatch):
    """With chunks of 16 motors (the least), a group of 42 options reports 16, 16, 10
    designs as they finish, and its records are those of the unchunked group."""
    import sbwopt.search.evaluate as ev_mod
    from sbwopt.components import Transmission
    from sbwopt.search.space import Drive

    cat, traces, motors = setting
    g3 = Transmission(id="G3", ratio=3.0, efficiency=0.9)
    options = list(motors) * 5 + [Drive(m, g3) for m in motors if m is not None] * 3
    options = options[:42]
    spring, brake = cat.spring("spring-0.102"), cat.brake("LORD-RD-2069-01")
    spec = AllocationSpec("heuristic")
    whole = evaluate_group(spring, brake, options, range(42), traces, [1.0, 1.0], spec)
    monkeypatch.setattr(ev_mod, "_CHUNK_SAMPLES", 1)
    seen: list[int] = []
    chunked = evaluate_group(
        spring, brake, options, range(42), traces, [1.0, 1.0], spec, progress=seen.append
    )
    assert seen == [16, 16, 10]
    assert [e.to_row() for e in chunked] == [e.to_row() for e in whole]


def test_optimal_group_reports_progress_per_design(setting):
    cat, traces, motors = setting
    seen: list[int] = []
    got = evaluate_group(
        cat.spring("spring-0.102"),
        cat.brake("LORD-RD-2069-01"),
        motors[:3],
        range(3),
        traces[:1],
        [1.0],
        AllocationSpec("optimal", 1e-3),
        progress=seen.append,
    )
    assert seen == [1, 1, 1] and len(got) == 3
