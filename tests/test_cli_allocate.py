"""`sbwopt allocate` and `sbwopt thesis-tables`: output, exit codes and messages."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from sbwopt.cli import main


@pytest.fixture
def trace_csv(tmp_path):
    # P>0, P<0, P>0 beyond the brake's 5.75 N·m, ω = 0
    p = tmp_path / "hand.csv"
    p.write_text(
        "time_s,steer_angle_rad,steer_rate_rad_s,torque_nm\n"
        "0.00,0.0,1.0,1.0\n0.01,0.0,-1.0,0.5\n0.02,0.0,2.0,6.0\n0.03,0.0,0.0,0.2\n"
    )
    return p


def run(capsys, *argv):
    code = main(list(map(str, argv)))
    out, err = capsys.readouterr()
    return code, out, err


def test_allocate_json_has_every_metric(capsys, root, trace_csv, tmp_path):
    ts = tmp_path / "o" / "ts.csv"
    code, out, err = run(
        capsys,
        "allocate",
        trace_csv,
        "--catalog",
        root / "catalogs/thesis.yaml",
        "--brake",
        "LORD-RD-2069-01",
        "--motor",
        "BN34-35EN-01LH",
        "--strategy",
        "heuristic",
        "--json",
        "--timeseries",
        ts,
    )
    assert code == 0, err
    d = json.loads(out)
    for key in (
        "pi_nm2",
        "energy_j",
        "motor_energy_j",
        "brake_energy_j",
        "peak_spring_torque_nm",
        "peak_brake_torque_nm",
        "peak_motor_torque_nm",
        "peak_brake_current_a",
        "peak_motor_current_a",
        "peak_brake_power_w",
        "peak_motor_power_w",
        "brake_on_pct",
        "motor_on_pct",
        "cost_usd",
        "mass_kg",
        "feasible",
        "strategy",
        "pi_budget_met",
    ):
        assert key in d, key
    assert d["strategy"] == "heuristic" and d["feasible"] is True
    assert d["cost_usd"] == 300.0 and d["mass_kg"] == pytest.approx(1.12 + 1.76)
    # the third sample asks 6 N·m of a 5.75 N·m brake: (6 − 5.75)² / 4
    assert d["pi_nm2"] == pytest.approx(0.25**2 / 4)
    # motor: 0.5 N·m at K_t 0.0424 → 11.79 A, R 0.05 Ω
    assert d["peak_motor_current_a"] == pytest.approx(0.5 / 0.0424)
    assert d["peak_motor_power_w"] == pytest.approx(0.05 * (0.5 / 0.0424) ** 2)
    df = pd.read_csv(ts)
    assert list(df.columns) == [
        "time_s",
        "torque_nm",
        "spring_torque_nm",
        "brake_torque_nm",
        "motor_torque_nm",
        "brake_current_a",
        "motor_current_a",
        "sbw_torque_nm",
    ]
    np.testing.assert_allclose(df.brake_torque_nm, [1.0, 0.0, 5.75, 0.2], atol=1e-12)
    np.testing.assert_allclose(df.motor_torque_nm, [0.0, 0.5, 0.0, 0.0])
    # the brake current is the piecewise-linear inverse of the LORD curve: 1 N·m ↔ 0.15 A
    assert df.brake_current_a[0] == pytest.approx(0.15)


def test_allocate_spring_rate_with_units(capsys, trace_csv):
    code, out, _ = run(capsys, "allocate", trace_csv, "--spring-rate", "0.102 N*m/deg", "--json")
    assert code == 0
    d = json.loads(out)
    assert d["spring_rate_nm_per_rad"] == pytest.approx(0.102 * 180 / np.pi)
    code, out, _ = run(capsys, "allocate", trace_csv, "--spring-rate", "5.0", "--json")
    assert json.loads(out)["spring_rate_nm_per_rad"] == 5.0


def test_allocate_plain_output(capsys, root, trace_csv):
    code, out, _ = run(
        capsys,
        "allocate",
        trace_csv,
        "--catalog",
        root / "catalogs/thesis.yaml",
        "--motor",
        "BN34-45EN-01LH",
    )
    assert code == 0 and "pi_nm2" in out and "feasible" in out


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["--motor", "BN34-45EN-01LH"], "no catalogue was given"),
        (["--catalog", "{cat}", "--motor", "BN99"], "BN99"),
        (["--catalog", "{cat}"], "no part given"),
        (["--spring-rate", "-3"], "--spring-rate must be a number >= 1e-12 N·m/rad, got '-3'"),
        (["--spring-rate", "3 m"], "--spring-rate"),
        (["--spring-rate", "3", "--pi-max", "1e-3"], "--pi-max applies to the optimal strategy"),
        (["--catalog", "{tmp}/none.yaml", "--motor", "x"], "none.yaml"),
    ],
)
def test_allocate_user_errors_exit_2(capsys, root, trace_csv, tmp_path, argv, needle):
    argv = [a.format(cat=root / "catalogs/thesis.yaml", tmp=tmp_path) for a in argv]
    code, out, err = run(capsys, "allocate", trace_csv, *argv)
    assert code == 2
    assert err.startswith("error: ") and needle in err, err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_allocate_bad_trace_names_file_and_line(capsys, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,steer_angle_rad,torque_nm\n0,0,0\n0.1,x,0\n")
    code, _, err = run(capsys, "allocate", bad, "--spring-rate", "1")
    assert code == 2 and f"{bad}: line 3: column steer_angle_rad" in err


def test_argparse_errors_exit_2(capsys, trace_csv):
    code, _, err = run(capsys, "allocate", trace_csv, "--spring", "a", "--spring-rate", "1")
    assert code == 2 and "not allowed with argument" in err
    code, _, err = run(capsys, "allocate", trace_csv, "--strategy", "magic")
    assert code == 2 and "invalid choice: 'magic'" in err
    code, _, err = run(capsys, "allocate")
    assert code == 2 and "the following arguments are required: TRACE" in err
    code, out, _ = run(capsys, "--help")
    assert code == 0 and "allocate" in out


def test_debug_shows_traceback(trace_csv):
    from sbwopt.errors import UsageError

    with pytest.raises(UsageError):
        main(["--debug", "allocate", str(trace_csv)])


def test_allocate_optimal_json(capsys, root, trace_csv):
    code, out, err = run(
        capsys,
        "allocate",
        trace_csv,
        "--catalog",
        root / "catalogs/thesis.yaml",
        "--brake",
        "LORD-RD-2069-01",
        "--motor",
        "BN34-35EN-01LH",
        "--strategy",
        "optimal",
        "--pi-max",
        "0.05",
        "--json",
    )
    assert code == 0, err
    d = json.loads(out)
    assert d["strategy"] == "optimal" and d["status"] == "optimal"
    assert d["pi_budget_met"] is True and d["pi_nm2"] <= 0.05 * (1 + 1e-9)
    assert d["solver"]["method"] == "fast"
    code, out, _ = run(
        capsys,
        "allocate",
        trace_csv,
        "--catalog",
        root / "catalogs/thesis.yaml",
        "--brake",
        "LORD-RD-2069-01",
        "--motor",
        "BN34-35EN-01LH",
        "--strategy",
        "optimal",
        "--pi-max",
        "0.05",
        "--method",
        "casadi",
        "--json",
    )
    d2 = json.loads(out)
    assert code == 0 and d2["solver"]["method"] == "casadi"
    assert d2["energy_j"] == pytest.approx(d["energy_j"], rel=1e-3)


def test_allocate_optimal_unreachable_budget_is_reported(capsys, root, trace_csv):
    # brake only: the P < 0 sample cannot be rendered, so PI >= 0.5²/4
    code, out, _ = run(
        capsys,
        "allocate",
        trace_csv,
        "--catalog",
        root / "catalogs/thesis.yaml",
        "--brake",
        "LORD-RD-2069-01",
        "--strategy",
        "optimal",
        "--pi-max",
        "1e-3",
        "--json",
    )
    d = json.loads(out)
    assert code == 0 and d["pi_budget_met"] is False
    assert d["pi_nm2"] == pytest.approx((0.5**2 + 0.25**2) / 4)


def test_allocate_method_needs_optimal(capsys, trace_csv):
    code, _, err = run(capsys, "allocate", trace_csv, "--spring-rate", "1", "--method", "fast")
    assert code == 2 and "--method applies to the optimal strategy only" in err


@pytest.mark.slow
def test_thesis_tables_compare(capsys, root, monkeypatch):
    monkeypatch.chdir(root)
    code, out, _ = run(capsys, "thesis-tables", "--strategy", "compare", "--pi-max", "1e-3")
    assert code == 0
    assert "| 48 km/h | S+B+M |" in out and "budget met" in out
    code, _, err = run(capsys, "thesis-tables", "--pi-max", "1e-3")
    assert code == 2 and "--pi-max applies to --strategy optimal" in err
