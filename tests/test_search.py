"""The catalogue search: exhaustive front by hand, resume after a kill, Dask equals local."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import local_cluster

from sbwopt.cli import main
from sbwopt.search.journal import Journal
from sbwopt.search.placement import epsilon_to_front
from sbwopt.search.run import run_study
from sbwopt.study import load_study


def _trace(path: Path, k: float = 5.0, n: int = 200) -> None:
    t = np.arange(n) * 0.01
    theta = 0.4 * np.sin(2 * np.pi * 0.5 * t)
    omega = 0.4 * 2 * np.pi * 0.5 * np.cos(2 * np.pi * 0.5 * t)
    tau = k * theta
    pd.DataFrame(
        {"time_s": t, "steer_angle_rad": theta, "steer_rate_rad_s": omega, "torque_nm": tau}
    ).to_csv(path, index=False)


HAND_CATALOG = """
springs:
  - {id: k5, rate_nm_per_rad: 5.0, mass_kg: 0.5, cost_usd: 1.0}
  - {id: k5-twin, rate_nm_per_rad: 5.0, mass_kg: 0.5, cost_usd: 1.0}
  - {id: k2, rate_nm_per_rad: 2.0, mass_kg: 0.5, cost_usd: 0.5}
motors:
  - {id: m, peak_torque_nm: 3.0, torque_constant_nm_per_a: 0.05, resistance_ohm: 0.1,
     mass_kg: 1.0, cost_usd: 100.0}
"""


@pytest.fixture
def hand_study(tmp_path):
    (tmp_path / "p").mkdir()
    _trace(tmp_path / "p" / "run1.csv")
    (tmp_path / "cat.yaml").write_text(HAND_CATALOG)
    study = tmp_path / "study.yaml"
    study.write_text(
        "name: hand\nproblems: [p/*.csv]\ncatalogs: [cat.yaml]\n"
        "design_space: {springs: all, brakes: none, motors: all}\n"
        "allocation: {strategy: heuristic}\n"
        "objectives: [cost_usd, energy_j, pi_nm2]\n"
    )
    return study


def test_exhaustive_front_by_hand(hand_study, tmp_path):
    # τ = 5θ exactly: k5 (and its twin) render it for 1 USD with no energy; k2 is cheaper
    # but leaves an error; every design with the motor costs more and is dominated
    res = run_study(load_study(hand_study), out_dir=tmp_path / "o", workers=1, report=False)
    df = res.designs
    assert len(df) == 7  # (3 springs + none) × (motor + none) − the empty design
    assert set(df[df.pareto].design_id) == {"k5", "k5-twin", "k2"}
    row = df.set_index("design_id")
    assert row.loc["k5", "pi_nm2"] == pytest.approx(0.0, abs=1e-20)
    assert row.loc["k2", "pi_nm2"] > 0 and row.loc["m", "energy_j"] > 0
    assert row.loc["k5+m", "energy_j"] == pytest.approx(0.0, abs=1e-12)
    assert not row.loc["k5+m", "pareto"]  # ties k5 in energy and PI, costs 100 USD more
    files = {p.name for p in (tmp_path / "o").iterdir()}
    assert {"designs.csv", "pareto.csv", "summary.json", "evaluations.jsonl"} <= files
    head = (tmp_path / "o" / "designs.csv").read_text().splitlines()[0].split(",")
    assert head[:9] == [
        "design_id",
        "spring_id",
        "brake_id",
        "motor_id",
        "transmission_id",
        "transmission_ratio",
        "spring_rate_nm_per_rad",
        "feasible",
        "pareto",
    ]
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["counts"]["pareto"] == 3 and summary["counts"]["designs"] == 7


def test_constraints_and_infeasible_designs_stay_off_the_front(hand_study, tmp_path):
    text = hand_study.read_text() + "constraints: {pi_nm2: {max: 1.0e-9}}\n"
    hand_study.write_text(text)
    res = run_study(load_study(hand_study), out_dir=tmp_path / "o", workers=1, report=False)
    df = res.designs.set_index("design_id")
    assert not df.loc["k2", "feasible"] and not df.loc["k2", "pareto"]
    assert set(res.designs[res.designs.pareto].design_id) == {"k5", "k5-twin"}


def test_resume_after_a_kill_gives_identical_files(hand_study, tmp_path):
    out = tmp_path / "o"
    study = load_study(hand_study)
    first = run_study(study, out_dir=out, workers=1, report=False)
    full = {n: (out / n).read_bytes() for n in ("designs.csv", "pareto.csv")}
    # a kill after the first finished group, in the middle of writing the second
    lines = (out / "evaluations.jsonl").read_bytes().split(b"\n")
    (out / "evaluations.jsonl").write_bytes(lines[0] + b"\n" + lines[1] + b"\n" + lines[2][:40])
    for n in ("designs.csv", "pareto.csv", "summary.json"):
        (out / n).unlink()
    again = run_study(study, out_dir=out, workers=1, report=False)
    assert {n: (out / n).read_bytes() for n in full} == full
    done_first = len(json.loads(lines[1])["rows"])
    assert again.summary["counts"]["resumed"] == done_first
    assert again.summary["counts"]["evaluated_this_run"] == 7 - done_first
    third = run_study(study, out_dir=out, workers=1, report=False)
    assert third.summary["counts"]["evaluated_this_run"] == 0
    assert first.summary["front"] == third.summary["front"]


def test_changed_study_starts_over(hand_study, tmp_path):
    out = tmp_path / "o"
    run_study(load_study(hand_study), out_dir=out, workers=1, report=False)
    hand_study.write_text(
        hand_study.read_text().replace("[cost_usd, energy_j, pi_nm2]", "[cost_usd, pi_nm2]")
    )
    res = run_study(load_study(hand_study), out_dir=out, workers=1, report=False)
    assert res.summary["counts"]["resumed"] == 0
    assert (out / "evaluations.jsonl.stale").exists()


def test_journal_ignores_a_cut_line(tmp_path):
    with Journal(tmp_path / "j.jsonl", "abc") as j:
        j.append("g1", [{"design_index": 0}])
    with open(tmp_path / "j.jsonl", "ab") as fh:
        fh.write(b'{"group": "g2", "rows": [{"desi')
    with Journal(tmp_path / "j.jsonl", "abc") as j2:
        assert j2.done("g1") and not j2.done("g2")
        j2.append("g2", [])
    with Journal(tmp_path / "j.jsonl", "abc") as j3:
        assert j3.done("g2")


@pytest.mark.slow
def test_local_processes_and_dask_equal_inline(hand_study, tmp_path):
    distributed = pytest.importorskip("distributed")
    study = load_study(hand_study)
    inline = run_study(study, out_dir=tmp_path / "a", workers=1, report=False)
    procs = run_study(study, out_dir=tmp_path / "b", workers=2, report=False)
    with (
        local_cluster() as cluster,
        distributed.Client(cluster) as client,
    ):
        dask = run_study(study, out_dir=tmp_path / "c", scheduler=client, report=False)
    ref = (tmp_path / "a" / "designs.csv").read_bytes()
    assert (tmp_path / "b" / "designs.csv").read_bytes() == ref
    assert (tmp_path / "c" / "designs.csv").read_bytes() == ref
    assert dask.summary["executor"]["kind"] == "dask" and procs.summary["executor"]["workers"] == 2
    assert inline.summary["front"] == dask.summary["front"]


def test_epsilon_indicator_by_hand():
    front = np.array([[0.0, 1.0], [1.0, 0.0]])
    scale = np.ones(2)
    assert epsilon_to_front(np.array([0.5, 0.5]), front, scale) == pytest.approx(0.5)
    assert epsilon_to_front(np.array([2.0, 2.0]), front, scale) == pytest.approx(-1.0)
    assert epsilon_to_front(np.array([0.0, 1.0]), front, scale) == pytest.approx(0.0)


def test_pareto_cli(hand_study, tmp_path, capsys):
    code = main(
        ["pareto", str(hand_study), "--out", str(tmp_path / "o"), "--workers", "1", "--no-report"]
    )
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "hand: 7 designs" in out and "3 on the front" in out
    assert main(["pareto", str(tmp_path / "missing.yaml")]) == 2
    assert "missing.yaml" in capsys.readouterr().err
    assert main(["pareto", str(hand_study), "--workers", "0"]) == 2
    assert "--workers must be >= 1" in capsys.readouterr().err


@pytest.mark.slow
def test_thesis_study_places_the_thesis_designs(root, tmp_path):
    res = run_study(
        load_study(root / "studies/thesis.yaml"), out_dir=tmp_path / "t", workers=1, report=False
    )
    assert res.summary["references"]["title"] == "The thesis's designs"
    placed = {d["short"]: d for d in res.summary["references"]["designs"]}
    assert len(placed) == 7 and all(d["in_space"] for d in placed.values())
    assert placed["S"]["on_front"]
    # with the steering's friction most of the driver's work is dissipated: the brake alone
    # renders the feel better than the spring alone (the thesis's finding), so both are on
    # the front, and the motor-only design is beaten by spring + a smaller motor
    assert placed["B"]["on_front"]
    assert placed["B"]["objectives"]["pi_nm2"] < placed["S"]["objectives"]["pi_nm2"]
    assert "spring-0.102+BN34-35EN-01LH" in placed["M"]["dominated_by"]
    # the thesis's energy ordering at the budget: E(S+B+M) < E(B+M) < E(S+M) < E(M)
    e = {k: placed[k]["objectives"]["energy_j"] for k in ("S+B+M", "B+M", "S+M", "M")}
    assert e["S+B+M"] < e["B+M"] < e["S+M"] < e["M"], e
    for d in placed.values():
        assert d["on_front"] or d["dominated_by"] or d["epsilon_to_front"] > 0


@pytest.mark.slow
def test_optuna_search_resumes_and_compares_with_the_exact_front(hand_study, tmp_path):
    hand_study.write_text(
        hand_study.read_text() + "search: {method: optuna, trials: 12, seed: 3, sampler: random}\n"
    )
    study = load_study(hand_study)
    out = tmp_path / "o"
    res = run_study(study, out_dir=out, workers=1, report=False)
    info = res.summary["search"]
    assert info["method"] == "optuna" and (out / "optuna.db").exists()
    assert info["distinct_designs"] == len(res.designs) <= 7
    share = info["exact_front"]["hypervolume_share"]
    assert 0.0 <= share <= 1.0 + 1e-12
    assert set(res.summary["front"]) <= set(res.designs.design_id)
    # 12 seeded random trials draw all 7 designs: the same front as the exhaustive search
    assert len(res.designs) == 7
    assert set(res.summary["front"]) == {"k5", "k5-twin", "k2"}
    assert share == pytest.approx(1.0)
    # ordinary optuna storage, readable by optuna-dashboard, its axes named for the objectives
    import optuna

    stored = optuna.load_study(study_name=None, storage=f"sqlite:///{out / 'optuna.db'}")
    assert stored.metric_names == list(study.objectives)
    assert len(stored.trials) == 12
    again = run_study(study, out_dir=out, workers=1, report=False)
    assert again.summary["search"]["trials_resumed"] == 12
    assert again.summary["search"]["designs_evaluated_this_run"] == 0


@pytest.mark.slow
def test_a_real_kill_mid_run_resumes_to_the_same_files(root, tmp_path):
    import signal
    import subprocess
    import sys
    import time

    study = root / "studies/thesis.yaml"
    clean = tmp_path / "clean"
    run_study(load_study(study), out_dir=clean, workers=1, report=False)
    out = tmp_path / "killed"
    cmd = [
        sys.executable,
        "-m",
        "sbwopt",
        "pareto",
        str(study),
        "--out",
        str(out),
        "--workers",
        "1",
        "--no-report",
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    journal = out / "evaluations.jsonl"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        if journal.exists() and journal.read_bytes().count(b"\n") >= 2:
            break
        time.sleep(0.02)
    assert proc.poll() is None, "the search ended before the first group was recorded"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    res = run_study(load_study(study), out_dir=out, workers=1, report=False)
    for name in ("designs.csv", "pareto.csv"):
        assert (out / name).read_bytes() == (clean / name).read_bytes()
    assert 0 < res.summary["counts"]["resumed"] < res.summary["counts"]["designs"]


def test_objectives_compare_at_solver_precision():
    from sbwopt.search.compare import round_significant

    v = np.array([[1e-3 * (1 - 1e-10), 5.0], [1e-3, 7.0], [0.0, np.inf], [123456789012.0, -2.5]])
    r = round_significant(v, 9)
    assert r[0, 0] == r[1, 0] == 1e-3  # both designs meet the budget: a tie, not a ranking
    assert r[2, 0] == 0.0 and np.isinf(r[2, 1])
    assert r[3, 0] == 123456789000.0 and r[3, 1] == -2.5


@pytest.mark.slow
def test_the_thesis_study_says_how_its_problems_carry_the_thesis_power_flow(
    root, tmp_path, capsys, hand_study
):
    from sbwopt.thesis.power_flow import POWER_FLOW_NOTE, thesis_power_flow

    out = tmp_path / "t"
    assert main(["pareto", str(root / "studies/thesis.yaml"), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text())
    (note,) = summary["notes"]
    assert note["title"] == POWER_FLOW_NOTE
    line = note["text"]
    # every energy ratio, on-time and PI of the calibrated set is within its tolerance
    assert (
        line.startswith("15 of 15 quantities within tolerance.") and "Not reproduced" not in line
    )
    assert f"{POWER_FLOW_NOTE}: {line}" in printed
    assert "Power flow of these problems against the thesis" in (out / "report.html").read_text()
    # a study on other problems says nothing about the thesis's power flow
    assert thesis_power_flow(load_study(hand_study)) is None


def test_an_unknown_design_is_refused_before_any_evaluation(root, tmp_path, guarded_cli):
    out = tmp_path / "t"
    res = guarded_cli(
        [
            "pareto",
            root / "studies/thesis.yaml",
            "--out",
            out,
            "--design",
            "spring-0.102+BN34-35EN-01L",
        ]
    )
    res.assert_one_line_error("--design", "did you mean 'spring-0.102+BN34-35EN-01LH'")
    assert not out.exists()  # nothing evaluated, no folder made


GEARED_CATALOG = """
springs:
  - {id: k5, rate_nm_per_rad: 5.0, mass_kg: 0.5, cost_usd: 1.0}
motors:
  - {id: m, peak_torque_nm: 3.0, torque_constant_nm_per_a: 0.05, resistance_ohm: 0.1,
     mass_kg: 1.0, cost_usd: 100.0}
transmissions:
  - {id: T2, ratio: 2, efficiency: 1.0, mass_kg: 0.1, cost_usd: 10.0}
  - {id: T3, ratio: 3, efficiency: 0.9, mass_kg: 0.2, cost_usd: 20.0}
  - {id: Tx, ratio: 5, efficiency: 0.9, motors: [not-this-one]}
"""


@pytest.fixture
def geared_study(tmp_path):
    (tmp_path / "p").mkdir()
    _trace(tmp_path / "p" / "run1.csv")
    (tmp_path / "cat.yaml").write_text(GEARED_CATALOG)
    study = tmp_path / "study.yaml"
    study.write_text(
        "name: geared\nproblems: [p/*.csv]\ncatalogs: [cat.yaml]\n"
        "allocation: {strategy: heuristic}\n"
        "objectives: [cost_usd, energy_j, pi_nm2]\n"
    )
    return study


def test_a_study_with_transmissions(geared_study, tmp_path):
    """One motor and two transmissions that fit it (Tx fits another motor only): the motor
    options are m, m@T2 and m@T3.  With the spring: (1 + 1) × (3 + 1) − 1 = 7 designs.

    The motor alone renders τ = 5θ; its copper energy by hand, sample by sample: direct
    R·(τ/K_t)²; behind T2 (η = 1) a quarter of it; behind T3 (η = 0.9) R·(f·τ/(3·K_t))² with
    f = η where the motor absorbs power (τ·ω ≥ 0: the driver back-drives it and pays the
    losses) and 1/η where it drives the handwheel, integrated by the trapezoidal rule.
    """
    from sbwopt.search.space import DesignSpace
    from sbwopt.trace import load_trace

    study = load_study(geared_study)
    assert study.transmission_ids == ("T2", "T3", "Tx") and study.n_designs == 7
    space = DesignSpace.from_study(study)
    assert [d.design_id for d in space] == [
        "m",
        "m@T2",
        "m@T3",
        "k5",
        "k5+m",
        "k5+m@T2",
        "k5+m@T3",
    ]
    with pytest.raises(Exception, match="not in the design space"):
        space.index_of("m@Tx")
    res = run_study(study, out_dir=tmp_path / "o", workers=1, report=False)
    df = pd.read_csv(tmp_path / "o" / "designs.csv", keep_default_na=False, na_values=[""])
    cols = list(df.columns)
    assert cols[cols.index("motor_id") + 1 : cols.index("motor_id") + 3] == [
        "transmission_id",
        "transmission_ratio",
    ]
    assert "supply_energy_j" in cols
    row = df.set_index("design_id")
    assert (row.loc["m@T3", "transmission_id"], row.loc["m@T3", "transmission_ratio"]) == ("T3", 3)
    assert (row.loc["m", "transmission_id"], row.loc["m", "transmission_ratio"]) == ("direct", 1)
    assert np.isnan(row.loc["k5", "transmission_ratio"])
    assert np.isnan(row.loc["k5", "transmission_id"])  # an empty field
    assert row.loc["k5+m@T2", "cost_usd"] == pytest.approx(111.0)
    assert row.loc["m@T3", "mass_kg"] == pytest.approx(1.2)
    # copper energy by hand (the file holds 10 digits: the numbers in memory)
    row = res.designs.set_index("design_id")
    tr = load_trace(tmp_path / "p" / "run1.csv")
    tau, omega = tr.torque_nm, tr.steer_rate_rad_s

    def trap(p):
        return tr.dt_s * (p.sum() - 0.5 * (p[0] + p[-1]))

    f = np.where(tau * omega >= 0, 0.9, 1 / 0.9)
    direct = trap(0.1 * (tau / 0.05) ** 2)
    assert row.loc["m", "energy_j"] == pytest.approx(direct, rel=1e-12)
    assert row.loc["m@T2", "energy_j"] == pytest.approx(direct / 4, rel=1e-12)
    assert row.loc["m@T3", "energy_j"] == pytest.approx(
        trap(0.1 * (f * tau / (3 * 0.05)) ** 2), rel=1e-12
    )
    # the spring renders τ = 5θ alone: the motor behind its stage does nothing
    assert row.loc["k5+m@T3", "energy_j"] == pytest.approx(0.0, abs=1e-12)
    assert set(res.front["design_id"]) == {"k5"}
    # the journal's rows carry the transmission columns, and a resumed run trusts them
    again = run_study(load_study(geared_study), out_dir=tmp_path / "o", workers=1, report=False)
    assert again.summary["counts"]["resumed"] == 7
    assert list(again.designs["transmission_id"]) == list(res.designs["transmission_id"])


@pytest.mark.slow
def test_pareto_cli_with_transmissions(geared_study, tmp_path, capsys, guarded_cli):
    res = guarded_cli(["pareto", geared_study, "--out", tmp_path / "x", "--design", "m@Tx"])
    res.assert_one_line_error("--design", "did you mean 'm@T3', 'm@T2'?")
    assert not (tmp_path / "x").exists()
    code = main(
        ["pareto", str(geared_study), "--out", str(tmp_path / "o"), "--workers", "1"]
        + ["--design", "m@T3"]
    )
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "geared: 7 designs" in out and "1 on the front" in out
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["front"] == ["k5"]
    assert "m@T3" in (tmp_path / "o" / "report.html").read_text()


def test_journal_rows_check_the_transmission_columns(geared_study, tmp_path):
    """A journal row's transmission columns must agree with its motor: a ratio >= 1 with a
    motor, NaN without one; a row that breaks that is dropped and evaluated again."""
    import math

    from sbwopt.search.journal import row_problem

    res = run_study(load_study(geared_study), out_dir=tmp_path / "o", workers=1, report=False)
    rows = {
        r["design_id"]: r
        for r in json.loads((tmp_path / "o" / "evaluations.jsonl").read_text().splitlines()[1])[
            "rows"
        ]
    }
    geared = rows["m@T3"]
    assert (geared["transmission_id"], geared["transmission_ratio"]) == ("T3", 3.0)
    assert row_problem(geared, geared["design_index"], "m@T3") is None
    for change, problem in [
        ({"transmission_ratio": math.nan}, "transmission ratio not a finite number >= 1"),
        ({"transmission_ratio": 0.5}, "transmission ratio not a finite number >= 1"),
        ({"transmission_ratio": "3"}, "transmission ratio of the wrong type"),
        ({"transmission_id": ""}, "transmission without a motor, or a motor without one"),
        ({"transmission_id": 3}, "text column of the wrong type"),
    ]:
        assert row_problem({**geared, **change}, geared["design_index"], "m@T3") == problem
    spring_rows = json.loads((tmp_path / "o" / "evaluations.jsonl").read_text().splitlines()[2])[
        "rows"
    ]
    alone = next(r for r in spring_rows if r["design_id"] == "k5")
    assert alone["transmission_id"] == "" and math.isnan(alone["transmission_ratio"])
    assert row_problem(alone, alone["design_index"], "k5") is None
    bad = {**alone, "transmission_ratio": 1.0}
    assert row_problem(bad, alone["design_index"], "k5") == "transmission ratio without a motor"
    assert len(res.designs) == 7


def test_the_choice_ignores_round_off_in_tied_objectives():
    """Three front designs that all meet the PI budget: their PIs differ only in the 16th digit,
    so they tie on the front's comparison grid and the choice is made by cost and energy alone:
    B, the balanced one (distance 0.71 against 1 for A and C).  On the raw values the 4e-19
    spread in PI would count as a whole range, B would sit at its top (distance 1.22) and A,
    whose PI is 'lowest', would win (1 against 1.12 for C)."""
    import pandas as pd

    from sbwopt.search.run import _choose

    b = 1e-3
    df = pd.DataFrame(
        {
            "design_id": ["A", "B", "C"],
            "cost_usd": [300.0, 200.0, 100.0],
            "energy_j": [10.0, 20.0, 30.0],
            "pi_nm2": [b * (1 - 2e-16), b * (1 + 2e-16), b],
            "pareto": [True, True, True],
            "feasible": [True, True, True],
            "pi_budget_met": [True, True, True],
        }
    )
    objectives = ["cost_usd", "energy_j", "pi_nm2"]
    floors = np.array([0.0, 1e-9, 1e-12])
    assert _choose(df, objectives, b, floors).design_id == "B"
    assert _choose(df, objectives, b).design_id == "A"  # the raw values: round-off decides
