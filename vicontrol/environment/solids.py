"""Analytic convex solids the tool presses from outside: a sphere, a cylinder and a box.

Each is the environment (its inside is the solid); the signed distance is positive outside.
Their normals are the gradient of the exact signed distance; where it has none (the centre of a
sphere, the axis of a cylinder, the medial planes inside a box, the rims and edges outside),
a fixed documented choice is made so that the normal is always a unit vector.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from vicontrol.config.engine import Float, Section, Vector
from vicontrol.environment.base import check_real
from vicontrol.environment.surface import (
    REFERENCE_POINT,
    ContactSurface,
    frozen,
    unit3,
    vector3,
)
from vicontrol.exceptions import ParameterError

_EZ = np.array([0.0, 0.0, 1.0])


def _any_perpendicular(axis: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to the unit ``axis`` (its cross product with the world axis
    it is least aligned with)."""
    other = np.eye(3)[int(np.argmin(np.abs(axis)))]
    u = np.cross(axis, other)
    return u / np.linalg.norm(u)


class Sphere(ContactSurface):
    """A solid ball; the environment is inside it.

    At the centre (no closest point) the normal is world +z.

    Args:
        centre: Centre, world frame [m], shape (3,).
        radius: Radius [m], ``> 0``.
        reference_point: See :data:`~vicontrol.environment.surface.REFERENCE_POINT` [m].
    """

    name = "sphere"

    def __init__(self, centre, radius: float, reference_point=None):
        self.centre = frozen(vector3("centre", centre))
        self.radius = check_real("radius", radius, 0.0, strict=True)
        self._set_reference(reference_point)

    def distance_and_normal(self, p) -> tuple[float, np.ndarray]:
        r = np.asarray(p, dtype=float) - self.centre
        length = math.sqrt(float(r @ r))
        if length == 0.0:
            return -self.radius, _EZ.copy()
        return length - self.radius, r / length

    def __repr__(self) -> str:
        return f"Sphere(centre={self.centre.tolist()}, radius={self.radius!r})"


class Cylinder(ContactSurface):
    """A solid circular cylinder, infinite or capped; the environment is inside it.

    On the axis of an infinite cylinder the normal is a fixed unit vector perpendicular to the
    axis; inside a capped one it is the radial or the cap normal, whichever face is nearer
    (radial on a tie).

    Args:
        centre: A point of the axis (the middle of a capped cylinder), world frame [m].
        axis: Direction of the axis, any non-zero length.
        radius: Radius [m], ``> 0``.
        length: Length along the axis [m], ``> 0``; ``None`` for an infinite cylinder.
        reference_point: See :data:`~vicontrol.environment.surface.REFERENCE_POINT` [m].
    """

    name = "cylinder"

    def __init__(self, centre, axis, radius: float, length: float | None = None,
                 reference_point=None):
        self.centre = frozen(vector3("centre", centre))
        self.axis = frozen(unit3("axis", axis))
        self.radius = check_real("radius", radius, 0.0, strict=True)
        self.length = None if length is None else check_real("length", length, 0.0, strict=True)
        self._on_axis = frozen(_any_perpendicular(self.axis))
        self._set_reference(reference_point)

    def distance_and_normal(self, p) -> tuple[float, np.ndarray]:
        r = np.asarray(p, dtype=float) - self.centre
        along = float(r @ self.axis)
        radial = r - along * self.axis
        rho = math.sqrt(float(radial @ radial))
        e_rho = radial / rho if rho > 0.0 else self._on_axis.copy()
        d_side = rho - self.radius
        if self.length is None:
            return d_side, e_rho
        e_cap = self.axis if along >= 0.0 else -self.axis
        d_cap = abs(along) - 0.5 * self.length
        if d_side > 0.0 and d_cap > 0.0:  # beyond the rim: towards the closest rim point
            dist = math.hypot(d_side, d_cap)
            return dist, (d_side * e_rho + d_cap * e_cap) / dist
        if d_cap > d_side:
            return d_cap, e_cap.copy()
        return d_side, e_rho

    def __repr__(self) -> str:
        return (f"Cylinder(centre={self.centre.tolist()}, axis={self.axis.tolist()}, "
                f"radius={self.radius!r}, length={self.length!r})")


class Box(ContactSurface):
    """A solid rectangular box; the environment is inside it.

    Inside, the normal is that of the nearest face (the first axis of the box on a tie, the +
    face at the centre plane); outside, it points from the closest point of the box (a face,
    edge or corner) to the point.

    Args:
        centre: Centre, world frame [m], shape (3,).
        half_extents: Half sizes along the box's own axes [m], each ``> 0``.
        rotation: Rotation of the box's axes in the world (3x3, columns the box axes);
            identity when ``None``.
        reference_point: See :data:`~vicontrol.environment.surface.REFERENCE_POINT` [m].
    """

    name = "box"

    def __init__(self, centre, half_extents, rotation=None, reference_point=None):
        self.centre = frozen(vector3("centre", centre))
        h = vector3("half_extents", half_extents)
        if not np.all(h > 0.0):
            raise ParameterError("half_extents", h.tolist(), "three numbers > 0")
        self.half_extents = frozen(h)
        R = np.eye(3) if rotation is None else np.array(rotation, dtype=float)
        if R.shape != (3, 3) or not np.all(np.isfinite(R)) or not np.allclose(
                R.T @ R, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0.0:
            raise ParameterError("rotation", rotation, "a 3x3 rotation matrix (orthonormal, "
                                 "determinant +1)")
        self.rotation = frozen(R)
        self._set_reference(reference_point)

    @classmethod
    def from_config(cls, config) -> Box:
        """From a validated ``box`` section (``rpy`` [rad] gives the rotation)."""
        return cls(config["centre"], config["half_extents"],
                   pin.rpy.rpyToMatrix(*map(float, config["rpy"])), config["reference_point"])

    def distance_and_normal(self, p) -> tuple[float, np.ndarray]:
        local = self.rotation.T @ (np.asarray(p, dtype=float) - self.centre)
        q = np.abs(local) - self.half_extents
        sign = np.where(local >= 0.0, 1.0, -1.0)
        outside = np.maximum(q, 0.0)
        dist = math.sqrt(float(outside @ outside))
        if dist > 0.0:
            return dist, self.rotation @ (sign * outside / dist)
        axis = int(np.argmax(q))
        n_local = np.zeros(3)
        n_local[axis] = sign[axis]
        return float(q[axis]), self.rotation @ n_local

    def __repr__(self) -> str:
        return (f"Box(centre={self.centre.tolist()}, half_extents={self.half_extents.tolist()}, "
                f"rotation={self.rotation.tolist()})")


Sphere.SCHEMA = Section({
    "centre": Vector("centre of the ball", unit="m", length=3),
    "radius": Float("radius", unit="m", min=0.0, min_inclusive=False),
    "reference_point": REFERENCE_POINT,
}, "solid sphere (the environment is inside it)")

Cylinder.SCHEMA = Section({
    "centre": Vector("a point of the axis (the middle of a capped cylinder)", unit="m",
                     length=3),
    "axis": Vector("direction of the axis (normalised)", unit="-", length=3),
    "radius": Float("radius", unit="m", min=0.0, min_inclusive=False),
    "length": Float("length along the axis; null: infinite", unit="m", default=None, min=0.0,
                    min_inclusive=False),
    "reference_point": REFERENCE_POINT,
}, "solid circular cylinder, capped or infinite (the environment is inside it)")

Box.SCHEMA = Section({
    "centre": Vector("centre of the box", unit="m", length=3),
    "half_extents": Vector("half sizes along the box's axes", unit="m", length=3, min=0.0,
                           min_inclusive=False),
    "rpy": Vector("roll, pitch, yaw of the box's axes in the world (R = Rz(yaw) Ry(pitch) "
                  "Rx(roll))", unit="rad", length=3, default=[0.0, 0.0, 0.0]),
    "reference_point": REFERENCE_POINT,
}, "solid box (the environment is inside it)")
