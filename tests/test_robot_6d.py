"""6-D task kinematics and dynamics: rotation axes, log3 orientation error, M_x, C_x, G_x."""

import numpy as np
import pinocchio as pin
import pytest

from vicontrol.robot import RobotModel
from vicontrol.robot.task_dynamics import damped_inverse
from vicontrol.robot.task_frame import orientation_error, rotation_task_position

ALL_AXES = ("x", "y", "z", "rx", "ry", "rz")
PANDA_FINGERS = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}


def _arm(name: str, axes=ALL_AXES) -> RobotModel:
    if name == "panda":
        return RobotModel.from_example_robot_data("panda", "panda_hand_tcp", axes,
                                                  locked_joints=PANDA_FINGERS)
    return RobotModel.from_example_robot_data(name, task_axes=axes)


@pytest.fixture(scope="module", params=["panda", "ur5"])
def arm6(request):
    return _arm(request.param)


def _random_q(arm: RobotModel, rng) -> np.ndarray:
    return arm.integrate(arm.q0, 0.6 * rng.standard_normal(arm.nv))


def test_pure_rotation_about_each_axis_gives_that_error():
    rng = np.random.default_rng(0)
    R = pin.exp3(rng.standard_normal(3))
    for i in range(3):
        for angle in (0.3, -1.2, 2.9):
            axis = np.zeros(3)
            axis[i] = angle
            R_target = pin.exp3(axis) @ R  # the target turned by +angle about world axis i
            np.testing.assert_allclose(orientation_error(R_target, R), axis, atol=1e-12)
            np.testing.assert_allclose(rotation_task_position(R_target, R), axis, atol=1e-12)
            np.testing.assert_allclose(orientation_error(R, R_target), -axis, atol=1e-12)


def test_task_position_of_rotation_axes_is_log3_from_the_reference(arm6):
    q = _random_q(arm6, np.random.default_rng(1))
    R = arm6.frame_rotation(q)
    X = arm6.task_position(q)
    np.testing.assert_allclose(X[:3], arm6.frame_position(q), atol=0)
    np.testing.assert_allclose(X[3:], pin.log3(R @ arm6.orientation_reference.T), atol=1e-14)
    np.testing.assert_allclose(X[3:], -arm6.orientation_error(arm6.orientation_reference, R),
                               atol=1e-12)
    np.testing.assert_allclose(arm6.task_position(arm6.q0)[3:], 0.0, atol=1e-12)
    st = arm6.compute(q, np.zeros(arm6.nv))
    np.testing.assert_allclose(st.X, X, atol=1e-14)


def test_task_jacobian_against_finite_differences(arm6):
    """As pink and mink test their tasks: d/de X(q + e dq) against J dq (the rotation rows
    through Jlog3 away from the reference, exactly J at it)."""
    rng = np.random.default_rng(2)
    eps = 1e-6
    for _ in range(5):
        q = _random_q(arm6, rng)
        dq = rng.standard_normal(arm6.nv)
        J = arm6.task_jacobian(q)
        fd = (arm6.task_position(arm6.integrate(q, eps * dq))
              - arm6.task_position(arm6.integrate(q, -eps * dq))) / (2 * eps)
        np.testing.assert_allclose(fd[:3], J[:3] @ dq, rtol=1e-6, atol=1e-7)
        A = arm6.frame_rotation(q) @ arm6.orientation_reference.T
        np.testing.assert_allclose(fd[3:], pin.Jlog3(A) @ A.T @ (J[3:] @ dq), rtol=1e-6,
                                   atol=1e-7)
        # the orientation error to a target at the current orientation moves as -omega
        R_t = arm6.frame_rotation(q)
        e_plus = arm6.orientation_error(R_t, arm6.frame_rotation(arm6.integrate(q, eps * dq)))
        e_minus = arm6.orientation_error(R_t, arm6.frame_rotation(arm6.integrate(q, -eps * dq)))
        np.testing.assert_allclose((e_plus - e_minus) / (2 * eps), -(J[3:] @ dq), rtol=1e-6,
                                   atol=1e-7)


def test_jdot_v_against_finite_differences(arm6):
    rng = np.random.default_rng(3)
    eps = 1e-6
    q = _random_q(arm6, rng)
    v = rng.standard_normal(arm6.nv)
    st = arm6.compute(q, v)
    J_plus = arm6.task_jacobian(arm6.integrate(q, eps * v))
    J_minus = arm6.task_jacobian(arm6.integrate(q, -eps * v))
    np.testing.assert_allclose(st.Jdot_v, (J_plus - J_minus) @ v / (2 * eps), rtol=1e-5,
                               atol=1e-6)
    np.testing.assert_allclose(st.Jdot_v, arm6.task_jdot_v(q, v), atol=1e-10)


def test_subsets_of_axes_pick_rows_of_the_6d_task():
    full = _arm("ur5")
    q = _random_q(full, np.random.default_rng(4))
    X6, J6 = full.task_position(q), full.task_jacobian(q)
    for axes in (("x", "y", "z"), ("x", "z"), ("rz",), ("z", "rx", "ry"), ("ry", "x")):
        arm = _arm("ur5", axes)
        rows = [ALL_AXES.index(a) for a in axes]
        np.testing.assert_array_equal(arm.task_jacobian(q), J6[rows])
        np.testing.assert_allclose(arm.task_position(q), X6[rows], atol=0)
        st = arm.compute(q, np.ones(arm.nv))
        assert st.X.shape == st.Xdot.shape == st.Jdot_v.shape == (len(axes),)


def test_task_inertia_6d_away_from_singularities(arm6):
    rng = np.random.default_rng(5)
    for _ in range(5):
        q = _random_q(arm6, rng)
        st = arm6.compute(q, rng.standard_normal(arm6.nv))
        td = arm6.task_dynamics(st)
        if td.damping > 0.0:
            continue
        expected = np.linalg.inv(st.J @ np.linalg.solve(st.M, st.J.T))
        np.testing.assert_allclose(td.M_x, expected, rtol=1e-8, atol=1e-10)
        np.testing.assert_allclose(td.G_x, td.J_bar.T @ st.G, atol=1e-10)
        if arm6.nv == 6:  # square J: the closed forms
            Jinv = np.linalg.inv(st.J)
            np.testing.assert_allclose(td.M_x, Jinv.T @ st.M @ Jinv, rtol=1e-8, atol=1e-9)
            np.testing.assert_allclose(td.C_x, Jinv.T @ (st.C - st.M @ Jinv @ st.Jdot) @ Jinv,
                                       rtol=1e-7, atol=1e-8)
            np.testing.assert_allclose(td.G_x, Jinv.T @ st.G, rtol=1e-8, atol=1e-9)


def test_damped_inverse_bounded_at_a_6d_singularity():
    arm = _arm("ur5")
    q = arm.q0.copy()
    q[4] = 0.0  # wrist singularity: joints 4 and 6 aligned
    st = arm.compute(q, np.zeros(arm.nv))
    assert np.linalg.matrix_rank(st.J, tol=1e-9) < 6
    td = arm.task_dynamics(st, singular_threshold=1e-3, max_damping=1e-2)
    assert td.damping > 0.0 and np.all(np.isfinite(td.M_x))
    assert np.linalg.norm(td.M_x, 2) <= 1.0 / td.damping + 1e-9
    A = st.J @ st.Minv @ st.J.T
    w, V = np.linalg.eigh(0.5 * (A + A.T))
    for s in (1e-2, 1e-3, 5e-4, 1e-4, 0.0):  # approaching the singularity along one direction
        w[0] = s
        M_x, d = damped_inverse(V @ np.diag(w) @ V.T, 1e-3, 1e-2)
        assert d == pytest.approx(1e-2 * max(1 - s / 1e-3, 0.0) ** 2)
        np.testing.assert_allclose(np.linalg.norm(M_x, 2), 1.0 / (w.min() + d), rtol=1e-6)
        # min over s of s + d(s) is 0.975e-3 for these settings: never above 1/0.975e-3
        assert np.linalg.norm(M_x, 2) <= 1.0 / 0.975e-3 * (1 + 1e-6)


def test_inverse_kinematics_with_rotation_axes_holds_the_reference():
    arm = _arm("ur5")
    q_goal = _random_q(arm, np.random.default_rng(6))
    arm.set_orientation_reference(arm.frame_rotation(q_goal))
    X = np.concatenate([arm.frame_position(q_goal), np.zeros(3)])
    q = arm.inverse_kinematics(X, arm.integrate(q_goal, np.full(arm.nv, 0.05)))
    np.testing.assert_allclose(arm.frame_position(q), X[:3], atol=1e-9)
    assert np.linalg.norm(arm.orientation_error(arm.frame_rotation(q_goal),
                                                arm.frame_rotation(q))) < 1e-9


def test_orientation_reference_must_be_a_rotation():
    from vicontrol.exceptions import RobotLoadError

    arm = _arm("ur5", ("x", "rz"))
    with pytest.raises(RobotLoadError, match="3x3 rotation matrix"):
        arm.set_orientation_reference(2 * np.eye(3))
