"""The task law: the one job of FBAVIC, FBIC and the impedance baseline.

A task law sees only the *nominal* model (the controller's ``M0, C0, G0``), the measured state,
the generator's reference and the measured contact force, and returns the wrench it wants on
the task axes. It knows nothing of joint torques, limits or the null space: the
:class:`~vicontrol.controllers.task_space.TaskSpaceController` maps the wrench through ``J^T``,
adds the null-space posture, applies the limits and then tells the law where they clipped
(:meth:`TaskLaw.after_limits`, for anti-windup).

Conventions: ``E_s = X_r - X`` (Eq. 30); ``force_task_measured`` is the measured force the robot
exerts on the environment in task coordinates, ``force_normal_measured`` its component along the
reference's force direction.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import NamedTuple

import numpy as np

from vicontrol.exceptions import ParameterError
from vicontrol.generators.base import Reference
from vicontrol.robot.model import RobotModel, RobotState, TaskDynamics


class TaskWrench(NamedTuple):
    """What a task law returns at one step.

    Attributes:
        wrench: Commanded task force ``F_cmd`` on the task axes [N].
        info: Values to record as ``ctrl_<name>`` (composite error ``s``, ``|Theta|``, ...).
    """

    wrench: np.ndarray
    info: dict


class TaskGains(NamedTuple):
    """The feedback of a law on each task axis, seen as a spring and a damper on the task
    inertia (what the checks before a run compare with the controller period).

    Attributes:
        stiffness: Stiffness per task axis [N/m].
        damping: Damping per task axis [N s/m].
        keys: How the two follow from the law's scenario keys (for messages).
    """

    stiffness: np.ndarray
    damping: np.ndarray
    keys: str


class TaskLaw(ABC):
    """Base of every task law.

    Args:
        model: The controller's nominal model.
    """

    #: Names of the scalar ``info`` entries the law records.
    info_keys: tuple[str, ...] = ()
    #: Recorded ``info`` entries that are bounded weights, summarised in the metrics as
    #: ``<name>_max`` and ``<name>_final``: name to what it holds.
    summary_signals: dict[str, str] = {}

    def __init__(self, model: RobotModel):
        self.model = model

    def reset(self) -> None:
        """Forget the state of a previous run (adaptive weights, filters)."""

    @abstractmethod
    def task_wrench(self, t: float, state: RobotState, task_dynamics: TaskDynamics,
                    reference: Reference, force_task_measured: np.ndarray,
                    force_normal_measured: float, period: float) -> TaskWrench:
        """The wrench the law wants on the task axes, and the values to record.

        Args:
            t: Time [s].
            state: Nominal-model terms at the measured ``(q, v)``.
            task_dynamics: Nominal task-space ``M_x, C_x, G_x``.
            reference: The generator's reference.
            force_task_measured: Measured force on the environment, task coordinates [N].
            force_normal_measured: Its component along the force direction [N].
            period: Controller period ``lambda`` [s].
        """

    def task_gains(self, task_dynamics: TaskDynamics) -> TaskGains | None:
        """The law's free-space feedback per task axis at ``task_dynamics`` (``None``: the law
        has no such feedback, nothing to check)."""
        return None

    def after_limits(self, saturated: np.ndarray, period: float) -> dict:
        """Called once per step after the torque limits, with where they clipped the torque.

        The place for a law's state that must not wind up while the actuator saturates (the
        adaptive law of FBAVIC): :meth:`task_wrench` computes this step's wrench with the state
        before the update, this method updates it.

        Args:
            saturated: True where a joint's torque was clipped (effort or rate limit), shape
                ``(nv,)``.
            period: Controller period ``lambda`` [s].

        Returns:
            Values to record as ``ctrl_<name>``, added to the step's ``info`` (none by default).
        """
        return {}


def robust_term(s: np.ndarray, gain: np.ndarray, kind: str, width: float) -> np.ndarray:
    """The robust term of Eq. (40): ``w0 sgn(s)``, or ``w0 sat(s/phi)``, ``w0 tanh(s/phi)``."""
    if kind == "sign":
        return gain * np.sign(s)
    if kind == "sat":
        return gain * np.clip(s / width, -1.0, 1.0)
    return gain * np.tanh(s / width)


ROBUST_KINDS = ("sign", "sat", "tanh")


def positive_vector(name: str, value, n: int, allow_zero: bool = False) -> np.ndarray:
    """A per-axis gain as an array of ``n``, positive (or non-negative) and finite."""
    arr = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy() if np.ndim(value) == 0 \
        else np.asarray(value, dtype=float)
    if arr.shape != (n,):
        raise ParameterError(name, value, f"one value or {n} values (one per task axis)")
    ok = np.all(np.isfinite(arr)) and (np.all(arr >= 0) if allow_zero else np.all(arr > 0))
    if not ok:
        raise ParameterError(name, value, "non-negative values" if allow_zero
                             else "positive values")
    return arr


def finite_positive(name: str, value) -> float:
    """A positive finite scalar, else :class:`ParameterError`."""
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise ParameterError(name, value, "a positive number")
    return v
