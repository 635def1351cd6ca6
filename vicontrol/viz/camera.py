"""The camera of a scene: the automatic framing, or the scenario's fixed camera.

A mixin of :class:`~vicontrol.viz.scene.Scene`. The automatic camera frames the robot (along
the run once an animation is loaded), the drawn surface and the paths; it looks perpendicular
to a planar arm's plane of motion (:func:`~vicontrol.viz.geometry.default_view`) and, for a 3D
task on a surface, from above the surface across the force and the slide
(:func:`~vicontrol.viz.geometry.slide_view`). ``viz.camera`` (position and target, world axes)
overrides either part.
"""

from __future__ import annotations

import numpy as np

from vicontrol.exceptions import ParameterError
from vicontrol.viz.geometry import (
    default_view,
    framing,
    homogeneous,
    rotation_from_to,
    slide_view,
    up_from_gravity,
)
from vicontrol.viz.server import synced

#: Vertical field of view of meshcat's default camera [deg] (``PerspectiveCamera(75, ...)``).
CAMERA_FOV_DEG = 75.0


class CameraFraming:
    """The camera of a :class:`~vicontrol.viz.scene.Scene` (mixin)."""

    @synced
    def frame_camera(self, direction=None) -> None:
        """Place the camera to see the robot (at ``q0``, or along the run after an
        animation is loaded), the contact region and the paths.

        Args:
            direction: Direction from the scene's centre to the camera, world axes; default the
                constructor's ``camera_direction`` or an automatic choice.
        """
        m, d = self._viz.model, self._viz.data
        pts = []
        for q in self._frame_qs:
            pts.append(self._frame_position(q))
            pts.extend(np.array(d.oMi[j].translation) for j in range(m.njoints))
        pts.extend(self.surface_corners())
        if self._path_points.size:
            pts.extend(self._path_points[:: max(1, len(self._path_points) // 200)])
        center, dist = framing(np.array(pts), CAMERA_FOV_DEG)
        up = up_from_gravity(m.gravity.linear)
        fixed = self.camera or {}
        if fixed.get("target") is not None:
            center = fixed["target"]
        if fixed.get("position") is not None:
            direction = fixed["position"] - center
            dist = float(np.linalg.norm(direction))
        if direction is None:
            direction = self.camera_direction
        if direction is None:
            view = self._default_view(up)
        else:
            view = np.asarray(direction, float) / np.linalg.norm(direction)
        # meshcat's OrbitControls always look at the world origin with "up" world +z (three.js
        # y, undone by the fixed quarter turn of /Cameras/default/rotated); so the content
        # node /meshcat is turned ("up" against gravity onto +z) and shifted (the centre onto
        # the origin), and the camera is placed at `dist` along the turned `view`, in three.js
        # coordinates (x, z, -y).
        R_up = rotation_from_to(up, [0.0, 0.0, 1.0])
        scene_transform = homogeneous(R_up, -R_up @ center)
        self._vis.set_transform(scene_transform)
        cam = R_up @ (dist * view)
        self._vis["/Cameras/default"].set_transform(np.eye(4))
        self._vis["/Cameras/default/rotated/<object>"].set_property(
            "position", [float(cam[0]), float(cam[2]), float(-cam[1])])
        # meshcat's grid would lie at the scene's centre, not on a floor: hide it
        if not self._grid_hidden:
            self._vis["/Grid"].set_property("visible", False)
            self._grid_hidden = True
        # the axes at the robot's world origin
        self._vis["/Axes"].set_transform(scene_transform)
        self._camera = {"target": center, "position": center + dist * view, "up": up,
                        "scene_transform": scene_transform}

    def _default_view(self, up) -> np.ndarray:
        """The automatic camera direction: :func:`default_view` for a planar arm or free space,
        :func:`slide_view` across the main direction of the contact points otherwise."""
        translations = [a for a in self.robot.task_axes if not a.startswith("r")]
        if self.surface is None or len(translations) != 3:
            normal = None if self.surface is None else self.surface.normal
            return default_view(up, translations, normal)
        P = self._covered_points()
        P = P - P.mean(axis=0)
        P = P - np.outer(P @ self.surface.normal, self.surface.normal)  # in the plane
        slide = np.zeros(3)
        if P.shape[0] > 1 and np.ptp(P, axis=0).max() > 1e-3 * self.reach:
            slide = np.linalg.svd(P, full_matrices=False)[2][0]
        return slide_view(up, self.surface.normal, slide)


def checked_camera(camera) -> dict | None:
    """``camera`` ({"position", "target"}, each (3,) [m] or None) with numpy arrays.

    Raises:
        ParameterError: not a mapping of those keys, or a value is not 3 finite numbers, or
            the position equals the target.
    """
    if camera is None:
        return None
    if not isinstance(camera, dict) or set(camera) - {"position", "target"}:
        raise ParameterError("camera", camera, "a mapping with the keys position and target")
    out = {}
    for key in ("position", "target"):
        v = camera.get(key)
        if v is not None:
            a = np.asarray(v, float)
            if a.shape != (3,) or not np.all(np.isfinite(a)):
                raise ParameterError(f"camera.{key}", v, "3 finite numbers [m] or null")
            v = a
        out[key] = v
    if (out["position"] is not None and out["target"] is not None
            and np.allclose(out["position"], out["target"])):
        raise ParameterError("camera.position", camera["position"],
                             "a point other than camera.target")
    return out

