"""Robot descriptions to Pinocchio models: URDF files, URDF text and example-robot-data names.

:func:`resolve_robot_source` is the one rule that tells a URDF path from an example-robot-data
name. :func:`load_urdf_file`, :func:`load_urdf_string` and :func:`load_example_robot` check the
URDF (:func:`~vicontrol.robot.urdf_checks.check_urdf`), build the Pinocchio model, lock the
joints asked for (:func:`~vicontrol.robot.locking.lock_joints`) and return a
:class:`LoadedRobot`, from which :class:`~vicontrol.robot.model.RobotModel` is built.
:func:`apply_gravity` sets the gravity vector of a model.

Locked and mimic joints: :mod:`vicontrol.robot.locking`.

Every failure raises :class:`~vicontrol.exceptions.RobotLoadError` (or
:class:`~vicontrol.exceptions.FrameNotFound` for a locked joint that does not exist).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from vicontrol.exceptions import RobotLoadError, RobotSourceNotFound
from vicontrol.robot.locking import MimicJoint, lock_joints, mimic_joints
from vicontrol.robot.mass_checks import check_moving_mass
from vicontrol.robot.urdf_checks import check_urdf

__all__ = [
    "ROBOT_NAME",
    "URDF_FILE",
    "LoadedRobot",
    "RobotSource",
    "apply_gravity",
    "example_robot_names",
    "load_example_robot",
    "load_urdf_file",
    "load_urdf_string",
    "parse_urdf_xml",
    "read_urdf_file",
    "resolve_robot_source",
]

#: :attr:`RobotSource.kind` of a URDF file path.
URDF_FILE = "urdf_file"
#: :attr:`RobotSource.kind` of an example-robot-data robot name (``panda``, ``ur5``, ...).
ROBOT_NAME = "robot_name"


class RobotSource(NamedTuple):
    """What a robot text names, as decided by :func:`resolve_robot_source`.

    Attributes:
        kind: :data:`URDF_FILE` or :data:`ROBOT_NAME`.
        value: The path or the name, as given (as a string).
    """

    kind: str
    value: str


def resolve_robot_source(source: str | os.PathLike) -> RobotSource:
    """Tell a URDF path from an example-robot-data name.

    A text is a URDF file path when it contains a path separator (``/`` or the system's),
    ends in ``.urdf`` or names an existing file or folder (relative to the working directory);
    anything else is a robot name. Relative paths are not resolved here.

    Args:
        source: A URDF path or an example-robot-data robot name.

    Returns:
        The kind (:data:`URDF_FILE` or :data:`ROBOT_NAME`) and the text.
    """
    s = str(source)
    is_path = "/" in s or os.sep in s or s.endswith(".urdf") or os.path.exists(s)
    return RobotSource(URDF_FILE if is_path else ROBOT_NAME, s)


class LoadedRobot(NamedTuple):
    """A Pinocchio model built from a robot description, with what was learnt while loading.

    Attributes:
        model: The Pinocchio model (locked joints already removed).
        urdf_xml: The URDF text the model came from.
        package_dirs: Folders searched for ``package://`` meshes.
        source: A human-readable name of where the model came from.
        q0: Reference joint positions of the remaining joints [rad or m], or ``None``.
        locked_joints: Joints removed from the model, with their position [rad or m].
        warnings: Warnings found while loading (meshes that cannot be found, ...).
        default_task_frame: The frame to use when none is given (example-robot-data: the last
            frame of the model), or ``None``.
        mimic_joints: Mimicking joints (locked out of ``model``), follower -> rule.
    """

    model: pin.Model
    urdf_xml: str
    package_dirs: tuple[str, ...]
    source: str
    q0: np.ndarray | None
    locked_joints: dict[str, float] | None
    warnings: list[str]
    default_task_frame: str | None = None
    mimic_joints: dict[str, MimicJoint] | None = None


def read_urdf_file(path: Path) -> str:
    """The text of the URDF file ``path``, or :class:`RobotLoadError` if it is not a file."""
    if not path.exists():
        raise RobotSourceNotFound(f"URDF file not found: {path}")
    if not path.is_file():
        raise RobotSourceNotFound(f"URDF path is not a file: {path}")
    return path.read_text(encoding="utf-8", errors="replace")


def parse_urdf_xml(xml: str, source: str) -> ET.Element:
    """Parse URDF text, turning XML errors into a :class:`RobotLoadError` with the line."""
    try:
        root = ET.fromstring(xml)
    except ET.ParseError as exc:
        line, col = exc.position
        raise RobotLoadError(
            f"malformed URDF {source}: XML error at line {line}, column {col}: {exc}"
        ) from None
    if root.tag != "robot":
        raise RobotLoadError(
            f"malformed URDF {source}: root element is <{root.tag}>, expected <robot>")
    return root


@contextlib.contextmanager
def _captured_stderr(lines: list[str]):
    """Collect what C++ code (urdfdom) writes to file descriptor 2 into ``lines``."""
    try:
        fd = os.dup(2)
    except OSError:  # pragma: no cover - no stderr at all
        yield
        return
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        try:
            os.dup2(tmp.fileno(), 2)
            yield
        finally:
            os.dup2(fd, 2)
            os.close(fd)
            tmp.seek(0)
            lines.extend(ln.strip() for ln in tmp.read().decode("utf-8", "replace").splitlines()
                         if ln.strip())


def _urdfdom_cause(lines: list[str]) -> str:
    """The first error urdfdom printed (``"Error:   joint [j1]: ..."``), or ``""``."""
    for ln in lines:
        if ln.startswith("Error:"):
            return ln[len("Error:"):].strip()
    return ""


def example_robot_names() -> list[str]:
    """Names accepted by :func:`load_example_robot` (and ``RobotModel.from_example_robot_data``)."""
    try:
        from example_robot_data.robots_loader import ROBOTS
    except ImportError:  # pragma: no cover - dependency of the package
        return []
    return sorted(ROBOTS)


def load_urdf_string(
    xml: str,
    *,
    package_dirs=(),
    source: str = "<urdf string>",
    locked_joints: dict[str, float] | None = None,
    q0=None,
    base_dir: str | os.PathLike | None = None,
) -> LoadedRobot:
    """Build the Pinocchio model of URDF text.

    The joints are checked first (:func:`~vicontrol.robot.urdf_checks.check_urdf`): bad
    limits or axes raise :class:`RobotLoadError` naming the joint; a mesh that cannot be
    found adds a warning. What urdfdom prints on a failure becomes the message instead of
    going to stderr. Once the joints are locked, a moving joint that moves no mass (a
    singular joint-space inertia) raises :class:`RobotLoadError` naming the joint
    (:func:`~vicontrol.robot.mass_checks.check_moving_mass`).

    Args:
        xml: The URDF text.
        package_dirs: Folders searched for ``package://`` meshes.
        source: A human-readable name of where the text came from, used in messages.
        locked_joints: Joint name -> position [rad or m] of joints to remove from the model.
        q0: Reference joint positions of the full model [rad or m], or ``None`` (neutral).
        base_dir: The URDF's folder, searched first for relative mesh names.

    Returns:
        The model and what :class:`~vicontrol.robot.model.RobotModel` keeps of the loading.
    """
    root = parse_urdf_xml(xml, source)
    warnings = check_urdf(root, source, package_dirs, base_dir)
    printed: list[str] = []
    try:
        with _captured_stderr(printed):
            model = pin.buildModelFromXML(xml)
    except Exception as exc:  # pinocchio raises ValueError/RuntimeError with C++ text
        cause = _urdfdom_cause(printed) or str(exc).strip()
        raise RobotLoadError(f"Pinocchio could not build {source}: {cause}") from None
    full_q0 = None if q0 is None else np.asarray(q0, float)
    mimics = {k: m for k, m in mimic_joints(root, source).items()
              if k not in (locked_joints or {})}
    to_lock = dict(locked_joints or {})
    if mimics:
        q_ref = pin.neutral(model) if full_q0 is None else full_q0
        for follower, rule in mimics.items():
            leader = model.joints[model.getJointId(rule.leader)]
            lead = (to_lock[rule.leader] if rule.leader in to_lock else
                    float(np.arctan2(q_ref[leader.idx_q + 1], q_ref[leader.idx_q]))
                    if leader.nq == 2 else float(q_ref[leader.idx_q]))
            to_lock[follower] = rule.multiplier * lead + rule.offset
    if to_lock:
        model, full_q0 = lock_joints(model, to_lock, source, full_q0)
    check_moving_mass(model, full_q0, source,
                      {j.get("name"): j.get("type") for j in root.findall("joint")})
    return LoadedRobot(model, xml, tuple(package_dirs), source, full_q0, locked_joints, warnings,
                       mimic_joints=mimics or None)


def load_urdf_file(path: str | os.PathLike, *, package_dirs=(), locked_joints=None,
                   q0=None) -> LoadedRobot:
    """Build the Pinocchio model of a URDF file (see :func:`load_urdf_string`).

    ``package_dirs`` defaults to the file's folder and every folder above it, nearest first
    (so ``package://<pkg>/meshes/...`` resolves for ``<pkg>/<file>``, the ROS layout
    ``<pkg>/urdf/<file>`` and a package deeper in its tree: example-robot-data's
    ``package://example-robot-data/robots/...`` from a file under ``share/example-robot-data``).
    """
    p = Path(path)
    xml = read_urdf_file(p)
    dirs = tuple(package_dirs) or tuple(str(d) for d in p.absolute().parents)
    return load_urdf_string(xml, package_dirs=dirs, source=str(p), locked_joints=locked_joints,
                            q0=q0, base_dir=p.parent)


def load_example_robot(name: str, *, locked_joints=None) -> LoadedRobot:
    """Build the Pinocchio model of an ``example-robot-data`` robot (``panda``, ``ur5``, ...).

    ``q0`` is the robot's reference posture and ``default_task_frame`` the last frame of its
    full model (often the tool, not always: give ``task_frame``).

    Raises:
        RobotLoadError: When the loaders are missing, the name is unknown (the message lists
            the known names) or the robot has a floating base.
    """
    from vicontrol.robot.example_robots import example_robot_files

    files = example_robot_files(name)
    loaded = load_urdf_string(files.urdf_xml, package_dirs=files.package_dirs,
                              source=f"example-robot-data:{name}", locked_joints=locked_joints,
                              q0=files.q0)
    return loaded._replace(default_task_frame=files.last_frame)


def apply_gravity(model: pin.Model, gravity: np.ndarray | list[float]) -> None:
    """Set the gravity vector of ``model`` (in place) [m/s^2, world axes].

    Raises:
        RobotLoadError: ``gravity`` is not 3 finite numbers.
    """
    g = np.asarray(gravity, dtype=float)
    if g.shape != (3,) or not np.all(np.isfinite(g)):
        raise RobotLoadError(f"gravity must be 3 finite numbers [m/s^2], got {gravity!r}")
    model.gravity.linear = g
