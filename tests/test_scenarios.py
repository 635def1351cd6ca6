"""Shipped scenarios, the public API and the scenario builder's errors."""

import numpy as np
import pytest

import vicontrol as vc
from vicontrol.config.docs import config_markdown
from vicontrol.exceptions import ConfigError

from .helpers import FULL_LENGTH_SCENARIOS, PAPER, ROOT, shipped_scenarios, shortened


def _rel(path):
    return str(path.relative_to(ROOT))


def _check_validates_and_runs(sc, r, duration):
    """Scenario ``sc`` builds a plant of 2 joints or more; its run ``r`` completed ``duration``
    [s]."""
    sim = sc.build()
    assert sim.plant.nv >= 2
    assert r.ok, r.stop_message
    assert r.t[-1] == pytest.approx(duration)
    m = r.metrics
    # the applied torque stays inside the limits the controller applies (its meta names them)
    limit = np.asarray(r.meta["effort_limit"], float)
    assert np.all(np.abs(r["tau_applied"]) <= limit + 1e-9)
    assert m["torque_applied_peak_nm"] <= m["torque_commanded_peak_nm"] + 1e-9
    assert set(m["position_rms_error_m"]) == set(sim.plant.task_axes)


def test_every_full_length_scenario_is_shipped():
    assert set(FULL_LENGTH_SCENARIOS) <= set(shipped_scenarios())


@pytest.mark.parametrize("path", [p for p in shipped_scenarios()
                                  if p not in FULL_LENGTH_SCENARIOS], ids=_rel)
def test_shipped_scenario_validates_and_runs_2s(path, tmp_path):
    short = vc.load_scenario(shortened(tmp_path, path, 2.0))
    _check_validates_and_runs(vc.load_scenario(path), vc.simulate(short), 2.0)


@pytest.mark.slow
@pytest.mark.parametrize("path", FULL_LENGTH_SCENARIOS, ids=_rel)
def test_shipped_scenario_validates_and_runs_full_length(path, full_run):
    """The scenarios other tests run at full length: the same checks on that (shared) run."""
    sc = vc.load_scenario(path)
    _check_validates_and_runs(sc, full_run(path), sc.config["simulation"]["duration"])


def test_paper_parameters_as_printed():
    cfg = vc.load_scenario(PAPER / "example2_fbavic.yaml").config
    assert cfg["generator"]["contact"] == {"m_d": 1.0, "b_d": 1.0, "k_d": 1.0}
    assert cfg["generator"]["free"] == {"m_d": 1.0, "b_d": 50.0, "k_d": 500.0}
    assert cfg["generator"]["alpha"] == 0.0009
    c = cfg["controller"]
    assert (c["k_s"], c["w0"], c["lambda_free"], c["lambda_contact"]) == (500.0, 2.0, 2.0, 0.1)
    assert c["adaptive"]["gamma"] == 100.0
    assert cfg["desired"]["force"] == 50.0
    assert cfg["nominal"]["links"]["link1"]["mass"] == 0.8
    e1 = vc.load_scenario(PAPER / "example1_avitg.yaml").config
    assert e1["environment"]["model"]["type"] == "linear"
    assert e1["desired"]["force"] == 5.0


def test_extends_type_switch_drops_base_keys():
    cfg = vc.load_scenario(PAPER / "example2_fbic.yaml").config
    assert cfg["generator"]["type"] == "constant"
    assert "alpha" not in cfg["generator"]


@pytest.mark.slow
def test_simulate_returns_typed_result_with_metrics(example2_fbavic_result):
    r = example2_fbavic_result  # vc.simulate(PAPER / "example2_fbavic.yaml"), shared
    assert isinstance(r, vc.SimulationResult)
    assert isinstance(r.metrics, dict)
    for key in ("force_desired_n", "force_overshoot_pct", "force_settling_time_s",
                "force_steady_state_error_n", "force_steady_state_error_pct",
                "force_rms_error_n", "position_rms_error_m"):
        assert key in r.metrics
    assert r.metrics["force_desired_n"] == 50.0
    assert set(r.metrics["position_rms_error_m"]) == {"x", "y"}


def test_scenario_from_dict_in_code():
    doc = {
        "robot": {"urdf": str(ROOT / "robots" / "two_link_paper.urdf"), "task_frame": "ee",
                  "task_axes": ["x", "y"], "gravity": [0, -9.8, 0]},
        "desired": {"motion": {"type": "constant", "position": [1.2, 0.8]}},
        "simulation": {"duration": 0.5},
    }
    r = vc.simulate(vc.Scenario.from_dict(doc))
    assert r.ok
    np.testing.assert_allclose(r["X"][-1], [1.2, 0.8], atol=1e-3)


def test_config_docs_up_to_date():
    text = (ROOT / "docs" / "config.md").read_text(encoding="utf-8")
    assert text == config_markdown(), "regenerate: vicontrol config-docs -o docs/config.md"


@pytest.mark.parametrize("override, key, words", [
    ({"generator": {"alpah": 0.001}}, "generator.alpah", ["did you mean 'alpha'"]),
    ({"desired": {"force": "fifty"}}, "desired.force", ["expected a number", "fifty"]),
    ({"desired": {"force": "1e3"}}, "desired.force", ["YAML 1.1"]),
    ({"generator": {"alpha": 0.002}}, "generator.alpha", ["Routh bound", "0.000999"]),
    ({"robot": {"urdf": "missing_robot.urdf"}}, "robot", ["not found", "missing_robot.urdf"]),
    ({"robot": {"task_frame": "tool"}}, "robot", ["'tool'", "ee", "link2"]),
    ({"controller": {"k_s": [500.0, -1.0]}}, "controller.k_s[1]", ["-1"]),
    ({"environment": {"surface": {"normal": [0.0, 0.0, 0.0]}}}, "environment.surface",
     ["normal"]),
    ({"simulation": {"control_period": 0.0015}}, "simulation", ["whole multiple of dt"]),
    ({"initial": {"q": [0.1]}}, "initial.q", ["expected 2"]),
])
def test_bad_scenarios_name_the_key(tmp_path, override, key, words):
    path = shortened(tmp_path, PAPER / "example2_fbavic.yaml", 1.0, **override)
    with pytest.raises(ConfigError) as err:
        vc.load_scenario(path).build()
    msg = str(err.value)
    assert str(path) in msg
    assert key in msg, msg
    for w in words:
        assert w in msg, msg


def test_duffing_one_coefficient_keeps_the_other(tmp_path):
    from vicontrol.environment import Duffing

    path = shortened(tmp_path, PAPER / "example2_fbavic.yaml", 0.1,
                     environment={"model": {"a1": 12.0}})
    sim = vc.load_scenario(path).build()
    paper = Duffing.from_paper(2.0)
    assert sim.environment.model.a1 == 12.0
    assert sim.environment.model.a2 == pytest.approx(paper.a2)
