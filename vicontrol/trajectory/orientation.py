"""Orientation targets of the task frame: ``R_d(t)``, ``omega_d(t)``, ``alpha_d(t)``.

One convention, that of :mod:`vicontrol.robot.task_frame`: rotations are world from task frame,
angular velocities and accelerations are in world axes (``LOCAL_WORLD_ALIGNED``), errors are
``log3`` rotation vectors (never Euler angles). The rotation rows of a task follow the target
through the model's orientation reference: the simulator sets it to ``R_d(t)`` every step, so
the rotation rows of ``X_d`` are 0, those of ``X`` are ``log3(R R_d^T)``, of ``X_d - X``
``log3(R_d R^T)`` (the rotation taking the tool to its target), of ``X_d'`` ``omega_d`` and of
``X'`` the tool's ``omega`` (:class:`~vicontrol.trajectory.task.TaskTrajectory`).

Targets (``desired.orientation`` of a scenario, ``type:``):

- ``fixed``: one rotation, ``rpy_deg`` (degrees) or ``rpy`` (radians), both
  ``R = Rz(yaw) Ry(pitch) Rx(roll)``, or a unit ``quaternion`` ``[x, y, z, w]``; none of them:
  the task frame's orientation at the initial configuration (``initial.q``, else the robot's
  ``q0``).
- ``normal``: the tool's ``approach_axis`` (``x``, ``y`` or ``z`` of the task frame, signed with
  ``-``: ``-z``) along ``-n``, ``n`` the outward normal at the surface point closest to the
  desired tool position; the rotation about the normal is kept from the initial orientation
  (the smallest rotation that turns the initial approach axis onto ``-n``). On a plane it is one
  rotation; on a curved surface ``omega_d`` and ``alpha_d`` are central differences of ``R_d``
  (step :data:`NORMAL_FD_STEP`).
- ``slerp``: key orientations at key times, each segment ``R(t) = exp(s(t) w) R_i`` with
  ``w = log3(R_{i+1} R_i^T)`` and ``s`` the minimum-jerk blend, so ``omega = s' w`` and
  ``alpha = s'' w`` exactly (at rest at every key).

The normal target follows the closest point of the *desired* position rather than the measured
contact point: it is then a trajectory (its rates are known in advance and smooth); the two
differ only by the tangential tracking error.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numpy as np
import pinocchio as pin

from vicontrol.config.engine import Float, ListOf, OneOf, Section, Str, Vector
from vicontrol.exceptions import ConfigError, ParameterError
from vicontrol.trajectory.profiles import minimum_jerk

#: Step of the central differences of the ``normal`` target on curved surfaces [s].
NORMAL_FD_STEP = 1e-4
#: The largest turn of the tool the ``normal`` target may ask for at the start [deg]: beyond
#: it the approach axis points out of the surface (a sign error in ``approach_axis``), and the
#: target would turn the tool over at a rate that grows without bound as the rotation about
#: the normal becomes ill-defined near 180 deg.
MAX_INITIAL_TURN_DEG = 90.0


def _is_rotation(R) -> bool:
    R = np.asarray(R, float)
    return (R.shape == (3, 3) and bool(np.all(np.isfinite(R)))
            and np.allclose(R @ R.T, np.eye(3), atol=1e-9) and np.linalg.det(R) > 0)


def rotation_from_config(cfg: dict, initial: np.ndarray, path: str = "") -> np.ndarray:
    """The rotation of a section with ``rpy_deg`` [deg], ``rpy`` [rad] or ``quaternion``
    ``[x, y, z, w]`` (at most one), else ``initial``.

    Raises:
        ConfigError: Two of them are given, or a zero quaternion (naming the key).
    """
    given = [k for k in ("rpy_deg", "rpy", "quaternion") if cfg.get(k) is not None]
    if len(given) > 1:
        raise ConfigError(f"got {', '.join(given)}: give at most one of rpy_deg, rpy, "
                          "quaternion (none: the initial orientation)", path or given[0])
    if not given:
        return np.array(initial, float)
    key = given[0]
    value = np.asarray(cfg[key], float)
    if key == "quaternion":
        norm = float(np.linalg.norm(value))
        if not norm > 1e-9:
            raise ConfigError(f"got {cfg[key]!r}: expected a non-zero quaternion [x, y, z, w]",
                              f"{path}.{key}".lstrip("."))
        x, y, z, w = value / norm
        return np.array(pin.Quaternion(w, x, y, z).toRotationMatrix())
    angles = np.radians(value) if key == "rpy_deg" else value
    return np.array(pin.rpy.rpyToMatrix(*map(float, angles)))


def smallest_rotation(a, b) -> np.ndarray:
    """The rotation of smallest angle that turns the unit vector ``a`` onto ``b``.

    Rodrigues' formula with ``v = a x b``, ``c = a . b``, ``s = |v|``:
    ``R = I + [v]x + (1 - c) / s^2 [v]x^2`` (the exponential of the axis ``v / s`` times the
    angle ``atan2(s, c)``, written without trigonometry, in plain floats: it runs five times a
    control step on curved surfaces).

    Raises:
        ParameterError: ``a`` and ``b`` are opposite (no unique smallest rotation).
    """
    ax, ay, az = (float(x) for x in a)
    bx, by, bz = (float(x) for x in b)
    na, nb = math.sqrt(ax * ax + ay * ay + az * az), math.sqrt(bx * bx + by * by + bz * bz)
    ax, ay, az, bx, by, bz = ax / na, ay / na, az / na, bx / nb, by / nb, bz / nb
    vx, vy, vz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
    s2, c = vx * vx + vy * vy + vz * vz, ax * bx + ay * by + az * bz
    if s2 < 1e-24:
        if c > 0:
            return np.eye(3)
        raise ParameterError("approach_axis", [ax, ay, az],
                             f"an axis not opposite to the target direction {[bx, by, bz]} "
                             "(the initial tool points straight away from the surface)")
    k = (1.0 - c) / s2  # = 1 / (1 + c), exact also near c = -1
    return np.array([
        [1.0 - k * (vy * vy + vz * vz), k * vx * vy - vz, k * vx * vz + vy],
        [k * vx * vy + vz, 1.0 - k * (vx * vx + vz * vz), k * vy * vz - vx],
        [k * vx * vz - vy, k * vy * vz + vx, 1.0 - k * (vx * vx + vy * vy)],
    ])


class OrientationTarget(ABC):
    """A desired orientation of the task frame over time."""

    @abstractmethod
    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``R_d`` (3x3), ``omega_d`` [rad/s] and ``alpha_d`` [rad/s^2] (world axes) at ``t``."""


class FixedOrientation(OrientationTarget):
    """One orientation ``R`` (3x3 rotation, world from task frame) for the whole run."""

    def __init__(self, rotation):
        if not _is_rotation(rotation):
            raise ParameterError("rotation", np.asarray(rotation).tolist(),
                                 "a 3x3 rotation matrix")
        self.rotation = np.array(rotation, float)

    def sample(self, t):
        return self.rotation.copy(), np.zeros(3), np.zeros(3)

    @classmethod
    def from_config(cls, cfg, context, position):
        return cls(rotation_from_config(cfg, context.initial_rotation()))


class SlerpOrientation(OrientationTarget):
    """Key orientations at key times, joined by minimum-jerk geodesics (at rest at each key).

    Args:
        rotations: K >= 2 rotations (3x3).
        times: K strictly increasing times [s]; before the first and after the last the
            target holds still.
    """

    def __init__(self, rotations, times):
        self.rotations = [np.array(R, float) for R in rotations]
        self.times = np.asarray(times, float)
        if len(self.rotations) < 2 or self.times.shape != (len(self.rotations),):
            raise ParameterError("keys", len(self.rotations), "at least two keys, one time each")
        for i, R in enumerate(self.rotations):
            if not _is_rotation(R):
                raise ParameterError(f"keys[{i}]", R.tolist(), "a rotation")
        if np.any(np.diff(self.times) <= 0):
            raise ParameterError("keys", self.times.tolist(), "strictly increasing times [s]")
        self._w = [np.array(pin.log3(b @ a.T)) for a, b in
                   zip(self.rotations[:-1], self.rotations[1:], strict=True)]

    def sample(self, t):
        T = self.times
        z = np.zeros(3)
        if t <= T[0]:
            return self.rotations[0].copy(), z, z.copy()
        if t >= T[-1]:
            return self.rotations[-1].copy(), z, z.copy()
        k = int(np.searchsorted(T, t, side="right") - 1)
        dur = T[k + 1] - T[k]
        tau = (t - T[k]) / dur
        s, ds, dds = minimum_jerk(tau)
        w = self._w[k]
        return (np.array(pin.exp3(s * w)) @ self.rotations[k], (ds / dur) * w,
                (dds / dur**2) * w)

    @classmethod
    def from_config(cls, cfg, context, position):
        initial = context.initial_rotation()
        rotations = [rotation_from_config(key, initial, f"keys[{i}]")
                     for i, key in enumerate(cfg["keys"])]
        return cls(rotations, [key["time"] for key in cfg["keys"]])


_AXES = {"x": 0, "y": 1, "z": 2}


def approach_vector(name: str) -> np.ndarray:
    """The task-frame axis ``x``, ``y``, ``z`` (or ``-x`` ...) as a unit vector."""
    sign = -1.0 if name.startswith("-") else 1.0
    axis = name.lstrip("+-")
    if axis not in _AXES:
        raise ParameterError("approach_axis", name, "x, y or z of the task frame, or -x, -y, -z")
    out = np.zeros(3)
    out[_AXES[axis]] = sign
    return out


class NormalOrientation(OrientationTarget):
    """The tool's approach axis along ``-n`` at the surface point closest to the desired
    position (see the module docstring).

    Args:
        surface: The contact surface (:class:`~vicontrol.environment.surface.ContactSurface`).
        approach_axis: ``x``, ``y``, ``z`` (or ``-x`` ...) of the task frame.
        initial: The initial orientation, whose rotation about the normal is kept.
        position: ``t -> p_d(t)``, the desired tool position [m, world].
    """

    def __init__(self, surface, approach_axis: str, initial, position):
        from vicontrol.environment.surface import Surface

        self.surface = surface
        self.approach_axis = approach_axis
        self.initial = np.array(initial, float)
        self.position = position
        self._axis_world = self.initial @ approach_vector(approach_axis)
        self._fixed = None
        if isinstance(surface, Surface):  # one normal: one rotation
            self._fixed = self._rotation_for(surface.normal)

    def _rotation_for(self, normal) -> np.ndarray:
        return smallest_rotation(self._axis_world, -np.asarray(normal, float)) @ self.initial

    def initial_turn_deg(self) -> float:
        """The angle between the initial tool's approach axis and ``-n`` at the desired start
        position [deg]: how far ``R_d(0)`` turns the tool from its initial orientation."""
        normal = np.asarray(self.surface.normal_at(self.position(0.0)), float)
        cosine = float(self._axis_world @ -normal) / float(np.linalg.norm(normal))
        return math.degrees(math.acos(max(-1.0, min(1.0, cosine))))

    def rotation(self, t: float) -> np.ndarray:
        """``R_d(t)``."""
        if self._fixed is not None:
            return self._fixed.copy()
        return self._rotation_for(self.surface.normal_at(self.position(t)))

    def sample(self, t):
        """``R_d``, and ``omega_d`` and ``alpha_d`` by central differences of step ``h``:
        ``omega(t) = log3(R(t+h) R(t-h)^T) / 2h``, ``alpha(t) = (omega(t+h) - omega(t-h)) / 2h``,
        from the five rotations at ``t``, ``t +- h``, ``t +- 2h``."""
        if self._fixed is not None:
            return self._fixed.copy(), np.zeros(3), np.zeros(3)
        h = NORMAL_FD_STEP
        R_m2, R_m1, R_0, R_p1, R_p2 = (self.rotation(t + i * h) for i in (-2, -1, 0, 1, 2))

        def omega(R_after, R_before):
            return np.array(pin.log3(R_after @ R_before.T)) / (2 * h)

        alpha = (omega(R_p2, R_0) - omega(R_0, R_m2)) / (2 * h)
        return R_0, omega(R_p1, R_m1), alpha

    @classmethod
    def from_config(cls, cfg, context, position):
        if context.environment is None:
            raise ConfigError("an orientation along the surface normal needs an environment "
                              "(environment is null)", "type")
        try:
            target = cls(context.environment.surface, cfg["approach_axis"],
                         context.initial_rotation(), position)
        except ParameterError as exc:
            raise ConfigError(exc.detail, "approach_axis") from None
        turn = target.initial_turn_deg()
        if turn > MAX_INITIAL_TURN_DEG:  # a sign error: the target would turn the tool over
            axis = cfg["approach_axis"]
            flipped = axis[1:] if axis.startswith("-") else f"-{axis}"
            raise ConfigError(
                f"got {axis!r}: the initial tool's {axis} axis is {turn:.1f} deg from the "
                f"inward normal -n at the start (allowed: at most {MAX_INITIAL_TURN_DEG:g} deg: "
                f"the axis that points into the surface; {flipped} is {180.0 - turn:.1f} deg "
                "from it)", "approach_axis")
        return target


ORIENTATIONS = {"fixed": FixedOrientation, "normal": NormalOrientation,
                "slerp": SlerpOrientation}

_ROTATION_KEYS = {
    "rpy_deg": Vector("roll, pitch, yaw (R = Rz(yaw) Ry(pitch) Rx(roll))", unit="deg",
                      length=3, default=None),
    "rpy": Vector("roll, pitch, yaw (R = Rz(yaw) Ry(pitch) Rx(roll))", unit="rad", length=3,
                  default=None),
    "quaternion": Vector("unit quaternion [x, y, z, w] (normalised)", unit="-", length=4,
                         default=None),
}

FixedOrientation.SCHEMA = Section(
    dict(_ROTATION_KEYS),
    "one orientation (at most one of rpy_deg, rpy, quaternion; none: the initial one)")
NormalOrientation.SCHEMA = Section({
    "approach_axis": Str("axis of the task frame held along -n (x, y, z, -x, -y, -z)",
                         default="z", choices=("x", "y", "z", "-x", "-y", "-z")),
}, "the approach axis along the inward surface normal, the rotation about it kept from the "
   "initial orientation")
SlerpOrientation.SCHEMA = Section({
    "keys": ListOf(Section({"time": Float("time of the key", unit="s"), **_ROTATION_KEYS},
                           "one key orientation (none of rpy_deg, rpy, quaternion: the "
                           "initial one)"),
                   "key orientations, joined by minimum-jerk geodesics", min_length=2),
}, "minimum-jerk slerp between key orientations")

#: The ``desired.orientation`` section of a scenario (null: the initial orientation held, when
#: the task has rotation axes).
SCHEMA = OneOf({name: cls.SCHEMA for name, cls in ORIENTATIONS.items()},
               "orientation target of the task frame (for rotation task axes); null: the "
               "initial orientation, held", default=None)
