"""Task-space controllers: one small base, torque limits and the null-space posture term.

A controller sees only the *nominal* model (the controller's ``M0, C0, G0``), the measured
state, the reference of a generator and the measured contact force. It returns joint torques;
the base class clips them to the URDF effort limits (and optionally a torque-rate limit) and
reports what it did.

Conventions: ``E_s = X_r - X`` (Eq. 30), ``F`` the measured force the robot exerts on the
environment in task coordinates, ``f`` its normal component, ``tau = J^T F_cmd`` (Eq. 36).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

from vicontrol.exceptions import ParameterError
from vicontrol.generators.base import Reference
from vicontrol.robot.model import (
    DEFAULT_MAX_DAMPING,
    DEFAULT_SINGULAR_THRESHOLD,
    RobotModel,
    RobotState,
    TaskDynamics,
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
class NullSpace:
    """Posture task in the null space of the task (used only when ``nv > m``).

    ``tau_0 = N^T (G_0 + k (q_0 - q) - b v)`` with the dynamically consistent
    ``N^T = I - J^T J_bar^T`` of the nominal model, so it does not disturb the task-space
    dynamics. ``G_0`` (nominal gravity) is there because the task law ``J^T F`` only
    compensates the task-space part ``J^T G_x`` of gravity: without ``N^T G_0`` a redundant
    arm would fall through its null space.

    Joint-limit avoidance: inside a margin of ``limit_margin`` times its range from either
    limit, a joint gets ``limit_stiffness * (depth into the margin)`` pushing it back, in the
    same null space (``tau_0`` above gains that term).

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


#: Default posture task for redundant arms.
DEFAULT_NULL_SPACE = NullSpace()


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


#: Default singularity damping (only at a near-exact singularity).
DEFAULT_SINGULARITY = Singularity()


class Controller(ABC):
    """Base controller.

    Args:
        model: The controller's nominal model.
        effort_limit: Per-joint torque limit [N m]; default the URDF's effort limits.
        rate_limit: Per-joint torque-rate limit [N m/s] or ``None``.
        null_space: Posture task for redundant arms (``None`` disables it; the null-space
            gravity ``N^T G_0`` is compensated for every redundant arm, with or without it).
        singularity: Damping of the task-space inverse near singularities.
    """

    #: Names of scalar ``info`` entries recorded as signals ``ctrl_<name>``.
    info_keys: tuple[str, ...] = ()

    def __init__(self, model: RobotModel, effort_limit=None, rate_limit=None,
                 null_space: NullSpace | None = DEFAULT_NULL_SPACE,
                 singularity: Singularity = DEFAULT_SINGULARITY):
        self.model = model
        for name in ("threshold", "max_damping"):
            v = getattr(singularity, name)
            if not (math.isfinite(v) and v >= 0):
                raise ParameterError(f"singularity.{name}", v, "a non-negative number [1/kg]")
        self.singularity = singularity
        lim = model.limits.effort if effort_limit is None else effort_limit
        lim = np.broadcast_to(np.asarray(lim, dtype=float), (model.nv,)).copy()
        if not np.all(lim > 0):
            raise ParameterError("effort_limit", lim.tolist(), "positive torques [N m]")
        self.effort_limit = lim
        if rate_limit is not None:
            rate_limit = np.broadcast_to(np.asarray(rate_limit, dtype=float), (model.nv,)).copy()
            if not np.all(rate_limit > 0):
                raise ParameterError("rate_limit", rate_limit.tolist(), "positive [N m/s]")
        self.rate_limit = rate_limit
        self.redundant = model.nv > model.n_task
        self.null_space = null_space if self.redundant else None
        if self.null_space is not None and self.null_space.posture is not None:
            p = np.asarray(self.null_space.posture, float)
            if p.shape != (model.nv,):
                raise ParameterError("null_space.posture", list(p),
                                     f"{model.nv} joint positions [rad]")
        self._tau_prev: np.ndarray | None = None
        # joint-limit avoidance band edges (finite limits only)
        self._band = None
        if self.null_space is not None and self.null_space.limit_margin > 0:
            lo, hi = model.limits.lower, model.limits.upper
            finite = np.isfinite(lo) & np.isfinite(hi)
            width = np.where(finite, (hi - lo) * self.null_space.limit_margin, 0.0)
            self._band = (np.where(finite, lo + width, -np.inf),
                          np.where(finite, hi - width, np.inf))

    def reset(self) -> None:
        """Forget the state of a previous run."""
        self._tau_prev = None

    def __call__(self, t: float, state: RobotState, ref: Reference, F: np.ndarray, f: float,
                 period: float) -> ControlOutput:
        """Compute, limit and report the torque at one controller step.

        Args:
            t: Time [s].
            state: Nominal-model terms at the measured ``(q, v)``.
            ref: The generator's reference.
            F: Measured force on the environment, task coordinates [N].
            f: Its component along the force direction [N].
            period: Controller period ``lambda`` [s].
        """
        td = self.model.task_dynamics(state, self.singularity.threshold,
                                      self.singularity.max_damping)
        F_cmd, info = self.task_force(t, state, td, ref, F, f, period)
        tau_cmd = state.J.T @ F_cmd
        if self.redundant:
            tau_cmd = tau_cmd + self._null_space_torque(state, td)
        tau, sat = self._limit(tau_cmd, period)
        info["manipulability"] = td.manipulability
        info["damping"] = td.damping
        return ControlOutput(tau=tau, tau_cmd=tau_cmd, saturated=sat, info=info)

    @abstractmethod
    def task_force(self, t, state: RobotState, td: TaskDynamics, ref: Reference, F, f, period):
        """Return the commanded task force ``F_cmd`` [N] and a dict of values to record."""

    # -------------------------------------------------------------- shared
    def _null_space_torque(self, state: RobotState, td: TaskDynamics) -> np.ndarray:
        """``N^T (G_0 + tau_posture)``, ``N^T = I - J^T J_bar^T`` (nominal model)."""
        tau0 = state.G.copy()
        ns = self.null_space
        if ns is not None:
            q0 = self.model.q0 if ns.posture is None else np.asarray(ns.posture, float)
            tau0 += ns.stiffness * (q0 - state.q) - ns.damping * state.v
            if self._band is not None:
                lo_edge, hi_edge = self._band
                q = state.q
                tau0 += ns.limit_stiffness * (np.maximum(lo_edge - q, 0.0)
                                              - np.maximum(q - hi_edge, 0.0))
        return tau0 - state.J.T @ (td.J_bar.T @ tau0)

    def _limit(self, tau_cmd: np.ndarray, period: float):
        tau = tau_cmd
        if self.rate_limit is not None and self._tau_prev is not None:
            step = self.rate_limit * period
            tau = np.minimum(np.maximum(tau, self._tau_prev - step), self._tau_prev + step)
        lim = self.effort_limit
        tau = np.minimum(np.maximum(tau, -lim), lim)
        sat = tau != tau_cmd
        self._tau_prev = tau
        return tau, sat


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
