"""Robot models from URDF on Pinocchio: the joint- and task-space terms of one arm.

A :class:`RobotModel` wraps one Pinocchio model built from a URDF (a file, an XML string or an
``example-robot-data`` name, loaded by :mod:`vicontrol.robot.loading`), a named task frame and a
chosen set of task axes (any of ``x, y, z, rx, ry, rz``). Every quantity is in SI units and in
the world frame of the URDF; Jacobians are ``LOCAL_WORLD_ALIGNED`` (the velocity of the task
frame's origin and its angular velocity, in world axes) and orientation errors are ``log3``
rotation vectors in world axes (:mod:`vicontrol.robot.task_frame` states the convention).
``q`` is Pinocchio's configuration (``nq`` entries: ``(cos, sin)`` for a continuous joint) and
``v`` has ``nv``; :meth:`RobotModel.joint_angles` gives one angle per joint
(:mod:`vicontrol.robot.joints`) and :meth:`RobotModel.integrate` steps ``q``.
:meth:`RobotModel.compute` gives ``M, C, G, J, Jdot v`` at one state;
:meth:`RobotModel.task_dynamics` the task-space terms of Eq. (13)
(:mod:`vicontrol.robot.task_dynamics`); :meth:`RobotModel.inverse_kinematics` a ``q`` for a
task position (:mod:`vicontrol.robot.ik`).

The constructors from URDF files, text and robot names are in
:mod:`vicontrol.robot.model_loaders`. The task frame and axes are checked by
:mod:`vicontrol.robot.task_frame`, ``q, v`` by :mod:`vicontrol.robot.state` and the limits
read by :mod:`vicontrol.robot.joint_limits`. The
names that lived here before the splits (``TaskDynamics``, ``DEFAULT_MAX_DAMPING``,
``DEFAULT_SINGULAR_THRESHOLD``, ``parse_urdf_xml``, ``example_robot_names``, ``JointLimits``,
``RobotState``, ``TRANSLATION_AXES``, ``ROTATION_AXES``) are re-exported.
"""

from __future__ import annotations

import copy

import numpy as np
import pinocchio as pin

from vicontrol.exceptions import RobotLoadError
from vicontrol.robot.ik import solve_task_position, wrap_revolute_angles
from vicontrol.robot.joint_limits import JointLimits
from vicontrol.robot.joints import check_joint_kinds, configuration, joint_angles
from vicontrol.robot.loading import apply_gravity, example_robot_names, parse_urdf_xml
from vicontrol.robot.locking import MimicJoint
from vicontrol.robot.model_loaders import RobotModelLoaders
from vicontrol.robot.state import RobotState, configuration_vector, joint_vector
from vicontrol.robot.task_dynamics import (
    DEFAULT_MAX_DAMPING,
    DEFAULT_SINGULAR_THRESHOLD,
    TaskDynamics,
    task_space_dynamics,
)
from vicontrol.robot.task_frame import (
    ROTATION_AXES,
    TRANSLATION_AXES,
    orientation_error,
    rotation_task_position,
    row_selector,
    task_axis_rows,
    task_frame_id,
)

__all__ = [
    "DEFAULT_MAX_DAMPING",
    "DEFAULT_SINGULAR_THRESHOLD",
    "ROTATION_AXES",
    "TRANSLATION_AXES",
    "JointLimits",
    "RobotModel",
    "RobotState",
    "TaskDynamics",
    "example_robot_names",
    "parse_urdf_xml",
]


class RobotModel(RobotModelLoaders):
    """A fixed-base arm: Pinocchio model, task frame, task axes and gravity.

    Args:
        model: The Pinocchio model (copied; the caller's model is never modified).
        task_frame: Name of the frame whose origin is the task point (end-effector).
        task_axes: Task axes, a subset of ``("x", "y", "z", "rx", "ry", "rz")`` in world axes.
        gravity: Gravity vector in world axes [m/s^2]; ``None`` keeps the model's.
        urdf_xml: The URDF text the model came from (needed to perturb inertials).
        package_dirs: Folders searched for ``package://`` meshes.
        source: A human-readable name of where the model came from.
        q0: A reference configuration (the example-robot-data posture, or neutral).
        locked_joints: Joints removed from the model, with the position they are locked at.
        warnings: Warnings found while loading (meshes that cannot be found, ...), kept as the
            attribute ``warnings``.
        mimic_joints: Mimicking joints locked out of ``model`` and driven from their leader
            (:meth:`mimic_positions`; see :mod:`vicontrol.robot.loading`).
    """

    def __init__(
        self,
        model: pin.Model,
        task_frame: str,
        task_axes: tuple[str, ...] | list[str] = ("x", "y", "z"),
        gravity: np.ndarray | list[float] | None = None,
        *,
        urdf_xml: str | None = None,
        package_dirs: tuple[str, ...] = (),
        source: str = "<model>",
        q0: np.ndarray | None = None,
        locked_joints: dict[str, float] | None = None,
        warnings: list[str] | None = None,
        mimic_joints: dict[str, MimicJoint] | None = None,
    ):
        self.model = model.copy() if hasattr(model, "copy") else copy.deepcopy(model)
        self.warnings: list[str] = list(warnings or [])
        self.urdf_xml = urdf_xml
        self.package_dirs = tuple(package_dirs)
        self.source = source
        self.locked_joints = dict(locked_joints or {})
        check_joint_kinds(self.model, source)
        self.mimic_joints: dict[str, MimicJoint] = dict(mimic_joints or {})
        for follower, rule in self.mimic_joints.items():
            if task_frame in rule.frames:
                raise RobotLoadError(
                    f"{source}: task frame {task_frame!r} is moved by mimic joint {follower!r} "
                    f"(which follows {rule.leader!r}); choose a task frame upstream of it",
                    key_path="task_frame")
        if gravity is not None:
            apply_gravity(self.model, gravity)
        self.data = self.model.createData()
        self.frame_id = task_frame_id(self.model, task_frame)
        self.task_frame = task_frame
        self.task_axes, self.rows = task_axis_rows(task_axes, self.model.nv)
        self._row_sel = row_selector(self.rows)
        self.q0 = pin.neutral(self.model) if q0 is None else np.asarray(q0, float).copy()
        self.limits = JointLimits.of_model(self.model)
        self._rotation_rows = [i for i, r in enumerate(self.rows) if r >= 3]
        self.orientation_reference = self.frame_rotation(self.q0)

    def set_orientation_reference(self, R_ref) -> None:
        """Set the orientation ``R_ref`` (3x3, world from task frame) the rotation axes' task
        position is measured from (default: the task frame's at ``q0``); see
        :func:`~vicontrol.robot.task_frame.rotation_task_position`."""
        R_ref = np.asarray(R_ref, dtype=float)
        if R_ref.shape != (3, 3) or not np.allclose(R_ref @ R_ref.T, np.eye(3), atol=1e-9):
            raise RobotLoadError(f"orientation reference must be a 3x3 rotation matrix, got "
                                 f"{R_ref.tolist()!r}")
        self.orientation_reference = R_ref.copy()

    def with_model(self, model: pin.Model, urdf_xml: str | None = None, source: str | None = None):
        """A new RobotModel with another Pinocchio model and the same frame, axes, gravity and
        orientation reference."""
        other = RobotModel(
            model,
            self.task_frame,
            self.task_axes,
            np.array(self.model.gravity.linear),
            urdf_xml=urdf_xml if urdf_xml is not None else self.urdf_xml,
            package_dirs=self.package_dirs,
            source=source or self.source,
            q0=self.q0,
            locked_joints=self.locked_joints,
            warnings=self.warnings,
            mimic_joints=self.mimic_joints,
        )
        other.orientation_reference = self.orientation_reference.copy()
        return other

    # ------------------------------------------------------------------ properties
    @property
    def nq(self) -> int:
        """Number of configuration coordinates (``nv`` plus one per continuous joint)."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Number of joint velocities (one per joint)."""
        return self.model.nv

    @property
    def n_task(self) -> int:
        """Number of task axes ``m``."""
        return len(self.task_axes)

    @property
    def joint_names(self) -> list[str]:
        """Names of the actuated joints, in the order of ``v`` and :meth:`joint_angles`."""
        return [self.model.names[i] for i in range(1, self.model.njoints)]

    @property
    def frame_names(self) -> list[str]:
        """Names of every frame of the model."""
        return [f.name for f in self.model.frames]

    @property
    def gravity(self) -> np.ndarray:
        """Gravity vector in world axes [m/s^2]."""
        return np.array(self.model.gravity.linear)

    def total_mass(self) -> float:
        """Sum of the link masses [kg]."""
        return float(sum(self.model.inertias[i].mass for i in range(1, self.model.njoints)))

    def check_state(self, q, v=None) -> tuple[np.ndarray, np.ndarray]:
        """``q`` [rad] as Pinocchio's configuration (``nq`` entries) and ``v`` [rad/s] with one
        entry per joint (``v`` defaults to zeros). With continuous joints ``q`` may also be one
        angle per joint (``nv`` entries, see :func:`~vicontrol.robot.state.configuration_vector`).

        Raises:
            ParameterError: (a ``ValueError``) ``q`` or ``v`` has the wrong size; the message
                names the argument, the size found, the size expected and the joints.
        """
        names = self.joint_names
        q = configuration_vector(self.model, q, names)
        v = np.zeros(self.nv) if v is None else joint_vector("v", v, names)
        return q, v

    # ------------------------------------------------------------------ configurations
    def joint_angles(self, q, previous=None) -> np.ndarray:
        """One angle [rad] (or position [m]) per joint, size ``nv``: what to record and plot.
        A continuous joint's angle is unwrapped against ``previous`` (the angles of the sample
        before) so a turn past +-pi shows no jump (:func:`~vicontrol.robot.joints.joint_angles`);
        without continuous joints this is ``q``."""
        return joint_angles(self.model, self.check_state(q)[0], previous)

    def configuration(self, angles) -> np.ndarray:
        """Pinocchio's configuration ``q`` (size ``nq``) of one angle per joint (size ``nv``)."""
        return configuration(self.model, joint_vector("angles", angles, self.joint_names))

    def integrate(self, q, dv) -> np.ndarray:
        """``q`` moved by the joint displacement ``dv`` (``v dt``, size ``nv``): ``q + dv``
        without continuous joints, ``pin.integrate(model, q, dv)`` with them. A simulator must
        step ``q_next = pin.integrate(model, q, v dt)``, never ``q + dt v``, for such arms."""
        if self.nq == self.nv:
            return q + dv
        return np.array(pin.integrate(self.model, q, dv))

    def difference(self, q0, q1) -> np.ndarray:
        """The joint displacement (size ``nv``) taking ``q0`` to ``q1``: ``pin.difference``."""
        return np.array(pin.difference(self.model, self.check_state(q0)[0],
                                       self.check_state(q1)[0]))

    def mimic_positions(self, q) -> dict[str, float]:
        """Position of each mimicking joint at ``q`` [rad or m]: ``multiplier * q_leader +
        offset``, with ``q_leader`` the leader's angle (its locked position if it is locked)."""
        angles = self.joint_angles(q)
        out = {}
        for follower, rule in self.mimic_joints.items():
            if rule.leader in self.locked_joints:
                lead = float(self.locked_joints[rule.leader])
            else:
                lead = float(angles[self.model.joints[self.model.getJointId(rule.leader)].idx_v])
            out[follower] = rule.multiplier * lead + rule.offset
        return out

    # ------------------------------------------------------------------ joint space
    def mass_matrix(self, q) -> np.ndarray:
        """Joint-space inertia ``M(q)`` [kg m^2], symmetric."""
        q, _ = self.check_state(q)
        M = pin.crba(self.model, self.data, q)
        return np.triu(M) + np.triu(M, 1).T

    def coriolis_matrix(self, q, v) -> np.ndarray:
        """Coriolis matrix ``C(q, v)`` (Pinocchio's, with ``Mdot - 2C`` skew-symmetric)."""
        q, v = self.check_state(q, v)
        return np.array(pin.computeCoriolisMatrix(self.model, self.data, q, v))

    def coriolis_vector(self, q, v) -> np.ndarray:
        """Coriolis and centrifugal torques ``C(q, v) v`` [N m]."""
        q, v = self.check_state(q, v)
        return pin.nonLinearEffects(self.model, self.data, q, v) - pin.computeGeneralizedGravity(
            self.model, self.data, q
        )

    def gravity_vector(self, q) -> np.ndarray:
        """Gravity torques ``G(q)`` [N m]."""
        q, _ = self.check_state(q)
        return np.array(pin.computeGeneralizedGravity(self.model, self.data, q))

    def forward_dynamics(self, q, v, tau) -> np.ndarray:
        """Joint accelerations ``M^-1 (tau - C v - G)`` by ABA [rad/s^2]."""
        return np.array(pin.aba(self.model, self.data, q, v, tau))

    def kinetic_energy(self, q, v) -> float:
        """Kinetic energy [J]."""
        return float(pin.computeKineticEnergy(self.model, self.data, q, v))

    def potential_energy(self, q) -> float:
        """Potential energy in the model's gravity field [J]."""
        return float(pin.computePotentialEnergy(self.model, self.data, q))

    # ------------------------------------------------------------------ task space
    def frame_position(self, q) -> np.ndarray:
        """World position of the task frame's origin [m] (all three coordinates)."""
        q, _ = self.check_state(q)
        pin.forwardKinematics(self.model, self.data, q)
        return np.array(pin.updateFramePlacement(self.model, self.data, self.frame_id).translation)

    def frame_rotation(self, q) -> np.ndarray:
        """World orientation of the task frame (3x3 rotation matrix)."""
        q, _ = self.check_state(q)
        pin.forwardKinematics(self.model, self.data, q)
        return np.array(pin.updateFramePlacement(self.model, self.data, self.frame_id).rotation)

    def orientation_error(self, R_target, R) -> np.ndarray:
        """``log3(R_target R^T)`` [rad, world axes]: the rotation taking ``R`` to ``R_target``
        (:func:`~vicontrol.robot.task_frame.orientation_error`)."""
        return orientation_error(R_target, R)

    def task_position(self, q) -> np.ndarray:
        """Task position ``X = L(q)``: the chosen axes of the frame's origin [m] and, for the
        rotation axes, of ``log3(R R_ref^T)`` [rad] (:meth:`set_orientation_reference`)."""
        p = self.frame_position(q)
        if not self._rotation_rows:
            return p[self.rows]
        r = rotation_task_position(self.data.oMf[self.frame_id].rotation,
                                   self.orientation_reference)
        return np.concatenate([p, r])[self.rows]

    def frame_jacobian(self, q) -> np.ndarray:
        """Full 6 x nv ``LOCAL_WORLD_ALIGNED`` Jacobian of the task frame."""
        q, _ = self.check_state(q)
        return np.array(
            pin.computeFrameJacobian(self.model, self.data, q, self.frame_id,
                                     pin.LOCAL_WORLD_ALIGNED)
        )

    def task_jacobian(self, q) -> np.ndarray:
        """Task Jacobian ``J`` (task rows) [m/rad, rad/rad]."""
        return self.frame_jacobian(q)[self.rows]

    def task_velocity(self, q, v) -> np.ndarray:
        """Task velocity ``J v`` [m/s, rad/s]."""
        q, v = self.check_state(q, v)
        return self.task_jacobian(q) @ v

    def task_jdot_v(self, q, v) -> np.ndarray:
        """``Jdot v`` [m/s^2, rad/s^2]: classical acceleration of the frame origin (and angular
        acceleration) at zero ``q''``."""
        q, v = self.check_state(q, v)
        pin.forwardKinematics(self.model, self.data, q, v, np.zeros(self.nv))
        acc = pin.getFrameClassicalAcceleration(
            self.model, self.data, self.frame_id, pin.LOCAL_WORLD_ALIGNED
        )
        return np.array(acc.vector)[self.rows]

    def compute(self, q, v) -> RobotState:
        """All joint- and task-space terms at ``(q, v)``."""
        q, v = self.check_state(q, v)
        return self.compute_unchecked(q.copy(), v.copy())

    def compute_unchecked(self, q: np.ndarray, v: np.ndarray) -> RobotState:
        """:meth:`compute` without the size checks (float arrays ``q`` of size nq, ``v`` nv)."""
        model, data, fid = self.model, self.data, self.frame_id
        # the bindings return new arrays, and crba and computeMinverse return them symmetric
        # (both triangles): nothing to copy or mirror here
        M = pin.crba(model, data, q)
        Minv = pin.computeMinverse(model, data, q)
        G = pin.computeGeneralizedGravity(model, data, q)
        # last: its forward pass leaves the joint placements, Jacobians and their time
        # variation in data, as computeJointJacobiansTimeVariation would (to the bit, checked
        # on every shipped arm), so the frame's J and Jdot are read from it
        C = pin.computeCoriolisMatrix(model, data, q, v)
        oMf = pin.updateFramePlacement(model, data, fid)
        sel = self._row_sel
        # the task rows of the new 6 x nv arrays the bindings return (contiguous row slices)
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[sel]
        Jdot = pin.getFrameJacobianTimeVariation(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[sel]
        if self._rotation_rows:
            X = np.concatenate([oMf.translation, rotation_task_position(
                oMf.rotation, self.orientation_reference)])[sel]
        else:
            X = oMf.translation[sel].copy()
        return RobotState(q, v, M, C, C @ v, G, J, Jdot, Jdot @ v, X, J @ v, Minv)

    def task_dynamics(
        self,
        state: RobotState,
        singular_threshold: float = DEFAULT_SINGULAR_THRESHOLD,
        max_damping: float = DEFAULT_MAX_DAMPING,
    ) -> TaskDynamics:
        """Task-space dynamics ``M_x, C_x, G_x`` of Eq. (13) at ``state``
        (:func:`~vicontrol.robot.task_dynamics.task_space_dynamics`).

        Near a singularity the inverse of ``J M^-1 J^T`` is damped as
        :func:`~vicontrol.robot.task_dynamics.damped_inverse` says; the damping used is returned
        as ``damping``.
        """
        return task_space_dynamics(state.J, state.Minv, state.C, state.G, state.Jdot,
                                   singular_threshold, max_damping)

    def inverse_kinematics(self, X_target, q_init=None, tol: float = 1e-10, max_iter: int = 200,
                           damping: float = 1e-6) -> np.ndarray:
        """Joint positions (Pinocchio's ``q``, size ``nq``) that put the task point at
        ``X_target`` (damped Gauss-Newton from ``q_init``, default ``q0``, stepped by
        :meth:`integrate`; see :func:`~vicontrol.robot.ik.solve_task_position`), with revolute
        angles wrapped into (-pi, pi] where the limits allow.

        Raises:
            InverseKinematicsError: when no solution within ``tol`` [m] is found (unreachable
                target); a ``ConfigError`` (and ``ValueError``) naming the target and residual.
        """
        q_init = self.q0 if q_init is None else self.check_state(q_init)[0]
        q = solve_task_position(self.task_position, self.task_jacobian, X_target, q_init,
                                tol=tol, max_iter=max_iter, damping=damping, robot=self.source,
                                step=None if self.nq == self.nv else self.integrate)
        return wrap_revolute_angles(self.model, self.limits.lower, self.limits.upper, q)

    def __repr__(self) -> str:
        return (f"RobotModel({self.source!r}, nv={self.nv}, task_frame={self.task_frame!r}, "
                f"task_axes={self.task_axes})")

