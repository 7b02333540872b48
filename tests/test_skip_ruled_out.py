"""``search.ruled_out: skip``: designs the pre-flight bound rules out are not evaluated, and the
front is the exhaustive search's (hypothesis, on randomised catalogues and constraints)."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sbwopt.search import run_search
from sbwopt.study import StudyError, load_study


def _trace(path, seed: int) -> None:
    rng = np.random.default_rng(seed)
    t = np.arange(0, 2.0, 0.02)
    theta = 0.3 * np.sin(2 * np.pi * 0.7 * t) + 0.05 * rng.standard_normal() * t
    tau = 2.5 * theta + 0.4 * np.sign(np.gradient(theta)) + 0.2 * rng.standard_normal(t.size)
    lines = ["time_s,steer_angle_rad,torque_nm"]
    lines += [f"{a:.4f},{b:.6f},{c:.6f}" for a, b, c in zip(t, theta, tau, strict=True)]
    path.write_text("\n".join(lines) + "\n")


def _catalog(rng: np.random.Generator, n_motors: int) -> dict:
    motors = []
    for j in range(n_motors):
        peak = float(rng.uniform(0.2, 3.0))
        motors.append(
            {
                "id": f"M{j}",
                "peak_torque_nm": peak,
                "continuous_torque_nm": float(peak * rng.uniform(0.1, 0.9)),
                "torque_constant_nm_per_a": float(rng.uniform(0.02, 0.2)),
                "resistance_ohm": float(rng.uniform(0.1, 3.0)),
                "mass_kg": float(rng.uniform(0.2, 3.0)),
                "cost_usd": float(rng.uniform(20, 400)),
            }
        )
    springs = [
        {"id": f"S{j}", "rate_nm_per_rad": float(r), "mass_kg": 0.2, "cost_usd": float(2 + j)}
        for j, r in enumerate(rng.uniform(0.5, 5.0, 2))
    ]
    brakes = [
        {
            "id": "B0",
            "coil_resistance_ohm": 12.0,
            "max_current_a": 1.0,
            "curve": {"current_a": [0.0, 0.5, 1.0], "torque_nm": [0.02, 0.9, 1.4]},
            "mass_kg": 1.0,
            "cost_usd": 60.0,
        }
    ]
    return {"springs": springs, "brakes": brakes, "motors": motors}


def _study(tmp_path, seed: int, n_motors: int, limit: float, strategy: str, skip: bool):
    rng = np.random.default_rng(seed)
    (tmp_path / "p").mkdir(exist_ok=True)
    _trace(tmp_path / "p" / "a.csv", seed)
    _trace(tmp_path / "p" / "b.csv", seed + 1)
    (tmp_path / "cat.yaml").write_text(yaml.safe_dump(_catalog(rng, n_motors)))
    alloc = {"strategy": strategy}
    if strategy == "optimal":
        alloc["pi_max_nm2"] = limit / 4
    doc = {
        "name": "skip",
        "problems": ["p/*.csv"],
        "catalogs": ["cat.yaml"],
        "allocation": alloc,
        "objectives": ["cost_usd", "mass_kg", "energy_j", "pi_nm2"],
        "constraints": {"pi_nm2": {"max": limit}},
        "search": {"method": "exhaustive", "ruled_out": "skip" if skip else "evaluate"},
    }
    path = tmp_path / ("skip.yaml" if skip else "all.yaml")
    path.write_text(yaml.safe_dump(doc))
    return load_study(path)


@settings(
    max_examples=12,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(
    seed=st.integers(0, 10_000),
    n_motors=st.integers(1, 6),
    limit=st.floats(1e-3, 0.2),
    strategy=st.sampled_from(["heuristic", "optimal"]),
)
def test_skipping_ruled_out_designs_keeps_the_exhaustive_front(
    tmp_path_factory, seed, n_motors, limit, strategy
):
    tmp = tmp_path_factory.mktemp("skip")
    full = run_search(_study(tmp, seed, n_motors, limit, strategy, skip=False))
    fast = run_search(_study(tmp, seed, n_motors, limit, strategy, skip=True))
    a = full.designs.set_index("design_id")
    b = fast.designs.set_index("design_id")
    assert list(a.index) == list(b.index)  # every design has its row, in the same order
    assert set(full.summary["front"]) == set(fast.summary["front"])
    assert (a["feasible"] == b["feasible"]).all()
    skipped = b.index[b["status"] == "ruled_out"]
    assert fast.summary["counts"]["skipped_ruled_out"] == len(skipped)
    # the bound is sound: no skipped design was feasible in the exhaustive run
    assert not a.loc[skipped, "feasible"].any()
    # (the bound holds within the motor's continuous rating: a skipped design evaluated
    # anyway either misses the limit or breaks a rating)
    over = a.loc[skipped, "pi_nm2"] > limit
    assert (over | ~a.loc[skipped, "rated"].astype(bool)).all()
    assert b.loc[skipped, "energy_j"].isna().all()
    # the designs evaluated in both runs have the same numbers
    kept = b.index[b["status"] != "ruled_out"]
    np.testing.assert_allclose(
        b.loc[kept, "energy_j"].to_numpy(float),
        a.loc[kept, "energy_j"].to_numpy(float),
        rtol=1e-12,
    )


def test_skip_says_what_it_skipped_and_why(tmp_path):
    # a limit so tight that every design with a motor of small continuous rating is out
    study = _study(tmp_path, 7, 5, 1e-3, "heuristic", skip=True)
    res = run_search(study)
    df = res.designs
    out = df[df["status"] == "ruled_out"]
    assert len(out) > 0
    text = out["violations"].iloc[0]
    assert text.startswith("not evaluated: its PI is at least ")
    assert "above the constraint pi_nm2 <= 0.001" in text
    assert not out["rated"].any() and not out["feasible"].any() and not out["pareto"].any()
    assert res.summary["solver_statuses"]["ruled_out"] == len(out)


def test_skip_is_refused_with_optuna(tmp_path):
    study = tmp_path / "s.yaml"
    study.write_text(
        "name: s\nproblems: [p.csv]\ncatalogs: [c.yaml]\nallocation: {strategy: heuristic}\n"
        "objectives: [cost_usd]\nsearch: {method: optuna, trials: 5, ruled_out: skip}\n"
    )
    with pytest.raises(StudyError, match="ruled_out: skip applies only to method: exhaustive"):
        load_study(study)
