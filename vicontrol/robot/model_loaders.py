"""The constructors of :class:`~vicontrol.robot.model.RobotModel`: from a URDF file, URDF text,
an ``example-robot-data`` name or either (:meth:`RobotModelLoaders.load`).

They load through :mod:`vicontrol.robot.loading` and build the model from the
:class:`~vicontrol.robot.loading.LoadedRobot` (:meth:`RobotModelLoaders.from_loaded`).
"""

from __future__ import annotations

import os

from vicontrol.exceptions import RobotLoadError
from vicontrol.robot.loading import (
    URDF_FILE,
    LoadedRobot,
    load_example_robot,
    load_urdf_file,
    load_urdf_string,
    resolve_robot_source,
)

__all__ = ["RobotModelLoaders"]


class RobotModelLoaders:
    """The class methods that build a :class:`~vicontrol.robot.model.RobotModel` (a mixin)."""

    @classmethod
    def from_loaded(cls, loaded: LoadedRobot, task_frame: str | None = None,
                    task_axes=("x", "y", "z"), gravity=None):
        """Build from a :class:`~vicontrol.robot.loading.LoadedRobot` (``task_frame`` defaults
        to its ``default_task_frame``)."""
        if task_frame is None:
            task_frame = loaded.default_task_frame
        return cls(
            loaded.model,
            task_frame,
            task_axes,
            gravity,
            urdf_xml=loaded.urdf_xml,
            package_dirs=loaded.package_dirs,
            source=loaded.source,
            q0=loaded.q0,
            locked_joints=loaded.locked_joints,
            warnings=loaded.warnings,
            mimic_joints=loaded.mimic_joints,
        )

    @classmethod
    def from_urdf_string(cls, xml: str, task_frame: str, task_axes=("x", "y", "z"),
                         gravity=None, **load_kwargs):
        """Build from URDF text (see the class for the arguments). ``load_kwargs`` are the
        keywords of :func:`~vicontrol.robot.loading.load_urdf_string`: ``package_dirs``,
        ``source``, ``locked_joints``, ``q0`` and ``base_dir`` (the URDF's folder, searched
        first for relative mesh names).

        The joints are checked first (:func:`~vicontrol.robot.urdf_checks.check_urdf`): bad
        limits or axes raise :class:`RobotLoadError` naming the joint; a mesh that cannot be
        found adds a warning to ``warnings``. What urdfdom prints on a failure becomes the
        message instead of going to stderr (:func:`~vicontrol.robot.loading.load_urdf_string`).
        """
        loaded = load_urdf_string(xml, **load_kwargs)
        return cls.from_loaded(loaded, task_frame, task_axes, gravity)

    @classmethod
    def from_urdf(cls, path: str | os.PathLike, task_frame: str, task_axes=("x", "y", "z"),
                  gravity=None, *, package_dirs=(), locked_joints=None, q0=None):
        """Build from a URDF file. ``package_dirs`` defaults to the file's folder and every
        folder above it, nearest first (so ``package://<pkg>/meshes/...`` resolves for
        ``<pkg>/<file>``, the ROS layout ``<pkg>/urdf/<file>`` and a package further up)."""
        loaded = load_urdf_file(path, package_dirs=package_dirs, locked_joints=locked_joints,
                                q0=q0)
        return cls.from_loaded(loaded, task_frame, task_axes, gravity)

    @classmethod
    def from_example_robot_data(cls, name: str, task_frame: str | None = None,
                                task_axes=("x", "y", "z"), gravity=None, *,
                                locked_joints=None):
        """Build from an ``example-robot-data`` robot name (``panda``, ``ur5``, ...).

        ``task_frame`` defaults to the last frame of the model (often the tool, not always:
        baxter's is a sonar ring; give it).
        """
        loaded = load_example_robot(name, locked_joints=locked_joints)
        return cls.from_loaded(loaded, task_frame, task_axes, gravity)

    @classmethod
    def load(cls, source: str | os.PathLike, task_frame: str | None = None,
             task_axes=("x", "y", "z"), gravity=None, **kwargs):
        """Build from a URDF path or an example-robot-data name, told apart by
        :func:`~vicontrol.robot.loading.resolve_robot_source` (a path contains a slash, ends in
        ``.urdf`` or exists). ``task_frame`` is required for a URDF file; ``kwargs`` go to
        :meth:`from_urdf` or :meth:`from_example_robot_data`."""
        kind, s = resolve_robot_source(source)
        if kind == URDF_FILE:
            if task_frame is None:
                raise RobotLoadError(f"{s}: task_frame is required for a URDF file")
            return cls.from_urdf(s, task_frame, task_axes, gravity, **kwargs)
        return cls.from_example_robot_data(s, task_frame, task_axes, gravity, **kwargs)
