"""The joints of an arm: which kinds are supported, and joint angles versus Pinocchio's ``q``.

Pinocchio gives a revolute or prismatic joint one configuration coordinate and one velocity
coordinate. A *continuous* joint (URDF ``type="continuous"``, Pinocchio's
``JointModelRevoluteUnbounded``) has one velocity but two configuration coordinates
``(cos theta, sin theta)``, so an arm with one has ``nq != nv``. vicontrol keeps ``q`` in
Pinocchio's configuration space (size ``nq``) wherever the model computes, steps it with
``pin.integrate`` and compares with ``pin.difference``; people read and write *one angle per
joint* (size ``nv``): :func:`joint_angles` turns ``q`` into those angles (unwrapped against the
previous sample, so a continuous joint turning past +-pi shows no jump) and
:func:`configuration` turns angles back into ``q``. For an arm without continuous joints both
are the identity (``q`` and the angles are the same numbers).

:func:`check_joint_kinds` refuses the joints a fixed-base serial arm cannot have (floating,
planar, spherical, ...) with a message that names the joint and the fix.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from vicontrol.exceptions import RobotLoadError

__all__ = [
    "check_joint_kinds",
    "configuration",
    "coordinate_units",
    "effort_unit",
    "is_continuous",
    "joint_angles",
    "position_limits",
]


def is_continuous(joint: pin.JointModel) -> bool:
    """Whether ``joint`` is a continuous (unbounded revolute) joint, ``(cos, sin)`` coordinates."""
    return joint.nq == 2 and joint.nv == 1


def _is_single(joint: pin.JointModel) -> bool:
    """A revolute or prismatic joint with one coordinate (not a mimic joint)."""
    return joint.nq == 1 and joint.nv == 1 and "Mimic" not in joint.shortname()


def coordinate_units(model: pin.Model) -> tuple[str, ...]:
    """The unit of each joint's position, in the order of ``v``: ``"m"`` for a prismatic
    joint, ``"rad"`` for a revolute or continuous one (its velocity: the same per second)."""
    units: list[str] = []
    for j in range(1, model.njoints):
        kind = model.joints[j].shortname()  # JointModelPX, ...PrismaticUnaligned, ...RZ
        prismatic = kind.startswith("JointModelP") and "Planar" not in kind
        units += ["m" if prismatic else "rad"] * model.joints[j].nv
    return tuple(units)


def effort_unit(coordinate_unit: str) -> str:
    """The unit of a joint's effort for the unit of its position: ``"N"`` on a prismatic joint
    (``"m"``), ``"N m"`` on a revolute one (``"rad"``)."""
    return "N" if coordinate_unit == "m" else "N m"


def check_joint_kinds(model: pin.Model, source: str) -> None:
    """Refuse a model with a joint that is neither revolute, prismatic nor continuous.

    Raises:
        RobotLoadError: Naming the first such joint, its Pinocchio type and the fix (make it
            ``fixed`` in the URDF, or lock it with ``locked_joints``).
    """
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if _is_single(joint) or is_continuous(joint):
            continue
        kind = joint.shortname()
        what = ("a floating base" if "FreeFlyer" in kind else
                "a planar joint" if "Planar" in kind else
                "a mimic joint" if "Mimic" in kind else f"a {kind} joint")
        raise RobotLoadError(
            f"{source}: joint {model.names[j]!r} is {what} (nq = {joint.nq}, nv = {joint.nv}); "
            "vicontrol controls fixed-base serial arms with revolute, prismatic or continuous "
            f"joints: make {model.names[j]!r} fixed in the URDF, or lock it with "
            "locked_joints")


def joint_angles(model: pin.Model, q: np.ndarray, previous: np.ndarray | None = None,
                 coordinates: tuple | None = None) -> np.ndarray:
    """One angle [rad] (or position [m]) per velocity coordinate of the configuration ``q``.

    A continuous joint's angle is ``atan2(sin, cos)``; with ``previous`` (the angles of the
    sample before) it is moved by a multiple of ``2 pi`` to the one nearest the previous angle,
    so a joint turning past +-pi gives a continuous record. Other joints keep ``q``'s number.

    Args:
        model: The Pinocchio model.
        q: Configuration, size ``nq``.
        previous: Angles of the previous sample, size ``nv``, or ``None`` (angles in (-pi, pi]).
        coordinates: :func:`joint_coordinates` of ``model``, computed once by a caller that
            asks every step (the simulator); ``None``: computed here.

    Returns:
        The angles, size ``nv`` (``q`` itself, copied, when ``nq == nv``).
    """
    if model.nq == model.nv:
        return np.array(q, dtype=float)
    out = np.empty(model.nv)
    for continuous, iq, iv, nq, nv in (coordinates or joint_coordinates(model)):
        if continuous:
            a = math.atan2(q[iq + 1], q[iq])
            if previous is not None:
                turns = (previous[iv] - a) / (2.0 * math.pi)
                # NaN of a non-finite state stays NaN (round refuses it; the safety checks stop)
                a = a + 2.0 * math.pi * round(turns) if math.isfinite(turns) else math.nan
            out[iv] = a
        else:
            out[iv:iv + nv] = q[iq:iq + nq]
    return out


def configuration(model: pin.Model, angles: np.ndarray) -> np.ndarray:
    """The configuration ``q`` (size ``nq``) of one angle per joint (size ``nv``) [rad or m]:
    ``(cos, sin)`` of a continuous joint's angle, the number itself for the others."""
    if model.nq == model.nv:
        return np.array(angles, dtype=float)
    q = np.empty(model.nq)
    for continuous, iq, iv, nq, nv in joint_coordinates(model):
        if continuous:
            q[iq], q[iq + 1] = math.cos(angles[iv]), math.sin(angles[iv])
        else:
            q[iq:iq + nq] = angles[iv:iv + nv]
    return q


def joint_coordinates(model: pin.Model) -> tuple:
    """Per joint of ``model`` (the universe left out): whether it is continuous, and its
    ``idx_q, idx_v, nq, nv``."""
    return tuple((is_continuous(joint), joint.idx_q, joint.idx_v, joint.nq, joint.nv)
                 for joint in list(model.joints)[1:])


def position_limits(model: pin.Model) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper position limits per velocity coordinate [rad or m]: the URDF's for
    revolute and prismatic joints, ``-inf`` and ``inf`` for continuous joints."""
    lower = np.array(model.lowerPositionLimit, dtype=float)
    upper = np.array(model.upperPositionLimit, dtype=float)
    if model.nq == model.nv:
        return lower, upper
    lo, hi = np.full(model.nv, -np.inf), np.full(model.nv, np.inf)
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if not is_continuous(joint):
            lo[joint.idx_v], hi[joint.idx_v] = lower[joint.idx_q], upper[joint.idx_q]
    return lo, hi
