"""vicontrol: task-space force and variable-impedance control of arms in soft, uncertain contact."""

from vicontrol.exceptions import (
    ConfigError,
    FrameNotFound,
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

__version__ = "0.1.0"

__all__ = [
    "ConfigError",
    "FrameNotFound",
    "LinkPerturbation",
    "ParameterError",
    "RobotLoadError",
    "RobotModel",
    "StabilityError",
    "VicontrolError",
    "paper_robot",
    "perturb_inertials",
    "random_perturbation",
]
