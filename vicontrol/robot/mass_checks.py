"""Checks that every moving joint of a built model moves some inertia.

A link without ``<inertial>`` is massless in Pinocchio (URDF allows it). That is harmless for a
frame link on a fixed joint (Panda's ``panda_hand_tcp``, UR5's ``tool0``: merged into their
parent body) and for an intermediate link whose subtree carries mass, but a moving joint whose
whole child subtree has no mass gives the joint-space inertia ``M`` a zero row and column: ``M``
is singular, ``M^-1`` and ABA are not finite, and the run (or the checks before it) fails deep in
NumPy ("Eigenvalues did not converge", a division by zero). :func:`check_moving_mass` runs on the
model Pinocchio built, after the locked joints (and mimic followers) are removed, so a locked
joint's links count in the subtree of the joint upstream of it and a locked joint is never
checked itself; it raises a :class:`~vicontrol.exceptions.RobotLoadError` naming the joint, its
links and the fix (an ``<inertial>`` with a positive mass).

Besides a massless subtree, ``M`` can be singular because the inertia a joint moves does not
turn with it (a point mass on the axis of a last revolute joint, two coaxial joints with a
massless link between them). :func:`check_moving_mass` also requires ``M`` at the reference
posture to be positive definite, with its smallest eigenvalue above :data:`M_SINGULAR_RTOL` of
its largest, naming the joints of the eigenvector that is singular.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pinocchio as pin

from vicontrol.exceptions import RobotLoadError

__all__ = ["M_SINGULAR_RTOL", "check_moving_mass"]

#: ``M`` at the reference posture is refused as singular when its smallest eigenvalue is at most
#: this fraction of its largest [-] (the example-robot-data arms are at 4e-5, UR10, or above;
#: a joint that moves no inertia gives 1e-17 or an exact 0).
M_SINGULAR_RTOL = 1e-12


def _links_moved(model: pin.Model, joint_id: int) -> list[str]:
    """Names of the links (BODY frames) carried by joint ``joint_id``, its own first."""
    subtree = set(model.subtrees[joint_id])
    own = [f.name for f in model.frames
           if f.type == pin.FrameType.BODY and f.parentJoint == joint_id]
    rest = [f.name for f in model.frames if f.type == pin.FrameType.BODY
            and f.parentJoint in subtree and f.parentJoint != joint_id]
    return own + rest


def check_moving_mass(model: pin.Model, q: np.ndarray | None, source: str,
                      joint_types: Mapping[str, str] | None = None) -> None:
    """Refuse a model whose joint-space inertia ``M`` is singular (see the module docs).

    Args:
        model: The Pinocchio model (locked joints already removed).
        q: The reference posture (``nq`` entries), or ``None`` for the neutral one.
        source: Where the model came from (shown in messages).
        joint_types: URDF joint name -> type (``revolute``, ...), for the messages.

    Raises:
        RobotLoadError: A moving joint whose child subtree has no mass, or ``M(q)`` not
            positive definite; the message names the joint, its links and the fix.
    """
    types = dict(joint_types or {})
    for j in range(1, model.njoints):
        name = model.names[j]
        mass = sum(float(model.inertias[k].mass) for k in model.subtrees[j])
        if mass > 0.0:
            continue
        links = _links_moved(model, j)
        kind = f" ({types[name]})" if name in types else ""
        child = links[0] if links else "its child link"
        raise RobotLoadError(
            f"bad URDF joint in {source}: joint {name!r}{kind} moves no mass: the links it "
            f"carries ({', '.join(links) or 'none'}) have a total mass of 0 kg (a link without "
            "<inertial> is massless), so the joint-space inertia M is singular and the arm "
            "cannot be simulated; allowed: a positive mass on the links of every moving joint: "
            f"give link {child!r} an <inertial> with a positive mass and inertia, or lock the "
            "joint (robot.locked_joints)")
    if model.nv == 0:
        return
    q = pin.neutral(model) if q is None else np.asarray(q, float)
    data = model.createData()
    M = np.array(pin.crba(model, data, q))
    M = np.triu(M) + np.triu(M, 1).T
    values, vectors = np.linalg.eigh(M)
    if np.all(np.isfinite(values)) and values[0] > M_SINGULAR_RTOL * max(values[-1], 0.0):
        return
    v = np.abs(vectors[:, 0])
    names = [model.names[j] for j in range(1, model.njoints)
             if v[model.joints[j].idx_v:model.joints[j].idx_v + model.joints[j].nv].max()
             >= 0.25 * v.max()]
    raise RobotLoadError(
        f"bad URDF joint in {source}: the joint-space inertia M is singular at the reference "
        f"posture (smallest eigenvalue {values[0]:.3g}, largest {values[-1]:.3g} kg m^2), along "
        f"joint{'s' if len(names) > 1 else ''} {', '.join(map(repr, names))}: the inertia "
        "they move does not turn or slide with them (a point mass on a revolute axis, coaxial "
        "joints with a massless link between them); allowed: M positive definite: give the "
        "links of these joints an <inertial> with a positive mass and rotational inertia")
