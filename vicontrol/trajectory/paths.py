"""Desired paths in task space: ``(X_d, X_d', X_d'')`` at time ``t`` [m, m/s, m/s^2]."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from vicontrol.config.engine import Float, OneOf, Section, Vector
from vicontrol.exceptions import ConfigError, ParameterError
from vicontrol.trajectory.profiles import minimum_jerk, minimum_jerk_integral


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
        s, ds, dds = minimum_jerk(tau)
        d = P[k + 1] - P[k]
        return P[k] + s * d, (ds / dur) * d, (dds / dur**2) * d


class Circle(Trajectory):
    """A circle in space at constant angular speed, reached smoothly from rest.

    ``X_d = centre + radius (cos theta u + sin theta v)``: ``u`` is world x projected on the
    circle's plane (world y when ``normal`` is along x), ``v = normal x u``, so the circle turns
    positively about ``normal``. ``theta = phase`` until ``start``; over ``ramp`` seconds the
    angular speed rises from 0 to ``omega`` along a minimum-jerk profile
    (``10 s^3 - 15 s^4 + 6 s^5``), then stays at ``omega``. Three task axes (x, y, z).

    Args:
        centre: Centre of the circle, world frame [m], shape (3,).
        radius: Radius [m], ``> 0``.
        omega: Angular speed once ramped up [rad/s] (negative: the other way round).
        normal: Axis of the circle's plane (any non-zero length).
        phase: Angle of the start point from ``u`` [rad].
        start: Time the circle starts [s]; before it the path holds its start point.
        ramp: Time to reach ``omega`` [s]; 0 starts at full speed.
    """

    def __init__(self, centre, radius, omega, normal=(0.0, 0.0, 1.0), phase=0.0, start=0.0,
                 ramp=0.0):
        self.centre = _vec("centre", centre, 3)
        n = _vec("normal", normal, 3)
        if not np.linalg.norm(n) > 0.0:
            raise ParameterError("normal", normal, "a non-zero vector")
        self.normal = n / np.linalg.norm(n)
        self.radius = float(radius)
        if not (np.isfinite(self.radius) and self.radius > 0.0):
            raise ParameterError("radius", radius, "a radius > 0 [m]")
        for name, value in (("omega", omega), ("phase", phase)):
            if not np.isfinite(float(value)):
                raise ParameterError(name, value, "a finite number")
        self.omega, self.phase = float(omega), float(phase)
        self.start, self.ramp = float(start), float(ramp)
        if not (np.isfinite(self.start) and self.start >= 0.0):
            raise ParameterError("start", start, "a time >= 0 [s]")
        if not (np.isfinite(self.ramp) and self.ramp >= 0.0):
            raise ParameterError("ramp", ramp, "a duration >= 0 [s]")
        ex = np.eye(3)[0] if abs(self.normal[0]) < 0.9 else np.eye(3)[1]
        u = ex - (ex @ self.normal) * self.normal
        self.u = u / np.linalg.norm(u)
        self.v = np.cross(self.normal, self.u)
        self.dim = 3

    @classmethod
    def from_config(cls, cfg, context):
        axes = list(context.plant.task_axes)
        if axes != ["x", "y", "z"]:
            raise ConfigError(f"a circle needs the task axes [x, y, z], got {axes}", "type")
        return cls(**{k: v for k, v in cfg.items() if k != "type"})

    def angle(self, t: float) -> tuple[float, float, float]:
        """``theta, theta', theta''`` at time ``t`` [rad, rad/s, rad/s^2]."""
        w, T, s = self.omega, self.ramp, t - self.start
        if s < 0.0:
            return self.phase, 0.0, 0.0
        if s < T:
            ramp, ramp_rate, _ = minimum_jerk(s / T)
            return (self.phase + w * T * minimum_jerk_integral(s / T), w * ramp,
                    w * ramp_rate / T)
        return self.phase + w * (s - T / 2), w, 0.0

    def sample(self, t):
        th, dth, ddth = self.angle(t)
        c, s = np.cos(th), np.sin(th)
        radial = c * self.u + s * self.v
        tangent = -s * self.u + c * self.v
        r = self.radius
        return (self.centre + r * radial, r * dth * tangent,
                r * ddth * tangent - r * dth**2 * radial)


TRAJECTORIES = {"sinusoid": Sinusoid, "constant": Constant, "minimum_jerk": MinimumJerk,
                "circle": Circle}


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
Circle.SCHEMA = Section({
    "centre": Vector("centre of the circle", unit="m", length=3),
    "radius": Float("radius", unit="m", min=0.0, min_inclusive=False),
    "omega": Float("angular speed once ramped up (negative: the other way round)",
                   unit="rad/s"),
    "normal": Vector("axis of the circle's plane (the circle turns positively about it)",
                     length=3, default=[0.0, 0.0, 1.0]),
    "phase": Float("angle of the start point from world x projected on the plane", unit="rad",
                   default=0.0),
    "start": Float("time the circle starts (before: at rest at its start point)", unit="s",
                   min=0.0, default=0.0),
    "ramp": Float("time to reach omega from rest (minimum-jerk speed profile)", unit="s",
                  min=0.0, default=0.0),
}, "a circle in space (task axes x, y, z), reached smoothly from rest")

#: The ``desired.motion`` section of a scenario.
SCHEMA = OneOf({name: cls.SCHEMA for name, cls in TRAJECTORIES.items()},
               "desired task-space motion X_d(t)")
