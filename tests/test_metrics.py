"""Tests of vicontrol.simulation.metrics on synthetic signals with known answers."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from vicontrol.exceptions import ParameterError
from vicontrol.simulation.metrics import (
    contact_phases,
    force_metrics,
    position_metrics,
    torque_metrics,
)


def test_contact_phases():
    m = np.array([0, 1, 1, 0, 0, 1, 0, 1, 1, 1], bool)
    assert contact_phases(m) == [(1, 3), (5, 6), (7, 10)]
    assert contact_phases(np.ones(4, bool)) == [(0, 4)]
    assert contact_phases(np.zeros(4, bool)) == []
    assert contact_phases(np.array([], bool)) == []
    assert all(isinstance(i, int) for p in contact_phases(m) for i in p)


def _step_response(F_d, zeta, w, t):
    wd = w * math.sqrt(1 - zeta**2)
    r = zeta / math.sqrt(1 - zeta**2)
    return F_d * (1 - np.exp(-zeta * w * t) * (np.cos(wd * t) + r * np.sin(wd * t)))


def _brute_settling(t, f, F_d, tol):
    """Walk backwards to the last sample outside the band."""
    for k in range(len(t) - 1, -1, -1):
        if abs(f[k] - F_d) > tol * F_d:
            return t[k + 1] - t[0] if k + 1 < len(t) else math.nan
    return 0.0


def test_second_order_step_response():
    F_d, zeta, w = 50.0, 0.3, 10.0
    t = np.arange(0.0, 5.0, 1e-4)
    f = _step_response(F_d, zeta, w, t)
    res = force_metrics(t, f, np.full_like(t, F_d), np.ones_like(t, bool))
    assert res["n_contact_phases"] == 1
    assert res["force_desired_n"] == pytest.approx(F_d)
    expected_os = 100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))
    assert res["force_overshoot_pct"] == pytest.approx(expected_os, abs=1e-4)
    assert res["force_peak_n"] == pytest.approx(F_d * (1 + expected_os / 100), abs=1e-4)
    ts2 = _brute_settling(t, f, F_d, 0.02)
    ts5 = _brute_settling(t, f, F_d, 0.05)
    assert res["force_settling_time_s"] == pytest.approx(ts2, abs=1e-12)
    assert res["force_settling_time_5pct_s"] == pytest.approx(ts5, abs=1e-12)
    # Consistent with the envelope estimate -ln(tol sqrt(1 - zeta^2)) / (zeta w).
    env2 = -math.log(0.02 * math.sqrt(1 - zeta**2)) / (zeta * w)
    assert 0.5 * env2 < ts2 <= env2
    assert ts5 < ts2
    # Settled: steady-state error over the last second is tiny.
    assert abs(res["force_steady_state_error_n"]) < 1e-3


def _piecewise():
    """Phase [1, 4) s: f ramps 0 -> 60 N over [1, 1.5), 60 N on [1.5, 2), 52 N on [2, 3),
    50.5 N on [3, 4); F_d = 50 N. Exact: overshoot 20 %, 5 % settling 1.0 s, 2 % settling
    2.0 s, steady-state error +0.5 N (1 %)."""
    k = np.arange(500)
    t = k * 0.01
    f = np.zeros_like(t)
    f_d = np.zeros_like(t)
    phase = (k >= 100) & (k < 400)
    f_d[phase] = 50.0
    ramp = (k >= 100) & (k < 150)
    f[ramp] = 60.0 * (k[ramp] - 100) / 50.0
    f[(k >= 150) & (k < 200)] = 60.0
    f[(k >= 200) & (k < 300)] = 52.0
    f[(k >= 300) & (k < 400)] = 50.5
    f[k >= 400] = 0.0
    return t, f, f_d, phase


def test_piecewise_exact_values():
    t, f, f_d, phase = _piecewise()
    res = force_metrics(t, f, f_d, phase, ss_window=0.5)
    assert res["force_desired_n"] == 50.0
    assert res["force_overshoot_pct"] == pytest.approx(20.0)
    assert res["force_settling_time_5pct_s"] == pytest.approx(1.0)
    assert res["force_settling_time_s"] == pytest.approx(2.0)
    assert res["force_steady_state_error_n"] == pytest.approx(0.5)
    assert res["force_steady_state_error_pct"] == pytest.approx(1.0)
    assert res["force_peak_n"] == pytest.approx(60.0)
    (p,) = res["phases"]
    assert p["start_s"] == pytest.approx(1.0)
    assert p["stop_s"] == pytest.approx(3.99)
    assert (p["start_index"], p["stop_index"]) == (100, 400)
    # IAE: trapezoid of |f - 50| over the phase samples, computed independently.
    e = np.abs(f[100:400] - 50.0)
    iae = sum(0.5 * (e[i] + e[i + 1]) * 0.01 for i in range(len(e) - 1))
    assert res["force_iae_n_s"] == pytest.approx(iae)
    rms = math.sqrt(sum(v * v for v in e) / len(e))
    assert res["force_rms_error_n"] == pytest.approx(rms)
    json.dumps(res)


def test_constant_offset_steady_state_error():
    t = np.linspace(0, 3, 3001)
    f = np.full_like(t, 47.0)
    res = force_metrics(t, f, np.full_like(t, 50.0), np.ones_like(t, bool))
    assert res["force_steady_state_error_n"] == pytest.approx(-3.0)
    assert res["force_steady_state_error_pct"] == pytest.approx(-6.0)
    assert res["force_overshoot_pct"] == 0.0
    # 6 % off: never inside either band.
    assert math.isnan(res["force_settling_time_s"])
    assert math.isnan(res["force_settling_time_5pct_s"])
    # Always within 2 %: settles at once.
    res = force_metrics(t, np.full_like(t, 50.5), np.full_like(t, 50.0), np.ones_like(t, bool))
    assert res["force_settling_time_s"] == 0.0


def test_two_phases():
    t = np.arange(1000) * 0.01
    mask = ((t >= 1) & (t < 3)) | ((t >= 5) & (t < 8))
    f_d = np.where(t < 4, 5.0, 10.0) * mask
    f = f_d + np.where(t < 4, 0.1, -0.4) * mask
    res = force_metrics(t, f, f_d, mask)
    assert res["n_contact_phases"] == 2
    p1, p2 = res["phases"]
    assert (p1["start_index"], p1["stop_index"]) == (100, 300)
    assert (p2["start_index"], p2["stop_index"]) == (500, 800)
    assert p1["force_desired_n"] == pytest.approx(5.0)
    assert p2["force_desired_n"] == pytest.approx(10.0)
    assert p2["force_steady_state_error_n"] == pytest.approx(-0.4)
    # Top level = first phase.
    assert res["force_desired_n"] == pytest.approx(5.0)
    assert res["force_steady_state_error_pct"] == pytest.approx(2.0)
    # RMS over all 500 contact samples.
    assert res["force_rms_error_n"] == pytest.approx(math.sqrt((200 * 0.01 + 300 * 0.16) / 500))
    assert res["force_iae_n_s"] == pytest.approx(0.1 * 1.99 + 0.4 * 2.99)


def test_no_contact_phase_and_zero_force():
    t = np.linspace(0, 1, 101)
    res = force_metrics(t, np.zeros_like(t), np.zeros_like(t), np.zeros_like(t, bool))
    assert res["n_contact_phases"] == 0
    assert res["phases"] == []
    for k in ("force_desired_n", "force_overshoot_pct", "force_settling_time_s",
              "force_steady_state_error_n", "force_rms_error_n", "force_iae_n_s"):
        assert math.isnan(res[k])
    json.dumps(res)  # nan is allowed by json
    res = force_metrics(t, np.full_like(t, 0.2), np.zeros_like(t), np.ones_like(t, bool))
    assert res["force_desired_n"] == 0.0
    assert res["force_steady_state_error_n"] == pytest.approx(0.2)
    for k in ("force_overshoot_pct", "force_settling_time_s", "force_settling_time_5pct_s",
              "force_steady_state_error_pct"):
        assert math.isnan(res[k])


def test_force_metrics_validation():
    t = np.linspace(0, 1, 11)
    with pytest.raises(ParameterError, match=r"^f = "):
        force_metrics(t, np.zeros(10), np.zeros(11), np.ones(11, bool))
    with pytest.raises(ParameterError, match=r"^t = "):
        force_metrics(t[::-1], np.zeros(11), np.zeros(11), np.ones(11, bool))
    with pytest.raises(ParameterError, match=r"^ss_window = "):
        force_metrics(t, np.zeros(11), np.zeros(11), np.ones(11, bool), ss_window=0)


def test_position_metrics_sinusoid():
    t = np.arange(0, 2.0, 1e-3)  # whole number of periods of 5 Hz
    A = 0.01
    X_d = np.stack([np.zeros_like(t), np.full_like(t, 0.5)], axis=1)
    X = X_d + np.stack([A * np.sin(2 * np.pi * 5 * t), np.where(t < 1, 0.002, -0.001)], axis=1)
    free = t < 1
    res = position_metrics(t, X, X_d, ["x", "z"], free, ~free)
    assert res["x"]["rms_error_m"] == pytest.approx(A / math.sqrt(2), rel=1e-9)
    assert res["x"]["max_abs_error_m"] == pytest.approx(A, rel=1e-6)
    assert res["z"]["rms_error_free_m"] == pytest.approx(0.002)
    assert res["z"]["rms_error_contact_m"] == pytest.approx(0.001)
    assert res["z"]["rms_error_m"] == pytest.approx(math.sqrt((0.002**2 + 0.001**2) / 2))
    res = position_metrics(t, X, X_d, ["x", "z"], free, np.zeros_like(free))
    assert math.isnan(res["z"]["rms_error_contact_m"])
    json.dumps(res)
    with pytest.raises(ParameterError, match=r"^X = "):
        position_metrics(t, X, X_d, ["x"], free, ~free)


def test_torque_metrics_square_wave():
    # Square wave of amplitude 2 N m and period 0.2 s on joint 0, constant -3 N m on joint 1.
    dt = 1e-3
    t = np.arange(0, 1.0 + dt / 2, dt)  # 1001 samples, duration 1 s
    sq = np.where(np.floor(t / 0.1 + 1e-9).astype(int) % 2 == 0, 2.0, -2.0)
    tau = np.stack([sq, np.full_like(t, -3.0)], axis=1)
    sat = np.zeros_like(tau, bool)
    sat[:100, 1] = True
    res = torque_metrics(t, tau, sat)
    n_jumps = int(np.sum(sq[1:] != sq[:-1]))
    assert n_jumps == 10  # at t = 0.1, 0.2, ..., 1.0
    assert res["torque_total_variation_nm_per_s"] == pytest.approx(n_jumps * 4.0 / 1.0)
    assert res["torque_peak_nm"] == 3.0
    assert res["torque_peak_per_joint_nm"] == [2.0, 3.0]
    assert res["saturated_fraction"] == pytest.approx(100 / 1001)
    assert torque_metrics(t, tau)["saturated_fraction"] == 0.0
    json.dumps(res)
    with pytest.raises(ParameterError, match=r"^saturated = "):
        torque_metrics(t, tau, np.zeros((5, 2), bool))


def test_table_notes_name_the_force_axes_of_the_runs():
    """The line under a metrics table says which force metrics are of the first contact phase
    and, per force axis of the runs, that its position column is free space only."""
    from vicontrol.tables import metrics_table_notes

    assert metrics_table_notes({}) == ""
    free = metrics_table_notes({"a": {"position": {"x": {"role": "motion"}}}})
    assert free.startswith("Overshoot, settling and ss error: the first contact phase")
    assert "peak force: the whole run" in free and "except" not in free
    two = metrics_table_notes({
        "ur5": {"position": {"x": {"role": "motion"}, "z": {"role": "force"}}},
        "wall": {"position": {"x": {"role": "force"}, "y": {"role": "motion"}}}})
    assert "except on the force axes (e_z, e_x): free space only" in two


def test_motion_error_is_the_error_off_the_force_direction():
    """``motion_metrics``: the part of ``X - X_d`` orthogonal to the force direction, a fixed
    one or one per sample (the true force's; a sample without force not counted)."""
    from vicontrol.simulation.metrics import motion_metrics

    X_d = np.zeros((4, 3))
    X = np.array([[0.003, 0.004, 0.0], [0.0, 0.0, 0.02], [0.0, 0.002, 0.0], [0.1, 0.1, 0.1]])
    contact = np.array([True, True, True, False])
    fixed = motion_metrics(X, X_d, [0.0, 0.0, -2.0], contact)  # along -z: x, y are motion
    sizes = np.array([0.005, 0.0, 0.002])
    assert fixed["position_motion_rms_error_contact_m"] == pytest.approx(
        np.sqrt(np.mean(sizes**2)), rel=1e-12)
    assert fixed["position_motion_max_error_contact_m"] == pytest.approx(0.005, rel=1e-12)
    # per sample: the first along x (its x error is force-controlled), the second without force
    per_sample = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0, 0]])
    m = motion_metrics(X, X_d, per_sample, contact)
    assert m["position_motion_rms_error_contact_m"] == pytest.approx(
        np.sqrt((0.004**2 + 0.002**2) / 2), rel=1e-12)
    none = motion_metrics(X, X_d, [0.0, 0.0, 1.0], np.zeros(4, bool))
    assert math.isnan(none["position_motion_rms_error_contact_m"])
