"""vicontrol: task-space force and variable-impedance control of arms in soft, uncertain contact."""

from vicontrol.config.scenario import Scenario, load_scenario
from vicontrol.exceptions import (
    ConfigError,
    FrameNotFound,
    InverseKinematicsError,
    ParameterError,
    RobotLoadError,
    StabilityError,
    VicontrolError,
)
from vicontrol.robot import (
    LinkPerturbation,
    RobotModel,
    paper_robot,
    perturb_inertials,
    random_perturbation,
)
from vicontrol.runner import simulate, write_run
from vicontrol.simulation import SimulationResult, SimulationSettings, Simulator

__version__ = "0.1.0"

__all__ = [
    "ConfigError",
    "FrameNotFound",
    "InverseKinematicsError",
    "LinkPerturbation",
    "ParameterError",
    "RobotLoadError",
    "RobotModel",
    "Scenario",
    "SimulationResult",
    "SimulationSettings",
    "Simulator",
    "StabilityError",
    "VicontrolError",
    "load_scenario",
    "paper_robot",
    "perturb_inertials",
    "random_perturbation",
    "simulate",
    "write_run",
]
