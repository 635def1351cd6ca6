"""Rotations, homogeneous transforms and the camera placement used to draw a scene.

Pure numpy: no meshcat, no pinocchio. Points and directions are in world axes [m].
"""

from __future__ import annotations

import math

import numpy as np

#: Unit vector along +y: the axis of three.js cylinders, hence of the drawn force arrow.
UNIT_Y = np.array([0.0, 1.0, 0.0])


def rotation_from_to(a, b) -> np.ndarray:
    """The smallest rotation taking unit vector ``a`` to unit vector ``b``.

    Args:
        a: Start direction, shape (3,); any non-zero length.
        b: Target direction, shape (3,); any non-zero length.

    Returns:
        The rotation matrix, shape (3, 3) (a half turn when ``a`` and ``b`` are opposite).
    """
    from vicontrol.trajectory.orientation import smallest_rotation

    a = np.asarray(a, float) / np.linalg.norm(a)
    b = np.asarray(b, float) / np.linalg.norm(b)
    if float(a @ b) < -1.0 + 1e-12:  # opposite: half turn about any axis orthogonal to a
        axis = np.cross(a, [1.0, 0.0, 0.0])
        if np.linalg.norm(axis) < 1e-6:
            axis = np.cross(a, [0.0, 1.0, 0.0])
        axis /= np.linalg.norm(axis)
        return 2.0 * np.outer(axis, axis) - np.eye(3)
    return smallest_rotation(a, b)


def homogeneous(R=None, p=None) -> np.ndarray:
    """The 4x4 transform of rotation ``R`` (default identity) and translation ``p`` [m]."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = p
    return T


def up_from_gravity(gravity) -> np.ndarray:
    """The unit "up" direction, against ``gravity`` [m/s^2]; world +z without gravity."""
    g = np.asarray(gravity, float)
    return -g / np.linalg.norm(g) if np.linalg.norm(g) > 1e-9 else np.array([0.0, 0.0, 1.0])


def default_view(up, task_axes, normal=None) -> np.ndarray:
    """A camera direction: perpendicular to a planar arm's plane of motion (or beside the
    contact), tilted up and towards the outer side of the surface.

    Args:
        up: Unit "up" direction, shape (3,).
        task_axes: The task axes of the robot (``"xy"``, ``"xyz"``, ...).
        normal: Outward unit normal of the contact surface, or ``None`` without one.

    Returns:
        The unit direction from the scene's centre to the camera, shape (3,).
    """
    n = None if normal is None else np.asarray(normal, float)
    base = None
    if len(task_axes) == 2:
        k = [i for i, a in enumerate("xyz") if a not in task_axes][0]
        base = np.eye(3)[k]
    elif n is not None:
        side = np.cross(up, n)
        if np.linalg.norm(side) > 1e-6:
            base = side / np.linalg.norm(side)
    if base is None or abs(float(base @ up)) > 0.99:
        side = np.cross(up, [1.0, 0.0, 0.0])
        if np.linalg.norm(side) < 1e-6:
            side = np.cross(up, [0.0, 1.0, 0.0])
        base = -side / np.linalg.norm(side) + 0.5 * np.cross(side, up) / np.linalg.norm(side)
    v = base / np.linalg.norm(base) + (0.4 if len(task_axes) == 3 else 0.25) * up
    if n is not None:
        v = v + 0.35 * n
    return v / np.linalg.norm(v)


def framing(points, fov_deg: float) -> tuple[np.ndarray, float]:
    """Centre of ``points`` (N, 3) and the camera distance [m] that shows them all.

    Args:
        points: Points to keep in view, shape (N, 3) [m].
        fov_deg: Vertical field of view of the camera [deg].

    Returns:
        ``(center, distance)``: the middle of the points' bounding box and the distance at which
        a sphere around them (radius at least 0.3 m) fills the view with a 25 % margin.
    """
    P = np.asarray(points, float)
    center = 0.5 * (P.min(axis=0) + P.max(axis=0))
    radius = max(0.3, float(np.max(np.linalg.norm(P - center, axis=1))))
    return center, 1.25 * radius / math.sin(math.radians(fov_deg) / 2.0)


def plane_axes(normal, up) -> tuple[np.ndarray, np.ndarray]:
    """Two unit in-plane axes ``(u, v)`` of a plane with unit ``normal``: ``u`` the steepest
    direction up the plane (any in-plane direction on a level plane), ``v = normal x u``."""
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    u = np.asarray(up, float) - float(np.asarray(up, float) @ n) * n
    if np.linalg.norm(u) < 1e-6:  # a level plane (floor or ceiling)
        u = np.cross(n, [1.0, 0.0, 0.0])
        if np.linalg.norm(u) < 1e-6:
            u = np.cross(n, [0.0, 1.0, 0.0])
    u = u / np.linalg.norm(u)
    return u, np.cross(n, u)


def plane_rectangle(point, normal, points, base, up, margin: float,
                    clearance: float) -> dict:
    """The rectangle of a plane that covers the projections of ``points`` plus ``margin``,
    clipped so that it does not reach below the robot's base nor through it.

    * Below the base: on a plane that is not level, the lower edge (along the plane's "up"
      axis ``u``) is raised to the height of ``base`` when every point lies above it.
    * Through the base: when the base's projection lies within ``clearance`` of the plane and
      inside the rectangle, the edge nearest to it is moved to ``clearance`` beyond it (never
      past a point).

    Args:
        point: A point of the plane, shape (3,) [m].
        normal: Outward unit normal, shape (3,).
        points: Points to cover, shape (N, 3) [m], N >= 1 (projected on the plane).
        base: The robot's base (world origin of its first joint), shape (3,) [m].
        up: Unit "up" direction, shape (3,).
        margin: Added on every side [m].
        clearance: Distance kept from the base [m].

    Returns:
        ``{"center", "u", "v", "half"}``: the centre on the plane (3,), the in-plane unit axes
        and the half side lengths ``(along u, along v)`` [m].
    """
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    u, v = plane_axes(n, up)
    base = np.asarray(base, float)
    origin = base - float((base - np.asarray(point, float)) @ n) * n  # base on the plane
    P = np.asarray(points, float).reshape(-1, 3) - origin
    a, b = P @ u, P @ v
    lo = np.array([a.min() - margin, b.min() - margin])
    hi = np.array([a.max() + margin, b.max() + margin])
    up = np.asarray(up, float)
    rise = float(u @ up)  # height gained per metre along u
    if rise > 1e-6:
        level = -float((origin - base) @ up) / rise  # u-coordinate at the base's height
        if a.min() >= level:
            lo[0] = max(lo[0], level)
    if abs(float((base - origin) @ n)) < clearance and np.all(lo < 0.0) and np.all(hi > 0.0):
        gaps = [(-lo[0], 0, "lo"), (hi[0], 0, "hi"), (-lo[1], 1, "lo"), (hi[1], 1, "hi")]
        for _, k, side in sorted(gaps):
            c = (a, b)[k]
            if side == "lo" and c.min() >= clearance:
                lo[k] = clearance
                break
            if side == "hi" and c.max() <= -clearance:
                hi[k] = -clearance
                break
    mid = 0.5 * (lo + hi)
    return {"center": origin + mid[0] * u + mid[1] * v, "u": u, "v": v,
            "half": 0.5 * (hi - lo)}


def slide_view(up, normal, slide) -> np.ndarray:
    """A camera direction for a 3D task on a contact surface: from above the surface's outer
    side, across both the force (along the normal) and the slide (along ``slide``), so that
    neither is seen end-on.

    The direction is ``0.6 u + 0.5 n + 0.9 s`` normalised, with ``u`` the plane's "up" axis
    (:func:`plane_axes`), ``n`` the normal and ``s`` the slide (sign chosen so that its
    components sum to >= 0).

    Args:
        up: Unit "up" direction, shape (3,).
        normal: Outward unit normal of the surface, shape (3,).
        slide: Main in-plane direction of the motion along the surface, shape (3,) (any
            length; zero when there is none: the plane's second axis is used).

    Returns:
        The unit direction from the scene's centre to the camera, shape (3,).
    """
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    u, v_axis = plane_axes(n, up)
    s = np.asarray(slide, float)
    s = v_axis if np.linalg.norm(s) < 1e-9 else s / np.linalg.norm(s)
    if s.sum() < 0.0:
        s = -s
    v = 0.6 * u + 0.5 * n + 0.9 * s
    return v / np.linalg.norm(v)
