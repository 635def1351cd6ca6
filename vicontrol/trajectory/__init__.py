"""Desired task-space motion ``X_d(t)`` with its first two derivatives."""

from vicontrol.trajectory.orientation import (
    ORIENTATIONS,
    FixedOrientation,
    NormalOrientation,
    OrientationTarget,
    SlerpOrientation,
)
from vicontrol.trajectory.orientation import SCHEMA as ORIENTATION_SCHEMA
from vicontrol.trajectory.paths import (
    SCHEMA,
    TRAJECTORIES,
    Circle,
    Constant,
    MinimumJerk,
    Sinusoid,
    Trajectory,
    paper_sinusoid,
)
from vicontrol.trajectory.task import TaskTrajectory, world_position

__all__ = [
    "ORIENTATIONS",
    "ORIENTATION_SCHEMA",
    "SCHEMA",
    "FixedOrientation",
    "NormalOrientation",
    "OrientationTarget",
    "SlerpOrientation",
    "TaskTrajectory",
    "TRAJECTORIES",
    "Circle",
    "Constant",
    "MinimumJerk",
    "Sinusoid",
    "Trajectory",
    "paper_sinusoid",
    "world_position",
]
