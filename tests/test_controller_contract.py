"""The contract of every registered task law (``vicontrol.controllers.CONTROLLERS``), through
the task-space controller, on the paper's arm (square) and the Panda (redundant):

- a finite torque and finite recorded values on seeded random states and references;
- the applied torque within the effort limit, ``saturated`` exactly where it was clipped;
- at equilibrium (reference = state, zero velocity, no contact) the wrench is the nominal
  ``G_x`` and the torque ``J^T G_x + N^T G_0`` (the nominal gravity), to 1e-9.
"""

from functools import cache

import numpy as np
import pytest

import vicontrol as vc
from vicontrol.controllers import CONTROLLERS, EffortLimit, TaskSpaceController
from vicontrol.generators.base import Reference

from .conftest import random_states

#: configs/arms/panda/base.yaml: the 7 arm joints, the fingers locked, the TCP on x, y, z.
PANDA_LOCKED = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}


@cache
def _arm(name):
    if name == "paper":
        return vc.paper_robot(nominal=True)
    return vc.RobotModel.load("panda", "panda_hand_tcp", ("x", "y", "z"),
                              locked_joints=PANDA_LOCKED)


LAWS = sorted(CONTROLLERS)
ARMS = ["paper", "panda"]
PERIOD = 1e-3


def _controller(law_name, arm, effort_scale=1.0, **kwargs):
    """The law with its defaults, through the task-space controller (default posture unless
    ``kwargs`` say otherwise, the URDF's effort limits times ``effort_scale``)."""
    model = _arm(arm)
    limit = EffortLimit.from_model(model, effort_scale * model.limits.effort)
    return TaskSpaceController(CONTROLLERS[law_name](model), limits=[limit], **kwargs)


def _random_calls(model, n, seed):
    """Seeded states, references and measured forces, half of them in contact."""
    rng = np.random.default_rng(seed)
    m = model.n_task
    for k, (q, v) in enumerate(random_states(model, n, seed)):
        state = model.compute(q, v)
        d = rng.normal(size=m)
        reference = Reference(X=state.X + rng.normal(0.0, 0.05, m),
                              Xdot=rng.normal(0.0, 0.5, m), Xddot=rng.normal(0.0, 2.0, m),
                              in_contact=bool(k % 2), f_d=float(rng.uniform(0.0, 50.0)),
                              force_direction=d / np.linalg.norm(d))
        force = rng.normal(0.0, 20.0, m) if k % 2 else np.zeros(m)
        yield k * PERIOD, state, reference, force, float(force @ reference.force_direction)


@pytest.mark.parametrize("arm", ARMS)
@pytest.mark.parametrize("law_name", LAWS)
def test_finite_output_on_random_states(law_name, arm):
    controller = _controller(law_name, arm)
    controller.reset()
    for call in _random_calls(controller.model, 40, seed=11):
        out = controller(*call, PERIOD)
        assert np.all(np.isfinite(out.tau_cmd)) and np.all(np.isfinite(out.tau))
        for key, value in out.info.items():
            assert np.all(np.isfinite(value)), key
        assert set(controller.info_keys) <= set(out.info)


@pytest.mark.parametrize("arm", ARMS)
@pytest.mark.parametrize("law_name", LAWS)
def test_applied_torque_within_the_limit_and_saturated_exactly_where_clipped(law_name, arm):
    """A limit of a tenth of the URDF's, so that some joints clip and others do not."""
    controller = _controller(law_name, arm, effort_scale=0.1)
    limit = controller.limits[0].limit
    controller.reset()
    clipped = 0
    for call in _random_calls(controller.model, 40, seed=12):
        out = controller(*call, PERIOD)
        assert np.all(np.abs(out.tau) <= limit)
        np.testing.assert_array_equal(out.saturated, np.abs(out.tau_cmd) > limit)
        np.testing.assert_array_equal(out.tau, np.clip(out.tau_cmd, -limit, limit))
        clipped += int(out.saturated.sum())
    assert 0 < clipped < 40 * controller.model.nv


@pytest.mark.parametrize("arm", ARMS)
@pytest.mark.parametrize("law_name", LAWS)
def test_equilibrium_wrench_is_the_nominal_gravity(law_name, arm):
    """Reference = state, zero velocity, no contact: ``F = G_x`` (exactly for the impedance
    law; for FBAVIC with Theta = 0 and the robust term 0 at s = 0), and the torque is
    ``J^T G_x + N^T G_0`` (the null-space gravity, without a posture task), which is the
    nominal ``G_0``."""
    model = _arm(arm)
    controller = _controller(law_name, arm, posture=None)
    rng = np.random.default_rng(13)
    m = model.n_task
    for q, _ in random_states(model, 10, seed=13):
        state = model.compute(q, np.zeros(model.nv))
        sing = controller.singularity
        td = model.task_dynamics(state, sing.threshold, sing.max_damping)
        d = rng.normal(size=m)
        reference = Reference(X=state.X.copy(), Xdot=np.zeros(m), Xddot=np.zeros(m),
                              in_contact=False, f_d=0.0, force_direction=d / np.linalg.norm(d))
        wrench, _ = controller.law.task_wrench(0.0, state, td, reference, np.zeros(m), 0.0,
                                               PERIOD)
        np.testing.assert_allclose(wrench, td.G_x, rtol=0.0, atol=1e-9)
        expected = state.J.T @ td.G_x
        if model.nv > m:
            expected = expected + state.G - state.J.T @ (td.J_bar.T @ state.G)
        controller.reset()
        out = controller(0.0, state, reference, np.zeros(m), 0.0, PERIOD)
        np.testing.assert_allclose(out.tau_cmd, expected, rtol=0.0, atol=1e-9)
        np.testing.assert_allclose(out.tau_cmd, state.G, rtol=0.0, atol=1e-9)
