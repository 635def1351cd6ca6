"""The contact surface drawn as a slab: a rectangle of the plane over the run's contact points.

A mixin of :class:`~vicontrol.viz.scene.Scene` (it uses the scene's robot, surface, sizes and
meshcat handles). The rectangle (:func:`~vicontrol.viz.geometry.plane_rectangle`) covers the
recorded task positions in contact (a replay, :meth:`SurfaceSlab.set_contact_points`) or the
desired path's points on or behind the surface (a live view), plus a margin, and is clipped at
the robot's base (the world origin). The slab's outer face is the plane; its thickness lies
inside the environment.
"""

from __future__ import annotations

import numpy as np

from vicontrol.viz.geometry import (
    homogeneous,
    plane_rectangle,
    rotation_from_to,
    up_from_gravity,
)
from vicontrol.viz.server import synced

#: Colour of the slab (0xRRGGBB) and its opacity [-].
COLOR_SURFACE = 0x4F8FD0
SURFACE_OPACITY = 0.25
#: Scene path of the slab (under meshcat's root ``/meshcat``).
SURFACE_NODE = "surface"
#: Distance kept between the slab and the robot's base, as a fraction of the reach [-].
CLEARANCE_PER_REACH = 0.05


class SurfaceSlab:
    """The slab of a :class:`~vicontrol.viz.scene.Scene` (mixin).

    Attributes:
        surface_rectangle: The drawn rectangle (``{"center", "u", "v", "half"}``, see
            :func:`~vicontrol.viz.geometry.plane_rectangle`), or ``None`` without a surface.
    """

    def _covered_points(self) -> np.ndarray:
        """The points the slab must cover: the contact points given, else the desired path's
        points on or behind the surface, else the whole desired path, else the task frame at
        q0."""
        if self._contact_points.size:
            return self._contact_points
        P = self._desired_points
        if P.size:
            behind = P[(P - self.surface.point) @ self.surface.normal <= 0.0]
            return behind if behind.size else P
        return self._base3[None, :]

    def _place_surface(self) -> None:
        """Draw the slab: the rectangle of the plane over :meth:`_covered_points` plus the
        margin, clipped at the robot's base
        (:func:`~vicontrol.viz.geometry.plane_rectangle`), outer face on the
        plane. A curved surface (sphere, cylinder, box, convex mesh) is drawn as it is."""
        s = self.surface
        if s is None:
            return
        solid = solid_geometry(s, self._mg, self.reach)
        if solid is not None:
            if not getattr(self, "_solid_drawn", False):
                geometry, transform = solid
                self._vis[SURFACE_NODE].set_object(
                    geometry, self._mg.MeshLambertMaterial(
                        color=COLOR_SURFACE, opacity=SURFACE_OPACITY, transparent=True))
                self._vis[SURFACE_NODE].set_transform(transform)
                self._solid_drawn = True
            return
        P = self._covered_points()
        margin = self.surface_margin
        if P.shape[0] == 1 and not self._contact_points.size:
            margin = max(margin, 0.5 * self.surface_size)  # nothing known yet: a square
        up = up_from_gravity(self.robot.model.gravity.linear)
        rect = plane_rectangle(s.point, s.normal, P, np.zeros(3), up, margin,
                               CLEARANCE_PER_REACH * self.reach)
        if self.surface_rectangle is None or any(
                not np.allclose(rect[k], self.surface_rectangle[k]) for k in rect):
            mg = self._mg
            self._vis[SURFACE_NODE].set_object(
                mg.Box([2.0 * rect["half"][0], 2.0 * rect["half"][1], self.surface_thickness]),
                mg.MeshLambertMaterial(color=COLOR_SURFACE, opacity=SURFACE_OPACITY,
                                       transparent=True))
            R = np.column_stack([rect["u"], rect["v"], s.normal])
            self._vis[SURFACE_NODE].set_transform(
                homogeneous(R, rect["center"] - 0.5 * self.surface_thickness * s.normal))
        self.surface_rectangle = rect

    def surface_corners(self) -> np.ndarray:
        """The four corners of the drawn surface rectangle, world axes [m], shape (4, 3); for a
        sphere or a box no larger than the reach, the points that bound it (the camera frames
        the whole ball: the UR5's was cut off at the bottom); empty otherwise."""
        s = self.surface
        name = getattr(s, "name", "plane")
        if name == "sphere" and s.radius <= self.reach:
            return np.asarray(s.centre) + s.radius * np.vstack([np.eye(3), -np.eye(3)])
        if name == "box" and np.linalg.norm(s.half_extents) <= self.reach:
            signs = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)])
            return np.asarray(s.centre) + (signs * np.asarray(s.half_extents)) @ np.asarray(
                s.rotation).T
        r = self.surface_rectangle
        if r is None:
            return np.zeros((0, 3))
        hu, hv = r["half"][0] * r["u"], r["half"][1] * r["v"]
        return np.array([r["center"] + a * hu + b * hv
                         for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))])

    @synced
    def set_contact_points(self, X) -> None:
        """Make the slab cover these task positions (N, m) of the run (the recorded task-frame
        positions in contact), plus the margin."""
        P = self._embed(X)
        self._contact_points = P[np.all(np.isfinite(P), axis=1)]
        self._place_surface()


def solid_geometry(surface, mg, reach: float):
    """``(meshcat geometry, 4x4 transform)`` of a curved surface drawn as it is: a sphere, a
    cylinder (meshcat's axis is y; an infinite one is drawn two reaches long), a box, a convex
    mesh (its vertices are in world axes); ``None`` for a plane."""
    name = getattr(surface, "name", "plane")
    if name == "sphere":
        return mg.Sphere(surface.radius), homogeneous(None, surface.centre)
    if name == "cylinder":
        length = 2.0 * reach if surface.length is None else surface.length
        R = rotation_from_to(np.array([0.0, 1.0, 0.0]), surface.axis)
        return mg.Cylinder(length, surface.radius), homogeneous(R, surface.centre)
    if name == "box":
        return (mg.Box(list(2.0 * np.asarray(surface.half_extents))),
                homogeneous(surface.rotation, surface.centre))
    if name == "mesh":
        return (mg.TriangularMeshGeometry(np.asarray(surface.vertices),
                                          np.asarray(surface.faces)), homogeneous())
    return None
