"""Trace loading, validation, derived rate and saving."""

from __future__ import annotations

import numpy as np
import pytest

from sbwopt.errors import TraceError
from sbwopt.trace import Trace, derive_rate, load_trace


def write(tmp_path, text, name="t.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_load_si_columns_and_extras(tmp_path):
    p = write(
        tmp_path,
        "time_s,steer_angle_rad,steer_rate_rad_s,torque_nm,speed_m_s,"
        "lat_accel_m_s2,yaw_rate_rad_s,comment_col\n"
        "0,0.0,1.0,0.5,13.3,0.1,0.01,a\n0.01,0.01,1.0,0.6,13.3,0.2,0.02,b\n"
        "0.02,0.02,1.0,0.7,13.3,0.3,0.03,c\n",
    )
    tr = load_trace(p)
    assert tr.n == 3 and tr.name == "t"
    assert tr.dt_s == pytest.approx(0.01)
    np.testing.assert_allclose(tr.torque_nm, [0.5, 0.6, 0.7])
    np.testing.assert_allclose(tr.steer_rate_rad_s, [1.0, 1.0, 1.0])
    np.testing.assert_allclose(tr.lat_accel_m_s2, [0.1, 0.2, 0.3])
    assert tr.speed_m_s is not None and tr.yaw_rate_rad_s is not None


def test_degree_columns_are_converted(tmp_path):
    p = write(
        tmp_path, "time_s,steer_angle_deg,steer_rate_deg_s,torque_nm\n0,90,180,1\n0.5,180,180,1\n"
    )
    tr = load_trace(p)
    np.testing.assert_allclose(tr.steer_angle_rad, [np.pi / 2, np.pi])
    np.testing.assert_allclose(tr.steer_rate_rad_s, [np.pi, np.pi])


def test_missing_rate_is_derived_exactly_for_a_quadratic(tmp_path):
    # numpy.gradient with edge_order=2 is exact on a quadratic: dθ/dt = 2·a·t
    t = np.arange(0, 1.0001, 0.1)
    theta = 0.3 * t**2
    lines = "\n".join(f"{float(ti)!r},{float(th)!r},0" for ti, th in zip(t, theta, strict=True))
    tr = load_trace(write(tmp_path, "time_s,steer_angle_rad,torque_nm\n" + lines + "\n"))
    np.testing.assert_allclose(tr.steer_rate_rad_s, 0.6 * t, atol=1e-12)
    np.testing.assert_allclose(derive_rate(t, theta), 0.6 * t, atol=1e-12)


def test_save_and_reload_round_trip(tmp_path):
    t = np.arange(0, 2, 0.01)
    tr = Trace.from_arrays(
        t, 0.5 * np.sin(t), np.cos(t), speed_m_s=np.full_like(t, 13.3), name="x"
    )
    path = tr.save_csv(tmp_path / "sub" / "x.csv")
    back = load_trace(path)
    header = path.read_text().splitlines()[0]
    assert header == "time_s,steer_angle_rad,steer_rate_rad_s,torque_nm,speed_m_s"
    for a, b in [
        (tr.time_s, back.time_s),
        (tr.steer_angle_rad, back.steer_angle_rad),
        (tr.steer_rate_rad_s, back.steer_rate_rad_s),
        (tr.torque_nm, back.torque_nm),
    ]:
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)
    assert back.lat_accel_m_s2 is None


def test_arrays_are_read_only():
    tr = Trace.from_arrays([0, 1], [0, 1], [0, 1])
    with pytest.raises(ValueError):
        tr.torque_nm[0] = 3.0


@pytest.mark.parametrize(
    "text, where, what",
    [
        ("time_s,steer_angle_rad\n0,0\n1,1\n", "t.csv", "missing required column torque_nm"),
        (
            "time_s,torque_nm\n0,0\n1,1\n",
            "t.csv",
            "missing required column steer_angle_rad or steer_angle_deg",
        ),
        (
            "time_s,steer_angle_rad,torque_nm\n0,0,0\n0.1,nan,0\n0.2,0,0\n",
            "t.csv: line 3",
            "column steer_angle_rad: value 'nan' is not a finite number",
        ),
        (
            "time_s,steer_angle_rad,torque_nm\n0,0,0\n0.1,0,inf\n",
            "t.csv: line 3",
            "column torque_nm: value 'inf'",
        ),
        (
            "time_s,steer_angle_rad,torque_nm\n0,0,0\n0.1,0,abc\n",
            "t.csv: line 3",
            "value 'abc' is not a finite number",
        ),
        (
            "time_s,steer_angle_rad,torque_nm\n0,0,0\n0.1,0,\n",
            "t.csv: line 3",
            "value '' is not a finite number",
        ),
        (
            "time_s,steer_angle_rad,torque_nm\n0,0,0\n0.1,0,0\n0.1,0,0\n",
            "t.csv: line 4",
            "column time_s must increase",
        ),
        (
            "time_s,steer_angle_rad,torque_nm\n0,0,0\n0.2,0,0\n0.1,0,0\n",
            "t.csv: line 4",
            "column time_s must increase",
        ),
        (
            "time_s,steer_angle_rad,torque_nm\n0,0,0\n0.1,0,0\n0.25,0,0\n0.3,0,0\n",
            "t.csv: line 4",
            "uniform step",
        ),
        ("time_s,steer_angle_rad,torque_nm\n0,0,0\n", "t.csv", "at least 2 data rows, got 1"),
        (
            "time_s,steer_angle_grad,torque_nm\n0,0,0\n1,0,0\n",
            "t.csv",
            "column 'steer_angle_grad' has unknown unit suffix 'grad'",
        ),
        (
            "time_s,steer_angle_rad,torque_lbft\n0,0,0\n1,0,0\n",
            "t.csv",
            "unknown unit suffix 'lbft'",
        ),
        (
            "time_s,steer_angle_rad,steer_angle_deg,torque_nm\n0,0,0,0\n1,0,0,0\n",
            "t.csv",
            "both give steer_angle",
        ),
        ("", "t.csv", "file is empty"),
    ],
)
def test_bad_traces_are_refused_with_location(tmp_path, monkeypatch, text, where, what):
    monkeypatch.chdir(tmp_path)
    write(tmp_path, text)
    with pytest.raises(TraceError) as info:
        load_trace("t.csv")
    msg = str(info.value)
    assert msg.startswith(where + ": "), msg
    assert what in msg, msg


def test_missing_file(tmp_path):
    with pytest.raises(TraceError, match="nope.csv: file not found"):
        load_trace(tmp_path / "nope.csv")


def test_fix_is_suggested(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write(tmp_path, "time_s,steer_angle_rad,torque_nm\n0,0,0\n0.1,0,0\n0.25,0,0\n")
    with pytest.raises(TraceError, match=r"\(resample the record onto a uniform time grid\)$"):
        load_trace("t.csv")


def test_from_arrays_validation():
    with pytest.raises(TraceError, match="has 2 samples but time_s has 3"):
        Trace.from_arrays([0, 1, 2], [0, 1], [0, 1, 2])
    with pytest.raises(
        TraceError, match="sample 1: column steer_angle_rad: value nan is not finite"
    ):
        Trace.from_arrays([0, 1, 2], [0, np.nan, 1], [0, 1, 2])
    with pytest.raises(TraceError, match="at least 2 samples"):
        Trace.from_arrays([0], [0], [0])
