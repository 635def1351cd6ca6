"""One state of an arm: the joint vectors ``q, v`` checked, and everything computed at them.

:class:`RobotState` is what :meth:`~vicontrol.robot.model.RobotModel.compute` returns;
:func:`joint_vector` checks that a joint position or velocity has one entry per joint.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from vicontrol.exceptions import ParameterError

__all__ = ["RobotState", "joint_vector"]


class RobotState(NamedTuple):
    """Everything a controller needs at one state ``(q, v)``, computed by one call.

    Attributes:
        q: Joint positions [rad].
        v: Joint velocities [rad/s].
        M: Joint-space inertia matrix, symmetric [kg m^2].
        C: Coriolis matrix with ``C v`` the Coriolis and centrifugal torques [N m s].
        Cv: Coriolis and centrifugal torques ``C(q, v) v`` [N m].
        G: Gravity torques [N m].
        J: Task Jacobian (task rows, ``LOCAL_WORLD_ALIGNED``) [m/rad].
        Jdot: Time derivative of ``J`` [m/(rad s)].
        Jdot_v: ``Jdot v``, the task acceleration at zero joint acceleration [m/s^2].
        X: Task position [m].
        Xdot: Task velocity ``J v`` [m/s].
        Minv: Inverse of ``M`` [1/(kg m^2)].
    """

    q: np.ndarray
    v: np.ndarray
    M: np.ndarray
    C: np.ndarray
    Cv: np.ndarray
    G: np.ndarray
    J: np.ndarray
    Jdot: np.ndarray
    Jdot_v: np.ndarray
    X: np.ndarray
    Xdot: np.ndarray
    Minv: np.ndarray


def joint_vector(name: str, value, joint_names: list[str]) -> np.ndarray:
    """``value`` as a float array with one entry per joint.

    Args:
        name: The argument checked, for the message (``"q"`` or ``"v"``).
        value: Joint positions [rad or m] or velocities [rad/s or m/s], any array-like.
        joint_names: The joints, in order; their number is the size expected.

    Raises:
        ParameterError: ``value`` is not a 1-D array of ``len(joint_names)`` entries (the
            message names the argument, the size found, the size expected and the joints).
    """
    arr = np.asarray(value, dtype=float)
    n = len(joint_names)
    if arr.shape != (n,):
        if arr.ndim == 1:
            found = f"{arr.shape[0]} {'entry' if arr.shape[0] == 1 else 'entries'}"
        else:
            found = f"an array of shape {arr.shape}"
        raise ParameterError(name, arr.tolist(), f"{n} entries, one per joint "
                             f"({', '.join(joint_names)}); got {found}")
    return arr
