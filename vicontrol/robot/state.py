"""One state of an arm: the joint vectors ``q, v`` checked, and everything computed at them.

:class:`RobotState` is what :meth:`~vicontrol.robot.model.RobotModel.compute` returns;
:func:`joint_vector` checks that a joint position or velocity has one entry per joint.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from vicontrol.exceptions import ParameterError
from vicontrol.robot.joints import configuration, is_continuous

__all__ = ["RobotState", "configuration_vector", "joint_vector"]

#: Largest ``|cos^2 + sin^2 - 1|`` accepted for the coordinates of a continuous joint.
UNIT_CIRCLE_TOLERANCE = 1e-6


class RobotState(NamedTuple):
    """Everything a controller needs at one state ``(q, v)``, computed by one call.

    Attributes:
        q: Joint positions [rad], Pinocchio's configuration (size ``nq``: a continuous joint
            has ``(cos, sin)``).
        v: Joint velocities [rad/s].
        M: Joint-space inertia matrix, symmetric [kg m^2].
        C: Coriolis matrix with ``C v`` the Coriolis and centrifugal torques [N m s].
        Cv: Coriolis and centrifugal torques ``C(q, v) v`` [N m].
        G: Gravity torques [N m].
        J: Task Jacobian (task rows, ``LOCAL_WORLD_ALIGNED``) [m/rad].
        Jdot: Time derivative of ``J`` [m/(rad s)].
        Jdot_v: ``Jdot v``, the task acceleration at zero joint acceleration [m/s^2].
        X: Task position [m] (translation axes) and orientation error [rad] (rotation axes,
            zero without a target: see :meth:`~vicontrol.robot.model.RobotModel.compute`).
        Xdot: Task velocity ``J v`` [m/s, rad/s].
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


def configuration_vector(model: pin.Model, value, joint_names: list[str]) -> np.ndarray:
    """``value`` as Pinocchio's configuration of ``model`` (size ``nq``).

    An arm with continuous joints (``nq != nv``) accepts either its configuration (``nq``
    entries, ``(cos, sin)`` per continuous joint) or one angle per joint (``nv`` entries,
    turned into the configuration by :func:`~vicontrol.robot.joints.configuration`). Other arms
    take one entry per joint, as :func:`joint_vector` checks.

    Raises:
        ParameterError: Neither size, or a continuous joint's ``(cos, sin)`` off the unit circle
            (the message names the joint).
    """
    if model.nq == model.nv:
        return joint_vector("q", value, joint_names)
    arr = np.asarray(value, dtype=float)
    if arr.shape == (model.nv,):
        return configuration(model, arr)
    if arr.shape != (model.nq,):
        raise ParameterError("q", arr.tolist(), f"{model.nq} configuration entries (cos, sin "
                             f"per continuous joint) or {model.nv} joint angles, one per joint "
                             f"({', '.join(joint_names)}); got shape {arr.shape}")
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if is_continuous(joint):
            c, s = arr[joint.idx_q], arr[joint.idx_q + 1]
            if not abs(c * c + s * s - 1.0) <= UNIT_CIRCLE_TOLERANCE:
                raise ParameterError(
                    f"q[{joint.idx_q}:{joint.idx_q + 2}]", [float(c), float(s)],
                    f"(cos, sin) of continuous joint {model.names[j]!r} on the unit circle")
    return arr
