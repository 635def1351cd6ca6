"""Shared fixtures: the paper's arm (true and nominal) and example-robot-data arms, cached."""

from functools import cache

import numpy as np
import pytest

import vicontrol as vc


@cache
def _erd(name, frame):
    return vc.RobotModel.from_example_robot_data(name, frame)


@pytest.fixture(scope="session")
def paper_true():
    return vc.paper_robot()


@pytest.fixture(scope="session")
def paper_nominal():
    return vc.paper_robot(nominal=True)


@pytest.fixture(scope="session")
def panda():
    return _erd("panda", "panda_hand_tcp")


@pytest.fixture(scope="session")
def ur5():
    return _erd("ur5", "tool0")


def random_states(robot, n, seed, vel_scale=2.0):
    """Seeded random (q, v) inside the joint limits (finite ones) of ``robot``."""
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(robot.limits.lower), robot.limits.lower, -np.pi)
    hi = np.where(np.isfinite(robot.limits.upper), robot.limits.upper, np.pi)
    for _ in range(n):
        yield rng.uniform(lo, hi), rng.normal(0.0, vel_scale, robot.nv)
