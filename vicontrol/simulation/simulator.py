"""The simulation loop: the true model integrates, the controller sees only its nominal model.

Every ``lambda`` seconds (``control_period``) the loop measures the state and the contact force,
asks the generator for the reference and the controller for a torque, records one sample, and
then integrates the **true** model over ``lambda / dt`` steps of ``dt`` with that torque held:

    M(q) q'' + C(q, q') q' + G(q) + tau_d(t) = tau + J_c^T f_env(q, q'),

where ``f_env`` is the force the environment exerts on the robot at the task frame's origin,
evaluated inside the integrator (at every RK4 stage). Joint accelerations come from Pinocchio's
ABA on the true model. ``tau_d`` is the disturbance; the paper's ``-tau_e = -J^T F_e`` is the
``J_c^T f_env`` term.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np
import pinocchio as pin

from vicontrol.controllers.base import Controller
from vicontrol.disturbance import Disturbance, NoDisturbance
from vicontrol.environment.base import Environment
from vicontrol.exceptions import ParameterError
from vicontrol.generators.base import Reference, ReferenceGenerator
from vicontrol.robot.model import RobotModel
from vicontrol.sensing import ForceSensor
from vicontrol.simulation.result import SimulationResult
from vicontrol.trajectory.paths import Trajectory

INTEGRATORS = ("rk4", "euler")
LIMIT_POLICIES = ("stop", "warn", "ignore")


@dataclass(frozen=True)
class SimulationSettings:
    """Time and safety settings of a run.

    Attributes:
        duration: Simulated time [s] (> 0).
        dt: Integration step [s] (> 0).
        control_period: Controller and generator period ``lambda`` [s], a whole multiple of
            ``dt``.
        integrator: ``"rk4"`` or ``"euler"`` (semi-implicit Euler).
        joint_limits: What a joint outside its URDF position limits does: ``"stop"`` the run,
            ``"warn"`` once per joint, or ``"ignore"``.
        divergence_bound: Stop when ``|X - X_r|`` exceeds this [m].
        max_force: Stop when the contact force exceeds this [N] (``None``: no limit).
    """

    duration: float = 20.0
    dt: float = 1e-3
    control_period: float = 1e-3
    integrator: str = "rk4"
    joint_limits: str = "stop"
    divergence_bound: float = 1.0
    max_force: float | None = None

    def __post_init__(self):
        for name in ("duration", "dt", "control_period", "divergence_bound"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ParameterError(name, v, "a positive number of seconds" if name != \
                                     "divergence_bound" else "a positive distance [m]")
        ratio = self.control_period / self.dt
        if abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio) or round(ratio) < 1:
            raise ParameterError(
                "control_period", self.control_period,
                f"a whole multiple of dt = {self.dt:g} s (got {ratio:.6g} dt)")
        if self.integrator not in INTEGRATORS:
            raise ParameterError("integrator", self.integrator, " or ".join(map(repr, INTEGRATORS)))
        if self.joint_limits not in LIMIT_POLICIES:
            raise ParameterError("joint_limits", self.joint_limits,
                                 " or ".join(map(repr, LIMIT_POLICIES)))
        if self.max_force is not None and not (math.isfinite(self.max_force)
                                               and self.max_force > 0):
            raise ParameterError("max_force", self.max_force, "a positive force [N] or None")

    @property
    def substeps(self) -> int:
        """Integration steps per controller step."""
        return int(round(self.control_period / self.dt))


class _Recorder:
    """Preallocated arrays, filled one controller step at a time."""

    def __init__(self, n: int):
        self.n = n
        self.k = 0
        self.arrays: dict[str, np.ndarray] = {}

    def put(self, name: str, value) -> None:
        arr = self.arrays.get(name)
        if arr is None:
            v = np.asarray(value)
            dtype = bool if v.dtype == bool else float
            arr = np.full((self.n,) + v.shape, np.nan if dtype is float else False, dtype=dtype)
            self.arrays[name] = arr
        arr[self.k] = value

    def signals(self) -> dict[str, np.ndarray]:
        return {k: v[: self.k].copy() for k, v in self.arrays.items()}


class Simulator:
    """One scenario, ready to run.

    Args:
        plant: The true model (integrated).
        nominal: The controller's model (never integrated).
        controller: Control law.
        trajectory: Desired motion ``X_d(t)``.
        generator: Reference generator; ``None`` gives ``X_r = X_d`` (free-space tests).
        environment: Contact surface and model; ``None`` for free space.
        force_desired: Desired normal force during contact phases [N], a number or a function
            of time.
        disturbance: Joint torque disturbance ``tau_d(t)``.
        sensor: Force sensor (default perfect).
        settings: Time and safety settings.
        q0: Initial joint positions; default inverse kinematics to ``X_d(0)``.
        v0: Initial joint velocities; default the least-squares ``J^+ X_d'(0)``.
        meta: Extra entries for the record.
    """

    def __init__(self, plant: RobotModel, nominal: RobotModel, controller: Controller,
                 trajectory: Trajectory, generator: ReferenceGenerator | None = None,
                 environment: Environment | None = None,
                 force_desired: float | Callable[[float], float] = 0.0,
                 disturbance: Disturbance | None = None, sensor: ForceSensor | None = None,
                 settings: SimulationSettings | None = None, q0=None, v0=None,
                 meta: dict | None = None):
        self.plant, self.nominal = plant, nominal
        self.controller, self.generator = controller, generator
        self.trajectory, self.environment = trajectory, environment
        self.force_desired = force_desired
        self.disturbance = disturbance or NoDisturbance()
        self.sensor = sensor or ForceSensor()
        self.settings = settings or SimulationSettings()
        self.meta = dict(meta or {})
        if plant.nv != nominal.nv or plant.task_axes != nominal.task_axes:
            raise ParameterError("nominal", nominal, "a model with the plant's joints and axes")
        if trajectory.dim != plant.n_task:
            raise ParameterError("trajectory", f"{trajectory.dim} axes",
                                 f"{plant.n_task} axes ({', '.join(plant.task_axes)})")
        X_d0, Xd_d0, _ = trajectory.sample(0.0)
        if q0 is None:
            q0 = plant.inverse_kinematics(X_d0, plant.q0)
        q0, _ = plant.check_state(q0)
        if v0 is None:
            J = plant.task_jacobian(q0)
            v0 = np.linalg.lstsq(J, Xd_d0, rcond=None)[0]
        self.q0, self.v0 = plant.check_state(q0, v0)
        lo, hi = plant.limits.lower, plant.limits.upper
        bad = np.where((self.q0 < lo) | (self.q0 > hi))[0]
        if bad.size:
            j = int(bad[0])
            raise ParameterError(
                f"q0[{j}] ({plant.joint_names[j]})", float(self.q0[j]),
                f"a position inside the URDF limits [{lo[j]:g}, {hi[j]:g}] rad")
        if environment is not None:
            n = environment.surface.normal
            d = -n[plant.rows]
            if np.linalg.norm(d) < 1e-9:
                raise ParameterError("surface.normal", n.tolist(),
                                     f"a normal with a component along the task axes "
                                     f"{', '.join(plant.task_axes)}")
            self.force_direction = d / np.linalg.norm(d)
        else:
            self.force_direction = np.zeros(plant.n_task)
        # true-model workspace for the integrator
        self._pm = plant.model
        self._pd = plant.model.createData()
        self._fid = plant.frame_id

    # ------------------------------------------------------------------ dynamics
    def _contact(self, q, v):
        """Contact at the task frame of the true model: (state, world force on robot)."""
        m, d = self._pm, self._pd
        pin.forwardKinematics(m, d, q, v)
        p = pin.updateFramePlacement(m, d, self._fid).translation
        vel = pin.getFrameVelocity(m, d, self._fid, pin.LOCAL_WORLD_ALIGNED).linear
        return self.environment.contact(p, vel)

    def _accel(self, q, v, tau, t):
        tau_tot = tau - self.disturbance.torque(t, self.plant.nv)
        if self.environment is not None:
            c = self._contact(q, v)
            if c.force > 0.0:
                J = pin.computeFrameJacobian(self._pm, self._pd, q, self._fid,
                                             pin.LOCAL_WORLD_ALIGNED)[:3]
                tau_tot = tau_tot + J.T @ c.force_on_robot
        return pin.aba(self._pm, self._pd, q, v, tau_tot)

    def _integrate(self, q, v, tau, t):
        dt = self.settings.dt
        if self.settings.integrator == "euler":
            for i in range(self.settings.substeps):
                a = self._accel(q, v, tau, t + i * dt)
                v = v + dt * a
                q = q + dt * v
            return q, v
        for i in range(self.settings.substeps):
            ti = t + i * dt
            a1 = self._accel(q, v, tau, ti)
            q2, v2 = q + 0.5 * dt * v, v + 0.5 * dt * a1
            a2 = self._accel(q2, v2, tau, ti + 0.5 * dt)
            q3, v3 = q + 0.5 * dt * v2, v + 0.5 * dt * a2
            a3 = self._accel(q3, v3, tau, ti + 0.5 * dt)
            q4, v4 = q + dt * v3, v + dt * a3
            a4 = self._accel(q4, v4, tau, ti + dt)
            q = q + dt / 6.0 * (v + 2 * v2 + 2 * v3 + v4)
            v = v + dt / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4)
        return q, v

    # ------------------------------------------------------------------ loop
    def run(self, progress: Callable[[float], None] | None = None,
            callback: Callable[[float, np.ndarray], None] | None = None) -> SimulationResult:
        """Run to the end (or to a safe stop) and return the record.

        Args:
            progress: Called with the fraction done, about a hundred times per run.
            callback: Called with ``(t, q)`` after every controller step (live viewers).
        """
        st = self.settings
        lam = st.control_period
        n_steps = int(math.floor(st.duration / lam + 1e-9)) + 1
        rec = _Recorder(n_steps)
        plant, nominal = self.plant, self.nominal
        rows, d = plant.rows, self.force_direction
        normal = self.environment.surface.normal if self.environment is not None else None
        q, v = self.q0.copy(), self.v0.copy()
        warnings: list[str] = list(getattr(self.generator, "warnings", []))
        warned_joints: set[int] = set()
        status, reason, message = "completed", "", ""
        self.controller.reset()
        self.sensor.reset()
        X_d, Xd_d, _ = self.trajectory.sample(0.0)
        if self.generator is not None:
            s0 = nominal.compute(q, v)
            self.generator.reset(s0.X, s0.Xdot, X_d, Xd_d)
        fd_fun = self.force_desired if callable(self.force_desired) else None
        every = max(1, n_steps // 100)
        k = 0
        try:
            for k in range(n_steps):
                t = k * lam
                # --- measure
                if self.environment is not None:
                    c = self._contact(q, v)
                    F_world = -c.force_on_robot  # force of the robot on the environment
                    depth, in_contact, f_true = c.depth, c.in_contact, c.force
                else:
                    F_world = np.zeros(3)
                    depth, in_contact, f_true = 0.0, False, 0.0
                F_meas_world = self.sensor.measure(F_world, lam)
                f_meas = float(-(normal @ F_meas_world)) if normal is not None else 0.0
                F_meas = F_meas_world[rows]
                state = nominal.compute(q, v)
                X_d, Xd_d, Xdd_d = self.trajectory.sample(t)
                f_d = float(fd_fun(t)) if fd_fun is not None else float(self.force_desired)
                if self.generator is not None:
                    ref = self.generator.step(t, X_d, Xd_d, Xdd_d, f_d, f_meas)
                else:
                    ref = Reference(X_d, Xd_d, Xdd_d, False, 0.0, d)
                out = self.controller(t, state, ref, F_meas, f_meas, lam)
                if not np.all(np.isfinite(out.tau_cmd)):
                    j = int(np.where(~np.isfinite(out.tau_cmd))[0][0])
                    status, reason = "stopped", "non_finite_torque"
                    message = (f"controller returned a non-finite torque at step {k} "
                               f"(t = {t:.4f} s): joint {j} ({plant.joint_names[j]}) = "
                               f"{out.tau_cmd[j]!r}")
                    break
                # --- record
                rec.k = k
                rec.put("t", t)
                rec.put("q", q)
                rec.put("v", v)
                rec.put("tau", out.tau)
                rec.put("tau_cmd", out.tau_cmd)
                rec.put("saturated", out.saturated)
                rec.put("X", state.X)
                rec.put("Xdot", state.Xdot)
                rec.put("X_d", X_d)
                rec.put("Xdot_d", Xd_d)
                rec.put("X_r", ref.X)
                rec.put("Xdot_r", ref.Xdot)
                rec.put("Xddot_r", ref.Xddot)
                rec.put("F", F_world[rows])
                rec.put("F_meas", F_meas)
                rec.put("f", f_true)
                rec.put("f_meas", f_meas)
                rec.put("f_d", ref.f_d)
                rec.put("depth", depth)
                rec.put("contact", in_contact)
                rec.put("contact_phase", ref.in_contact)
                for key, val in ref.info.items():
                    rec.put("gen_" + key, val)
                for key, val in out.info.items():
                    rec.put("ctrl_" + key, val)
                rec.k = k + 1
                if callback is not None:
                    callback(t, q)
                if progress is not None and k % every == 0:
                    progress(k / n_steps)
                # --- safety
                if st.max_force is not None and f_true > st.max_force:
                    status, reason = "stopped", "contact_force_limit"
                    message = (f"contact force {f_true:.4g} N above max_force = "
                               f"{st.max_force:g} N at t = {t:.4f} s")
                    break
                err = float(np.linalg.norm(state.X - ref.X))
                if err > st.divergence_bound:
                    status, reason = "stopped", "divergence"
                    message = (f"task error |X - X_r| = {err:.4g} m above divergence_bound = "
                               f"{st.divergence_bound:g} m at t = {t:.4f} s")
                    break
                if k == n_steps - 1:
                    break
                # --- integrate the true model
                q, v = self._integrate(q, v, out.tau, t)
                if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
                    status, reason = "stopped", "non_finite_state"
                    message = f"the state became non-finite after t = {t:.4f} s"
                    break
                if st.joint_limits != "ignore":
                    lo, hi = plant.limits.lower, plant.limits.upper
                    bad = np.where((q < lo) | (q > hi))[0]
                    if bad.size:
                        j = int(bad[0])
                        msg = (f"joint {j} ({plant.joint_names[j]}) at {q[j]:.4f} rad left its "
                               f"URDF limits [{lo[j]:g}, {hi[j]:g}] at t = {t + lam:.4f} s")
                        if st.joint_limits == "stop":
                            status, reason, message = "stopped", "joint_limit", msg
                            break
                        if j not in warned_joints:
                            warned_joints.add(j)
                            warnings.append(msg)
        except KeyboardInterrupt:
            status, reason = "interrupted", "keyboard_interrupt"
            message = f"interrupted by the user at step {k}"
        except Exception as exc:  # keep the record of a run that fails mid-way
            status, reason = "error", type(exc).__name__
            message = f"{type(exc).__name__} at step {k}: {exc}"
        if progress is not None:
            progress(1.0)
        meta = {
            "task_axes": list(plant.task_axes),
            "joint_names": plant.joint_names,
            "force_direction": d.tolist(),
            "settings": asdict(st),
            "robot": plant.source,
            "task_frame": plant.task_frame,
        }
        meta.update(self.meta)
        return SimulationResult(signals=rec.signals(), meta=meta, status=status,
                                stop_reason=reason, stop_message=message, warnings=warnings)
