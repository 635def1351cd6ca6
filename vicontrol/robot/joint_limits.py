"""The joint limits of an arm, as its URDF gives them (read from the Pinocchio model)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from vicontrol.robot.joints import position_limits

__all__ = ["JointLimits"]


@dataclass(frozen=True)
class JointLimits:
    """Joint limits read from the URDF, one entry per velocity coordinate.

    Attributes:
        lower: Lower position limits [rad or m] (``-inf`` for continuous joints), one per
            joint angle of :func:`~vicontrol.robot.joints.joint_angles` (not per coordinate of
            Pinocchio's ``q`` when the arm has continuous joints).
        upper: Upper position limits [rad or m] (``inf`` for continuous joints).
        velocity: Velocity limits [rad/s or m/s].
        effort: Effort limits [N m or N].
    """

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray

    @classmethod
    def of_model(cls, model: pin.Model) -> JointLimits:
        """The limits of ``model`` (copies, so later changes to the model do not show)."""
        lower, upper = position_limits(model)
        return cls(
            lower=lower,
            upper=upper,
            velocity=np.array(model.velocityLimit, dtype=float),
            effort=np.array(model.effortLimit, dtype=float),
        )
