"""Robot model layer: closed forms of the paper's arm, Jacobians, task-space dynamics, errors."""

from pathlib import Path

import numpy as np
import pytest

import vicontrol as vc
from vicontrol.exceptions import InverseKinematicsError
from vicontrol.robot import paper as P
from vicontrol.robot.loading import ROBOT_NAME, URDF_FILE, resolve_robot_source
from vicontrol.robot.uncertainty import LinkPerturbation, link_inertials

from .conftest import random_states

I_ROT = 1e-6  # rotational inertia of each link of robots/two_link_paper.urdf [kg m^2]


@pytest.mark.parametrize("nominal", [False, True])
def test_two_link_matches_closed_forms(paper_true, paper_nominal, nominal):
    robot = paper_nominal if nominal else paper_true
    par = P.NOMINAL_PARAMS if nominal else P.TRUE_PARAMS
    for q, v in random_states(robot, 50, seed=1):
        M = robot.mass_matrix(q)
        np.testing.assert_allclose(M, P.mass_matrix(q, **par, i1=I_ROT, i2=I_ROT), atol=1e-8)
        np.testing.assert_allclose(robot.gravity_vector(q), P.gravity_vector(q, **par), atol=1e-8)
        np.testing.assert_allclose(robot.coriolis_vector(q, v), P.coriolis_vector(q, v, **par),
                                   atol=1e-8)
        # the Coriolis matrix gives the same vector, and Mdot - 2C is skew-symmetric
        C = robot.coriolis_matrix(q, v)
        np.testing.assert_allclose(C @ v, P.coriolis_vector(q, v, **par), atol=1e-8)
        h = 1e-6
        Mdot = (robot.mass_matrix(q + h * v) - robot.mass_matrix(q - h * v)) / (2 * h)
        S = Mdot - 2 * C
        np.testing.assert_allclose(S, -S.T, atol=1e-6)


def test_paper_closed_form_with_printed_lengths(paper_true):
    """With r = l the general closed form is the paper's corrected Eq. (50)."""
    q = np.array([0.4, -1.1])
    m1 = m2 = l1 = l2 = 1.0
    c2 = np.cos(q[1])
    m11 = (m1 + m2) * l1**2 + m2 * l2**2 + 2 * m2 * l1 * l2 * c2
    np.testing.assert_allclose(paper_true.mass_matrix(q)[0, 0], m11 + 2 * I_ROT, atol=1e-12)


def test_true_model_never_modified(paper_true):
    before = link_inertials(paper_true)
    M_before = paper_true.mass_matrix(np.array([0.2, 0.3]))
    nominal = vc.perturb_inertials(paper_true, {"link1": {"mass_scale": 0.5}})
    after = link_inertials(paper_true)
    assert before["link1"]["mass"] == after["link1"]["mass"] == 1.0
    np.testing.assert_array_equal(M_before, paper_true.mass_matrix(np.array([0.2, 0.3])))
    assert link_inertials(nominal)["link1"]["mass"] == pytest.approx(0.5)
    assert nominal.total_mass() == pytest.approx(1.5)


def _fd_checks(robot, seed, n=10):
    h = 1e-6
    for q, v in random_states(robot, n, seed=seed, vel_scale=1.0):
        state = robot.compute(q, v)
        # J against central differences of the task position: error O(h^2)
        J_fd = np.column_stack([
            (robot.task_position(q + h * e) - robot.task_position(q - h * e)) / (2 * h)
            for e in np.eye(robot.nv)
        ])
        np.testing.assert_allclose(state.J, J_fd, atol=1e-7)
        # Jdot v against the second derivative of X(q + t v) at t = 0
        t = 1e-4
        x_p, x_0, x_m = (robot.task_position(q + s * v) for s in (t, 0.0, -t))
        acc_fd = (x_p - 2 * x_0 + x_m) / t**2
        np.testing.assert_allclose(state.Jdot_v, acc_fd, atol=1e-5)
        # Jdot against differences of J along v
        Jdot_fd = (robot.task_jacobian(q + h * v) - robot.task_jacobian(q - h * v)) / (2 * h)
        np.testing.assert_allclose(state.Jdot, Jdot_fd, atol=1e-6)
        np.testing.assert_allclose(state.X, robot.task_position(q), atol=1e-12)


def _continuous_arm():
    return vc.RobotModel.from_urdf(Path(__file__).parent / "fixtures" /
                                   "continuous_shoulder_arm.urdf", "tool", ("x", "y"))


def _rail_arm():
    from .test_joints import RAIL_ARM

    return vc.RobotModel.from_urdf_string(RAIL_ARM, "tool", ("x", "y"), [0.0, 0.0, -9.81])


@pytest.mark.parametrize("arm", ["paper_true", "panda", "ur5", "continuous", "rail"])
def test_the_state_reads_the_jacobians_the_coriolis_pass_leaves(arm, request):
    """compute_unchecked reads J and Jdot from what computeCoriolisMatrix leaves in the data
    (no computeJointJacobiansTimeVariation of its own): to the bit what that call gives, and
    M, Minv, C, G what their own calls give, on arms with revolute, continuous and prismatic
    joints. A Pinocchio that stops leaving them fails here."""
    import pinocchio as pin

    robot = {"continuous": _continuous_arm, "rail": _rail_arm}.get(
        arm, lambda: request.getfixturevalue(arm))()
    model, data, fid = robot.model, robot.model.createData(), robot.frame_id
    for angles, v in random_states(robot, 20, seed=11, vel_scale=1.5):
        q = robot.configuration(angles)
        state = robot.compute(q, v)
        pin.computeJointJacobiansTimeVariation(model, data, q, v)
        pin.updateFramePlacement(model, data, fid)
        J6 = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        Jd6 = pin.getFrameJacobianTimeVariation(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_array_equal(state.J, J6[robot.rows])
        np.testing.assert_array_equal(state.Jdot, Jd6[robot.rows])
        lower = np.tril_indices(robot.nv, -1)
        M = pin.crba(model, data, q)
        M[lower] = M.T[lower]
        np.testing.assert_array_equal(state.M, M)
        Minv = pin.computeMinverse(model, data, q)
        Minv[lower] = Minv.T[lower]
        np.testing.assert_array_equal(state.Minv, Minv)
        np.testing.assert_array_equal(state.C, pin.computeCoriolisMatrix(model, data, q, v))
        np.testing.assert_array_equal(state.G, pin.computeGeneralizedGravity(model, data, q))


def test_jacobians_two_link(paper_true):
    _fd_checks(paper_true, seed=2)


def test_jacobians_panda(panda):
    _fd_checks(panda, seed=3)


def test_jacobians_ur5(ur5):
    _fd_checks(ur5, seed=4)


def test_task_inertia_square(paper_true):
    for q, v in random_states(paper_true, 20, seed=5):
        s = paper_true.compute(q, v)
        if abs(np.linalg.det(s.J)) < 0.1:
            continue
        td = paper_true.task_dynamics(s)
        Jinv = np.linalg.inv(s.J)
        np.testing.assert_allclose(td.M_x, Jinv.T @ s.M @ Jinv, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(td.G_x, Jinv.T @ s.G, atol=1e-9)
        C_x = Jinv.T @ (s.C - s.M @ Jinv @ s.Jdot) @ Jinv
        np.testing.assert_allclose(td.C_x, C_x, atol=1e-8)
        assert td.damping == 0.0
        assert td.manipulability == pytest.approx(abs(np.linalg.det(s.J)))


def test_task_dynamics_reproduce_plant(paper_true):
    """M_x Xdd + C_x Xd + G_x = F for the free arm driven by tau = J^T F (Eq. 13)."""
    q, v = np.array([0.3, 1.2]), np.array([0.4, -0.7])
    F = np.array([3.0, -2.0])
    s = paper_true.compute(q, v)
    td = paper_true.task_dynamics(s)
    qdd = paper_true.forward_dynamics(q, v, s.J.T @ F)
    Xdd = s.J @ qdd + s.Jdot_v
    np.testing.assert_allclose(td.M_x @ Xdd + td.C_x @ s.Xdot + td.G_x, F, atol=1e-8)


def test_task_inertia_panda_spd_and_virtual_work(panda):
    rng = np.random.default_rng(6)
    for q, v in random_states(panda, 10, seed=6):
        s = panda.compute(q, v)
        td = panda.task_dynamics(s)
        assert td.M_x.shape == (3, 3)
        np.testing.assert_allclose(td.M_x, td.M_x.T, atol=1e-12)
        assert np.linalg.eigvalsh(td.M_x)[0] > 0
        F = rng.normal(size=3)
        tau = s.J.T @ F
        dq = rng.normal(size=panda.nv)
        # virtual work: F . (J dq) == tau . dq
        assert F @ (s.J @ dq) == pytest.approx(tau @ dq, rel=1e-12, abs=1e-12)
        # J_bar is a generalised inverse of J
        np.testing.assert_allclose(s.J @ td.J_bar, np.eye(3), atol=1e-8)


def test_damped_inverse_at_singularity(paper_true):
    q = np.array([0.3, 0.0])  # straight arm: J is singular
    s = paper_true.compute(q, np.zeros(2))
    td = paper_true.task_dynamics(s)
    assert td.manipulability < 1e-6
    assert td.damping > 0.0
    assert np.all(np.isfinite(td.M_x))


def test_limits_from_urdf(paper_true, panda):
    np.testing.assert_allclose(paper_true.limits.effort, [200, 200])
    np.testing.assert_allclose(paper_true.limits.upper, [6.2832, 6.2832])
    # 7 arm joints and panda_finger_joint1; panda_finger_joint2 mimics it (not a joint of its own)
    assert panda.nv == 8 and np.all(panda.limits.effort > 0)
    assert panda.mimic_joints["panda_finger_joint2"].leader == "panda_finger_joint1"


def test_perturbed_mimic_arm_keeps_the_rule(panda):
    nominal = vc.perturb_inertials(panda, {"panda_link3": {"mass_scale": 1.2}})
    assert nominal.nv == panda.nv and nominal.mimic_joints == panda.mimic_joints
    np.testing.assert_array_equal(nominal.frame_position(panda.q0), panda.frame_position(panda.q0))
    assert not np.allclose(nominal.mass_matrix(panda.q0), panda.mass_matrix(panda.q0))


def test_locked_fingers_panda():
    robot = vc.RobotModel.from_example_robot_data(
        "panda", "panda_hand_tcp",
        locked_joints={"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0})
    assert robot.nv == 7
    nominal = vc.perturb_inertials(robot, {"panda_link3": {"mass_scale": 1.2}})
    assert nominal.nv == 7
    q = robot.q0
    assert not np.allclose(nominal.mass_matrix(q), robot.mass_matrix(q))


def test_inverse_kinematics(paper_true):
    target = np.array([0.8, 1.6 * np.sin(np.pi / 3)])
    q = paper_true.inverse_kinematics(target, q_init=np.array([0.5, 0.5]))
    np.testing.assert_allclose(paper_true.task_position(q), target, atol=1e-9)
    with pytest.raises(InverseKinematicsError, match="out of reach") as err:
        paper_true.inverse_kinematics(np.array([3.0, 0.0]))
    e = err.value
    assert isinstance(e, vc.VicontrolError) and isinstance(e, ValueError)  # old callers
    assert e.target == [3.0, 0.0] and e.residual > 0.1 and e.key_path == "q"
    assert "X = [3.0, 0.0]" in str(e) and f"residual {e.residual:.3g} m" in str(e)
    assert paper_true.source in str(e) and "workspace" in str(e)


def test_check_state_names_the_argument_the_sizes_and_the_joints(paper_true):
    from vicontrol.exceptions import ParameterError

    q, v = paper_true.check_state([0.1, 0.2])
    assert q.dtype == float and v.tolist() == [0.0, 0.0]
    joints = ", ".join(paper_true.joint_names)
    with pytest.raises(ParameterError) as err:
        paper_true.check_state([0.1, 0.2, 0.3])
    e = err.value
    assert isinstance(e, ValueError)  # old callers catch ValueError
    assert e.name == "q" and e.value == [0.1, 0.2, 0.3]
    assert str(e) == (f"q = [0.1, 0.2, 0.3] is invalid: expected 2 entries, one per joint "
                      f"({joints}); got 3 entries")
    with pytest.raises(ParameterError, match=r"^v = \[\[0.0, 0.0\]\] is invalid: expected 2 "
                       r"entries, one per joint \(.*\); got an array of shape \(1, 2\)$"):
        paper_true.check_state([0.1, 0.2], [[0.0, 0.0]])
    with pytest.raises(ParameterError, match="got 1 entry$"):
        paper_true.check_state([0.1, 0.2], [0.0])


def test_task_frame_and_axes_errors(paper_true):
    from vicontrol.exceptions import FrameNotFound, RobotLoadError

    model = paper_true.model
    with pytest.raises(FrameNotFound, match="task frame"):
        vc.RobotModel(model, "no_such_frame", ("x", "y"))
    for axes, text in [((), "empty"), (("w",), "unknown task axis"), (("rxx",), "did you mean"),
                       (("x", "x"), "repeated"), (("x", "y", "z"), "3 task axes for 2 joints")]:
        with pytest.raises(RobotLoadError, match=text):
            vc.RobotModel(model, paper_true.task_frame, axes)


def test_old_import_paths_of_the_robot_model():
    import vicontrol.robot as robot
    from vicontrol.robot import joint_limits, model, state, task_frame

    assert model.JointLimits is joint_limits.JointLimits is robot.JointLimits
    assert model.RobotState is state.RobotState is robot.RobotState
    assert model.TRANSLATION_AXES is task_frame.TRANSLATION_AXES
    assert model.ROTATION_AXES is task_frame.ROTATION_AXES
    for name in model.__all__:
        assert hasattr(model, name), name


def test_random_perturbation_seeded(paper_true):
    a = vc.random_perturbation(paper_true, seed=7)
    b = vc.random_perturbation(paper_true, seed=7)
    c = vc.random_perturbation(paper_true, seed=8)
    assert a == b and a != c
    m = vc.perturb_inertials(paper_true, a)
    for name, p in a.items():
        assert 0.8 <= p.mass_scale <= 1.2
        assert link_inertials(m)[name]["mass"] == pytest.approx(p.mass_scale)


# ----------------------------------------------------------------------------- bad input
def test_missing_urdf(tmp_path):
    with pytest.raises(vc.RobotLoadError, match="not found"):
        vc.RobotModel.from_urdf(tmp_path / "nope.urdf", "ee")


def test_malformed_urdf(tmp_path):
    p = tmp_path / "bad.urdf"
    p.write_text('<robot name="x">\n  <link name="a">\n</robot>\n')
    with pytest.raises(vc.RobotLoadError, match=r"line 3"):
        vc.RobotModel.from_urdf(p, "a")


def test_frame_not_found_lists_frames():
    with pytest.raises(vc.FrameNotFound) as err:
        vc.RobotModel.from_urdf(P.TWO_LINK_URDF, "tool", ("x", "y"))
    msg = str(err.value)
    assert "'tool'" in msg and "ee" in msg and "link2" in msg


def test_unknown_example_robot():
    with pytest.raises(vc.RobotLoadError) as err:
        vc.RobotModel.from_example_robot_data("pandaa")
    msg = str(err.value)
    assert "did you mean 'panda'" in msg and "ur5" in msg


def test_bad_task_axis():
    with pytest.raises(vc.RobotLoadError, match="allowed: x, y, z"):
        vc.RobotModel.from_urdf(P.TWO_LINK_URDF, "ee", ("x", "w"))


@pytest.mark.parametrize("pert, match", [
    ({"link1": {"mass": -0.1}}, "positive mass"),
    ({"link1": {"mass_scale": 0.0}}, "positive mass"),
    ({"link2": {"inertia_scale": -1.0}}, "positive factor"),
    ({"link9": {"mass": 1.0}}, "link 'link9' is not in the model"),
])
def test_invalid_perturbation(paper_true, pert, match):
    with pytest.raises(vc.VicontrolError, match=match):
        vc.perturb_inertials(paper_true, pert)


def test_perturbation_unknown_field():
    with pytest.raises(vc.ParameterError, match="one of the keys"):
        LinkPerturbation.from_dict({"masss": 1.0})


# ----------------------------------------------------------------------------- module layout
@pytest.mark.parametrize("text, kind", [
    ("panda", ROBOT_NAME), ("ur5", ROBOT_NAME), ("arm.urdf", URDF_FILE),
    ("robots/arm.xml", URDF_FILE), ("/abs/arm", URDF_FILE), (P.TWO_LINK_URDF, URDF_FILE),
])
def test_resolve_robot_source(text, kind):
    assert resolve_robot_source(text) == (kind, str(text))


def test_load_tells_paths_from_names(paper_true):
    with pytest.raises(vc.RobotLoadError, match="task_frame is required for a URDF file"):
        vc.RobotModel.load(P.TWO_LINK_URDF)
    robot = vc.RobotModel.load(P.TWO_LINK_URDF, "ee", ("x", "y"), paper_true.gravity)
    np.testing.assert_array_equal(robot.mass_matrix(robot.q0), paper_true.mass_matrix(robot.q0))
    assert vc.RobotModel.load("ur5").source == "example-robot-data:ur5"


def test_old_import_paths_still_work():
    from vicontrol.robot import loading, model, task_dynamics

    for name in ("TaskDynamics", "DEFAULT_MAX_DAMPING", "DEFAULT_SINGULAR_THRESHOLD"):
        assert getattr(model, name) is getattr(task_dynamics, name)
    for name in ("parse_urdf_xml", "example_robot_names"):
        assert getattr(model, name) is getattr(loading, name)
    assert vc.robot.TaskDynamics is task_dynamics.TaskDynamics


def test_task_space_dynamics_from_the_joint_terms(panda):
    from vicontrol.robot.task_dynamics import manipulability, task_space_dynamics

    s = panda.compute(panda.q0, np.linspace(-0.5, 0.5, panda.nv))
    td = task_space_dynamics(s.J, s.Minv, s.C, s.G, s.Jdot)
    for a, b in zip(td, panda.task_dynamics(s), strict=True):
        np.testing.assert_array_equal(a, b)
    assert manipulability(s.J) == pytest.approx(np.sqrt(np.linalg.det(s.J @ s.J.T)))


@pytest.mark.parametrize("name", ["panda", "ur5", "ur10", "z1", "kinova", "xarm7", "talos_arm"])
def test_example_robot_files_without_meshes_equal_the_loaders(name):
    """The URDF text, package folders, reference posture and last frame read from the loader's
    class attributes (no meshes loaded) are those of example-robot-data's own loader."""
    from example_robot_data.robots_loader import ROBOTS

    from vicontrol.robot import example_robots

    if name not in ROBOTS:
        pytest.fail(f"example-robot-data 5.0 has no {name!r}: {sorted(ROBOTS)}")
    loader = ROBOTS[name]()
    files = example_robots._without_meshes(ROBOTS[name])
    assert files == example_robots._with_loader(ROBOTS[name])._replace(q0=files.q0)
    assert files.urdf_xml == Path(loader.df_path).read_text(encoding="utf-8")
    np.testing.assert_array_equal(files.q0, loader.robot.q0)
    assert files.last_frame == loader.robot.model.frames[len(loader.robot.model.frames) - 1].name
    # handed out as copies: a caller editing q0 does not change the next robot
    first = example_robots.example_robot_files(name)
    first.q0[:] = 99.0
    np.testing.assert_array_equal(example_robots.example_robot_files(name).q0, loader.robot.q0)


def test_a_loader_with_its_own_init_runs_as_it_is():
    """A loader that overrides ``__init__`` (PandaLoaderCollision edits its geometry) is not
    read from its attributes: the loader itself runs."""
    from example_robot_data.robots_loader import ROBOTS
    from example_robot_data.utils import RobotLoader

    from vicontrol.robot import example_robots

    own = sorted(n for n, cls in ROBOTS.items()
                 if cls.__init__ is not RobotLoader.__init__ and not cls.free_flyer)
    assert own, "no fixed-base loader with its own __init__ in this example-robot-data"
    calls = []
    cls = ROBOTS[own[0]]
    original = cls.__init__

    def counted(self, *args, **kwargs):
        calls.append(1)
        original(self, *args, **kwargs)

    example_robots._files.cache_clear()
    try:
        cls.__init__ = counted
        example_robots.example_robot_files(own[0])
    finally:
        cls.__init__ = original
        example_robots._files.cache_clear()
    assert calls == [1]


#: example-robot-data's bravo7_gripper: its two finger joints move links without <inertial>.
BRAVO_FINGERS = {"bravo_finger1_joint": 0.0, "bravo_finger2_joint": 0.0}


def test_bravo7_gripper_loads_only_with_its_massless_fingers_locked():
    """docs/your-arm.md and docs/reliability.md (cases 27 and 31): the gripper's finger
    joints move no mass, so the arm is refused naming the first of them; with the fingers
    locked it loads, and gravity at its reference posture needs 9.67 N m on joint2, above
    that joint's 9 N m effort limit (the build warning of case 31)."""
    from vicontrol.exceptions import RobotLoadError
    from vicontrol.robot.model import RobotModel

    with pytest.raises(RobotLoadError, match="joint 'bravo_finger1_joint' .*moves no mass"):
        RobotModel.load("bravo7_gripper")
    arm = RobotModel.load("bravo7_gripper", locked_joints=BRAVO_FINGERS)
    assert arm.nv == 6 and "bravo_finger1_joint" not in arm.joint_names
    gravity = np.abs(arm.gravity_vector(arm.q0))
    j = arm.joint_names.index("joint2")
    assert arm.limits.effort[j] == 9.0 and gravity[j] == pytest.approx(9.667, abs=1e-3)
    assert gravity[j] > arm.limits.effort[j]


@pytest.mark.parametrize("name", ["panda", "ur3", "ur5", "ur10", "z1", "kinova", "xarm7",
                                  "baxter"])
def test_example_robots_pass_the_mass_checks(name):
    """docs/reliability.md case 27: the example-robot-data arms it names load as before the
    mass checks, without a warning, and their joint-space inertia at the reference posture is
    positive definite."""
    from vicontrol.robot.model import RobotModel

    arm = RobotModel.load(name)
    assert arm.warnings == []
    assert float(np.linalg.eigvalsh(arm.mass_matrix(arm.q0))[0]) > 0.0
