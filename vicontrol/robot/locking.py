"""Locked joints and mimic joints: joints removed from the dynamic model.

Mimic joints (``<mimic joint="leader" multiplier="m" offset="o"/>``): Pinocchio 4 builds them
(``buildModelFromXML(..., mimic=True)``) but its ABA, Coriolis matrix and ``M^-1`` refuse the
mimic joint type, and the plant and the controllers need all three. So a mimicking joint is
locked out of the dynamic model (:func:`lock_joints`) at ``m * q_leader + o`` of the reference
posture, and :class:`MimicJoint` keeps the rule, from which
:meth:`~vicontrol.robot.model.RobotModel.mimic_positions` drives it from its leader at every
state. The follower no longer counts as an independent joint (it is not in ``q``, ``v`` or
``tau``); what is neglected is its motion relative to its parent in the inertia (a gripper
finger's few grams), and a task frame carried by a follower is refused, naming the joint. A
``<mimic>`` on a fixed joint is ignored (it has nothing to follow).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from vicontrol.exceptions import FrameNotFound, RobotLoadError, suggest

__all__ = ["MimicJoint", "lock_joints", "mimic_joints"]


class MimicJoint(NamedTuple):
    """A joint that mimics another: ``q_follower = multiplier * q_leader + offset``.

    Attributes:
        leader: Name of the joint followed.
        multiplier: Ratio [rad/rad, m/m or the mixed unit of the two joints].
        offset: Offset [rad or m].
        frames: Names of the frames the follower moves (its child links and their subtree).
    """

    leader: str
    multiplier: float
    offset: float
    frames: tuple[str, ...] = ()


def mimic_joints(root: ET.Element, source: str) -> dict[str, MimicJoint]:
    """The ``<mimic>`` joints of a parsed URDF, follower name -> :class:`MimicJoint`.

    Raises:
        RobotLoadError: A ``<mimic>`` without ``joint``, naming a joint that does not exist, or
            with a multiplier or offset that is not a number (the message names the joint).
    """
    joints = {j.get("name"): j for j in root.findall("joint")}
    children: dict[str, list[str]] = {}
    for j in joints.values():
        parent, child = j.find("parent"), j.find("child")
        if parent is not None and child is not None:
            children.setdefault(parent.get("link"), []).append(j.get("name"))
    out = {}
    for name, j in joints.items():
        m = j.find("mimic")
        if m is None or j.get("type") == "fixed":  # a fixed joint has nothing to follow
            continue
        leader = m.get("joint")
        if leader not in joints:
            raise RobotLoadError(f"{source}: joint {name!r} mimics {leader!r}, which is not a "
                                 f"joint of the URDF{suggest(str(leader), list(joints))}")
        try:
            mult, off = float(m.get("multiplier", 1.0)), float(m.get("offset", 0.0))
        except ValueError:
            raise RobotLoadError(f"{source}: joint {name!r}: <mimic> multiplier and offset must "
                                 f"be numbers, got {m.get('multiplier')!r}, "
                                 f"{m.get('offset')!r}") from None
        out[name] = MimicJoint(leader, mult, off, _subtree_frames(joints, children, name))
    return out


def _subtree_frames(joints: dict, children: dict, name: str) -> tuple[str, ...]:
    """Names of the joints and links moved by joint ``name`` (its child link, downstream)."""
    frames, todo = [], [name]
    while todo:
        j = todo.pop()
        link = joints[j].find("child").get("link")
        frames += [j, link]
        todo += children.get(link, [])
    return tuple(frames)


def lock_joints(model: pin.Model, locked: dict[str, float], source: str,
                q_full: np.ndarray | None) -> tuple[pin.Model, np.ndarray]:
    """Remove joints from ``model``, fixed at the given positions.

    Args:
        model: The full Pinocchio model (not modified).
        locked: Joint name -> position [rad or m].
        source: Where the model came from, for the message of an unknown joint.
        q_full: Reference positions of the full model [rad or m], or ``None`` (neutral).

    Returns:
        The reduced model and the reference positions of its joints.

    Raises:
        FrameNotFound: A locked joint is not in the model (the message lists the joints); its
            ``key_path`` is ``locked_joints.<name>`` (a scenario reports it under ``robot.``).
    """
    names = [model.names[i] for i in range(1, model.njoints)]
    ids = []
    q_ref = pin.neutral(model) if q_full is None else np.array(q_full, float)
    for name, value in locked.items():
        if not model.existJointName(name):
            raise FrameNotFound(name, names, what="locked joint", where=f"a joint of {source}",
                                listing="its joints are", key_path=f"locked_joints.{name}")
        jid = model.getJointId(name)
        ids.append(jid)
        joint = model.joints[jid]
        if joint.nq == 2:  # continuous: (cos, sin) of the angle
            q_ref[joint.idx_q:joint.idx_q + 2] = np.cos(float(value)), np.sin(float(value))
        else:
            q_ref[joint.idx_q] = float(value)
    reduced = _restore_frame_names(pin.buildReducedModel(_joint_names_unique(model), ids,
                                                         q_ref))
    keep = [model.joints[j].idx_q + k for j in range(1, model.njoints) if j not in ids
            for k in range(model.joints[j].nq)]
    return reduced, q_ref[keep]


#: Appended to a link's frame that has a joint's name while the joints are locked.
_CLASH = "#vicontrol-link"


def _joint_names_unique(model: pin.Model) -> pin.Model:
    """A copy of ``model`` whose frames other than joints' do not take a joint's name: Pinocchio's
    ``buildReducedModel`` looks a locked joint up by its name among all frames and fails when a
    link has it too ("Several frames match the filter", the so100's ``gripper``)."""
    joints = set(model.names[1:])
    clashing = [i for i, f in enumerate(model.frames)
                if f.name in joints and f.type != pin.FrameType.JOINT]
    if not clashing:
        return model
    model = pin.Model(model)
    for i in clashing:
        frame = model.frames[i]
        frame.name += _CLASH
        model.frames[i] = frame
    return model


def _restore_frame_names(model: pin.Model) -> pin.Model:
    """The names :func:`_joint_names_unique` changed, back as the URDF has them."""
    for i, frame in enumerate(model.frames):
        if frame.name.endswith(_CLASH):
            frame.name = frame.name[:-len(_CLASH)]
            model.frames[i] = frame
    return model
