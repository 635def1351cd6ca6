"""The task-space controller: a task law, a null-space posture and a list of limits, composed.

    tau_cmd = J^T F_law + N^T (G_0 + tau_posture)     (the second term for redundant arms only)
    tau     = limit_n(... limit_1(tau_cmd))
    law.after_limits(tau != tau_cmd)                 (the law's anti-windup, e.g. FBAVIC's Theta)

for example ``TaskSpaceController(FBAVIC(model, k_s=500), posture=NullSpacePosture(k=10),
limits=[RateLimit(500, model.nv), EffortLimit.from_model(model)])``. The nominal task-space
dynamics are computed once per step, with the damped inverse of :class:`Singularity`, and
handed to the law.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from vicontrol.config.engine import Float, Section, Vector
from vicontrol.controllers.law import TaskLaw
from vicontrol.controllers.limits import UNLIMITED, EffortLimit, RateLimit, TorqueLimit
from vicontrol.controllers.posture import DEFAULT_POSTURE, NullSpacePosture
from vicontrol.exceptions import ParameterError
from vicontrol.generators.base import Reference
from vicontrol.robot.model import (
    DEFAULT_MAX_DAMPING,
    DEFAULT_SINGULAR_THRESHOLD,
    RobotState,
)


@dataclass
class ControlOutput:
    """One controller step.

    Attributes:
        tau: Torque sent to the joints after limits [N m].
        tau_cmd: Torque the control law asked for, before limits [N m].
        saturated: True where a joint was clipped (effort or rate limit).
        info: Scalars and small arrays to record (composite error ``s``, ``|Theta|``, ...).
    """

    tau: np.ndarray
    tau_cmd: np.ndarray
    saturated: np.ndarray
    info: dict[str, object] = field(default_factory=dict)


@dataclass(frozen=True)
class Singularity:
    """Damping of the task-space inverse near singularities (see
    :meth:`RobotModel.task_dynamics`): below ``threshold``, the smallest eigenvalue ``s`` of
    ``J M^-1 J^T``, ``M_x = (J M^-1 J^T + d I)^-1`` with
    ``d = max_damping (1 - s / threshold)^2``. The damping ``d`` is recorded (``ctrl_damping``).

    Attributes:
        threshold: Eigenvalue below which the inverse is damped [1/kg].
        max_damping: ``d`` at an exact singularity [1/kg].
    """

    threshold: float = DEFAULT_SINGULAR_THRESHOLD
    max_damping: float = DEFAULT_MAX_DAMPING

    def __post_init__(self):
        for name in ("threshold", "max_damping"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ParameterError(f"singularity.{name}", v, "a non-negative number [1/kg]")


#: Default singularity damping (only at a near-exact singularity).
DEFAULT_SINGULARITY = Singularity()

#: The default posture argument: :data:`DEFAULT_POSTURE` for redundant arms.
_DEFAULT = object()


class TaskSpaceController:
    """A task law mapped to joint torques, with posture and limits.

    Args:
        law: The task law (FBAVIC, FBIC, impedance, ...); its model is the nominal model.
        posture: Null-space posture for redundant arms (``None`` disables it; the null-space
            gravity ``N^T G_0`` is compensated for every redundant arm, with or without it).
            Ignored for arms with as many joints as task axes.
        limits: Torque limits applied in order; default the URDF's effort limits.
        singularity: Damping of the task-space inverse near singularities.
    """

    def __init__(self, law: TaskLaw, posture: NullSpacePosture | None = _DEFAULT,
                 limits: Sequence[TorqueLimit] | None = None,
                 singularity: Singularity = DEFAULT_SINGULARITY):
        if not isinstance(law, TaskLaw):
            raise ParameterError("law", law, "a TaskLaw (FBAVIC, FBIC, ImpedanceController, ...)")
        self.law = law
        self.model = model = law.model
        self.singularity = singularity
        self.limits = list([EffortLimit.from_model(model)] if limits is None else limits)
        self.redundant = model.nv > model.n_task
        if posture is _DEFAULT:
            posture = DEFAULT_POSTURE
        self.posture = posture if self.redundant else None
        self._posture = None if self.posture is None else self.posture.bind(model)

    @property
    def info_keys(self) -> tuple[str, ...]:
        """The law's recorded values, then the controller's own."""
        return tuple(self.law.info_keys) + ("manipulability", "damping")

    def reset(self) -> None:
        """Forget the state of a previous run (the law's and every limit's)."""
        self.law.reset()
        for limit in self.limits:
            limit.reset()

    def __call__(self, t: float, state: RobotState, reference: Reference,
                 force_task_measured: np.ndarray, force_normal_measured: float,
                 period: float) -> ControlOutput:
        """Compute, limit and report the torque at one controller step (see the law's
        :meth:`~vicontrol.controllers.law.TaskLaw.task_wrench` for the arguments)."""
        task_dynamics = self.model.task_dynamics(state, self.singularity.threshold,
                                                 self.singularity.max_damping)
        wrench, info = self.law.task_wrench(t, state, task_dynamics, reference,
                                            force_task_measured, force_normal_measured, period)
        tau_cmd = state.J.T @ wrench
        if self.redundant:
            tau_cmd = tau_cmd + self._null_space_torque(state, task_dynamics)
        tau = tau_cmd
        for limit in self.limits:
            tau = limit.apply(tau, period)
        for limit in self.limits:
            limit.applied(tau)
        saturated = tau != tau_cmd
        info.update(self.law.after_limits(saturated, period))
        info["manipulability"] = task_dynamics.manipulability
        info["damping"] = task_dynamics.damping
        return ControlOutput(tau, tau_cmd, saturated, info)

    def _null_space_torque(self, state: RobotState, task_dynamics) -> np.ndarray:
        """``N^T (G_0 + tau_posture)``, ``N^T = I - J^T J_bar^T`` (nominal model)."""
        tau0 = state.G.copy()
        if self._posture is not None:
            self._posture.add_torque(tau0, state.q, state.v)
        return tau0 - state.J.T @ (task_dynamics.J_bar.T @ tau0)

    @classmethod
    def from_config(cls, cfg: dict, context) -> TaskSpaceController:
        """From a validated ``controller`` section: the law by its ``type:``, then the posture,
        the limits (rate, then effort) and the singularity damping."""
        from vicontrol.controllers import CONTROLLERS

        nv, joints = context.nominal.nv, context.plant.joint_names
        unlimited = cfg["effort_limit"] == UNLIMITED
        for key in ("rate_limit",) if unlimited else ("effort_limit", "rate_limit"):
            context.check_size(key, cfg[key], (1, nv), "joint", joints)
        context.check_size("null_space.posture", cfg["null_space"]["posture"], (nv,), "joint",
                           joints)
        law = CONTROLLERS[cfg["type"]].from_config(cfg, context)
        limits: list[TorqueLimit] = []
        if cfg["rate_limit"] is not None:
            limits.append(RateLimit(cfg["rate_limit"], nv))
        if not unlimited:
            limits.append(EffortLimit.from_model(context.nominal, cfg["effort_limit"]))
        sing = cfg["singularity"]
        return cls(law, posture=NullSpacePosture.from_config(cfg["null_space"]), limits=limits,
                   singularity=Singularity(sing["threshold"], sing["max_damping"]))


_POS = {"min": 0.0, "min_inclusive": False}
_NONNEG = {"min": 0.0}
_P = DEFAULT_POSTURE
_S = DEFAULT_SINGULARITY

class _EffortLimitField(Vector):
    """Torque limits per joint, or ``unlimited`` (an actuator without limit, for comparison)."""

    def _type_name(self) -> str:
        return "'unlimited', " + super()._type_name()

    def _validate(self, value, path, source):
        if value == UNLIMITED:
            return value
        return super()._validate(value, path, source)


#: The task-space controller's own keys, common to every law.
COMMON_FIELDS = {
    "effort_limit": _EffortLimitField(
        "torque limit per joint; null: the URDF's; 'unlimited': no limit at all (only to show "
        "what a limit changes: such a run is labelled as having an unlimited actuator)",
        unit="N m", scalar_ok=True, default=None, **_POS),
    "rate_limit": Vector("torque-rate limit per joint; null: none", unit="N m/s",
                         scalar_ok=True, default=None, **_POS),
    "null_space": Section({
        "stiffness": Float("joint stiffness towards the posture", unit="N m/rad",
                           default=_P.stiffness, **_NONNEG),
        "damping": Float("joint damping", unit="N m s/rad", default=_P.damping, **_NONNEG),
        "posture": Vector("posture q_0; null: the model's reference posture", unit="rad",
                          default=_P.posture),
        "limit_margin": Float("joint-limit avoidance band, a fraction of each joint's range "
                              "(0: off)", unit="-", default=_P.limit_margin, min=0.0, max=0.5,
                              max_inclusive=False),
        "limit_stiffness": Float("stiffness of the push away from a joint limit inside the "
                                 "band", unit="N m/rad", default=_P.limit_stiffness, **_NONNEG),
    }, "null-space posture task and joint-limit avoidance (redundant arms only)", default={}),
    "singularity": Section({
        "threshold": Float("damp the task-space inverse when the smallest eigenvalue of "
                           "J M^-1 J^T is below this", unit="1/kg", default=_S.threshold,
                           **_NONNEG),
        "max_damping": Float("damping d added to J M^-1 J^T at an exact singularity, "
                             "d = max_damping (1 - s/threshold)^2 below the threshold "
                             "(recorded as ctrl_damping)", unit="1/kg",
                             default=_S.max_damping, **_NONNEG),
    }, "damped least squares near singularities", default={}),
}
