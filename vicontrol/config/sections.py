"""The schema of a scenario file: its top-level sections and the sections that belong to no
one family (``robot``, ``nominal``, ``desired``, ``initial``, ``outputs``, ``sweep``, ``viz``).

The families (environment, generator, controller, disturbance, sensing, simulation) own their
sections beside their classes; :data:`SCENARIO` assembles them. Every key, its unit and its
default are in ``docs/config.md``, generated from :data:`SCENARIO` by
``python -m vicontrol.config.docs``.
"""

from __future__ import annotations

from vicontrol import controllers, disturbance, environment, generators, sensing, trajectory
from vicontrol.config.engine import (
    AnyValue,
    Bool,
    Float,
    Int,
    ListOf,
    Mapping,
    OneOf,
    Section,
    Str,
    Vector,
)
from vicontrol.exceptions import ConfigError, suggest
from vicontrol.robot.task_frame import TASK_AXES
from vicontrol.simulation import settings

#: Keys whose relative paths are read against the scenario file that sets them: the robot's
#: URDF and a mesh surface's file.
SCENARIO_PATH_KEYS = ("urdf", "file")

POS = {"min": 0.0, "min_inclusive": False}
NONNEG = {"min": 0.0}


ROBOT = Section({
    "urdf": Str("URDF file (relative to the scenario file that sets it) or an "
                "example-robot-data name (panda, ur5, z1, ...)"),
    "task_frame": Str("frame whose origin is the task point; required with a URDF file; with "
                      "an example-robot-data name, null: the last frame of the model",
                      default=None),
    "task_axes": Vector("placeholder", default=None),  # replaced below (a list of names)
    "gravity": Vector("gravity in world axes; null: Pinocchio's default (0, 0, -9.81)",
                      unit="m/s^2", length=3, default=None),
    "locked_joints": Mapping(Float("position at which the joint is locked", unit="rad"),
                             "joints removed from the model (for example gripper fingers)",
                             key_doc="joint name", default={}),
}, "the robot (the plant: true inertials)")


class _AxisList(Vector):
    """A list of task axis names."""

    def _type_name(self):
        return "list of axis names"

    def allowed(self):
        return f"a subset of {', '.join(TASK_AXES)}"

    def _validate(self, value, path, source):
        if not isinstance(value, list) or not value or not all(isinstance(a, str) for a in value):
            raise ConfigError(f"got {value!r}: expected a non-empty list of axis names "
                              f"({', '.join(TASK_AXES)})", path, source)
        for i, a in enumerate(value):
            if a not in TASK_AXES:
                raise ConfigError(f"got {a!r}{suggest(a, TASK_AXES)}: allowed "
                                  f"{', '.join(TASK_AXES)}", f"{path}[{i}]", source)
        if len(set(value)) != len(value):
            raise ConfigError(f"got {value!r}: an axis is repeated", path, source)
        return list(value)


ROBOT.fields["task_axes"] = _AxisList(
    "task axes: translations x, y, z of the task frame's origin and rotations rx, ry, rz "
    "about world axes (LOCAL_WORLD_ALIGNED)", default=["x", "y", "z"])

LINK_PERTURBATION = Section({
    "mass": Float("new mass", unit="kg", default=None, **POS),
    "mass_scale": Float("factor on the URDF mass", unit="-", default=None, **POS),
    "com": Vector("new centre of mass in the link frame", unit="m", length=3, default=None),
    "com_offset": Vector("offset added to the URDF centre of mass", unit="m", length=3,
                         default=None),
    "inertia_scale": Float("factor on the rotational inertia", unit="-", default=None, **POS),
}, "perturbation of one link's inertial")

NOMINAL = Section({
    "links": Mapping(LINK_PERTURBATION, "explicit per-link perturbations", key_doc="link name",
                     default={}),
    "random": Section({
        "seed": Int("seed of the draw", default=0, min=0),
        "mass_scale": Vector("uniform range of the mass factor", length=2, default=[0.8, 1.2],
                             **POS),
        "com_offset_std": Float("std of the centre-of-mass offset per axis", unit="m",
                                default=0.01, **NONNEG),
        "inertia_scale": Vector("uniform range of the inertia factor", length=2,
                                default=[0.8, 1.2], **POS),
    }, "random perturbation of every link (applied after links)", default=None),
}, "the controller's nominal model: the robot with perturbed inertials", default={})

DESIRED = Section({
    "motion": trajectory.SCHEMA,
    "orientation": trajectory.ORIENTATION_SCHEMA,
    "force": Float("desired normal force during contact phases (F_d)", unit="N", default=0.0,
                   **NONNEG),
}, "desired motion and force")

INITIAL = Section({
    "q": Vector("initial joint positions; null: inverse kinematics to X_d(0)", unit="rad",
                default=None),
    "v": Vector("initial joint velocities; null: J^+ X_d'(0)", unit="rad/s", default=None),
}, "initial state", default={})

OUTPUTS = Section({
    "plots": Bool("write the figures", default=True),
    "csv": Bool("write signals.csv next to signals.npz", default=True),
}, "what a run writes", default={})

_SAME = "key's unit"
DISTRIBUTION = OneOf({
    "uniform": Section({
        "low": Vector("lower bound (a number, or one per item of a vector key)", unit=_SAME,
                      scalar_ok=True),
        "high": Vector("upper bound, >= low", unit=_SAME, scalar_ok=True),
    }, "uniform on [low, high)"),
    "normal": Section({
        "mean": Vector("mean (a number, or one per item of a vector key)", unit=_SAME,
                       scalar_ok=True),
        "std": Vector("standard deviation (0: the mean exactly)", unit=_SAME, scalar_ok=True,
                      **NONNEG),
    }, "Gaussian"),
    "lognormal": Section({
        "mean": Vector("mean of log(x) (log(median))", unit="log of the key's unit",
                       scalar_ok=True),
        "sigma": Vector("standard deviation of log(x)", unit="-", scalar_ok=True, **NONNEG),
    }, "x = exp(N(mean, sigma^2)), always > 0 (for factors and stiffnesses)"),
    "integers": Section({
        "low": Int("lowest value"),
        "high": Int("one past the highest value, > low"),
    }, "uniform integers low <= x < high (for seeds)"),
    "choice": Section({
        "values": ListOf(AnyValue("a value of the key"), "the values, drawn with equal "
                         "probability", min_length=1),
    }, "one of a list of values (numbers, vectors, strings, sections)"),
}, "distribution of one key", discriminator="dist")

SWEEP = Section({
    "monte_carlo": Mapping(DISTRIBUTION, "distributions drawn by `vicontrol sweep "
                           "--monte-carlo N` (see docs/sweeps.md); every sample is this "
                           "scenario with each key set to a draw", key_doc="dotted key path",
                           default={}),
}, "parameter sweeps (`vicontrol sweep`); ignored by a single run", default=None)

VIZ = Section({
    "camera": Section({
        "position": Vector("camera position in world axes; null: automatic (at a distance that "
                           "frames the robot, the paths and the surface)", unit="m", length=3,
                           default=None),
        "target": Vector("point the camera looks at, world axes; null: the middle of the "
                         "robot, the paths and the surface", unit="m", length=3, default=None),
    }, "a fixed camera of the 3D view; null: the automatic framing", default=None),
    "force_scale": Float("length of the force arrow per newton; null: the arrow at F_d is 20 % "
                         "of the robot's reach long", unit="m/N", default=None, **POS),
}, "the 3D view (`vicontrol run --viz`, `vicontrol view`); no effect on the run",
    default={})

SCENARIO = Section({
    "name": Str("a short name (used in tables and folder names)", default=None),
    "description": Str("free text", default=None),
    "robot": ROBOT,
    "nominal": NOMINAL,
    "environment": environment.SCHEMA,
    "desired": DESIRED,
    "generator": generators.SCHEMA,
    "controller": controllers.SCHEMA,
    "disturbance": disturbance.SCHEMA,
    "sensing": sensing.SCHEMA,
    "simulation": settings.SCHEMA,
    "initial": INITIAL,
    "outputs": OUTPUTS,
    "sweep": SWEEP,
    "viz": VIZ,
}, "a vicontrol scenario")
