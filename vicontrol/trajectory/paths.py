"""Desired paths in task space: ``(X_d, X_d', X_d'')`` at time ``t`` [m, m/s, m/s^2]."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from vicontrol.exceptions import ParameterError


def _vec(name, value, n=None) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.ndim != 1 or not np.all(np.isfinite(arr)):
        raise ParameterError(name, value, "a list of finite numbers")
    if n is not None and arr.shape[0] != n:
        raise ParameterError(name, value, f"{n} entries (one per task axis), got {arr.shape[0]}")
    return arr


class Trajectory(ABC):
    """A desired task-space path. ``dim`` is the number of task axes it is written for."""

    dim: int

    @abstractmethod
    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return ``X_d, X_d', X_d''`` at time ``t`` [s]."""


class Sinusoid(Trajectory):
    """``X_d = offset + amplitude * sin(omega t + phase)`` per axis.

    Args:
        amplitude: Amplitude per axis [m].
        omega: Angular frequency per axis (or one for all) [rad/s].
        phase: Phase per axis [rad].
        offset: Constant offset per axis [m].
    """

    def __init__(self, amplitude, omega, phase=0.0, offset=0.0):
        self.amplitude = _vec("amplitude", amplitude)
        n = self.amplitude.shape[0]
        self.omega = np.broadcast_to(_vec("omega", omega), (n,)).copy()
        self.phase = np.broadcast_to(_vec("phase", phase), (n,)).copy()
        self.offset = np.broadcast_to(_vec("offset", offset), (n,)).copy()
        self.dim = n

    def sample(self, t):
        arg = self.omega * t + self.phase
        s, c = np.sin(arg), np.cos(arg)
        a = self.amplitude
        return self.offset + a * s, a * self.omega * c, -a * self.omega**2 * s


def paper_sinusoid() -> Sinusoid:
    """The paper's ``X_d(t) = [1.6 sin(0.4 t + pi/6), 1.6 sin(0.4 t + pi/3)]`` m."""
    return Sinusoid(amplitude=[1.6, 1.6], omega=0.4, phase=[np.pi / 6, np.pi / 3])


class Constant(Trajectory):
    """A fixed point ``X_d`` [m]."""

    def __init__(self, position):
        self.position = _vec("position", position)
        self.dim = self.position.shape[0]

    def sample(self, t):
        z = np.zeros(self.dim)
        return self.position.copy(), z, z.copy()


class MinimumJerk(Trajectory):
    """Minimum-jerk segments through waypoints, at rest at each waypoint.

    Args:
        waypoints: K points, each with one entry per task axis [m].
        times: K increasing times at which the waypoints are reached [s]; before the first and
            after the last the path holds still.
    """

    def __init__(self, waypoints, times):
        self.waypoints = np.asarray(waypoints, dtype=float)
        self.times = _vec("times", times)
        if self.waypoints.ndim != 2 or self.waypoints.shape[0] < 2:
            raise ParameterError("waypoints", waypoints, "at least two points, each a list")
        if not np.all(np.isfinite(self.waypoints)):
            raise ParameterError("waypoints", waypoints, "finite numbers")
        if self.times.shape[0] != self.waypoints.shape[0]:
            raise ParameterError("times", times,
                                 f"{self.waypoints.shape[0]} times, one per waypoint")
        if np.any(np.diff(self.times) <= 0):
            raise ParameterError("times", times, "strictly increasing times [s]")
        self.dim = self.waypoints.shape[1]

    def sample(self, t):
        T, P = self.times, self.waypoints
        z = np.zeros(self.dim)
        if t <= T[0]:
            return P[0].copy(), z, z.copy()
        if t >= T[-1]:
            return P[-1].copy(), z, z.copy()
        k = int(np.searchsorted(T, t, side="right") - 1)
        dur = T[k + 1] - T[k]
        tau = (t - T[k]) / dur
        s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
        ds = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / dur
        dds = (60 * tau - 180 * tau**2 + 120 * tau**3) / dur**2
        d = P[k + 1] - P[k]
        return P[k] + s * d, ds * d, dds * d


TRAJECTORIES = {"sinusoid": Sinusoid, "constant": Constant, "minimum_jerk": MinimumJerk}
