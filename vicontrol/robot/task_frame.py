"""Where the task of an arm is: the task frame of a Pinocchio model and the chosen task axes.

:func:`task_frame_id` finds the frame whose origin is the task point; :func:`task_axis_rows`
checks the task axes (a subset of :data:`TRANSLATION_AXES`) and gives the rows of the 6-row
``LOCAL_WORLD_ALIGNED`` frame Jacobian they select; :func:`row_selector` turns those rows into
the cheapest index (a slice when they are contiguous).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from vicontrol.exceptions import FrameNotFound, RobotLoadError, suggest

__all__ = [
    "ROTATION_AXES",
    "TRANSLATION_AXES",
    "row_selector",
    "task_axis_rows",
    "task_frame_id",
]

#: Task axes that can be chosen. Translational axes of the task frame's origin, in world axes.
TRANSLATION_AXES = ("x", "y", "z")
#: Angular axes (rows of the angular Jacobian, world axes). Reserved: see ``task_axes``.
ROTATION_AXES = ("rx", "ry", "rz")
_AXIS_ROW = {"x": 0, "y": 1, "z": 2, "rx": 3, "ry": 4, "rz": 5}


def task_frame_id(model: pin.Model, name: str) -> int:
    """Id of the frame ``name``. A link and the fixed joint into it can share a name (they sit
    at the same placement): the link's (BODY) frame is taken then.

    Raises:
        FrameNotFound: The model has no frame ``name`` (the message lists the frames).
    """
    if not model.existFrame(name):
        raise FrameNotFound(name, [f.name for f in model.frames], what="task frame")
    ids = [i for i, f in enumerate(model.frames) if f.name == name]
    bodies = [i for i in ids if model.frames[i].type == pin.FrameType.BODY]
    return (bodies or ids)[0]


def task_axis_rows(task_axes: tuple[str, ...] | list[str],
                   nv: int) -> tuple[tuple[str, ...], np.ndarray]:
    """Check the task axes of an arm with ``nv`` joints and give their Jacobian rows.

    Args:
        task_axes: A non-empty subset of ``("x", "y", "z")``, in the order of the task vector.
        nv: Number of joints of the arm (the task cannot have more axes).

    Returns:
        The axes as a tuple, and the rows of the frame Jacobian they select (``x`` is row 0).

    Raises:
        RobotLoadError: No axis, an unknown, orientation or repeated axis, or more axes than
            joints.
    """
    axes = tuple(task_axes)
    if not axes:
        raise RobotLoadError("task_axes is empty: choose at least one of x, y, z")
    for a in axes:
        if a in ROTATION_AXES:
            raise RobotLoadError(
                f"task axis {a!r}: orientation task axes are not supported in this version; "
                f"allowed: {', '.join(TRANSLATION_AXES)}"
            )
        if a not in TRANSLATION_AXES:
            raise RobotLoadError(
                f"unknown task axis {a!r}{suggest(a, TRANSLATION_AXES)}; allowed: "
                f"{', '.join(TRANSLATION_AXES)}"
            )
    if len(set(axes)) != len(axes):
        raise RobotLoadError(f"task_axes has a repeated axis: {list(axes)}")
    if len(axes) > nv:
        raise RobotLoadError(
            f"{len(axes)} task axes for {nv} joints: the task cannot have more "
            "axes than the arm has joints"
        )
    return axes, np.array([_AXIS_ROW[a] for a in axes])


def row_selector(rows: np.ndarray) -> slice | np.ndarray:
    """``rows`` as a slice when they are contiguous (faster than fancy indexing in the loop),
    else ``rows`` itself."""
    r0 = int(rows[0])
    contiguous = np.array_equal(rows, np.arange(r0, r0 + len(rows)))
    return slice(r0, r0 + len(rows)) if contiguous else rows
