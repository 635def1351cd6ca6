"""Reliability (issue 9): bad input, faults and limits, case by case; docs/reliability.md lists
every case and the test that checks it.

Notation of the issue: **E** an error at load time naming the file, key path, value and what is
allowed (exit code 2 from the CLI, one line, no traceback); **S** a safe stop of the run with a
status and reason in the record; **L** the record and log written and complete up to the fault
step. One parametrised table per kind: ``E_CASES`` (scenario files through ``vicontrol
validate``), ``URDF_CASES`` (bad joints), ``CLAMP_CASES`` (effort and rate limits), ``S_CASES``
(safe stops), ``L_CASES`` (exceptions in the loop), ``OUTPUT_CASES`` (run folders) and
``VIEWER_CASES`` (Meshcat), then a hypothesis property test on random scenario documents.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import re
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import vicontrol as vc
from vicontrol.cli import main
from vicontrol.config.loader import load_document
from vicontrol.config.scenario import SCENARIO
from vicontrol.config.schema import ListOf, Mapping, OneOf, Section
from vicontrol.controllers import (
    ControlOutput,
    EffortLimit,
    ImpedanceController,
    RateLimit,
    TaskLaw,
    TaskSpaceController,
)
from vicontrol.environment import Environment, LinearSpringDamper, Surface
from vicontrol.exceptions import FrameNotFound, RobotLoadError
from vicontrol.generators.base import Reference
from vicontrol.simulation import SimulationResult, SimulationSettings, Simulator
from vicontrol.trajectory import Constant, MinimumJerk

from .helpers import (
    PAPER,
    ROOT,
    cli_in_process,
    held_port,
    meshcat_default_ports,
    one_line_error,
    scenario_text,
)

TWO_LINK = ROOT / "robots" / "two_link_paper.urdf"
FIXTURES = ROOT / "tests" / "fixtures"
EX2 = PAPER / "example2_fbavic.yaml"
EX1_AVITG = PAPER / "example1_avitg.yaml"
PANDA_FINGERS = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
LIMIT_TAG = '<limit lower="-6.2832" upper="6.2832" effort="200" velocity="20"/>'
AXIS_TAG = '<axis xyz="0 0 1"/>'
#: A signalling NaN (quiet bit clear): numpy keeps its bits when it is stored in an array.
SNAN = float(np.array([0x7FF4000000000000], dtype=np.uint64).view(np.float64)[0])


# ----------------------------------------------------------------------------- helpers
def _scenario(folder: Path, override: dict | None = None, base: Path = EX2,
              duration: float = 0.5, name: str = "case.yaml") -> Path:
    """A scenario file in ``folder`` that extends ``base`` with ``override``."""
    doc = {"extends": str(base), "simulation": {"duration": duration}}
    for k, v in (override or {}).items():
        doc[k] = {**doc[k], **v} if isinstance(v, dict) and isinstance(doc.get(k), dict) else v
    path = folder / name
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path


def _urdf(folder: Path, old: str, new: str, name: str = "arm.urdf") -> Path:
    """The two-link URDF with its first ``old`` replaced by ``new``."""
    text = TWO_LINK.read_text(encoding="utf-8")
    assert old in text
    path = folder / name
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


def _with_urdf(folder: Path, old: str, new: str) -> Path:
    return _scenario(folder, {"robot": {"urdf": str(_urdf(folder, old, new))}})





def _numbers(text: str) -> list[float]:
    return [float(x) for x in re.findall(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?", text)]


def _has_number(text: str, value: float, rel: float = 1e-3) -> bool:
    return any(math.isclose(x, value, rel_tol=rel, abs_tol=1e-12) for x in _numbers(text))


# =============================================================== E: errors at load time
#: (case, id, make(folder) -> scenario path, key path in the message, words in the message)
E_CASES = [
    # 1. unknown or misspelled keys, with the closest allowed key
    (1, "top-level typo", lambda d: _scenario(d, {"controler": {"k_s": 1.0}}),
     "controler", ["did you mean 'controller'", "allowed keys"]),
    (1, "simulation typo", lambda d: _scenario(d, {"simulation": {"max_forse": 10.0}}),
     "simulation.max_forse", ["did you mean 'max_force'"]),
    (1, "variant typo", lambda d: _scenario(d, {"environment": {"model": {"omega": 0.2}}}),
     "environment.model.omega", ["did you mean 'omega0'", "for type 'duffing'"]),
    (1, "key with a line break", lambda d: scenario_text(d, 'extends: BASE\n"con\\ntroller": 1\n'),
     "con\\ntroller", ["unknown key 'con\\ntroller'", "did you mean 'controller'"]),
    # 2. a key repeated in a mapping (PyYAML keeps the last one silently)
    (2, "duplicate key", lambda d: scenario_text(d, "extends: BASE\ndesired:\n  force: 10.0\n"
                                           "  force: 20.0\n"),
     "", ["duplicate key 'force'", "line 4", "first at line 3"]),
    # 3. what PyYAML reads surprisingly: 1e3 (a string in YAML 1.1), .nan, .inf, off, yes
    (3, "1e3 is a string", lambda d: scenario_text(d, "extends: BASE\ngenerator:\n  contact:\n"
                                             "    k_d: 1e3\n"),
     "generator.contact.k_d", ["'1e3'", "YAML 1.1", "1.0e+3"]),
    (3, ".nan in a vector", lambda d: scenario_text(d, "extends: BASE\ncontroller:\n"
                                              "  k_s: [500.0, .nan]\n"),
     "controller.k_s[1]", ["nan", "finite"]),
    (3, ".inf", lambda d: scenario_text(d, "extends: BASE\nsimulation:\n  duration: .inf\n"),
     "simulation.duration", ["inf", "finite"]),
    (3, "off is a boolean", lambda d: scenario_text(d, "extends: BASE\ndesired:\n  force: off\n"),
     "desired.force", ["boolean false", "yes/no/on/off"]),
    (3, "yes for a string", lambda d: scenario_text(d, "extends: BASE\nsimulation:\n"
                                              "  integrator: yes\n"),
     "simulation.integrator", ["boolean true", "quote it"]),
    # 4. negative stiffness or damping, arrays of the wrong length (naming the index)
    (4, "negative stiffness",
     lambda d: _scenario(d, {"environment": {"model": {"type": "linear", "stiffness": -5.0}}}),
     "environment.model.stiffness", ["-5", "x > 0"]),
    (4, "negative damping",
     lambda d: _scenario(d, {"environment": {"model": {"type": "linear", "stiffness": 5.0,
                                                       "damping": -1.0}}}),
     "environment.model.damping", ["-1", "x >= 0"]),
    (4, "negative target damping", lambda d: _scenario(d, {"generator": {"contact": {
        "b_d": -1.0}}}), "generator.contact.b_d", ["-1", "x >= 0"]),
    (4, "negative item", lambda d: _scenario(d, {"controller": {"w0": [2.0, -1.0]}}),
     "controller.w0[1]", ["-1", "x >= 0"]),
    (4, "phase of 3 axes", lambda d: _scenario(d, {"desired": {"motion": {
        "phase": [0.0, 0.1, 0.2]}}}), "desired.motion.phase", ["3 values", "one or 2", "x, y"]),
    (4, "effort_limit of 3 joints",
     lambda d: _scenario(d, {"controller": {"effort_limit": [10.0, 10.0, 10.0]}}),
     "controller.effort_limit", ["3 values", "one or 2", "joint1, joint2"]),
    (4, "range of 1", lambda d: _scenario(d, {"nominal": {"random": {"mass_scale": [0.8]}}}),
     "nominal.random.mass_scale", ["2"]),
    # 5. the Routh bound of Eq. (27): value, bound and the parameters it came from
    (5, "AVITG sigma", lambda d: _scenario(d, {"generator": {"sigma": 0.01}}, base=EX1_AVITG),
     "generator.sigma", ["0.01", "0.000999", "lambda = 0.001", "m_d = 1", "b_d = 1",
                         "allow_unstable"]),
    (5, "PBAVITG alpha, other b_d",
     lambda d: _scenario(d, {"generator": {"contact": {"b_d": 40.0}, "alpha": 0.05}}),
     "generator.alpha", ["0.05", "0.0384", "b_d = 40", "m_d = 1"]),
    # 6. missing and malformed URDF: the real cause, not Pinocchio's generic message
    (6, "URDF is a folder", lambda d: _scenario(d, {"robot": {"urdf": str(d) + "/"}}),
     "robot.urdf", ["not a file", "allowed: a URDF file"]),
    (6, "URDF missing", lambda d: _scenario(d, {"robot": {"urdf": "nothere.urdf"}}),
     "robot.urdf", ["got '", "nothere.urdf", "not found", "allowed: a URDF file"]),
    (6, "unknown robot name", lambda d: _scenario(d, {"robot": {"urdf": "pandaa"}}),
     "robot.urdf", ["got 'pandaa'", "did you mean 'panda'", "example-robot-data name"]),
    (6, "malformed XML", lambda d: _with_urdf(d, "<robot name=", "<robot <name="),
     "robot", ["malformed URDF", "XML error at line 15"]),
    (6, "urdfdom error", lambda d: _with_urdf(d, '<parent link="base"/>',
                                              '<parent link="nobase"/>'),
     "robot", ["parent link [nobase] of joint [joint1] not found"]),
    # 8. names that are not in the model, with the valid ones
    (8, "locked joint", lambda d: _scenario(d, {"robot": {"locked_joints": {"jointX": 0.0}}}),
     "robot.locked_joints.jointX", ["'jointX'", "did you mean", "joint1, joint2"]),
    (8, "nominal link", lambda d: _scenario(d, {"nominal": {"links": {"lnk2": {"mass": 1.0}}}}),
     "nominal.links.lnk2", ["'lnk2'", "did you mean 'link2'", "base, link1, link2, ee"]),
    (8, "task frame", lambda d: _scenario(d, {"robot": {"task_frame": "e"}}),
     "robot.task_frame", ["task frame 'e'", "did you mean 'ee'"]),
    # 9. bad URDF limits, naming the joint (the full table is URDF_CASES)
    (9, "lower > upper", lambda d: _with_urdf(
        d, LIMIT_TAG, '<limit lower="1" upper="-1" effort="200" velocity="20"/>'),
     "robot", ["joint 'joint1'", "lower = 1 > upper = -1"]),
    # 13. the initial state, before the run starts
    (13, "q outside limits", lambda d: _scenario(d, {"initial": {"q": [10.0, 0.2]}}),
     "initial.q[0]", ["10", "joint1", "-6.2832 <= q <= 6.2832"]),
    (13, "q of 3 joints", lambda d: _scenario(d, {"initial": {"q": [0.1, 0.2, 0.3]}}),
     "initial.q", ["3 values", "expected 2", "joint1, joint2"]),
    (13, "v of 1 joint", lambda d: _scenario(d, {"initial": {"v": [0.0]}}),
     "initial.v", ["1 values", "expected 2"]),
]


@pytest.mark.parametrize("case, name, make, key, words", E_CASES,
                         ids=[f"{c[0]}-{c[1]}" for c in E_CASES])
def test_bad_input_is_one_line_exit_2(tmp_path, capfd, case, name, make, key, words):
    path = make(tmp_path)
    code, out, err = cli_in_process(capfd, "validate", path)
    assert code == 2, (out, err)
    line = one_line_error(err)  # also: nothing urdfdom printed leaked to stderr
    assert str(path) in line, line
    if key:
        assert f": {key}: " in line, line
    for w in words:
        assert w in line, line


def test_unstable_gain_allowed_explicitly_validates_with_a_warning(tmp_path, capfd):
    """5: ``allow_unstable: true`` accepts a gain outside the Routh bound and says so."""
    path = _scenario(tmp_path, {"generator": {"alpha": 0.002, "allow_unstable": True}})
    code, out, err = cli_in_process(capfd, "validate", path)
    assert code == 0, err
    assert "ok: " in out and "warning: " in err and "0.002" in err


def test_non_positive_definite_gain_matrix_names_the_entry():
    """4: the schema's matrices (no scenario key uses one yet) name what is wrong."""
    from vicontrol.config.schema import Matrix, validate

    pd = Matrix("K", shape=(2, 2), positive_definite=True)
    for value, words in (([[1.0, 2.0], [2.0, 1.0]], ["not positive definite", "-1"]),
                         ([[1.0, 0.5], [0.0, 1.0]], ["not symmetric", "[0][1] = 0.5"]),
                         ([[1.0, 0.0], [0.0, "x"]], ["K[1][1]", "expected a number"]),
                         ([[1.0, 0.0, 0.0]], ["expected a 2x2 matrix, got 1x3"])):
        with pytest.raises(vc.ConfigError) as e:
            validate({"K": value}, vc.config.schema.Section({"K": pd}), "gains.yaml")
        for w in words:
            assert w in str(e.value), str(e.value)


# ------------------------------------------------------------------- 9: bad URDF joints
#: (id, old text, new text, joint named, words)
URDF_CASES = [
    ("lower > upper", LIMIT_TAG, '<limit lower="1" upper="-1" effort="200" velocity="20"/>',
     "joint1", ["lower = 1 > upper = -1"]),
    ("effort 0", LIMIT_TAG, '<limit lower="-1" upper="1" effort="0" velocity="20"/>',
     "joint1", ["effort = 0", "positive"]),
    ("effort < 0", LIMIT_TAG, '<limit lower="-1" upper="1" effort="-5" velocity="20"/>',
     "joint1", ["effort = -5", "positive"]),
    ("velocity 0", LIMIT_TAG, '<limit lower="-1" upper="1" effort="10" velocity="0"/>',
     "joint1", ["velocity = 0", "positive"]),
    ("effort nan", LIMIT_TAG, '<limit lower="-1" upper="1" effort="nan" velocity="20"/>',
     "joint1", ["effort = 'nan'", "finite"]),
    ("no limit", LIMIT_TAG, "", "joint1", ["no <limit>", "effort and velocity"]),
    # a continuous joint whose <limit> gives effort 0 (example-robot-data's
    # double_pendulum_continuous): refused as a revolute one is, not left to the controller
    ("continuous effort 0",
     '<joint name="joint1" type="revolute">\n    <parent link="base"/>\n    <child link="link1"/>'
     '\n    <axis xyz="0 0 1"/>\n    ' + LIMIT_TAG,
     '<joint name="joint1" type="continuous">\n    <parent link="base"/>\n    <child '
     'link="link1"/>\n    <axis xyz="0 0 1"/>\n    <limit effort="0" velocity="0"/>', "joint1",
     ["(continuous)", "effort = 0", "positive"]),
    ("zero axis", AXIS_TAG, '<axis xyz="0 0 0"/>', "joint1", ["axis", "zero length"]),
    ("axis not numbers", AXIS_TAG, '<axis xyz="0 a 1"/>', "joint1",
     ["axis xyz = '0 a 1'", "three finite numbers"]),
]


def _second_joint_xml() -> str:
    text = TWO_LINK.read_text(encoding="utf-8")
    i = text.index('<joint name="joint2"')
    j = text.index(LIMIT_TAG, i)
    return text[:j] + '<limit lower="0.5" upper="0.4" effort="10" velocity="1"/>' + \
        text[j + len(LIMIT_TAG):]


@pytest.mark.parametrize("name, old, new, joint, words", URDF_CASES,
                         ids=[c[0] for c in URDF_CASES])
def test_bad_urdf_joint_names_the_joint(tmp_path, capfd, name, old, new, joint, words):
    xml = TWO_LINK.read_text(encoding="utf-8").replace(old, new, 1)
    with pytest.raises(RobotLoadError) as e:
        vc.RobotModel.from_urdf_string(xml, "ee", ("x", "y"), source="arm.urdf")
    msg = str(e.value)
    assert "arm.urdf" in msg and f"joint {joint!r}" in msg, msg
    for w in words:
        assert w in msg, msg
    assert capfd.readouterr().err == ""  # never Pinocchio's (urdfdom's) stderr


def test_bad_limits_of_a_later_joint():
    with pytest.raises(RobotLoadError, match=r"joint 'joint2' \(revolute\): lower = 0.5 > "
                                             r"upper = 0.4"):
        vc.RobotModel.from_urdf_string(_second_joint_xml(), "ee", ("x", "y"))


@pytest.mark.parametrize("name, frame, locked", [
    ("panda", "panda_hand_tcp", PANDA_FINGERS), ("ur5", "tool0", None),
    ("z1", "gripperStator", {"jointGripper": 0.0})])
def test_shipped_arms_pass_the_urdf_checks_without_warnings(name, frame, locked):
    r = vc.RobotModel.from_example_robot_data(name, frame, locked_joints=locked)
    assert r.warnings == []


# ------------------------------------------------------------------- 7: missing meshes
def _mesh_urdf(folder: Path) -> Path:
    text = TWO_LINK.read_text(encoding="utf-8")
    text = text.replace('<geometry><sphere radius="0.04"/></geometry>',
                        '<geometry><mesh filename="package://no_pkg/meshes/ee.stl"/></geometry>')
    text = text.replace('<geometry><sphere radius="0.05"/></geometry>',
                        '<geometry><mesh filename="meshes/elbow.dae"/></geometry>')
    path = folder / "urdf" / "arm.urdf"
    path.parent.mkdir()
    path.write_text(text, encoding="utf-8")
    return path


def test_unresolvable_meshes_load_with_a_warning_each(tmp_path, capfd):
    urdf = _mesh_urdf(tmp_path)
    robot = vc.RobotModel.from_urdf(urdf, "ee", ("x", "y"))
    assert robot.nv == 2  # the dynamics load
    assert len(robot.warnings) == 2
    pkg, rel = sorted(robot.warnings, key=lambda w: "package" not in w)
    assert "'package://no_pkg/meshes/ee.stl'" in pkg and "link 'ee'" in pkg
    assert "'meshes/elbow.dae'" in rel and "link 'link2'" in rel
    for w in (pkg, rel):  # the directories searched: the URDF's folder and its parents
        assert str(urdf) in w and f"searched: {urdf.parent}, {urdf.parent.parent}" in w
    # the nominal model (perturbed inertials) keeps them; validate prints them
    path = _scenario(tmp_path, {"robot": {"urdf": str(urdf)}})
    code, out, err = cli_in_process(capfd, "validate", path)
    assert code == 0, err
    assert err.count("warning: ") == 2 and "no_pkg/meshes/ee.stl" in err


def test_mesh_warnings_reach_the_run_record(tmp_path):
    """7 (lead): the plant's warnings are carried into ``result.warnings``."""
    urdf = _mesh_urdf(tmp_path)
    path = _scenario(tmp_path, {"robot": {"urdf": str(urdf)}}, duration=0.01)
    result = vc.simulate(path)
    assert any("no_pkg/meshes/ee.stl" in w for w in result.warnings), result.warnings


def test_frame_lookup_never_trusts_getFrameId():
    """8: ``getFrameId`` returns ``nframes`` for an unknown name; vicontrol checks first."""
    robot = vc.RobotModel.from_urdf(TWO_LINK, "ee", ("x", "y"))
    assert robot.model.getFrameId("tool") == robot.model.nframes  # the silent hazard
    with pytest.raises(FrameNotFound) as e:
        vc.RobotModel.from_urdf(TWO_LINK, "tool", ("x", "y"))
    assert "'tool'" in str(e.value) and "link2" in str(e.value)
    for f in (ROOT / "vicontrol").rglob("*.py"):
        assert "getFrameId(" not in f.read_text(encoding="utf-8"), f


# ============================================================= torque limits (case 11)
class TorqueLaw(TaskLaw):
    """A task law whose torque is ``fn(t, state)`` (square arm: ``F = J^-T tau`` so that
    ``tau_cmd = J^T F = tau``)."""

    def __init__(self, model, fn):
        super().__init__(model)
        self.fn = fn

    def task_wrench(self, t, state, td, ref, F, f, period):
        return np.linalg.solve(state.J.T, np.asarray(self.fn(t, state), float)), {}


def TorqueController(model, fn, effort_limit=None, rate_limit=None):
    """:class:`TorqueLaw` through the task-space controller's limits (rate, then effort)."""
    limits = [] if rate_limit is None else [RateLimit(rate_limit, model.nv)]
    limits.append(EffortLimit.from_model(model, effort_limit))
    return TaskSpaceController(TorqueLaw(model, fn), limits=limits)


class RawController:
    """Returns ``fn(t, state)`` as the torque, unlimited (a faulty control law)."""

    def __init__(self, fn):
        self.fn = fn

    def reset(self):
        pass

    def __call__(self, t, state, ref, F, f, period):
        tau = np.asarray(self.fn(t, state), float)
        return ControlOutput(tau=tau, tau_cmd=tau, saturated=np.zeros(tau.shape, bool))


def _two_link():
    return vc.RobotModel.from_urdf(TWO_LINK, "ee", ("x", "y"), [0.0, -9.8, 0.0])


def _step(ctrl, robot, q, tau_fn_t=0.0):
    st = robot.compute(q, np.zeros(robot.nv))
    ref = Reference(st.X, np.zeros(2), np.zeros(2), False, 0.0, np.array([1.0, 0.0]))
    return ctrl(tau_fn_t, st, ref, np.zeros(2), 0.0, 1e-3)


LIMIT, RATE, PERIOD = 10.0, 2000.0, 1e-3  # N m, N m/s (2 N m per step), s
#: (id, previous torque or None, commanded torque, expected applied torque, saturated)
CLAMP_CASES = [
    ("effort just inside +", None, [LIMIT * (1 - 1e-9), 0.0], None, [False, False]),
    ("effort just inside -", None, [0.0, -LIMIT * (1 - 1e-9)], None, [False, False]),
    ("effort just outside +", None, [LIMIT * (1 + 1e-9), 1.0], [LIMIT, 1.0], [True, False]),
    ("effort just outside -", None, [1.0, -LIMIT * (1 + 1e-9)], [1.0, -LIMIT], [False, True]),
    ("rate just inside", [1.0, 1.0], [1.0 + RATE * PERIOD * (1 - 1e-6),
                                      1.0 - RATE * PERIOD * (1 - 1e-6)], None, [False, False]),
    ("rate just outside", [1.0, 1.0], [1.0 + RATE * PERIOD * (1 + 1e-6), 1.0],
     [1.0 + RATE * PERIOD, 1.0], [True, False]),
    ("rate then effort", [9.0, 0.0], [30.0, 0.0], [LIMIT, 0.0], [True, False]),
]


@pytest.mark.parametrize("name, prev, cmd, expect, sat", CLAMP_CASES,
                         ids=[c[0] for c in CLAMP_CASES])
def test_torque_limits_clamp_exactly_at_the_limit(name, prev, cmd, expect, sat):
    robot = _two_link()
    q = np.array([0.4, 0.9])
    rate = RATE if name.startswith("rate") else None
    seq = ([prev] if prev is not None else []) + [cmd]
    ctrl = TorqueController(robot, lambda t, s: seq[int(round(t))], effort_limit=LIMIT,
                            rate_limit=rate)
    ctrl.reset()
    for k in range(len(seq)):
        out = _step(ctrl, robot, q, float(k))
    np.testing.assert_allclose(out.tau_cmd, cmd, rtol=1e-12, atol=1e-12)
    if expect is None:  # passes unchanged, bit for bit
        np.testing.assert_array_equal(out.tau, out.tau_cmd)
    else:
        np.testing.assert_allclose(out.tau, expect, rtol=1e-12, atol=1e-12)
        assert np.all(np.abs(out.tau) <= LIMIT)
    assert out.saturated.tolist() == sat


def _torque_run(fn, duration=0.5, raw=False, **settings):
    """The two-link arm at rest under ``fn``, through the base controller's limits (effort
    1000 N m) or ``raw``."""
    robot = _two_link()
    q0 = np.array([0.4, 0.9])
    ctrl = RawController(fn) if raw else TorqueController(robot, fn, effort_limit=LIMIT * 100)
    settings = {"duration": duration, "divergence_bound": 100.0, "joint_limits": "ignore",
                **settings}
    return robot, Simulator(robot, robot, ctrl, Constant(robot.task_position(q0)), q0=q0,
                            v0=np.zeros(2), settings=SimulationSettings(**settings)).run()


def test_clamped_torques_are_counted_not_stopped():
    """11: 50 steps over the effort limit on joint 2: clamped, recorded, the run completes."""
    robot = _two_link()

    def fn(t, s):
        g = robot.gravity_vector(s.q)
        return g + (np.array([0.0, 1500.0]) if 0.1 - 1e-9 <= t < 0.15 - 1e-9 else 0.0)

    _, r = _torque_run(fn)
    assert r.ok, r.stop_message
    sat = r["saturated"]
    assert sat[:, 1].sum() == 50 and not sat[:, 0].any()
    assert np.all(np.abs(r["tau_applied"]) <= 1000.0)
    assert np.abs(r["tau_commanded"]).max() > 1000.0
    assert r.metrics["saturated_fraction"] == pytest.approx(50 / r.n_samples)


# ================================================================== S: safe stops
WALL = Surface([1.0, 0.0, 0.0], [-1.0, 0.0, 0.0])


def _push_run(**settings):
    """Gravity compensation and 10 N into a 500 N/m wall: 20 mm deep, 10 N at rest."""
    robot = _two_link()
    q0 = robot.inverse_kinematics(np.array([0.98, 0.8]), np.array([0.2, 1.2]))

    def fn(t, s):
        return robot.gravity_vector(s.q) + s.J.T @ np.array([10.0, 0.0]) - 5.0 * s.v

    ctrl = TorqueController(robot, fn)
    sim = Simulator(robot, robot, ctrl, Constant([0.98, 0.8]),
                    environment=Environment(WALL, LinearSpringDamper(500.0, 5.0)), q0=q0,
                    v0=np.zeros(2), settings=SimulationSettings(duration=3.0, **settings))
    return sim.run()


def _bad_torque(value, k=300, joint=1):
    robot = _two_link()

    def fn(t, s):
        tau = robot.gravity_vector(s.q)
        if round(t / 1e-3) >= k:
            tau[joint] = value
        return tau

    return fn


def _torque_case(value):
    def run():
        _, r = _torque_run(_bad_torque(value), raw=True)
        return r
    return run


def _strict_effort():
    robot = _two_link()

    def fn(t, s):
        return robot.gravity_vector(s.q) + (np.array([0.0, 1500.0]) if round(t / 1e-3) >= 300
                                            else 0.0)

    return _torque_run(fn, strict_limits=True)[1]


def _strict_rate():
    robot = _two_link()
    q0 = np.array([0.4, 0.9])

    def fn(t, s):
        return robot.gravity_vector(s.q) + (np.array([50.0, 0.0]) if round(t / 1e-3) >= 300
                                            else 0.0)

    ctrl = TorqueController(robot, fn, rate_limit=1000.0)  # 1 N m per step
    return Simulator(robot, robot, ctrl, Constant(robot.task_position(q0)), q0=q0,
                     v0=np.zeros(2), settings=SimulationSettings(
                         duration=0.5, divergence_bound=100.0, strict_limits=True)).run()


#: (case, id, run() -> result, stop_reason, n_samples kept, words, number in the message)
S_CASES = [
    (10, "NaN torque", _torque_case(float("nan")), "non_finite_torque", 300,
     ["step 300", "joint2", "nan"], None),
    (10, "signalling NaN torque", _torque_case(SNAN), "non_finite_torque", 300,
     ["step 300", "joint2", "nan"], None),
    (10, "+inf torque", _torque_case(math.inf), "non_finite_torque", 300,
     ["step 300", "joint2", "inf"], None),
    (10, "-inf torque", _torque_case(-math.inf), "non_finite_torque", 300,
     ["step 300", "joint2", "-inf"], None),
    (11, "strict effort limit", _strict_effort, "torque_limit", None,
     ["step 300", "joint2"], None),
    (11, "strict rate limit", _strict_rate, "torque_limit", None, ["step 300", "joint1"],
     None),
    (14, "contact force limit", lambda: _push_run(max_force=5.0), "contact_force_limit", None,
     ["max_force = 5"], None),
    (14, "penetration limit", lambda: _push_run(max_depth=0.01), "penetration_limit", None,
     ["0.01"], None),
]


@pytest.mark.parametrize("case, name, run, reason, n_kept, words, number", S_CASES,
                         ids=[f"{c[0]}-{c[1]}" for c in S_CASES])
def test_safe_stop_names_reason_and_keeps_the_record(tmp_path, case, name, run, reason,
                                                      n_kept, words, number):
    r = run()
    assert r.status == "stopped" and r.stop_reason == reason, (r.status, r.stop_message)
    for w in words:
        assert w in r.stop_message, r.stop_message
    if n_kept is not None:
        assert r.n_samples == n_kept
    assert r.n_samples > 0
    for key in ("q", "v", "tau_applied", "X"):  # L: every kept sample is a real one
        assert np.all(np.isfinite(r[key])), key
    if reason == "contact_force_limit":
        f = r["force_normal"][-1]
        assert f > 5.0 and _has_number(r.stop_message, f, 1e-3)
    if reason == "penetration_limit":
        depth = r["depth"][-1]
        assert depth > 0.01
        assert any(x > 0.01 and math.isclose(x, depth, rel_tol=2e-2)
                   for x in _numbers(r.stop_message)), r.stop_message
    r.save(tmp_path / "run")
    back = SimulationResult.load(tmp_path / "run")
    assert back.status == "stopped" and back.stop_reason == reason
    assert back.n_samples == r.n_samples


def test_strict_torque_limit_message_has_the_commanded_value():
    """11 (lead): strict mode names step, joint and the commanded torque."""
    r = _strict_effort()
    assert r.stop_reason == "torque_limit"
    msg = r.stop_message
    assert "step 300" in msg and "joint2" in msg
    # the commanded torque: 1500 N m plus gravity (a few N m), above the 1000 N m limit
    assert any(1490.0 < x < 1520.0 for x in _numbers(msg)), msg
    if r.n_samples > 300:  # when the stopping step is recorded, its tau_cmd is the one named
        assert _has_number(msg, float(r["tau_commanded"][300, 1]), 1e-3), msg


@pytest.mark.parametrize("key, value, reason", [
    ("strict_limits", True, "torque_limit"),
    ("max_depth", 0.02, "penetration_limit"),
    ("max_force", 20.0, "contact_force_limit"),
])
def test_limits_from_the_scenario_file(tmp_path, key, value, reason):
    """11, 14: the same stops set from ``simulation:`` keys of a scenario (Example 2: 50 N at
    43.6 mm; the torque saturates at the start)."""
    path = _scenario(tmp_path, {"simulation": {key: value}}, duration=3.0)
    r = vc.simulate(path)
    assert r.status == "stopped" and r.stop_reason == reason, (r.status, r.stop_message)
    assert r.meta["settings"][key] == value


# ------------------------------------------------------------------ 12: singularities
def _panda():
    return vc.RobotModel.from_example_robot_data("panda", "panda_hand_tcp",
                                                 locked_joints=PANDA_FINGERS)


#: The Panda at its neutral pose (q = 0, outside joint 4's limits, so only the controller is
#: asked) and a sweep of joint 4 towards 0 with the arm stretched up (q2 = 0, q6 = 2.9).
SWEEP_Q4 = [-2.36, -1.5, -1.0, -0.5, -0.2, -0.07, -0.01, 0.0]


@pytest.mark.parametrize("q4", [None, *SWEEP_Q4], ids=["neutral q=0"] + [f"q4={v}"
                                                                          for v in SWEEP_Q4])
def test_near_singular_panda_torque_bounded(q4):
    panda = _panda()
    q = np.zeros(7) if q4 is None else np.array([0.0, 0.0, 0.0, q4, 0.0, 2.9, 0.785])
    ctrl = TaskSpaceController(ImpedanceController(panda))
    st = panda.compute(q, np.zeros(7))
    for push in np.eye(3) * 0.05:  # a reference 5 cm away along each axis
        ref = Reference(st.X + push, np.zeros(3), np.zeros(3), False, 0.0,
                        np.array([1.0, 0.0, 0.0]))
        out = ctrl(0.0, st, ref, np.zeros(3), 0.0, 1e-3)
        assert np.all(np.isfinite(out.tau_cmd))
        assert np.all(np.abs(out.tau) <= panda.limits.effort)
        # bounded: gravity plus at most 10x the 100 N of a 2000 N/m spring over 5 cm
        assert np.max(np.abs(out.tau_cmd - st.G)) < 1000.0
        J = panda.task_jacobian(q)
        assert out.info["manipulability"] == pytest.approx(
            math.sqrt(max(np.linalg.det(J @ J.T), 0.0)), rel=1e-6, abs=1e-12)
    if q4 is None:
        # q = 0 is singular for the full 6 x 7 Jacobian (joints 1 and 3 coaxial); the
        # translational task of vicontrol keeps rank 3 there (sqrt(det J J^T) ~ 0.0099)
        assert np.linalg.matrix_rank(panda.frame_jacobian(q), tol=1e-9) == 5
        assert 5e-3 < out.info["manipulability"] < 2e-2


def test_stretching_panda_records_manipulability_and_warns():
    """12 (lead: the warning): reaching to 5 mm short of the Panda's reach, joint 4 goes from
    -2.1 to -0.58 rad; no exception, bounded torque, the manipulability recorded and one
    warning when it first drops below ``manipulability_warning``."""
    panda = _panda()
    traj = MinimumJerk([[0.5, 0.0, 0.5], [0.93, 0.0, 0.5]], [0.0, 1.0])
    threshold = 0.05
    sim = Simulator(panda, panda, ImpedanceController(panda), traj, settings=SimulationSettings(
        duration=1.3, manipulability_warning=threshold))
    r = sim.run()
    assert r.ok, r.stop_message
    assert np.all(np.isfinite(r["tau_commanded"]))
    assert np.all(np.abs(r["tau_applied"]) <= panda.limits.effort)
    assert r["q"][-1, 3] > -0.7 and r["q"][0, 3] < -2.0  # joint 4 swept towards 0
    w = r["ctrl_manipulability"]
    assert w[0] > 0.1 and w.min() < threshold
    t_cross = float(r.t[int(np.argmax(w < threshold))])
    warns = [x for x in r.warnings if "manipulability" in x]
    assert len(warns) == 1, r.warnings
    assert f"{t_cross:.3f}" in warns[0], (t_cross, warns[0])


# ================================================================= L: faults in the loop
class Boom(RuntimeError):
    pass


def _raising(exc_type, k=250):
    robot = _two_link()

    def fn(t, s):
        if round(t / 1e-3) >= k:
            raise exc_type("fault injected")
        return robot.gravity_vector(s.q)

    return fn


#: (case, id, exception raised at step 250, status, reason, words)
L_CASES = [
    (16, "exception", Boom, "error", "Boom", ["Boom", "step 250", "fault injected"]),
    (16, "KeyboardInterrupt", KeyboardInterrupt, "interrupted", "keyboard_interrupt",
     ["step 250"]),
    (16, "FloatingPointError", FloatingPointError, "error", "FloatingPointError", ["step 250"]),
]


@pytest.mark.parametrize("case, name, exc, status, reason, words", L_CASES,
                         ids=[c[1] for c in L_CASES])
def test_fault_in_the_loop_keeps_every_sample_before_it(tmp_path, case, name, exc, status,
                                                        reason, words):
    _, r = _torque_run(_raising(exc))
    assert r.status == status and r.stop_reason == reason, (r.status, r.stop_message)
    for w in words:
        assert w in r.stop_message, r.stop_message
    assert r.n_samples == 250 and r.t[-1] == pytest.approx(0.249)
    assert np.all(np.isfinite(r["q"]))
    r.save(tmp_path / "run")
    back = SimulationResult.load(tmp_path / "run")
    assert back.status == status and back.n_samples == 250
    np.testing.assert_array_equal(back["tau_applied"], r["tau_applied"])


def _inject(monkeypatch, exc_type, k):
    """Make the controller of every run raise ``exc_type`` at its step ``k``."""
    from vicontrol.controllers import FBAVIC

    orig = FBAVIC.task_wrench

    def call(self, t, *args, **kw):
        if round(t / 1e-3) >= k:
            raise exc_type("fault injected")
        return orig(self, t, *args, **kw)

    monkeypatch.setattr(FBAVIC, "task_wrench", call)


@pytest.mark.parametrize("exc, k, status", [(Boom, 200, "error"),
                                            (KeyboardInterrupt, 200, "interrupted"),
                                            (Boom, 0, "error")],
                         ids=["exception", "KeyboardInterrupt", "exception at step 0"])
def test_vicontrol_run_writes_the_folder_of_a_failed_run(tmp_path, capfd, monkeypatch, exc,
                                                         k, status):
    """16 (e): ``vicontrol run`` writes the record up to the fault and exits 1."""
    _inject(monkeypatch, exc, k)
    out = tmp_path / "run"
    code, stdout, err = cli_in_process(capfd, "run", _scenario(tmp_path), "--out", out,
                                       "--no-plots")
    assert code == 1, (stdout, err)
    assert "Traceback" not in err and "stop: " in err and "step" in err
    run = json.loads((out / "run.json").read_text())
    assert run["status"] == status and run["n_samples"] == k
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == status and metrics["n_samples"] == k
    back = SimulationResult.load(out)
    assert back.n_samples == k
    assert (out / "scenario.yaml").is_file() and (out / "inputs" / "case.yaml").is_file()
    csv_lines = (out / "signals.csv").read_text().splitlines()
    assert csv_lines[0].startswith("t,q[0],q[1],") and len(csv_lines) == 1 + k


# ============================================================ 17: run folders, atomic
def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob(".*"))


class _HalfWriter:
    """A file that writes half of what it is given, then raises (a crash, a full disk)."""

    def __init__(self, fh):
        self.fh = fh

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.fh.close()

    def write(self, text):
        self.fh.write(text[: len(text) // 2])
        self.fh.flush()
        raise KeyboardInterrupt("crash while writing")


def _crash_while_writing(monkeypatch, target: str):
    """Every write of a file named ``target`` by the atomic text writer crashes half-way."""
    import vicontrol.io as io_mod

    class OsProxy:
        def __getattr__(self, name):
            return getattr(os, name)

        def fdopen(self, fd, *args, **kwargs):
            fh = os.fdopen(fd, *args, **kwargs)
            name = os.path.basename(os.readlink(f"/proc/self/fd/{fd}"))
            return _HalfWriter(fh) if name.startswith(f".{target}.") else fh

    monkeypatch.setattr(io_mod, "os", OsProxy())


def test_existing_folder_is_refused_before_the_run(tmp_path, capfd, monkeypatch):
    out = tmp_path / "run"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    monkeypatch.setattr(Simulator, "run", lambda *a, **k: pytest.fail("ran"))
    sc = _scenario(tmp_path)
    for cmd in (["run", sc, "--out", out], ["compare", sc, "--out", out]):
        code, _, err = cli_in_process(capfd, *cmd)
        assert code == 2
        line = one_line_error(err)
        assert str(out) in line and "--overwrite" in line
    file_out = tmp_path / "afile"
    file_out.write_text("x")
    code, _, err = cli_in_process(capfd, "run", sc, "--out", file_out)
    assert code == 2 and "is a file" in one_line_error(err)
    assert (out / "keep.txt").read_text() == "mine" and sorted(os.listdir(out)) == ["keep.txt"]


def test_new_folder_appears_complete_or_not_at_all(tmp_path, capfd, monkeypatch):
    sc = _scenario(tmp_path, duration=0.2)
    out = tmp_path / "runs" / "r1"
    _crash_while_writing(monkeypatch, "metrics.json")
    code, _, err = cli_in_process(capfd, "run", sc, "--out", out, "--no-plots")
    assert code == 130 and "interrupted" in err
    assert not out.exists()
    assert os.listdir(out.parent) == []  # no hidden partial folder left
    monkeypatch.undo()
    code, _, err = cli_in_process(capfd, "run", sc, "--out", out)
    assert code == 0, err
    assert _leftovers(out) == []
    assert (out / "figures" / "force.png").is_file()
    mode = out.stat().st_mode & 0o777
    umask = os.umask(0)
    os.umask(umask)
    assert mode == 0o777 & ~umask  # a run folder, not a private temporary one
    # and its files are as readable as any file written there (not mkstemp's 0o600)
    for name in ("run.json", "metrics.json", "signals.npz", "signals.csv", "scenario.yaml",
                 "index.html", "figures/force.png"):
        assert (out / name).stat().st_mode & 0o777 == 0o666 & ~umask, name


def test_overwrite_never_leaves_a_half_written_metrics_json(tmp_path, capfd, monkeypatch):
    sc = _scenario(tmp_path, duration=0.2)
    out = tmp_path / "run"
    assert cli_in_process(capfd, "run", sc, "--out", out, "--no-plots")[0] == 0
    before = (out / "metrics.json").read_text()
    _crash_while_writing(monkeypatch, "metrics.json")
    code, _, err = cli_in_process(capfd, "run", sc, "--out", out, "--no-plots", "--overwrite")
    assert code == 130 and "interrupted" in err
    assert (out / "metrics.json").read_text() == before
    json.loads(before)
    assert _leftovers(out) == []


def _figures_where(monkeypatch, where: str) -> None:
    """Draw the figures in this process or in a forked one (as a single-threaded
    `vicontrol run` does; this test process has other threads, so it would not fork)."""
    import multiprocessing

    import vicontrol.figure_job as figure_job
    import vicontrol.plots  # noqa: F401  (imported before any fork)

    context = multiprocessing.get_context("fork") if where == "forked" else None
    monkeypatch.setattr(figure_job, "fork_context", lambda: context)


@pytest.mark.parametrize("where", ["in process", "forked"])
def test_failing_figures_do_not_lose_the_record(tmp_path, capfd, monkeypatch, where):
    import vicontrol.plots as plots

    def broken(*a, **k):
        raise RuntimeError("no backend")

    _figures_where(monkeypatch, where)
    monkeypatch.setattr(plots, "plot_run", broken)
    out = tmp_path / "run"
    code, _, err = cli_in_process(capfd, "run", _scenario(tmp_path, duration=0.2), "--out", out)
    assert code == 0, err
    assert "figures not written" in err and "no backend" in err
    run = json.loads((out / "run.json").read_text())
    assert any("figures not written" in w for w in run["warnings"])
    assert not (out / "figures").exists() and _leftovers(out) == []


def test_a_figure_process_that_dies_is_said_and_the_record_kept(tmp_path, capfd, monkeypatch):
    import vicontrol.plots as plots

    def dies(*a, **k):
        os._exit(9)  # a crash inside a library: no exception, no word back

    _figures_where(monkeypatch, "forked")
    monkeypatch.setattr(plots, "plot_run", dies)
    out = tmp_path / "run"
    code, _, err = cli_in_process(capfd, "run", _scenario(tmp_path, duration=0.2), "--out", out)
    assert code == 0, err
    run = json.loads((out / "run.json").read_text())
    assert any("the figure process ended with exit code 9" in w for w in run["warnings"]), run
    assert (out / "signals.npz").is_file() and _leftovers(out) == []


def test_ctrl_c_while_writing_kills_the_figure_process_and_places_no_figure(tmp_path,
                                                                            monkeypatch):
    """A Ctrl-C while the record is written (here at the npz stage) reaches the caller; the
    forked figure process, which ignores the stop signals, is killed and joined, and no
    figure (nor half a figures/ folder) is moved into place."""
    import multiprocessing

    import vicontrol as vc
    from vicontrol.runner import write_run

    _figures_where(monkeypatch, "forked")
    sc = vc.load_scenario(_scenario(tmp_path, duration=0.2))
    result = vc.simulate(sc)

    def stage(name):
        if name == "npz":
            assert [p.name for p in multiprocessing.active_children()] == ["vicontrol-figures"]
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_run(result, sc, tmp_path / "run", stage=stage)
    assert multiprocessing.active_children() == []
    assert not (tmp_path / "run").exists() and _leftovers(tmp_path) == []


def test_forked_figures_land_whole_and_are_digested(tmp_path, capfd, monkeypatch):
    """Drawn in a forked process while the record and replay are written: every figure is
    in place, run.json lists their digests, and the folder loads (its digests check)."""
    from vicontrol.simulation.result import SimulationResult

    _figures_where(monkeypatch, "forked")
    out = tmp_path / "run"
    code, _, err = cli_in_process(capfd, "run", _scenario(tmp_path, duration=0.3), "--out", out)
    assert code == 0, err
    figures = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert {"force.png", "torque.png", "joints.png"} <= set(figures)
    run = json.loads((out / "run.json").read_text())
    assert sorted(k for k in run["files"] if k.startswith("figures/")) == [
        f"figures/{name}" for name in figures]
    assert len(SimulationResult.load(out).t) == 301
    page = (out / "index.html").read_text(encoding="utf-8")
    assert all(f"figures/{name}" in page for name in figures)
    assert _leftovers(out) == []


# ======================================================================= 15: Meshcat
class _FailingViewer:
    """A viewer whose live updates fail after a few draws (a closed browser tab, a dead
    server)."""

    surface = None

    def __init__(self):
        self.draws = 0
        self.closed = False

    def display(self, q, force_world=None, in_contact=False):
        self.draws += 1
        if self.draws > 3:
            raise ConnectionError("meshcat went away")

    def frame_camera(self):
        pass

    def set_paths(self, **kw):
        pass

    def _frame_position(self, q):
        return np.zeros(3)

    def close(self):
        self.closed = True


def test_run_without_meshcat_still_runs(tmp_path, capfd, monkeypatch):
    monkeypatch.setitem(sys.modules, "meshcat", None)
    code, out, err = cli_in_process(capfd, "run", _scenario(tmp_path, duration=0.2), "--out",
                                    tmp_path / "r", "--no-plots", "--viz")
    assert code == 0, err
    assert "no viewer" in err and "pip install meshcat" in err and "completed" in out


def test_viewer_lost_mid_run_does_not_stop_it(tmp_path, capfd, monkeypatch):
    import vicontrol.cli as cli

    viewer = _FailingViewer()
    monkeypatch.setattr(cli, "_open_viewer", lambda args, sc, sim: viewer)
    out = tmp_path / "r"
    code, stdout, err = cli_in_process(capfd, "run", _scenario(tmp_path, duration=0.3),
                                       "--out", out, "--no-plots", "--viz")
    assert code == 0, err
    assert "viewer lost" in err and "meshcat went away" in err and "completed" in stdout
    assert viewer.closed  # closed on exit
    run = json.loads((out / "run.json").read_text())
    assert run["status"] == "completed" and any("viewer lost" in w for w in run["warnings"])


def test_viewer_with_ports_taken_reports_the_real_url_and_stops_its_server(tmp_path, capfd):
    import psutil
    web_port, zmq_port = meshcat_default_ports()  # where a new server starts looking
    holders = [held_port(web_port), held_port(zmq_port)]
    try:
        code, out, err = cli_in_process(capfd, "run", _scenario(tmp_path, duration=0.2),
                                        "--out", tmp_path / "r", "--no-plots", "--viz",
                                        "--viz-timeout", "10")
    finally:
        for s in holders:
            s.close()
    assert code == 0, err
    urls = re.findall(r"meshcat: (http://\S+)", out)
    assert len(urls) == 1 and f":{web_port}/" not in urls[0], out
    servers = [p for p in psutil.Process().children(recursive=True)
               if p.status() != psutil.STATUS_ZOMBIE
               and "meshcat.servers.zmqserver" in " ".join(p.cmdline() or [])]
    assert not servers, servers  # shut down on exit


# ================================================================= property test (E)


def _schema_paths(field, prefix=()) -> list[tuple]:
    """Every key path of the schema (all variants, ``type`` keys included)."""
    out = []
    if isinstance(field, Section):
        for k, f in field.fields.items():
            out.append((*prefix, k))
            out += _schema_paths(f, (*prefix, k))
    elif isinstance(field, OneOf):
        out.append((*prefix, field.discriminator))
        for sec in field.variants.values():
            out += _schema_paths(sec, prefix)
    elif isinstance(field, Mapping):
        out += _schema_paths(field.value, (*prefix, "link1"))
    elif isinstance(field, ListOf):
        pass
    return out


def _variant_names(field) -> set[str]:
    if isinstance(field, OneOf):
        return set(field.variants).union(*(_variant_names(v) for v in field.variants.values()))
    if isinstance(field, Section):
        return set().union(*(_variant_names(f) for f in field.fields.values()))
    if isinstance(field, (Mapping, ListOf)):
        return _variant_names(field.value if isinstance(field, Mapping) else field.item)
    return set()


SCHEMA_PATHS = sorted(set(_schema_paths(SCENARIO)))
#: Keys that once broke the one-line message (line breaks, control characters) and others.
JUNK_KEYS = ["a\nb", "\x1e", "tab\tkey", "ключ", "k e y", "", "~", "null", "<<"]
VARIANT_NAMES = sorted(_variant_names(SCENARIO))


def _base_docs() -> list[dict]:
    docs = []
    for p in (EX2, EX1_AVITG, FIXTURES / "four_dof_arm.yaml"):
        doc, _ = load_document(p)
        docs.append(doc)
    return docs


BASE_DOCS = _base_docs()

_scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(["1e3", "off", "yes", ".nan", "x", "", "panda", "ee", "joint1", "link2",
                     "nowhere/arm.urdf", "rk4", "sign", "grid", "-1", "0", "1.0e+3",
                     "package://x/y.stl"]),
    st.text(max_size=8),
    st.sampled_from(VARIANT_NAMES))
_values = st.recursive(_scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4),
    st.dictionaries(st.one_of(st.text(max_size=6), st.sampled_from(
        [p[-1] for p in SCHEMA_PATHS]), st.integers(-3, 3), st.booleans()), inner,
        max_size=3)), max_leaves=8)


@st.composite
def _mutated(draw):
    """A valid base document with 1-4 mutations: a schema key set to a random value, a key
    deleted, a junk key added, a value replaced by a sibling's; written as YAML, or as YAML
    text cut short or with a key repeated."""
    import copy

    doc = copy.deepcopy(draw(st.sampled_from(BASE_DOCS)))
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["set", "set", "delete", "junk", "type"]))
        path = draw(st.sampled_from(SCHEMA_PATHS))
        if kind == "type":
            path = (*path[:-1], "type")
        node = doc
        for k in path[:-1]:
            if not isinstance(node, dict):
                break
            if not isinstance(node.get(k), dict):
                node[k] = {}
            node = node[k]
        if not isinstance(node, dict):
            continue
        last = path[-1]
        if kind == "delete":
            node.pop(last, None)
        elif kind == "junk":
            key = draw(st.one_of(st.text(min_size=1, max_size=8), st.integers(-2, 2),
                                 st.booleans(), st.sampled_from(JUNK_KEYS)))
            node[key] = draw(_values)
        elif kind == "type":
            node[last] = draw(st.sampled_from(VARIANT_NAMES))
        else:
            node[last] = draw(_values)
    text = yaml.safe_dump(doc, sort_keys=False, allow_unicode=True)
    how = draw(st.sampled_from(["yaml"] * 8 + ["cut", "repeat"]))
    if how == "cut":
        text = text[: draw(st.integers(0, len(text)))]
    elif how == "repeat":
        lines = text.splitlines()
        i = draw(st.integers(0, len(lines) - 1))
        text = "\n".join(lines[: i + 1] + [lines[i]] + lines[i + 1:]) + "\n"
    return text


@settings(max_examples=100, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(_mutated())
def test_random_documents_validate_or_give_one_line_errors(text):
    """E for every input: ``vicontrol validate`` exits 0, or 2 with one line, never a
    traceback (an exception other than VicontrolError fails this test)."""
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "random.yaml"
        path.write_text(text, encoding="utf-8")
        err, out = io.StringIO(), io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            code = main(["validate", str(path)])
    assert code in (0, 2), (code, text)
    if code == 2:
        lines = [ln for ln in err.getvalue().splitlines() if ln.strip()]
        assert len(lines) == 1 and lines[0].startswith("error: "), err.getvalue()
    else:
        assert out.getvalue().startswith("ok: ")


def test_a_figure_process_that_cannot_start_draws_the_figures_here(tmp_path, capfd,
                                                                  monkeypatch):
    """fork fails (EAGAIN: too many processes): the figures are drawn in the run's process and
    the folder is written whole (was: the run folder lost, exit 4)."""
    import errno
    import multiprocessing

    _figures_where(monkeypatch, "forked")

    def no_fork(self):
        raise BlockingIOError(errno.EAGAIN, "Resource temporarily unavailable")

    monkeypatch.setattr(multiprocessing.get_context("fork").Process, "start", no_fork)
    out = tmp_path / "run"
    code, _, err = cli_in_process(capfd, "run", _scenario(tmp_path, duration=0.2), "--out", out)
    assert code == 0, err
    assert (out / "figures" / "force.png").is_file() and _leftovers(out) == []
    assert "figures not written" not in err
