"""Checks of a URDF's joints, inertials and meshes before Pinocchio sees it.

Pinocchio (through urdfdom) accepts joint limits that make no sense (``lower > upper``, an effort
or velocity limit of 0, a zero-length axis) and physically impossible bodies (a negative or NaN
mass, a rotational inertia with a negative principal moment or one that breaks the triangle
inequality ``I1 + I2 >= I3``), and reports a bad number only as "The XML stream does not contain a
valid URDF model" (the real cause goes to the C++ stderr). :func:`check_urdf` reads the parsed XML
first and raises a :class:`~vicontrol.exceptions.RobotLoadError` naming the file, the joint or
link, the attribute and the value. Meshes are not needed for the dynamics: a mesh that cannot be
found gives a warning naming the mesh and every directory searched, never an error.

A rigid body is physically possible when its mass is finite and ``>= 0`` and its rotational
inertia about the centre of mass is symmetric positive semi-definite with principal moments
``I1 <= I2 <= I3`` and ``I1 + I2 >= I3`` (:func:`inertial_problem`). Zero moments are allowed: the
URDFs of real arms give massless frame links (Panda's ``panda_hand_tcp``, UR5's ``tool0``) and
point masses an all-zero inertia, and a thin rod has ``I1 = 0``. A negative moment is refused
beyond the rounding of the eigenvalue solver (``1e-9`` of the largest moment); the triangle
inequality has a tolerance of :data:`TRIANGLE_RTOL` of the largest moment, as URDF files round
their moments to a few digits (a thin plate has ``I1 + I2 = I3`` exactly).
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from vicontrol.exceptions import RobotLoadError

__all__ = ["TRIANGLE_RTOL", "check_urdf", "inertia_matrix", "inertial_problem", "mesh_search_dirs",
           "resolve_mesh"]

#: Joint types whose ``<limit>`` (effort, velocity, lower, upper) URDF requires.
LIMITED_TYPES = ("revolute", "prismatic")
#: Joint types that move along or about an axis (the axis must not be zero).
AXIS_TYPES = ("revolute", "prismatic", "continuous", "planar")
_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
#: Tolerance of the triangle inequality ``I1 + I2 >= I3``, of the largest principal moment [-].
TRIANGLE_RTOL = 1e-3
_EIG_RTOL = 1e-9
_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


def _number(text: str | None, what: str, default: float | None = None,
            nan_ok: bool = False) -> float:
    if text is None:
        if default is None:
            raise ValueError(f"{what} is missing")
        return default
    try:
        x = float(text)
    except ValueError:
        raise ValueError(f"{what} = {text!r} is not a number") from None
    if not (nan_ok or math.isfinite(x)):
        raise ValueError(f"{what} = {text!r} is not a finite number")
    return x


def _check_joint(joint: ET.Element, source: str) -> None:
    name = joint.get("name")
    kind = joint.get("type")
    label = f"joint {name!r}" if name else "a joint without a name"
    if not name:
        raise RobotLoadError(f"malformed URDF {source}: {label} (every <joint> needs name=)")
    if kind not in _JOINT_TYPES:
        raise RobotLoadError(f"malformed URDF {source}: {label} has type {kind!r}; allowed: "
                             f"{', '.join(_JOINT_TYPES)}")

    def bad(msg: str) -> RobotLoadError:
        return RobotLoadError(f"bad URDF joint in {source}: {label} ({kind}): {msg}")

    axis = joint.find("axis")
    if axis is not None and kind in AXIS_TYPES:
        text = axis.get("xyz", "1 0 0")
        parts = text.split()
        try:
            if len(parts) != 3:
                raise ValueError
            xyz = [_number(p, "axis") for p in parts]
        except ValueError:
            raise bad(f"axis xyz = {text!r} is not three finite numbers") from None
        if math.sqrt(sum(c * c for c in xyz)) < 1e-12:
            raise bad(f"axis xyz = {text!r} has zero length; give a direction such as "
                      "'0 0 1'")
    limit = joint.find("limit")
    if kind in LIMITED_TYPES and limit is None:
        raise bad("no <limit> element; URDF requires effort and velocity (and lower, upper) "
                  "on revolute and prismatic joints")
    if limit is None:
        return
    try:
        vals = {
            "lower": _number(limit.get("lower"), "lower", 0.0),
            "upper": _number(limit.get("upper"), "upper", 0.0),
            "effort": _number(limit.get("effort"), "effort",
                              None if kind in LIMITED_TYPES else 1.0),
            "velocity": _number(limit.get("velocity"), "velocity",
                                None if kind in LIMITED_TYPES else 1.0),
        }
    except ValueError as exc:
        raise bad(f"<limit> {exc}") from None
    if kind in LIMITED_TYPES and vals["lower"] > vals["upper"]:
        raise bad(f"lower = {vals['lower']:g} > upper = {vals['upper']:g}; allowed: "
                  "lower <= upper")
    if kind not in (*LIMITED_TYPES, "continuous"):
        return
    # a continuous joint's effort and velocity, when given, are limits like a revolute's (not
    # given, they read 1.0 above: no limit to check)
    for key, unit in (("effort", "N m or N"), ("velocity", "rad/s or m/s")):
        if vals[key] <= 0.0:
            raise bad(f"{key} = {vals[key]:g} is not a positive limit [{unit}]")


def inertia_matrix(values: dict[str, float]) -> np.ndarray:
    """The symmetric 3x3 tensor [kg m^2] of URDF ``<inertia>`` values (``ixx``, ``ixy``, ...)."""
    g = {k: float(values.get(k, 0.0)) for k in _INERTIA_KEYS}
    return np.array([[g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]],
                     [g["ixz"], g["iyz"], g["izz"]]])


def inertial_problem(mass: float, inertia) -> tuple[str, str, str] | None:
    """What makes a rigid body physically impossible, or ``None`` (see module docs).

    Args:
        mass: The mass [kg].
        inertia: The symmetric 3x3 rotational inertia about the centre of mass [kg m^2].

    Returns:
        ``(the wrong attribute, mass or inertia; what was found; what is allowed)``, or
        ``None`` for a possible body.
    """
    if not (math.isfinite(mass) and mass >= 0.0):
        return "mass", f"mass = {mass:g}", "a finite mass >= 0 [kg]"
    inertia = np.asarray(inertia, dtype=float)
    if not np.all(np.isfinite(inertia)):
        return "inertia", "a rotational inertia that is not finite", "finite moments [kg m^2]"
    moments = np.linalg.eigvalsh(inertia)  # ascending
    shown = ", ".join(f"{m:.6g}" for m in moments)
    largest = float(np.abs(moments).max())
    if moments[0] < -_EIG_RTOL * largest:
        return ("inertia", f"a rotational inertia that is not positive definite: principal "
                f"moments {shown}", "principal moments >= 0 [kg m^2] (all zero for a point mass)")
    if moments[0] + moments[1] < moments[2] - TRIANGLE_RTOL * largest:
        return ("inertia", f"a rotational inertia that violates the triangle inequality: "
                f"principal moments {shown}, and {moments[0]:.6g} + {moments[1]:.6g} < "
                f"{moments[2]:.6g}", "I1 + I2 >= I3 for the principal moments (Ixx + Iyy >= Izz "
                "and the other two for a diagonal inertia), which every rigid body satisfies")
    return None


def _check_inertial(link: ET.Element, source: str) -> None:
    inertial = link.find("inertial")
    if inertial is None:
        return
    name = link.get("name")
    label = f"link {name!r}" if name else "a link without a name"
    mass_el, inertia_el = inertial.find("mass"), inertial.find("inertia")
    try:
        mass = 0.0 if mass_el is None else _number(mass_el.get("value"), "mass", nan_ok=True)
        values = {} if inertia_el is None else {
            k: _number(inertia_el.get(k), k, 0.0, nan_ok=True) for k in _INERTIA_KEYS}
    except ValueError as exc:
        raise RobotLoadError(f"bad URDF link in {source}: {label}: <inertial> {exc}") from None
    problem = inertial_problem(mass, inertia_matrix(values))
    if problem is not None:
        _, found, allowed = problem
        raise RobotLoadError(f"bad URDF link in {source}: {label}: <inertial> has {found}; "
                             f"allowed: {allowed}")


def mesh_search_dirs(package_dirs: Iterable[str]) -> list[str]:
    """Where a ``package://`` mesh is looked for: ``package_dirs``, then the folders of
    ``ROS_PACKAGE_PATH`` and ``AMENT_PREFIX_PATH`` (``<prefix>/share``), as Pinocchio does."""
    dirs = [str(d) for d in package_dirs]
    for var, sub in (("ROS_PACKAGE_PATH", ""), ("AMENT_PREFIX_PATH", "share")):
        for d in os.environ.get(var, "").split(os.pathsep):
            if d:
                dirs.append(os.path.join(d, sub) if sub else d)
    out: list[str] = []
    for d in dirs:
        if d not in out:
            out.append(d)
    return out


def resolve_mesh(filename: str, package_dirs: Iterable[str],
                 base_dir: str | os.PathLike | None = None) -> tuple[str | None, list[str]]:
    """The file a mesh name points to, or ``None``; and the directories searched."""
    if filename.startswith("package://"):
        rel = filename[len("package://"):]
        dirs = mesh_search_dirs(package_dirs)
        for d in dirs:
            p = Path(d) / rel
            if p.is_file():
                return str(p), dirs
        return None, dirs
    if filename.startswith("file://"):
        p = Path(filename[len("file://"):])
        return (str(p) if p.is_file() else None), [str(p.parent)]
    p = Path(filename).expanduser()
    if p.is_absolute():
        return (str(p) if p.is_file() else None), [str(p.parent)]
    dirs = ([str(base_dir)] if base_dir is not None else []) + [str(d) for d in package_dirs]
    dirs = list(dict.fromkeys(dirs))
    for d in dirs:
        if (Path(d) / p).is_file():
            return str(Path(d) / p), dirs
    return None, dirs


def check_urdf(root: ET.Element, source: str, package_dirs: Iterable[str] = (),
               base_dir: str | os.PathLike | None = None) -> list[str]:
    """Check every joint of a parsed URDF and find its meshes.

    Args:
        root: The ``<robot>`` element.
        source: Where the URDF came from (shown in messages).
        package_dirs: Folders searched for ``package://`` (and relative) meshes.
        base_dir: The URDF's own folder (relative meshes are looked for there first).

    Returns:
        One warning per mesh file name that cannot be found (the dynamics do not need meshes).

    Raises:
        RobotLoadError: A joint with ``lower > upper``, an effort or velocity limit ``<= 0`` or
            missing (revolute and prismatic joints), a zero-length axis, or a value that is not
            a finite number; a link whose ``<inertial>`` is physically impossible (see
            :func:`inertial_problem`). The message names the joint or link.
    """
    for joint in root.findall("joint"):  # direct children: <transmission> has <joint> too
        _check_joint(joint, source)
    for link in root.findall("link"):
        _check_inertial(link, source)
    package_dirs = list(package_dirs)
    warnings: list[str] = []
    seen: set[str] = set()
    for link in root.findall("link"):
        for kind in ("visual", "collision"):
            for mesh in link.findall(f"{kind}/geometry/mesh"):
                filename = (mesh.get("filename") or "").strip()
                if not filename or filename in seen:
                    continue
                seen.add(filename)
                found, dirs = resolve_mesh(filename, package_dirs, base_dir)
                if found is None:
                    where = ", ".join(dirs) if dirs else "(no directory: give package_dirs)"
                    warnings.append(
                        f"{source}: mesh {filename!r} (link {link.get('name')!r}, {kind}) not "
                        f"found; searched: {where}. The dynamics do not need it; the viewer "
                        "shows the link without it")
    return warnings
