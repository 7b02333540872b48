"""The catalogue search under faults: one folder one run, a journal that is checked before it
is trusted, clean errors on every write path and cluster failure, no orphan processes,
outputs apart from inputs, and front ties that round-off cannot decide."""

from __future__ import annotations

import dataclasses
import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import local_cluster
from hypothesis import given, settings
from hypothesis import strategies as st

from sbwopt.search import executors
from sbwopt.search.journal import Journal
from sbwopt.search.pareto import non_dominated
from sbwopt.search.run import run_study
from sbwopt.study import load_study

#: the lock file of an output folder (docs/study.md)
LOCK_NAME = ".sbwopt.lock"

CATALOG = """
springs:
  - {id: k5, rate_nm_per_rad: 5.0, mass_kg: 0.5, cost_usd: 1.0}
  - {id: k5-twin, rate_nm_per_rad: 5.0, mass_kg: 0.5, cost_usd: 1.0}
  - {id: k2, rate_nm_per_rad: 2.0, mass_kg: 0.5, cost_usd: 0.5}
motors:
  - {id: m, peak_torque_nm: 3.0, torque_constant_nm_per_a: 0.05, resistance_ohm: 0.1,
     mass_kg: 1.0, cost_usd: 100.0}
  - {id: m2, peak_torque_nm: 3.0, torque_constant_nm_per_a: 0.08, resistance_ohm: 0.3,
     mass_kg: 1.2, cost_usd: 80.0}
"""


def _trace(path: Path, k: float = 4.0, n: int = 200) -> None:
    t = np.arange(n) * 0.01
    theta = 0.4 * np.sin(2 * np.pi * 0.5 * t)
    omega = 0.4 * 2 * np.pi * 0.5 * np.cos(2 * np.pi * 0.5 * t)
    pd.DataFrame(
        {"time_s": t, "steer_angle_rad": theta, "steer_rate_rad_s": omega, "torque_nm": k * theta}
    ).to_csv(path, index=False)


def _study(folder: Path, catalog: str = CATALOG, extra: str = "", k: float = 4.0) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "p").mkdir(exist_ok=True)
    _trace(folder / "p" / "run1.csv", k=k)
    (folder / "cat.yaml").write_text(catalog)
    study = folder / "study.yaml"
    study.write_text(
        "name: hand\nproblems: [p/*.csv]\ncatalogs: [cat.yaml]\n"
        "design_space: {springs: all, brakes: none, motors: all}\n"
        "allocation: {strategy: heuristic}\n"
        "objectives: [cost_usd, energy_j, pi_nm2]\n" + extra
    )
    return study


def _designs(folder: Path) -> pd.DataFrame:
    return pd.read_csv(folder / "designs.csv", keep_default_na=False)


def _same_designs(a: Path, b: Path) -> None:
    da, db = _designs(a), _designs(b)
    assert list(da.columns) == list(db.columns)
    assert list(da["design_id"]) == list(db["design_id"])
    for col in da.columns:
        if da[col].dtype.kind in "fi":
            np.testing.assert_allclose(
                da[col].to_numpy(float),
                db[col].to_numpy(float),
                rtol=1e-12,
                atol=0,
                equal_nan=True,
                err_msg=col,
            )
        else:
            assert list(da[col]) == list(db[col]), col


def _pareto(study: Path, out: Path, *more: str) -> list[str]:
    return ["pareto", str(study), "--out", str(out), "--no-report", *more]


# --------------------------------------------------------------- one folder, one run
@pytest.mark.slow
def test_a_second_study_in_a_busy_folder_is_refused_and_reruns_equal_clean_runs(
    tmp_path, guarded_cli
):
    from filelock import FileLock

    study_a = _study(tmp_path / "a")
    # study B: motor m with another resistance and price
    study_b = _study(
        tmp_path / "b",
        CATALOG.replace("resistance_ohm: 0.1", "resistance_ohm: 0.4").replace(
            "cost_usd: 100.0", "cost_usd: 60.0"
        ),
    )
    shared = tmp_path / "shared"
    shared.mkdir()
    # study A is running in the folder: it holds the folder's lock
    with FileLock(str(shared / LOCK_NAME), timeout=0):
        res = guarded_cli(_pareto(study_b, shared, "--workers", "1"))
        res.assert_one_line_error("another search is running in this output folder", str(shared))
    assert not (shared / "designs.csv").exists() and not (shared / "evaluations.jsonl").exists()
    # A finishes; then B runs in the same folder: its results are those of a clean run of B
    assert guarded_cli(_pareto(study_a, shared, "--workers", "1")).status == 0
    res = guarded_cli(_pareto(study_b, shared, "--workers", "1"))
    assert res.status == 0, res.err
    assert "(11 evaluated, 0 from an earlier run)" in res.out
    assert guarded_cli(_pareto(study_b, tmp_path / "clean", "--workers", "1")).status == 0
    _same_designs(shared, tmp_path / "clean")
    assert (shared / "evaluations.jsonl.stale").exists()


def _wait_for_groups(journal: Path, proc=None, n: int = 2, limit_s: float = 60) -> None:
    """Wait until ``journal`` records ``n`` groups (header not counted)."""
    deadline = time.monotonic() + limit_s
    while time.monotonic() < deadline and (proc is None or proc.poll() is None):
        if journal.exists() and journal.read_bytes().count(b"\n") >= n + 1:
            return
        time.sleep(0.02)
    raise AssertionError(f"{journal} did not record {n} groups")


@pytest.mark.slow
def test_a_running_search_holds_its_folder_until_it_is_killed(root, tmp_path, guarded_cli):
    shared = tmp_path / "shared"
    cmd = [
        sys.executable,
        "-m",
        "sbwopt",
        "pareto",
        str(root / "studies/real-parts.yaml"),
        "--out",
        str(shared),
        "--workers",
        "1",
        "--no-report",
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        _wait_for_groups(shared / "evaluations.jsonl", proc)
        study_b = _study(tmp_path / "b")
        guarded_cli(_pareto(study_b, shared, "--workers", "1")).assert_one_line_error(
            "another search is running in this output folder"
        )
    finally:
        proc.kill()
        proc.wait()
    # the killed search released the folder at once; B then equals a clean run of B
    res = guarded_cli(_pareto(study_b, shared, "--workers", "1"))
    assert res.status == 0 and "(11 evaluated, 0 from an earlier run)" in res.out
    assert guarded_cli(_pareto(study_b, tmp_path / "clean", "--workers", "1")).status == 0
    _same_designs(shared, tmp_path / "clean")


def test_the_journal_writes_through_one_handle(tmp_path):
    path = tmp_path / "evaluations.jsonl"
    with Journal(path, "study-a") as a:
        os.replace(path, tmp_path / "moved.jsonl")  # the file replaced under a running search
        with Journal(path, "study-b") as b:
            a.append("g", [{"design_index": 0}])
            assert not b.done("g")
    with Journal(path, "study-b") as again:
        assert not again.done("g")  # a's record went to a's own file, not to b's journal
    with Journal(tmp_path / "moved.jsonl", "study-a") as moved:
        assert moved.done("g")


def _break_rows(journal: Path, change) -> None:
    """Rewrite the journal with ``change(rows)`` applied to its first group."""
    lines = journal.read_text().splitlines()
    first = json.loads(lines[1])
    first["rows"] = change(first["rows"])
    lines[1] = json.dumps(first)
    journal.write_text("\n".join(lines) + "\n")


def _nan_rated(rows):
    return [
        {**r, **{k: float("nan") for k in r if k.endswith(("_j", "_nm2", "_nm"))}} for r in rows
    ]


def _missing_key(rows):
    return [{k: v for k, v in r.items() if k != "energy_j"} for r in rows]


def _wrong_id(rows):
    return [{**r, "design_id": "k5+m"} for r in rows]


def _string_metric(rows):
    return [{**r, "pi_nm2": "0"} for r in rows]


@pytest.mark.parametrize(
    "change",
    [
        _nan_rated,
        _missing_key,
        _wrong_id,
        _string_metric,
        lambda rows: rows[:-1],
        lambda rows: {"x": 1},
        lambda rows: [[1, 2]] * len(rows),
    ],
    ids=[
        "nan-rated",
        "missing-key",
        "wrong-id",
        "string-metric",
        "short-group",
        "not-a-list",
        "not-records",
    ],
)
@pytest.mark.slow
def test_a_malformed_journal_group_is_evaluated_again(tmp_path, guarded_cli, change):
    study = _study(tmp_path / "s")
    out = tmp_path / "o"
    assert guarded_cli(_pareto(study, out, "--workers", "1")).status == 0
    clean = _designs(out)
    journal = out / "evaluations.jsonl"
    first_group = json.loads(journal.read_text().splitlines()[1])["rows"]
    _break_rows(journal, change)
    (out / "designs.csv").unlink()
    res = guarded_cli(_pareto(study, out, "--workers", "1"))
    assert res.status == 0, res.err
    assert (
        f"({len(first_group)} evaluated, {11 - len(first_group)} from an earlier run)" in res.out
    )
    pd.testing.assert_frame_equal(_designs(out), clean)


@pytest.mark.slow
def test_journal_lines_that_are_not_records_are_dropped(tmp_path, guarded_cli):
    study = _study(tmp_path / "s")
    out = tmp_path / "o"
    assert guarded_cli(_pareto(study, out, "--workers", "1")).status == 0
    clean = _designs(out)
    journal = out / "evaluations.jsonl"
    lines = journal.read_text().splitlines()
    n_last = len(json.loads(lines[-1])["rows"])
    journal.write_text("\n".join([*lines[:-1], "[1, 2]", '"text"', '{"group": 3}']) + "\n")
    res = guarded_cli(_pareto(study, out, "--workers", "1"))
    assert res.status == 0, res.err
    assert f"({n_last} evaluated, {11 - n_last} from an earlier run)" in res.out
    pd.testing.assert_frame_equal(_designs(out), clean)
    # a header that is not a record sets the journal aside
    journal.write_text("[]\n")
    res = guarded_cli(_pareto(study, out, "--workers", "1"))
    assert res.status == 0 and "(11 evaluated, 0 from" in res.out
    assert (out / "evaluations.jsonl.stale").read_text() == "[]\n"


@pytest.mark.slow
def test_a_changed_catalogue_file_starts_the_journal_over(tmp_path, guarded_cli):
    study = _study(tmp_path / "s")
    out = tmp_path / "o"
    assert guarded_cli(_pareto(study, out, "--workers", "1")).status == 0
    cat = tmp_path / "s" / "cat.yaml"
    cat.write_text(cat.read_text().replace("resistance_ohm: 0.3", "resistance_ohm: 0.6"))
    res = guarded_cli(_pareto(study, out, "--workers", "1"))
    assert res.status == 0 and "(11 evaluated, 0 from an earlier run)" in res.out


# --------------------------------------------------------------- write paths and failures
def test_out_naming_a_file_is_one_line_and_leaves_the_file(tmp_path, guarded_cli):
    study = _study(tmp_path / "s")
    target = tmp_path / "results.txt"
    target.write_text("keep me\n")
    guarded_cli(_pareto(study, target)).assert_one_line_error(str(target), "not a folder")
    assert target.read_text() == "keep me\n"


def test_out_below_a_file_is_one_line(tmp_path, guarded_cli):
    study = _study(tmp_path / "s")
    (tmp_path / "file.txt").write_text("x")
    out = tmp_path / "file.txt" / "sub"
    guarded_cli(_pareto(study, out)).assert_one_line_error(str(out), "cannot create")


def test_a_read_only_output_folder_is_one_line(tmp_path, guarded_cli, monkeypatch):
    study = _study(tmp_path / "s")
    out = tmp_path / "o"
    out.mkdir()
    real_open = os.open

    def read_only(path, *args, **kw):  # what a folder without write permission does
        if str(path).startswith(str(out)):
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(path))
        return real_open(path, *args, **kw)

    monkeypatch.setattr(os, "open", read_only)
    guarded_cli(_pareto(study, out, "--workers", "1")).assert_one_line_error(
        str(out), "Permission denied"
    )
    monkeypatch.undo()
    assert list(out.iterdir()) == []


def _full_disk(monkeypatch):
    real = os.fsync

    def fsync(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", fsync)
    return real


@pytest.mark.slow
def test_a_full_disk_is_one_line_and_keeps_the_old_outputs(tmp_path, guarded_cli, monkeypatch):
    study = _study(tmp_path / "s")
    out = tmp_path / "o"
    assert guarded_cli(_pareto(study, out, "--workers", "1")).status == 0
    old = {n: (out / n).read_bytes() for n in ("designs.csv", "pareto.csv", "summary.json")}
    journal = out / "evaluations.jsonl"
    lines = journal.read_bytes().split(b"\n")
    journal.write_bytes(b"\n".join(lines[:2]) + b"\n")  # groups to evaluate again
    _full_disk(monkeypatch)
    res = guarded_cli(_pareto(study, out, "--workers", "1"))
    res.assert_one_line_error("No space left on device")
    monkeypatch.undo()
    assert {n: (out / n).read_bytes() for n in old} == old
    # everything already in the journal: the results are only written, and the disk is full
    assert guarded_cli(_pareto(study, out, "--workers", "1")).status == 0
    _full_disk(monkeypatch)
    guarded_cli(_pareto(study, out, "--workers", "1")).assert_one_line_error(
        "No space left on device"
    )
    monkeypatch.undo()
    assert {n: (out / n).read_bytes() for n in ("designs.csv", "pareto.csv")} == {
        n: old[n] for n in ("designs.csv", "pareto.csv")
    }


@pytest.mark.parametrize("address", ["notanaddress", "tcp://host", "tcp://h:99999", "x" * 300])
def test_a_scheduler_flag_that_is_not_an_address_is_one_line(tmp_path, guarded_cli, address):
    study = _study(tmp_path / "s")
    line = guarded_cli(
        _pareto(study, tmp_path / "o", "--scheduler", address)
    ).assert_one_line_error("--scheduler", "tcp://host:port")
    assert len(line) < 250


@pytest.mark.slow
def test_a_dask_cluster_without_workers_is_one_line(tmp_path, guarded_cli, monkeypatch):
    study = _study(tmp_path / "s")
    monkeypatch.setattr(executors, "NO_WORKER_WAIT_S", 1.0, raising=False)
    with local_cluster(0, threads_per_worker=None) as cluster:
        res = guarded_cli(
            _pareto(study, tmp_path / "o", "--scheduler", cluster.scheduler_address), limit_s=20
        )
    res.assert_one_line_error("no worker", "scheduler")


def _free_port() -> int:
    import socket

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _break_cluster_mid_run(root, tmp_path, monkeypatch, guarded_cli, victims: str):
    """Run the real-parts study on a Dask scheduler and one worker (own processes); SIGKILL
    ``victims`` ("worker" or "scheduler") once two groups are recorded."""
    import threading

    pytest.importorskip("distributed")
    monkeypatch.setattr(executors, "NO_WORKER_WAIT_S", 2.0, raising=False)
    address = f"tcp://127.0.0.1:{_free_port()}"
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    cli = [sys.executable, "-m"]
    scheduler = subprocess.Popen(
        [
            *cli,
            "distributed.cli.dask_scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            address.rsplit(":", 1)[1],
            "--dashboard-address",
            ":0",
        ],
        **quiet,
    )
    worker = subprocess.Popen(
        [
            *cli,
            "distributed.cli.dask_worker",
            address,
            "--nthreads",
            "1",
            "--no-nanny",
            "--no-dashboard",
        ],
        **quiet,
    )
    out = tmp_path / "o"
    try:

        def kill():
            _wait_for_groups(out / "evaluations.jsonl")
            (worker if victims == "worker" else scheduler).kill()

        thread = threading.Thread(target=kill, daemon=True)
        thread.start()
        res = guarded_cli(
            _pareto(root / "studies/real-parts.yaml", out, "--scheduler", address), limit_s=40
        )
        thread.join(10)
    finally:
        for proc in (worker, scheduler):
            proc.kill()
            proc.wait()
    line = res.assert_one_line_error(f"error: scheduler: the Dask cluster at {address}")
    records = [
        json.loads(x) for x in (out / "evaluations.jsonl").read_bytes().split(b"\n") if x.strip()
    ][1:]
    # the groups finished before the failure are kept: a spring/brake group holds one design
    # per motor option (each motor or none), the group without spring and brake one fewer
    options = len(load_study(root / "studies/real-parts.yaml").motors) + 1
    assert len(records) >= 2 and all(len(r["rows"]) in (options - 1, options) for r in records)
    return line


@pytest.mark.slow
def test_losing_every_dask_worker_mid_run_is_one_line(root, tmp_path, monkeypatch, guarded_cli):
    msg = _break_cluster_mid_run(root, tmp_path, monkeypatch, guarded_cli, "worker")
    assert "finished groups are kept" in msg


@pytest.mark.slow
def test_losing_the_dask_scheduler_mid_run_is_one_line(root, tmp_path, monkeypatch, guarded_cli):
    msg = _break_cluster_mid_run(root, tmp_path, monkeypatch, guarded_cli, "scheduler")
    assert "failed during the search" in msg


@pytest.mark.slow
@pytest.mark.parametrize("lost", ["closed", "cancelled"])
@pytest.mark.parametrize("status", ["finished", "error"])
def test_a_cluster_lost_while_fetching_a_finished_task_is_the_clusters_failure(status, lost):
    """A task the scheduler reports finished (or failed) whose result (or error) cannot
    be fetched any more, the scheduler or its worker gone meanwhile (distributed's
    CommClosedError is an OSError; a future whose data was lost is cancelled, "already
    forgotten"): a UsageError naming the cluster, not a traceback."""
    from concurrent.futures import CancelledError

    class Gone:
        def __init__(self):
            self.status = status

        def done(self):
            return True

        def result(self):
            if lost == "cancelled":
                raise CancelledError("_dask_work-1 cancelled for reason: already forgotten.")
            raise OSError("in <TCP (closed) ConnectionPool.gather>: Stream is closed")

        exception = result

    class Client:
        def submit(self, *args, **kwargs):
            return Gone()

    ex = object.__new__(executors.DaskExecutor)
    ex._client, ex._state, ex.workers = Client(), None, 1
    ex._address = "tcp://127.0.0.1:8786"
    task = executors.GroupTask("k", None, None, (), (0,))
    with pytest.raises(executors.UsageError) as got:
        list(ex._finished([task]))
    text = str(got.value)
    assert "the Dask cluster at tcp://127.0.0.1:8786 failed during the search" in text
    if lost == "closed":
        assert "OSError: in <TCP (closed) ConnectionPool.gather>: Stream is closed" in text
    else:
        assert "a task was cancelled: its worker, its data or the scheduler was lost" in text


def test_a_corrupt_optuna_store_is_one_line_naming_it(tmp_path, guarded_cli):
    pytest.importorskip("optuna")
    study = _study(tmp_path / "s", extra="search: {method: optuna, trials: 5, seed: 1}\n")
    out = tmp_path / "o"
    out.mkdir()
    (out / "optuna.db").write_bytes(b"\x00garbage, not SQLite\xff" * 64)
    guarded_cli(_pareto(study, out, "--workers", "1")).assert_one_line_error(
        str(out / "optuna.db"), "delete it"
    )


@pytest.mark.slow
def test_optuna_search_with_nsga2_gives_no_future_warning(tmp_path):
    pytest.importorskip("optuna")
    import warnings

    study = _study(
        tmp_path / "s", extra="search: {method: optuna, trials: 12, seed: 1, sampler: nsga2}\n"
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error", FutureWarning)
        res = run_study(load_study(study), out_dir=tmp_path / "o", workers=1, report=False)
    assert res.summary["search"]["trials"] == 12


@pytest.mark.slow
def test_a_failing_group_keeps_the_finished_ones(tmp_path, guarded_cli, monkeypatch):
    study = _study(tmp_path / "s")
    out = tmp_path / "o"
    real = executors.evaluate_group

    def flaky(spring, brake, *args, **kw):
        if spring is not None and spring.id == "k2":
            raise RuntimeError("the solver crashed")
        return real(spring, brake, *args, **kw)

    monkeypatch.setattr(executors, "evaluate_group", flaky)
    guarded_cli(_pareto(study, out, "--workers", "1")).assert_one_line_error(
        "k2|-", "RuntimeError: the solver crashed"
    )
    monkeypatch.undo()
    res = guarded_cli(_pareto(study, out, "--workers", "1"))
    assert res.status == 0 and "(3 evaluated, 8 from an earlier run)" in res.out


def test_solver_failed_designs_are_counted_and_never_on_the_front(tmp_path, monkeypatch):
    study = _study(tmp_path / "s")
    real = executors.evaluate_group

    def failing(*args, **kw):
        evals = real(*args, **kw)
        out = []
        for e in evals:
            if e.design_id == "k5":
                nan = {k: float("nan") for k in e.metrics}
                nan.update(cost_usd=e.metrics["cost_usd"], mass_kg=e.metrics["mass_kg"])
                e = dataclasses.replace(
                    e, metrics=nan, rated=True, statuses=("solver_failed:Restoration_Failed",)
                )
            out.append(e)
        return out

    monkeypatch.setattr(executors, "evaluate_group", failing)
    res = run_study(load_study(study), out_dir=tmp_path / "o", workers=1, report=False)
    row = res.designs.set_index("design_id").loc["k5"]
    assert not row["feasible"] and not row["pareto"]
    assert row["status"] == "solver_failed:Restoration_Failed"
    assert res.summary["solver_statuses"] == {"ok": 10, "solver_failed:Restoration_Failed": 1}
    assert "k5" not in res.summary["front"] and "k5-twin" in res.summary["front"]


# --------------------------------------------------------------- orphans
def _children(pid: int) -> list[int]:
    kids = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2 :].split()
        if int(fields[1]) == pid:
            kids.append(int(entry.name))
    return kids


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat[stat.rindex(")") + 2 :].split()[0] != "Z"  # a zombie has ended


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.slow
def test_sigkill_of_the_search_leaves_no_process_behind(root, tmp_path):
    # 1439 designs with the optimal allocation: many seconds of work for two workers
    cmd = [
        sys.executable,
        "-m",
        "sbwopt",
        "pareto",
        str(root / "studies/real-parts.yaml"),
        "--out",
        str(tmp_path / "o"),
        "--workers",
        "2",
        "--no-report",
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        family: set[int] = set()
        while time.monotonic() < deadline and proc.poll() is None:
            kids = _children(proc.pid)
            family.update(kids)
            for k in kids:
                family.update(_children(k))
            # two pool workers and the resource tracker
            if len(kids) >= 3 and (tmp_path / "o" / "evaluations.jsonl").exists():
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the search ended before its workers were up"
        assert len(family) >= 3, family
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        end = time.monotonic() + 5
        while time.monotonic() < end and any(_alive(p) for p in family):
            time.sleep(0.1)
        survivors = [p for p in family if _alive(p)]
        assert survivors == []
    finally:
        for p in family if "family" in locals() else ():
            if _alive(p):
                os.kill(p, signal.SIGKILL)
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_a_program_read_from_stdin_cannot_start_workers_and_says_so(tmp_path):
    """``python -`` (a program read from standard input) has no file for a spawned
    worker to run again: the search refuses in one line with exit 2 instead of
    waiting for workers that die before they start; with one worker it runs."""
    study = _study(tmp_path / "s")
    program = "import sys\nfrom sbwopt.cli import main\nsys.exit(main(sys.argv[1:]))\n"

    def run(*more: str) -> subprocess.CompletedProcess:
        return subprocess.run(
            [sys.executable, "-", *_pareto(study, tmp_path / f"o{len(more)}", *more)],
            input=program,
            capture_output=True,
            text=True,
            timeout=120,
            cwd=tmp_path,
        )

    two = run("--workers", "2")
    assert two.returncode == 2, two.stderr
    lines = [x for x in two.stderr.splitlines() if x.startswith("error:")]
    assert len(lines) == 1 and "worker processes cannot start" in lines[0], two.stderr
    assert "'<stdin>'" in lines[0] and "workers=1" in lines[0]
    one = run("--workers", "1", "--quiet")
    assert one.returncode == 0, one.stderr
    assert (tmp_path / "o3" / "designs.csv").exists()


def test_a_script_without_a_main_guard_is_told_to_add_one(tmp_path):
    """Spawned workers run the main script again: one that calls the search at its top
    level starts it again in each worker, where multiprocessing refuses, and every
    worker dies before its first group; the error says what to do."""
    study = _study(tmp_path / "s")
    script = tmp_path / "search.py"
    script.write_text(
        f"import sbwopt\nsbwopt.run_search(sbwopt.load_study({str(study)!r}), workers=2)\n"
    )
    proc = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode != 0
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith("sbwopt.errors.UsageError: workers: the worker processes died before")
    assert 'call the search under `if __name__ == "__main__":`' in last


def test_local_workers_leave_no_state_file_behind(tmp_path, monkeypatch):
    """The workers' start-up state (traces, weights, allocation) goes through a file
    of its own, removed when the search ends; the rows equal an in-process run."""
    import tempfile

    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    study = _study(tmp_path / "s")
    run_study(load_study(study), out_dir=tmp_path / "two", workers=2, report=False)
    summary = json.loads((tmp_path / "two" / "summary.json").read_text())
    assert summary["executor"] == {"kind": "local", "workers": 2}
    assert list(scratch.iterdir()) == []
    run_study(load_study(study), out_dir=tmp_path / "one", workers=1, report=False)
    _same_designs(tmp_path / "two", tmp_path / "one")


# --------------------------------------------------------------- outputs apart from inputs
def test_output_into_the_problems_folder_is_refused(tmp_path, guarded_cli):
    study = _study(tmp_path / "s", extra="output: p\n")
    guarded_cli(["pareto", str(study), "--no-report"]).assert_one_line_error(
        f"{study}: output", "problem trace", "may not overlap"
    )
    assert sorted(p.name for p in (tmp_path / "s" / "p").iterdir()) == ["run1.csv"]


@pytest.mark.parametrize("where", ["p/sub", ".", "..", "link"])
def test_out_overlapping_the_inputs_is_refused(tmp_path, guarded_cli, where):
    study = _study(tmp_path / "s")
    (tmp_path / "s" / "link").symlink_to(tmp_path / "s" / "p")
    out = tmp_path / "s" / where
    guarded_cli(_pareto(study, out)).assert_one_line_error("may not overlap")
    assert not (tmp_path / "s" / "p" / "designs.csv").exists()


def test_out_whose_results_a_catalogue_pattern_matches_is_refused(tmp_path, guarded_cli):
    study = _study(tmp_path / "s")
    study.write_text(
        study.read_text().replace("catalogs: [cat.yaml]", "catalogs: [cat.yaml, '**/*s.csv']")
    )
    (tmp_path / "s" / "c").mkdir()
    (tmp_path / "s" / "c" / "motors.csv").write_text(
        "id,peak_torque_nm,torque_constant_nm_per_a,resistance_ohm,mass_kg,cost_usd\n"
        "m9,3,0.05,0.1,1,100\n"
    )
    guarded_cli(_pareto(study, tmp_path / "s" / "out")).assert_one_line_error(
        "catalogs pattern", "may not overlap"
    )


# --------------------------------------------------------------- ties below the resolution
def test_round_off_in_the_pi_decides_no_dominance(tmp_path, monkeypatch):
    # k5 and k5-twin render τ = 5θ exactly; their PI are round-off (1e-31, 1e-34), far
    # below the resolution tied to the demand (1e-9 × mean torque² = 1e-9 × 2 (N·m)²): a tie
    study = _study(tmp_path / "s", k=5.0)
    real = executors.evaluate_group
    noise = {"k5": 1e-31, "k5-twin": 1e-34}

    def noisy(*args, **kw):
        return [
            dataclasses.replace(e, metrics={**e.metrics, "pi_nm2": noise[e.design_id]})
            if e.design_id in noise
            else e
            for e in real(*args, **kw)
        ]

    monkeypatch.setattr(executors, "evaluate_group", noisy)
    res = run_study(load_study(study), out_dir=tmp_path / "o", workers=1, report=False)
    front = set(res.summary["front"])
    assert {"k5", "k5-twin"} <= front
    floor = res.summary["comparison_floors"]["pi_nm2"]
    assert floor == pytest.approx(1e-9 * 0.5 * 25 * 0.16, rel=0.02)  # mean((5θ)²), θ = 0.4 sin


def test_a_motor_alone_is_dominated_by_a_cheaper_spring_and_motor_despite_round_off(
    tmp_path, monkeypatch
):
    # τ = 4θ: every design with a motor renders it exactly; the solver's round-off leaves
    # PI 1.3e-34 (N·m)² with a spring and 0 without.  The motor m alone (100 USD, 102 J) is then
    # worse than the spring k5 with motor m2 (81 USD, 7.5 J) in cost and energy and equal in PI
    study = _study(tmp_path / "s")
    real = executors.evaluate_group

    def round_off(*args, **kw):
        return [
            dataclasses.replace(e, metrics={**e.metrics, "pi_nm2": 1.3e-34})
            if e.spring_id and e.motor_id
            else e
            for e in real(*args, **kw)
        ]

    monkeypatch.setattr(executors, "evaluate_group", round_off)
    res = run_study(load_study(study), out_dir=tmp_path / "o", workers=1, report=False)
    row = res.designs.set_index("design_id")
    assert row.loc["m", "pi_nm2"] == 0.0 and row.loc["k5+m2", "pi_nm2"] == 1.3e-34
    assert row.loc["k5+m2", "cost_usd"] < row.loc["m", "cost_usd"]
    assert row.loc["k5+m2", "energy_j"] < row.loc["m", "energy_j"]
    assert not row.loc["m", "pareto"]
    # k2+m (100.5 USD, 25.6 J) falls too; k5+m stays (the least energy with PI 0)
    assert set(res.summary["front"]) == {
        "k2",
        "k5",
        "k5-twin",
        "k5+m",
        "k5-twin+m",
        "k5+m2",
        "k5-twin+m2",
        "k2+m2",
        "m2",
    }


def _brute_front(v: np.ndarray) -> np.ndarray:
    le = np.all(v[:, None, :] <= v[None, :, :], axis=2)
    lt = np.any(v[:, None, :] < v[None, :, :], axis=2)
    return ~np.any(le & lt, axis=0)


tiny = st.sampled_from([0.0, 1e-34, 1e-31, 3e-12, 2e-10, 1e-3, 1.0, 2.0])


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.sampled_from([1.0, 2.0, 3.0]), tiny, tiny), min_size=1, max_size=12),
    st.randoms(use_true_random=False),
)
def test_front_under_floors_is_non_dominated_and_order_free(rows, rnd):
    from sbwopt.search.compare import comparable

    floors = np.array([0.0, 1e-9, 1e-9])
    v = np.array(rows, float)
    c = comparable(v, floors)
    mask = non_dominated(c)
    np.testing.assert_array_equal(mask, _brute_front(c))
    # values closer than a floor never separate: below the floor everything is 0
    assert np.all(c[:, 1:][v[:, 1:] < 5e-10] == 0.0)
    perm = list(range(len(v)))
    rnd.shuffle(perm)
    again = non_dominated(comparable(v[perm], floors))
    np.testing.assert_array_equal(again, mask[perm])
