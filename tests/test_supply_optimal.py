"""The optimal allocation that minimises supply energy (``minimise="supply_energy_j"``).

Known answers: closed forms on constant traces; at standstill the supply energy
is the copper energy over the drive efficiency, so the supply optimum is the
energy optimum of a design with resistances R/η_drive (the fast exact path, an
independent method); the two optima bound each other's objective.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import make_trace

from sbwopt import allocate
from sbwopt.components import Motor, MRBrake, Transmission
from sbwopt.design import Design
from sbwopt.errors import UsageError

N = 51
DT = 0.02
T = (N - 1) * DT  # 1 s


def _constant(omega: float, torque: float):
    t = np.arange(N) * DT
    return make_trace(omega * t, np.full(N, omega), np.full(N, torque), dt=DT)


def _motor(**kw) -> Motor:
    # K_t = K_e = 0.05, R = 0.1: copper coefficient R/K_t² = 40 W/(N·m)²
    base = dict(
        id="m",
        peak_torque_nm=3.0,
        torque_constant_nm_per_a=0.05,
        resistance_ohm=0.1,
        mass_kg=1.0,
        cost_usd=1.0,
    )
    return Motor(**{**base, **kw})


def _brake(**kw) -> MRBrake:
    base = dict(
        id="b",
        coil_resistance_ohm=10.0,
        max_current_a=1.0,
        curve={"current_a": [0.0, 1.0], "torque_nm": [0.0, 2.0]},
        mass_kg=1.0,
        cost_usd=1.0,
    )
    return MRBrake(**{**base, **kw})


def _supply(design, trace, pi, **kw):
    return allocate(design, trace, "optimal", pi, minimise="supply_energy_j", **kw)


def test_back_driven_motor_inside_its_free_band_costs_nothing():
    """ω = 10 rad/s, τ_req = 0.2 N·m: the driver back-drives the motor, and
    R·i² − K_e·ω·i = 40·τ² − 10·τ ≤ 0 for τ ≤ 0.25 N·m, so exact tracking draws nothing."""
    tr = _constant(10.0, 0.2)
    r = _supply(Design(motor=_motor()), tr, 0.0)
    np.testing.assert_allclose(r.motor_torque_nm, 0.2, rtol=1e-6)
    assert r.metrics.supply_energy_j == pytest.approx(0.0, abs=1e-8)
    assert r.metrics.energy_j == pytest.approx(40 * 0.2**2 * T, rel=1e-6)  # 1.6 J of copper
    assert r.pi_budget_met and r.metrics.pi_nm2 < 1e-12


def test_budget_trades_supply_by_kkt():
    """τ_req = 0.4 N·m, budget 0.01 (N·m)²: the supply cost 40·u² − 10·u (above the free
    band) with trapezoid weights w_k against the PI's equal weights 1/n.  Stationarity,
    w_k·(80·u_k − 10) = 2q·(0.4 − u_k), gives u_k = (10·w_k + 0.8·q)/(80·w_k + 2·q); q
    is the root of mean((0.4 − u)²) = 0.01 (about u = 0.3 inside, 0.34 at the ends)."""
    from scipy.optimize import brentq

    w = np.full(N, DT)
    w[[0, -1]] *= 0.5

    def u_of(q):
        return (10 * w + 0.8 * q) / (80 * w + 2 * q)

    q = brentq(lambda q: np.mean((0.4 - u_of(q)) ** 2) - 0.01, 1e-9, 10.0, xtol=1e-15)
    u = u_of(q)
    assert u.min() > 0.25  # every sample above the free band, where the cost is quadratic
    r = _supply(Design(motor=_motor()), _constant(10.0, 0.4), 0.01)
    np.testing.assert_allclose(r.motor_torque_nm, u, rtol=1e-5)
    assert r.metrics.supply_energy_j == pytest.approx(np.dot(w, 40 * u**2 - 10 * u), rel=1e-6)
    assert r.metrics.energy_j == pytest.approx(np.dot(w, 40 * u**2), rel=1e-6)
    assert r.metrics.pi_nm2 == pytest.approx(0.01, rel=1e-6)


def test_driving_motor_pays_copper_and_work_by_hand():
    """ω = 10, τ_req = −0.3 (the motor drives the wheel): P = 40·0.09 + 10·0.3 = 6.6 W; with
    a 0.8-efficient drive and 2 W standby the supply is 6.6/0.8 + 2 = 10.25 J over 1 s."""
    tr = _constant(10.0, -0.3)
    r = _supply(Design(motor=_motor(drive_efficiency=0.8, standby_power_w=2.0)), tr, 0.0)
    np.testing.assert_allclose(r.motor_torque_nm, -0.3, rtol=1e-6)
    assert r.metrics.supply_energy_j == pytest.approx(6.6 / 0.8 * T + 2.0 * T, rel=1e-6)


def test_hybrid_prefers_the_free_motor_to_the_brake():
    """Where the motor absorbs for free the supply optimum leaves the brake off; the copper
    optimum shares the torque between them (brake copper 10·(τ/2)², motor 40·τ²)."""
    tr = _constant(10.0, 0.2)
    d = Design(brake=_brake(), motor=_motor())
    s = _supply(d, tr, 0.0)
    # the brake is off up to the interior-point solver's accuracy (1e-8 of the scale: its
    # coil energy below 1e-6 J, against 0.089 J in the copper optimum)
    assert s.metrics.brake_energy_j < 1e-6
    assert s.metrics.supply_energy_j == pytest.approx(0.0, abs=1e-6)
    e = allocate(d, tr, "optimal", 0.0)
    # copper optimum: brake share b minimises 2.5·b² + 40·(0.2 − b)², b = 0.2·40/42.5
    b = 0.2 * 40 / 42.5
    np.testing.assert_allclose(e.brake_torque_nm, b, rtol=1e-6)
    assert e.metrics.supply_energy_j > 0.05  # the brake's coil draws 2.5·b²·T ≈ 0.089 J
    assert e.metrics.energy_j <= s.metrics.energy_j


def test_at_standstill_the_supply_optimum_is_the_copper_optimum_of_scaled_resistances():
    """ω = 0: supply = Σ copper/η_drive, so minimising it is minimising copper energy with
    R_b/η_b and R_m/η_m: the fast exact path on those parts gives the same allocation."""
    t = np.arange(N) * DT
    tau = 0.8 * np.sin(2 * np.pi * t)
    tr = make_trace(np.zeros(N), np.zeros(N), tau, dt=DT)
    eta_b, eta_m = 0.5, 0.8
    d = Design(brake=_brake(drive_efficiency=eta_b), motor=_motor(drive_efficiency=eta_m))
    scaled = Design(
        brake=_brake(coil_resistance_ohm=10.0 / eta_b), motor=_motor(resistance_ohm=0.1 / eta_m)
    )
    for pi in (1e-3, 1e-2):
        s = _supply(d, tr, pi)
        want = allocate(scaled, tr, "optimal", pi)
        assert s.metrics.supply_energy_j == pytest.approx(want.metrics.energy_j, rel=1e-5)
        np.testing.assert_allclose(s.sbw_torque_nm, want.sbw_torque_nm, atol=2e-4)


def test_two_sided_transmission_coefficients_by_hand():
    """A 2:1 stage of efficiency 0.9, exact tracking: back-driven (τ_req = 0.2, ω = 5)
    τ_e = 0.9·0.2/2 = 0.09 N·m, i = 1.8 A, ω_m = 10: P = 0.324 − 0.9 < 0 → 0;
    driving (τ_req = −0.2) τ_e = −0.2/(2·0.9), i = −2.222 A: P = 0.494 + 1.111 = 1.605 W."""
    stage = Transmission(id="g2", ratio=2.0, efficiency=0.9)
    d = Design(motor=_motor(), transmission=stage)
    r = _supply(d, _constant(5.0, 0.2), 0.0)
    assert r.metrics.supply_energy_j == pytest.approx(0.0, abs=1e-8)
    r = _supply(d, _constant(5.0, -0.2), 0.0)
    i = -0.2 / (2 * 0.9) / 0.05
    assert r.metrics.supply_energy_j == pytest.approx((0.1 * i * i - 0.05 * 10 * i) * T, 1e-6)


def test_supply_and_copper_optima_bound_each_other(root):
    """On a thesis problem each optimum is no worse than the other in its own objective."""
    from sbwopt.catalog import load_catalog
    from sbwopt.trace import load_trace

    tr = load_trace(root / "problems" / "thesis" / "highway-lane-change_97kph_run1.csv")
    cat = load_catalog(root / "catalogs" / "thesis.yaml")
    d = Design.from_catalog(cat, brake="LORD-RD-2069-01", motor="BN34-25EN-01LH")
    s = _supply(d, tr, 0.1)
    e = allocate(d, tr, "optimal", 0.1)
    assert s.pi_budget_met and e.pi_budget_met
    assert s.metrics.supply_energy_j <= e.metrics.supply_energy_j * (1 + 1e-5)
    assert e.metrics.energy_j <= s.metrics.energy_j * (1 + 1e-6)
    # the LORD curve is not convex: the program's value on its envelope is a lower bound
    assert s.info["convex_energy_j"] <= s.metrics.supply_energy_j
    assert s.info["relaxation_gap_j"] == pytest.approx(
        s.metrics.supply_energy_j - s.info["convex_energy_j"], rel=1e-12
    )


def test_program_value_is_the_supply_metric_on_a_convex_map():
    """With a linear (convex) brake map the program's value is the result's supply energy."""
    t = np.arange(N) * DT
    theta = 0.5 * np.sin(2 * np.pi * t)
    omega = np.pi * np.cos(2 * np.pi * t)
    tr = make_trace(theta, omega, 0.6 * np.sin(2 * np.pi * t + 0.7), dt=DT)
    d = Design(
        brake=_brake(drive_efficiency=0.9, standby_power_w=0.5),
        motor=_motor(drive_efficiency=0.85, standby_power_w=1.0),
        transmission=Transmission(id="g", ratio=2.0, efficiency=0.9),
    )
    s = _supply(d, tr, 1e-3)
    assert s.pi_budget_met
    assert s.info["convex_energy_j"] == pytest.approx(s.metrics.supply_energy_j, rel=1e-6)
    e = allocate(d, tr, "optimal", 1e-3)
    assert s.metrics.supply_energy_j < e.metrics.supply_energy_j * 0.99  # a real saving


def test_lag_can_only_cost_supply(root):
    tr = _constant(10.0, 0.4)
    tr = make_trace(
        np.asarray(tr.steer_angle_rad),
        np.asarray(tr.steer_rate_rad_s),
        0.4 + 0.3 * np.sin(np.linspace(0, 6, N)),
        dt=DT,
    )
    d = Design(brake=_brake(response_time_s=0.05), motor=_motor())
    free = _supply(d, tr, 1e-3)
    lagged = _supply(d, tr, 1e-3, brake_lag=True)
    assert lagged.metrics.supply_energy_j >= free.metrics.supply_energy_j * (1 - 1e-6) - 1e-9


def test_minimise_is_checked():
    tr = _constant(1.0, 0.1)
    with pytest.raises(UsageError, match="minimise"):
        allocate(Design(motor=_motor()), tr, "optimal", 0.0, minimise="watts")
    with pytest.raises(UsageError, match="minimise"):
        allocate(Design(motor=_motor()), tr, "heuristic", minimise="supply_energy_j")


def test_a_study_that_minimises_supply_energy(tmp_path):
    """``allocation.minimise: supply_energy_j`` reaches every design of a search: each design's
    supply energy is no more than under the copper objective, and its copper no less."""
    import yaml

    from sbwopt.search import run_search
    from sbwopt.study import load_study

    t = np.arange(N) * DT
    rows = ["time_s,steer_angle_rad,torque_nm"] + [
        f"{a:.4f},{0.5 * np.sin(2 * np.pi * a):.8f},{0.6 * np.sin(2 * np.pi * a + 0.7):.8f}"
        for a in t
    ]
    (tmp_path / "p.csv").write_text("\n".join(rows) + "\n")
    cat = {
        "brakes": [_brake(drive_efficiency=0.9).model_dump(exclude_none=True)],
        "motors": [
            _motor(drive_efficiency=0.85).model_dump(exclude_none=True),
            _motor(id="m2", torque_constant_nm_per_a=0.08, resistance_ohm=0.3).model_dump(
                exclude_none=True
            ),
        ],
    }
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(cat))
    base = {
        "name": "s",
        "problems": ["p.csv"],
        "catalogs": ["c.yaml"],
        "objectives": ["cost_usd", "supply_energy_j"],
        "design_space": {"springs": "none"},
    }
    results = {}
    for what in ("energy_j", "supply_energy_j"):
        doc = {**base, "allocation": {"strategy": "optimal", "pi_max_nm2": 1e-3, "minimise": what}}
        (tmp_path / f"{what}.yaml").write_text(yaml.safe_dump(doc))
        res = run_search(load_study(tmp_path / f"{what}.yaml"))
        assert res.summary["allocation"]["minimise"] == what
        results[what] = res.designs.set_index("design_id")
    copper, supply = results["energy_j"], results["supply_energy_j"]
    # the brake alone cannot meet the budget (both return a least-error allocation, which
    # does not minimise either energy); the other four designs meet it
    with_current = [i for i in copper.index if bool(copper.loc[i, "pi_budget_met"])]
    assert sorted(with_current) == ["b+m", "b+m2", "m", "m2"]
    assert bool(supply.loc["b", "pi_budget_met"]) is False
    for i in with_current:
        assert supply.loc[i, "supply_energy_j"] <= copper.loc[i, "supply_energy_j"] * (1 + 1e-6)
        assert copper.loc[i, "energy_j"] <= supply.loc[i, "energy_j"] * (1 + 1e-6)
    assert (
        supply.loc[with_current, "supply_energy_j"]
        < copper.loc[with_current, "supply_energy_j"] * 0.999
    ).any()


def test_minimise_in_a_study_is_checked(tmp_path):
    from sbwopt.study import StudyError, validate_study_config

    doc = {
        "name": "s",
        "problems": ["p.csv"],
        "catalogs": ["c.yaml"],
        "objectives": ["cost_usd"],
        "allocation": {"strategy": "heuristic", "minimise": "supply_energy_j"},
    }
    with pytest.raises(StudyError, match="minimise applies only to strategy: optimal"):
        validate_study_config(doc, "s.yaml")
    doc["allocation"] = {"strategy": "optimal", "minimise": "watts"}
    with pytest.raises(StudyError, match="minimise"):
        validate_study_config(doc, "s.yaml")


def test_allocate_command_minimises_supply_energy(root, capsys):
    import json

    from sbwopt.cli import main

    args = [
        "allocate",
        str(root / "problems" / "thesis" / "iso3888-1_48kph_run1.csv"),
        "--catalog",
        str(root / "catalogs" / "thesis.yaml"),
        "--motor",
        "BN34-45EN-01LH",
        "--strategy",
        "optimal",
        "--json",
    ]
    assert main(args) == 0
    copper = json.loads(capsys.readouterr().out)
    assert main([*args, "--minimise", "supply_energy_j"]) == 0
    supply = json.loads(capsys.readouterr().out)
    assert supply["solver"]["minimise"] == "supply_energy_j"
    assert supply["supply_energy_j"] <= copper["supply_energy_j"] * (1 + 1e-7)
    assert copper["energy_j"] <= supply["energy_j"] * (1 + 1e-7)
    assert main([*args[:-3], "--json", "--minimise", "supply_energy_j"]) == 2
    assert "--minimise applies to the optimal strategy only" in capsys.readouterr().err
