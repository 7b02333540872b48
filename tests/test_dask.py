"""``sbwopt pareto --scheduler`` on a real Dask LocalCluster (2 worker processes): the files
equal the in-process ones, and every worker evaluates with the malloc settings of the search.

A cluster whose workers die mid-run is tested in test_search_faults.py.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import local_cluster

distributed = pytest.importorskip("distributed")

from sbwopt.search import executors  # noqa: E402

#: 2 springs, 2 brakes, 5 motors, each with its "none" option: 3 × 3 × 6 − 1 = 53 designs
#: in 3 × 3 = 9 spring/brake groups
CATALOG = """
springs:
  - {id: s3, rate_nm_per_rad: 3.0, mass_kg: 0.3, cost_usd: 1.0}
  - {id: s6, rate_nm_per_rad: 6.0, mass_kg: 0.4, cost_usd: 1.5}
brakes:
  - {id: b4, coil_resistance_ohm: 15.0, max_current_a: 1.5, mass_kg: 1.0, cost_usd: 60.0,
     curve: {current_a: [0.0, 0.5, 1.0, 1.5], torque_nm: [0.0, 2.0, 3.2, 4.0]}}
  - {id: b8, coil_resistance_ohm: 20.0, max_current_a: 1.5, mass_kg: 1.6, cost_usd: 90.0,
     curve: {current_a: [0.0, 0.5, 1.0, 1.5], torque_nm: [0.0, 4.0, 6.4, 8.0]}}
motors:
  - {id: m1, peak_torque_nm: 1.0, torque_constant_nm_per_a: 0.03, resistance_ohm: 0.6,
     voltage_v: 24.0, mass_kg: 0.6, cost_usd: 100.0}
  - {id: m2, peak_torque_nm: 2.0, torque_constant_nm_per_a: 0.05, resistance_ohm: 0.4,
     voltage_v: 24.0, mass_kg: 0.9, cost_usd: 140.0}
  - {id: m4, peak_torque_nm: 4.0, torque_constant_nm_per_a: 0.07, resistance_ohm: 0.3,
     voltage_v: 24.0, mass_kg: 1.4, cost_usd: 200.0}
  - {id: m6, peak_torque_nm: 6.0, torque_constant_nm_per_a: 0.09, resistance_ohm: 0.2,
     voltage_v: 24.0, mass_kg: 2.0, cost_usd: 260.0}
  - {id: m9, peak_torque_nm: 9.0, torque_constant_nm_per_a: 0.12, resistance_ohm: 0.1,
     voltage_v: 24.0, mass_kg: 2.8, cost_usd: 330.0}
"""


def _trace(path: Path, amplitude_rad: float, freq_hz: float, n: int = 300) -> None:
    """A sine of the handwheel angle at 100 Hz, torque τ = 4θ + 0.8ω (spring and damper)."""
    t = np.arange(n) * 0.01
    w = 2 * np.pi * freq_hz
    theta = amplitude_rad * np.sin(w * t)
    omega = amplitude_rad * w * np.cos(w * t)
    pd.DataFrame(
        {
            "time_s": t,
            "steer_angle_rad": theta,
            "steer_rate_rad_s": omega,
            "torque_nm": 4.0 * theta + 0.8 * omega,
        }
    ).to_csv(path, index=False)


@pytest.fixture
def study(tmp_path) -> Path:
    (tmp_path / "p").mkdir()
    _trace(tmp_path / "p" / "slow.csv", 0.5, 0.4)
    _trace(tmp_path / "p" / "fast.csv", 0.2, 1.5)
    (tmp_path / "cat.yaml").write_text(CATALOG)
    path = tmp_path / "study.yaml"
    path.write_text(
        "name: dask-local\nproblems: [p/*.csv]\ncatalogs: [cat.yaml]\n"
        "allocation: {strategy: heuristic}\n"
        "objectives: [cost_usd, mass_kg, energy_j, pi_nm2]\n"
    )
    return path


def _malloc_tuned() -> bool:
    return executors._MALLOC_TUNED


@pytest.mark.slow
def test_a_local_cluster_gives_the_in_process_files_and_tunes_its_workers(
    study, tmp_path, guarded_cli
):
    inline = guarded_cli(
        ["pareto", study, "--out", tmp_path / "a", "--no-report", "--quiet", "--workers", "1"]
    )
    assert inline.status == 0, inline.err
    with (
        local_cluster() as cluster,
        distributed.Client(cluster) as client,
    ):
        assert client.run(_malloc_tuned) == dict.fromkeys(client.nthreads(), False)
        dask = guarded_cli(
            [
                "pareto",
                study,
                "--out",
                tmp_path / "b",
                "--no-report",
                "--quiet",
                "--scheduler",
                cluster.scheduler_address,
            ],
            limit_s=20,
        )
        assert dask.status == 0, dask.err
        # both workers took groups (9 of them), and each set glibc's thresholds on its first
        tuned = client.run(_malloc_tuned)
    assert len(tuned) == 2 and all(tuned.values())
    a = pd.read_csv(tmp_path / "a" / "designs.csv")
    b = pd.read_csv(tmp_path / "b" / "designs.csv")
    assert len(a) == 53 and list(a.columns) == list(b.columns)
    assert list(a["design_id"]) == list(b["design_id"])
    numeric = a.select_dtypes("number").columns
    assert len(numeric) > 5 and a[numeric].notna().to_numpy().any()
    np.testing.assert_allclose(
        b[numeric].to_numpy(float), a[numeric].to_numpy(float), rtol=1e-12, atol=0
    )
    other = [c for c in a.columns if c not in numeric]
    pd.testing.assert_frame_equal(a[other], b[other])
    summary_a = (tmp_path / "a" / "pareto.csv").read_text()
    assert (tmp_path / "b" / "pareto.csv").read_text() == summary_a


def test_small_groups_are_joined_into_tasks_and_large_ones_are_not():
    def groups(n, size):
        return [executors.GroupTask(f"g{i}", None, None, (), tuple(range(size))) for i in range(n)]

    assert executors.DESIGNS_PER_DASK_TASK == 32
    # 775 groups of 4 on 2 threads: 32 // 4 = 8 groups a task (775 // (8 × 2) = 48 allowed)
    small = groups(775, 4)
    batches = executors._batches(small, 2)
    assert [len(b) for b in batches] == [8] * 96 + [7]
    assert [t for b in batches for t in b] == small
    # 40 groups of 2 on 2 threads: 32 // 2 = 16 allowed, 40 // 16 = 2 for 8 tasks a thread
    assert [len(b) for b in executors._batches(groups(40, 2), 2)] == [2] * 20
    # groups of more than 16 designs, or fewer than 8 groups a thread: one group a task
    assert [len(b) for b in executors._batches(groups(77, 41), 2)] == [1] * 77
    assert [len(b) for b in executors._batches(groups(100, 17), 1)] == [1] * 100
    assert [len(b) for b in executors._batches(groups(9, 6), 2)] == [1] * 9


@pytest.mark.slow
def test_a_failing_group_in_a_joined_task_keeps_the_others(
    study, tmp_path, guarded_cli, monkeypatch
):
    # a cluster of threads in this process, so that the patched evaluation reaches its worker;
    # one worker thread and 1 task wanted per thread: groups of 6 designs, 32 // 6 = 5 a task
    monkeypatch.setattr(executors, "_DASK_TASKS_PER_THREAD", 1)
    real = executors.evaluate_group

    def flaky(spring, brake, *args, **kw):
        if spring is not None and spring.id == "s3" and brake is not None and brake.id == "b8":
            raise RuntimeError("the solver crashed")
        return real(spring, brake, *args, **kw)

    monkeypatch.setattr(executors, "evaluate_group", flaky)
    out = tmp_path / "o"
    argv = ["pareto", study, "--out", out, "--no-report", "--quiet", "--scheduler"]
    with local_cluster(1, processes=False, protocol="tcp://") as cluster:
        address = cluster.scheduler_address
        guarded_cli([*argv, address], limit_s=20).assert_one_line_error(
            "s3|b8", "RuntimeError: the solver crashed"
        )
        monkeypatch.setattr(executors, "evaluate_group", real)
        res = guarded_cli([*argv, address], limit_s=20)
    # the failed group is s3 and b8 with each of 5 motors or none: 6 of the 53 designs
    assert res.status == 0 and "(6 evaluated, 47 from an earlier run)" in res.out
