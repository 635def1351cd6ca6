"""The hard case of docs/reproduction.md (configs/paper/hard/): its goal, checked on the runs."""

from __future__ import annotations

import pytest

from .helpers import PAPER


@pytest.mark.slow
@pytest.mark.parametrize("name", ["model_low", "model_high"])
def test_the_hard_case_meets_its_goal(name, full_run):
    """Example 2's first contact with the generator's Duffing model 30 % off (x0.7, x1.3), the
    paper's uncertainty and disturbance and the 200 N m actuator: overshoot <= 5 %, settling
    into +-2 % of F_d within 0.5 s, |steady-state error| <= 0.2 % of F_d, no saturated sample."""
    r = full_run(PAPER / "hard" / f"{name}.yaml")
    m = r.metrics
    assert r.status == "completed", r.stop_message
    assert m["force_desired_n"] == pytest.approx(50.0)
    assert m["force_overshoot_pct"] <= 5.0
    assert m["force_settling_time_s"] <= 0.5
    assert abs(m["force_steady_state_error_pct"]) <= 0.2
    assert m["saturated_time_pct"] == 0.0 and not r["saturated"].any()
    assert m["torque_commanded_peak_nm"] <= 200.0
