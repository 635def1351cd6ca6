"""The desired motion of a task with rotation axes: a path for the translations, a target for
the orientation.

:class:`TaskTrajectory` joins a :class:`~vicontrol.trajectory.paths.Trajectory` written for the
task's translational axes (``desired.motion``) and an
:class:`~vicontrol.trajectory.orientation.OrientationTarget` (``desired.orientation``) into task
vectors. Rotation rows hold the target through a moving reference (the convention of
:mod:`vicontrol.trajectory.orientation`): the simulator sets the models' orientation reference
to :meth:`TaskTrajectory.orientation_at` ``(t)`` each step, so the rotation rows of ``X_d`` are
0, of ``X_d'`` the rows of ``omega_d`` and of ``X_d''`` those of ``alpha_d``.
"""

from __future__ import annotations

import numpy as np

from vicontrol.trajectory.orientation import OrientationTarget
from vicontrol.trajectory.paths import Trajectory


class TaskTrajectory(Trajectory):
    """Translations from ``motion``, rotations from ``orientation``.

    Args:
        motion: The path of the translational task axes (``dim`` = their number; may be
            ``None`` for a task of rotation axes only).
        orientation: The orientation target.
        rows: Rows of the task axes in the 6-row frame Jacobian (0-2 translations, 3-5
            rotations).
    """

    def __init__(self, motion: Trajectory | None, orientation: OrientationTarget, rows):
        rows = np.asarray(rows)
        self.motion = motion
        self.orientation = orientation
        self.rows = rows
        self._lin = np.where(rows < 3)[0]
        self._rot = np.where(rows >= 3)[0]
        self._rot_rows = rows[self._rot] - 3
        self.dim = len(rows)
        n_lin = 0 if motion is None else motion.dim
        if n_lin != len(self._lin):
            raise ValueError(f"the motion has {n_lin} axes, the task {len(self._lin)} "
                             "translational axes")

    def orientation_at(self, t: float) -> np.ndarray:
        """``R_d(t)``, the orientation reference of the models at ``t``."""
        return self.orientation.sample(t)[0]

    def sample_pose(self, t: float):
        """``X_d, X_d', X_d''`` and ``R_d`` at ``t``."""
        X, Xd, Xdd = np.zeros(self.dim), np.zeros(self.dim), np.zeros(self.dim)
        if self.motion is not None:
            X[self._lin], Xd[self._lin], Xdd[self._lin] = self.motion.sample(t)
        R, omega, alpha = self.orientation.sample(t)
        Xd[self._rot] = omega[self._rot_rows]
        Xdd[self._rot] = alpha[self._rot_rows]
        return X, Xd, Xdd, R

    def sample(self, t):
        return self.sample_pose(t)[:3]


def world_position(motion: Trajectory | None, rows, base: np.ndarray):
    """``t -> p_d(t)`` [m, world]: the motion's translational axes, the other coordinates from
    ``base``."""
    rows = np.asarray(rows)
    lin = rows[rows < 3]
    base = np.array(base, float)

    def position(t: float) -> np.ndarray:
        p = base.copy()
        if motion is not None:
            p[lin] = motion.sample(t)[0]
        return p

    return position
