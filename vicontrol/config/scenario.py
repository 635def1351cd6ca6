"""Scenario files: loading one, and the builder from a validated document to a Simulator
(the schema is :mod:`vicontrol.config.sections`).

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

from vicontrol.config.context import BuildContext
from vicontrol.config.engine import (
    validate,
)
from vicontrol.config.loader import load_document
from vicontrol.config.overrides import apply_overrides, check_key
from vicontrol.config.sections import (  # noqa: F401 (SCENARIO, DISTRIBUTION: imported from here)
    DISTRIBUTION,
    SCENARIO,
    SCENARIO_PATH_KEYS,
)
from vicontrol.exceptions import ConfigError, ParameterError, RobotSourceNotFound, VicontrolError
from vicontrol.robot.loading import URDF_FILE, resolve_robot_source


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
    except VicontrolError as exc:  # a robot error may say which key it is about
        raise ConfigError(str(exc), f"{section}.{exc.key_path}".rstrip("."), source) from None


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
    try:
        cfg = validate(doc, SCENARIO, source=path)
    except ConfigError as exc:
        setter = _file_setting(files, exc.key_path)
        if setter is None or os.path.realpath(setter) == os.path.realpath(path):
            raise
        raise ConfigError(f"{exc.detail} (set in {setter}, which {path} extends)",
                          exc.key_path, setter) from None
    return Scenario(cfg, source=path, files=files, document=doc)


def _file_setting(files: list[str], key_path: str) -> str | None:
    """The file of an ``extends:`` chain (``files``: bases first) whose document sets
    ``key_path`` last, the one a bad value comes from; None when none does (a default)."""
    from vicontrol.config.loader import load_yaml

    keys = [k.split("[", 1)[0] for k in key_path.split(".") if k]  # k_s[1]: the key k_s
    if not keys:
        return None
    for f in reversed(files):
        try:
            node = load_yaml(f)
        except (ConfigError, OSError):
            continue
        if _sets(node, keys):
            return f
    return None


def _sets(node: object, keys: list[str]) -> bool:
    """Whether the document ``node`` holds the key path ``keys``; a mapping key may itself
    hold dots (``sweep.monte_carlo`` is keyed by key paths: ``environment.surface.point``),
    so the longest run of keys that is one key of the mapping is taken first."""
    if not keys:
        return True
    if not isinstance(node, dict):
        return False
    for n in range(len(keys), 0, -1):
        key = ".".join(keys[:n])
        if key in node and _sets(node[key], keys[n:]):
            return True
    return False


# ---------------------------------------------------------------------------------- builder
def build_robot(cfg: dict, source: str | None = None):
    """The plant from the ``robot`` section."""
    from vicontrol.robot.model import RobotModel

    with _at("robot", source):
        urdf = cfg["urdf"]
        if cfg["task_frame"] is None and resolve_robot_source(urdf).kind == URDF_FILE:
            raise ConfigError(f"task_frame is required with a URDF file ({urdf}); give the "
                              "name of one of its frames, the tool's link for example",
                              "task_frame")
        try:
            return RobotModel.load(urdf, cfg["task_frame"], tuple(cfg["task_axes"]),
                                   cfg["gravity"], locked_joints=cfg["locked_joints"] or None)
        except RobotSourceNotFound as exc:  # the value itself is wrong: robot.urdf
            raise ConfigError(f"got {urdf!r}: {exc} (allowed: a URDF file, relative to the "
                              "scenario's folder, or an example-robot-data name)",
                              "urdf") from None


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
            # the normal against the task axes, here: later (the generator) it would be
            # reported under the section being built
            env.force_direction(plant.rows)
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

            task_frame_id(plant.model, sensor.frame, what="sensor frame", key_path="frame")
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
