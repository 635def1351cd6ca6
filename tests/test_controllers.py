"""FBAVIC, FBIC and the impedance controller on the paper's arm."""

import numpy as np
import pytest

import vicontrol as vc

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
    # sigma modification keeps ||Theta|| bounded: it peaks (about 32) while the path is out of
    # reach (t = 8-11 s, large s) and decays again
    assert np.all(np.isfinite(th)) and th.max() < 50.0
    assert th[-1] < 0.1 * th.max()
    m = r.metrics
    assert m["n_contact_phases"] == 2
    for ph in m["phases"]:
        assert abs(ph["force_steady_state_error_n"]) < 0.01 * 50.0


@pytest.mark.slow
def test_fbavic_beats_fbic_in_example2(example2_fbavic_result, example2_fbic_result):
    """The paper's Example 2 claim with its printed parameters, as measured here."""
    a, b = example2_fbavic_result.metrics, example2_fbic_result.metrics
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


@pytest.mark.slow
def test_reproduction_doc_agrees_with_this_run(example2_fbavic_result, example2_fbic_result):
    """docs/reproduction.md was generated from the code as it is (python -m vicontrol.reproduce):
    its rows of Example 2 with the paper's parameters, FBAVIC and FBIC."""
    from vicontrol.reproduce import fmt, summarize

    from .helpers import ROOT

    text = (ROOT / "docs" / "reproduction.md").read_text(encoding="utf-8")
    for label, run in (("FBAVIC, paper", example2_fbavic_result),
                       ("FBIC, paper", example2_fbic_result)):
        row = next(line for line in text.splitlines() if line.startswith(f"| {label} |"))
        cells = [c.strip() for c in row.strip("|").split("|")]
        S = summarize(run)
        assert cells[1] == S["status"], label
        assert cells[2] == fmt(S["overshoot"]), label
        assert cells[6] == fmt(S["rms_f"]), label
        assert cells[13] == fmt(S["theta_max"]), label
