"""Progress of a search: timed plain lines off a terminal (fake clock), a bar on one, quiet."""

from __future__ import annotations

import io

import pytest

from sbwopt.search.progress import Progress, format_duration


class FakeClock:
    """A clock that moves only when told."""

    def __init__(self) -> None:
        self.t = 1000.0

    def __call__(self) -> float:
        return self.t


def _lines(clock: FakeClock, total: int = 100) -> tuple[Progress, io.StringIO]:
    out = io.StringIO()
    bar = Progress(total, out, "designs", clock=clock, stamp=lambda: "12:00:00", heartbeat=False)
    return bar, out


@pytest.mark.parametrize(
    "seconds, text",
    [(0.4, "0 s"), (48, "48 s"), (108, "1 min 48 s"), (120, "2 min"), (7500, "2 h 5 min")],
)
def test_durations_read_as_people_say_them(seconds, text):
    assert format_duration(seconds) == text


def test_plain_lines_every_interval_with_rate_and_time_left():
    clock = FakeClock()
    bar, out = _lines(clock)
    assert bar.mode == "lines"
    clock.t += 5
    bar.update(10)  # 5 s in: not due yet
    assert out.getvalue() == ""
    clock.t += 5
    bar.update(10)  # 10 s in, 20 of 100: 2 designs/s, 80 left -> 40 s
    assert out.getvalue() == (
        "[12:00:00] 20/100 designs (20.0 %), 2.00 designs/s, about 40 s left\n"
    )
    clock.t += 5
    bar.poll()  # 5 s after the last line: nothing
    clock.t += 5
    bar.poll()  # 20 s in, still 20 done (a long group): 1 design/s, 80 left -> 1 min 20 s
    assert out.getvalue().splitlines()[-1] == (
        "[12:00:00] 20/100 designs (20.0 %), 1.00 designs/s, about 1 min 20 s left"
    )
    clock.t += 10
    bar.update(80)
    bar.close()
    lines = out.getvalue().splitlines()
    assert lines[-1] == "[12:00:00] 100/100 designs (100.0 %), done in 30 s"
    assert len(lines) == 4  # 10 s, 20 s, 30 s (the update), and the close


def test_before_the_first_unit_the_line_says_the_rate_is_not_known():
    clock = FakeClock()
    bar, out = _lines(clock, total=1439)
    clock.t += 12
    bar.poll()
    assert out.getvalue() == (
        "[12:00:00] 0/1439 designs (0.0 %), 12 s so far, rate not known yet\n"
    )


def test_the_heartbeat_writes_while_no_unit_finishes(monkeypatch):
    monkeypatch.setattr("sbwopt.search.progress._HEARTBEAT_S", 0.01)
    out = io.StringIO()
    bar = Progress(10, out, "designs", interval_s=0.0, stamp=lambda: "t", heartbeat=True)
    try:
        for _ in range(200):  # wait for the heartbeat's first line
            if out.getvalue():
                break
            bar._stop.wait(0.01)
    finally:
        bar.close()
    assert out.getvalue().splitlines()[0].startswith("[t] 0/10 designs (0.0 %)")


@pytest.mark.parametrize("quiet, stream", [(True, io.StringIO()), (False, None)])
def test_quiet_or_no_stream_writes_nothing(quiet, stream):
    clock = FakeClock()
    bar = Progress(10, stream, quiet=quiet, clock=clock, heartbeat=False)
    assert not bar.enabled
    clock.t += 60
    bar.update(10)
    bar.close()
    if stream is not None:
        assert stream.getvalue() == ""


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_terminal_gets_a_bar_with_count_rate_and_time_left():
    out = _Terminal()
    bar = Progress(40, out, "designs", heartbeat=False)
    assert bar.mode == "bar"
    bar.update(12)
    bar.close()
    text = out.getvalue()
    assert "12/40" in text and "40/40" not in text
    assert "design/s" in text or "s/design" in text
    assert text.endswith("\n")


def test_a_run_that_stops_part_way_ends_without_a_last_count():
    clock = FakeClock()
    bar, out = _lines(clock, total=10)
    clock.t += 1
    bar.update(4)
    bar.close()  # a failed group ended the run: its error is the last word
    assert out.getvalue() == ""


def test_designs_reported_within_a_group_move_the_count_once():
    """A group of 60 designs reports chunks of 25, 25 and 10 as they finish: the plain line
    10 s in shows the 25 already done (2.50 designs/s, 75 left: 30 s), and the group's
    end (update(60)) adds none twice; a second group reported whole ends at 100."""
    clock = FakeClock()
    bar, out = _lines(clock)
    clock.t += 10
    bar.advance(25)
    assert out.getvalue() == (
        "[12:00:00] 25/100 designs (25.0 %), 2.50 designs/s, about 30 s left\n"
    )
    bar.advance(25)
    bar.advance(10)
    bar.update(60)  # the group ends: its 60 designs were all reported already
    assert bar.done == 60
    clock.t += 10
    bar.update(40)  # a group from a worker process, reported whole
    bar.close()
    lines = out.getvalue().splitlines()
    assert lines[-1] == "[12:00:00] 100/100 designs (100.0 %), done in 20 s"
    assert len(lines) == 3  # 10 s, 20 s (the update), and the close


def test_a_search_in_process_advances_within_a_group(tmp_path, monkeypatch):
    """One group of 28 motor-only designs evaluated in this process, in chunks of 16
    motors: the progress hears 16 and then 12 designs before the group ends."""
    import sbwopt.search.evaluate as ev_mod
    from sbwopt.search.progress import Progress as RealProgress

    calls: list[tuple[str, int]] = []

    class Spy(RealProgress):
        def advance(self, n: int) -> None:
            calls.append(("advance", n))
            super().advance(n)

        def update(self, n: int) -> None:
            calls.append(("update", n))
            super().update(n)

    monkeypatch.setattr(ev_mod, "_CHUNK_SAMPLES", 1)
    monkeypatch.setattr("sbwopt.search.run.Progress", Spy)
    from pathlib import Path

    from sbwopt.search import run_search
    from sbwopt.study import load_study

    root = Path(__file__).resolve().parents[1]
    motors = [f"m{i}" for i in range(28)]
    cat = tmp_path / "cat.yaml"
    cat.write_text(
        "motors:\n"
        + "".join(
            f"  - {{id: {m}, peak_torque_nm: {5 + i}, torque_constant_nm_per_a: 0.06, "
            "resistance_ohm: 0.2, mass_kg: 1, cost_usd: 10}\n"
            for i, m in enumerate(motors)
        )
    )
    trace = root / "problems/thesis/iso3888-1_48kph_run1.csv"
    study = tmp_path / "s.yaml"
    study.write_text(
        f"name: s\nproblems: [{trace}]\ncatalogs: [{cat}]\n"
        "design_space: {springs: [], brakes: [], motors: all}\n"
        "allocation: {strategy: heuristic}\nobjectives: [cost_usd, energy_j]\n"
    )
    run_search(load_study(study), workers=1, progress=io.StringIO())
    assert calls == [("advance", 16), ("advance", 12), ("update", 28)]
