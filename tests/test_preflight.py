"""Pre-flight of a search (count, time, designs the PI bound rules out), --dry-run, --quiet,
and a study where no design meets the PI budget."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from sbwopt.allocation.optimal import allocate_optimal
from sbwopt.catalog import load_catalogs
from sbwopt.cli import main
from sbwopt.search.preflight import passive_residual_nm, pi_lower_bound, preflight
from sbwopt.search.space import DesignSpace
from sbwopt.study import load_study
from sbwopt.trace import load_trace

ROOT = Path(__file__).resolve().parents[1]
#: as tests/test_real_parts.py EXCLUDED_BY_THE_BOUND
EXCLUDED = {
    "maxon-651606",
    "maxon-651607",
    "maxon-651608",
    "maxon-651609",
    "faulhaber-4221G018BXTH",
    "faulhaber-4221G024BXTH",
    "faulhaber-4221G048BXTH",
    "pittman-14204S004",
    "pittman-14203S010",
}


def test_the_excluded_set_is_that_of_the_real_parts_tests():
    from test_real_parts import EXCLUDED_BY_THE_BOUND

    assert EXCLUDED == EXCLUDED_BY_THE_BOUND


@pytest.mark.slow
def test_dry_run_lists_the_excluded_motors_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "out"
    assert (
        main(["pareto", str(ROOT / "studies/real-parts.yaml"), "--out", str(out), "--dry-run"])
        == 0
    )
    text = capsys.readouterr().out
    assert not out.exists()
    assert "1439 designs = 9 spring options (8 springs, or none) × 8 brake options" in text
    assert "20 motor options (19 motors, or none)" in text
    # every one of the 19 motors (at most 32 are timed) with the middle spring and brake
    assert "Estimated time about" in text and "timed on 19 designs on one problem" in text
    listed = text.split("motors (", 1)[1].split(")", 1)[0].split(", ")
    assert set(listed) == EXCLUDED
    assert "every design of 9 of the 19 motors" in text
    assert "dry run: nothing evaluated, nothing written" in text


def test_the_bound_holds_behind_a_gearhead_with_friction_and_inertia(root):
    """With a transmission (N = 5, η = 0.97, input inertia, friction) the per-trace bound stays
    at or below the exact least-error allocation (zero PI budget) and is close to it."""
    cat = load_catalogs([root / "catalogs/real-parts.yaml", root / "catalogs/real-motors.csv"])
    gear = cat.transmission("beckhoff-TP004-MF-5")
    motor = next(m for m in cat.motors.values() if gear.fits(m.id) and m.continuous_torque_nm)
    spring = cat.springs[sorted(cat.springs)[0]]
    brake = cat.brakes[sorted(cat.brakes)[0]]
    space = DesignSpace([spring], [brake], [motor], transmissions=[gear])
    traces = [load_trace(root / "problems/thesis/iso3888-1_48kph_run1.csv")]
    bound = pi_lower_bound(space, traces)
    i = int(space.index_from_choice(1, 1, 2))  # the motor behind the gearhead
    design = space.design_at(i)
    assert design.motor_stage.id == gear.id
    least = allocate_optimal(design, traces[0], 0.0).metrics.pi_nm2
    assert least >= bound.per_trace_nm2[i, 0] * (1 - 1e-9)
    # the bound by design: r* with the gear's reflected inertia and friction moved into e
    r = np.sqrt(np.mean(passive_residual_nm(design, traces[0]) ** 2))
    assert bound.residual_rms_nm[i, 0] == pytest.approx(r, rel=1e-12)
    cap = gear.ratio * motor.continuous_torque_nm / gear.efficiency
    assert bound.per_trace_nm2[i, 0] == pytest.approx(max(r - cap * (1 + 1e-9), 0.0) ** 2)


def _trace(path: Path, n: int = 200) -> None:
    t = np.arange(n) * 0.01
    theta = 0.4 * np.sin(2 * np.pi * 0.5 * t)
    omega = 0.4 * 2 * np.pi * 0.5 * np.cos(2 * np.pi * 0.5 * t)
    pd.DataFrame(
        {"time_s": t, "steer_angle_rad": theta, "steer_rate_rad_s": omega, "torque_nm": 5 * theta}
    ).to_csv(path, index=False)


CATALOG = """
springs:
  - {id: k2, rate_nm_per_rad: 2.0, mass_kg: 0.5, cost_usd: 0.5}
  - {id: k3, rate_nm_per_rad: 3.0, mass_kg: 0.6, cost_usd: 0.6}
"""


@pytest.fixture
def spring_only_study(tmp_path):
    """τ = 5θ against springs of 2 and 3 N·m/rad alone: no design meets a 1e-6 budget.

    k2 leaves 3θ, k3 leaves 2θ; θ = 0.4 sin: PI = (0.4·c)²/2 = 0.72 and 0.32 (N·m)² (over whole
    periods), both far above the budget; both are feasible (no constraint).
    """
    (tmp_path / "p").mkdir()
    _trace(tmp_path / "p" / "run1.csv")
    (tmp_path / "cat.yaml").write_text(CATALOG)
    study = tmp_path / "study.yaml"
    study.write_text(
        "name: springs\nproblems: [p/*.csv]\ncatalogs: [cat.yaml]\n"
        "design_space: {springs: all, brakes: none, motors: none}\n"
        "allocation: {strategy: optimal, pi_max_nm2: 1.0e-6}\n"
        "objectives: [pi_nm2]\n"
    )
    return study


def test_preflight_of_a_small_study_counts_and_bounds_by_hand(spring_only_study):
    pre = preflight(load_study(spring_only_study), workers=1, timing=False)
    assert (pre.designs, pre.spring_options, pre.brake_options, pre.motor_options) == (2, 3, 1, 1)
    assert pre.estimate_s is None and pre.pi_limit_nm2 is None and pre.ruled_out == ()
    assert pre.budget_out_of_reach == 2  # ‖r*‖ = 0.4·c/√2 per spring, no motor: PI = ‖r*‖²
    bound = pi_lower_bound(
        DesignSpace.from_study(load_study(spring_only_study)),
        load_study(spring_only_study).traces,
    )
    assert bound.mean_nm2 == pytest.approx([0.72, 0.32], rel=2e-2)  # 200 samples: 2 periods


@pytest.mark.slow
def test_no_design_meeting_the_budget_is_said_loudly(spring_only_study, tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["pareto", str(spring_only_study), "--out", str(out), "--workers", "1"]) == 0
    cap = capsys.readouterr()
    assert "WARNING: no feasible design meets the PI budget of 1e-06 (N·m)²" in cap.out
    assert "chosen design: k3" in cap.out  # the front is k3 alone (PI 0.32 < 0.72)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["no_design_meets_budget"] is True
    assert "no feasible design meets the PI budget" in summary["decision_warning"]
    assert "no front design meets the PI budget" in summary["chosen_rule"]
    page = (out / "report.html").read_text()
    assert page.count('<p class="warning"><b>Warning:</b> no feasible design meets') == 2
    assert "Chosen by the rule: the front design nearest the ideal point" in page
    # off a terminal, the run printed plain progress lines and the pre-flight summary
    assert "[" in cap.err and "2/2 designs (100.0 %), done in" in cap.err
    assert cap.out.startswith(
        "springs: 2 designs = 3 spring options (2 springs, or none) × 1 brake option (none)"
    )


@pytest.mark.slow
def test_quiet_prints_no_progress_and_no_preflight(spring_only_study, tmp_path, capsys):
    out = tmp_path / "o"
    args = ["pareto", str(spring_only_study), "--out", str(out), "--workers", "1", "--quiet"]
    assert main([*args, "--no-report"]) == 0
    cap = capsys.readouterr()
    assert cap.err == ""
    assert not cap.out.startswith("springs: 2 designs =")
    assert "chosen design:" in cap.out and "WARNING:" in cap.out
