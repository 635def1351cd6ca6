"""The 6-D task above the robot layer: orientation targets, the moving orientation reference, the
contact wrench, the 6-axis sensor, the force direction per step and the Panda pose scenarios.

(The robot layer's own 6-D checks, log3 errors of pure rotations, the task Jacobian, ``M_x`` and
the damped inverse, are in test_robot_6d.py.)
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import yaml

import vicontrol as vc
from tests.helpers import ARMS
from vicontrol.environment import Sphere, Surface
from vicontrol.exceptions import ConfigError
from vicontrol.generators.constant import ConstantImpedanceGenerator
from vicontrol.robot import RobotModel
from vicontrol.robot.task_frame import contact_wrench, task_force_direction
from vicontrol.sensing import ForceSensor
from vicontrol.trajectory import (
    FixedOrientation,
    NormalOrientation,
    SlerpOrientation,
    TaskTrajectory,
)
from vicontrol.trajectory.orientation import rotation_from_config, smallest_rotation

ALL_AXES = ("x", "y", "z", "rx", "ry", "rz")
PANDA_FINGERS = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
POSE = ARMS / "panda" / "pose"


def _arm(name: str) -> RobotModel:
    if name == "panda":
        return RobotModel.from_example_robot_data("panda", "panda_hand_tcp", ALL_AXES,
                                                  locked_joints=PANDA_FINGERS)
    return RobotModel.from_example_robot_data(name, task_axes=ALL_AXES)


# ------------------------------------------------------------------ the moving reference
@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_orientation_error_rate_under_a_moving_target_is_omega_d_minus_omega(name):
    """With the orientation reference at R_d(t) (the simulator's convention), the rotation rows
    of X_d - X are log3(R_d R^T); their rate at R = R_d is omega_d - J_angular v, checked by
    central differences on seeded random configurations."""
    arm = _arm(name)
    rng = np.random.default_rng(3)
    h = 1e-6
    for _ in range(4):
        q = arm.integrate(arm.q0, 0.6 * rng.standard_normal(arm.nv))
        v = rng.standard_normal(arm.nv)
        w = rng.standard_normal(3)  # omega_d of the target, world axes
        R0 = arm.frame_rotation(q)

        def error(t, q=q, v=v, w=w, R0=R0):
            arm.set_orientation_reference(pin.exp3(t * w) @ R0)  # R_d(t)
            return -arm.task_position(arm.integrate(q, t * v))[3:]  # rows of X_d - X, X_d = 0

        rate = (error(h) - error(-h)) / (2 * h)
        omega = arm.task_jacobian(q)[3:] @ v
        np.testing.assert_allclose(rate, w - omega, atol=1e-6)
        arm.set_orientation_reference(R0)
        np.testing.assert_allclose(arm.task_position(q)[3:], 0.0, atol=1e-12)


# ------------------------------------------------------------------ orientation targets
def _fd_rates(target, t, h=1e-5):
    """omega and alpha of a target by central differences of R(t) (world axes)."""
    def omega(s):
        return np.array(pin.log3(target.sample(s + h)[0] @ target.sample(s - h)[0].T)) / (2 * h)

    return omega(t), (omega(t + h) - omega(t - h)) / (2 * h)


def test_slerp_min_jerk_rates_match_finite_differences_and_rest_at_the_keys():
    rng = np.random.default_rng(1)
    keys = [pin.exp3(rng.standard_normal(3)) for _ in range(3)]
    target = SlerpOrientation(keys, [0.5, 1.5, 3.0])
    for t in (0.6, 0.9, 1.2, 1.7, 2.4, 2.95):
        R, omega, alpha = target.sample(t)
        fd_omega, fd_alpha = _fd_rates(target, t)
        np.testing.assert_allclose(omega, fd_omega, atol=1e-6)
        np.testing.assert_allclose(alpha, fd_alpha, atol=2e-3)
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    for R_key, t in zip(keys, (0.5, 1.5, 3.0), strict=True):
        R, omega, alpha = target.sample(t)
        np.testing.assert_allclose(R, R_key, atol=1e-12)
        np.testing.assert_allclose(omega, 0.0, atol=1e-12)
        np.testing.assert_allclose(alpha, 0.0, atol=1e-9)
    # halfway through a segment: half the geodesic angle
    w = np.array(pin.log3(keys[1] @ keys[0].T))
    np.testing.assert_allclose(pin.log3(target.sample(1.0)[0] @ keys[0].T), 0.5 * w, atol=1e-12)


def test_fixed_rotation_given_as_rpy_degrees_radians_or_quaternion_is_one_rotation():
    rpy = np.array([0.3, -0.4, 1.1])
    R = pin.rpy.rpyToMatrix(*rpy)
    quat = pin.Quaternion(R)  # (x, y, z, w) coefficients
    initial = np.eye(3)
    for cfg in ({"rpy": rpy.tolist()}, {"rpy_deg": np.degrees(rpy).tolist()},
                {"quaternion": (2.0 * quat.coeffs()).tolist()}):
        np.testing.assert_allclose(rotation_from_config(cfg, initial), R, atol=1e-12)
    np.testing.assert_array_equal(rotation_from_config({}, initial), initial)
    with pytest.raises(ConfigError, match="at most one"):
        rotation_from_config({"rpy": [0, 0, 0], "quaternion": [0, 0, 0, 1]}, initial)
    target = FixedOrientation(R)
    R_t, omega, alpha = target.sample(2.0)
    np.testing.assert_array_equal(R_t, R)
    assert not omega.any() and not alpha.any()


def test_normal_target_on_a_plane_points_the_approach_axis_along_minus_n_keeping_the_roll():
    n = np.array([-np.sin(0.35), 0.0, np.cos(0.35)])
    R0 = np.diag([1.0, -1.0, -1.0])  # the Panda's tcp in its ready posture: z down
    target = NormalOrientation(Surface([0.5, 0, 0.3], n), "z", R0, lambda t: np.zeros(3))
    R, omega, alpha = target.sample(1.0)
    np.testing.assert_allclose(R[:, 2], -n, atol=1e-12)
    # the smallest rotation: its axis is normal to both the initial and the new approach axis
    w = np.array(pin.log3(R @ R0.T))
    np.testing.assert_allclose(np.linalg.norm(w), 0.35, atol=1e-12)
    assert abs(w @ n) < 1e-12 and abs(w @ R0[:, 2]) < 1e-12
    assert not omega.any() and not alpha.any()
    with pytest.raises(vc.ParameterError, match="opposite"):
        smallest_rotation([0, 0, 1.0], [0, 0, -1.0])


def test_normal_target_on_a_sphere_follows_the_local_normal_with_consistent_rates():
    centre = np.array([0.7, 0.0, 0.3])
    sphere = Sphere(centre, 0.2)

    def position(t):  # a path across the ball's surface
        return centre + 0.25 * np.array([-np.cos(0.3 * t), np.sin(0.3 * t), 0.2])

    R0 = np.diag([1.0, -1.0, -1.0])
    target = NormalOrientation(sphere, "z", R0, position)
    for t in (0.5, 1.3, 2.0):
        R, omega, alpha = target.sample(t)
        n = sphere.normal_at(position(t))
        np.testing.assert_allclose(R[:, 2], -n, atol=1e-12)
        fd_omega, fd_alpha = _fd_rates(target, t, h=1e-3)
        np.testing.assert_allclose(omega, fd_omega, atol=1e-5)
        np.testing.assert_allclose(alpha, fd_alpha, atol=1e-3)
    assert np.linalg.norm(target.sample(1.0)[1]) > 0.05  # it turns


def test_task_trajectory_puts_omega_d_and_alpha_d_on_the_rotation_rows():
    rng = np.random.default_rng(2)
    keys = [pin.exp3(rng.standard_normal(3)) for _ in range(2)]
    orientation = SlerpOrientation(keys, [0.0, 1.0])
    motion = vc.trajectory.Constant([0.1, 0.2])
    rows = np.array([0, 2, 5, 3])  # x, z, rz, rx
    traj = TaskTrajectory(motion, orientation, rows)
    X, Xd, Xdd, R = traj.sample_pose(0.4)
    _, omega, alpha = orientation.sample(0.4)
    np.testing.assert_array_equal(X, [0.1, 0.2, 0.0, 0.0])
    np.testing.assert_array_equal(Xd, [0.0, 0.0, omega[2], omega[0]])
    np.testing.assert_array_equal(Xdd, [0.0, 0.0, alpha[2], alpha[0]])
    np.testing.assert_array_equal(R, orientation.sample(0.4)[0])


# ------------------------------------------------------------------ wrench and sensing
def test_contact_wrench_torque_is_r_cross_f():
    rng = np.random.default_rng(4)
    for _ in range(5):
        f, pc, po = rng.standard_normal(3), rng.standard_normal(3), rng.standard_normal(3)
        w = contact_wrench(f, pc, po)
        np.testing.assert_array_equal(w[:3], f)
        np.testing.assert_allclose(w[3:], np.cross(pc - po, f), atol=1e-15)
        # the torque of a force through the origin is zero (the point contact at the tool tip)
        np.testing.assert_array_equal(contact_wrench(f, po, po)[3:], 0.0)
    # e.g. 10 N along -z, 0.1 m along x from the frame: 1 N m about +y
    np.testing.assert_allclose(contact_wrench([0, 0, -10.0], [0.1, 0, 0], [0, 0, 0])[3:],
                               [0.0, 1.0, 0.0], atol=1e-15)


def test_task_force_direction_is_minus_n_on_translations_zero_on_rotations():
    n = np.array([-0.6, 0.0, 0.8])
    np.testing.assert_allclose(task_force_direction(n, np.arange(6)), [0.6, 0, -0.8, 0, 0, 0])
    np.testing.assert_allclose(task_force_direction(n, np.array([0, 4, 5])), [1.0, 0.0, 0.0])
    assert task_force_direction(n, np.array([1, 3])) is None  # no component on y


def test_six_axis_sensor_keeps_the_force_noise_sequence_and_adds_torque_noise():
    wrench = np.array([1.0, -2.0, 3.0, 0.1, 0.2, -0.3])
    three = ForceSensor(noise_std=0.5, cutoff_hz=50.0, seed=11)
    six = ForceSensor(noise_std=0.5, cutoff_hz=50.0, seed=11, torque_noise_std=0.02,
                      torque_bias=[0.01, 0.0, 0.0])
    torques = []
    for _ in range(2000):
        f3 = three.measure(wrench[:3], 1e-3)
        w6 = six.measure_wrench(wrench, 1e-3)
        np.testing.assert_array_equal(w6[:3], f3)  # the same force, to the bit
        torques.append(w6[3:])
    torques = np.array(torques)
    np.testing.assert_allclose(torques[500:].mean(0), wrench[3:] + [0.01, 0, 0], atol=2e-3)
    unfiltered = ForceSensor(seed=11, torque_noise_std=0.02)
    raw = np.array([unfiltered.measure_wrench(wrench, 1e-3)[3:] for _ in range(4000)])
    np.testing.assert_allclose(raw.std(0), 0.02, rtol=0.06)
    np.testing.assert_array_equal(unfiltered.measure_wrench(wrench, 1e-3)[:3], wrench[:3])
    assert not ForceSensor(torque_noise_std=0.01).is_perfect


# ------------------------------------------------------------------ force direction per step
def test_follow_surface_splits_the_free_error_along_the_new_direction():
    gen = ConstantImpedanceGenerator([0.0, 0.0, -1.0], 0.0, 1e-3)
    gen.reset(np.zeros(3), np.zeros(3), np.array([0.01, 0.02, 0.03]), np.zeros(3))
    E = np.array([0.01, 0.02, 0.03])
    d = np.array([0.6, 0.0, -0.8])
    gen.follow_surface(d, 0.25)
    np.testing.assert_array_equal(gen.d, d)
    assert gen.x_e == 0.25
    np.testing.assert_allclose(gen._E_t + gen.d * gen._e_n, E, atol=1e-15)
    assert abs(gen._E_t @ d) < 1e-15
    gen.surface_error = 0.01
    gen.follow_surface(d, 0.25)
    assert gen.x_e == pytest.approx(0.26)


def test_task_axes_accept_rotations_and_name_a_typo():
    doc = {"robot": {"urdf": "ur5", "task_axes": ["x", "y", "z", "rx", "ry", "rzz"]},
           "desired": {"motion": {"type": "constant", "position": [0.4, 0.1, 0.4]}}}
    with pytest.raises(ConfigError, match=r"robot\.task_axes\[5\].*did you mean 'rz'"):
        vc.Scenario.from_dict(doc)
    doc["robot"]["task_axes"] = ["x", "y", "z", "rz"]
    doc["desired"]["motion"]["position"] = [0.4, 0.1, 0.4, 0.0]
    with pytest.raises(ConfigError, match=r"desired\.motion\.position.*translational axes only"):
        vc.Scenario.from_dict(doc).build()
    doc["desired"]["motion"]["position"] = [0.4, 0.1, 0.4]
    doc["desired"]["orientation"] = {"type": "normal"}
    with pytest.raises(ConfigError, match=r"desired\.orientation\.type.*needs an environment"):
        vc.Scenario.from_dict(doc).build()
    doc["robot"]["task_axes"] = ["x", "y", "z"]
    doc["desired"]["orientation"] = {"type": "fixed"}
    with pytest.raises(ConfigError, match="rotation task axes"):
        vc.Scenario.from_dict(doc).build()


# ------------------------------------------------------------------ the shipped 6-D scenarios
@pytest.fixture(scope="module", params=["fbavic.yaml", "impedance.yaml"])
def pose_run(request):
    """The Panda 6-D pose scenario, 3 s (contact from 0.44 s, settled by 1.5 s, sliding)."""
    sc = vc.load_scenario(POSE / request.param).with_overrides({"simulation.duration": 3.0})
    return vc.simulate(sc)


def test_panda_pose_presses_10_n_with_the_tool_held_normal(pose_run):
    m = pose_run.metrics
    assert pose_run.status == "completed", pose_run.stop_message
    assert m["force_steady_state_error_pct"] <= 2.0
    assert m["orientation_error_max_deg"] <= 2.0
    assert m["orientation_rms_error_deg"] <= m["orientation_error_max_deg"]
    assert m["saturated_time_pct"] <= 1.0
    # the recorded error is the angle of log3(R_d R^T) at the recorded joints
    plant = RobotModel.from_example_robot_data("panda", "panda_hand_tcp", ALL_AXES,
                                               locked_joints=PANDA_FINGERS)
    n = np.array(pose_run.meta["surface"]["normal"])
    k = len(pose_run["t"]) - 1
    R = plant.frame_rotation(pose_run["q"][k])
    R0 = plant.frame_rotation(plant.q0)  # the orientation at the robot's q0 ("ready")
    R_d = smallest_rotation(R0[:, 2], -n) @ R0
    assert np.linalg.norm(pin.log3(R_d @ R.T)) == pytest.approx(
        pose_run["orientation_error"][k], abs=1e-9)
    # a point contact at the tool tip: no torque on the rotation rows
    assert not pose_run["force_task"][:, 3:].any()
    np.testing.assert_allclose(pose_run.meta["force_direction"],
                               [*-n[[0, 1, 2]], 0.0, 0.0, 0.0], atol=1e-12)


def test_fls_keeps_one_column_of_theta_per_task_axis():
    from vicontrol.controllers.fbavic import FBAVIC

    law = FBAVIC(_arm("ur5"))
    assert law.theta.shape == (law.fls.n_rules, 6)


def test_force_direction_follows_the_local_normal_on_a_sphere():
    """sphere.yaml with follow_normal (the default; the shipped file keeps the fixed
    direction): the recorded force is along -n at the contact point, every contact sample, and
    the force settles within 2 % while the normal turns by up to 17 deg."""
    sc = vc.load_scenario(ARMS / "panda" / "sphere.yaml").with_overrides(
        {"environment.follow_normal": True, "simulation.duration": 4.0})
    sim = sc.build()
    r = sim.run()
    assert r.status == "completed", r.stop_message
    assert r.metrics["force_steady_state_error_pct"] <= 2.0
    surface, plant = sim.environment.surface, sim.plant
    turned = []
    for k in np.where(r["in_contact"])[0][::200]:
        n = surface.normal_at(plant.frame_position(r["q"][k]))
        f = r["force_task"][k]
        np.testing.assert_allclose(f, -r["force_normal"][k] * n, atol=1e-9)
        turned.append(np.degrees(np.arccos(n @ surface.normal)))
    assert max(turned) > 10.0  # the normal did turn during the slide


def test_ur5_follows_a_slerp_orientation_target_with_its_rates_fed_forward():
    """A 50 deg minimum-jerk slerp in free space under the impedance law: omega_d and alpha_d
    on the rotation rows of X_d', X_d'' keep the tool on the target to a thousandth of a
    degree (they are the target's exact rates); it ends at the last key."""
    keys = [{"time": 0.2, "rpy_deg": [180, 0, 0]}, {"time": 1.2, "rpy_deg": [180, 20, 30]}]
    doc = {"robot": {"urdf": "ur5", "task_axes": list(ALL_AXES)},
           "desired": {"motion": {"type": "constant", "position": [0.4, 0.2, 0.4]},
                       "orientation": {"type": "slerp", "keys": keys}},
           "controller": {"type": "impedance", "stiffness": [2000, 2000, 2000, 200, 200, 200]},
           "simulation": {"duration": 1.5}}
    sim = vc.Scenario.from_dict(doc).build()
    r = sim.run()
    assert r.status == "completed", r.stop_message
    assert np.degrees(np.nanmax(r["orientation_error"])) < 0.01
    R_end = sim.plant.frame_rotation(r["q"][-1])
    R_key = pin.rpy.rpyToMatrix(*np.radians([180, 20, 30]))
    assert np.degrees(np.linalg.norm(pin.log3(R_key @ R_end.T))) < 1e-3
    assert np.isnan(r.metrics.get("orientation_error_max_deg", np.nan))  # no contact phase


def test_the_task_space_page_quotes_the_recorded_pose_metrics():
    """docs/task-space.md's tables of the 6-D scenarios (the Panda's tilted table, the UR5's
    ball, the Kinova's cylinder) against tests/data (the numbers recorded by
    tools/record_metrics.py), to the digits they print."""
    import json

    from tests.helpers import ROOT

    table = json.loads((ROOT / "tests" / "data" / "scenario_metrics.json").read_text("utf-8"))
    page = (ROOT / "docs" / "task-space.md").read_text("utf-8")
    rows = [(f"{prefix}{method} + PBAVITG", f"configs/arms/{folder}/{method.lower()}.yaml")
            for prefix, folder in (("", "panda/pose"), ("UR5 ball, ", "ur5/sphere"),
                                   ("Kinova cylinder, ", "kinova"))
            for method in ("FBAVIC", "impedance")]
    for label, rel in rows:
        m = table[rel]
        row = next(line for line in page.splitlines() if line.startswith(f"| {label} |"))
        cells = [c.strip() for c in row.strip("|").split("|")][1:]
        sse, overshoot, orientation, peak, saturated = cells
        peak = peak.split()[0]  # "63.6 (150)": the URDF's limit in brackets
        o_max, o_rms = (float(x) for x in orientation.split("/"))

        def close(text, value):
            digits = len(text.split(".")[1]) if "." in text else 0
            return abs(float(text) - value) <= 0.5 * 10.0 ** -digits + 1e-12

        assert close(sse, m["force_steady_state_error_pct"])
        assert close(overshoot, m["force_overshoot_pct"])
        assert close(orientation.split("/")[0].strip(), m["orientation_error_max_deg"])
        assert close(orientation.split("/")[1].strip(), m["orientation_rms_error_deg"])
        assert close(peak, m["torque_applied_peak_nm"])
        assert close(saturated, m["saturated_time_pct"])
        assert o_max >= o_rms


@pytest.mark.parametrize("generator", [
    {"type": "constant", "contact": {"m_d": 1.0, "b_d": 40.0, "k_d": 400.0}},  # FBIC
    {"type": "avitg", "contact": {"m_d": 1.0, "b_d": 40.0}, "sigma": 0.002},
], ids=["fbic-constant", "avitg"])
def test_other_generators_drive_the_6d_task(generator):
    """FBIC (the FBAVIC law with a constant-impedance generator) and AVITG on the Panda's 6-D
    pose task, 3 s: the force settles within 2 %, the tool within 2 deg of the normal."""
    sc = vc.load_scenario(POSE / "fbavic.yaml")
    doc = {k: v for k, v in sc.document.items() if k != "extends"}
    doc["generator"] = generator
    doc["simulation"] = dict(doc["simulation"], duration=3.0)
    r = vc.simulate(vc.Scenario.from_dict(doc, base_dir=POSE))
    assert r.status == "completed", r.stop_message
    assert r.metrics["force_steady_state_error_pct"] <= 2.0
    assert r.metrics["orientation_error_max_deg"] <= 2.0


def test_a_damping_unstable_on_the_coupled_rotational_inertia_is_warned_about():
    """k_s = 40 N m s/rad on the Panda's rotation axes passes the per-axis check (diagonal of
    M_x down to 0.024 kg m^2: b T / m = 1.7) but T max eig(M_x^-1 D) = 6.2 (an eigenvalue of
    0.0065 kg m^2): the coupled check names it; the shipped k_s = 4 gives 0.66, no warning."""
    from vicontrol.checks import coupled_damping_warnings
    from vicontrol.controllers.law import TaskGains

    sc = vc.load_scenario(POSE / "fbavic.yaml")
    assert not [w for w in sc.build().warnings if "coupled" in w]
    sim = sc.with_overrides({"controller.k_s": [500.0] * 3 + [40.0] * 3}).build()
    coupled = [w for w in sim.warnings if "coupled" in w]
    assert len(coupled) == 1 and "= 6.2 " in coupled[0] and "rz" in coupled[0]
    # closed form: a diagonal M_x gives the per-axis bound b T / m
    gains = TaskGains(np.zeros(2), np.array([10.0, 30.0]), "test")
    w = coupled_damping_warnings(np.diag([1.0, 0.01]), gains, 1e-3, ("x", "rx"))
    assert len(w) == 1 and "= 3 " in w[0]
    assert coupled_damping_warnings(np.diag([1.0, 0.02]), gains, 1e-3, ("x", "rx")) == []


def test_panda_holds_its_tool_normal_while_sliding_over_a_ball():
    """The 6-D pose task of pose/fbavic.yaml on a ball (radius 0.2 m, top at z = 0.3 m),
    sliding 2 cm inside it across 30 deg of arc: the force direction and the `normal` target
    follow the local normal; the force settles within 2 %, the tool stays within 2 deg of
    the normal while it turns by 30 deg."""
    centre, radius = np.array([0.5, 0.0, 0.1]), 0.2

    def at(angle_deg, r):  # on the sphere of radius r, angle_deg from the top about x
        a = np.radians(angle_deg)
        return (centre + r * np.array([0.0, np.sin(a), np.cos(a)])).round(6).tolist()

    arc = [-15.0, -7.5, 0.0, 7.5, 15.0]
    waypoints = [at(-15.0, radius + 0.03), *(at(a, radius - 0.02) for a in [arc[0], *arc])]
    times = [0.0, 0.8, 1.5, 2.125, 2.75, 3.375, 4.0]
    sc = vc.load_scenario(POSE / "fbavic.yaml")
    doc = {k: v for k, v in sc.document.items() if k != "extends"}
    doc["environment"] = {"surface": {"type": "sphere", "centre": centre.tolist(),
                                      "radius": radius, "reference_point": waypoints[0]},
                          "model": doc["environment"]["model"]}
    doc["desired"] = dict(doc["desired"], motion={"type": "minimum_jerk",
                                                  "waypoints": waypoints, "times": times})
    doc["simulation"] = dict(doc["simulation"], duration=4.5)
    sim = vc.Scenario.from_dict(doc, base_dir=POSE).build()
    r = sim.run()
    m = r.metrics
    assert r.status == "completed", r.stop_message
    assert m["force_steady_state_error_pct"] <= 2.0
    assert m["orientation_error_max_deg"] <= 2.0
    R_start, R_end = (sim.plant.frame_rotation(r["q"][k]) for k in (1500, -1))
    turned = np.degrees(np.linalg.norm(pin.log3(R_end @ R_start.T)))
    assert turned == pytest.approx(30.0, abs=1.0)


def test_wrench_about_moves_the_torque_by_the_lever_arm():
    from vicontrol.sensing import wrench_about

    rng = np.random.default_rng(5)
    w, a, b = rng.standard_normal(6), rng.standard_normal(3), rng.standard_normal(3)
    moved = wrench_about(w, a, b)
    np.testing.assert_array_equal(moved[:3], w[:3])
    np.testing.assert_allclose(moved[3:], w[3:] + np.cross(a - b, w[:3]), atol=1e-15)
    np.testing.assert_allclose(wrench_about(moved, b, a), w, atol=1e-14)


def test_a_sensor_at_the_flange_passes_force_noise_to_the_task_torque_by_the_lever_arm():
    """sensing.frame: panda_link8 (the flange, about 0.1 m behind the tcp): the sensor's force
    noise n gives the task frame a torque (p_s - p_o) x n; at the task frame (the default) it
    gives none."""
    sc = vc.load_scenario(POSE / "fbavic.yaml").with_overrides(
        {"simulation.duration": 0.6, "sensing.noise_std": 0.2, "sensing.frame": "panda_link8"})
    sim = sc.build()
    r = sim.run()
    assert r.status == "completed", r.stop_message
    noise = r["force_task_measured"][:, :3] - r["force_task"][:, :3]
    plant = sim.plant
    for k in (0, 300, 599):
        q = r["q"][k]
        p_o = plant.frame_position(q)
        pin.framesForwardKinematics(plant.model, plant.data, q)
        p_s = plant.data.oMf[plant.model.getFrameId("panda_link8")].translation
        np.testing.assert_allclose(r["force_task_measured"][k, 3:], np.cross(p_s - p_o, noise[k]),
                                   atol=1e-12)
    assert np.abs(r["force_task_measured"][:, 3:]).max() > 1e-3
    at_tcp = vc.simulate(sc.with_overrides({"sensing.frame": None}))
    assert not at_tcp["force_task_measured"][:, 3:].any()
    with pytest.raises(ConfigError, match=r"sensing\.frame"):
        sc.with_overrides({"sensing.frame": "panda_link88"}).build()


def test_an_approach_axis_pointing_out_of_the_surface_is_refused_naming_the_other(tmp_path):
    """`approach_axis: -z` on the UR5 ball (the tool's z points into it): the target would turn
    the tool over (180 deg at the start, rates without bound near there), so the scenario is
    refused at desired.orientation.approach_axis, naming the angle and the axis that works."""
    doc = {"extends": str(ARMS / "ur5" / "sphere" / "fbavic.yaml"),
           "desired": {"orientation": {"type": "normal", "approach_axis": "-z"}}}
    path = tmp_path / "flipped.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    with pytest.raises(ConfigError) as info:
        vc.load_scenario(path).build()
    message = str(info.value)
    assert "desired.orientation.approach_axis" in message and "'-z'" in message
    assert "180.0 deg" in message and "z is 0.0 deg" in message
    target = vc.load_scenario(ARMS / "ur5" / "sphere" / "fbavic.yaml").build().trajectory
    assert target.orientation.initial_turn_deg() < 0.01  # the shipped axis: no turn at all


def test_a_normal_target_on_a_box_is_warned_about(tmp_path):
    doc = {"extends": str(ARMS / "ur5" / "sphere" / "fbavic.yaml"),
           "environment": {"surface": {"type": "box", "centre": [0.45, 0.1, -0.1],
                                       "half_extents": [0.1, 0.1, 0.2],
                                       "reference_point": [0.45, 0.1, 0.1]}}}
    path = tmp_path / "box.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    sim = vc.load_scenario(path).build()
    assert any("normal on a box" in w and "fixed or slerp" in w for w in sim.warnings)
    assert any("deg between t = " in w for w in sim.warnings)  # where it jumps
    # the shipped ball and the Kinova's capped cylinder (its path stays on the side): no jump
    for shipped in (ARMS / "ur5" / "sphere" / "fbavic.yaml", ARMS / "kinova" / "fbavic.yaml"):
        warnings = vc.load_scenario(shipped).build().warnings
        assert not any("normal on a" in w for w in warnings), shipped
