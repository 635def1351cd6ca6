"""Torque limits as objects the task-space controller composes (as mink composes its limits).

Each limit maps a torque to one that respects it; the controller applies them in order and
then tells every limit the torque that was finally applied (``applied``), so stateful limits
(the rate limit, later anti-windup hooks) track what the joints really received.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from vicontrol.exceptions import ParameterError

#: The scenario value of ``controller.effort_limit`` for an actuator without limit.
UNLIMITED = "unlimited"


def _per_joint(name: str, value, nv: int, unit: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(nv, float(arr))
    if arr.shape != (nv,) or not np.all(arr > 0):  # NaN fails the comparison too
        raise ParameterError(name, arr.tolist(), f"positive {unit}, one or {nv} values")
    return arr.copy()


class TorqueLimit(ABC):
    """Base of every torque limit."""

    def reset(self) -> None:
        """Forget the state of a previous run."""

    @abstractmethod
    def apply(self, tau: np.ndarray, period: float) -> np.ndarray:
        """The torque after this limit [N m] (a new array, or ``tau`` itself if unchanged)."""

    def applied(self, tau: np.ndarray) -> None:
        """Called with the torque finally sent to the joints, after every limit."""


class EffortLimit(TorqueLimit):
    """Clip each joint's torque to ``[-limit, limit]``.

    Args:
        limit: Per-joint limit [N m] (one value or ``nv``).
        nv: Number of joints.
    """

    def __init__(self, limit, nv: int):
        self.limit = _per_joint("effort_limit", limit, nv, "torques [N m]")

    @classmethod
    def from_model(cls, model, limit=None) -> EffortLimit:
        """The URDF's effort limits of ``model`` (or ``limit`` instead, when given)."""
        return cls(model.limits.effort if limit is None else limit, model.nv)

    def apply(self, tau, period):
        lim = self.limit
        return np.minimum(np.maximum(tau, -lim), lim)


class RateLimit(TorqueLimit):
    """Limit each joint's torque change to ``rate * period`` per controller step.

    Args:
        rate: Per-joint rate limit [N m/s] (one value or ``nv``).
        nv: Number of joints.
    """

    def __init__(self, rate, nv: int):
        self.rate = _per_joint("rate_limit", rate, nv, "[N m/s]")
        self._tau_prev: np.ndarray | None = None

    def reset(self):
        self._tau_prev = None

    def apply(self, tau, period):
        if self._tau_prev is None:
            return tau
        step = self.rate * period
        return np.minimum(np.maximum(tau, self._tau_prev - step), self._tau_prev + step)

    def applied(self, tau):
        self._tau_prev = tau
