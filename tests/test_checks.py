"""The checks before a run (vicontrol.checks): gains against the controller period, the
null-space posture against the joint limits, and what `vicontrol validate` prints."""

import numpy as np
import pytest

import vicontrol as vc
from vicontrol.checks import sampled_gain_warnings
from vicontrol.cli import main

from .helpers import ARMS, PAPER, shortened

PANDA_IMPEDANCE = ARMS / "panda" / "impedance.yaml"
UNITS = ("N/m", "N s/m", "kg")


def _warnings(tmp_path, scenario, **overrides):
    sim = vc.load_scenario(shortened(tmp_path, scenario, 0.1, **overrides)).build()
    return sim.build_warnings


def test_the_bounds_are_those_of_the_sampled_system():
    """Seeded random springs and dampers on 1 kg at T = 1 ms: a gain warns exactly when the
    sampled system (held torque) has an eigenvalue outside the unit circle."""
    m, T = 1.0, 1e-3
    rng = np.random.default_rng(3)
    seen = set()
    for _ in range(400):
        b = rng.uniform(0.0, 3.0) * m / T
        k = rng.choice([0.0, rng.uniform(0.0, 3.0) * b / T])
        warns = sampled_gain_warnings("axis", k, b, m, T, UNITS, "test")
        A = np.array([[1 - k * T**2 / (2 * m), T * (1 - b * T / (2 * m))],
                      [-k * T / m, 1 - b * T / m]])
        radius = max(abs(np.linalg.eigvals(A)))
        if k == 0.0:  # the position is then a pure integrator: the damping mode decides
            radius = abs(1 - b * T / m)
        if abs(radius - 1.0) < 1e-9:
            continue
        assert (radius > 1.0) == bool(warns), (k, b, radius, warns)
        seen.add(bool(warns))
    assert seen == {True, False}


def test_a_task_damping_beyond_the_period_bound_warns(tmp_path):
    """Paper arm: M_x,xx = 0.75 kg (nominal, initial posture), T = 1 ms: k_s T / M_x = 2.66
    at k_s = 2000 N s/m; the paper's 500 gives 0.67."""
    assert not _warnings(tmp_path, PAPER / "example2_fbavic.yaml")
    warns = _warnings(tmp_path, PAPER / "example2_fbavic.yaml", controller={"k_s": 2000.0})
    assert len(warns) == 1, warns
    assert warns[0].startswith("task axis x: damping 2000 N s/m (damping = controller.k_s")
    assert "b T / m = 2.66" in warns[0] and "a stable damping is 752" in warns[0]


def test_a_task_stiffness_beyond_the_period_bound_warns(tmp_path):
    """Impedance on the Panda: K T = 20 N s/m against 2 D = 10 N s/m on every axis."""
    assert not _warnings(tmp_path, PANDA_IMPEDANCE)
    warns = _warnings(tmp_path, PANDA_IMPEDANCE,
                      controller={"stiffness": 2.0e4, "damping": 5.0, "damping_ratio": None})
    assert [w.split(":")[0] for w in warns] == ["task axis x", "task axis y", "task axis z"]
    assert all("k T < 2 b" in w and "a stable stiffness is 5000 N/m" in w for w in warns)


def test_a_null_space_damping_beyond_the_period_bound_warns(tmp_path):
    """The Panda's wrist joint 7 has M_77 = 6.5e-3 kg m^2: 50 N m s/rad is 7.7 times the
    bound at 1 ms, the other joints are heavy enough."""
    warns = _warnings(tmp_path, PANDA_IMPEDANCE,
                      controller={"null_space": {"stiffness": 10.0, "damping": 50.0}})
    assert len(warns) == 1, warns
    assert warns[0].startswith("joint panda_joint7: damping 50 N m s/rad")
    assert ("(stiffness = controller.null_space.stiffness, "
            "damping = controller.null_space.damping)") in warns[0]
    assert "b T / m = 7.71" in warns[0] and "a stable damping is 6.487 N m s/rad" in warns[0]


def test_a_null_space_spring_without_damper_warns_on_every_joint(tmp_path):
    warns = _warnings(tmp_path, PANDA_IMPEDANCE,
                      controller={"null_space": {"stiffness": 10.0, "damping": 0.0}})
    assert len(warns) == 7 and all("k T < 2 b" in w for w in warns)
    assert warns[0].startswith("joint panda_joint1: stiffness 10 N m/rad")


def test_a_posture_outside_the_joint_limits_is_an_error_with_its_key_path(tmp_path):
    """panda_joint4 is limited to [-3.07, -0.07] rad."""
    ready = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
    assert not _warnings(tmp_path, PANDA_IMPEDANCE, controller={"null_space": {"posture": ready}})
    outside = ready[:3] + [0.5] + ready[4:]
    with pytest.raises(vc.ConfigError) as err:
        _warnings(tmp_path, PANDA_IMPEDANCE, controller={"null_space": {"posture": outside}})
    assert err.value.key_path == "controller.null_space.posture[3]"
    assert "panda_joint4" in str(err.value) and "0.5" in str(err.value)


def test_vicontrol_validate_prints_the_warnings(tmp_path, capsys):
    sc = shortened(tmp_path, PAPER / "example2_fbavic.yaml", 0.1, controller={"k_s": 2000.0})
    assert main(["validate", str(sc)]) == 0
    out, err = capsys.readouterr()
    assert out.startswith("ok: ")
    assert f"warning: {sc}: task axis x: damping 2000 N s/m" in err


def test_initial_q_in_degrees_is_refused_with_a_hint():
    sc = vc.load_scenario(PAPER / "example2_fbavic.yaml")
    with pytest.raises(vc.ConfigError) as exc:
        sc.with_overrides({"initial.q": [30.0, 60.0]}).build()
    msg = str(exc.value)
    assert "initial.q[0]" in msg and "looks like degrees" in msg and "0.5236 rad" in msg


def test_initial_q_in_radians_outside_limits_gets_no_degrees_hint():
    from vicontrol.checks import degrees_hint

    arm = vc.paper_robot()
    assert degrees_hint(arm, 0, 6.0) == "" and degrees_hint(arm, 0, -3.0) == ""
    assert "degrees" in degrees_hint(arm, 1, 90.0)


def test_a_non_unit_surface_normal_is_normalised_with_a_warning():
    sc = vc.load_scenario(PAPER / "example2_fbavic.yaml")
    sim = sc.with_overrides({"environment.surface.normal": [-2.0, 0.0, 0.0]}).build()
    assert any("has length 2" in w and "normalised" in w for w in sim.build_warnings)
    np.testing.assert_array_equal(sim.environment.surface.normal, [-1.0, 0.0, 0.0])
    assert not any("normalised" in w for w in sc.build().build_warnings)


def test_gravity_above_an_effort_limit_at_the_start_is_said():
    """The paper's arm at Example 2's start needs 16.85 N m on joint 1 against gravity: with a
    10 N m effort limit the build warns, naming the joint and both numbers; with the arm's
    200 N m, nothing."""
    sc = vc.load_scenario(PAPER / "example2_fbavic.yaml")
    sim = sc.with_overrides({"controller.effort_limit": 10.0}).build()
    gravity = np.abs(sim.plant.gravity_vector(sim.q0))
    warns = [w for w in sim.build_warnings if "gravity alone" in w]
    assert len(warns) == 1 and gravity[0] > 10.0 > gravity[1]
    assert f"gravity alone needs {gravity[0]:.4g} N m on joint joint1" in warns[0]
    assert "above its effort limit 10 N m" in warns[0]
    assert not [w for w in sc.build().build_warnings if "gravity alone" in w]


def test_a_start_deep_in_the_environment_is_said():
    """Example 2's tool starts at x = 0.8 m: with the wall's surface at 0.72 m (the wall beyond
    it, along +x) it starts 80 mm deep, where the Duffing wall pushes 307 N at rest, more than
    twice F_d = 50 N: the build warns; 50 mm deep (75 N) does not."""
    sc = vc.load_scenario(PAPER / "example2_fbavic.yaml")
    x0 = float(sc.build().plant.frame_position(sc.build().q0)[0])
    assert x0 == pytest.approx(0.8, abs=1e-9)
    deep = sc.with_overrides({"environment.surface.point": [x0 - 0.08, 0.0, 0.0]}).build()
    warns = [w for w in deep.build_warnings if "inside the environment" in w]
    force = 8.0 * 0.08 + 6e5 * 0.08**3  # a1 D + a2 D^3
    assert len(warns) == 1 and "starts 80.0 mm inside" in warns[0]
    assert f"the contact force at rest is {force:.4g} N (more than 100 N" in warns[0]
    shallow = sc.with_overrides({"environment.surface.point": [x0 - 0.05, 0.0, 0.0]}).build()
    assert not [w for w in shallow.build_warnings if "inside the environment" in w]


def test_a_ramped_desired_force_is_judged_at_its_top():
    """30 mm deep the Duffing wall pushes 16.4 N at rest: no warning for F_d = 50 N, given as
    a constant or as a ramp from 0 (judged at its top, not at its t = 0 value)."""
    from vicontrol.checks import check_initial_contact

    sc = vc.load_scenario(PAPER / "example2_fbavic.yaml")
    x0 = float(sc.build().plant.frame_position(sc.build().q0)[0])
    sim = sc.with_overrides({"environment.surface.point": [x0 - 0.03, 0.0, 0.0]}).build()
    assert check_initial_contact(sim) == []
    sim.force_desired = lambda t: min(50.0, 500.0 * t)
    assert check_initial_contact(sim) == []
    sim.force_desired = lambda t: min(5.0, 50.0 * t)  # 5 N at most: 16.4 N is an impact
    assert len(check_initial_contact(sim)) == 1


@pytest.mark.parametrize("name, joint, ratio", [("ur10", "wrist_3_joint", 3.80),
                                                ("xarm7", "joint7", 14.31)])
def test_the_null_space_damping_of_the_docs_breaks_the_bound_on_light_wrists(name, joint, ratio):
    """docs/your-arm.md: 2 N m s/rad, which suits the Panda and the UR5, breaks
    ``b T / M_jj < 2`` at 1 ms on the UR10's and the xarm7's last joint at their reference
    postures, and the check says so; on the Panda and the UR5 it holds."""
    from vicontrol.robot.model import RobotModel

    def lightest(robot_name):
        arm = RobotModel.load(robot_name)
        inertia = np.diag(arm.mass_matrix(arm.q0))
        j = int(np.argmin(inertia))
        return arm.joint_names[j], float(inertia[j])

    found, inertia = lightest(name)
    assert found == joint and 2.0 * 1e-3 / inertia == pytest.approx(ratio, abs=0.01)
    warns = sampled_gain_warnings(f"joint {joint}", 10.0, 2.0, inertia, 1e-3,
                                  ("N m/rad", "N m s/rad", "kg m^2"), "null_space")
    assert len(warns) == 1 and f"b T / m = {ratio:.3g}" in warns[0]
    for fine in ("panda", "ur5"):
        assert not sampled_gain_warnings("joint", 10.0, 2.0, lightest(fine)[1], 1e-3,
                                         ("N m/rad", "N m s/rad", "kg m^2"), "null_space")
