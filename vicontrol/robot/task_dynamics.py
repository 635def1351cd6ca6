"""Task-space dynamics of the paper's Eq. (13), for any number of joints and task axes.

From the joint-space terms at one state (``J``, ``M^-1``, ``C``, ``G``, ``Jdot``):

* ``Lambda^-1 = J M^-1 J^T`` and ``M_x = Lambda``, with a damped inverse near singularities
  (:func:`damped_inverse`);
* ``J_bar = M^-1 J^T M_x`` (dynamically consistent generalised inverse; ``J^-1`` when square);
* ``C_x = J_bar^T C J_bar - M_x Jdot J_bar`` and ``G_x = J_bar^T G``.

For a square, non-singular ``J`` these are exactly ``J^-T M J^-1``,
``J^-T (C - M J^-1 Jdot) J^-1`` and ``J^-T G``. Two task axes use the closed forms of a
symmetric 2x2 matrix (faster in the loop; the numbers are the same).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

__all__ = [
    "DEFAULT_MAX_DAMPING",
    "DEFAULT_SINGULAR_THRESHOLD",
    "TaskDynamics",
    "damped_inverse",
    "manipulability",
    "task_space_dynamics",
]

#: Default damping of the task-space inverse: below this smallest singular value of
#: ``J M^-1 J^T`` [1/kg] the inverse is damped (see :func:`damped_inverse`).
DEFAULT_SINGULAR_THRESHOLD = 1e-6
#: Largest squared damping added to ``J M^-1 J^T`` at an exact singularity [1/kg^2 ... units of
#: Lambda^-1].
DEFAULT_MAX_DAMPING = 1e-4


class TaskDynamics(NamedTuple):
    """Task-space dynamics of Eq. (13) at one state.

    Attributes:
        M_x: Task inertia ``(J M^-1 J^T)^-1`` (damped near singularities) [kg].
        C_x: Task Coriolis matrix, ``C_x Xdot`` the task Coriolis force [kg/s].
        G_x: Task gravity force ``J_bar^T G`` [N].
        J_bar: Dynamically consistent inverse ``M^-1 J^T M_x`` [rad/m].
        manipulability: ``sqrt(det(J J^T))`` [m^m], 0 at a singularity.
        damping: Squared damping added to ``J M^-1 J^T`` (0 away from singularities).
    """

    M_x: np.ndarray
    C_x: np.ndarray
    G_x: np.ndarray
    J_bar: np.ndarray
    manipulability: float
    damping: float


_IDENTITIES: dict[int, np.ndarray] = {}


def _identity(m: int) -> np.ndarray:
    """``np.eye(m)``, built once per size (read-only)."""
    eye = _IDENTITIES.get(m)
    if eye is None:
        eye = _IDENTITIES[m] = np.eye(m)
        eye.setflags(write=False)
    return eye


def damped_inverse(
    A: np.ndarray,
    singular_threshold: float = DEFAULT_SINGULAR_THRESHOLD,
    max_damping: float = DEFAULT_MAX_DAMPING,
) -> tuple[np.ndarray, float]:
    """Inverse of the symmetric positive semi-definite ``A = J M^-1 J^T``, damped near zero.

    With ``s`` the smallest eigenvalue of ``A``, the result is ``(A + d I)^-1`` where
    ``d = max_damping * (1 - s/threshold)^2`` when ``s < singular_threshold`` and ``d = 0``
    otherwise. ``A`` is symmetrised first.

    Args:
        A: The task-space inverse inertia ``J M^-1 J^T`` (m x m) [1/kg].
        singular_threshold: Eigenvalue below which the inverse is damped [1/kg].
        max_damping: Damping ``d`` at ``s = 0`` [units of ``A``].

    Returns:
        The (symmetric) inverse ``M_x`` [kg] and the damping ``d`` used.
    """
    m = A.shape[0]
    if m == 2:
        (a, a01), (a10, c) = A.tolist()  # plain floats: the same arithmetic, fewer calls
        b = 0.5 * (a01 + a10)
        half_tr = 0.5 * (a + c)
        s_min = half_tr - math.sqrt(max(half_tr * half_tr - (a * c - b * b), 0.0))
    else:
        A = 0.5 * (A + A.T)
        s_min = float(np.linalg.eigvalsh(A)[0])
    d = 0.0
    if s_min < singular_threshold:
        d = max_damping * (1.0 - max(s_min, 0.0) / singular_threshold) ** 2
    if m == 2:
        a_, c_ = a + d, c + d
        det = a_ * c_ - b * b
        M_x = np.array([[c_ / det, -b / det], [-b / det, a_ / det]])
    else:
        M_x = np.linalg.inv(A + d * _identity(m))
        M_x = 0.5 * (M_x + M_x.T)
    return M_x, d


def manipulability(J: np.ndarray) -> float:
    """Yoshikawa's manipulability ``sqrt(det(J J^T))`` of a task Jacobian [m^m], 0 if singular."""
    JJ = J @ J.T
    if JJ.shape[0] == 2:
        (j00, j01), (j10, j11) = JJ.tolist()
        return math.sqrt(max(j00 * j11 - j01 * j10, 0.0))
    return math.sqrt(max(float(np.linalg.det(JJ)), 0.0))


def task_space_dynamics(
    J: np.ndarray,
    Minv: np.ndarray,
    C: np.ndarray,
    G: np.ndarray,
    Jdot: np.ndarray,
    singular_threshold: float = DEFAULT_SINGULAR_THRESHOLD,
    max_damping: float = DEFAULT_MAX_DAMPING,
) -> TaskDynamics:
    """Task-space dynamics ``M_x, C_x, G_x`` of Eq. (13) from the joint-space terms.

    Args:
        J: Task Jacobian (m x n) [m/rad].
        Minv: Inverse joint-space inertia (n x n) [1/(kg m^2)].
        C: Coriolis matrix (n x n) [N m s].
        G: Gravity torques (n) [N m].
        Jdot: Time derivative of ``J`` [m/(rad s)].
        singular_threshold: See :func:`damped_inverse` [1/kg].
        max_damping: See :func:`damped_inverse`.

    Returns:
        ``M_x``, ``C_x``, ``G_x``, ``J_bar``, the manipulability and the damping used.
    """
    Minv_JT = Minv @ J.T
    M_x, d = damped_inverse(J @ Minv_JT, singular_threshold, max_damping)
    J_bar = Minv_JT @ M_x
    C_x = J_bar.T @ C @ J_bar - M_x @ Jdot @ J_bar
    G_x = J_bar.T @ G
    return TaskDynamics(M_x, C_x, G_x, J_bar, manipulability(J), d)
