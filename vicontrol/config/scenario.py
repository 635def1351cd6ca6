"""Scenario files: the schema of one run, and the builder from a validated document to a Simulator.

A scenario is a YAML mapping with the sections ``robot``, ``nominal``, ``environment``,
``desired``, ``generator``, ``controller``, ``disturbance``, ``sensing``, ``simulation``,
``initial``, ``outputs``, ``sweep`` (read by ``vicontrol sweep`` only; a single run ignores
it) and ``viz`` (the 3D view only). ``extends:`` includes other files (see
:func:`vicontrol.config.loader.load_document`).
Every key, its unit and its default are in ``docs/config.md``, generated from :data:`SCENARIO`
by ``python -m vicontrol.config.docs``.
"""

from __future__ import annotations

import collections.abc
import copy
import os
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from vicontrol import controllers, disturbance, environment, generators, sensing, trajectory
from vicontrol.config.context import BuildContext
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
    validate,
)
from vicontrol.config.loader import load_document
from vicontrol.config.overrides import apply_overrides, check_key
from vicontrol.exceptions import ConfigError, ParameterError, VicontrolError, suggest
from vicontrol.robot.loading import URDF_FILE, resolve_robot_source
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
    "task_frame": Str("frame whose origin is the task point; null: the last frame of the model",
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


@contextmanager
def _at(section: str, source: str | None):
    """Re-raise errors of constructors as ConfigError naming the key path and the file."""
    try:
        yield
    except ParameterError as exc:
        name = str(exc.name)
        key = exc.key_path or (name if " " not in name and "," not in name else "")
        raise ConfigError(exc.detail, f"{section}.{key}".rstrip("."), source) from None
    except ConfigError as exc:
        if exc.source is None:
            raise ConfigError(exc.detail, f"{section}.{exc.key_path}".rstrip("."),
                              source) from None
        raise
    except VicontrolError as exc:
        raise ConfigError(str(exc), section, source) from None


@dataclass
class Scenario:
    """A validated scenario document.

    Attributes:
        config: The validated document (defaults filled in).
        source: The file it came from (``None`` when built in code).
        files: Every file read (bases first).
        document: The document as written (``extends:`` resolved, no defaults filled in), what
            :meth:`with_overrides` changes; ``None`` means ``config``.
    """

    config: dict
    source: str | None = None
    files: list[str] = field(default_factory=list)
    document: dict | None = None

    def with_overrides(self, overrides: dict) -> Scenario:
        """A new validated scenario with each dotted key set, for example
        ``scenario.with_overrides({"controller.k_s": 40.0, "simulation.duration": 2.0})`` (the
        keys of ``vicontrol sweep --grid``). This scenario is not changed.

        Raises:
            ConfigError: A key that is not a dotted key path, or any validation error of the
                result (an unknown key names its path and suggests the closest one).
        """
        if not isinstance(overrides, collections.abc.Mapping):
            raise ConfigError(f"with_overrides takes a mapping of dotted keys to values, got "
                              f"{type(overrides).__name__} {_clipped(overrides)}",
                              source=self.source)
        for key in overrides:
            check_key(key, "with_overrides")
        doc = apply_overrides(self.document if self.document is not None else self.config,
                              dict(overrides), schema=SCENARIO)
        return Scenario(validate(doc, SCENARIO, source=self.source), source=self.source,
                        files=list(self.files), document=doc)

    @classmethod
    def from_dict(cls, doc: dict, base_dir: str | os.PathLike | None = None,
                  source: str | None = None) -> Scenario:
        """Validate a document built in code. Relative ``robot.urdf`` paths use ``base_dir``.

        Raises:
            ConfigError: ``doc`` is not a mapping (a file is read by :func:`load_scenario`), or
                any validation error (a section that is not a mapping names the section).
        """
        if not isinstance(doc, collections.abc.Mapping):
            raise ConfigError(f"Scenario.from_dict takes the scenario document as a mapping "
                              f"(robot:, desired:, ...), got {type(doc).__name__} "
                              f"{_clipped(doc)}; to read a file use load_scenario(path)",
                              source=source)
        doc = copy.deepcopy(dict(doc))
        robot = doc.get("robot")
        urdf = robot.get("urdf") if isinstance(robot, dict) else None  # else validate reports
        if isinstance(urdf, str) and base_dir is not None and not os.path.isabs(urdf) \
                and resolve_robot_source(urdf).kind == URDF_FILE:
            doc["robot"]["urdf"] = str((Path(base_dir) / urdf).resolve())
        return cls(validate(doc, SCENARIO, source=source), source=source, files=[],
                   document=doc)

    @property
    def name(self) -> str:
        """The scenario's name, or its file name."""
        if self.config.get("name"):
            return str(self.config["name"])
        return Path(self.source).stem if self.source else "scenario"

    def build(self):
        """Build the plant, nominal model, environment, generator, controller and simulator.

        Every error names the file and key path. This is what ``vicontrol validate`` runs.
        """
        return build_simulator(self.config, self.source)


def _clipped(value: object, n: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= n else text[:n] + "..."


def load_scenario(path: str | os.PathLike) -> Scenario:
    """Load and validate a scenario file (with its ``extends:`` chain).

    Raises:
        ConfigError: ``path`` is not a path (a document built in code is validated by
            :meth:`Scenario.from_dict`), or any loading or validation error.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ConfigError(f"load_scenario takes the path of a scenario file (a str or "
                          f"os.PathLike), got {type(path).__name__} {_clipped(path)}; for a "
                          "document built in code use Scenario.from_dict(doc)")
    path = os.fspath(path)
    if not isinstance(path, str):
        path = os.fsdecode(path)
    doc, files = load_document(path, path_keys=SCENARIO_PATH_KEYS, schema=SCENARIO)
    cfg = validate(doc, SCENARIO, source=path)
    return Scenario(cfg, source=path, files=files, document=doc)


# ---------------------------------------------------------------------------------- builder
def build_robot(cfg: dict, source: str | None = None):
    """The plant from the ``robot`` section."""
    from vicontrol.robot.model import RobotModel

    with _at("robot", source):
        urdf = cfg["urdf"]
        if cfg["task_frame"] is None and resolve_robot_source(urdf).kind == URDF_FILE:
            raise ConfigError("task_frame is required with a URDF file", "task_frame")
        return RobotModel.load(urdf, cfg["task_frame"], tuple(cfg["task_axes"]),
                               cfg["gravity"], locked_joints=cfg["locked_joints"] or None)


def build_nominal(plant, cfg: dict, source: str | None = None):
    """The controller's model from the ``nominal`` section."""
    from vicontrol.robot.uncertainty import perturb_inertials, random_perturbation

    model = plant
    with _at("nominal", source):
        if cfg["links"]:
            links = {k: {kk: vv for kk, vv in v.items() if vv is not None}
                     for k, v in cfg["links"].items()}
            model = perturb_inertials(plant, links)
        if cfg["random"] is not None:
            rnd = cfg["random"]
            pert = random_perturbation(model, rnd["seed"], tuple(rnd["mass_scale"]),
                                       rnd["com_offset_std"], tuple(rnd["inertia_scale"]))
            model = perturb_inertials(model, pert, "random")
    return model


def build_simulator(cfg: dict, source: str | None = None):
    """Everything of one run, from a validated document (its ``sweep`` section is ignored).

    Each part is built by its own class's ``from_config``; a ``type:`` is resolved by the
    registries (``GENERATORS``, ``CONTROLLERS``, ``CONTACT_MODELS``, ``DISTURBANCES``,
    ``TRAJECTORIES``).
    """
    from vicontrol.checks import before_running, surface_normal_warnings
    from vicontrol.controllers import TaskSpaceController
    from vicontrol.disturbance import DISTURBANCES
    from vicontrol.environment import Environment
    from vicontrol.generators import GENERATORS
    from vicontrol.sensing import ForceSensor
    from vicontrol.simulation import SimulationSettings, Simulator

    plant = build_robot(cfg["robot"], source)
    nominal = build_nominal(plant, cfg["nominal"], source)
    env = None
    if cfg["environment"] is not None:
        with _at("environment", source):
            env = Environment.from_config(cfg["environment"])
    with _at("simulation", source):
        settings = SimulationSettings.from_config(cfg["simulation"])
    context = BuildContext(plant, nominal, env, settings.control_period, cfg["initial"]["q"])
    trajectory = build_trajectory(cfg["desired"], context, source)
    with _at("generator", source):
        generator = GENERATORS[cfg["generator"]["type"]].from_config(cfg["generator"], context)
        generator.surface_error = float(cfg["generator"].get("surface_error", 0.0))
    with _at("controller", source):
        controller = TaskSpaceController.from_config(cfg["controller"], context)
    with _at("disturbance", source):
        dist = DISTURBANCES[cfg["disturbance"]["type"]].from_config(cfg["disturbance"],
                                                                  plant.nv)
    with _at("sensing", source):
        sensor = ForceSensor.from_config(cfg["sensing"])
        if sensor.frame is not None:
            from vicontrol.robot.task_frame import task_frame_id

            try:
                task_frame_id(plant.model, sensor.frame)
            except VicontrolError as exc:
                raise ConfigError(str(exc), "frame") from None
    init = cfg["initial"]
    with _at("initial", source):
        context.check_size("q", init["q"], tuple({plant.nq, plant.nv}), "joint",
                           plant.joint_names)
        context.check_size("v", init["v"], (plant.nv,), "joint", plant.joint_names)
        sim = Simulator(plant, nominal, controller, trajectory, generator, env,
                        cfg["desired"]["force"], dist, sensor, settings,
                        q0=init["q"], v0=init["v"], meta=_meta(cfg, env))
    with _at("controller", source):  # the checks before running (vicontrol.checks)
        sim.warnings.extend(before_running(sim) + surface_normal_warnings(cfg))
    return sim


def build_trajectory(desired: dict, context, source: str | None = None):
    """The desired motion from the ``desired`` section: the ``motion`` path on the task axes,
    or, when the task has rotation axes, the path on its translational axes joined with the
    ``orientation`` target (:class:`~vicontrol.trajectory.task.TaskTrajectory`)."""
    from vicontrol.trajectory import ORIENTATIONS, TRAJECTORIES, TaskTrajectory, world_position

    plant, motion = context.plant, desired["motion"]
    rotations = [a for a in plant.task_axes if a.startswith("r")]
    if not rotations:
        if desired["orientation"] is not None:
            raise ConfigError("an orientation target needs rotation task axes (rx, ry, rz) in "
                              f"robot.task_axes, got {list(plant.task_axes)}",
                              "desired.orientation", source)
        with _at("desired.motion", source):
            return TRAJECTORIES[motion["type"]].from_config(motion, context)
    try:
        with _at("desired.motion", source):
            path = TRAJECTORIES[motion["type"]].from_config(motion,
                                                            context.translation_context())
    except ConfigError as exc:
        raise ConfigError(f"{exc.detail} (with rotation task axes desired.motion gives the "
                          "translational axes only; desired.orientation gives the rotation)",
                          exc.key_path, exc.source) from None
    target = desired["orientation"] or {"type": "fixed", "rpy_deg": None, "rpy": None,
                                        "quaternion": None}
    q_start = plant.q0 if context.initial_q is None else plant.check_state(context.initial_q)[0]
    position = world_position(path, plant.rows, plant.frame_position(q_start))
    with _at("desired.orientation", source):
        orientation = ORIENTATIONS[target["type"]].from_config(target, context, position)
        return TaskTrajectory(path, orientation, plant.rows)


def _meta(cfg, env):
    meta = {"scenario": cfg.get("name"), "robot_config": cfg["robot"],
            "generator": cfg["generator"]["type"], "controller": cfg["controller"]["type"],
            "environment_model": None if env is None else env.model.name}
    if env is not None:
        meta["surface"] = {"point": env.surface.point.tolist(),
                           "normal": env.surface.normal.tolist()}
    return meta
