"""Model uncertainty by perturbing link inertials.

The controller's nominal model (``M0, C0, G0`` of the paper's Eq. 7) is the true URDF with
changed ``<inertial>`` elements: per link, the mass (absolute or scaled), the centre of mass
(absolute or offset, in the link frame) and the rotational inertia (scaled). The kinematics are
never changed, so the controller and the plant agree on where the end-effector is. The true model
is never modified: a new :class:`RobotModel` is built from edited URDF text.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from vicontrol.exceptions import FrameNotFound, InvalidInertia, ParameterError
from vicontrol.robot.loading import parse_urdf_xml
from vicontrol.robot.model import RobotModel
from vicontrol.robot.urdf_checks import inertia_matrix, inertial_problem


@dataclass(frozen=True)
class LinkPerturbation:
    """How one link's inertial changes. Unset fields leave the URDF value.

    Attributes:
        mass: New mass [kg] (exclusive with ``mass_scale``).
        mass_scale: Factor on the URDF mass [-].
        com: New centre of mass in the link frame [m] (exclusive with ``com_offset``).
        com_offset: Added to the URDF centre of mass, link frame [m].
        inertia_scale: Factor on the rotational inertia about the centre of mass [-].
    """

    mass: float | None = None
    mass_scale: float | None = None
    com: tuple[float, float, float] | None = None
    com_offset: tuple[float, float, float] | None = None
    inertia_scale: float | None = None

    def __post_init__(self):
        if self.mass is not None and self.mass_scale is not None:
            raise ParameterError("mass", self.mass, "either mass or mass_scale, not both")
        if self.com is not None and self.com_offset is not None:
            raise ParameterError("com", self.com, "either com or com_offset, not both")
        for name in ("com", "com_offset"):
            val = getattr(self, name)
            if val is not None:
                arr = np.asarray(val, dtype=float)
                if arr.shape != (3,) or not np.all(np.isfinite(arr)):
                    raise ParameterError(name, val, "3 finite numbers [m]")
        for name in ("mass", "mass_scale", "inertia_scale"):
            val = getattr(self, name)
            if val is not None and not math.isfinite(float(val)):
                raise ParameterError(name, val, "a finite number")

    @classmethod
    def from_dict(cls, d: Mapping) -> LinkPerturbation:
        """Build from a mapping with the field names as keys (unknown keys are errors)."""
        allowed = ("mass", "mass_scale", "com", "com_offset", "inertia_scale")
        for k in d:
            if k not in allowed:
                raise ParameterError(k, d[k], f"one of the keys {', '.join(allowed)}")
        kw = dict(d)
        for k in ("com", "com_offset"):
            if k in kw and kw[k] is not None:
                kw[k] = tuple(float(x) for x in kw[k])
        return cls(**kw)


def _floats(text: str | None, n: int, default: float = 0.0) -> list[float]:
    if not text:
        return [default] * n
    vals = [float(x) for x in text.split()]
    return vals


def link_inertials(robot: RobotModel) -> dict[str, dict]:
    """The ``<inertial>`` of every link of the robot's URDF: mass [kg], com [m], inertia [kg m^2].

    The inertia is the 3x3 tensor about the centre of mass in the inertial frame's axes.
    """
    root = parse_urdf_xml(_require_xml(robot), robot.source)
    out = {}
    for link in root.findall("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        origin = inertial.find("origin")
        mass = float(inertial.find("mass").get("value"))
        com = _floats(origin.get("xyz") if origin is not None else None, 3)
        it = inertial.find("inertia")
        g = {k: float(it.get(k, 0.0)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        inertia = np.array([[g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]],
                            [g["ixz"], g["iyz"], g["izz"]]])
        out[link.get("name")] = {"mass": mass, "com": np.array(com), "inertia": inertia}
    return out


def _require_xml(robot: RobotModel) -> str:
    if robot.urdf_xml is None:
        raise ParameterError("robot", robot.source, "a model built from URDF text (urdf_xml set)")
    return robot.urdf_xml


def perturb_inertials(
    robot: RobotModel,
    perturbations: Mapping[str, LinkPerturbation | Mapping],
    source_suffix: str = "nominal",
) -> RobotModel:
    """Return a new model whose links have perturbed inertials; ``robot`` is left unchanged.

    Args:
        robot: The true model (built from URDF text).
        perturbations: Link name to :class:`LinkPerturbation` (or a mapping of its fields).
        source_suffix: Appended to the model's ``source`` to name the new model.

    Raises:
        FrameNotFound: a link name is not in the URDF (the message lists the links); its
            ``key_path`` is ``links.<name>`` (a scenario reports it under ``nominal.``).
        InvalidInertia: a perturbed mass is not positive or an inertia not physically possible
            (:func:`~vicontrol.robot.urdf_checks.inertial_problem`; a point mass is allowed).
    """
    xml = _require_xml(robot)
    root = parse_urdf_xml(xml, robot.source)
    links = {link.get("name"): link for link in root.findall("link")}
    for name, pert in perturbations.items():
        if name not in links:
            raise FrameNotFound(name, list(links), what="link", key_path=f"links.{name}")
        if not isinstance(pert, LinkPerturbation):
            pert = LinkPerturbation.from_dict(pert)
        inertial = links[name].find("inertial")
        if inertial is None:
            raise InvalidInertia(f"link {name!r}", "no <inertial>",
                                 "a link with an <inertial> element to perturb",
                                 key_path=f"links.{name}")
        mass_el = inertial.find("mass")
        mass = float(mass_el.get("value"))
        if pert.mass is not None:
            mass = float(pert.mass)
        elif pert.mass_scale is not None:
            mass = mass * float(pert.mass_scale)
        if not mass > 0.0:
            raise InvalidInertia(f"links.{name}.mass", mass, "a positive mass [kg]")
        mass_el.set("value", repr(mass))
        origin = inertial.find("origin")
        if origin is None:
            origin = ET.SubElement(inertial, "origin")
        xyz = np.array(_floats(origin.get("xyz"), 3))
        rpy = _floats(origin.get("rpy"), 3)
        if pert.com is not None:
            # ``com`` is given in the link frame; the origin's xyz is in the link frame too.
            xyz = np.asarray(pert.com, dtype=float)
        elif pert.com_offset is not None:
            xyz = xyz + np.asarray(pert.com_offset, dtype=float)
        origin.set("xyz", " ".join(repr(float(x)) for x in xyz))
        if rpy != [0.0, 0.0, 0.0]:
            origin.set("rpy", " ".join(repr(float(x)) for x in rpy))
        it = inertial.find("inertia")
        keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        vals = {k: float(it.get(k, 0.0)) for k in keys}
        if pert.inertia_scale is not None:
            if not float(pert.inertia_scale) > 0.0:
                raise InvalidInertia(f"links.{name}.inertia_scale", pert.inertia_scale,
                                     "a positive factor")
            vals = {k: v * float(pert.inertia_scale) for k, v in vals.items()}
        I3 = inertia_matrix(vals)
        problem = inertial_problem(mass, I3)
        if problem is not None:
            attribute, found, allowed = problem
            raise InvalidInertia(f"links.{name}.{attribute}",
                                 mass if attribute == "mass" else I3.tolist(),
                                 f"a physically possible body, not one with {found}; allowed: "
                                 f"{allowed}")
        for k in keys:
            it.set(k, repr(vals[k]))
    new_xml = ET.tostring(root, encoding="unicode")
    new = RobotModel.from_urdf_string(
        new_xml,
        robot.task_frame,
        robot.task_axes,
        robot.gravity,
        package_dirs=robot.package_dirs,
        source=f"{robot.source} ({source_suffix})",
        locked_joints=_locked(robot),
        q0=_full_q0(robot),
    )
    # Same joints, same reference posture (with locked joints the reduced q0 cannot be
    # expanded to the full model's, which only locking needs: keep the robot's own), same
    # mimic rules (their followers locked where the robot's are) and orientation reference.
    new.q0 = robot.q0.copy()
    new.mimic_joints = dict(robot.mimic_joints)
    new.orientation_reference = robot.orientation_reference.copy()
    return new


def _locked(robot: RobotModel) -> dict[str, float] | None:
    # The robot's locked joints, and its mimic followers at the position they are locked at.
    locked = dict(robot.locked_joints)
    locked.update(robot.mimic_positions(robot.q0) if robot.mimic_joints else {})
    return locked or None


def _full_q0(robot: RobotModel):
    # Only the locked joints' values matter to the locking (they come from locked_joints).
    return None if robot.locked_joints or robot.mimic_joints else robot.q0


def random_perturbation(
    robot: RobotModel,
    seed: int,
    mass_scale: tuple[float, float] = (0.8, 1.2),
    com_offset_std: float = 0.01,
    inertia_scale: tuple[float, float] = (0.8, 1.2),
    links: Sequence[str] | None = None,
) -> dict[str, LinkPerturbation]:
    """Draw a perturbation of every link with an inertial (or of ``links``), from ``seed``.

    Args:
        robot: The true model.
        seed: Seed of the NumPy generator; the same seed gives the same perturbation.
        mass_scale: Uniform range of the mass factor [-].
        com_offset_std: Standard deviation of the Gaussian centre-of-mass offset per axis [m].
        inertia_scale: Uniform range of the rotational inertia factor [-].
        links: Links to perturb; default every link with an inertial and a positive mass.
    """
    if not 0.0 < mass_scale[0] <= mass_scale[1]:
        raise ParameterError("mass_scale", mass_scale, "0 < low <= high")
    if not 0.0 < inertia_scale[0] <= inertia_scale[1]:
        raise ParameterError("inertia_scale", inertia_scale, "0 < low <= high")
    if com_offset_std < 0.0:
        raise ParameterError("com_offset_std", com_offset_std, "a non-negative length [m]")
    rng = np.random.default_rng(seed)
    inertials = link_inertials(robot)
    names = list(links) if links is not None else [n for n, v in inertials.items() if v["mass"] > 0]
    out = {}
    for name in names:
        out[name] = LinkPerturbation(
            mass_scale=float(rng.uniform(*mass_scale)),
            com_offset=tuple(float(x) for x in rng.normal(0.0, com_offset_std, 3)),
            inertia_scale=float(rng.uniform(*inertia_scale)),
        )
    return out
