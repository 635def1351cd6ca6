"""Desired paths in task space: ``(X_d, X_d', X_d'')`` at time ``t`` [m, m/s, m/s^2]."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from vicontrol.config.engine import OneOf, Section, Vector
from vicontrol.exceptions import ConfigError, ParameterError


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

    #: Keys of the scenario section that need one value per task axis, and those that take
    #: one value or one per axis.
    per_axis_keys: tuple[str, ...] = ()
    per_axis_or_one_keys: tuple[str, ...] = ()

    @abstractmethod
    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return ``X_d, X_d', X_d''`` at time ``t`` [s]."""

    @classmethod
    def from_config(cls, cfg: dict, context) -> Trajectory:
        """From a validated ``desired.motion`` section of this path's ``type:``, its sizes
        checked against the task axes."""
        m, axes = context.plant.n_task, context.plant.task_axes
        for key in cls.per_axis_keys:
            context.check_size(key, cfg[key], (m,), "task axis", axes)
        for key in cls.per_axis_or_one_keys:
            context.check_size(key, cfg[key], (1, m), "task axis", axes)
        return cls(**{k: v for k, v in cfg.items() if k != "type"})


class Sinusoid(Trajectory):
    """``X_d = offset + amplitude * sin(omega t + phase)`` per axis.

    Args:
        amplitude: Amplitude per axis [m].
        omega: Angular frequency per axis (or one for all) [rad/s].
        phase: Phase per axis [rad].
        offset: Constant offset per axis [m].
    """

    per_axis_keys = ("amplitude",)
    per_axis_or_one_keys = ("omega", "phase", "offset")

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

    per_axis_keys = ("position",)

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

    @classmethod
    def from_config(cls, cfg, context):
        m = context.plant.n_task
        for i, point in enumerate(cfg["waypoints"]):
            if len(point) != m:
                raise ConfigError(f"got {len(point)} values, expected {m}", f"waypoints[{i}]")
        return cls(cfg["waypoints"], cfg["times"])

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


class _PointList(Vector):
    """A list of at least two points."""

    def _type_name(self):
        return "list of points"

    def allowed(self):
        return "at least two points, each a list of numbers (one per task axis)"

    def _validate(self, value, path, source):
        if not isinstance(value, list) or len(value) < 2:
            raise ConfigError(f"got {value!r}: expected a list of at least two points", path,
                              source)
        return [Vector("point")._validate(p, f"{path}[{i}]", source) for i, p in enumerate(value)]


Sinusoid.SCHEMA = Section({
    "amplitude": Vector("amplitude per axis", unit="m"),
    "omega": Vector("angular frequency (one, or one per axis)", unit="rad/s", scalar_ok=True),
    "phase": Vector("phase (one, or one per axis)", unit="rad", scalar_ok=True, default=0.0),
    "offset": Vector("offset (one, or one per axis)", unit="m", scalar_ok=True, default=0.0),
}, "X_d = offset + amplitude sin(omega t + phase)")
Constant.SCHEMA = Section({"position": Vector("the point", unit="m")}, "a fixed point")
MinimumJerk.SCHEMA = Section({
    "waypoints": _PointList("waypoints", unit="m"),
    "times": Vector("time of each waypoint", unit="s"),
}, "minimum-jerk segments through waypoints, at rest at each")

#: The ``desired.motion`` section of a scenario.
SCHEMA = OneOf({name: cls.SCHEMA for name, cls in TRAJECTORIES.items()},
               "desired task-space motion X_d(t)")
