"""Robot models (Pinocchio), task-space dynamics and inertial uncertainty."""

from vicontrol.robot.model import (
    JointLimits,
    RobotModel,
    RobotState,
    TaskDynamics,
    example_robot_names,
)
from vicontrol.robot.paper import paper_robot
from vicontrol.robot.uncertainty import (
    LinkPerturbation,
    link_inertials,
    perturb_inertials,
    random_perturbation,
)

__all__ = [
    "JointLimits",
    "LinkPerturbation",
    "RobotModel",
    "RobotState",
    "TaskDynamics",
    "example_robot_names",
    "link_inertials",
    "paper_robot",
    "perturb_inertials",
    "random_perturbation",
]
