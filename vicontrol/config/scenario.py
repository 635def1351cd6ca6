"""Scenario files: the schema of one run, and the builder from a validated document to a Simulator.

A scenario is a YAML mapping with the sections ``robot``, ``nominal``, ``environment``,
``desired``, ``generator``, ``controller``, ``disturbance``, ``sensing``, ``simulation``,
``initial``, ``outputs`` and ``sweep`` (read by ``vicontrol sweep`` only; a single run ignores
it). ``extends:`` includes other files (see :func:`vicontrol.config.loader.load_document`).
Every key, its unit and its default are in ``docs/config.md``, generated from :data:`SCENARIO`
by ``python -m vicontrol.config.docs``.
"""

from __future__ import annotations

import copy
import math
import os
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vicontrol.config.loader import load_document
from vicontrol.config.schema import (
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
from vicontrol.exceptions import ConfigError, ParameterError, VicontrolError

POS = {"min": 0.0, "min_inclusive": False}
NONNEG = {"min": 0.0}


def _impedance(doc, m, b, k, with_k=True):
    fields = {
        "m_d": Float("target inertia", unit="kg", default=m, **POS),
        "b_d": Float("target damping", unit="N s/m", default=b, **NONNEG),
    }
    if with_k:
        fields["k_d"] = Float("target stiffness", unit="N/m", default=k, **NONNEG)
    return Section(fields, doc, default={})


_DUFFING = Section({
    "a1": Float("linear coefficient of f = a1 D + a2 D^3 (Eq. 15); null: from the paper's form "
                "(mass, omega0)", unit="N/m", default=None, **NONNEG),
    "a2": Float("cubic coefficient; null: from the paper's form (mass, beta0_sq_eps)",
                unit="N/m^3", default=None, **NONNEG),
    "mass": Float("m of Eq. (5), the paper's 'mass of the rigid manipulator'", unit="kg",
                  default=2.0, **POS),
    "omega0": Float("omega_0 of Eq. (5)", unit="-", default=0.2, **NONNEG),
    "beta0_sq_eps": Float("beta_0^2 epsilon of Eq. (5)", unit="-", default=0.4, **NONNEG),
}, "Duffing contact model of Eq. (5)/(15), a1 = 1e2 m omega0^2, a2 = 1e6 m 3/4 beta0^2 eps "
   "(the paper's centimetre scaling); a1 or a2 given explicitly replaces that coefficient")

CONTACT_MODEL = OneOf({
    "duffing": _DUFFING,
    "linear": Section({
        "stiffness": Float("spring stiffness k", unit="N/m", **POS),
        "damping": Float("damping b (the total force is clipped so it never pulls)",
                         unit="N s/m", default=0.0, **NONNEG),
    }, "linear spring-damper F = k D + b D'"),
    "hunt_crossley": Section({
        "stiffness": Float("k of F = k D^n + lambda D^n D'", unit="N/m^n", **POS),
        "exponent": Float("n", unit="-", default=1.5, min=1.0),
        "damping": Float("lambda", unit="N s/m^(n+1)", default=0.0, **NONNEG),
    }, "Hunt-Crossley F = k D^n + lambda D^n D'"),
}, "contact model", default_variant="duffing", default={})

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
        return "a subset of x, y, z"

    def _validate(self, value, path, source):
        if not isinstance(value, list) or not value or not all(isinstance(a, str) for a in value):
            raise ConfigError(f"got {value!r}: expected a non-empty list of axis names "
                              "(x, y, z)", path, source)
        for i, a in enumerate(value):
            if a not in ("x", "y", "z"):
                raise ConfigError(f"got {a!r}: allowed x, y, z", f"{path}[{i}]", source)
        return list(value)


ROBOT.fields["task_axes"] = _AxisList("task axes, world x, y, z", default=["x", "y", "z"])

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

SURFACE = Section({
    "point": Vector("a point of the plane", unit="m", length=3),
    "normal": Vector("normal pointing out of the environment", unit="-", length=3),
}, "contact plane")

ENVIRONMENT = Section({
    "surface": SURFACE,
    "model": CONTACT_MODEL,
}, "the contact environment; null for free space", default=None)

MOTION = OneOf({
    "sinusoid": Section({
        "amplitude": Vector("amplitude per axis", unit="m"),
        "omega": Vector("angular frequency (one, or one per axis)", unit="rad/s",
                        scalar_ok=True),
        "phase": Vector("phase (one, or one per axis)", unit="rad", scalar_ok=True, default=0.0),
        "offset": Vector("offset (one, or one per axis)", unit="m", scalar_ok=True, default=0.0),
    }, "X_d = offset + amplitude sin(omega t + phase)"),
    "constant": Section({"position": Vector("the point", unit="m")}, "a fixed point"),
    "minimum_jerk": Section({
        "waypoints": Mapping(Vector("", unit="m"), "", default={}),  # replaced below
        "times": Vector("time of each waypoint", unit="s"),
    }, "minimum-jerk segments through waypoints, at rest at each"),
}, "desired task-space motion X_d(t)")


class _PointList(Vector):
    def _type_name(self):
        return "list of points"

    def allowed(self):
        return "at least two points, each a list of numbers (one per task axis)"

    def _validate(self, value, path, source):
        if not isinstance(value, list) or len(value) < 2:
            raise ConfigError(f"got {value!r}: expected a list of at least two points", path,
                              source)
        return [Vector("point")._validate(p, f"{path}[{i}]", source) for i, p in enumerate(value)]


MOTION.variants["minimum_jerk"].fields["waypoints"] = _PointList("waypoints", unit="m")

DESIRED = Section({
    "motion": MOTION,
    "force": Float("desired normal force during contact phases (F_d)", unit="N", default=0.0,
                   **NONNEG),
}, "desired motion and force")

_SURFACE_ERROR = Float("error of the generator's surface position along the force direction "
                       "(its x_e = true x_e + this)", unit="m", default=0.0)


def _gen(fields, doc):
    f = {"free": _impedance("free-space impedance (paper: 1, 50, 500)", 1.0, 50.0, 500.0),
         "surface_error": _SURFACE_ERROR}
    f.update(fields)
    return Section(f, doc)


GENERATOR = OneOf({
    "constant": _gen({
        "contact": _impedance("contact impedance (null fields: the paper's 1, 1, 1)", 1.0, 1.0,
                              1.0),
    }, "constant impedance m_d E'' + b_d E' + k_d E = Delta f"),
    "avitg": _gen({
        "contact": _impedance("contact m_d, b_d (paper: 1, 1)", 1.0, 1.0, 0.0, with_k=False),
        "sigma": Float("adaptation rate, 0 < sigma < lambda b_d / (lambda b_d + m_d)",
                       unit="-", default=0.0009),
        "allow_unstable": Bool("accept sigma outside the Routh bound (with a warning)",
                               default=False),
    }, "AVITG of Duan et al. (2018): only the damping adapts"),
    "pbavitg": _gen({
        "contact": _impedance("contact impedance (paper: 1, 1, 1)", 1.0, 1.0, 1.0),
        "alpha": Float("integral gain of Phi, 0 < alpha < lambda b_d / (lambda b_d + m_d) "
                       "(Eq. 27)", unit="-", default=0.0009),
        "allow_unstable": Bool("accept alpha outside the Routh bound (with a warning)",
                               default=False),
        "model": Section(dict(_DUFFING.fields), "the generator's own Duffing model; null: "
                         "the environment's", default=None),
        "model_scale": Float("factor on the generator's a1 and a2 (model error)", unit="-",
                             default=1.0, **POS),
        "min_stiffness": Float("floor on g when mapping force rates to velocities",
                               unit="N/m", default=1.0, **POS),
    }, "the paper's PBAVITG (Eqs. 14-18), realised in force space"),
}, "reference generator", default_variant="constant", default={})

_NULL_SPACE = Section({
    "stiffness": Float("joint stiffness towards the posture", unit="N m/rad", default=10.0,
                       **NONNEG),
    "damping": Float("joint damping", unit="N m s/rad", default=2.0, **NONNEG),
    "posture": Vector("posture q_0; null: the model's reference posture", unit="rad",
                      default=None),
    "limit_margin": Float("joint-limit avoidance band, a fraction of each joint's range "
                          "(0: off)", unit="-", default=0.1, min=0.0, max=0.5,
                          max_inclusive=False),
    "limit_stiffness": Float("stiffness of the push away from a joint limit inside the band",
                             unit="N m/rad", default=50.0, **NONNEG),
}, "null-space posture task and joint-limit avoidance (redundant arms only)", default={})

_SINGULARITY = Section({
    "threshold": Float("damp the task-space inverse when the smallest eigenvalue of "
                       "J M^-1 J^T is below this", unit="1/kg", default=1e-6, **NONNEG),
    "max_damping": Float("damping d added to J M^-1 J^T at an exact singularity, "
                         "d = max_damping (1 - s/threshold)^2 below the threshold "
                         "(recorded as ctrl_damping)", unit="1/kg", default=1e-4, **NONNEG),
}, "damped least squares near singularities", default={})

_CTRL_COMMON = {
    "effort_limit": Vector("torque limit per joint; null: the URDF's", unit="N m",
                           scalar_ok=True, default=None, **POS),
    "rate_limit": Vector("torque-rate limit per joint; null: none", unit="N m/s",
                         scalar_ok=True, default=None, **POS),
    "null_space": _NULL_SPACE,
    "singularity": _SINGULARITY,
}

_FUZZY = Section({
    "k_s": Vector("gain on s (one, or one per axis)", unit="N s/m", scalar_ok=True,
                  default=500.0, **POS),
    "lambda_free": Float("Lambda in free space", unit="1/s", default=2.0, **POS),
    "lambda_contact": Float("Lambda on the force direction in contact", unit="m/(N s)",
                            default=0.1, **POS),
    "lambda_contact_motion": Float("Lambda on motion axes in contact; null: lambda_contact",
                                   unit="1/s", default=None, **POS),
    "w0": Vector("robust gain of Eq. (40) (one, or one per axis)", unit="N", scalar_ok=True,
                 default=2.0, **NONNEG),
    "robust": Str("robust term: sign (Eq. 40), sat or tanh (boundary layer)", default="sign",
                  choices=("sign", "sat", "tanh")),
    "robust_width": Float("boundary-layer width phi", unit="m/s", default=0.01, **POS),
    "contact_error": Str("e* in contact on the force direction: force (Eq. 32) or position",
                         default="force", choices=("force", "position")),
    "model_feedforward": Bool("add the nominal part of Psi (Eq. 34) computed from the nominal "
                              "model; false: the literal Eq. (36)", default=True),
    "force_feedforward": Bool("add the measured contact force F_e (Eq. 36)", default=True),
    "fls": Section({
        "rule_base": Str("grid (all combinations) or diagonal", default="grid",
                         choices=("grid", "diagonal")),
        "centers": Vector("membership centres for every input; null: the paper's "
                          "-pi/6 + (l-1) pi/12, l = 1..5", default=None),
        "width": Float("membership width; null: the paper's pi/24", default=None, **POS),
    }, "fuzzy logic system, one per task axis with inputs (X, X', Lambda e*)", default={}),
    "adaptive": Section({
        "gamma": Float("Gamma of Eq. (41)", default=100.0, **POS),
        "eta": Float("sigma-modification eta of Eq. (41) (not given in the paper)",
                     default=0.01, **NONNEG),
        "theta_bound": Float("bound on ||Theta||_F (projection); null: none", default=None,
                             **POS),
    }, "adaptive law Eq. (41)", default={}),
    **_CTRL_COMMON,
}, "the paper's fuzzy controller (Eqs. 30-41)")

CONTROLLER = OneOf({
    "fbavic": _FUZZY,
    "fbic": _FUZZY,
    "impedance": Section({
        "stiffness": Vector("K per axis (one, or one per axis)", unit="N/m", scalar_ok=True,
                            default=2000.0, **POS),
        "damping": Vector("D per axis; null: from damping_ratio", unit="N s/m", scalar_ok=True,
                          default=None, **POS),
        "damping_ratio": Float("zeta (used when damping is null)", unit="-", default=1.0,
                               **POS),
        "force_feedforward": Bool("add the measured contact force", default=True),
        **_CTRL_COMMON,
    }, "classic Cartesian impedance control on the nominal model"),
}, "task-space controller", default_variant="fbavic", default={})

DISTURBANCE = OneOf({
    "none": Section({}, "no disturbance"),
    "paper": Section({
        "amplitude": Float("A of [-A cos(w t), A sin(w t)]", unit="N m", default=2.0),
        "frequency": Float("w", unit="rad/s", default=2.0),
    }, "the paper's tau_d = [-2 cos 2t, 2 sin 2t] (two joints)"),
    "constant": Section({"values": Vector("torque per joint (or one for all)", unit="N m",
                                          scalar_ok=True)}, "constant torque"),
    "sinusoid": Section({
        "amplitudes": Vector("per joint", unit="N m", scalar_ok=True),
        "frequencies": Vector("per joint", unit="rad/s", scalar_ok=True),
        "phases": Vector("per joint", unit="rad", scalar_ok=True, default=0.0),
    }, "a sinusoid per joint"),
    "random": Section({
        "bound": Vector("bound per joint (or one)", unit="N m", scalar_ok=True, **NONNEG),
        "period": Float("knot spacing", unit="s", default=0.05, **POS),
        "seed": Int("seed", default=0, min=0),
    }, "seeded bounded random, piecewise linear"),
}, "joint torque disturbance tau_d(t)", default_variant="none", default={})

SENSING = Section({
    "noise_std": Float("Gaussian noise std per axis", unit="N", default=0.0, **NONNEG),
    "bias": Vector("constant bias (world axes, or one)", unit="N", scalar_ok=True, default=None),
    "cutoff_hz": Float("first-order low-pass cut-off; null: none", unit="Hz", default=None,
                       **POS),
    "seed": Int("seed of the noise", default=0, min=0),
}, "force sensor", default={})

SIMULATION = Section({
    "duration": Float("simulated time", unit="s", default=20.0, **POS),
    "dt": Float("integration step", unit="s", default=1e-3, **POS),
    "control_period": Float("controller period lambda, a whole multiple of dt", unit="s",
                            default=1e-3, **POS),
    "integrator": Str("rk4 or euler (semi-implicit)", default="rk4", choices=("rk4", "euler")),
    "joint_limits": Str("on leaving URDF joint limits: stop, warn or ignore", default="stop",
                        choices=("stop", "warn", "ignore")),
    "divergence_bound": Float("stop when |X - X_r| exceeds this", unit="m", default=1.0, **POS),
    "max_force": Float("stop when the contact force exceeds this; null: no limit", unit="N",
                       default=None, **POS),
    "max_depth": Float("stop when the penetration exceeds this (the contact model's valid "
                       "range); null: no limit", unit="m", default=None, **POS),
    "strict_limits": Bool("stop when a torque is clipped by the effort or rate limit "
                          "(false: clip and count)", default=False),
    "manipulability_warning": Float("warn once when the manipulability drops below this; "
                                    "null: never", unit="m^m", default=1e-3, **NONNEG),
}, "time and safety", default={})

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

SCENARIO = Section({
    "name": Str("a short name (used in tables and folder names)", default=None),
    "description": Str("free text", default=None),
    "robot": ROBOT,
    "nominal": NOMINAL,
    "environment": ENVIRONMENT,
    "desired": DESIRED,
    "generator": GENERATOR,
    "controller": CONTROLLER,
    "disturbance": DISTURBANCE,
    "sensing": SENSING,
    "simulation": SIMULATION,
    "initial": INITIAL,
    "outputs": OUTPUTS,
    "sweep": SWEEP,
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
    """

    config: dict
    source: str | None = None
    files: list[str] = field(default_factory=list)

    @classmethod
    def from_dict(cls, doc: dict, base_dir: str | os.PathLike | None = None,
                  source: str | None = None) -> Scenario:
        """Validate a document built in code. Relative ``robot.urdf`` paths use ``base_dir``."""
        doc = copy.deepcopy(doc)
        urdf = (doc.get("robot") or {}).get("urdf")
        if isinstance(urdf, str) and base_dir is not None and _looks_like_path(urdf) \
                and not os.path.isabs(urdf):
            doc["robot"]["urdf"] = str((Path(base_dir) / urdf).resolve())
        return cls(validate(doc, SCENARIO, source=source), source=source, files=[])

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


def _looks_like_path(s: str) -> bool:
    return "/" in s or os.sep in s or s.endswith(".urdf") or os.path.exists(s)


def load_scenario(path: str | os.PathLike) -> Scenario:
    """Load and validate a scenario file (with its ``extends:`` chain)."""
    path = str(path)
    doc, files = load_document(path, path_keys=("urdf",))
    cfg = validate(doc, SCENARIO, source=path)
    return Scenario(cfg, source=path, files=files)


# ---------------------------------------------------------------------------------- builder
def _duffing(cfg):
    from vicontrol.environment import Duffing

    paper = Duffing.from_paper(cfg["mass"], cfg["omega0"], cfg["beta0_sq_eps"])
    # a coefficient that is not given keeps its value from the paper's form (so a sweep over
    # a1 alone does not silently drop the cubic term)
    a1 = paper.a1 if cfg["a1"] is None else cfg["a1"]
    a2 = paper.a2 if cfg["a2"] is None else cfg["a2"]
    return Duffing(a1, a2)


def _contact_model(cfg):
    from vicontrol.environment import HuntCrossley, LinearSpringDamper

    kind = cfg["type"]
    if kind == "duffing":
        return _duffing(cfg)
    if kind == "linear":
        return LinearSpringDamper(cfg["stiffness"], cfg["damping"])
    return HuntCrossley(cfg["stiffness"], cfg["exponent"], cfg["damping"])


def build_robot(cfg: dict, source: str | None = None):
    """The plant from the ``robot`` section."""
    from vicontrol.robot.model import RobotModel

    with _at("robot", source):
        r = cfg
        kw = {"locked_joints": r["locked_joints"] or None}
        urdf = r["urdf"]
        if _looks_like_path(urdf):
            if r["task_frame"] is None:
                raise ConfigError("task_frame is required with a URDF file", "task_frame")
            return RobotModel.from_urdf(urdf, r["task_frame"], tuple(r["task_axes"]),
                                        r["gravity"], **kw)
        return RobotModel.from_example_robot_data(urdf, r["task_frame"], tuple(r["task_axes"]),
                                                  r["gravity"], **kw)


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
    """Everything of one run, from a validated document (its ``sweep`` section is ignored)."""
    from vicontrol.controllers import FBAVIC, FBIC, ImpedanceController, NullSpace, Singularity
    from vicontrol.disturbance import (
        ConstantDisturbance,
        NoDisturbance,
        PaperDisturbance,
        RandomBoundedDisturbance,
        SinusoidDisturbance,
    )
    from vicontrol.environment import Environment, Surface
    from vicontrol.fuzzy import AdaptiveLaw, FuzzySystem, GaussianMembership
    from vicontrol.generators import AVITG, PBAVITG, ConstantImpedanceGenerator, Impedance
    from vicontrol.sensing import ForceSensor
    from vicontrol.simulation import SimulationSettings, Simulator
    from vicontrol.trajectory import Constant, MinimumJerk, Sinusoid

    plant = build_robot(cfg["robot"], source)
    nominal = build_nominal(plant, cfg["nominal"], source)
    m = plant.n_task

    env = None
    env_cfg = cfg["environment"]
    if env_cfg is not None:
        with _at("environment.surface", source):
            surface = Surface(env_cfg["surface"]["point"], env_cfg["surface"]["normal"])
        with _at("environment.model", source):
            env = Environment(surface, _contact_model(env_cfg["model"]))

    mot = cfg["desired"]["motion"]
    with _at("desired.motion", source):
        for key in ("amplitude", "position"):
            if key in mot and len(mot[key]) != m:
                raise ConfigError(f"got {len(mot[key])} values, expected {m} (one per task axis "
                                  f"{', '.join(plant.task_axes)})", key)
        for key in ("omega", "phase", "offset"):
            if key in mot and np.size(mot[key]) not in (1, m):
                raise ConfigError(f"got {np.size(mot[key])} values, expected one or {m} (one per "
                                  f"task axis {', '.join(plant.task_axes)})", key)
        if mot["type"] == "sinusoid":
            traj = Sinusoid(mot["amplitude"], mot["omega"], mot["phase"], mot["offset"])
        elif mot["type"] == "constant":
            traj = Constant(mot["position"])
        else:
            for i, p in enumerate(mot["waypoints"]):
                if len(p) != m:
                    raise ConfigError(f"got {len(p)} values, expected {m}", f"waypoints[{i}]")
            traj = MinimumJerk(mot["waypoints"], mot["times"])

    sim_cfg = cfg["simulation"]
    with _at("simulation", source):
        settings = SimulationSettings(
            duration=sim_cfg["duration"], dt=sim_cfg["dt"],
            control_period=sim_cfg["control_period"], integrator=sim_cfg["integrator"],
            joint_limits=sim_cfg["joint_limits"], divergence_bound=sim_cfg["divergence_bound"],
            max_force=sim_cfg["max_force"], max_depth=sim_cfg["max_depth"],
            strict_limits=sim_cfg["strict_limits"],
            manipulability_warning=sim_cfg["manipulability_warning"])
    lam = settings.control_period

    gcfg = cfg["generator"]
    generator = None
    with _at("generator", source):
        if env is not None:
            d = -env.surface.normal[plant.rows]
            if np.linalg.norm(d) < 1e-9:
                raise ConfigError("the surface normal has no component along the task axes",
                                  "surface.normal")
            d = d / np.linalg.norm(d)
            x_e = float(d @ env.surface.point[plant.rows]) + gcfg["surface_error"]
        else:
            d = np.zeros(m)
            d[0] = 1.0
            x_e = math.inf  # never in contact
        free = Impedance(**gcfg["free"])
        kind = gcfg["type"]
        if kind == "constant":
            generator = ConstantImpedanceGenerator(d, x_e if math.isfinite(x_e) else 1e9, lam,
                                                   free, Impedance(**gcfg["contact"]))
        elif kind == "avitg":
            c = gcfg["contact"]
            generator = AVITG(d, x_e if math.isfinite(x_e) else 1e9, lam, free,
                              Impedance(c["m_d"], c["b_d"], 0.0), gcfg["sigma"],
                              gcfg["allow_unstable"])
        else:
            if gcfg["model"] is not None:
                gm = _duffing(gcfg["model"])
            elif env is not None and env.model.name == "duffing":
                gm = env.model
            else:
                raise ConfigError("pbavitg needs a Duffing model: set generator.model, or use a "
                                  "duffing environment", "model")
            if gcfg["model_scale"] != 1.0:
                from vicontrol.environment import Duffing

                gm = Duffing(gm.a1 * gcfg["model_scale"], gm.a2 * gcfg["model_scale"])
            generator = PBAVITG(d, x_e if math.isfinite(x_e) else 1e9, lam, gm, free,
                                Impedance(**gcfg["contact"]), gcfg["alpha"],
                                gcfg["allow_unstable"], gcfg["min_stiffness"])

    ccfg = cfg["controller"]
    with _at("controller", source):
        for key, n, what in (("effort_limit", (1, plant.nv), "joint"),
                             ("rate_limit", (1, plant.nv), "joint"),
                             ("null_space.posture", (plant.nv,), "joint")):
            val = ccfg
            for part in key.split("."):
                val = val[part]
            if val is not None and np.size(val) not in n:
                raise ConfigError(f"got {np.size(val)} values, expected "
                                  f"{' or '.join(map(str, n)).replace('1 or', 'one or')} "
                                  f"(one per {what}: {', '.join(plant.joint_names)})", key)
        ns = ccfg["null_space"]
        null_space = NullSpace(ns["stiffness"], ns["damping"],
                               None if ns["posture"] is None else tuple(ns["posture"]),
                               ns["limit_margin"], ns["limit_stiffness"])
        common = {"effort_limit": ccfg["effort_limit"], "rate_limit": ccfg["rate_limit"],
                  "null_space": null_space,
                  "singularity": Singularity(ccfg["singularity"]["threshold"],
                                             ccfg["singularity"]["max_damping"])}
        if ccfg["type"] in ("fbavic", "fbic"):
            f = ccfg["fls"]
            if f["centers"] is None and f["width"] is None:
                mf = GaussianMembership.paper()
            else:
                base = GaussianMembership.paper()
                centers = base.centers if f["centers"] is None else f["centers"]
                width = (math.pi / 24 if f["width"] is None else f["width"])
                mf = GaussianMembership(centers, width)
            fls = FuzzySystem([mf] * 3, rule_base=f["rule_base"])
            a = ccfg["adaptive"]
            cls = FBAVIC if ccfg["type"] == "fbavic" else FBIC
            controller = cls(
                nominal, k_s=ccfg["k_s"], lambda_free=ccfg["lambda_free"],
                lambda_contact=ccfg["lambda_contact"],
                lambda_contact_motion=ccfg["lambda_contact_motion"], w0=ccfg["w0"],
                robust=ccfg["robust"], robust_width=ccfg["robust_width"], fls=fls,
                adaptive=AdaptiveLaw(a["gamma"], a["eta"], a["theta_bound"]),
                model_feedforward=ccfg["model_feedforward"],
                force_feedforward=ccfg["force_feedforward"],
                contact_error=ccfg["contact_error"], **common)
        else:
            controller = ImpedanceController(
                nominal, stiffness=ccfg["stiffness"], damping=ccfg["damping"],
                damping_ratio=None if ccfg["damping"] is not None else ccfg["damping_ratio"],
                force_feedforward=ccfg["force_feedforward"], **common)

    dcfg = cfg["disturbance"]
    with _at("disturbance", source):
        kind = dcfg["type"]
        if kind == "none":
            dist = NoDisturbance()
        elif kind == "paper":
            dist = PaperDisturbance(dcfg["amplitude"], dcfg["frequency"])
        elif kind == "constant":
            dist = ConstantDisturbance(dcfg["values"])
        elif kind == "sinusoid":
            dist = SinusoidDisturbance(dcfg["amplitudes"], dcfg["frequencies"], dcfg["phases"])
        else:
            dist = RandomBoundedDisturbance(dcfg["bound"], dcfg["period"], dcfg["seed"])
        dist.torque(0.0, plant.nv)  # size check now, not mid-run

    scfg = cfg["sensing"]
    with _at("sensing", source):
        sensor = ForceSensor(scfg["noise_std"], scfg["bias"], scfg["cutoff_hz"], scfg["seed"])

    init = cfg["initial"]
    with _at("initial", source):
        for key, n in (("q", plant.nq), ("v", plant.nv)):
            if init[key] is not None and len(init[key]) != n:
                raise ConfigError(f"got {len(init[key])} values, expected {n} (one per joint: "
                                  f"{', '.join(plant.joint_names)})", key)
        if init["q"] is not None:
            lo, hi = plant.limits.lower, plant.limits.upper
            for j, qj in enumerate(init["q"]):
                if not lo[j] <= qj <= hi[j]:
                    raise ConfigError(f"got {qj:g}: joint {plant.joint_names[j]} is outside its "
                                      f"URDF limits; allowed: {lo[j]:g} <= q <= {hi[j]:g}",
                                      f"q[{j}]")
        try:
            sim = Simulator(plant, nominal, controller, traj, generator, env,
                            cfg["desired"]["force"], dist, sensor, settings,
                            q0=init["q"], v0=init["v"], meta=_meta(cfg, env))
        except ValueError as exc:
            if isinstance(exc, VicontrolError):
                raise
            raise ConfigError(str(exc), "q") from None
    return sim


def _meta(cfg, env):
    meta = {"scenario": cfg.get("name"), "robot_config": cfg["robot"],
            "generator": cfg["generator"]["type"], "controller": cfg["controller"]["type"],
            "environment_model": None if env is None else env.model.name}
    if env is not None:
        meta["surface"] = {"point": env.surface.point.tolist(),
                           "normal": env.surface.normal.tolist()}
    return meta
