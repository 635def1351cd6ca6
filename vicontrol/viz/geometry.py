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
    a = np.asarray(a, float) / np.linalg.norm(a)
    b = np.asarray(b, float) / np.linalg.norm(b)
    v = np.cross(a, b)
    c = float(a @ b)
    if c < -1.0 + 1e-12:  # opposite: half turn about any axis orthogonal to a
        axis = np.cross(a, [1.0, 0.0, 0.0])
        if np.linalg.norm(axis) < 1e-6:
            axis = np.cross(a, [0.0, 1.0, 0.0])
        axis /= np.linalg.norm(axis)
        return 2.0 * np.outer(axis, axis) - np.eye(3)
    vx = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + vx + vx @ vx / (1.0 + c)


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
