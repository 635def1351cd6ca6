"""The simulation loop: energy, rest, sampling, contact statics, safe stops, records."""

import numpy as np
import pytest

from vicontrol.controllers import ControlOutput
from vicontrol.environment import Duffing, Environment, HuntCrossley, LinearSpringDamper, Surface
from vicontrol.exceptions import ParameterError
from vicontrol.simulation import SimulationResult, SimulationSettings, Simulator
from vicontrol.trajectory import Constant

WALL = Surface([1.0, 0.0, 0.0], [-1.0, 0.0, 0.0])


class FnController:
    """A test controller: tau = fn(t, state, F, f)."""

    def __init__(self, fn):
        self.fn = fn
        self.calls = []

    def reset(self):
        self.calls = []

    def __call__(self, t, state, ref, F, f, period):
        self.calls.append(t)
        tau = np.asarray(self.fn(t, state, ref, F, f), float)
        return ControlOutput(tau=tau, tau_cmd=tau, saturated=np.zeros(tau.shape, bool))


def gravity_comp(robot):
    return lambda t, s, ref, F, f: robot.gravity_vector(s.q)


def test_gravity_compensation_keeps_rest(paper_true):
    q0 = np.array([0.4, 0.9])
    X = paper_true.task_position(q0)
    ctrl = FnController(gravity_comp(paper_true))
    sim = Simulator(paper_true, paper_true, ctrl, Constant(X), q0=q0, v0=np.zeros(2),
                    settings=SimulationSettings(duration=2.0))
    r = sim.run()
    assert r.ok
    assert np.max(np.abs(r["q"] - q0)) < 1e-10
    assert np.max(np.abs(r["v"])) < 1e-10


@pytest.mark.parametrize("integrator", ["rk4", "euler"])
def test_free_swing_energy(paper_true, integrator):
    """Without torque the arm swings; total energy drift shrinks with the step at its order."""
    q0, v0 = np.array([0.3, 0.5]), np.zeros(2)
    drifts = []
    for dt in (2e-3, 1e-3):
        ctrl = FnController(lambda t, s, ref, F, f: np.zeros(2))
        sim = Simulator(paper_true, paper_true, ctrl, Constant(paper_true.task_position(q0)),
                        q0=q0, v0=v0, settings=SimulationSettings(
                            duration=2.0, dt=dt, control_period=dt, integrator=integrator,
                            divergence_bound=10.0))
        r = sim.run()
        E = np.array([paper_true.kinetic_energy(q, v) + paper_true.potential_energy(q)
                      for q, v in zip(r["q"], r["v"], strict=True)])
        drifts.append(np.max(np.abs(E - E[0])))
    order = np.log2(drifts[0] / drifts[1])
    if integrator == "rk4":
        assert drifts[1] < 1e-5
        assert order > 3.5
    else:
        assert order > 0.8
    test_free_swing_energy.drifts = getattr(test_free_swing_energy, "drifts", {})
    test_free_swing_energy.drifts[integrator] = drifts[1]


def test_rk4_better_than_euler(paper_true):
    q0 = np.array([0.3, 0.5])
    res = {}
    for integ in ("rk4", "euler"):
        ctrl = FnController(lambda t, s, ref, F, f: np.zeros(2))
        r = Simulator(paper_true, paper_true, ctrl, Constant(paper_true.task_position(q0)),
                      q0=q0, v0=np.zeros(2), settings=SimulationSettings(
                          duration=2.0, integrator=integ, divergence_bound=10.0)).run()
        E = [paper_true.kinetic_energy(q, v) + paper_true.potential_energy(q)
             for q, v in zip(r["q"], r["v"], strict=True)]
        res[integ] = np.max(np.abs(np.array(E) - E[0]))
    assert res["rk4"] < 1e-3 * res["euler"]


@pytest.mark.parametrize("model", [LinearSpringDamper(500.0, 5.0), Duffing.from_paper(2.0),
                                   HuntCrossley(2e4, 1.5, 50.0)], ids=lambda m: m.name)
def test_static_push_settles_at_model_force(paper_true, model):
    """Gravity compensation plus a constant task force of 10 N into the wall and joint damping:
    the arm settles where the model's force balances the push."""
    env = Environment(WALL, model)
    push = np.array([10.0, 0.0])
    q0 = paper_true.inverse_kinematics(np.array([0.98, 0.8]), np.array([0.2, 1.2]))

    def fn(t, s, ref, F, f):
        return paper_true.gravity_vector(s.q) + s.J.T @ push - 5.0 * s.v

    r = Simulator(paper_true, paper_true, FnController(fn), Constant([0.98, 0.8]),
                  environment=env, q0=q0, v0=np.zeros(2),
                  settings=SimulationSettings(duration=6.0)).run()
    assert r.ok
    assert r["force_normal"][-1] == pytest.approx(10.0, rel=1e-4)
    if isinstance(model, Duffing):
        assert r["depth"][-1] == pytest.approx(model.depth_for_force(10.0), rel=1e-4)
    elif isinstance(model, LinearSpringDamper):
        assert r["depth"][-1] == pytest.approx(10.0 / 500.0, rel=1e-4)
    else:
        assert r["depth"][-1] == pytest.approx((10.0 / 2e4) ** (1 / 1.5), rel=1e-4)
    # measured force in task coordinates points into the wall (+x)
    assert r["force_task"][-1, 0] == pytest.approx(10.0, rel=1e-4)


def test_torque_held_between_controller_steps(paper_true):
    q0 = np.array([0.4, 0.9])
    ctrl = FnController(lambda t, s, ref, F, f: paper_true.gravity_vector(s.q) + np.sin(7 * t))
    sim = Simulator(paper_true, paper_true, ctrl, Constant(paper_true.task_position(q0)),
                    q0=q0, v0=np.zeros(2),
                    settings=SimulationSettings(duration=0.1, dt=1e-4, control_period=1e-3))
    seen = []
    orig = sim.true_plant.acceleration

    def spy(q, v, tau):
        seen.append(tau.copy())
        return orig(q, v, tau)

    sim.true_plant.acceleration = spy
    r = sim.run()
    assert len(ctrl.calls) == r.n_samples == 101
    np.testing.assert_allclose(np.diff(ctrl.calls), 1e-3, atol=1e-12)
    seen = np.array(seen)
    per_step = 10 * 4  # 10 integration steps, 4 RK4 stages each
    assert seen.shape[0] == 100 * per_step
    blocks = seen.reshape(100, per_step, 2)
    assert np.all(blocks == blocks[:, :1, :])  # constant inside each controller period
    assert np.all(np.any(blocks[1:, 0] != blocks[:-1, 0], axis=1))  # and changes between


def test_nan_torque_stops_and_keeps_record(paper_true, tmp_path):
    q0 = np.array([0.4, 0.9])

    def fn(t, s, ref, F, f):
        g = paper_true.gravity_vector(s.q)
        return g if t < 0.5 - 1e-12 else np.array([g[0], np.nan])

    r = Simulator(paper_true, paper_true, FnController(fn), Constant(paper_true.task_position(q0)),
                  q0=q0, v0=np.zeros(2), settings=SimulationSettings(duration=2.0)).run()
    assert r.status == "stopped" and r.stop_reason == "non_finite_torque"
    assert "step 500" in r.stop_message and "joint 1 (joint2)" in r.stop_message
    assert r.n_samples == 500 and r.t[-1] == pytest.approx(0.499)
    r.save(tmp_path / "run")
    back = SimulationResult.load(tmp_path / "run")
    assert back.status == "stopped" and back.n_samples == 500
    np.testing.assert_array_equal(back["q"], r["q"])
    assert (tmp_path / "run" / "signals.csv").read_text().count("\n") == 501


def test_a_custom_controller_may_report_one_saturation_flag_and_no_desired_force(paper_true):
    """A user's controller that returns one flag for all joints (a bool) runs, its flag
    recorded for every joint; a run without a generator never reads ``force_desired``, so
    ``None`` there is not an error."""
    q0 = np.array([0.4, 0.9])

    class OneFlag(FnController):
        def __call__(self, t, state, ref, F, f, period):
            out = super().__call__(t, state, ref, F, f, period)
            return ControlOutput(tau=out.tau, tau_cmd=out.tau_cmd, saturated=t >= 0.1)

    sim = Simulator(paper_true, paper_true, OneFlag(gravity_comp(paper_true)),
                    Constant(paper_true.task_position(q0)), q0=q0, v0=np.zeros(2),
                    settings=SimulationSettings(duration=0.2), force_desired=None)
    r = sim.run()
    assert r.status in ("completed", "completed_degraded"), r.stop_message
    assert r["saturated"].shape == (r.n_samples, 2)
    assert not r["saturated"][:100].any() and r["saturated"][100:].all()


def test_exception_in_loop_keeps_record(paper_true):
    q0 = np.array([0.4, 0.9])

    def fn(t, s, ref, F, f):
        if t > 0.2:
            raise RuntimeError("boom")
        return paper_true.gravity_vector(s.q)

    r = Simulator(paper_true, paper_true, FnController(fn), Constant(paper_true.task_position(q0)),
                  q0=q0, v0=np.zeros(2), settings=SimulationSettings(duration=1.0)).run()
    assert r.status == "error" and "boom" in r.stop_message
    assert r.n_samples == 201


def test_joint_limit_policy(paper_true):
    q0 = np.array([6.1, 0.1])  # near the +6.2832 limit of joint 1, driven towards it
    ctrl = FnController(lambda t, s, ref, F, f: np.array([200.0, 0.0]))
    for policy, status in (("stop", "stopped"), ("warn", "completed")):
        r = Simulator(paper_true, paper_true, ctrl, Constant(paper_true.task_position(q0)),
                      q0=q0, v0=np.zeros(2), settings=SimulationSettings(
                          duration=0.5, joint_limits=policy, divergence_bound=100.0,
                          velocity_breaches_tolerated=1000)).run()  # the joint limit alone
        assert r.status == status
        if policy == "stop":
            assert r.stop_reason == "joint_limit" and "joint1" in r.stop_message
        else:
            assert any("joint1" in w for w in r.warnings)


@pytest.mark.parametrize("kw, match", [
    ({"dt": 0.0}, "dt = 0.0 is invalid"),
    ({"dt": -1e-3}, "dt"),
    ({"dt": 3e-4, "control_period": 1e-3}, "whole multiple of dt"),
    ({"integrator": "rk45"}, "'rk4' or 'euler'"),
    ({"duration": float("nan")}, "duration"),
])
def test_bad_settings(kw, match):
    with pytest.raises(ParameterError, match=match):
        SimulationSettings(**kw)


def test_pd_in_contact_each_environment_saved(paper_true, tmp_path):
    """A simple task-space PD pushes into each environment; records save and reload."""
    target = np.array([1.03, 0.8])
    q0 = paper_true.inverse_kinematics(np.array([0.95, 0.8]), np.array([0.2, 1.2]))
    for model in (LinearSpringDamper(300.0), Duffing.from_paper(2.0), HuntCrossley(5e3, 1.5)):
        def fn(t, s, ref, F, f):
            F_cmd = 400.0 * (target - s.X) - 40.0 * s.Xdot
            return paper_true.gravity_vector(s.q) + s.J.T @ F_cmd

        r = Simulator(paper_true, paper_true, FnController(fn), Constant(target),
                      environment=Environment(WALL, model), q0=q0, v0=np.zeros(2),
                      settings=SimulationSettings(duration=3.0)).run()
        assert r.ok and r["in_contact"][-1]
        # static balance: 400 (1.03 - x) = f(x - 1)
        x = r["X"][-1, 0]
        assert 400.0 * (1.03 - x) == pytest.approx(r["force_normal"][-1], rel=1e-3)
        r.save(tmp_path / model.name)
        back = SimulationResult.load(tmp_path / model.name)
        assert back.metrics["n_samples"] == r.n_samples
        np.testing.assert_allclose(back["force_normal"], r["force_normal"])
