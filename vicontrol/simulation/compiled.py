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
    PaperDisturbance,
    SinusoidDisturbance,
)
from vicontrol.environment.base import Environment
from vicontrol.environment.duffing import Duffing
from vicontrol.environment.hunt_crossley import HuntCrossley
from vicontrol.environment.linear import LinearSpringDamper
from vicontrol.environment.mesh import ConvexMesh
from vicontrol.environment.solids import Box, Cylinder, Sphere
from vicontrol.environment.surface import Surface
from vicontrol.exceptions import SimulationStopped
from vicontrol.generators.avitg import AVITG
from vicontrol.generators.constant import ConstantImpedanceGenerator
from vicontrol.generators.pbavitg import PBAVITG
from vicontrol.sensing import ForceSensor
from vicontrol.simulation.compiled_params import parameters  # noqa: F401
from vicontrol.simulation.result import SIGNALS


def version_mismatch(built_with: str, installed: str) -> str | None:
    """Why a core built against Pinocchio ``built_with`` cannot run with ``installed`` (its
    C++ types and ABI are those of the version it was compiled with), or None."""
    if built_with == installed:
        return None
    return (f"the compiled core was built against Pinocchio {built_with} but Pinocchio "
            f"{installed} is installed; rebuild it with `pip install -e .`")


#: Why the core cannot be used in this process (``None``: it can).
UNAVAILABLE: str | None = None
try:
    from vicontrol import _vicontrol_core as _core
except ImportError as exc:  # not built, or built for another Python
    _core = None
    UNAVAILABLE = (f"the compiled core vicontrol._vicontrol_core is missing or does not import "
                   f"({exc}); build it with `pip install -e .` in the project folder")
else:
    UNAVAILABLE = version_mismatch(_core.pinocchio_version, pin.__version__)
    if UNAVAILABLE is not None:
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
        HuntCrossley: ("force",), Environment: ("tip_distance_and_normal",),
        Sphere: ("distance_and_normal",),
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
        if type(env.surface) not in (Surface, Sphere, Cylinder, Box, ConvexMesh):
            return (f"the contact surface {type(env.surface).__name__} (a plane, sphere, "
                    "cylinder, box or convex mesh only)")
        if type(env.model) not in (Duffing, LinearSpringDamper, HuntCrossley):
            return f"the contact model {type(env.model).__name__}"
    if type(sim.sensor) is not ForceSensor:
        return f"the sensor {type(sim.sensor).__name__}"
    if sim.nominal.frame_id != plant.frame_id or plant.nq != sim.nominal.nq:
        return "a nominal model with other frames or joints than the plant"
    return None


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
        # the contact force along the local normal, which the core checked (force_normal is
        # its component along a fixed force direction on a curved surface not followed)
        raised = _raised(lambda: safety.after_control(
            k, t, out, float(rest[0]), float(signals["depth"][k]),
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
