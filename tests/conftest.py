"""Shared fixtures: the paper's arm (true and nominal), example-robot-data arms and the
full-length scenario runs, each built or simulated once per session.

A test that only reads a run takes it from here (``example2_fbavic_result``,
``example2_fbic_result``, ``full_run(path)``); a test that needs its own run (a CLI process, an
injected fault, an override) simulates it itself, as short as its property allows. Tests that
use a full-length run are marked ``slow`` (registered in pyproject.toml; CI runs them).
"""

import signal
from functools import cache

import numpy as np
import pytest

import vicontrol as vc

from .helpers import EXAMPLE2_FBAVIC, EXAMPLE2_FBIC


@cache
def _erd(name, frame):
    return vc.RobotModel.from_example_robot_data(name, frame)


@cache
def _full_run(path):
    """``vc.simulate(path)`` at the scenario's own duration, once per session and path."""
    return vc.simulate(path)


@pytest.fixture(autouse=True, scope="session")
def _sighup_at_its_default():
    """The tests send SIGHUP to the processes they start and check what vicontrol does with
    it. Under ``nohup`` SIGHUP is ignored, children inherit that, and vicontrol rightly leaves
    an ignored SIGHUP ignored, so those tests would fail on the shell's choice: the processes
    the tests start begin with SIGHUP at its default."""
    if hasattr(signal, "SIGHUP") and signal.getsignal(signal.SIGHUP) == signal.SIG_IGN:
        signal.signal(signal.SIGHUP, signal.SIG_DFL)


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


@pytest.fixture(scope="session")
def full_run():
    """``full_run(path)``: the shared full-length run of a scenario file (read it, do not
    modify it)."""
    return _full_run


@pytest.fixture(scope="session")
def example2_fbavic_result():
    """The paper's Example 2 with FBAVIC (paper parameters, uncertainty, disturbance), 20 s."""
    return _full_run(EXAMPLE2_FBAVIC)


@pytest.fixture(scope="session")
def example2_fbic_result():
    """The paper's Example 2 with FBIC (the constant-impedance baseline), 20 s."""
    return _full_run(EXAMPLE2_FBIC)


def random_states(robot, n, seed, vel_scale=2.0):
    """Seeded random (q, v) inside the joint limits (finite ones) of ``robot``."""
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(robot.limits.lower), robot.limits.lower, -np.pi)
    hi = np.where(np.isfinite(robot.limits.upper), robot.limits.upper, np.pi)
    for _ in range(n):
        yield rng.uniform(lo, hi), rng.normal(0.0, vel_scale, robot.nv)
