"""Desired task-space motion ``X_d(t)`` with its first two derivatives."""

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

__all__ = [
    "SCHEMA",
    "TRAJECTORIES",
    "Circle",
    "Constant",
    "MinimumJerk",
    "Sinusoid",
    "Trajectory",
    "paper_sinusoid",
]
