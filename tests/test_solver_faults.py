"""Solver faults and overflow: a design that cannot be solved is a status, never the end.

The RMS-limited cases use the catalogue's maxon-323772 (continuous torque
0.387 N·m) with the maxcess-GBA-24V powder brake (0.09 N·m off-state drag):
the PI budget is out of reach, and the least-error allocation under the RMS
limit is checked against an independent convex solve (cvxpy + Clarabel).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from conftest import make_trace
from hypothesis import given, settings
from hypothesis import strategies as st

from sbwopt.allocation import AllocationResult, allocate_optimal, nlp
from sbwopt.allocation.problem import AllocationProblem
from sbwopt.catalog import load_catalogs
from sbwopt.design import Design
from sbwopt.errors import SolverError
from sbwopt.metrics import METRIC_NAMES, aggregate_metrics, compute_metrics
from sbwopt.search import evaluate
from sbwopt.search.evaluate import AllocationSpec, evaluate_group
from sbwopt.trace import load_trace

ROOT = Path(__file__).resolve().parents[1]
CATALOGS = [
    ROOT / "catalogs/thesis.yaml",
    ROOT / "catalogs/real-parts.yaml",
    ROOT / "catalogs/real-motors.csv",
]
RUN2 = ROOT / "problems/thesis/iso3888-1_64kph_run2.csv"
MAXON, GBA = "maxon-323772", "maxcess-GBA-24V"


@pytest.fixture(scope="module")
def cat():
    return load_catalogs(CATALOGS)


@pytest.fixture(scope="module")
def sine64(tmp_path_factory):
    """A 5 s, 40°, 0.4 Hz handwheel sine at 64 km/h from ``sbwopt simulate``."""
    from sbwopt.cli import main

    path = tmp_path_factory.mktemp("sine") / "sine64.csv"
    assert (
        main(
            [
                "simulate",
                "--manoeuvre",
                "sine",
                "--speed-kph",
                "64",
                "--duration-s",
                "5",
                "-o",
                str(path),
            ]
        )
        == 0
    )
    return path


def least_error_by_clarabel(p: AllocationProblem) -> float:
    """Least PI under every bound and the RMS limit: the convex QCQP solved by Clarabel."""
    import cvxpy as cp

    m = cp.Variable(p.n)
    t = cp.Variable(p.n)
    # as second-order cones (the squared forms leave Clarabel inaccurate here)
    cons = [
        m >= p.m_lo,
        m <= p.m_hi,
        t >= p.t_lo,
        t <= p.t_hi,
        cp.norm(t, 2) <= np.sqrt(p.n) * p.rms_limit_nm,
    ]
    prob = cp.Problem(cp.Minimize(cp.norm(p.e - cp.multiply(p.s, m) - t, 2)), cons)
    prob.solve(solver=cp.CLARABEL)
    assert prob.status == cp.OPTIMAL
    return float(prob.value) ** 2 / p.n


def _catalog_args(*extra: str) -> list[str]:
    out: list[str] = []
    for c in CATALOGS[1:]:
        out += ["--catalog", str(c)]
    return out + list(extra)


# ------------------------------------------------------------------ RMS-limited, out of reach
@pytest.mark.slow
@pytest.mark.parametrize("pi_max", ["1", "0"])
def test_rms_limited_sine_allocates_the_least_error(guarded_cli, cat, sine64, pi_max):
    res = guarded_cli(
        [
            "allocate",
            sine64,
            *_catalog_args(
                "--motor",
                MAXON,
                "--brake",
                GBA,
                "--strategy",
                "optimal",
                "--pi-max",
                pi_max,
                "--json",
            ),
        ]
    )
    assert res.status == 0, res.err
    d = json.loads(res.out)
    assert d["status"] == "optimal" and d["feasible"] is True and d["pi_budget_met"] is False
    assert d["rms_motor_torque_nm"] <= 0.387 * (1 + 1e-9)
    p = AllocationProblem.build(
        Design(brake=cat.brake(GBA), motor=cat.motor(MAXON)), load_trace(sine64), 0.0
    )
    want = least_error_by_clarabel(p)
    assert d["pi_nm2"] > float(pi_max)
    assert d["pi_nm2"] == pytest.approx(want, rel=1e-7)


def test_pi_max_zero_on_iso3888_run2_is_the_least_error(cat):
    design = Design(brake=cat.brake(GBA), motor=cat.motor(MAXON))
    tr = load_trace(RUN2)
    r = allocate_optimal(design, tr, 0.0)
    assert r.status == "optimal" and r.feasible and r.pi_budget_met is False
    assert r.metrics.rms_motor_torque_nm <= 0.387 * (1 + 1e-9)
    want = least_error_by_clarabel(AllocationProblem.build(design, tr, 0.0))
    assert r.metrics.pi_nm2 == pytest.approx(want, rel=1e-7)
    # the allocation the fast path finds just above that PI costs no more energy
    near = allocate_optimal(design, tr, r.metrics.pi_nm2 * 1.001)
    assert near.pi_budget_met and near.metrics.energy_j <= r.metrics.energy_j


def test_rms_limited_study_group_evaluates_every_design(cat, sine64):
    motors = [cat.motor(MAXON), cat.motor("BN34-25EN-01LH"), None]
    traces = [load_trace(sine64), load_trace(RUN2)]
    got = evaluate_group(
        None, cat.brake(GBA), motors, [0, 1, 2], traces, [1.0, 1.0], AllocationSpec("optimal", 0.0)
    )
    assert [e.motor_id for e in got] == [MAXON, "BN34-25EN-01LH", ""]
    for ev in got:
        assert set(ev.statuses) == {"optimal"} and ev.pi_budget_met is False
        assert np.isfinite(ev.metrics["pi_nm2"]) and np.isfinite(ev.metrics["energy_j"])
    assert got[0].metrics["rms_motor_torque_nm"] <= 0.387 * (1 + 1e-9)


# ---------------------------------------------------------------------- IPOPT does not finish
@pytest.mark.parametrize(
    "option, value, word",
    [
        ("ipopt.max_iter", 1, "Maximum_Iterations_Exceeded"),
        ("ipopt.max_wall_time", 1e-9, "time_limit"),
    ],
)
def test_unfinished_solve_is_the_status_of_an_infeasible_result(
    monkeypatch, simple_parts, option, value, word
):
    _, brake, motor = simple_parts
    monkeypatch.setitem(nlp.IPOPT_OPTIONS, option, value)
    tr = make_trace([0, 0.1, 0.2, 0.1], [1, 1, -1, 1], [0.0, 1.0, 1.0, 0.0])
    r = allocate_optimal(Design(brake=brake, motor=motor), tr, 0.05, method="casadi")
    assert r.status == f"solver_failed:{word}"
    assert r.feasible is False and r.pi_budget_met is False
    assert any("IPOPT did not finish" in v for v in r.violations)
    assert np.isfinite(r.metrics.pi_nm2) and np.isfinite(r.metrics.energy_j)


def test_allocate_reports_an_unfinished_solve_and_exits_0(guarded_cli, monkeypatch, sine64):
    monkeypatch.setitem(nlp.IPOPT_OPTIONS, "ipopt.max_iter", 1)
    res = guarded_cli(
        [
            "allocate",
            sine64,
            *_catalog_args(
                "--motor",
                MAXON,
                "--brake",
                GBA,
                "--strategy",
                "optimal",
                "--pi-max",
                "10",
                "--method",
                "casadi",
                "--json",
            ),
        ]
    )
    assert res.status == 0, res.err
    d = json.loads(res.out)
    assert d["status"] == "solver_failed:Maximum_Iterations_Exceeded"
    assert d["feasible"] is False and d["pi_budget_met"] is False
    lines = res.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("warning: ") and "--pi-max" not in lines[0]


def test_unfinished_solves_in_a_group_are_per_design_statuses(monkeypatch, cat, sine64):
    monkeypatch.setitem(nlp.IPOPT_OPTIONS, "ipopt.max_iter", 1)
    tr = load_trace(sine64)
    got = evaluate_group(
        None,
        cat.brake(GBA),
        [cat.motor(MAXON), None],
        [0, 1],
        [tr],
        [1.0],
        AllocationSpec("optimal", 10.0, method="casadi"),
    )
    assert len(got) == 2
    for ev in got:
        assert ev.rated is False and ev.pi_budget_met is False
        assert ev.to_row()["status"] == "solver_failed:Maximum_Iterations_Exceeded"


def test_a_solver_error_is_one_designs_status(monkeypatch, cat):
    real = evaluate.allocate_optimal

    def flaky(design, trace, pi_max_nm2, **kw):
        if design.motor is not None and design.motor.id == "BN34-35EN-01LH":
            raise SolverError("IPOPT failed", "here", status="Restoration_Failed")
        return real(design, trace, pi_max_nm2, **kw)

    tr = make_trace(np.linspace(0, 0.3, 30), np.ones(30), np.sin(np.arange(30) / 5), dt=0.01)
    motors = [cat.motor("BN34-25EN-01LH"), cat.motor("BN34-35EN-01LH"), None]
    brake = cat.brake("LORD-RD-2069-01")
    # every design on its own path (the batched fast path calls no solver that can fail)
    monkeypatch.setattr(evaluate, "allocate_optimal_group", lambda ds, *a, **k: [None] * len(ds))
    clean = evaluate_group(
        None, brake, motors, [0, 1, 2], [tr], [1.0], AllocationSpec("optimal", 1e-3)
    )
    monkeypatch.setattr(evaluate, "allocate_optimal", flaky)
    got = evaluate_group(
        None, brake, motors, [0, 1, 2], [tr], [1.0], AllocationSpec("optimal", 1e-3)
    )
    bad = got[1]
    assert bad.rated is False and bad.pi_budget_met is False
    assert bad.to_row()["status"] == "solver_failed:Restoration_Failed"
    assert np.isnan(bad.metrics["pi_nm2"]) and np.isnan(bad.metrics["energy_j"])
    assert bad.metrics["cost_usd"] == pytest.approx(brake.cost_usd + motors[1].cost_usd)
    for i in (0, 2):
        assert got[i].to_row() == clean[i].to_row()


# --------------------------------------------------------------------------------- overflow
def test_an_overflowing_torque_is_never_feasible(simple_parts):
    spring, _, _ = simple_parts
    tr = make_trace([0, 0.1, 0.2], [1, 1, 1], [0.0, 1.0, 0.0])
    z = np.zeros(3)
    r = AllocationResult(
        design=Design(spring=spring),
        trace=tr,
        strategy="heuristic",
        spring_torque_nm=np.array([0.0, 1e308, 0.0]),
        brake_torque_nm=z,
        motor_torque_nm=z,
        brake_current_a=z,
        motor_current_a=z,
    )
    assert not np.isfinite(r.metrics.pi_nm2)  # (1 − 1e308)² overflows
    assert r.status == "non_finite" and r.feasible is False
    assert r.to_dict()["feasible"] is False


def test_an_overflowing_result_makes_its_design_unrated(monkeypatch, cat, simple_parts):
    real = evaluate.allocate_optimal

    def overflow(design, trace, pi_max_nm2, **kw):
        r = real(design, trace, pi_max_nm2, **kw)
        if design.motor is None:
            return r
        tau = np.asarray(r.motor_torque_nm).copy()
        return AllocationResult(
            design=design,
            trace=trace,
            strategy="optimal",
            spring_torque_nm=np.full(trace.n, 1e308),
            brake_torque_nm=r.brake_torque_nm,
            motor_torque_nm=tau,
            brake_current_a=r.brake_current_a,
            motor_current_a=r.motor_current_a,
            status=r.status,
            pi_budget_met=r.pi_budget_met,
            info=r.info,
        )

    monkeypatch.setattr(evaluate, "allocate_optimal", overflow)
    monkeypatch.setattr(evaluate, "allocate_optimal_group", lambda ds, *a, **k: [None] * len(ds))
    tr = make_trace(np.linspace(0, 0.3, 20), np.ones(20), np.sin(np.arange(20) / 5), dt=0.01)
    got = evaluate_group(
        None,
        cat.brake("LORD-RD-2069-01"),
        [cat.motor("BN34-25EN-01LH"), None],
        [0, 1],
        [tr],
        [1.0],
        AllocationSpec("optimal", 1e-3),
    )
    assert got[0].rated is False and "non_finite" in got[0].to_row()["status"]
    assert got[1].rated is True and got[1].to_row()["status"] == "optimal"


def _metrics(pi: float, energy: float):
    z = np.zeros(2)
    # two samples of Δt 1 s: the motor's R·i² at both ends, trapezoid = mean of the two
    p = np.full(2, np.sqrt(energy))
    return compute_metrics(np.full(2, np.sqrt(pi)), z, z, z, z, p, 1.0, motor_resistance_ohm=1.0)


def test_huge_problem_weights_do_not_zero_the_means():
    items = [_metrics(1.0, 4.0), _metrics(4.0, 10.0)]
    big = aggregate_metrics(items, [1e308, 1e308])
    assert big.pi_nm2 == pytest.approx(2.5) and big.energy_j == pytest.approx(7.0)
    skew = aggregate_metrics(items, [1.5e308, 0.5e308])  # 3 : 1
    assert skew.pi_nm2 == pytest.approx(1.75) and skew.energy_j == pytest.approx(5.5)


@settings(max_examples=40, deadline=None)
@given(
    w=st.lists(st.floats(0.0, 10.0), min_size=3, max_size=3).filter(lambda w: max(w) > 1e-3),
    scale=st.sampled_from([1e-300, 1e-30, 1.0, 1e30, 1e307]),
)
def test_aggregate_is_unchanged_by_scaling_the_weights(w, scale):
    items = [_metrics(1.0, 2.0), _metrics(3.0, 5.0), _metrics(0.5, 8.0)]
    a = aggregate_metrics(items, w).to_dict()
    b = aggregate_metrics(items, [x * scale for x in w]).to_dict()
    for name in METRIC_NAMES:
        assert b[name] == pytest.approx(a[name], rel=1e-12, abs=0.0), name
