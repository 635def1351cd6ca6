"""Inverse kinematics of the task position: damped Gauss-Newton on ``X = L(q)``.

The solver works on two callables, the task position ``X(q)`` [m] and its Jacobian ``J(q)``
[m/rad], so it knows nothing of the robot model beyond them;
:meth:`~vicontrol.robot.model.RobotModel.inverse_kinematics` calls it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin

from vicontrol.exceptions import InverseKinematicsError

__all__ = ["solve_task_position", "wrap_revolute_angles"]


def solve_task_position(
    task_position: Callable[[np.ndarray], np.ndarray],
    task_jacobian: Callable[[np.ndarray], np.ndarray],
    X_target,
    q_init: np.ndarray,
    *,
    tol: float = 1e-10,
    max_iter: int = 200,
    damping: float = 1e-6,
    robot: str = "<model>",
    step: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
) -> np.ndarray:
    """Joint positions ``q`` with ``|X_target - X(q)| < tol``, by damped Gauss-Newton steps
    ``dq = J^T (J J^T + damping I)^-1 (X_target - X(q))`` from ``q_init``.

    Args:
        task_position: ``q -> X`` [m].
        task_jacobian: ``q -> J`` [m/rad].
        X_target: The task target [m].
        q_init: Start of the iteration [rad or m] (not modified).
        tol: Distance to the target that counts as reached [m].
        max_iter: Largest number of steps.
        damping: Damping of the step's least-squares solve [m^2].
        robot: Name of the robot, for the error message.
        step: ``(q, dq) -> q`` moving a configuration by a joint velocity times one second,
            ``pin.integrate`` for an arm with continuous joints; ``None``: ``q + dq``.

    Returns:
        The joint positions found (angles not wrapped) [rad or m].

    Raises:
        InverseKinematicsError: No solution within ``tol`` after ``max_iter`` steps (the target
            is likely out of reach); it names the target and the residual.
    """
    X_target = np.asarray(X_target, dtype=float)
    q = np.asarray(q_init, float).copy()
    for _ in range(max_iter):
        err = X_target - task_position(q)
        if np.linalg.norm(err) < tol:
            return q
        J = task_jacobian(q)
        dq = J.T @ np.linalg.solve(J @ J.T + damping * np.eye(len(err)), err)
        q = q + dq if step is None else step(q, dq)
    residual = np.linalg.norm(X_target - task_position(q))
    raise InverseKinematicsError(X_target.tolist(), residual, robot, max_iter)


def wrap_revolute_angles(model: pin.Model, lower: np.ndarray, upper: np.ndarray,
                         q: np.ndarray) -> np.ndarray:
    """A copy of ``q`` with revolute angles brought into (-pi, pi] where that stays inside the
    limits ``lower <= q <= upper`` [rad] (one limit per velocity coordinate); other coordinates
    are kept (a continuous joint's ``(cos, sin)`` needs no wrapping)."""
    q = q.copy()
    for j in range(1, model.njoints):
        jm = model.joints[j]
        if jm.nq != 1 or ("Revolute" not in jm.shortname()
                          and not jm.shortname().startswith("JointModelR")):
            continue
        i = jm.idx_q
        w = float(np.arctan2(np.sin(q[i]), np.cos(q[i])))
        if lower[jm.idx_v] <= w <= upper[jm.idx_v]:
            q[i] = w
    return q
