"""The files of an ``example-robot-data`` arm, found without loading its meshes.

example-robot-data's loaders (``ROBOTS[name]()``) build a ``RobotWrapper`` with the visual and
collision geometry, which reads every mesh: 0.3 s for the UR5, 1 s for the Z1, most of the time
of building a scenario on those arms. vicontrol needs only the URDF text, the package folders,
the reference posture of the SRDF and the name of the last frame. For a loader that keeps
example-robot-data's own ``RobotLoader.__init__`` (every fixed-base arm of 5.0) these come from
the loader's class attributes, with the kinematic model alone
(``pinocchio.buildModelFromUrdf``) to read the posture; a loader with its own ``__init__`` is
run as it is. Each robot is looked up once per process (the files are package data).
"""

from __future__ import annotations

import functools
from os.path import join, normpath
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from vicontrol.exceptions import RobotLoadError, RobotSourceNotFound, suggest

__all__ = ["ExampleRobotFiles", "example_robot_files"]


class ExampleRobotFiles(NamedTuple):
    """What vicontrol takes from an example-robot-data robot."""

    #: The URDF text.
    urdf_xml: str
    #: Folders that ``package://`` URIs resolve against.
    package_dirs: tuple[str, ...]
    #: The SRDF reference posture (the neutral configuration without an SRDF).
    q0: np.ndarray
    #: The name of the last frame of the full model (often the tool, not always: give
    #: ``task_frame``).
    last_frame: str


def _loader_class(name: str):
    try:
        from example_robot_data.robots_loader import ROBOTS
    except ImportError as exc:  # pragma: no cover
        raise RobotLoadError(
            "example-robot-data loaders are missing: pip install example-robot-data-loaders"
        ) from exc
    if name not in ROBOTS:
        raise RobotSourceNotFound(
            f"unknown example-robot-data robot {name!r}{suggest(name, ROBOTS)}; known robots: "
            f"{', '.join(sorted(ROBOTS))}"
        )
    cls = ROBOTS[name]
    if cls.free_flyer:
        raise RobotLoadError(
            f"example-robot-data robot {name!r} has a floating base; vicontrol controls "
            "fixed-base arms (for example panda, ur5, ur10, z1, kinova, xarm7); to use its "
            f"URDF with the base fixed to the world, give its path as robot.urdf"
            f"{_urdf_path_hint(cls)}"
        )
    return cls


def _paths(cls) -> tuple[str, str]:
    """The folder a loader's files are under and its URDF's path, from its class attributes.

    Raises:
        OSError: example-robot-data does not find the folder (``getModelPath``).
    """
    from example_robot_data.utils import getModelPath

    relative = join(cls.path, cls.urdf_subpath, cls.urdf_filename)
    model_path = cls.model_path or getModelPath(relative)
    return model_path, join(model_path, relative)


def _urdf_path_hint(cls) -> str:
    """``": <path of the loader's URDF>"``, or ``""`` when it cannot be found."""
    try:
        return f": {normpath(_paths(cls)[1])}"
    except Exception:  # noqa: BLE001 - only a hint (getModelPath raises its own types)
        return ""


def _without_meshes(cls) -> ExampleRobotFiles:
    """The files of a loader that keeps ``RobotLoader.__init__``, from its class attributes."""
    from example_robot_data.utils import readParamsFromSrdf

    model_path, urdf_path = _paths(cls)
    model = pin.buildModelFromUrdf(urdf_path)
    q0 = pin.neutral(model)
    if cls.srdf_filename:
        srdf = join(model_path, cls.path, cls.srdf_subpath, cls.srdf_filename)
        q0 = readParamsFromSrdf(model, srdf, False, cls.has_rotor_parameters, cls.ref_posture)
    return ExampleRobotFiles(Path(urdf_path).read_text(encoding="utf-8"),
                             (join(model_path, "../.."), model_path),
                             np.asarray(q0, float), model.frames[len(model.frames) - 1].name)


def _with_loader(cls) -> ExampleRobotFiles:
    """The files of a loader with its own ``__init__``: the loader runs (meshes and all)."""
    loader = cls()
    model = loader.robot.model
    return ExampleRobotFiles(Path(loader.df_path).read_text(encoding="utf-8"),
                             (join(loader.model_path, "../.."), loader.model_path),
                             np.asarray(loader.robot.q0, float),
                             model.frames[len(model.frames) - 1].name)


@functools.cache
def _files(name: str) -> ExampleRobotFiles:
    from example_robot_data.utils import RobotLoader

    cls = _loader_class(name)
    plain = (cls.__init__ is RobotLoader.__init__ and cls.urdf_filename
             and not cls.sdf_filename)
    return _without_meshes(cls) if plain else _with_loader(cls)


def example_robot_files(name: str) -> ExampleRobotFiles:
    """The URDF text, package folders, reference posture and last frame of robot ``name``.

    Raises:
        RobotLoadError: The loaders are missing, the name is unknown (the message lists the
            known names) or the robot has a floating base.
    """
    files = _files(name)
    return files._replace(q0=files.q0.copy())
