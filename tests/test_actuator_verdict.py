"""Saturation and velocity limits as metrics and a verdict: closed forms, a degraded run, and the
shipped scenarios that are not yet within their actuators (a strict expected failure each, so
fixing one makes its test fail until it is taken off the list)."""

from __future__ import annotations

import numpy as np
import pytest

import vicontrol as vc
from tests.helpers import EXAMPLE2_FBAVIC, PAPER, ROOT
from tools.record_metrics import scenario_files
from vicontrol.simulation.metrics import actuator_metrics


def test_actuator_metrics_closed_form():
    t = np.arange(10) * 1e-3
    sat = np.zeros((10, 2), bool)
    sat[2:5, 0] = True       # one episode of 3 samples on joint 0
    sat[7, 1] = sat[9, 1] = True  # two episodes of 1 sample on joint 1
    cmd = np.zeros((10, 2))
    cmd[3] = [-250.0, 40.0]
    applied = np.clip(cmd, -200.0, 200.0)
    v = np.zeros((10, 2))
    v[4:6, 1] = 5.0          # one breach episode on joint 1 (limit 3 rad/s)
    m = actuator_metrics(t, cmd, applied, sat, v, [10.0, 3.0])
    assert m["torque_commanded_peak_nm"] == 250.0
    assert m["torque_applied_peak_nm"] == 200.0
    assert m["torque_commanded_peak_nm_per_joint"] == [250.0, 40.0]
    assert m["saturated_time_s"] == pytest.approx(5e-3)  # samples 2, 3, 4, 7, 9
    assert m["saturated_time_pct"] == pytest.approx(50.0)
    assert m["saturated_time_pct_per_joint"] == pytest.approx([30.0, 20.0])
    assert m["saturation_longest_episode_s"] == pytest.approx(3e-3)
    assert m["saturation_longest_episode_s_per_joint"] == pytest.approx([3e-3, 1e-3])
    assert m["velocity_limit_breaches"] == 1
    assert m["velocity_limit_breaches_per_joint"] == [0, 1]


def _short_example2(**controller):
    sc = vc.load_scenario(EXAMPLE2_FBAVIC)
    doc = dict(sc.config)
    doc["simulation"] = dict(doc["simulation"], duration=0.6)
    doc["controller"] = dict(doc["controller"], **controller)
    return vc.Scenario.from_dict(doc)


def test_a_run_saturated_beyond_the_tolerance_ends_degraded_and_names_the_joint():
    r = vc.simulate(_short_example2(effort_limit=60.0))
    assert r.status == "completed_degraded" and r.ok and r.degraded
    assert r.stop_reason == "actuator_limits"
    assert "joint" in r.stop_message and "%" in r.stop_message
    assert any(w.startswith("degraded:") for w in r.warnings)
    assert r.metrics["saturated_time_pct"] > 1.0
    assert r.metrics["torque_applied_peak_nm"] <= 60.0 + 1e-9


def test_unlimited_actuator_applies_what_is_commanded():
    r = vc.simulate(_short_example2(effort_limit="unlimited"))
    assert r.meta["effort_limit"] == "unlimited"
    assert not r["saturated"].any()
    np.testing.assert_array_equal(r["tau_applied"], r["tau_commanded"])
    assert r.metrics["torque_commanded_peak_nm"] > 1000.0  # what the 1000 N m clip hid


#: Shipped scenarios whose full run is not within its actuators, measured: the paper's Example 2
#: with the printed step F_d = 50 N saturates the 200 N m actuator at contact entry (FBAVIC 0.95 %,
#: FBIC 1.39 % of the run outside the path's out-of-reach window; 78 % and 147 % overshoot). They
#: are the printed parameters, kept as printed: the tuned files ramp F_d in. Each is a strict
#: xfail, so the test fails once a scenario is mended and must then leave this list.
KNOWN_DEGRADED = {"configs/paper/example2_fbavic.yaml", "configs/paper/example2_fbic.yaml",
                  "configs/paper/montecarlo/example2_fbavic.yaml"}


@pytest.mark.slow
@pytest.mark.parametrize("rel", scenario_files())
def test_shipped_scenarios_stay_within_their_actuators(rel, full_run, request):
    """Every shipped scenario, in full (the session's shared runs): no saturation beyond its
    tolerance, no velocity-limit breach."""
    if rel in KNOWN_DEGRADED:
        request.applymarker(pytest.mark.xfail(strict=True,
                                              reason="the printed step saturates the actuator"))
    r = full_run(ROOT / rel)
    assert r.status == "completed", f"{rel}: {r.status}: {r.stop_message}"
    assert r.metrics["velocity_limit_breaches"] == 0


@pytest.mark.slow
def test_saturation_within_the_tolerance_is_said_not_hidden(full_run):
    """The tuned Example 2 clips 2.24 % of the time (the out-of-reach window), within the paper
    scenarios' 2.5 %: it completes, and a warning says how long it saturated and where."""
    r = full_run(PAPER / "tuned" / "example2_fbavic.yaml")
    assert r.status == "completed"
    notes = [w for w in r.warnings if w.startswith("actuator: within the tolerance: ")]
    assert len(notes) == 1, r.warnings
    pct = r.metrics["saturated_time_pct"]
    assert 2.0 < pct < 2.5 and f"torque saturated {pct:.1f} % of the time" in notes[0]
    assert "(tolerated: 2.5 %), most on joint" in notes[0]
    never = full_run(PAPER / "hard" / "model_low.yaml")  # never saturates: nothing to say
    assert never.metrics["saturated_time_pct"] == 0.0
    assert not any(w.startswith("actuator:") for w in never.warnings)


@pytest.mark.slow
def test_a_short_saturation_is_not_rounded_to_zero(full_run):
    """The Panda saturates 0.02 % of its run, within the default 1 %: its warning gives that
    share to two digits, not as 0.0 %."""
    r = full_run(ROOT / "configs/arms/panda/fbavic.yaml")
    pct = r.metrics["saturated_time_pct"]
    assert r.status == "completed" and 0.0 < pct < 0.1
    notes = [w for w in r.warnings if w.startswith("actuator: within the tolerance: ")]
    assert len(notes) == 1 and f"torque saturated {pct:.2g} % of the time" in notes[0], notes
    assert "(tolerated: 1 %)" in notes[0] and "0.0 %" not in notes[0]
