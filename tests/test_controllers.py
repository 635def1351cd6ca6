"""FBAVIC, FBIC and the impedance controller on the paper's arm."""

import numpy as np
import pytest

import vicontrol as vc
from vicontrol.fuzzy import AdaptiveLaw

from .helpers import PAPER, shortened


def test_fbavic_exact_model_tracks_free_space_path_sub_mm(tmp_path):
    """Nominal = true model, no disturbance: sub-millimetre tracking in free space."""
    sc = shortened(tmp_path, PAPER / "example2_fbavic.yaml", 7.0,
                   nominal={"links": None}, disturbance={"type": "none"})
    cfg = vc.load_scenario(sc)
    assert cfg.config["nominal"]["links"] == {}
    r = vc.simulate(cfg)
    assert r.ok
    t, phase = r.t, r["contact_phase"]
    pre = t < 0.37  # before the first contact phase (x_d = 1 m at t = 0.3747 s)
    assert not phase[pre].any()
    assert np.max(np.abs(r["X"][pre] - r["X_d"][pre])) < 1e-3
    late = (t > 5.5) & ~phase  # back in free space after the contact transient
    assert late.sum() > 1000
    assert np.max(np.abs(r["X"][late] - r["X_r"][late])) < 1e-3
    assert np.max(np.abs(r["X"][late] - r["X_d"][late])) < 1e-3


@pytest.mark.slow
def test_fbavic_with_uncertainty_theta_bounded_force_converges(example2_fbavic_result):
    r = example2_fbavic_result
    assert r.ok
    th = r["ctrl_theta_norm"]
    # sigma modification bounds ||Theta||: with xi a normalised basis (|xi| <= 1), Eq. (41)
    # gives d|Theta|/dt <= Gamma (|s| - eta |Theta|), so |Theta| <= max |s| / eta from 0
    eta = vc.load_scenario(PAPER / "example2_fbavic.yaml").config["controller"]["adaptive"]["eta"]
    s_max = float(np.max(np.linalg.norm(r["ctrl_s"], axis=1)))
    assert np.all(np.isfinite(th)) and th.max() <= s_max / eta * (1 + 1e-6)
    # and it decays once s is small again (it peaks where the path is out of reach)
    assert th[-1] < 0.1 * th.max()
    m = r.metrics
    assert m["n_contact_phases"] == 2
    for ph in m["phases"]:
        assert abs(ph["force_steady_state_error_n"]) < 0.01 * 50.0


@pytest.mark.slow
def test_fbavic_beats_fbic_in_example2_within_the_actuator(full_run):
    """The paper's Example 2 claim, judged only on runs that stay inside the 200 N m actuator:
    the tuned pair (the printed step saturates both at contact entry, see
    test_actuator_verdict.py); smaller overshoot and smaller RMS force error."""
    runs = [full_run(PAPER / "tuned" / f"example2_{m}.yaml") for m in ("fbavic", "fbic")]
    assert [r.status for r in runs] == ["completed", "completed"]
    a, b = (r.metrics for r in runs)
    assert a["force_overshoot_pct"] < b["force_overshoot_pct"]
    assert a["force_rms_error_n"] < b["force_rms_error_n"]


def test_torque_never_exceeds_effort_limit_and_saturation_is_recorded(tmp_path):
    sc = shortened(tmp_path, PAPER / "example2_fbavic.yaml", 1.0,
                   controller={"effort_limit": 60.0})
    r = vc.simulate(sc)
    assert np.all(np.abs(r["tau_applied"]) <= 60.0 + 1e-12)
    assert r.metrics["saturated_fraction"] > 0
    sat = r["saturated"]
    assert np.all(np.abs(r["tau_applied"][sat]) == pytest.approx(60.0))
    assert np.all(np.abs(r["tau_commanded"][sat]) > 60.0)


def test_contact_error_sign_is_stable(tmp_path):
    """With the force error of Eq. (32) as printed (F_e - F_d) the loop would push harder when
    the force is too high; vicontrol's sign (F_d - F_e) settles at F_d."""
    sc = shortened(tmp_path, PAPER / "example2_fbavic.yaml", 3.0, disturbance={"type": "none"})
    r = vc.simulate(sc)
    f, phase = r["force_normal"], r["contact_phase"]
    last = phase & (r.t > 2.0)
    assert np.max(np.abs(f[last] - 50.0)) < 0.5


def test_impedance_controller_tracks_in_free_space(tmp_path):
    sc = shortened(tmp_path, PAPER / "example2_fbavic.yaml", 0.35,
                   controller={"type": "impedance", "stiffness": 2000.0, "damping_ratio": 1.0},
                   nominal={"links": None}, disturbance={"type": "none"})
    r = vc.simulate(sc)
    assert r.ok
    assert np.max(np.abs(r["X"] - r["X_d"])) < 1e-3


def test_robust_term_options():
    from vicontrol.controllers.law import robust_term

    s = np.array([-0.02, 0.0, 0.005])
    w = np.array([2.0, 2.0, 2.0])
    np.testing.assert_allclose(robust_term(s, w, "sign", 0.01), [-2, 0, 2])
    np.testing.assert_allclose(robust_term(s, w, "sat", 0.01), [-2, 0, 1])
    np.testing.assert_allclose(robust_term(s, w, "tanh", 0.01), 2 * np.tanh(s / 0.01))


@pytest.fixture(scope="session")
def reproduction_runs(full_run):
    """Every run of docs/reproduction.md's run tables, fresh: the session's shared full runs of
    the shipped files, and the printed runs again with an unlimited actuator."""
    from vicontrol import reproduce

    runs = {key: full_run(path) for key, path in {**reproduce.RUNS, **reproduce.HARD}.items()}
    for key in reproduce.UNLIMITED:
        sc = vc.load_scenario(reproduce.RUNS[key])
        runs[f"{key}_unlimited"] = vc.simulate(
            sc.with_overrides({"controller.effort_limit": "unlimited"}))
    return runs


@pytest.mark.slow
def test_reproduction_doc_agrees_with_this_run(reproduction_runs):
    """docs/reproduction.md was generated from the code as it is (python -m vicontrol.reproduce):
    every line of every run table, every cell, equals the line made from a fresh run."""
    from vicontrol.reproduce import (
        ROW_LABELS,
        summarize,
        table_header,
        table_row,
        two_by_two_row,
    )

    from .helpers import ROOT

    lines = (ROOT / "docs" / "reproduction.md").read_text(encoding="utf-8").splitlines()
    assert table_header() in lines
    for key, run in reproduction_runs.items():
        if key.startswith("2x2_"):  # the Example 1 2x2 table
            assert two_by_two_row(key, summarize(run)) in lines, key
            continue
        label = ROW_LABELS[key]
        rows = [ln for ln in lines if ln.startswith(f"| {label} |")]
        assert len(rows) == 1, label
        assert rows[0] == table_row(label, summarize(run)), label


# ------------------------------------------------------------------ anti-windup (Eq. 41)
def _first_episode(saturated, gap=50):
    """(first, last) step of the first saturation episode: saturated steps with gaps of at
    most ``gap`` steps between them."""
    idx = np.flatnonzero(saturated.any(axis=1))
    assert idx.size, "the run never saturates"
    breaks = np.flatnonzero(np.diff(idx) > gap)
    return idx[0], idx[breaks[0]] if breaks.size else idx[-1]


def _example2(tmp_path, duration, **controller):
    return vc.simulate(shortened(tmp_path, PAPER / "example2_fbavic.yaml", duration,
                                 controller=controller))


def test_anti_windup_recovers_from_a_long_saturation_without_force_overshoot(tmp_path):
    """Example 2 at 60 N m saturates from the first impact (0.38 s) to about 2.6 s. Holding
    Theta meanwhile (conditional, the default) lets the force settle after the episode with no
    more overshoot than the unsaturated run plus 0.5 N; without anti-windup Theta winds up
    (measured: |Theta| +270 against +0.12) and the force overshoots by about 1.9 N."""
    margin = 0.5  # [N]
    free = _example2(tmp_path, 3.2, effort_limit="unlimited")
    assert not free["saturated"].any()
    contact = free["in_contact"]
    overshoot_free = float(np.max(free["force_normal"][contact]
                                  - free["force_normal_desired"][contact]))
    runs = {kind: _example2(tmp_path, 3.2, effort_limit=60.0, adaptive={"anti_windup": kind})
            for kind in ("conditional", "none")}
    growth, overshoot = {}, {}
    for kind, r in runs.items():
        first, last = _first_episode(r["saturated"])
        assert r.t[last] - r.t[first] > 1.5, kind  # a long episode
        after = slice(last + 1, None)
        assert r.t[last + 1] < 3.0 and r["in_contact"][after].all(), kind
        th = r["ctrl_theta_norm"]
        growth[kind] = th[last] - th[first]
        overshoot[kind] = float(np.max(r["force_normal"][after] - r["force_normal_desired"][after]))
        assert abs(r["force_normal"][-1] - 50.0) < 0.5, kind  # settled again
    assert overshoot["conditional"] <= overshoot_free + margin
    assert growth["none"] > 100.0 * growth["conditional"]
    assert overshoot["none"] > overshoot["conditional"]


def test_anti_windup_changes_nothing_without_saturation(tmp_path):
    """No joint ever clipped: the option changes no recorded number (the update after the
    limits uses this step's xi and s, as the update inside the law did)."""
    a, b = (_example2(tmp_path, 1.0, effort_limit="unlimited", adaptive={"anti_windup": kind})
            for kind in ("conditional", "none"))
    assert set(a.signals) == set(b.signals)
    for name, x in a.signals.items():
        assert np.array_equal(x, b.signals[name], equal_nan=x.dtype.kind == "f"), name


@pytest.mark.parametrize("kind, expected", [("conditional", "held"), ("leakage", "decays"),
                                            ("none", "grows")])
def test_adaptive_law_update_on_a_saturated_step(kind, expected):
    law = AdaptiveLaw(gamma=10.0, eta=0.1, anti_windup=kind)
    theta0 = np.ones((4, 2))
    xi, s = np.full((2, 4), 0.25), np.array([3.0, -3.0])
    theta = theta0.copy()
    law.update(theta, xi, s, 0.01, saturated=True)
    if expected == "held":
        np.testing.assert_array_equal(theta, theta0)
    elif expected == "decays":
        np.testing.assert_allclose(theta, theta0 * (1 - 10.0 * 0.1 * 0.01))
    else:
        np.testing.assert_allclose(theta, law.step(theta0, xi, s, 0.01))
    unsaturated = theta0.copy()
    law.update(unsaturated, xi, s, 0.01, saturated=False)
    np.testing.assert_array_equal(unsaturated, law.step(theta0, xi, s, 0.01))


def test_anti_windup_is_a_checked_scenario_key(tmp_path):
    with pytest.raises(vc.ConfigError, match=r"controller\.adaptive\.anti_windup"):
        vc.load_scenario(shortened(tmp_path, PAPER / "example2_fbavic.yaml", 0.1,
                                   controller={"adaptive": {"anti_windup": "clamp"}}))
    with pytest.raises(vc.ParameterError, match="anti_windup"):
        AdaptiveLaw(anti_windup="clamp")
