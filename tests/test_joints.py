"""Continuous joints (nq != nv) and mimic joints: loading, dynamics, a controlled run."""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from vicontrol import load_scenario, simulate
from vicontrol.controllers.impedance import ImpedanceController
from vicontrol.controllers.task_space import TaskSpaceController
from vicontrol.disturbance import NoDisturbance
from vicontrol.exceptions import ParameterError, RobotLoadError
from vicontrol.generators.base import Reference
from vicontrol.robot import RobotModel
from vicontrol.simulation.plant import Plant
from vicontrol.trajectory.paths import Sinusoid

FIXTURES = Path(__file__).parent / "fixtures"
CONTINUOUS = FIXTURES / "continuous_shoulder_arm.urdf"
MIMIC = FIXTURES / "mimic_gripper_arm.urdf"


@pytest.fixture(scope="module")
def continuous_arm():
    return RobotModel.from_urdf(CONTINUOUS, "tool")


def _run(plant: RobotModel, nominal: RobotModel, trajectory, q0, duration: float,
         period: float = 1e-3, stiffness: float = 3000.0):
    """The loop of the simulator without its recorder: impedance law on ``nominal``, the
    plant's RK4 integrator. Returns the times, the configurations and the joint angles."""
    controller = TaskSpaceController(ImpedanceController(nominal, stiffness=stiffness),
                                     posture=None)
    integrator = Plant(plant, None, NoDisturbance(), period, "rk4")
    q, v = plant.check_state(q0)
    zeros = np.zeros(plant.n_task)
    times, qs, angles = [], [], []
    previous = None
    for k in range(int(round(duration / period))):
        t = k * period
        state = nominal.compute_unchecked(q, v)
        X_d, Xdot_d, Xddot_d = trajectory.sample(t)
        ref = Reference(X_d, Xdot_d, Xddot_d, False, 0.0, zeros)
        out = controller(t, state, ref, zeros, 0.0, period)
        assert out.tau.shape == (plant.nv,)
        previous = plant.joint_angles(q, previous)
        times.append(t), qs.append(q), angles.append(previous)
        q, v = integrator.integrate(q, v, out.tau, t, 1)
        assert q.shape == (plant.nq,) and v.shape == (plant.nv,)
    return np.array(times), np.array(qs), np.array(angles)


# ------------------------------------------------------------------ continuous joints
def test_continuous_arm_loads_with_unit_circle_coordinates(continuous_arm):
    arm = continuous_arm
    assert (arm.nq, arm.nv) == (4, 3)
    assert arm.joint_names == ["shoulder_yaw", "shoulder_pitch", "elbow"]
    assert arm.limits.lower[0] == -np.inf and arm.limits.upper[0] == np.inf
    np.testing.assert_array_equal(arm.limits.lower[1:], [-2.0, -2.5])
    np.testing.assert_array_equal(arm.q0, pin.neutral(arm.model))


def test_continuous_arm_dynamics_finite(continuous_arm):
    arm = continuous_arm
    q = arm.configuration([3.0, 0.4, -0.7])
    st = arm.compute(q, [1.5, -0.2, 0.3])
    for name in ("M", "C", "G", "J", "Jdot", "Minv"):
        value = getattr(st, name)
        assert np.all(np.isfinite(value)), name
    assert st.M.shape == (3, 3) and st.J.shape == (3, 3) and st.q.shape == (4,)
    np.testing.assert_allclose(st.M @ st.Minv, np.eye(3), atol=1e-10)
    td = arm.task_dynamics(st)
    assert np.all(np.isfinite(td.M_x)) and np.all(np.isfinite(td.G_x))


def test_joint_angles_and_configuration_round_trip(continuous_arm):
    arm = continuous_arm
    angles = np.array([2.5, 0.3, -0.4])
    q = arm.configuration(angles)
    np.testing.assert_allclose(q, [np.cos(2.5), np.sin(2.5), 0.3, -0.4])
    np.testing.assert_allclose(arm.joint_angles(q), angles)
    # unwrapped against the previous sample: past +pi the angle keeps growing
    q_past = arm.configuration([np.pi + 0.1, 0.3, -0.4])
    assert arm.joint_angles(q_past)[0] == pytest.approx(-np.pi + 0.1)
    assert arm.joint_angles(q_past, previous=angles)[0] == pytest.approx(np.pi + 0.1)
    # one angle per joint is accepted where q is
    np.testing.assert_array_equal(arm.check_state(angles)[0], q)


def test_integrate_and_difference(continuous_arm):
    arm = continuous_arm
    q = arm.configuration([3.0, 0.1, 0.2])
    dv = np.array([0.5, -0.1, 0.05])
    q1 = arm.integrate(q, dv)
    np.testing.assert_allclose(np.hypot(q1[0], q1[1]), 1.0, atol=1e-14)
    np.testing.assert_allclose(arm.difference(q, q1), dv, atol=1e-12)
    np.testing.assert_allclose(arm.joint_angles(q1, arm.joint_angles(q)), [3.5, 0.0, 0.25])


def test_check_state_errors_name_sizes_and_joint(continuous_arm):
    with pytest.raises(ParameterError, match="4 configuration entries .* or 3 joint angles"):
        continuous_arm.check_state(np.zeros(5))
    with pytest.raises(ParameterError, match="continuous joint 'shoulder_yaw'"):
        continuous_arm.check_state([0.5, 0.5, 0.0, 0.0])


def test_inverse_kinematics_with_continuous_joint(continuous_arm):
    arm = continuous_arm
    q_true = arm.configuration([2.8, 0.3, 0.6])
    X = arm.task_position(q_true)
    q = arm.inverse_kinematics(X, arm.configuration([2.5, 0.2, 0.5]))
    assert q.shape == (4,)
    np.testing.assert_allclose(np.hypot(q[0], q[1]), 1.0, atol=1e-12)
    np.testing.assert_allclose(arm.task_position(q), X, atol=1e-9)


def test_continuous_joint_turns_past_pi_without_jump(continuous_arm):
    """A circle about the base: the shoulder goes once past +pi, the angle stays smooth."""
    plant = continuous_arm
    nominal = RobotModel.from_urdf(CONTINUOUS, "tool")
    w, radius = 2.5, 0.5
    circle = Sinusoid(amplitude=[radius, radius, 0.0], omega=w, phase=[np.pi / 2, 0.0, 0.0],
                      offset=[0.0, 0.0, 0.45])
    X0 = circle.sample(0.0)[0]
    q0 = plant.inverse_kinematics(X0, plant.configuration([0.0, 0.5, 0.8]))
    t, qs, angles = _run(plant, nominal, circle, q0, duration=1.6)
    shoulder = angles[:, 0]
    assert shoulder.max() > np.pi + 0.3  # turned past +pi
    assert np.max(np.abs(np.diff(shoulder))) < 5 * w * 1e-3  # no 2 pi jump
    np.testing.assert_allclose(np.hypot(qs[:, 0], qs[:, 1]), 1.0, atol=1e-9)
    X = np.array([plant.task_position(q) for q in qs[-200:]])
    X_d = np.array([circle.sample(s)[0] for s in t[-200:]])
    assert np.max(np.abs(X - X_d)) < 0.02  # it follows the circle


def test_plant_integrate_keeps_plain_arithmetic_without_continuous_joints(paper_true):
    """nq == nv: the plant's step is q + dt v, the same floats as before."""
    plant = Plant(paper_true, None, NoDisturbance(), 1e-3, "euler")
    q, v, tau = np.array([0.3, 0.5]), np.array([0.2, -0.1]), np.array([1.0, 2.0])
    a = plant.acceleration(q, v, tau)
    v1 = v + 1e-3 * a
    q_next, v_next = plant.integrate(q, v, tau, 0.0, 1)
    np.testing.assert_array_equal(v_next, v1)
    np.testing.assert_array_equal(q_next, q + 1e-3 * v1)


def test_kinova_loads_and_runs():
    from vicontrol.robot import example_robot_names

    assert "kinova" in example_robot_names()
    plant = RobotModel.from_example_robot_data("kinova")
    nominal = RobotModel.from_example_robot_data("kinova")
    assert (plant.nq, plant.nv) == (9, 6)
    assert np.isinf(plant.limits.lower).sum() == 3  # three continuous joints
    st = plant.compute(plant.q0, np.ones(6))
    assert all(np.all(np.isfinite(x)) for x in (st.M, st.C, st.G, st.J))
    X0 = st.X
    hold = Sinusoid(amplitude=[0.02, 0.0, 0.0], omega=3.0, offset=X0)
    q0 = plant.inverse_kinematics(X0)
    t, qs, angles = _run(plant, nominal, hold, q0, duration=0.2, stiffness=500.0)
    assert angles.shape == (len(t), 6) and qs.shape == (len(t), 9)
    assert np.all(np.isfinite(angles))


@pytest.mark.parametrize("kind, what", [("floating", "a floating base"),
                                        ("planar", "a planar joint")])
def test_floating_and_planar_joints_refused_naming_the_joint_and_the_fix(kind, what):
    xml = CONTINUOUS.read_text().replace('name="shoulder_pitch" type="revolute"',
                                         f'name="shoulder_pitch" type="{kind}"')
    with pytest.raises(RobotLoadError) as e:
        RobotModel.from_urdf_string(xml, "tool")
    msg = str(e.value)
    assert f"joint 'shoulder_pitch' is {what}" in msg
    assert "make 'shoulder_pitch' fixed in the URDF, or lock it with locked_joints" in msg


@pytest.mark.slow
def test_kinova_scenario_turns_a_continuous_joint_past_pi_through_the_whole_pipeline(tmp_path):
    """configs/arms/kinova: joint 6 (continuous) starts 2 mrad below pi and the approach turns
    it past pi. The record, the CSV and the figures hold one angle per joint (6, not nq = 9),
    with no 2 pi jump, and every signal has the sizes of the arm and of its 6-D task."""
    from vicontrol.runner import write_run
    from vicontrol.simulation.result import SimulationResult

    from .helpers import ARMS

    scenario = load_scenario(ARMS / "kinova" / "fbavic.yaml").with_overrides(
        {"simulation.duration": 0.6})
    sim = scenario.build()
    assert (sim.plant.nq, sim.plant.nv) == (9, 6)
    result = simulate(scenario)
    assert result.status == "completed", result.stop_message
    n = len(result.t)
    q = result.signals["q"]
    assert q.shape == (n, 6) and result.signals["v"].shape == (n, 6)
    for key in ("tau_applied", "tau_commanded"):
        assert result.signals[key].shape == (n, 6), key
    for key in ("X", "X_d", "X_r", "force_task"):
        assert result.signals[key].shape == (n, 6), key
    np.testing.assert_allclose(q[0], scenario.config["initial"]["q"], atol=1e-12)
    assert q[0, 5] < np.pi < q[-1, 5]  # turned past +pi
    assert np.max(np.abs(np.diff(q, axis=0))) < 2e-3  # no 2 pi jump on any joint
    # the same angles in the run folder's CSV and npz, and a joint figure drawn from them
    out = write_run(result, scenario, tmp_path / "run")
    header = (out / "signals.csv").read_text(encoding="utf-8").splitlines()[0].split(",")
    assert [h for h in header if h.startswith("q[")] == [f"q[{i}]" for i in range(6)]
    csv = np.loadtxt(out / "signals.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(csv[:, 1:7], q, rtol=0.0, atol=1e-8)  # CSV: 9 digits
    assert (out / "figures" / "joints.png").stat().st_size > 0
    back = SimulationResult.load(out)
    np.testing.assert_array_equal(back.signals["q"], q)


def test_mimic_joint_is_not_an_independent_joint():
    arm = RobotModel.from_urdf(MIMIC, "tool")
    assert arm.joint_names == ["joint1", "joint2", "joint3", "finger_left_joint"]
    assert arm.warnings == []
    rule = arm.mimic_joints["finger_right_joint"]
    assert (rule.leader, rule.multiplier, rule.offset) == ("finger_left_joint", 1.0, 0.002)
    with pytest.raises(RobotLoadError, match="moved by mimic joint 'finger_right_joint'"):
        RobotModel.from_urdf(MIMIC, "finger_right")


def test_mimic_joint_follows_its_leader_through_a_run():
    plant = RobotModel.from_urdf(MIMIC, "tool")
    nominal = RobotModel.from_urdf(MIMIC, "tool")
    full = pin.buildModelFromUrdf(str(MIMIC), mimic=True)  # Pinocchio's own mimic kinematics
    data = full.createData()
    q_start = np.array([0.1, 0.4, 0.6, 0.01])
    X0 = plant.task_position(q_start)
    path = Sinusoid(amplitude=[0.05, 0.05, 0.0], omega=4.0, offset=X0)
    t, qs, angles = _run(plant, nominal, path, q_start, duration=0.3, stiffness=800.0)
    leader = angles[:, 3]
    assert np.ptp(leader) > 1e-4  # the finger moved under gravity and the arm's motion
    for q in qs[::30]:
        follower = plant.mimic_positions(q)["finger_right_joint"]
        assert follower == 1.0 * q[3] + 0.002
        pin.forwardKinematics(full, data, q)  # mimic model: same q (the follower has none)
        jl, jr = full.getJointId("finger_left_joint"), full.getJointId("finger_right_joint")
        offset_l = data.oMi[jl].translation - data.oMi[full.parents[jl]].translation
        offset_r = data.oMi[jr].translation - data.oMi[full.parents[jr]].translation
        R3 = data.oMi[full.parents[jl]].rotation
        assert (R3.T @ offset_r)[1] == pytest.approx(-0.01 - follower, abs=1e-12)
        assert (R3.T @ offset_l)[1] == pytest.approx(0.01 + q[3], abs=1e-12)


@pytest.mark.parametrize("omega", [2.5, -2.5], ids=["past_plus_pi", "past_minus_pi"])
def test_simulator_runs_a_continuous_arm(continuous_arm, omega):
    """The simulator builds, runs and records one unwrapped angle per joint, the circle either
    way round: the shoulder goes past +pi or -pi and the recorded angle has no 2 pi jump."""
    from vicontrol.simulation.settings import SimulationSettings
    from vicontrol.simulation.simulator import Simulator

    nominal = RobotModel.from_urdf(CONTINUOUS, "tool")
    circle = Sinusoid(amplitude=[0.5, 0.5, 0.0], omega=omega, phase=[np.pi / 2, 0.0, 0.0],
                      offset=[0.0, 0.0, 0.45])
    sim = Simulator(continuous_arm, nominal, ImpedanceController(nominal, stiffness=3000.0),
                    circle, settings=SimulationSettings(duration=1.6))
    result = sim.run()
    assert result.status == "completed", result.stop_message
    assert result.signals["q"].shape == (len(result.t), 3)
    shoulder = result.signals["q"][:, 0]
    assert np.max(np.abs(np.diff(shoulder))) < 0.02
    if omega > 0:
        assert shoulder.max() > np.pi + 0.3
    else:
        assert shoulder.min() < -np.pi - 0.3


RAIL_ARM = """<robot name="rail_arm"><link name="world"/>
  <link name="carriage"><inertial><mass value="2.0"/><inertia ixx="0.01" iyy="0.01" izz="0.01"
    ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="link1"><inertial><origin xyz="0.25 0 0"/><mass value="1.0"/><inertia ixx="0.001"
    iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tool"/>
  <joint name="rail" type="prismatic"><parent link="world"/><child link="carriage"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="200" velocity="0.5"/></joint>
  <joint name="shoulder" type="revolute"><parent link="carriage"/><child link="link1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="80" velocity="3"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="link1"/><child link="tool"/>
    <origin xyz="0.5 0 0"/></joint></robot>"""


def test_a_prismatic_joint_is_said_in_metres():
    """A rail (prismatic) leaving its limits is said in m, a revolute joint in rad; the
    velocity-limit verdict in m/s and rad/s."""
    from vicontrol.exceptions import SimulationStopped
    from vicontrol.robot.joints import coordinate_units
    from vicontrol.simulation.safety import SafetyChecks, degradation
    from vicontrol.simulation.settings import SimulationSettings

    arm = RobotModel.from_urdf_string(RAIL_ARM, "tool", ("x", "y"), [0.0, 0.0, -9.81])
    assert coordinate_units(arm.model) == ("m", "rad")
    checks = SafetyChecks(SimulationSettings(joint_limits="stop"), arm, [])
    with pytest.raises(SimulationStopped, match=r"joint 0 \(rail\) at 1\.5000 m left its URDF "
                                                r"limits \[-1, 1\]"):
        checks.after_integration(0.1, 0.099, np.array([1.5, 0.0]), np.zeros(2))
    with pytest.raises(SimulationStopped, match=r"joint 1 \(shoulder\) at 3\.5000 rad left"):
        checks.after_integration(0.1, 0.099, np.array([0.0, 3.5]), np.zeros(2))
    # an initial position outside the rail's limits: in m, without the degrees hint
    from vicontrol.checks import inside_limits

    assert inside_limits(arm, 0, 7.0) == ("a position of joint rail inside its URDF limits "
                                          "-1 <= q <= 1 m")
    assert "looks like degrees" in inside_limits(arm, 1, 90.0)
    n = 50
    signals = {"t": np.linspace(0.0, 0.049, n), "v": np.tile([0.8, 0.0], (n, 1)),
               "tau_commanded": np.zeros((n, 2)), "tau_applied": np.zeros((n, 2)),
               "saturated": np.zeros((n, 2), bool), "q": np.zeros((n, 2))}
    why, _ = degradation(SimulationSettings(), arm, signals)
    assert "first joint 0 (rail, limit 0.5 m/s)" in why


def test_a_prismatic_joints_effort_is_said_in_newtons():
    """A run of the rail arm records each joint's unit; its metrics say which efforts are in N;
    the metric tables then label the torque peaks ``N m or N`` (the paper's arm keeps
    ``N m``); the figures label the rail's axes in N and m; a saturation verdict on the rail
    gives its peak in N."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vicontrol.plots.robot import joint_angles, torque
    from vicontrol.simulation.run_metrics import compute_metrics
    from vicontrol.simulation.safety import degradation
    from vicontrol.simulation.settings import SimulationSettings
    from vicontrol.simulation.simulator import Simulator
    from vicontrol.tables import RUN_TABLE_METRICS, metric_columns

    arm = RobotModel.from_urdf_string(RAIL_ARM, "tool", ("x", "y"), [0.0, 0.0, -9.81])
    nominal = RobotModel.from_urdf_string(RAIL_ARM, "tool", ("x", "y"), [0.0, 0.0, -9.81])
    q0 = np.array([0.0, 0.5])
    x0 = arm.task_position(arm.check_state(q0)[0])
    hold = Sinusoid(amplitude=[0.0, 0.0], omega=1.0, offset=list(x0))
    sim = Simulator(arm, nominal, ImpedanceController(nominal, stiffness=300.0), hold,
                    settings=SimulationSettings(duration=0.05), q0=q0)
    result = sim.run()
    assert result.meta["joint_units"] == ["m", "rad"]
    metrics = compute_metrics(result)
    assert metrics["effort_units_per_joint"] == ["N", "N m"]
    labels = {c.key: c.label for c in metric_columns(RUN_TABLE_METRICS, [metrics])}
    assert labels["torque_peak_nm"] == "peak applied |tau| [N m or N]"
    assert labels["torque_commanded_peak_nm"] == "peak commanded |tau| [N m or N]"
    assert labels["torque_total_variation_nm_per_s"] == "TV(tau) [N m/s or N/s]"
    revolute = {c.key: c.label for c in metric_columns(
        RUN_TABLE_METRICS, [{"effort_units_per_joint": ["N m", "N m"]}])}
    assert revolute["torque_peak_nm"] == "peak applied |tau| [N m]"

    def heading(text):
        return text

    fig = torque({"rail": result}, heading)
    assert [ax.get_ylabel() for ax in fig.axes[:2]] == ["force [N]", "torque [N m]"]
    plt.close(fig)
    fig = joint_angles({"rail": result}, heading)
    assert [ax.get_ylabel() for ax in fig.axes[:2]] == ["position [m]", "angle [rad]"]
    plt.close(fig)

    n = 50
    saturated = np.zeros((n, 2), bool)
    saturated[:, 0] = True
    signals = {"t": np.linspace(0.0, 0.049, n), "v": np.zeros((n, 2)),
               "tau_commanded": np.tile([250.0, 300.0], (n, 1)),
               "tau_applied": np.tile([200.0, 80.0], (n, 1)), "saturated": saturated,
               "q": np.zeros((n, 2))}
    why, _ = degradation(SimulationSettings(), arm, signals)
    assert "most on joint 0 (rail, 100.0 %, peak commanded 250 N)" in why


CLASH_ARM = """<robot name="clash"><link name="world"/>
  <link name="upper"><inertial><origin xyz="0.25 0 0"/><mass value="1.0"/><inertia ixx="0.001"
    iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="gripper"><inertial><origin xyz="0.05 0 0"/><mass value="0.2"/><inertia
    ixx="0.0001" iyy="0.0001" izz="0.0001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="tool"/>
  <link name="carriage"><inertial><mass value="2.0"/><inertia ixx="0.01" iyy="0.01"
    izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="rail" type="prismatic"><parent link="world"/><child link="carriage"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="200" velocity="0.5"/></joint>
  <joint name="shoulder" type="revolute"><parent link="carriage"/><child link="upper"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="80" velocity="3"/></joint>
  <joint name="gripper" type="revolute"><parent link="upper"/><child link="gripper"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="5"
    velocity="3"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="gripper"/><child link="tool"/>
    <origin xyz="0.1 0 0"/></joint></robot>"""


def test_a_locked_joint_named_like_a_link_is_locked():
    """A joint and a link of the same name (the so100's ``gripper``): locking the joint works
    (Pinocchio's reduced model looked it up among all frames and failed: an internal error),
    and the link keeps its name."""
    import pinocchio as pin

    arm = RobotModel.from_urdf_string(CLASH_ARM, "tool", ("x", "y"), [0.0, 0.0, -9.81],
                                      locked_joints={"gripper": 0.4})
    assert arm.joint_names == ["rail", "shoulder"]
    assert any(f.name == "gripper" and f.type == pin.FrameType.BODY for f in arm.model.frames)
    p = arm.frame_position(np.array([0.0, 0.0]))  # the tool at the locked gripper's angle
    np.testing.assert_allclose(p[:2], [0.5 + 0.1 * np.cos(0.4), 0.1 * np.sin(0.4)], atol=1e-12)


def test_a_mimic_tag_on_a_fixed_joint_is_ignored():
    """A ``<mimic>`` on a fixed joint (example-robot-data's talos_arm has them) makes it no
    follower: the arm loads (it was refused, naming a locked joint the user never wrote)."""
    xml = CLASH_ARM.replace(
        '<joint name="tool_joint" type="fixed"><parent link="gripper"/><child link="tool"/>',
        '<joint name="tool_joint" type="fixed"><parent link="gripper"/><child link="tool"/>'
        '<mimic joint="gripper" multiplier="1.0"/>')
    assert "<mimic" in xml
    arm = RobotModel.from_urdf_string(xml, "tool", ("x", "y"), [0.0, 0.0, -9.81])
    assert arm.joint_names == ["rail", "shoulder", "gripper"]
    assert arm.mimic_positions(np.zeros(3)) == {}


def test_a_floating_example_robot_is_refused_with_its_urdf_path():
    """example-robot-data's so100 loader adds a floating base to an arm's URDF: refused, with
    the URDF's path to load it fixed to the world, which works."""
    from pathlib import Path

    with pytest.raises(RobotLoadError, match="has a floating base") as info:
        RobotModel.from_example_robot_data("so100")
    path = Path(str(info.value).rsplit("robot.urdf: ", 1)[1])
    assert path.name == "so100.urdf" and path.is_file() and ".." not in path.parts
    arm = RobotModel.from_urdf(path, "jaw", locked_joints={"gripper": 0.0})
    assert arm.nv == 5


def test_a_point_mass_link_takes_a_random_nominal_perturbation():
    """A link with zero rotational inertia (a point mass, a thin rod: the URDF checks accept
    it) is perturbed like any other (the nominal model refused it: baxter, finger_edu)."""
    from vicontrol.robot.uncertainty import perturb_inertials, random_perturbation

    xml = CLASH_ARM.replace('<mass value="0.2"/><inertia\n    ixx="0.0001" iyy="0.0001" '
                            'izz="0.0001"', '<mass value="0.2"/><inertia\n    ixx="0" iyy="0" '
                            'izz="0"')
    assert 'ixx="0" iyy="0" izz="0"' in xml
    arm = RobotModel.from_urdf_string(xml, "tool", ("x", "y"), [0.0, 0.0, -9.81])
    perturbation = random_perturbation(arm, seed=3)
    assert "gripper" in perturbation
    nominal = perturb_inertials(arm, perturbation)
    link = nominal.model.inertias[nominal.model.getJointId("gripper")]
    assert link.mass == pytest.approx(0.2 * perturbation["gripper"].mass_scale, rel=1e-12)


def test_meshes_of_a_package_deep_above_the_urdf_are_found():
    """example-robot-data's so100.urdf, loaded by path, names its meshes
    ``package://example-robot-data/robots/...``: the package is four folders above the file,
    and is found (each of its 14 meshes was a missing-mesh warning)."""
    from pathlib import Path

    with pytest.raises(RobotLoadError, match="has a floating base") as info:
        RobotModel.from_example_robot_data("so100")
    path = Path(str(info.value).rsplit("robot.urdf: ", 1)[1])
    assert "package://example-robot-data/" in path.read_text(encoding="utf-8")
    arm = RobotModel.from_urdf(path, "jaw", locked_joints={"gripper": 0.0})
    assert arm.warnings == []
