"""Real arms (issue "Any arm"): the shipped spatial scenarios of configs/arms/, the null-space
posture task, the singularity damping and an arm the project does not ship (tests/fixtures/).

Every run is seeded (nominal.random.seed) and simulates 5 s or less; the full-length runs of
the shipped scenarios are shared with other test modules (conftest's ``full_run``) and marked
``slow``.
"""

import numpy as np
import pinocchio as pin
import pytest
import yaml

import vicontrol as vc
from vicontrol.controllers import ImpedanceController, NullSpacePosture, TaskSpaceController
from vicontrol.generators.base import Reference

from .helpers import (
    ARM_FBAVIC_SCENARIOS,
    ARM_IMPEDANCE_SCENARIOS,
    ARMS,
    CURVED_SCENARIOS,
    PANDA_STRETCH,
    ROOT,
)

FIXTURES = ROOT / "tests" / "fixtures"

#: Acceptance thresholds of the issue.
FORCE_SS_PCT = 2.0           # steady-state contact force within 2 % of F_d
MOTION_RMS_M = 5e-3          # RMS position error on the motion axes in contact below 5 mm
SATURATED_FRACTION = 0.005   # at most 0.5 % of the samples with a joint at its torque limit
ORIENTATION_MAX_DEG = 2.0    # 6-D tasks: orientation error in contact at most 2 degrees
#: The null-space posture task must not change the contact force by more than this [N]
#: (RMS over the contact phase; 2 % of the Panda's F_d = 10 N). It is exactly decoupled on the
#: nominal model only; the plant's inertials differ by up to 15 %.
NULL_SPACE_FORCE_TOL_N = 0.2


def _ids(p):
    return str(p.relative_to(ROOT))


def _local_normals(surface, X) -> np.ndarray:
    """The outward normal of ``surface`` at the surface point closest to each tool position
    (the translational rows x, y, z of ``X``), one row per sample."""
    return np.array([surface.distance_and_normal(x[:3])[1] for x in X])


def _tangential_rms(result, surface) -> float:
    """RMS of the translational position error projected on the surface's tangent plane at the
    tool (the local normal per sample: on a plane the one normal), contact phase."""
    s = result.signals
    phase = s["contact_phase"].astype(bool)
    E = (s["X"] - s["X_d"])[phase][:, :3]
    n = _local_normals(surface, s["X"][phase])
    Et = E - n * np.sum(E * n, axis=1)[:, None]
    return float(np.sqrt(np.mean(np.sum(Et**2, axis=1))))


def _check_contact_run(path, result):
    # completed, not completed_degraded: inside the URDF's effort and velocity limits
    assert result.status == "completed", (result.status, result.stop_message)
    m = result.metrics
    assert m["n_contact_phases"] == 1
    ph = m["phases"][0]
    assert abs(ph["force_steady_state_error_pct"]) < FORCE_SS_PCT, ph
    motion = [a for a, v in m["position"].items() if v["role"] == "motion"
              and a in ("x", "y", "z")]
    assert motion, "no motion axis"
    for a in motion:
        assert m["position"][a]["rms_error_contact_m"] < MOTION_RMS_M, (a, m["position"][a])
    sim = vc.load_scenario(path).build()
    assert _tangential_rms(result, sim.environment.surface) < MOTION_RMS_M
    assert m["position_motion_rms_error_contact_m"] < MOTION_RMS_M
    if sim.follows_normal:  # the metric's normal (the force's) is the surface's at the tool
        s = result.signals
        touching = s["contact_phase"].astype(bool) & s["in_contact"].astype(bool)
        E = (s["X"] - s["X_d"])[touching][:, :3]
        n = _local_normals(sim.environment.surface, s["X"][touching])
        Et = E - n * np.sum(E * n, axis=1)[:, None]
        assert m["position_motion_rms_error_contact_m"] == pytest.approx(
            float(np.sqrt(np.mean(np.sum(Et**2, axis=1)))), rel=1e-9)
    if "orientation_error_max_deg" in m:  # the rotation axes: the tool's orientation held
        assert m["orientation_error_max_deg"] <= ORIENTATION_MAX_DEG
    assert m["saturated_fraction"] <= SATURATED_FRACTION
    q = result.signals["q"]
    lo, hi = sim.plant.limits.lower, sim.plant.limits.upper
    assert np.all(q >= lo) and np.all(q <= hi)
    assert result.t[-1] <= 5.0 + 1e-9


@pytest.mark.slow
@pytest.mark.parametrize("path", ARM_FBAVIC_SCENARIOS, ids=_ids)
def test_fbavic_pbavitg_on_spatial_arm(path, full_run):
    r = full_run(path)
    _check_contact_run(path, r)
    # three translational task axes, a redundant arm, the record shows the singularity terms
    assert r.meta["task_axes"] == ["x", "y", "z"]
    assert r.signals["q"].shape[1] > 3
    for key in ("ctrl_manipulability", "ctrl_damping"):
        assert np.all(np.isfinite(r.signals[key]))


@pytest.mark.slow
@pytest.mark.parametrize("path", ARM_IMPEDANCE_SCENARIOS, ids=_ids)
def test_impedance_baseline_on_spatial_arm(path, full_run):
    _check_contact_run(path, full_run(path))


@pytest.mark.slow
def test_panda_wall_is_tilted_and_y_is_a_motion_axis(full_run):
    r = full_run(ARMS / "panda" / "fbavic.yaml")
    d = np.asarray(r.meta["force_direction"])
    assert abs(d[0]) > 0.5 and abs(d[2]) > 0.2 and d[1] == 0.0
    roles = {a: v["role"] for a, v in r.metrics["position"].items()}
    assert roles == {"x": "force", "y": "motion", "z": "force"}
    # it slid the 20 cm along the wall
    assert np.ptp(r.signals["X"][r.signals["contact_phase"], 1]) == pytest.approx(0.2, abs=5e-3)


#: Length of the short runs of the curved scenarios [s]: the force settled and the motion under
#: way (the UR5's circle at full speed from 1.6 s, the Kinova three quarters down its slide of
#: 1.5 to 3.5 s; at 2.5 s, mid-slide at full speed, the Kinova's force is still 2.5 % off with
#: FBAVIC, measured on this version).
CURVED_SHORT_S = 3.0


@pytest.mark.parametrize("path", CURVED_SCENARIOS, ids=_ids)
def test_curved_scenario_short_run_holds_force_and_orientation_inside_the_actuator(path):
    r = vc.simulate(vc.load_scenario(path).with_overrides(
        {"simulation.duration": CURVED_SHORT_S}))
    assert r.status == "completed", r.stop_message
    m = r.metrics
    assert r.meta["task_axes"] == ["x", "y", "z", "rx", "ry", "rz"]
    assert m["n_contact_phases"] == 1
    assert abs(m["phases"][0]["force_steady_state_error_pct"]) <= FORCE_SS_PCT
    assert m["orientation_error_max_deg"] <= ORIENTATION_MAX_DEG
    assert m["saturated_fraction"] == 0.0 and m["velocity_limit_breaches"] == 0


def _approach_axes(sim, q_angles, axis: int) -> np.ndarray:
    """The task frame's approach axis (column ``axis`` of its rotation) in world axes at each
    recorded joint-angle vector."""
    plant = sim.plant
    out = []
    for a in q_angles:
        q = plant.configuration(a) if plant.nq != plant.nv else a
        pin.framesForwardKinematics(plant.model, plant.data, q)
        out.append(plant.data.oMf[plant.frame_id].rotation[:, axis].copy())  # not a view
    return np.array(out)


#: The tool's approach axis of each curved scenario (desired.orientation.approach_axis).
APPROACH_AXIS = {"ur5": 2, "kinova": 0}


@pytest.mark.slow
@pytest.mark.parametrize("path", CURVED_SCENARIOS, ids=_ids)
def test_curved_scenario_full_run(path, full_run):
    """The thresholds of the spatial arms, and the 6-D task on the curved surface: the
    recorded contact force (``force_task``) lies along the LOCAL normal at every contact sample
    (the force direction follows it), and the tool's approach axis stays along -n within the
    orientation bound."""
    r = full_run(path)
    _check_contact_run(path, r)
    sim = vc.load_scenario(path).build()
    surface = sim.environment.surface
    s = r.signals
    touching = s["force_normal"] > 0.5
    assert touching.mean() > 0.7
    n = _local_normals(surface, s["X"][touching])
    F = s["force_task"][touching]
    np.testing.assert_allclose(F[:, :3] / np.linalg.norm(F[:, :3], axis=1)[:, None], -n,
                               atol=1e-12)
    np.testing.assert_array_equal(F[:, 3:], 0.0)  # a point contact: no torque at the tool
    # the tool held normal: its approach axis along -n (every 10th contact sample)
    axis = APPROACH_AXIS["kinova" if "kinova" in path.parts else "ur5"]
    approach = _approach_axes(sim, s["q"][touching][::10], axis)
    angle = np.degrees(np.arccos(np.clip(np.sum(approach * -n[::10], axis=1), -1.0, 1.0)))
    assert np.max(angle) <= ORIENTATION_MAX_DEG


@pytest.mark.slow
def test_ur5_polishes_a_circle_round_the_ball_with_the_tool_normal(full_run):
    r = full_run(ARMS / "ur5" / "sphere" / "fbavic.yaml")
    s = r.signals
    assert r.meta["force_direction"] == [0.0, 0.0, -1.0, 0.0, 0.0, 0.0]  # where it starts
    roles = {a: v["role"] for a, v in r.metrics["position"].items()}
    assert roles == {"x": "motion", "y": "motion", "z": "force",
                     "rx": "motion", "ry": "motion", "rz": "motion"}
    late = r.t > 1.6  # at full speed
    centre = np.array([0.45, 0.10, -0.10])
    rho = np.hypot(s["X"][late, 0] - 0.45, s["X"][late, 1] - 0.10)
    # on the circle of radius 8 cm, seen from the centre at the radius where the tool sits
    # (X_d on the sphere of radius 0.17 m, the tool 29.5 mm deep: 0.1705 m)
    np.testing.assert_allclose(rho, 0.08 * 0.1705 / 0.17, atol=1.5e-3)
    angle = np.unwrap(np.arctan2(s["X"][late, 1] - 0.10, s["X"][late, 0] - 0.45))
    assert np.ptp(angle) > 2 * np.pi  # more than one turn after the ramp
    depth = 0.2 - np.linalg.norm(s["X"][late, :3] - centre, axis=1)
    assert np.all(depth > 0.0)  # pressing into the ball all the way round
    # the local normal (and the force with it) tilted asin(0.08 / 0.17) = 28.1 deg from the
    # vertical, all the way round: opposite sides of the circle 56 deg apart
    n = (s["X"][late, :3] - centre) / np.linalg.norm(s["X"][late, :3] - centre, axis=1)[:, None]
    tilt = np.degrees(np.arccos(n[:, 2]))
    np.testing.assert_allclose(tilt, np.degrees(np.arcsin(0.08 / 0.17)), atol=0.5)
    F = s["force_task"][late, :3]
    spread = np.degrees(np.arccos(np.clip(np.min(F @ F[0]) / np.sum(F[0] ** 2), -1.0, 1.0)))
    assert spread > 50.0


@pytest.mark.slow
def test_kinova_slides_along_the_cylinder(full_run):
    r = full_run(ARMS / "kinova" / "fbavic.yaml")
    s = r.signals
    assert r.meta["force_direction"] == [0.0, -1.0, 0.0, 0.0, 0.0, 0.0]
    contact = s["contact_phase"].astype(bool)
    assert np.ptp(s["X"][contact, 2]) == pytest.approx(0.10, abs=3e-3)
    q6 = s["q"][:, 5]  # continuous: one angle, past +pi without a jump
    assert q6[0] < np.pi < q6.max() and np.max(np.abs(np.diff(q6))) < 1e-3


def _panda_doc(null_space, duration=3.0):
    return {"extends": str(ARMS / "panda" / "fbavic.yaml"),
            "simulation": {"duration": duration},
            "controller": {"null_space": null_space}}


def test_null_space_posture_does_not_change_the_force_and_moves_the_posture(tmp_path):
    sc0 = vc.load_scenario(ARMS / "panda" / "fbavic.yaml")
    q_init = sc0.build().q0
    # a target posture away from the start: joints 1, 3, 5, 7 moved (mostly self-motion)
    target = (q_init + np.array([0.4, 0.0, -0.4, 0.0, 0.4, 0.0, 0.4])).tolist()
    runs = {}
    for name, ns in (("off", {"stiffness": 0.0, "damping": 2.0}),
                     ("on", {"stiffness": 10.0, "damping": 2.0, "posture": target})):
        f = tmp_path / f"{name}.yaml"
        f.write_text(yaml.safe_dump(_panda_doc(ns)), encoding="utf-8")
        runs[name] = vc.simulate(f)
        assert runs[name].ok, runs[name].stop_message
    off, on = runs["off"].signals, runs["on"].signals
    phase = off["contact_phase"].astype(bool)
    assert np.array_equal(phase, on["contact_phase"].astype(bool))
    df = on["force_normal"][phase] - off["force_normal"][phase]
    assert float(np.sqrt(np.mean(df**2))) < NULL_SPACE_FORCE_TOL_N
    # the task itself is unchanged (sub-millimetre)
    assert np.max(np.abs(on["X"] - off["X"])) < 1e-3
    # ... while the posture moved towards its target
    tgt = np.asarray(target)
    d_start = np.linalg.norm(q_init - tgt)
    d_off = np.linalg.norm(off["q"][-1] - tgt)
    d_on = np.linalg.norm(on["q"][-1] - tgt)
    assert d_on < 0.7 * d_start
    assert d_on < 0.7 * d_off


@pytest.mark.slow
def test_near_singularity_torques_bounded_and_damping_recorded(full_run):
    path = PANDA_STRETCH
    r = full_run(path)
    assert r.ok, r.stop_message
    s = r.signals
    sim = vc.load_scenario(path).build()
    assert r.metrics["saturated_fraction"] == 0.0
    # bounded: beyond the (true) gravity load, no joint needs more than 15 N m on the way
    G = np.array([sim.plant.gravity_vector(q) for q in s["q"]])
    assert np.max(np.abs(s["tau_applied"] - G)) < 15.0
    w, damp = s["ctrl_manipulability"], s["ctrl_damping"]
    assert w[0] > 0.15 and np.min(w) < 0.1  # it went close to the stretched pose
    assert damp[0] == 0.0 and np.max(damp) > 0.0  # damped only near the singularity
    assert w[int(np.argmax(damp))] < 0.1
    # the damping is what the controller was told: d <= max_damping
    assert np.max(damp) <= sim.controller.singularity.max_damping
    assert np.max(np.abs(s["X"] - s["X_d"])) < 0.02


@pytest.mark.slow
def test_fixture_arm_runs_from_its_yaml_alone():
    path = FIXTURES / "four_dof_arm.yaml"
    r = vc.simulate(path)
    assert r.meta["robot"].endswith("four_dof_arm.urdf")
    _check_contact_run(path, r)


def test_wrong_task_frame_lists_the_frames(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text((FIXTURES / "four_dof_arm.yaml").read_text(encoding="utf-8")
                 .replace("task_frame: tool ", "task_frame: tol ")
                 .replace("urdf: four_dof_arm.urdf", f"urdf: {FIXTURES / 'four_dof_arm.urdf'}"),
                 encoding="utf-8")
    with pytest.raises(vc.ConfigError) as exc:
        vc.load_scenario(f).build()
    msg = str(exc.value)
    assert "robot" in msg and "'tol'" in msg and "tool" in msg and "upper_arm" in msg


# ----------------------------------------------------------------- core pieces used above
def test_null_space_gravity_is_compensated_on_a_redundant_arm():
    """Holding still with no posture stiffness: the arm does not fall through its null space."""
    robot = vc.RobotModel.from_urdf(FIXTURES / "four_dof_arm.urdf", "tool")
    q = np.array([0.0, -0.6, 1.6, 1.7])
    ctrl = TaskSpaceController(ImpedanceController(robot, stiffness=500.0),
                               posture=NullSpacePosture(stiffness=0.0, damping=0.0))
    st = robot.compute(q, np.zeros(4))
    ref = Reference(st.X, np.zeros(3), np.zeros(3), False, 0.0,
                                       np.array([1.0, 0.0, 0.0]))
    out = ctrl(0.0, st, ref, np.zeros(3), 0.0, 1e-3)
    np.testing.assert_allclose(out.tau, st.G, atol=1e-9)
    assert out.info["damping"] == 0.0 and out.info["manipulability"] > 0.0


def test_nominal_model_keeps_the_reference_posture_with_locked_joints():
    sim = vc.load_scenario(ARMS / "panda" / "fbavic.yaml").build()
    np.testing.assert_allclose(sim.nominal.q0, sim.plant.q0)
    assert sim.plant.q0[3] == pytest.approx(-2.35619, abs=1e-4)


def test_task_frame_shared_by_a_link_and_its_joint():
    r = vc.RobotModel.from_example_robot_data("z1", "gripperStator",
                                              locked_joints={"jointGripper": 0.0})
    assert r.frame_names.count("gripperStator") == 2
    assert r.model.frames[r.frame_id].type == pin.FrameType.BODY


def test_package_meshes_resolve_in_a_ros_layout(tmp_path):
    """``<ws>/<pkg>/urdf/arm.urdf`` with ``package://<pkg>/meshes/...``: found by default."""
    pkg = tmp_path / "my_arm_description"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    (pkg / "meshes" / "hand.stl").write_text(
        "solid h\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.1 0 0\n"
        "vertex 0 0.04 0\nendloop\nendfacet\nendsolid h\n", encoding="utf-8")
    xml = (FIXTURES / "four_dof_arm.urdf").read_text(encoding="utf-8").replace(
        '<geometry><box size="0.10 0.04 0.04"/></geometry>',
        '<geometry><mesh filename="package://my_arm_description/meshes/hand.stl"/></geometry>')
    urdf = pkg / "urdf" / "arm.urdf"
    urdf.write_text(xml, encoding="utf-8")
    r = vc.RobotModel.from_urdf(urdf, "tool")
    geom = pin.buildGeomFromUrdf(r.model, str(urdf), pin.GeometryType.VISUAL,
                                 package_dirs=list(r.package_dirs))
    assert any(o.meshPath.endswith("hand.stl") for o in geom.geometryObjects)


def test_null_space_keeps_joints_away_from_their_limits(tmp_path):
    """A posture target inside the joint-limit band of joint 7: the avoidance term holds the
    joint out of the band (balance of the two stiffnesses), without it the joint goes there;
    the task is not disturbed."""
    sim = vc.load_scenario(ARMS / "panda" / "fbavic.yaml").build()
    lo, hi = sim.plant.limits.lower[6], sim.plant.limits.upper[6]
    margin, k_post, k_lim = 0.1, 10.0, 50.0
    edge = hi - margin * (hi - lo)
    target = sim.q0.copy()
    target[6] = hi - 0.02  # 0.02 rad from the limit, deep in the band
    runs = {}
    for name, m in (("without", 0.0), ("with", margin)):
        f = tmp_path / f"{name}.yaml"
        f.write_text(yaml.safe_dump(_panda_doc(
            {"stiffness": k_post, "damping": 2.0, "posture": target.tolist(),
             "limit_margin": m, "limit_stiffness": k_lim}, duration=4.0)), encoding="utf-8")
        runs[name] = vc.simulate(f)
        assert runs[name].ok, runs[name].stop_message
    q_without = runs["without"]["q"][-1, 6]
    q_with = runs["with"]["q"][-1, 6]
    balance = (k_post * target[6] + k_lim * edge) / (k_post + k_lim)
    assert q_without > edge + 0.5 * (target[6] - edge)  # drawn deep into the band
    assert q_with < q_without - 0.1
    assert q_with == pytest.approx(balance, abs=0.05)
    np.testing.assert_allclose(runs["with"]["X"], runs["without"]["X"], atol=2e-3)


def test_bad_limit_margin():
    from vicontrol.exceptions import ParameterError

    with pytest.raises(ParameterError, match="limit_margin"):
        NullSpacePosture(limit_margin=0.6)
