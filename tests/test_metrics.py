"""Metric definitions (docs/allocation.md) checked on hand-computed cases."""

from __future__ import annotations

import numpy as np
import pytest

from sbwopt.metrics import METRIC_NAMES, Metrics, aggregate_metrics, compute_metrics, trapezoid


def test_trapezoid_by_hand():
    # (0 + 2)/2·0.5 + (2 + 4)/2·0.5 + (4 + 0)/2·0.5 = 0.5 + 1.5 + 1.0
    assert trapezoid(np.array([0.0, 2.0, 4.0, 0.0]), 0.5) == pytest.approx(3.0)
    assert trapezoid(np.array([7.0]), 0.5) == 0.0


def test_compute_metrics_by_hand():
    req = np.array([1.0, 2.0, -1.0, 0.0])
    ts = np.array([0.5, 0.5, 0.0, 0.0])
    tb = np.array([0.5, 1.0, 0.0, 0.0])
    tm = np.array([0.0, 0.0, -1.0, 0.0])
    ib = np.array([0.25, 0.5, 0.0, 0.0])
    im = np.array([0.0, 0.0, -10.0, 1e-7])
    m = compute_metrics(
        req,
        ts,
        tb,
        tm,
        ib,
        im,
        0.1,
        brake_resistance_ohm=20.0,
        motor_resistance_ohm=0.1,
        cost_usd=301.0,
        mass_kg=3.0,
    )
    # errors: 0, 0.5, 0, 0 -> mean of squares 0.0625
    assert m.pi_nm2 == pytest.approx(0.0625)
    # brake power 20·i²: 1.25, 5, 0, 0 -> trapz 0.1·(6.25 - 0.625) = 0.5625
    assert m.brake_energy_j == pytest.approx(0.5625)
    # motor power 0.1·i²: 0, 0, 10, 1e-15 -> 0.1·(10 + 1e-15 - 0.5e-15)
    assert m.motor_energy_j == pytest.approx(1.0)
    assert m.energy_j == pytest.approx(1.5625)
    assert m.peak_brake_power_w == pytest.approx(5.0)
    assert m.peak_motor_power_w == pytest.approx(10.0)
    assert m.peak_motor_current_a == pytest.approx(10.0)
    assert m.peak_brake_torque_nm == 1.0 and m.peak_spring_torque_nm == 0.5
    assert m.peak_sbw_torque_nm == 1.5
    assert m.brake_on_pct == pytest.approx(50.0)
    assert m.motor_on_pct == pytest.approx(25.0)  # 1e-7 A is not "on"
    assert m.rms_motor_torque_nm == pytest.approx(0.5)
    assert (m.cost_usd, m.mass_kg) == (301.0, 3.0)
    assert set(m.to_dict()) == set(METRIC_NAMES)


def _m(**kw):
    base = dict.fromkeys(METRIC_NAMES, 0.0)
    base.update(kw)
    return Metrics(**base)


def test_aggregation_means_and_maxima():
    a = _m(
        pi_nm2=1.0,
        energy_j=10.0,
        peak_motor_torque_nm=2.0,
        motor_on_pct=10.0,
        rms_motor_torque_nm=3.0,
        cost_usd=5.0,
    )
    b = _m(
        pi_nm2=3.0,
        energy_j=30.0,
        peak_motor_torque_nm=1.0,
        motor_on_pct=30.0,
        rms_motor_torque_nm=4.0,
        cost_usd=5.0,
    )
    agg = aggregate_metrics([a, b])
    assert agg.pi_nm2 == 2.0 and agg.energy_j == 20.0 and agg.motor_on_pct == 20.0
    assert agg.peak_motor_torque_nm == 2.0
    assert agg.rms_motor_torque_nm == pytest.approx(np.sqrt(12.5))
    assert agg.cost_usd == 5.0
    w = aggregate_metrics([a, b], weights=[3, 1])
    assert w.energy_j == pytest.approx(15.0) and w.peak_motor_torque_nm == 2.0


def test_aggregation_rejects_bad_weights():
    with pytest.raises(ValueError, match="non-negative"):
        aggregate_metrics([_m(), _m()], weights=[1, -1])
    with pytest.raises(ValueError):
        aggregate_metrics([])


def test_metrics_are_a_read_only_dict_with_attributes():
    import json
    import pickle

    m = _m(energy_j=2.5, pi_nm2=1e-3)
    assert isinstance(m, dict) and list(m) == list(METRIC_NAMES)
    assert m["energy_j"] == m.energy_j and json.loads(json.dumps(m)) == dict(m)
    assert pickle.loads(pickle.dumps(m)) == m
    for change in (
        lambda: m.__setitem__("energy_j", 0.0),
        lambda: m.update(energy_j=0.0),
        lambda: setattr(m, "energy_j", 0.0),
        lambda: m.pop("energy_j"),
    ):
        with pytest.raises(TypeError, match="read-only"):
            change()
    with pytest.raises(TypeError, match="missing"):
        Metrics(energy_j=1.0)
    with pytest.raises(AttributeError):
        _ = m.energy_kwh
