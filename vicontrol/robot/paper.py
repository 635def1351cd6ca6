"""The paper's two-link arm: closed forms of Eqs. (50)-(52) and loaders for the shipped URDF.

The closed forms are written for point masses ``m1, m2`` at distances ``r1, r2`` from their
joints, joint 2 at ``l1`` from joint 1, and rotational inertias ``i1, i2`` about z at the masses.
With ``r = l`` and ``i = 0`` they are the paper's Eqs. (50)-(52), corrected as in
docs/paper-realisation.md (the printed ``M11`` and ``C`` are garbled).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: Folder of the URDFs shipped with the project.
ROBOTS_DIR = Path(__file__).resolve().parents[2] / "robots"
#: The paper's two-link arm.
TWO_LINK_URDF = ROBOTS_DIR / "two_link_paper.urdf"
#: Gravity of the paper's Eq. (52): the arm moves in a vertical x-y plane [m/s^2].
PAPER_GRAVITY = (0.0, -9.8, 0.0)
#: True parameters (Sec. 4.2) [kg, m].
TRUE_PARAMS = {"m1": 1.0, "m2": 1.0, "l1": 1.0, "r1": 1.0, "r2": 1.0}
#: Nominal parameters as an inertial perturbation: masses 0.8, 0.9 kg at 1.1 m and 0.9 m.
NOMINAL_PARAMS = {"m1": 0.8, "m2": 0.9, "l1": 1.0, "r1": 1.1, "r2": 0.9}
#: The same nominal model as a link perturbation (see vicontrol.robot.uncertainty).
NOMINAL_PERTURBATION = {
    "link1": {"mass": 0.8, "com": (1.1, 0.0, 0.0)},
    "link2": {"mass": 0.9, "com": (0.9, 0.0, 0.0)},
}


def mass_matrix(q, m1, m2, l1, r1, r2, i1=0.0, i2=0.0):
    """``M(q)`` of the point-mass two-link arm [kg m^2]."""
    c2 = np.cos(q[1])
    m11 = m1 * r1**2 + m2 * (l1**2 + r2**2 + 2 * l1 * r2 * c2) + i1 + i2
    m12 = m2 * (r2**2 + l1 * r2 * c2) + i2
    m22 = m2 * r2**2 + i2
    return np.array([[m11, m12], [m12, m22]])


def coriolis_vector(q, v, m1, m2, l1, r1, r2):
    """Coriolis and centrifugal torques ``C(q, v) v`` [N m] (unique, unlike ``C``)."""
    h = m2 * l1 * r2 * np.sin(q[1])
    return np.array([-h * (2 * v[0] * v[1] + v[1] ** 2), h * v[0] ** 2])


def gravity_vector(q, m1, m2, l1, r1, r2, g=9.8):
    """Gravity torques ``G(q)`` [N m] for gravity ``g`` along -y."""
    c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
    return np.array([(m1 * r1 + m2 * l1) * g * c1 + m2 * r2 * g * c12, m2 * r2 * g * c12])


def paper_robot(nominal: bool = False):
    """The shipped two-link arm as a :class:`~vicontrol.robot.RobotModel` (task x, y; g along -y).

    Args:
        nominal: Return the controller's nominal model (the paper's nominal parameters as an
            inertial perturbation) instead of the true one.
    """
    from vicontrol.robot.model import RobotModel
    from vicontrol.robot.uncertainty import perturb_inertials

    robot = RobotModel.from_urdf(TWO_LINK_URDF, "ee", ("x", "y"), PAPER_GRAVITY)
    return perturb_inertials(robot, NOMINAL_PERTURBATION) if nominal else robot
