"""What the scene needs from the robot model: its visual geometry and its size.

The size (:func:`robot_reach`) sets the drawn sizes of the marker, the force arrow, the slab and
the margins, so a 2 m arm and a 0.9 m one are drawn alike.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

from vicontrol.exceptions import RobotLoadError
from vicontrol.robot.model import RobotModel

#: The smallest reach used for drawing [m] (a model with no links at all).
MIN_REACH = 0.1


def without_missing_meshes(robot: RobotModel) -> str:
    """The robot's URDF without the visuals whose mesh cannot be found (each one is a warning
    of the robot already, see :func:`vicontrol.robot.urdf_checks.check_urdf`)."""
    from vicontrol.robot.urdf_checks import resolve_mesh

    root = ET.fromstring(robot.urdf_xml)
    src = Path(robot.source)
    base_dir = src.parent if src.is_file() else None
    dropped = False
    for link in root.findall("link"):
        for visual in link.findall("visual"):
            mesh = visual.find("geometry/mesh")
            if mesh is None:
                continue
            name = (mesh.get("filename") or "").strip()
            if resolve_mesh(name, robot.package_dirs, base_dir)[0] is None:
                link.remove(visual)
                dropped = True
    return ET.tostring(root, encoding="unicode") if dropped else robot.urdf_xml


def visual_model(robot: RobotModel) -> pin.GeometryModel:
    """The visual geometry of ``robot`` (empty without URDF text; missing meshes left out).

    Raises:
        RobotLoadError: pinocchio cannot load the visual geometry.
    """
    if robot.urdf_xml is None:
        return pin.GeometryModel()
    try:
        return pin.buildGeomFromUrdfString(robot.model, without_missing_meshes(robot),
                                           pin.GeometryType.VISUAL,
                                           package_dirs=list(robot.package_dirs))
    except Exception as exc:  # pinocchio raises ValueError/RuntimeError with C++ text
        raise RobotLoadError(
            f"{robot.source}: could not load the visual geometry (searched "
            f"{list(robot.package_dirs)} for package:// meshes): {exc}") from None


def robot_reach(robot: RobotModel) -> float:
    """The robot's size for drawing: the sum of its link lengths [m].

    That is the length of every joint's offset from its parent joint plus the task frame's
    offset from its joint: the reach of the arm stretched out (an upper bound of it). At least
    :data:`MIN_REACH`.
    """
    m = robot.model
    total = sum(float(np.linalg.norm(m.jointPlacements[j].translation))
                for j in range(1, m.njoints))
    total += float(np.linalg.norm(m.frames[robot.frame_id].placement.translation))
    return max(MIN_REACH, total)
