"""The null-space posture of redundant arms, with joint-limit avoidance (pink's ``PostureTask``).

The task-space controller adds, for an arm with more joints than task axes,

    tau_0 = N^T (G_0 + k (q_0 - q) - b v + tau_limits),   N^T = I - J^T J_bar^T,

with the dynamically consistent ``N^T`` of the nominal model, so the term does not disturb the
task-space dynamics. ``G_0`` (nominal gravity) is the controller's part: the task law ``J^T F``
only compensates the task-space part ``J^T G_x`` of gravity, so without ``N^T G_0`` a redundant
arm would fall through its null space. This object adds the posture part.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vicontrol.exceptions import ParameterError


@dataclass(frozen=True)
class NullSpacePosture:
    """Posture task in the null space of the task (used only when ``nv > m``).

    Joint-limit avoidance: inside a margin of ``limit_margin`` times its range from either
    limit, a joint gets ``limit_stiffness * (depth into the margin)`` pushing it back, in the
    same null space.

    Attributes:
        stiffness: Joint stiffness towards the posture [N m/rad].
        damping: Joint damping [N m s/rad].
        posture: Target posture ``q_0`` [rad]; ``None`` uses the model's reference posture.
        limit_margin: Width of the avoidance band as a fraction of each joint's range [-]
            (0 disables it; joints with infinite limits are never pushed).
        limit_stiffness: Stiffness of the push away from a limit [N m/rad].
    """

    stiffness: float = 10.0
    damping: float = 2.0
    posture: tuple[float, ...] | None = None
    limit_margin: float = 0.1
    limit_stiffness: float = 50.0

    def __post_init__(self):
        if not 0.0 <= self.limit_margin < 0.5:
            raise ParameterError("limit_margin", self.limit_margin,
                                 "a fraction of the joint range, 0 <= limit_margin < 0.5")
        if not self.limit_stiffness >= 0.0:
            raise ParameterError("limit_stiffness", self.limit_stiffness,
                                 "a non-negative stiffness [N m/rad]")

    @classmethod
    def from_config(cls, cfg: dict) -> NullSpacePosture:
        """From the ``controller.null_space`` section."""
        posture = None if cfg["posture"] is None else tuple(cfg["posture"])
        return cls(cfg["stiffness"], cfg["damping"], posture, cfg["limit_margin"],
                   cfg["limit_stiffness"])

    def bind(self, model) -> BoundPosture:
        """This posture for one model: the target and the avoidance band as arrays."""
        return BoundPosture(self, model)


class BoundPosture:
    """A :class:`NullSpacePosture` with its target and band edges resolved for one model."""

    def __init__(self, spec: NullSpacePosture, model):
        self.spec = spec
        if spec.posture is None:
            self.target = model.q0 if model.nq == model.nv else model.joint_angles(model.q0)
        else:
            self.target = np.asarray(spec.posture, float)
            if self.target.shape != (model.nv,):
                raise ParameterError("null_space.posture", list(self.target),
                                     f"{model.nv} joint positions [rad]")
        self._model = None if model.nq == model.nv else model
        if self._model is not None:
            self._target_q = model.configuration(self.target)
        self.band = None
        if spec.limit_margin > 0:
            lo, hi = model.limits.lower, model.limits.upper
            finite = np.isfinite(lo) & np.isfinite(hi)
            width = np.where(finite, (hi - lo) * spec.limit_margin, 0.0)
            self.band = (np.where(finite, lo + width, -np.inf),
                         np.where(finite, hi - width, np.inf))

    def add_torque(self, tau0: np.ndarray, q: np.ndarray, v: np.ndarray) -> None:
        """Add the posture and limit-avoidance torque to ``tau0`` in place [N m]. With
        continuous joints (``q`` holds their cos and sin) the error to the posture is taken in
        the tangent space (``pin.difference``) and the band on the joint angles."""
        spec = self.spec
        if self._model is not None:  # continuous joints
            tau0 += spec.stiffness * self._model.difference(q, self._target_q) - spec.damping * v
            q = self._model.joint_angles(q)
        else:
            tau0 += spec.stiffness * (self.target - q) - spec.damping * v
        if self.band is not None:
            lo_edge, hi_edge = self.band
            tau0 += spec.limit_stiffness * (np.maximum(lo_edge - q, 0.0)
                                            - np.maximum(q - hi_edge, 0.0))


#: Default posture task for redundant arms.
DEFAULT_POSTURE = NullSpacePosture()
