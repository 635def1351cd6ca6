"""Where the task of an arm is: the task frame of a Pinocchio model and the chosen task axes.

:func:`task_frame_id` finds the frame whose origin is the task point; :func:`task_axis_rows`
checks the task axes (any subset of :data:`TASK_AXES`) and gives the rows of the 6-row frame
Jacobian they select; :func:`row_selector` turns those rows into the cheapest index (a slice
when they are contiguous).

One frame convention throughout: ``LOCAL_WORLD_ALIGNED``. Rows 0-2 of the frame Jacobian are the
linear velocity of the task frame's origin, rows 3-5 its angular velocity ``omega``, both in
world axes (``x, y, z`` and ``rx, ry, rz``). Orientation errors are rotation vectors in world
axes too, on SO(3) with ``pin.log3`` (never Euler angles): :func:`orientation_error` is
``log3(R_target R^T)``, the rotation that, applied in world axes, takes ``R`` to ``R_target``
(``exp(e) R = R_target``); its rate is ``-omega`` at ``R = R_target``. The task position of a
rotation axis is the rotation vector of ``R`` from a reference orientation,
:func:`rotation_task_position` ``= log3(R R_ref^T) = -orientation_error(R_ref, R)``, so its rate
is ``J_angular v`` at the reference (``Jlog3(R R_ref^T) R_ref R^T J_angular v`` in general) and
the error ``X_d - X`` of a task holding ``R_ref`` (``X_d = 0``) is the orientation error.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from vicontrol.exceptions import FrameNotFound, RobotLoadError, suggest

__all__ = [
    "ROTATION_AXES",
    "TASK_AXES",
    "TRANSLATION_AXES",
    "contact_wrench",
    "orientation_error",
    "rotation_task_position",
    "row_selector",
    "task_axis_rows",
    "task_force_direction",
    "task_frame_id",
]

#: Translational axes of the task frame's origin, in world axes.
TRANSLATION_AXES = ("x", "y", "z")
#: Rotation axes of the task frame (rows of the angular Jacobian, world axes).
ROTATION_AXES = ("rx", "ry", "rz")
#: Every task axis that can be chosen, in the order of the frame Jacobian's rows.
TASK_AXES = TRANSLATION_AXES + ROTATION_AXES
_AXIS_ROW = {"x": 0, "y": 1, "z": 2, "rx": 3, "ry": 4, "rz": 5}


def task_frame_id(model: pin.Model, name: str, what: str = "task frame",
                  key_path: str = "task_frame") -> int:
    """Id of the frame ``name`` (the ``what`` of the message: the task frame, a sensor's
    frame). A link and the fixed joint into it can share a name (they sit at the same
    placement): the link's (BODY) frame is taken then.

    Raises:
        FrameNotFound: The model has no frame ``name`` (the message lists the frames); its
            ``key_path`` is ``key_path`` (the task frame's is reported at
            ``robot.task_frame``).
    """
    if not model.existFrame(name):
        raise FrameNotFound(name, [f.name for f in model.frames], what=what,
                            key_path=key_path)
    ids = [i for i, f in enumerate(model.frames) if f.name == name]
    bodies = [i for i in ids if model.frames[i].type == pin.FrameType.BODY]
    return (bodies or ids)[0]


def task_axis_rows(task_axes: tuple[str, ...] | list[str],
                   nv: int) -> tuple[tuple[str, ...], np.ndarray]:
    """Check the task axes of an arm with ``nv`` joints and give their Jacobian rows.

    Args:
        task_axes: A non-empty subset of :data:`TASK_AXES` (``x, y, z, rx, ry, rz``), in the
            order of the task vector.
        nv: Number of joints of the arm (the task cannot have more axes).

    Returns:
        The axes as a tuple, and the rows of the frame Jacobian they select (``x`` is row 0,
        ``rx`` row 3).

    Raises:
        RobotLoadError: No axis, an unknown or repeated axis, or more axes than joints.
    """
    axes = tuple(task_axes)
    if not axes:
        raise RobotLoadError(f"task_axes is empty: choose at least one of {', '.join(TASK_AXES)}")
    for a in axes:
        if a not in TASK_AXES:
            raise RobotLoadError(
                f"unknown task axis {a!r}{suggest(str(a), TASK_AXES)}; allowed: "
                f"{', '.join(TASK_AXES)}"
            )
    if len(set(axes)) != len(axes):
        raise RobotLoadError(f"task_axes has a repeated axis: {list(axes)}")
    if len(axes) > nv:
        raise RobotLoadError(
            f"{len(axes)} task axes for {nv} joints: the task cannot have more "
            "axes than the arm has joints", key_path="task_axes")
    return axes, np.array([_AXIS_ROW[a] for a in axes])


def row_selector(rows: np.ndarray) -> slice | np.ndarray:
    """``rows`` as a slice when they are contiguous (faster than fancy indexing in the loop),
    else ``rows`` itself."""
    r0 = int(rows[0])
    contiguous = np.array_equal(rows, np.arange(r0, r0 + len(rows)))
    return slice(r0, r0 + len(rows)) if contiguous else rows


def orientation_error(R_target: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Orientation error ``log3(R_target R^T)`` [rad], a rotation vector in world axes.

    Applying it in world axes takes ``R`` to the target: ``exp(e) R = R_target``. A target
    turned by ``+a`` about world ``x`` from ``R`` gives ``(a, 0, 0)``; the norm is the angle
    between the two orientations, in ``[0, pi]``.

    Args:
        R_target: Target orientation (3x3 rotation matrix, world from frame).
        R: Current orientation (3x3 rotation matrix, world from frame).
    """
    return np.array(pin.log3(np.asarray(R_target, float) @ np.asarray(R, float).T))


def rotation_task_position(R: np.ndarray, R_ref: np.ndarray) -> np.ndarray:
    """Task position of the rotation axes: ``log3(R R_ref^T)`` [rad, world axes], the rotation
    vector of ``R`` from the reference ``R_ref`` (``-orientation_error(R_ref, R)``)."""
    return np.array(pin.log3(np.asarray(R, float) @ np.asarray(R_ref, float).T))


def task_force_direction(normal, rows) -> np.ndarray | None:
    """The task-space force direction for the outward surface normal ``normal`` (world, unit):
    ``-n`` on the translational task rows, 0 on the rotation rows, normalised; ``None`` when
    the normal has no component along the task's translational axes.

    Args:
        normal: Outward normal at the contact, world axes, shape (3,).
        rows: Rows of the 6-row frame Jacobian the task axes select (:func:`task_axis_rows`).
    """
    rows = np.asarray(rows)
    direction = np.zeros(len(rows))
    linear = rows < 3
    direction[linear] = -np.asarray(normal, float)[rows[linear]]
    norm = float(np.linalg.norm(direction))
    if norm < 1e-9:
        return None
    return direction / norm


def contact_wrench(force, contact_point, frame_origin) -> np.ndarray:
    """The wrench ``[f; (p_c - p_o) x f]`` [N, N m] of a force ``f`` [N, world] applied at the
    contact point ``p_c`` [m], about the task frame's origin ``p_o`` [m], in world axes
    (``LOCAL_WORLD_ALIGNED``): its task-space value is ``wrench[rows]``."""
    f = np.asarray(force, float)
    r = np.asarray(contact_point, float) - np.asarray(frame_origin, float)
    return np.concatenate([f, np.cross(r, f)])
