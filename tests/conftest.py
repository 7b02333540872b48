"""Shared fixtures: small hand-made parts and traces with known answers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def root() -> Path:
    """The repository root."""
    return ROOT


@pytest.fixture(scope="session")
def simple_parts():
    """A 5 N·m/rad spring, a linear 2 N·m/A brake (R 10 Ω, 1 A max) and a motor."""
    from sbwopt.components import Motor, MRBrake, Spring

    spring = Spring(id="k5", rate_nm_per_rad=5.0, mass_kg=0.5, cost_usd=1.0)
    brake = MRBrake(
        id="b2",
        coil_resistance_ohm=10.0,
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
        mass_kg=2.0,
        cost_usd=200.0,
    )
    return spring, brake, motor


@pytest.fixture
def hand_csv(tmp_path):
    """θ = 1, 2, −1 rad, τ = 1, 3, −2 N·m: least squares k = 9/6 = 1.5 N·m/rad."""
    p = tmp_path / "hand.csv"
    p.write_text(
        "time_s,steer_angle_rad,steer_rate_rad_s,torque_nm\n"
        "0.0,1.0,0.0,1.0\n0.1,2.0,0.0,3.0\n0.2,-1.0,0.0,-2.0\n"
    )
    return p


def make_trace(theta, omega, tau, dt=0.1):
    """A trace from explicit angle, rate and torque samples."""
    from sbwopt.trace import Trace

    theta = np.asarray(theta, float)
    t = np.arange(len(theta)) * dt
    return Trace.from_arrays(
        t, theta, np.asarray(tau, float), np.asarray(omega, float), name="hand"
    )


def local_cluster(n_workers: int = 2, **options):
    """A Dask LocalCluster on this machine: single-threaded worker processes, no dashboard
    (``options`` override those settings)."""
    import distributed

    settings = dict(
        n_workers=n_workers,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
    )
    settings.update(options)
    return distributed.LocalCluster(**settings)


class CliOutcome:
    """What one in-process ``sbwopt`` call did: exit status, stdout, stderr, peak memory."""

    def __init__(self, status: int, out: str, err: str, peak_bytes: int):
        self.status = status
        self.out = out
        self.err = err
        self.peak_bytes = peak_bytes

    def assert_one_line_error(self, *fragments: str, max_peak_bytes: int = 256 * 2**20) -> str:
        """Exit 2 with exactly one ``error:`` line on stderr containing every fragment.

        The call's peak Python allocation must also stay below ``max_peak_bytes``
        (256 MiB by default: a small hostile file must not blow up in memory).
        """
        lines = [ln for ln in self.err.splitlines() if ln.strip()]
        assert self.status == 2, (self.status, self.err[-2000:])
        assert self.peak_bytes < max_peak_bytes, (self.peak_bytes, self.err[-2000:])
        assert len(lines) == 1, self.err[-2000:]
        assert lines[0].startswith("error: "), lines[0]
        assert "Traceback" not in self.err
        for frag in fragments:
            assert frag in lines[0], (frag, lines[0])
        return lines[0]


@pytest.fixture
def guarded_cli(capsys):
    """Run ``sbwopt.cli.main(argv)`` in this process under a hang guard and a memory probe.

    A call still running after ``limit_s`` seconds (5 by default) fails the test
    with a ``TimeoutError`` (SIGALRM); ``peak_bytes`` is the peak of Python
    allocations during the call (tracemalloc), so a loader that expands a small
    hostile file into a huge object shows up.  Returns a :class:`CliOutcome`.
    """
    import signal
    import tracemalloc

    from sbwopt.cli import main

    def run(argv, limit_s: float = 5.0) -> CliOutcome:
        def _hang(signum, frame):
            raise TimeoutError(f"sbwopt {' '.join(map(str, argv))} ran past {limit_s} s")

        capsys.readouterr()
        old = signal.signal(signal.SIGALRM, _hang)
        tracemalloc.start()
        signal.setitimer(signal.ITIMER_REAL, limit_s)
        try:
            status = main([str(a) for a in argv])
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, old)
            _, peak = tracemalloc.get_traced_memory()
            tracemalloc.stop()
        cap = capsys.readouterr()
        return CliOutcome(status, cap.out, cap.err, peak)

    return run
