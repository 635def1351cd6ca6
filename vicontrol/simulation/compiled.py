"""The compiled engine: the whole loop of :class:`~vicontrol.simulation.simulator.Simulator` in
C++ on Pinocchio (``src/core``, the extension ``vicontrol._vicontrol_core``).

Python builds and validates the scenario as always; this module reads the built
:class:`Simulator` into plain parameters (numbers, arrays, the models as Pinocchio's text
serialisation), runs the core and turns its answer into the same record the Python loop writes.
Desired motion, desired force and the random disturbance are sampled here beforehand (they are
functions of time only; with rotation task axes so is the orientation target ``R_d(t)``, which
the core sets as the nominal model's orientation reference each step), and so is the sensor
noise (the same generator and order as :class:`~vicontrol.sensing.ForceSensor`).
The safety checks run in C++; their messages are written by the same
:class:`~vicontrol.simulation.safety.SafetyChecks` methods, replayed on the values the core
reports.

:func:`unsupported` says why a simulator cannot run here (then the Python loop runs it and the
record says why); :func:`benchmark` times the loop and the bare Pinocchio calls inside C++.
"""

from __future__ import annotations

import math
import warnings as _warnings
from types import SimpleNamespace

import numpy as np
import pinocchio as pin

from vicontrol.controllers.fbavic import FBAVIC, FBIC
from vicontrol.controllers.impedance import ImpedanceController
from vicontrol.controllers.limits import EffortLimit, RateLimit
from vicontrol.controllers.posture import BoundPosture
from vicontrol.controllers.task_space import TaskSpaceController
from vicontrol.disturbance import (
    ConstantDisturbance,
    NoDisturbance,
    PaperDisturbance,
    SinusoidDisturbance,
    _fit,
)
from vicontrol.environment.duffing import Duffing
from vicontrol.environment.hunt_crossley import HuntCrossley
from vicontrol.environment.linear import LinearSpringDamper
from vicontrol.environment.solids import Box, Cylinder, Sphere
from vicontrol.environment.surface import Surface
from vicontrol.exceptions import SimulationStopped
from vicontrol.generators.avitg import AVITG
from vicontrol.generators.constant import ConstantImpedanceGenerator
from vicontrol.generators.pbavitg import PBAVITG
from vicontrol.robot.joints import is_continuous
from vicontrol.sensing import ForceSensor
from vicontrol.simulation.result import SIGNALS
from vicontrol.trajectory.paths import Constant, Sinusoid

#: Why the core cannot be used in this process (``None``: it can).
UNAVAILABLE: str | None = None
try:
    from vicontrol import _vicontrol_core as _core
except ImportError as exc:  # not built, or built for another Python
    _core = None
    UNAVAILABLE = (f"the compiled core vicontrol._vicontrol_core is missing or does not import "
                   f"({exc}); build it with `pip install -e .` in the project folder")
else:
    if _core.pinocchio_version != pin.__version__:
        UNAVAILABLE = (f"the compiled core was built against Pinocchio "
                       f"{_core.pinocchio_version} but Pinocchio {pin.__version__} is "
                       "installed; rebuild it with `pip install -e .`")
        _core = None

_warned = False


def _methods() -> dict[tuple[type, str], object]:
    """The Python methods the core reproduces: a test or a user that replaces one (fault
    injection, a patched law) gets the Python loop, which runs the replacement."""
    from vicontrol.controllers.limits import TorqueLimit
    from vicontrol.fuzzy.adaptive import AdaptiveLaw
    from vicontrol.fuzzy.system import FuzzySystem
    from vicontrol.generators.base import ReferenceGenerator
    from vicontrol.robot.model import RobotModel
    from vicontrol.simulation.plant import Plant

    names = {
        FBAVIC: ("task_wrench", "after_limits", "reset"),
        ImpedanceController: ("task_wrench", "_damping"),
        TaskSpaceController: ("__call__", "_null_space_torque", "reset"),
        BoundPosture: ("add_torque",), EffortLimit: ("apply",), TorqueLimit: ("applied",),
        RateLimit: ("apply", "applied", "reset"), FuzzySystem: ("basis_batch_unchecked",),
        AdaptiveLaw: ("update", "step_inplace"),
        ReferenceGenerator: ("step", "reset", "_free_info"),
        ConstantImpedanceGenerator: ("_contact_step", "_enter_contact"),
        AVITG: ("_contact_step", "_enter_contact"),
        PBAVITG: ("_contact_step", "_enter_contact", "_law_may_start", "_force_law_may_start",
                  "_handover_depth", "_approach_step", "_start_force_law", "_eq17", "_g",
                  "_force"),
        Duffing: ("force", "depth_for_force"), LinearSpringDamper: ("force",),
        HuntCrossley: ("force",), Sphere: ("distance_and_normal",),
        Cylinder: ("distance_and_normal",), Box: ("distance_and_normal",),
        RobotModel: ("compute_unchecked", "task_dynamics"),
        Plant: ("integrate", "acceleration", "_contact_eval", "contact"),
        ForceSensor: ("measure",), PaperDisturbance: ("torque",),
        ConstantDisturbance: ("torque",), SinusoidDisturbance: ("torque",),
    }
    return {(cls, name): getattr(cls, name) for cls, attrs in names.items() for name in attrs}


#: The methods as shipped, taken when vicontrol.simulation is imported.
_PORTED = _methods()

#: The ``ctrl_`` values recorded as one number per step (the others hold one per task axis).
_SCALAR_INFO = ("ctrl_theta_norm", "ctrl_manipulability", "ctrl_damping")


def available() -> bool:
    """Whether the compiled core imports and matches the installed Pinocchio."""
    return _core is not None


def warn_unavailable() -> None:
    """One warning line per process saying why the core is not used and how to fix it."""
    global _warned
    if UNAVAILABLE and not _warned:
        _warned = True
        _warnings.warn(f"vicontrol: running the Python engine: {UNAVAILABLE}", RuntimeWarning,
                       stacklevel=3)


def unsupported(sim) -> str | None:
    """Why the compiled core cannot run ``sim`` (``None``: it can)."""
    if _core is None:
        return UNAVAILABLE
    for (cls, name), method in _PORTED.items():
        if getattr(cls, name) is not method:
            return f"{cls.__name__}.{name} was replaced (the core runs the shipped code)"
    parts = (sim.true_plant, sim.nominal, sim.controller, getattr(sim.controller, "law", None),
             sim.generator, sim.sensor, sim.environment)
    for part in parts:
        ported = {name for cls, name in _PORTED if isinstance(part, cls)}
        replaced = ported & set(getattr(part, "__dict__", {}))
        if replaced:
            return (f"{type(part).__name__}.{min(replaced)} was replaced on the object (the "
                    "core runs the shipped code)")
    plant = sim.plant
    if any(r >= 3 for r in plant.rows) and getattr(sim, "orientation_at", None) is None:
        return ("rotation task axes (" + ", ".join(plant.task_axes) + ") without a "
                "trajectory's orientation target")
    ctrl = sim.controller
    if type(ctrl) is not TaskSpaceController:
        return f"the controller {type(ctrl).__name__} (only a TaskSpaceController)"
    if type(ctrl.law) not in (FBAVIC, FBIC, ImpedanceController):
        return f"the task law {type(ctrl.law).__name__}"
    for limit in ctrl.limits:
        if type(limit) not in (EffortLimit, RateLimit):
            return f"the torque limit {type(limit).__name__}"
    if ctrl._posture is not None and type(ctrl._posture) is not BoundPosture:
        return f"the posture {type(ctrl._posture).__name__}"
    gen = sim.generator
    if gen is not None and type(gen) not in (ConstantImpedanceGenerator, AVITG, PBAVITG):
        return f"the generator {type(gen).__name__}"
    env = sim.environment
    if env is not None:
        if type(env.surface) not in (Surface, Sphere, Cylinder, Box):
            return (f"the contact surface {type(env.surface).__name__} (a plane, sphere, "
                    "cylinder or box only)")
        if type(env.model) not in (Duffing, LinearSpringDamper, HuntCrossley):
            return f"the contact model {type(env.model).__name__}"
    if type(sim.sensor) is not ForceSensor:
        return f"the sensor {type(sim.sensor).__name__}"
    if getattr(sim, "_sensor_frame", None) is not None:
        return "a force sensor at another frame (sensing.frame)"
    if sim.nominal.frame_id != plant.frame_id or plant.nq != sim.nominal.nq:
        return "a nominal model with other frames or joints than the plant"
    return None


def _trajectory_samples(traj, times: np.ndarray):
    """``X_d, X_d', X_d''`` at every controller time, shape ``(n, m)`` each."""
    if type(traj) is Sinusoid:
        arg = traj.omega * times[:, None] + traj.phase
        s, c = np.sin(arg), np.cos(arg)
        a = traj.amplitude
        return traj.offset + a * s, a * traj.omega * c, -a * traj.omega**2 * s
    if type(traj) is Constant:
        n = times.shape[0]
        return (np.tile(traj.position, (n, 1)), np.zeros((n, traj.dim)),
                np.zeros((n, traj.dim)))
    rows = [traj.sample(float(t)) for t in times]
    return tuple(np.array([r[i] for r in rows], dtype=float).reshape(len(times), -1)
                 for i in range(3))


def _disturbance(sim, n_steps: int) -> dict:
    st, dist, nv = sim.settings, sim.disturbance, sim.plant.nv
    kind = type(dist)
    if kind is NoDisturbance:
        return {"kind": "none"}
    if kind is PaperDisturbance:
        return {"kind": "paper", "amplitude": dist.amplitude, "frequency": dist.frequency}
    if kind is ConstantDisturbance:
        return {"kind": "constant", "values": np.array(_fit("values", dist.values, nv), float)}
    if kind is SinusoidDisturbance:
        return {"kind": "sinusoid",
                "amplitudes": np.array(_fit("amplitudes", dist.amplitudes, nv), float),
                "frequencies": np.array(_fit("frequencies", dist.frequencies, nv), float),
                "phases": np.array(_fit("phases", dist.phases, nv), float)}
    # any other disturbance, a pure function of time: sampled at the integrator's stage times
    period, dt, sub = st.control_period, st.dt, st.substeps
    samples = np.zeros((n_steps * sub * 3, nv))
    for k in range(n_steps - 1):
        t = k * period
        for i in range(sub):
            ti = t + i * dt
            row = (k * sub + i) * 3
            samples[row] = dist.torque(ti, nv)
            if st.integrator == "rk4":
                samples[row + 1] = dist.torque(ti + 0.5 * dt, nv)
                samples[row + 2] = dist.torque(ti + dt, nv)
    return {"kind": "sampled", "samples": samples}


def _generator(sim, q0, v0) -> dict | None:
    gen = sim.generator
    if gen is None:
        return None
    X_d, Xdot_d, _ = sim.trajectory.sample(0.0)
    start = sim.nominal.compute(q0, v0)
    gen.reset(start.X, start.Xdot, X_d, Xdot_d)
    contact = gen.contact
    out = {
        "kind": {ConstantImpedanceGenerator: "constant", AVITG: "avitg",
                 PBAVITG: "pbavitg"}[type(gen)],
        "d": gen.d, "x_e": gen.x_e, "period": gen.period, "force_ramp": gen.force_ramp,
        "phase_start": gen._phase_start, "free_m": gen.free.m_d, "free_b": gen.free.b_d,
        "free_k": gen.free.k_d, "cb": gen._cb, "ck": gen._ck, "c_m": contact.m_d,
        "c_b": contact.b_d, "c_k": contact.k_d, "in_contact": gen._in_contact,
        "law_active": gen._law_active, "E_t": gen._E_t, "Ed_t": gen._Ed_t, "e_n": gen._e_n,
        "ed_n": gen._ed_n, "last_ref": np.array(gen._last_ref, float),
        "last_desired": np.array(gen._last_desired, float),
        "sigma": getattr(gen, "sigma", 0.0), "alpha": getattr(gen, "alpha", 0.0),
        "min_stiffness": getattr(gen, "min_stiffness", 1.0), "a1": 0.0, "a2": 0.0,
        "surface_error": gen.surface_error,
    }
    for name, vectors in (("last_ref", gen._last_ref_vectors),
                          ("last_des", gen._last_desired_vectors)):
        for suffix, x in zip(("_X", "_Xdot", "_Xddot"), vectors, strict=True):
            out[name + suffix] = np.array(x, float)
    if type(gen) is PBAVITG:
        out["a1"], out["a2"] = gen.model.a1, gen.model.a2
    return out


def _surface(surface) -> dict:
    """The surface's parameters; ``record_normal`` is the reference normal the record uses."""
    normal = np.array(surface.normal, float)
    out = {"surface": {Surface: "plane", Sphere: "sphere", Cylinder: "cylinder",
                       Box: "box"}[type(surface)], "record_normal": normal, "normal": normal,
           "normal_offset": float(normal @ surface.point)}
    if type(surface) is not Surface:
        cyl = type(surface) is Cylinder
        out.update({
            "centre": np.array(surface.centre, float),
            "radius": getattr(surface, "radius", 1.0),
            "length": surface.length if cyl else None,
            "axis": np.array(surface.axis if cyl else (0.0, 0.0, 1.0), float),
            "on_axis": np.array(surface._on_axis if cyl else (1.0, 0.0, 0.0), float),
            "half_extents": np.array(getattr(surface, "half_extents", (1.0, 1.0, 1.0)), float),
            "rotation": np.array(getattr(surface, "rotation", np.eye(3)), float)})
    return out


def _law(law) -> dict:
    if type(law) is ImpedanceController:
        return {"kind": "impedance", "K": law.K, "D": law.D, "zeta": law.zeta,
                "force_feedforward": law.force_feedforward}
    fls, ad = law.fls, law.adaptive
    return {
        "kind": "fbavic", "k_s": law.k_s, "w0": law.w0, "lambda_free": law.lambda_free,
        "lambda_contact": law.lambda_contact, "lambda_contact_motion": law.lambda_contact_motion,
        "robust": law.robust, "robust_width": law.robust_width,
        "model_feedforward": law.model_feedforward, "force_feedforward": law.force_feedforward,
        "contact_error": law.contact_error, "gamma": ad.gamma, "eta": ad.eta,
        "theta_bound": ad.theta_bound, "anti_windup": ad.anti_windup,
        "rule_base": fls.rule_base, "counts": np.array(fls._counts, float),
        "centers": fls._centers, "inv_widths": fls._inv_widths,
        "flat_idx": np.asarray(fls._flat_idx, float),
    }


def _controller(ctrl) -> dict:
    posture = None
    bp = ctrl._posture
    if bp is not None:
        spec = bp.spec
        posture = {"stiffness": spec.stiffness, "damping": spec.damping,
                   "limit_stiffness": spec.limit_stiffness, "target": np.asarray(bp.target, float),
                   "target_q": np.asarray(bp._target_q if bp._model is not None else bp.target,
                                          float),
                   "band": bp.band is not None}
        if bp.band is not None:
            posture["lo_edge"], posture["hi_edge"] = bp.band
    return {
        "sing_threshold": ctrl.singularity.threshold,
        "sing_max_damping": ctrl.singularity.max_damping,
        "limits": [{"kind": "rate", "value": lim.rate} if type(lim) is RateLimit
                   else {"kind": "effort", "value": lim.limit} for lim in ctrl.limits],
        "redundant": ctrl.redundant, "posture": posture, "law": _law(ctrl.law),
    }


def _sensor(sensor: ForceSensor, n_steps: int, period: float) -> dict:
    out = {"perfect": sensor.is_perfect, "noise_std": sensor.noise_std,
           "bias": np.array(sensor.bias, float), "filter": sensor.cutoff_hz is not None,
           "alpha": 1.0}
    if sensor.cutoff_hz is not None:
        out["alpha"] = 1.0 - math.exp(-2.0 * math.pi * sensor.cutoff_hz * period)
    if sensor.noise_std > 0.0:  # the draws of ForceSensor.measure, three per step, in order
        out["noise"] = np.random.default_rng(sensor.seed).standard_normal((n_steps, 3))
    # the torque channel of measure_wrench (rotation task axes only), its own generator
    out["torque_noise_std"] = sensor.torque_noise_std
    out["torque_bias"] = np.array(sensor.torque_bias, float)
    if sensor.torque_noise_std > 0.0:
        out["torque_noise"] = np.random.default_rng([sensor.seed, 1]).standard_normal(
            (n_steps, 3))
    return out


def n_steps_of(settings) -> int:
    """Controller steps of a run (as :meth:`Simulator.run` counts them)."""
    return int(math.floor(settings.duration / settings.control_period + 1e-9)) + 1


def parameters(sim) -> dict:
    """The plain parameters of ``sim`` for the core (see :func:`unsupported` first)."""
    st, plant, nominal = sim.settings, sim.plant, sim.nominal
    n_steps = n_steps_of(st)
    period = st.control_period
    times = np.arange(n_steps) * period
    R_d = None
    if sim.orientation_at is not None:  # R_d(t) and its rates: functions of time only
        poses = [sim.trajectory.sample_pose(float(t)) for t in times]
        X_d, Xdot_d, Xddot_d = (np.array([p[i] for p in poses], float).reshape(n_steps, -1)
                                for i in range(3))
        R_d = np.array([p[3] for p in poses], float).reshape(n_steps, 9)
        # the reference the generator starts from (the Python loop sets it before its reset)
        nominal.orientation_reference = sim.orientation_at(0.0)
    else:
        X_d, Xdot_d, Xddot_d = _trajectory_samples(sim.trajectory, times)
    fd = sim.force_desired
    f_d = (np.array([float(fd(float(t))) for t in times]) if callable(fd)
           else np.full(n_steps, float(fd)))
    model = plant.model
    idx_q, cont = np.zeros(plant.nv), np.zeros(plant.nv)
    for j in range(1, model.njoints):
        joint = model.joints[j]
        idx_q[joint.idx_v], cont[joint.idx_v] = joint.idx_q, float(is_continuous(joint))
    env = None
    if sim.environment is not None:
        law = sim.environment.model
        env = _surface(sim.environment.surface)
        gen = sim.generator
        env.update({"tool_radius": float(sim.environment.tool_radius),
                    # as the Python loop decides it: a curved surface followed per step
                    "follow": bool(sim.environment.follow_normal and gen is not None
                                   and type(sim.environment.surface) is not Surface)})
        env.update({"model": {Duffing: "duffing", LinearSpringDamper: "linear",
                         HuntCrossley: "hunt_crossley"}[type(law)]})
        env.update({Duffing: lambda: {"a1": law.a1, "a2": law.a2},
                    LinearSpringDamper: lambda: {"k": law.k, "b": law.b},
                    HuntCrossley: lambda: {"k": law.k, "n": law.n, "lam": law.lam}}[type(law)]())
    return {
        "settings": {"n_steps": n_steps, "substeps": st.substeps, "control_period": period,
                     "dt": st.dt, "divergence_bound": st.divergence_bound,
                     "max_force": st.max_force, "max_depth": st.max_depth,
                     "manipulability_warning": st.manipulability_warning,
                     "strict_limits": st.strict_limits, "joint_limits": st.joint_limits,
                     "integrator": st.integrator},
        "plant_model": model.saveToString(), "plant_gravity": np.array(model.gravity.linear),
        "nominal_model": nominal.model.saveToString(),
        "nominal_gravity": np.array(nominal.model.gravity.linear),
        "frame_id": plant.frame_id, "nominal_frame_id": nominal.frame_id,
        "rows": np.array(plant.rows, float), "joint_idx_q": idx_q, "joint_continuous": cont,
        "q0": np.array(sim.q0, float), "v0": np.array(sim.v0, float),
        "lower": np.array(plant.limits.lower, float), "upper": np.array(plant.limits.upper, float),
        "force_direction": np.array(sim.force_direction, float),
        "X_d": X_d, "Xdot_d": Xdot_d, "Xddot_d": Xddot_d, "f_d": f_d, "R_d": R_d,
        "environment": env, "disturbance": _disturbance(sim, n_steps),
        "sensor": _sensor(sim.sensor, n_steps, period), "controller": _controller(sim.controller),
        "generator": _generator(sim, sim.q0, sim.v0),
    }


def _raised(call) -> SimulationStopped | None:
    try:
        call()
    except SimulationStopped as stop:
        return stop
    return None


def _signals(answer: dict, nv: int, m: int) -> dict[str, np.ndarray]:
    """The record in the order of the Python recorder: :data:`SIGNALS`, then ``gen_`` and
    ``ctrl_``. A signal the core does not make is one the run has no value for (the
    ``orientation_error`` of a task without rotation axes): NaN, or False for a flag, as the
    Python recorder leaves it."""
    count = answer["count"]
    made = {}
    for name, _width, data in answer["signals"]:
        if count == 0 and (name.startswith("gen_") or name.startswith("ctrl_")):
            continue  # the Python record makes these at their first value
        scalar = (SIGNALS[name].shape == "" if name in SIGNALS
                  else name.startswith("gen_") or name in _SCALAR_INFO)
        arr = np.ascontiguousarray(data).reshape(count) if scalar else np.array(data)
        if name in SIGNALS and SIGNALS[name].dtype is bool:
            arr = arr.astype(bool)
        made[name] = arr
    out = {}
    for name, sig in SIGNALS.items():
        if name in made:
            out[name] = made.pop(name)
        else:
            shape = (count,) + {"nv": (nv,), "m": (m,), "": ()}[sig.shape]
            out[name] = (np.zeros(shape, bool) if sig.dtype is bool else np.full(shape, np.nan))
    out.update(made)
    return out


def run(sim, safety, progress=None, stop_check=None) -> tuple[dict, str, str, str]:
    """Run ``sim`` in the core: ``(signals, status, stop_reason, stop_message)``; the warnings
    of the checks go to ``safety.warnings`` (the run's list). Ctrl-C and ``stop_check`` (a
    ``KeyboardInterrupt`` it raises) are looked at every 64 controller steps."""
    params = parameters(sim)
    answer = _core.run(params, progress, -1, stop_check)
    nv, m = sim.plant.nv, sim.plant.n_task
    signals = _signals(answer, nv, m)
    period = sim.settings.control_period
    for kind, k, t, *rest in answer["events"]:
        if kind == "manipulability":
            mu, damping = rest
            out = SimpleNamespace(info={"manipulability": mu, "damping": damping},
                                  saturated=np.zeros(nv, bool), tau_cmd=np.zeros(nv),
                                  tau=np.zeros(nv))
            safety.after_control(k, t, out, 0.0, 0.0, np.zeros(m))
        else:
            angles, v = rest
            safety.after_integration(t + period, t, np.asarray(angles), np.asarray(v))
    status = answer["status"]
    if status == "interrupted":
        return (signals, "interrupted", "keyboard_interrupt",
                f"interrupted by the user at step {answer['k']}")
    stop = answer["stop"]
    if stop is None:
        return signals, "completed", "", ""
    kind, k, t, *rest = stop
    if kind == "torque_commanded":
        raised = _raised(lambda: safety.torque_commanded(k, t, np.asarray(rest[0])))
    elif kind == "after_control":
        info = {"manipulability": float(signals["ctrl_manipulability"][k]),
                "damping": float(signals["ctrl_damping"][k])}
        out = SimpleNamespace(info=info, saturated=signals["saturated"][k],
                              tau_cmd=signals["tau_commanded"][k], tau=signals["tau_applied"][k])
        raised = _raised(lambda: safety.after_control(
            k, t, out, float(signals["force_normal"][k]), float(signals["depth"][k]),
            signals["X"][k] - signals["X_r"][k]))
    else:
        angles, v = rest
        raised = _raised(lambda: safety.after_integration(t + period, t, np.asarray(angles),
                                                           np.asarray(v)))
    if raised is None:  # the core stopped where the Python checks see nothing: say so
        return signals, "error", "EngineMismatch", (
            f"the compiled core stopped at step {k} ({kind}) where the Python checks pass")
    return signals, "stopped", raised.reason, str(raised)


def benchmark(simulator, n_steps: int) -> dict:
    """The compiled loop and the bare Pinocchio calls of one step, timed inside C++.

    Returns:
        ``loop_us_per_step`` (the whole compiled loop of ``simulator``, at most ``n_steps``
        controller steps) and ``floor_us_per_step`` (per controller step, the plant's ABA
        evaluations with the contact's kinematics and Jacobian, and the controller's model
        terms: ``M^-1``, Coriolis matrix, gravity, Jacobian and its time variation), in
        microseconds, and ``steps``.
    """
    why = unsupported(simulator)
    if why:
        raise RuntimeError(f"the compiled core cannot run this scenario: {why}")
    params = parameters(simulator)
    answer = _core.run(params, None, int(n_steps), None)
    steps = int(answer["steps_run"])
    floor = _core.floor_seconds(params, steps)
    return {"loop_us_per_step": 1e6 * answer["loop_seconds"] / max(steps, 1),
            "floor_us_per_step": 1e6 * floor / max(steps, 1), "steps": steps}
