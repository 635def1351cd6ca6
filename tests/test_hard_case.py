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


def test_the_monte_carlo_samples_the_generators_model_of_the_wall():
    """docs/reproduction.md says the hard case's Monte Carlo moves the generator's model of the
    wall position, unknown to it: a sample's ``generator.surface_error`` moves the generator's
    ``x_e`` and leaves the true wall where it is (1 m)."""
    import vicontrol as vc

    path = PAPER / "hard" / "montecarlo.yaml"
    spec = vc.load_scenario(path).config["sweep"]["monte_carlo"]
    assert spec["generator.surface_error"] == {"dist": "normal", "mean": 0.0, "std": 0.003}
    assert not any(key.startswith("environment.surface") for key in spec)
    sim = vc.load_scenario(path).with_overrides({"generator.surface_error": 0.003}).build()
    assert sim.generator.x_e == pytest.approx(1.003, abs=1e-12)
    assert sim.environment.surface.point[0] == 1.0


def test_a_verdict_on_one_set_names_that_set():
    """A claim judged on one parameter set (the other beyond its actuator) says which."""
    from vicontrol.reproduce_measures import verdict

    assert verdict(True, True) == "**reproduced**"
    assert verdict(True, False) == "**partly**"
    assert verdict(None, True) == ("**reproduced** on the tuned set only (the printed runs are "
                                   "beyond the actuator)")
    assert verdict(False, None).startswith("**not reproduced** on the printed set only")
    assert verdict(None, None).startswith("**not judged**")
