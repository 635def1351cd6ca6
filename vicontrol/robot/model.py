"""Robot models from URDF on Pinocchio: joint-space and task-space dynamics.

A :class:`RobotModel` wraps one Pinocchio model built from a URDF (a file, an XML string or an
``example-robot-data`` name), a named task frame and a chosen set of task axes. Every quantity is
in SI units and in the world frame of the URDF; Jacobians are ``LOCAL_WORLD_ALIGNED`` (the
velocity of the task frame's origin expressed in world axes).

Task-space dynamics follow the paper's Eq. (13), written for any number of joints:

* ``Lambda^-1 = J M^-1 J^T`` and ``M_x = Lambda``, with a damped inverse near singularities;
* ``J_bar = M^-1 J^T M_x`` (dynamically consistent generalised inverse; ``J^-1`` when square);
* ``C_x = J_bar^T C J_bar - M_x Jdot J_bar`` and ``G_x = J_bar^T G``.

For a square, non-singular ``J`` these are exactly ``J^-T M J^-1``,
``J^-T (C - M J^-1 Jdot) J^-1`` and ``J^-T G``.
"""

from __future__ import annotations

import contextlib
import copy
import math
import os
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from vicontrol.exceptions import FrameNotFound, RobotLoadError, suggest
from vicontrol.robot.urdf_checks import check_urdf

#: Task axes that can be chosen. Translational axes of the task frame's origin, in world axes.
TRANSLATION_AXES = ("x", "y", "z")
#: Angular axes (rows of the angular Jacobian, world axes). Reserved: see ``task_axes``.
ROTATION_AXES = ("rx", "ry", "rz")
_AXIS_ROW = {"x": 0, "y": 1, "z": 2, "rx": 3, "ry": 4, "rz": 5}

#: Default damping of the task-space inverse: below this smallest singular value of
#: ``J M^-1 J^T`` [1/kg] the inverse is damped (see :meth:`RobotModel.task_dynamics`).
DEFAULT_SINGULAR_THRESHOLD = 1e-6
#: Largest squared damping added to ``J M^-1 J^T`` at an exact singularity [1/kg^2 ... units of
#: Lambda^-1].
DEFAULT_MAX_DAMPING = 1e-4


@dataclass(frozen=True)
class JointLimits:
    """Joint limits read from the URDF, one entry per velocity coordinate.

    Attributes:
        lower: Lower position limits [rad or m] (``-inf`` for continuous joints).
        upper: Upper position limits [rad or m].
        velocity: Velocity limits [rad/s or m/s].
        effort: Effort limits [N m or N].
    """

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray


class RobotState(NamedTuple):
    """Everything a controller needs at one state ``(q, v)``, computed by one call.

    Attributes:
        q: Joint positions [rad].
        v: Joint velocities [rad/s].
        M: Joint-space inertia matrix, symmetric [kg m^2].
        C: Coriolis matrix with ``C v`` the Coriolis and centrifugal torques [N m s].
        Cv: Coriolis and centrifugal torques ``C(q, v) v`` [N m].
        G: Gravity torques [N m].
        J: Task Jacobian (task rows, ``LOCAL_WORLD_ALIGNED``) [m/rad].
        Jdot: Time derivative of ``J`` [m/(rad s)].
        Jdot_v: ``Jdot v``, the task acceleration at zero joint acceleration [m/s^2].
        X: Task position [m].
        Xdot: Task velocity ``J v`` [m/s].
        Minv: Inverse of ``M`` [1/(kg m^2)].
    """

    q: np.ndarray
    v: np.ndarray
    M: np.ndarray
    C: np.ndarray
    Cv: np.ndarray
    G: np.ndarray
    J: np.ndarray
    Jdot: np.ndarray
    Jdot_v: np.ndarray
    X: np.ndarray
    Xdot: np.ndarray
    Minv: np.ndarray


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


def _check_urdf_file(path: Path) -> str:
    if not path.exists():
        raise RobotLoadError(f"URDF file not found: {path}")
    if not path.is_file():
        raise RobotLoadError(f"URDF path is not a file: {path}")
    return path.read_text(encoding="utf-8", errors="replace")


def parse_urdf_xml(xml: str, source: str) -> ET.Element:
    """Parse URDF text, turning XML errors into a :class:`RobotLoadError` with the line."""
    try:
        root = ET.fromstring(xml)
    except ET.ParseError as exc:
        line, col = exc.position
        raise RobotLoadError(
            f"malformed URDF {source}: XML error at line {line}, column {col}: {exc}"
        ) from None
    if root.tag != "robot":
        raise RobotLoadError(
            f"malformed URDF {source}: root element is <{root.tag}>, expected <robot>")
    return root


@contextlib.contextmanager
def _captured_stderr(lines: list[str]):
    """Collect what C++ code (urdfdom) writes to file descriptor 2 into ``lines``."""
    try:
        fd = os.dup(2)
    except OSError:  # pragma: no cover - no stderr at all
        yield
        return
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        try:
            os.dup2(tmp.fileno(), 2)
            yield
        finally:
            os.dup2(fd, 2)
            os.close(fd)
            tmp.seek(0)
            lines.extend(ln.strip() for ln in tmp.read().decode("utf-8", "replace").splitlines()
                         if ln.strip())


def _urdfdom_cause(lines: list[str]) -> str:
    """The first error urdfdom printed (``"Error:   joint [j1]: ..."``), or ``""``."""
    for ln in lines:
        if ln.startswith("Error:"):
            return ln[len("Error:"):].strip()
    return ""


def example_robot_names() -> list[str]:
    """Names accepted by :meth:`RobotModel.from_example_robot_data`."""
    try:
        from example_robot_data.robots_loader import ROBOTS
    except ImportError:  # pragma: no cover - dependency of the package
        return []
    return sorted(ROBOTS)


class RobotModel:
    """A fixed-base arm: Pinocchio model, task frame, task axes and gravity.

    Args:
        model: The Pinocchio model (copied; the caller's model is never modified).
        task_frame: Name of the frame whose origin is the task point (end-effector).
        task_axes: Task axes, a subset of ``("x", "y", "z")`` in world axes.
        gravity: Gravity vector in world axes [m/s^2]; ``None`` keeps the model's.
        urdf_xml: The URDF text the model came from (needed to perturb inertials).
        package_dirs: Folders searched for ``package://`` meshes.
        source: A human-readable name of where the model came from.
        q0: A reference configuration (the example-robot-data posture, or neutral).
        locked_joints: Joints removed from the model, with the position they are locked at.
        warnings: Warnings found while loading (meshes that cannot be found, ...), kept as the
            attribute ``warnings``.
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
    ):
        self.model = model.copy() if hasattr(model, "copy") else copy.deepcopy(model)
        self.warnings: list[str] = list(warnings or [])
        self.urdf_xml = urdf_xml
        self.package_dirs = tuple(package_dirs)
        self.source = source
        self.locked_joints = dict(locked_joints or {})
        if self.model.nq != self.model.nv:
            raise RobotLoadError(
                f"{source}: nq = {self.model.nq} != nv = {self.model.nv}; only arms with revolute "
                "or prismatic joints are supported (no free-flyer, spherical or continuous joints "
                "with unit-circle coordinates)"
            )
        if gravity is not None:
            g = np.asarray(gravity, dtype=float)
            if g.shape != (3,) or not np.all(np.isfinite(g)):
                raise RobotLoadError(f"gravity must be 3 finite numbers [m/s^2], got {gravity!r}")
            self.model.gravity.linear = g
        self.data = self.model.createData()
        names = [f.name for f in self.model.frames]
        if not self.model.existFrame(task_frame):
            raise FrameNotFound(task_frame, names, what="task frame")
        self.task_frame = task_frame
        self.frame_id = _frame_id(self.model, task_frame)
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
        if len(axes) > self.model.nv:
            raise RobotLoadError(
                f"{len(axes)} task axes for {self.model.nv} joints: the task cannot have more "
                "axes than the arm has joints"
            )
        self.task_axes = axes
        self.rows = np.array([_AXIS_ROW[a] for a in axes])
        # a slice when the rows are contiguous (faster than fancy indexing in the loop)
        r0 = int(self.rows[0])
        contiguous = np.array_equal(self.rows, np.arange(r0, r0 + len(self.rows)))
        self._row_sel = slice(r0, r0 + len(self.rows)) if contiguous else self.rows
        self._il = np.tril_indices(self.model.nv, -1)
        self.q0 = pin.neutral(self.model) if q0 is None else np.asarray(q0, float).copy()
        self.limits = JointLimits(
            lower=np.array(self.model.lowerPositionLimit, dtype=float),
            upper=np.array(self.model.upperPositionLimit, dtype=float),
            velocity=np.array(self.model.velocityLimit, dtype=float),
            effort=np.array(self.model.effortLimit, dtype=float),
        )

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_urdf_string(
        cls,
        xml: str,
        task_frame: str,
        task_axes=("x", "y", "z"),
        gravity=None,
        *,
        package_dirs=(),
        source: str = "<urdf string>",
        locked_joints: dict[str, float] | None = None,
        q0=None,
        base_dir: str | os.PathLike | None = None,
    ) -> RobotModel:
        """Build from URDF text (see the class for the arguments; ``base_dir`` is the URDF's
        folder, searched first for relative mesh names).

        The joints are checked first (:func:`~vicontrol.robot.urdf_checks.check_urdf`): bad
        limits or axes raise :class:`RobotLoadError` naming the joint; a mesh that cannot be
        found adds a warning to ``warnings``. What urdfdom prints on a failure becomes the
        message instead of going to stderr.
        """
        root = parse_urdf_xml(xml, source)
        warnings = check_urdf(root, source, package_dirs, base_dir)
        printed: list[str] = []
        try:
            with _captured_stderr(printed):
                model = pin.buildModelFromXML(xml)
        except Exception as exc:  # pinocchio raises ValueError/RuntimeError with C++ text
            cause = _urdfdom_cause(printed) or str(exc).strip()
            raise RobotLoadError(f"Pinocchio could not build {source}: {cause}") from None
        full_q0 = None if q0 is None else np.asarray(q0, float)
        if locked_joints:
            model, full_q0 = _lock_joints(model, locked_joints, source, full_q0)
        return cls(
            model,
            task_frame,
            task_axes,
            gravity,
            urdf_xml=xml,
            package_dirs=tuple(package_dirs),
            source=source,
            q0=full_q0,
            locked_joints=locked_joints,
            warnings=warnings,
        )

    @classmethod
    def from_urdf(cls, path: str | os.PathLike, task_frame: str, task_axes=("x", "y", "z"),
                  gravity=None, *, package_dirs=(), locked_joints=None, q0=None) -> RobotModel:
        """Build from a URDF file. ``package_dirs`` defaults to the file's folder, its parent
        and grandparent (so ``package://<pkg>/meshes/...`` resolves for ``<pkg>/<file>`` and
        the ROS layout ``<pkg>/urdf/<file>``)."""
        p = Path(path)
        xml = _check_urdf_file(p)
        dirs = tuple(package_dirs) or (str(p.parent), str(p.parent.parent),
                                       str(p.parent.parent.parent))
        return cls.from_urdf_string(
            xml, task_frame, task_axes, gravity, package_dirs=dirs, source=str(p),
            locked_joints=locked_joints, q0=q0, base_dir=p.parent,
        )

    @classmethod
    def from_example_robot_data(cls, name: str, task_frame: str | None = None,
                                task_axes=("x", "y", "z"), gravity=None, *,
                                locked_joints=None) -> RobotModel:
        """Build from an ``example-robot-data`` robot name (``panda``, ``ur5``, ...).

        ``task_frame`` defaults to the last frame of the model (the tool frame of most arms).
        """
        try:
            from example_robot_data.robots_loader import ROBOTS
        except ImportError as exc:  # pragma: no cover
            raise RobotLoadError(
                "example-robot-data loaders are missing: pip install example-robot-data-loaders"
            ) from exc
        if name not in ROBOTS:
            raise RobotLoadError(
                f"unknown example-robot-data robot {name!r}{suggest(name, ROBOTS)}; known robots: "
                f"{', '.join(sorted(ROBOTS))}"
            )
        loader = ROBOTS[name]()
        if loader.free_flyer:
            raise RobotLoadError(
                f"example-robot-data robot {name!r} has a floating base; vicontrol controls "
                "fixed-base arms (for example panda, ur5, ur10, z1, kinova, xarm7, so100)"
            )
        xml = Path(loader.df_path).read_text(encoding="utf-8")
        dirs = (os.path.join(loader.model_path, "../.."), loader.model_path)
        if task_frame is None:
            task_frame = loader.robot.model.frames[len(loader.robot.model.frames) - 1].name
        return cls.from_urdf_string(
            xml, task_frame, task_axes, gravity, package_dirs=dirs,
            source=f"example-robot-data:{name}", locked_joints=locked_joints,
            q0=np.asarray(loader.robot.q0, float),
        )

    @classmethod
    def load(cls, source: str | os.PathLike, task_frame: str | None = None,
             task_axes=("x", "y", "z"), gravity=None, **kwargs) -> RobotModel:
        """Build from a URDF path (anything ending in ``.urdf`` or an existing file) or a name."""
        s = str(source)
        if s.endswith(".urdf") or os.path.sep in s or Path(s).exists():
            if task_frame is None:
                raise RobotLoadError(f"{s}: task_frame is required for a URDF file")
            return cls.from_urdf(s, task_frame, task_axes, gravity, **kwargs)
        return cls.from_example_robot_data(s, task_frame, task_axes, gravity, **kwargs)

    def with_model(self, model: pin.Model, urdf_xml: str | None = None, source: str | None = None):
        """A new RobotModel with another Pinocchio model and the same frame, axes and gravity."""
        return RobotModel(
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
        )

    # ------------------------------------------------------------------ properties
    @property
    def nq(self) -> int:
        """Number of joint coordinates."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Number of joint velocities (equal to ``nq`` for the arms vicontrol supports)."""
        return self.model.nv

    @property
    def n_task(self) -> int:
        """Number of task axes ``m``."""
        return len(self.task_axes)

    @property
    def joint_names(self) -> list[str]:
        """Names of the actuated joints, in the order of ``q``."""
        return [self.model.names[i] for i in range(1, self.model.njoints)]

    @property
    def frame_names(self) -> list[str]:
        """Names of every frame of the model."""
        return [f.name for f in self.model.frames]

    @property
    def gravity(self) -> np.ndarray:
        """Gravity vector in world axes [m/s^2]."""
        return np.array(self.model.gravity.linear)

    @property
    def total_mass(self) -> float:
        """Sum of the link masses [kg]."""
        return float(sum(self.model.inertias[i].mass for i in range(1, self.model.njoints)))

    def check_state(self, q, v=None) -> tuple[np.ndarray, np.ndarray]:
        """Return ``q, v`` as float arrays of the right size, else raise ``ValueError``."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.nq,):
            raise ValueError(f"q must have {self.nq} entries, got shape {q.shape}")
        if v is None:
            v = np.zeros(self.nv)
        v = np.asarray(v, dtype=float)
        if v.shape != (self.nv,):
            raise ValueError(f"v must have {self.nv} entries, got shape {v.shape}")
        return q, v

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

    def task_position(self, q) -> np.ndarray:
        """Task position ``X = L(q)`` [m], the chosen axes of the frame's origin."""
        return self.frame_position(q)[self.rows]

    def frame_jacobian(self, q) -> np.ndarray:
        """Full 6 x nv ``LOCAL_WORLD_ALIGNED`` Jacobian of the task frame."""
        q, _ = self.check_state(q)
        return np.array(
            pin.computeFrameJacobian(self.model, self.data, q, self.frame_id,
                                     pin.LOCAL_WORLD_ALIGNED)
        )

    def task_jacobian(self, q) -> np.ndarray:
        """Task Jacobian ``J`` (task rows) [m/rad]."""
        return self.frame_jacobian(q)[self.rows]

    def task_velocity(self, q, v) -> np.ndarray:
        """Task velocity ``J v`` [m/s]."""
        q, v = self.check_state(q, v)
        return self.task_jacobian(q) @ v

    def task_jdot_v(self, q, v) -> np.ndarray:
        """``Jdot v`` [m/s^2]: classical acceleration of the frame origin at zero ``q''``."""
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
        """:meth:`compute` without the size checks (``q``, ``v`` float arrays of size nv)."""
        model, data, fid = self.model, self.data, self.frame_id
        M = pin.crba(model, data, q).copy()  # upper triangle
        M[self._il] = M.T[self._il]
        Minv = pin.computeMinverse(model, data, q).copy()  # upper triangle
        Minv[self._il] = Minv.T[self._il]
        C = pin.computeCoriolisMatrix(model, data, q, v).copy()
        G = pin.computeGeneralizedGravity(model, data, q).copy()
        # last: the calls above may overwrite data.J
        pin.computeJointJacobiansTimeVariation(model, data, q, v)
        pin.updateFramePlacement(model, data, fid)
        J6 = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        Jd6 = pin.getFrameJacobianTimeVariation(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        sel = self._row_sel
        J = J6[sel].copy()
        Jdot = Jd6[sel].copy()
        X = data.oMf[fid].translation[sel].copy()
        return RobotState(q, v, M, C, C @ v, G, J, Jdot, Jdot @ v, X, J @ v, Minv)

    def task_dynamics(
        self,
        state: RobotState,
        singular_threshold: float = DEFAULT_SINGULAR_THRESHOLD,
        max_damping: float = DEFAULT_MAX_DAMPING,
    ) -> TaskDynamics:
        """Task-space dynamics ``M_x, C_x, G_x`` of Eq. (13) at ``state``.

        Near a singularity the inverse of ``A = J M^-1 J^T`` is damped: with ``s`` its smallest
        eigenvalue, ``M_x = (A + d I)^-1`` where ``d = max_damping * (1 - s/threshold)^2`` when
        ``s < singular_threshold`` and ``d = 0`` otherwise. ``d`` is returned as ``damping``.
        (Two task axes use the closed forms of a symmetric 2x2 matrix; the numbers are the same.)
        """
        J = state.J
        Minv_JT = state.Minv @ J.T
        A = J @ Minv_JT
        m = A.shape[0]
        if m == 2:
            a, b, c = float(A[0, 0]), 0.5 * float(A[0, 1] + A[1, 0]), float(A[1, 1])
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
            JJ = J @ J.T
            manip = math.sqrt(max(float(JJ[0, 0] * JJ[1, 1] - JJ[0, 1] * JJ[1, 0]), 0.0))
        else:
            M_x = np.linalg.inv(A + d * np.eye(m))
            M_x = 0.5 * (M_x + M_x.T)
            manip = math.sqrt(max(float(np.linalg.det(J @ J.T)), 0.0))
        J_bar = Minv_JT @ M_x
        C_x = J_bar.T @ state.C @ J_bar - M_x @ state.Jdot @ J_bar
        G_x = J_bar.T @ state.G
        return TaskDynamics(M_x, C_x, G_x, J_bar, manip, d)

    def inverse_kinematics(self, X_target, q_init=None, tol: float = 1e-10, max_iter: int = 200,
                           damping: float = 1e-6) -> np.ndarray:
        """Joint positions that put the task point at ``X_target`` (damped Gauss-Newton).

        Raises:
            ValueError: when no solution within ``tol`` [m] is found (unreachable target).
        """
        X_target = np.asarray(X_target, dtype=float)
        q = (self.q0 if q_init is None else np.asarray(q_init, float)).copy()
        for _ in range(max_iter):
            err = X_target - self.task_position(q)
            if np.linalg.norm(err) < tol:
                return self._wrap_revolute(q)
            J = self.task_jacobian(q)
            dq = J.T @ np.linalg.solve(J @ J.T + damping * np.eye(len(err)), err)
            q = q + dq
        err = np.linalg.norm(X_target - self.task_position(q))
        raise ValueError(
            f"inverse kinematics did not reach X = {X_target.tolist()} (residual {err:.3g} m): "
            "the point may be out of reach"
        )

    def _wrap_revolute(self, q: np.ndarray) -> np.ndarray:
        """Bring revolute angles into (-pi, pi] where that stays inside the limits."""
        q = q.copy()
        for j in range(1, self.model.njoints):
            jm = self.model.joints[j]
            if "Revolute" not in jm.shortname() and not jm.shortname().startswith("JointModelR"):
                continue
            i = jm.idx_q
            w = float(np.arctan2(np.sin(q[i]), np.cos(q[i])))
            if self.limits.lower[i] <= w <= self.limits.upper[i]:
                q[i] = w
        return q

    def __repr__(self) -> str:
        return (f"RobotModel({self.source!r}, nv={self.nv}, task_frame={self.task_frame!r}, "
                f"task_axes={self.task_axes})")


def _frame_id(model: pin.Model, name: str) -> int:
    """Id of the frame ``name``. A link and the fixed joint into it can share a name (they sit
    at the same placement): the link's (BODY) frame is taken then."""
    ids = [i for i, f in enumerate(model.frames) if f.name == name]
    bodies = [i for i in ids if model.frames[i].type == pin.FrameType.BODY]
    return (bodies or ids)[0]


def _lock_joints(model: pin.Model, locked: dict[str, float], source: str, q_full):
    names = [model.names[i] for i in range(1, model.njoints)]
    ids = []
    q_ref = pin.neutral(model) if q_full is None else np.array(q_full, float)
    for name, value in locked.items():
        if not model.existJointName(name):
            raise FrameNotFound(name, names, what=f"locked joint of {source}")
        jid = model.getJointId(name)
        ids.append(jid)
        q_ref[model.joints[jid].idx_q] = float(value)
    reduced = pin.buildReducedModel(model, ids, q_ref)
    keep = [model.joints[j].idx_q for j in range(1, model.njoints) if j not in ids]
    return reduced, q_ref[keep]
