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
        max_depth: Stop when the penetration exceeds this [m], the contact model's valid range
            (``None``: no limit).
        strict_limits: Stop when the controller's torque was clipped by the effort or rate
            limit (otherwise it is clipped and counted).
        manipulability_warning: Warn (once) when the manipulability the controller reports
            drops below this [m^m]; ``None`` never warns.
    """

    duration: float = 20.0
    dt: float = 1e-3
    control_period: float = 1e-3
    integrator: str = "rk4"
    joint_limits: str = "stop"
    divergence_bound: float = 1.0
    max_force: float | None = None
    max_depth: float | None = None
    strict_limits: bool = False
    manipulability_warning: float | None = 1e-3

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
        if self.max_depth is not None and not (math.isfinite(self.max_depth)
                                               and self.max_depth > 0):
            raise ParameterError("max_depth", self.max_depth, "a positive depth [m] or None")
        mw = self.manipulability_warning
        if mw is not None and not (math.isfinite(mw) and mw >= 0):
            raise ParameterError("manipulability_warning", mw, "a non-negative number or None")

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
        self._nv = plant.nv
        self._contact_memo = None
        self._dist = self.disturbance.torque
        self._has_dist = not isinstance(self.disturbance, NoDisturbance)
        if environment is not None:
            self._n = environment.surface.normal.copy()
            self._n_p0 = float(self._n @ environment.surface.point)
            self._force_law = environment.model.force

    # ------------------------------------------------------------------ dynamics
    def _contact(self, q, v):
        """Contact at the task frame of the true model: (depth [m], normal force [N]).

        The loop measures the contact at the state it then integrates from, so the first RK4
        stage asks again for the same ``(q, v)`` objects: the last answer is kept for that.
        """
        c = self._contact_memo
        if c is not None and c[0] is q and c[1] is v:
            return c[2]
        out = self._contact_eval(q, v)
        self._contact_memo = (q, v, out)
        return out

    def _contact_eval(self, q, v):
        m, d = self._pm, self._pd
        pin.forwardKinematics(m, d, q, v)
        p = pin.updateFramePlacement(m, d, self._fid).translation
        signed = float(self._n @ p) - self._n_p0
        if signed >= 0.0:
            return 0.0, 0.0
        vel = pin.getFrameVelocity(m, d, self._fid, pin.LOCAL_WORLD_ALIGNED).linear
        depth = -signed
        return depth, self._force_law(depth, -float(self._n @ vel))

    def _accel(self, q, v, tau, t):
        """Joint accelerations of the true model under ``tau``, the disturbance and contact."""
        return self._accel_eff(q, v, tau - self._dist(t, self._nv) if self._has_dist else tau)

    def _accel_eff(self, q, v, tau_eff):
        """Joint accelerations under ``tau_eff`` (disturbance included) and the contact force."""
        if self.environment is not None:
            _, f = self._contact(q, v)
            if f > 0.0:
                J = pin.computeFrameJacobian(self._pm, self._pd, q, self._fid,
                                             pin.LOCAL_WORLD_ALIGNED)
                tau_eff = tau_eff + f * (self._n @ J[:3])
        return pin.aba(self._pm, self._pd, q, v, tau_eff)

    def _integrate(self, q, v, tau, t):
        dt = self.settings.dt
        if self.settings.integrator == "euler":
            for i in range(self.settings.substeps):
                a = self._accel(q, v, tau, t + i * dt)
                v = v + dt * a
                q = q + dt * v
            return q, v
        accel = self._accel_eff
        for i in range(self.settings.substeps):
            ti = t + i * dt
            if self._has_dist:  # the torque at the three distinct stage times
                nv, dist = self._nv, self._dist
                tau0, tau_h, tau1 = (tau - dist(ti, nv), tau - dist(ti + 0.5 * dt, nv),
                                     tau - dist(ti + dt, nv))
            else:
                tau0 = tau_h = tau1 = tau
            a1 = accel(q, v, tau0)
            q2, v2 = q + 0.5 * dt * v, v + 0.5 * dt * a1
            a2 = accel(q2, v2, tau_h)
            q3, v3 = q + 0.5 * dt * v2, v + 0.5 * dt * a2
            a3 = accel(q3, v3, tau_h)
            q4, v4 = q + dt * v3, v + dt * a3
            a4 = accel(q4, v4, tau1)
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
        plant, nominal = self.plant, self.nominal
        d = self.force_direction
        nv, m = plant.nv, plant.n_task
        env = self.environment
        normal = env.surface.normal if env is not None else None
        q, v = self.q0.copy(), self.v0.copy()
        warnings: list[str] = list(getattr(self.generator, "warnings", []))
        warnings += [w for w in getattr(plant, "warnings", []) if w not in warnings]
        warned_joints: set[int] = set()
        warned_manip = False
        status, reason, message = "completed", "", ""
        self.controller.reset()
        self.sensor.reset()
        X_d, Xd_d, _ = self.trajectory.sample(0.0)
        if self.generator is not None:
            s0 = nominal.compute(q, v)
            self.generator.reset(s0.X, s0.Xdot, X_d, Xd_d)
        fd_fun = self.force_desired if callable(self.force_desired) else None
        every = max(1, n_steps // 100)
        # preallocated record of the fixed signals; generator and controller extras go through
        # the recorder (their keys are known only after the first step)
        N = n_steps
        R = {name: np.full((N,) + shape, np.nan) for name, shape in (
            ("t", ()), ("q", (nv,)), ("v", (nv,)), ("tau", (nv,)), ("tau_cmd", (nv,)),
            ("X", (m,)), ("Xdot", (m,)), ("X_d", (m,)), ("Xdot_d", (m,)), ("X_r", (m,)),
            ("Xdot_r", (m,)), ("Xddot_r", (m,)), ("F", (m,)), ("F_meas", (m,)), ("f", ()),
            ("f_meas", ()), ("f_d", ()), ("depth", ()))}
        for name, shape in (("saturated", (nv,)), ("contact", ()), ("contact_phase", ())):
            R[name] = np.zeros((N,) + shape, dtype=bool)
        rec = _Recorder(N)
        (r_t, r_q, r_v, r_tau, r_tauc, r_X, r_Xd, r_Xdes, r_Xddes, r_Xr, r_Xdr, r_Xddr, r_F,
         r_Fm, r_f, r_fm, r_fd, r_depth, r_sat, r_c, r_cp) = (R[k] for k in (
            "t", "q", "v", "tau", "tau_cmd", "X", "Xdot", "X_d", "Xdot_d", "X_r", "Xdot_r",
            "Xddot_r", "F", "F_meas", "f", "f_meas", "f_d", "depth", "saturated", "contact",
            "contact_phase"))
        lo, hi = plant.limits.lower, plant.limits.upper
        check_limits = st.joint_limits != "ignore"
        zero3 = np.zeros(3)
        rsel = plant._row_sel
        perfect_sensor = self.sensor.is_perfect
        gen_slots: list = []
        ctrl_slots: list = []
        n_done = 0
        k = 0
        try:
            for k in range(n_steps):
                t = k * lam
                # --- measure
                if env is not None:
                    depth, f_true = self._contact(q, v)
                    F_world = f_true * -normal  # force of the robot on the environment
                else:
                    depth, f_true, F_world = 0.0, 0.0, zero3
                if perfect_sensor:
                    F_meas_world, f_meas = F_world, f_true
                else:
                    F_meas_world = self.sensor.measure(F_world, lam)
                    f_meas = float(-(normal @ F_meas_world)) if normal is not None else 0.0
                F_meas = F_meas_world[rsel]
                state = nominal.compute_unchecked(q, v)
                X_d, Xd_d, Xdd_d = self.trajectory.sample(t)
                f_d = float(fd_fun(t)) if fd_fun is not None else float(self.force_desired)
                if self.generator is not None:
                    ref = self.generator.step(t, X_d, Xd_d, Xdd_d, f_d, f_meas)
                else:
                    ref = Reference(X_d, Xd_d, Xdd_d, False, 0.0, d)
                out = self.controller(t, state, ref, F_meas, f_meas, lam)
                tau_cmd = out.tau_cmd
                if not np.isfinite(tau_cmd).all():
                    j = int(np.where(~np.isfinite(tau_cmd))[0][0])
                    status, reason = "stopped", "non_finite_torque"
                    message = (f"controller returned a non-finite torque at step {k} "
                               f"(t = {t:.4f} s): joint {j} ({plant.joint_names[j]}) = "
                               f"{tau_cmd[j]!r}")
                    break
                # --- record
                r_t[k] = t
                r_q[k] = q
                r_v[k] = v
                r_tau[k] = out.tau
                r_tauc[k] = tau_cmd
                r_sat[k] = out.saturated
                r_X[k] = state.X
                r_Xd[k] = state.Xdot
                r_Xdes[k] = X_d
                r_Xddes[k] = Xd_d
                r_Xr[k] = ref.X
                r_Xdr[k] = ref.Xdot
                r_Xddr[k] = ref.Xddot
                r_F[k] = F_world[rsel]
                r_Fm[k] = F_meas
                r_f[k] = f_true
                r_fm[k] = f_meas
                r_fd[k] = ref.f_d
                r_depth[k] = depth
                r_c[k] = depth > 0.0
                r_cp[k] = ref.in_contact
                info = out.info
                if k == 0:
                    rec.k = 0
                    for key, val in ref.info.items():
                        rec.put("gen_" + key, val)
                    for key, val in info.items():
                        rec.put("ctrl_" + key, val)
                    gen_slots = [(rec.arrays["gen_" + key], key) for key in ref.info]
                    ctrl_slots = [(rec.arrays["ctrl_" + key], key) for key in info]
                else:
                    gi = ref.info
                    for arr, key in gen_slots:
                        arr[k] = gi.get(key, math.nan)
                    for arr, key in ctrl_slots:
                        arr[k] = info.get(key, math.nan)
                n_done = k + 1
                if callback is not None:
                    callback(t, q)
                if progress is not None and k % every == 0:
                    progress(k / n_steps)
                # --- safety
                if not warned_manip and st.manipulability_warning is not None:
                    mu = info.get("manipulability")
                    if mu is not None and mu < st.manipulability_warning:
                        warned_manip = True
                        warnings.append(
                            f"manipulability {mu:.3g} below manipulability_warning = "
                            f"{st.manipulability_warning:g} at t = {t:.4f} s (near a "
                            f"singularity; task-space damping {info.get('damping', 0.0):.3g})")
                if st.strict_limits and out.saturated.any():
                    j = int(np.where(out.saturated)[0][0])
                    status, reason = "stopped", "torque_limit"
                    message = (f"torque of joint {j} ({plant.joint_names[j]}) clipped at step "
                               f"{k} (t = {t:.4f} s): commanded {tau_cmd[j]:.6g} N m, applied "
                               f"{out.tau[j]:.6g} N m (strict_limits: true)")
                    break
                if st.max_force is not None and f_true > st.max_force:
                    status, reason = "stopped", "contact_force_limit"
                    message = (f"contact force {f_true:.4g} N above max_force = "
                               f"{st.max_force:g} N at t = {t:.4f} s")
                    break
                if st.max_depth is not None and depth > st.max_depth:
                    status, reason = "stopped", "penetration_limit"
                    message = (f"penetration {depth:.4g} m above max_depth = {st.max_depth:g} m "
                               f"(the contact model's valid range) at t = {t:.4f} s")
                    break
                e = state.X - ref.X
                err = math.sqrt(float(e @ e))
                if err > st.divergence_bound:
                    status, reason = "stopped", "divergence"
                    message = (f"task error |X - X_r| = {err:.4g} m above divergence_bound = "
                               f"{st.divergence_bound:g} m at t = {t:.4f} s")
                    break
                if k == n_steps - 1:
                    break
                # --- integrate the true model
                q, v = self._integrate(q, v, out.tau, t)
                if not (np.isfinite(q).all() and np.isfinite(v).all()):
                    status, reason = "stopped", "non_finite_state"
                    message = f"the state became non-finite after t = {t:.4f} s"
                    break
                if check_limits and ((q - lo) * (hi - q) < 0.0).any():
                    bad = np.where((q < lo) | (q > hi))[0]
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
        signals = {name: arr[:n_done].copy() for name, arr in R.items()}
        rec.k = n_done
        signals.update(rec.signals())
        return SimulationResult(signals=signals, meta=meta, status=status,
                                stop_reason=reason, stop_message=message, warnings=warnings)
