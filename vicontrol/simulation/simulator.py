"""The simulation loop: the true model integrates, the controller sees only its nominal model.

Every ``lambda`` seconds (``control_period``) the loop measures the state and the contact force,
asks the generator for the reference and the controller for a torque, records one sample, and
then integrates the **true** model (:class:`~vicontrol.simulation.plant.Plant`) over
``lambda / dt`` steps of ``dt`` with that torque held. Safety checks
(:class:`~vicontrol.simulation.safety.SafetyChecks`) raise ``SimulationStopped``, caught once;
the :class:`~vicontrol.simulation.recorder.Recorder` keeps every sample up to a stop.

The contact gives a wrench on the environment at the task frame: the force ``f (-n)`` at the
contact point and its torque ``(p_c - p_o) x f`` about the task frame's origin ``p_o``, both in
world axes (``LOCAL_WORLD_ALIGNED``, :func:`~vicontrol.robot.task_frame.contact_wrench`); the
plant's contact point is the task frame's origin (a point contact at the tool tip), so the
torque is zero and a torque task about the tool axes targets zero. The task-space force is the
wrench's task rows. The force direction is ``-n`` on the translational task rows, 0 on the
rotation rows; on a curved surface with ``environment.follow_normal`` it follows the local
normal at the contact point every step (the generator gets it through
:meth:`~vicontrol.generators.base.ReferenceGenerator.follow_surface`, the controller through the
reference). With rotation task axes the trajectory's orientation target ``R_d(t)`` becomes the
models' orientation reference every step (the convention of
:mod:`vicontrol.trajectory.orientation`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict

import numpy as np
import pinocchio as pin

from vicontrol.checks import inside_limits
from vicontrol.controllers.law import TaskLaw
from vicontrol.controllers.limits import UNLIMITED, EffortLimit
from vicontrol.controllers.task_space import TaskSpaceController
from vicontrol.disturbance import Disturbance, NoDisturbance
from vicontrol.environment.base import Environment, task_point
from vicontrol.environment.surface import Surface
from vicontrol.exceptions import ParameterError, SimulationStopped
from vicontrol.generators.base import Reference, ReferenceGenerator
from vicontrol.robot.joints import coordinate_units, joint_angles, joint_coordinates
from vicontrol.robot.model import RobotModel
from vicontrol.robot.task_frame import row_selector, task_force_direction, task_frame_id
from vicontrol.sensing import ForceSensor
from vicontrol.simulation.plant import Plant
from vicontrol.simulation.recorder import Recorder
from vicontrol.simulation.result import SIGNALS, SimulationResult
from vicontrol.simulation.safety import SafetyChecks, degradation
from vicontrol.simulation.settings import SimulationSettings
from vicontrol.trajectory.paths import Trajectory

#: The signals the loop records every step, in the order it hands their values to the recorder.
STEP_SIGNALS = ("t", "q", "v", "tau_applied", "tau_commanded", "X", "Xdot", "X_d", "Xdot_d",
                "X_r", "Xdot_r", "Xddot_r", "force_task", "force_task_measured", "force_normal",
                "force_normal_measured", "force_normal_desired", "depth", "saturated",
                "in_contact", "contact_phase", "orientation_error")


class Simulator:
    """One scenario, ready to run.

    Args:
        plant: The true model (integrated).
        nominal: The controller's model (never integrated).
        controller: A :class:`TaskSpaceController`, or a bare task law (wrapped in one with the
            default posture and the URDF's effort limits), or any callable with the
            controller's signature returning a ``ControlOutput``.
        trajectory: Desired motion ``X_d(t)``.
        generator: Reference generator; ``None`` gives ``X_r = X_d`` (free-space tests).
        environment: Contact surface and model; ``None`` for free space.
        force_desired: Desired normal force during contact phases [N], a number or a function
            of time.
        disturbance: Joint torque disturbance ``tau_d(t)``.
        sensor: Force sensor (default perfect).
        settings: Time and safety settings.
        q0: Initial joint positions; default inverse kinematics to ``X_d(0)`` (with rotation
            task axes the orientation reference of ``plant`` and ``nominal`` is set to the
            trajectory's ``R_d(0)`` first, and ``nominal``'s to ``R_d(t)`` every step).
        v0: Initial joint velocities; default the least-squares ``J^+ X_d'(0)``.
        meta: Extra entries for the record.
    """

    def __init__(self, plant: RobotModel, nominal: RobotModel, controller,
                 trajectory: Trajectory, generator: ReferenceGenerator | None = None,
                 environment: Environment | None = None,
                 force_desired: float | Callable[[float], float] = 0.0,
                 disturbance: Disturbance | None = None, sensor: ForceSensor | None = None,
                 settings: SimulationSettings | None = None, q0=None, v0=None,
                 meta: dict | None = None):
        if isinstance(controller, TaskLaw):
            controller = TaskSpaceController(controller)
        self.plant, self.nominal = plant, nominal
        self.controller, self.generator = controller, generator
        self.trajectory, self.environment = trajectory, environment
        self.force_desired = force_desired
        self.disturbance = disturbance or NoDisturbance()
        self.sensor = sensor or ForceSensor()
        self._sensor_frame = (None if self.sensor.frame is None
                              else task_frame_id(nominal.model, self.sensor.frame,
                                                 what="sensor frame", key_path="frame"))
        self.settings = settings or SimulationSettings()
        self.meta = dict(meta or {})
        #: Warnings of the checks before running (the scenario builder adds them).
        self.warnings: list[str] = []
        if plant.nv != nominal.nv or plant.task_axes != nominal.task_axes:
            raise ParameterError("nominal", nominal, "a model with the plant's joints and axes")
        if trajectory.dim != plant.n_task:
            raise ParameterError("trajectory", f"{trajectory.dim} axes",
                                 f"{plant.n_task} axes ({', '.join(plant.task_axes)})")
        #: ``t -> R_d(t)`` of a task with rotation axes (``None``: translations only).
        self.orientation_at = getattr(trajectory, "orientation_at", None)
        if self.orientation_at is not None:
            R_d0 = self.orientation_at(0.0)
            plant.set_orientation_reference(R_d0)
            nominal.set_orientation_reference(R_d0)
        self.q0, self.v0 = self._initial_state(q0, v0)
        self.force_direction = (environment.force_direction(plant.rows)
                                if environment is not None else np.zeros(plant.n_task))
        self.true_plant = Plant(plant, environment, self.disturbance, self.settings.dt,
                                self.settings.integrator)

    @property
    def follows_normal(self) -> bool:
        """Whether the force direction follows the local normal every control step: a curved
        surface with ``environment.follow_normal`` and a generator (both engines read it)."""
        env = self.environment
        return bool(env is not None and env.follow_normal and self.generator is not None
                    and not isinstance(env.surface, Surface))

    @property
    def fixed_direction_on_a_curve(self) -> bool:
        """Whether the plant pushes along a local normal that is not the force direction: a
        curved surface whose normal is not followed (:attr:`follows_normal` false), where the
        recorded ``force_normal`` is the contact force's component along the fixed direction
        (both engines read it)."""
        env = self.environment
        return bool(env is not None and not isinstance(env.surface, Surface)
                    and not self.follows_normal)

    @property
    def build_warnings(self) -> list[str]:
        """The warnings known before running: the generator's, the plant's and those of the
        checks (:mod:`vicontrol.checks`) added to :attr:`warnings`."""
        out = list(getattr(self.generator, "warnings", []))
        out += [w for w in [*getattr(self.plant, "warnings", []), *self.warnings] if w not in out]
        return out

    def _initial_state(self, q0, v0):
        """``q0`` (default: IK to ``X_d(0)``) inside the joint limits, and ``v0``."""
        plant = self.plant
        X_d0, Xdot_d0, _ = self.trajectory.sample(0.0)
        if q0 is None:
            q0 = plant.inverse_kinematics(X_d0, plant.q0)
        q0, _ = plant.check_state(q0)
        if v0 is None:
            v0 = np.linalg.lstsq(plant.task_jacobian(q0), Xdot_d0, rcond=None)[0]
        q0, v0 = plant.check_state(q0, v0)
        angles = plant.joint_angles(q0)  # one angle per joint (q itself without continuous)
        lo, hi = plant.limits.lower, plant.limits.upper
        for j in np.where((angles < lo) | (angles > hi))[0]:
            raise ParameterError(f"q[{j}]", float(angles[j]),
                                 inside_limits(plant, j, float(angles[j])), key_path=f"q[{j}]")
        return q0, v0

    def _contact_model_meta(self) -> dict | None:
        """The contact model's name and coefficients (its slots), for the figures."""
        if self.environment is None:
            return None
        model = self.environment.model
        return {"name": model.name, **{k: getattr(model, k) for c in type(model).__mro__
                                        for k in getattr(c, "__slots__", ())}}

    def effort_limit(self):
        """The effort limit the controller applies, per joint [N m], or ``"unlimited"``."""
        for limit in getattr(self.controller, "limits", []):
            if isinstance(limit, EffortLimit):
                return limit.limit.tolist()
        return UNLIMITED

    def desired_force(self, t: float) -> float:
        """``F_d`` at ``t`` [N] (a number, or a function of time)."""
        fd = self.force_desired
        return float(fd(t)) if callable(fd) else float(fd)

    # ------------------------------------------------------------------ loop
    def run(self, progress: Callable[[float], None] | None = None,
            callback: Callable[[float, np.ndarray], None] | None = None,
            stop_check: Callable[[], None] | None = None) -> SimulationResult:
        """Run to the end (or to a safe stop) and return the record.

        ``settings.engine`` chooses the loop: ``"compiled"`` (the C++ core,
        :mod:`vicontrol.simulation.compiled`) or ``"python"`` (this module). The compiled engine
        falls back to the Python loop, with a warning in the record saying why, for what it does
        not cover and when ``callback`` is given (a per-step callback needs the Python loop).
        The record's ``meta["engine"]`` says which loop ran.

        Args:
            progress: Called with the fraction done, about a hundred times per run.
            callback: Called with ``(t, q)`` after every controller step (live viewers).
            stop_check: Called after controller steps (every step in the Python loop, every
                64th in the compiled one); a ``KeyboardInterrupt`` it raises ends the run as
                ``interrupted`` (the SIGTERM/SIGHUP checks of :mod:`vicontrol.interrupts`).
        """
        from vicontrol.simulation import compiled

        st = self.settings
        plant = self.plant
        warnings = self.build_warnings
        safety = SafetyChecks(st, plant, warnings)
        engine, fallback = "python", None
        if st.engine == "compiled":
            fallback = ("a per-step callback (live viewer) needs the Python loop"
                        if callback is not None else compiled.unsupported(self))
            if fallback is None:
                engine = "compiled"
            else:
                if not compiled.available():
                    compiled.warn_unavailable()
                warnings.append(f"engine: ran the Python loop, not the compiled core: {fallback}")
        if engine == "compiled":
            signals, status, reason, message = compiled.run(self, safety, progress, stop_check)
        else:
            signals, status, reason, message = self._run_python(safety, progress, callback,
                                                                stop_check)
        if progress is not None:
            progress(1.0)
        why, note = degradation(st, plant, signals)
        if status == "completed" and why:
            status, reason, message = "completed_degraded", "actuator_limits", why
            warnings.append(f"degraded: {why}")
        elif why or note:  # within the tolerance, or up to a stop: said, not hidden
            warnings.append(("actuator: " if status == "completed" else
                             "actuator, up to the stop: ") + (why or note))
        meta = self._meta()
        meta["engine"] = engine
        if fallback is not None:
            meta["engine_fallback"] = fallback
        meta.update(self.meta)
        return SimulationResult(signals=signals, meta=meta, status=status,
                                stop_reason=reason, stop_message=message, warnings=warnings)

    def _run_python(self, safety: SafetyChecks, progress, callback, stop_check=None):
        """The reference loop: ``(signals, status, stop_reason, stop_message)``."""
        st = self.settings
        period = st.control_period
        n_steps = st.n_steps
        substeps = st.substeps
        plant, nominal, true_plant = self.plant, self.nominal, self.true_plant
        generator, controller, sensor = self.generator, self.controller, self.sensor
        env = self.environment
        normal = env.surface.normal if env is not None else None
        # a curved surface followed per step: the force direction from the local normal
        follow = self.follows_normal
        # a curved surface not followed: the force direction stays the reference normal's,
        # the plant pushes along the local normal (the true force is recorded whole)
        curved_fixed = self.fixed_direction_on_a_curve
        task_rows = plant.rows
        rows = plant._row_sel
        has_rotation = bool(np.any(task_rows >= 3))
        orientation_at = self.orientation_at
        sample = self.trajectory.sample
        frame_id = nominal.frame_id
        zero3 = np.zeros(3)
        nan = float("nan")
        # with rx, ry and rz all task axes, |X rotation rows| = |log3(R R_d^T)|
        rotation_rows = np.where(task_rows >= 3)[0]
        full_rotation = len(rotation_rows) == 3
        if full_rotation:
            rotation_rows = row_selector(rotation_rows)  # a slice when contiguous
        recorder = Recorder(n_steps)
        nv, m = plant.nv, plant.n_task
        for name, signal in SIGNALS.items():
            recorder.declare(name, {"nv": (nv,), "m": (m,), "": ()}[signal.shape], signal.dtype)
        step_columns = recorder.columns(STEP_SIGNALS)
        q, v = self.q0.copy(), self.v0.copy()
        # the record holds one angle per joint: q itself, or, with continuous joints (q holds
        # cos and sin), the angles unwrapped from sample to sample
        continuous = plant.nq != plant.nv
        coordinates = joint_coordinates(plant.model)  # once, not every step
        angles = joint_angles(plant.model, q) if continuous else q
        controller.reset()
        sensor.reset()
        perfect_sensor = sensor.is_perfect  # once: its settings do not change during a run
        sensor_origins = None if self._sensor_frame is None else (lambda: (
            nominal.data.oMf[frame_id].translation, pin.updateFramePlacement(
                nominal.model, nominal.data, self._sensor_frame).translation))
        if generator is not None:
            X_d, Xdot_d, _ = sample(0.0)
            if orientation_at is not None:
                nominal.orientation_reference = orientation_at(0.0)
            start = nominal.compute(q, v)
            generator.reset(start.X, start.Xdot, X_d, Xdot_d)
        every = max(1, n_steps // 100)
        status, reason, message = "completed", "", ""
        k = 0
        saturated_before = False  # did the previous controller step saturate (anti-windup)
        try:
            for k in range(n_steps):
                t = k * period
                # --- state (the orientation reference first: R_d(t))
                if orientation_at is not None:
                    X_d, Xdot_d, Xddot_d, R_d = self.trajectory.sample_pose(t)
                    nominal.orientation_reference = R_d
                else:
                    X_d, Xdot_d, Xddot_d = sample(t)
                state = nominal.compute_unchecked(q, v)
                orientation_error = nan
                if orientation_at is not None:
                    if full_rotation:  # np.linalg.norm's own arithmetic, without its checks
                        rotation = state.X[rotation_rows]
                        orientation_error = math.sqrt(float(rotation.dot(rotation)))
                    else:
                        R = nominal.data.oMf[frame_id].rotation
                        orientation_error = float(np.linalg.norm(pin.log3(R_d @ R.T)))
                # --- measure
                depth, force_contact = true_plant.contact(q, v)  # along the local normal
                if env is not None:
                    local_normal = true_plant.contact_normal(q, v)  # where it pushes (memo)
                    if follow:
                        normal = local_normal
                    force_world = force_contact * -local_normal
                    # along the force direction: the whole force, or on a curve with a fixed
                    # direction its component there
                    force_normal = (float(-(normal @ force_world)) if curved_fixed
                                    else force_contact)
                else:
                    force_world, force_normal = np.zeros(3), force_contact
                # the wrench at the task frame: the contact point is its origin, no torque
                wrench = np.concatenate([force_world, zero3]) if has_rotation else force_world
                if perfect_sensor:
                    wrench_measured, force_normal_measured = wrench, force_normal
                else:
                    wrench_measured = sensor.reading(wrench, period, sensor_origins)
                    force_normal_measured = (float(-(normal @ wrench_measured[:3]))
                                             if normal is not None else 0.0)
                force_task_measured = wrench_measured[rows]
                # --- reference and control
                if generator is not None:
                    if follow:
                        d = task_force_direction(normal, task_rows)
                        if d is not None:
                            p = nominal.data.oMf[frame_id].translation
                            # where the tool tip's centre meets the surface: the closest
                            # surface point moved out by the tip's radius
                            signed = env.tip_distance_and_normal(p)[0]
                            generator.follow_surface(
                                d, float(d @ task_point(p - signed * normal, task_rows)))
                    ref = generator.step(t, X_d, Xdot_d, Xddot_d, self.desired_force(t),
                                         force_normal_measured,
                                         actuator_saturated=saturated_before)
                else:
                    ref = Reference(X_d, Xdot_d, Xddot_d, False, 0.0, self.force_direction)
                out = controller(t, state, ref, force_task_measured, force_normal_measured,
                                 period)
                safety.torque_commanded(k, t, out.tau_cmd)
                # any() of a list: a plain bool without numpy's reduction machinery (ravel: a
                # custom controller may report one flag for all joints)
                saturated_before = any(np.ravel(out.saturated).tolist())
                # --- record (the values in the order of STEP_SIGNALS)
                recorder.put_row(k, step_columns, (
                    t, angles, v, out.tau, out.tau_cmd, state.X, state.Xdot, X_d, Xdot_d,
                    ref.X, ref.Xdot, ref.Xddot, wrench[rows], force_task_measured,
                    force_normal, force_normal_measured, ref.f_d, depth, out.saturated,
                    depth > 0.0, bool(ref.in_contact), orientation_error))
                recorder.put_info(k, "gen_", ref.info)
                recorder.put_info(k, "ctrl_", out.info)
                if stop_check is not None:
                    stop_check()
                if callback is not None:
                    callback(t, q)
                if progress is not None and k % every == 0:
                    progress(k / n_steps)
                safety.after_control(k, t, out, force_contact, depth, state.X - ref.X)
                if k == n_steps - 1:
                    break
                # --- integrate the true model
                q, v = true_plant.integrate(q, v, out.tau, t, substeps)
                # unchecked: a non-finite q gives NaN angles, and the safety check stops the
                # run, as on an arm without continuous joints
                angles = (joint_angles(plant.model, q, angles, coordinates) if continuous
                          else q)
                safety.after_integration(t + period, t, angles, v)
        except SimulationStopped as stop:
            status, reason, message = "stopped", stop.reason, str(stop)
        except KeyboardInterrupt:
            status, reason = "interrupted", "keyboard_interrupt"
            message = f"interrupted by the user at step {k}"
        except Exception as exc:  # keep the record of a run that fails mid-way
            status, reason = "error", type(exc).__name__
            message = f"{type(exc).__name__} at step {k}: {exc}"
        return recorder.signals(), status, reason, message

    def _meta(self) -> dict:
        """The record's description of the run (before the caller's ``meta``)."""
        st, plant = self.settings, self.plant
        return {
            "task_axes": list(plant.task_axes),
            "joint_names": plant.joint_names,
            "joint_units": list(coordinate_units(plant.model)),
            "force_direction": self.force_direction.tolist(),
            "force_direction_follows_normal": self.follows_normal,
            "settings": asdict(st),
            "robot": plant.source,
            "task_frame": plant.task_frame,
            "velocity_limit": plant.limits.velocity.tolist(),
            "effort_limit": self.effort_limit(),
            "position_limit": [plant.limits.lower.tolist(), plant.limits.upper.tolist()],
            "contact_model": self._contact_model_meta(),
            "summary_signals": {name: f"ctrl_{name}" for name in getattr(
                getattr(self.controller, "law", None), "summary_signals", {})},
        }
