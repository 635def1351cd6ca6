"""Contact surfaces: the boundary of the environment, with its signed distance and normal.

A :class:`ContactSurface` is the boundary of a solid environment. Its signed distance is
positive OUTSIDE the environment (in free space, where the robot lives) and negative inside it;
its normal at a point is the unit outward normal at the closest point of the surface (pointing
out of the environment, into free space). The penetration depth of a point is
``D = max(0, -signed_distance)`` and its rate ``D' = -(n . v)``.

The plane (:class:`Surface`) is the half-space behind its normal. The paper's wall at ``x = 1 m``
is ``Surface((1, 0, 0), (-1, 0, 0))``: the robot lives at ``x < 1`` and penetrates the wall when
``x > 1``. The curved surfaces (:mod:`vicontrol.environment.solids`,
:mod:`vicontrol.environment.mesh`) are convex solids the tool presses from outside.

Every surface also has a reference tangent plane, ``point`` and ``normal`` (for the plane: the
plane itself), used where one fixed normal is needed (the generators' force direction and surface
offset, the recorded normal force, the viewer); for a curved surface it is the tangent plane at
the surface point closest to a reference point (see :meth:`ContactSurface.tangent_plane`).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping

import numpy as np

from vicontrol.config.engine import Section, Vector
from vicontrol.exceptions import ParameterError


def vector3(name: str, value: object) -> np.ndarray:
    """``value`` as a finite float array of shape (3,).

    Raises:
        ParameterError: naming ``name``, when ``value`` is not a finite 3-vector.
    """
    try:
        arr = np.array(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError(name, value, "a finite 3-vector") from None
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ParameterError(name, value, "a finite 3-vector")
    return arr


def unit3(name: str, value: object) -> np.ndarray:
    """``value`` normalised to unit length.

    Raises:
        ParameterError: naming ``name``, when ``value`` is not a finite non-zero 3-vector.
    """
    n = vector3(name, value)
    length = math.sqrt(float(n @ n))
    if not length > 0.0 or not math.isfinite(length):
        raise ParameterError(name, value, "a finite 3-vector of non-zero length")
    return n / length


def frozen(arr: np.ndarray) -> np.ndarray:
    """``arr``, made read-only (the geometry of a surface never changes)."""
    arr.setflags(write=False)
    return arr


class ContactSurface(ABC):
    """The boundary of a solid environment.

    Attributes:
        name: Registry name (the scenario's ``environment.surface.type``).
        point: A point of the reference tangent plane, world frame [m], shape (3,).
        normal: Unit outward normal of the reference tangent plane, shape (3,).
    """

    name: str = "surface"
    point: np.ndarray
    normal: np.ndarray

    @abstractmethod
    def distance_and_normal(self, p) -> tuple[float, np.ndarray]:
        """Signed distance [m] of the world point ``p`` [m] (positive outside the environment)
        and the unit outward normal at the closest point of the surface, shape (3,)."""

    def signed_distance(self, p) -> float:
        """Signed distance of ``p`` [m] to the surface [m], positive outside the environment."""
        return self.distance_and_normal(p)[0]

    def normal_at(self, p) -> np.ndarray:
        """Unit outward normal at the surface point closest to ``p`` [m], shape (3,).

        (Named ``normal_at`` because ``normal`` is the reference tangent plane's normal.)
        """
        return self.distance_and_normal(p)[1]

    def closest_point(self, p) -> np.ndarray:
        """The surface point closest to ``p`` [m], ``p - signed_distance(p) normal_at(p)``."""
        d, n = self.distance_and_normal(p)
        return np.asarray(p, dtype=float) - d * n

    def penetration(self, p) -> float:
        """Penetration depth ``D = max(0, -signed_distance(p))`` [m]."""
        d = -self.signed_distance(p)
        return d if d > 0.0 else 0.0

    def penetration_rate(self, v, p=None) -> float:
        """Rate ``dD/dt = -(v . n)`` [m/s] of the depth of a point at ``p`` [m] moving at ``v``
        [m/s], ``n`` the outward normal at its closest surface point (``p`` is required except
        for a plane)."""
        if p is None:
            raise ParameterError("p", p, f"the point's position (a {self.name} has no single "
                                 "normal)")
        n = self.normal_at(p)
        return float(-(v[0] * n[0] + v[1] * n[1] + v[2] * n[2]))

    def tangent_plane(self, near) -> Surface:
        """The tangent plane at the surface point closest to ``near`` [m]."""
        d, n = self.distance_and_normal(vector3("near", near))
        return Surface(np.asarray(near, dtype=float) - d * n, n)

    def _set_reference(self, reference_point) -> None:
        """Set ``point`` and ``normal`` to the tangent plane at the surface point closest to
        ``reference_point`` [m] (the world origin when ``None``)."""
        near = np.zeros(3) if reference_point is None else vector3("reference_point",
                                                                   reference_point)
        plane = self.tangent_plane(near)
        self.point, self.normal = plane.point, plane.normal

    @classmethod
    def from_config(cls, config) -> ContactSurface:
        """From a validated section of this surface's ``type:`` (its keys other than ``type``
        are the constructor's arguments)."""
        return cls(**{k: v for k, v in config.items() if k != "type"})


#: The ``reference_point`` key shared by the curved surfaces' sections.
REFERENCE_POINT = Vector(
    "a world point near the contact (e.g. the first waypoint): the generators' force "
    "direction and surface offset, the direction of the sensed force and the viewer's plane "
    "are those of the tangent plane at the surface point closest to it, for the whole run "
    "(null: the world origin); the plant's contact always acts along the local normal",
    unit="m", length=3, default=None)


class Surface(ContactSurface):
    """A plane given by a point [m] and an outward normal (normalised on construction); the
    environment is the half-space behind the normal.

    Args:
        point: A point on the plane, world frame [m], shape (3,).
        normal: Normal pointing out of the environment, shape (3,); any non-zero length.

    Raises:
        ParameterError: ``point`` or ``normal`` is not a finite 3-vector, or ``normal`` is zero.
    """

    name = "plane"
    __slots__ = ("point", "normal", "_px", "_py", "_pz", "_nx", "_ny", "_nz")

    def __init__(self, point, normal):
        p = vector3("point", point)
        n = unit3("normal", normal)
        self.point = frozen(p)
        self.normal = frozen(n)
        self._px, self._py, self._pz = (float(c) for c in p)
        self._nx, self._ny, self._nz = (float(c) for c in n)

    @classmethod
    def from_config(cls, config) -> Surface:
        """The surface of a scenario's ``environment.surface`` section (also in a saved run).

        Args:
            config: A mapping with ``point`` [m] and ``normal`` (each a 3-vector, world frame);
                other keys are ignored.

        Raises:
            ParameterError: ``config`` is not a mapping with both keys, or a value is not a
                valid 3-vector (see the constructor).
        """
        missing = ([key for key in ("point", "normal") if key not in config]
                   if isinstance(config, Mapping) else ["point", "normal"])
        if missing:
            raise ParameterError("surface", config, "a mapping with the keys 'point' and "
                                 f"'normal' (missing: {', '.join(map(repr, missing))})")
        return cls(config["point"], config["normal"])

    def signed_distance(self, p) -> float:
        """Signed distance ``(p - point) . normal`` [m], positive outside the environment."""
        return float(
            (p[0] - self._px) * self._nx
            + (p[1] - self._py) * self._ny
            + (p[2] - self._pz) * self._nz
        )

    def distance_and_normal(self, p) -> tuple[float, np.ndarray]:
        return self.signed_distance(p), self.normal

    def normal_at(self, p) -> np.ndarray:
        return self.normal

    def penetration_rate(self, v, p=None) -> float:
        """Rate ``dD/dt = -(v . normal)`` [m/s] of the depth for a point moving at ``v`` [m/s]
        (``p`` is ignored: the normal is the same everywhere)."""
        return float(-(v[0] * self._nx + v[1] * self._ny + v[2] * self._nz))

    def tangent_plane(self, near=None) -> Surface:
        """The plane itself."""
        return self

    def __repr__(self) -> str:
        return f"Surface(point={self.point.tolist()}, normal={self.normal.tolist()})"


#: The plane under its registry name.
Plane = Surface

Surface.SCHEMA = Section({
    "point": Vector("a point of the plane", unit="m", length=3),
    "normal": Vector("normal pointing out of the environment", unit="-", length=3),
}, "contact plane: the environment is the half-space behind the normal (the default type)")
