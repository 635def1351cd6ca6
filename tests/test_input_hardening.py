"""Input hardening (issue "Reliability outside the loop"): docs/reliability.md, cases 18 to 21,
and 27 to 30 (a user review).

One parametrised table per class: ``YAML_CASES`` (the YAML front end: aliases, nesting, control
characters, bytes that are not UTF-8, size; through ``vicontrol validate``), ``BODY_CASES``
(physically impossible robot links, in the URDF), ``NOMINAL_CASES`` (the perturbed nominal model)
and ``API_CASES`` (wrong arguments of the Python API), ``KEY_PATH_CASES`` (errors at their full
key path), then hypothesis property tests feeding
``vicontrol validate`` random bytes and random YAML-like text.
"""

from __future__ import annotations

import contextlib
import io
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import vicontrol as vc
from vicontrol.cli import main
from vicontrol.config import loader
from vicontrol.config.scenario import Scenario, load_scenario
from vicontrol.exceptions import ConfigError, InvalidInertia, ParameterError, RobotLoadError
from vicontrol.robot.uncertainty import perturb_inertials
from vicontrol.simulation import SimulationSettings

from .helpers import PAPER, ROOT, cli_in_process, one_line_error, scenario_text

TWO_LINK = ROOT / "robots" / "two_link_paper.urdf"
FOUR_DOF = ROOT / "tests" / "fixtures" / "four_dof_arm.yaml"
EX2 = PAPER / "example2_fbavic.yaml"
#: The first link's inertia in the two-link URDF (link1).
INERTIA_TAG = '<inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/>'
MASS_TAG = '<mass value="1"/>'





def _bytes(folder: Path, data: bytes) -> Path:
    path = folder / "case.yaml"
    path.write_bytes(data.replace(b"BASE", str(EX2).encode()))
    return path


def _laughs(levels: int = 6, fan: int = 9) -> str:
    """Nested aliases: ``fan ** levels`` values once expanded, in about 40 bytes a level."""
    lines = ["extends: BASE", "description: ok", "l0: &l0 [lol]"]
    for i in range(1, levels + 1):
        lines.append(f"l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * fan) + "]")
    return "\n".join(lines) + "\n"


def _sparse(folder: Path, size: int) -> Path:
    """A file of ``size`` bytes that takes no disk space: a valid scenario, then zero bytes."""
    path = scenario_text(folder, "extends: BASE\n")
    with path.open("r+b") as f:
        f.truncate(size)
    return path


def _big_comment(folder: Path) -> Path:
    """A valid scenario made larger than the limit by a comment (it validates without one)."""
    return scenario_text(folder, "extends: BASE\n# " + "x" * loader.MAX_FILE_BYTES + "\n")


# ============================================================== 18: the YAML front end
#: (id, make(folder) -> scenario file, words in the one-line error)
YAML_CASES = [
    ("billion laughs", lambda d: scenario_text(d, _laughs()),
     [f"more than {loader.MAX_NODES} nodes", "through aliases", "billion laughs",
      "refused before they are expanded", "line 8"]),
    ("alias inside its own anchor", lambda d: scenario_text(
        d, "extends: BASE\ndescription: &a [*a]\n"),
     ["at line 2, column 18: alias *a refers to the node it is in", "recursive"]),
    ("10000 nested [", lambda d: scenario_text(
        d, "extends: BASE\ndescription: " + "[" * 10000 + "\n"),
     [f"nested more than {loader.MAX_NESTING} deep", f"at most {loader.MAX_NESTING} levels",
      "line 2"]),
    ("10000 nested [ closed", lambda d: scenario_text(d, "a: " + "[" * 10000 + "]" * 10000 + "\n"),
     [f"nested more than {loader.MAX_NESTING} deep"]),
    ("10000 nested {a:", lambda d: scenario_text(d, "a: " + "{a: " * 10000 + "\n"),
     [f"nested more than {loader.MAX_NESTING} deep"]),
    ("deep block mappings", lambda d: scenario_text(
        d, "".join(" " * i + f"k{i}:\n" for i in range(300))),
     [f"nested more than {loader.MAX_NESTING} deep", "line 100"]),
    ("deep block sequences", lambda d: scenario_text(d, "a:\n" + "- " * 5000 + "x\n"),
     [f"nested more than {loader.MAX_NESTING} deep"]),
    ("control character in a value", lambda d: scenario_text(
        d, "extends: BASE\ndescription: a\x07b\n"),
     ["control character U+0007 at line 2, column 15", "not allowed", "tab and line breaks"]),
    ("escape character in a key", lambda d: scenario_text(d, "extends: BASE\nna\x1bme: x\n"),
     ["control character U+001B at line 2, column 3"]),
    ("NUL byte", lambda d: _bytes(d, b"extends: BASE\nname: x\x00\n"),
     ["control character U+0000 at line 2, column 8"]),
    ("latin-1 byte", lambda d: _bytes(d, b"extends: BASE\ndescription: caf\xe9\n"),
     ["byte 0xe9 at line 2, column 17 is not UTF-8", "allowed: UTF-8 text"]),
    ("UTF-16 file", lambda d: _bytes(d, "extends: BASE\n".encode("utf-16")),
     ["byte 0xff at line 1, column 1 is not UTF-8"]),
    ("file over the size limit", _big_comment,
     ["the file has", f"allowed: at most {loader.MAX_FILE_BYTES} bytes (1 MiB)"]),
    ("64 MiB sparse file", lambda d: _sparse(d, 64 << 20),
     [f"the file has {64 << 20} bytes", f"at most {loader.MAX_FILE_BYTES} bytes"]),
    ("impossible date", lambda d: scenario_text(d, "extends: BASE\ndescription: 2001-02-30\n"),
     ["line 2, column 14", "timestamp value '2001-02-30'", "day is out of range"]),
    ("empty !!int", lambda d: scenario_text(d, "extends: BASE\ndescription: !!int ''\n"),
     ["line 2, column 14", "cannot read the tag:yaml.org,2002:int value ''"]),
    ("!!float of a word", lambda d: scenario_text(d, "extends: BASE\ndescription: !!float x\n"),
     ["cannot read the tag:yaml.org,2002:float value 'x'"]),
]


@pytest.mark.parametrize("name, make, words", YAML_CASES, ids=[c[0] for c in YAML_CASES])
def test_hostile_yaml_is_one_line_exit_2(tmp_path, capfd, name, make, words):
    path = make(tmp_path)
    code, out, err = cli_in_process(capfd, "validate", path)
    assert code == 2, (out, err)
    line = one_line_error(err)
    assert line.startswith(f"error: {path}: "), line  # every error names the file
    assert "allowed" in line or "cannot read" in line, line  # ... and what is allowed
    for w in words:
        assert w in line, line


def test_node_limit_without_aliases(tmp_path, monkeypatch):
    """The node count covers plain values too (the limit lowered so that the test is fast)."""
    monkeypatch.setattr(loader, "MAX_NODES", 100)
    path = scenario_text(tmp_path, "a: [" + ", ".join(["1"] * 200) + "]\n")
    with pytest.raises(ConfigError, match=r"more than 100 nodes; allowed: at most 100") as e:
        loader.load_yaml(path)
    assert e.value.source == str(path) and "through aliases" not in str(e.value)


def test_big_file_is_never_read(tmp_path, monkeypatch):
    """The size is checked before reading: nothing opens the file."""
    path = _big_comment(tmp_path)
    opened = []
    with monkeypatch.context() as m:
        for name in ("open", "read_text", "read_bytes"):
            m.setattr(Path, name, lambda self, *a, **k: opened.append(self))
        with pytest.raises(ConfigError, match="bytes"):
            loader.load_yaml(path)
    assert opened == []


def test_aliases_and_merge_keys_within_the_limits_still_load(tmp_path):
    path = scenario_text(tmp_path, "a: &a {x: 1, y: [1, 2]}\nb: {<<: *a, y: 3}\nc: [*a, *a]\n"
                 + _laughs(levels=3, fan=3).replace("extends: BASE\n", ""))
    doc = loader.load_yaml(path)
    assert doc["b"] == {"x": 1, "y": 3} and doc["c"] == [doc["a"], doc["a"]]
    assert doc["l3"][0][0] == doc["l1"] == [["lol"]] * 3


# ==================================================== 19: physically impossible links
#: (id, old text, new text, link named, words)
BODY_CASES = [
    ("negative mass", MASS_TAG, '<mass value="-1"/>', "link1",
     ["mass = -1", "allowed: a finite mass >= 0 [kg]"]),
    ("NaN mass", MASS_TAG, '<mass value="nan"/>', "link1", ["mass = nan", "finite mass >= 0"]),
    ("infinite mass", MASS_TAG, '<mass value="inf"/>', "link1", ["mass = inf"]),
    ("mass not a number", MASS_TAG, '<mass value="heavy"/>', "link1",
     ["mass = 'heavy' is not a number"]),
    ("negative moment", INERTIA_TAG,
     '<inertia ixx="-1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/>', "link1",
     ["not positive definite", "principal moments -1e-06, 1e-06, 1e-06", "moments >= 0"]),
    ("indefinite by products", INERTIA_TAG,
     '<inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="2e-6" ixz="0" iyz="0"/>', "link1",
     ["not positive definite", "principal moments -1e-06"]),
    ("NaN moment", INERTIA_TAG,
     '<inertia ixx="1e-6" iyy="1e-6" izz="nan" ixy="0" ixz="0" iyz="0"/>', "link1",
     ["not finite"]),
    ("Ixx + Iyy < Izz", INERTIA_TAG,
     '<inertia ixx="1e-6" iyy="1e-6" izz="3e-6" ixy="0" ixz="0" iyz="0"/>', "link1",
     ["violates the triangle inequality", "1e-06 + 1e-06 < 3e-06", "I1 + I2 >= I3"]),
    ("Iyy + Izz < Ixx", INERTIA_TAG,
     '<inertia ixx="5e-6" iyy="1e-6" izz="2e-6" ixy="0" ixz="0" iyz="0"/>', "link1",
     ["violates the triangle inequality", "1e-06 + 2e-06 < 5e-06"]),
    # the diagonal passes (2 + 2 >= 1, 2 + 1 >= 2) but the principal moments are 1, 1, 3
    ("only the principal moments show it", INERTIA_TAG,
     '<inertia ixx="2e-6" iyy="2e-6" izz="1e-6" ixy="-1e-6" ixz="0" iyz="0"/>', "link1",
     ["violates the triangle inequality", "principal moments 1e-06, 1e-06, 3e-06"]),
]


def _second_link(old: str, new: str, text: str | None = None) -> str:
    """The two-link URDF (or ``text``) with ``old`` replaced by ``new`` in link2 only."""
    text = TWO_LINK.read_text(encoding="utf-8") if text is None else text
    i = text.index('<link name="link2"')
    j = text.index(old, i)
    return text[:j] + new + text[j + len(old):]


@pytest.mark.parametrize("name, old, new, link, words", BODY_CASES, ids=[c[0] for c in BODY_CASES])
def test_impossible_link_names_the_link(capfd, name, old, new, link, words):
    xml = TWO_LINK.read_text(encoding="utf-8").replace(old, new, 1)
    with pytest.raises(RobotLoadError) as e:
        vc.RobotModel.from_urdf_string(xml, "ee", ("x", "y"), source="arm.urdf")
    msg = str(e.value)
    assert msg.startswith(f"bad URDF link in arm.urdf: link {link!r}: <inertial> "), msg
    assert "allowed: " in msg or "is not a number" in msg, msg
    for w in words:
        assert w in msg, msg
    assert capfd.readouterr().err == ""


def test_impossible_later_link_fails_vicontrol_validate(tmp_path, capfd):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(_second_link(MASS_TAG, '<mass value="-2"/>'), encoding="utf-8")
    path = scenario_text(tmp_path, f"extends: BASE\nrobot: {{urdf: {urdf}}}\n")
    code, out, err = cli_in_process(capfd, "validate", path)
    assert code == 2, (out, err)
    line = one_line_error(err)
    assert f"{path}: robot: bad URDF link in {urdf}: link 'link2'" in line, line
    assert "mass = -2" in line and "allowed: a finite mass >= 0 [kg]" in line, line


@pytest.mark.parametrize("inertia", [
    'ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"',  # a point mass
    'ixx="0" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"',  # a thin rod
    'ixx="1e-6" iyy="2e-6" izz="3.001e-6" ixy="0" ixz="0" iyz="0"',  # a plate, rounded
], ids=["point mass", "thin rod", "rounded thin plate"])
def test_limiting_bodies_still_load(inertia):
    xml = TWO_LINK.read_text(encoding="utf-8").replace(INERTIA_TAG, f"<inertia {inertia}/>", 1)
    vc.RobotModel.from_urdf_string(xml, "ee", ("x", "y"))


ZERO_INERTIAL = ('<inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" '
                 'iyz="0"/></inertial>')
POINT_KG = ('<inertial><mass value="1"/><inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" '
            'ixz="0" iyz="0"/></inertial>')


def test_massless_frame_link_still_loads():
    """A massless link on a fixed joint (the ee frame link, as Panda's panda_hand_tcp) loads,
    and so does a massless moving link whose subtree carries mass (link2, its ee of 1 kg)."""
    xml = TWO_LINK.read_text(encoding="utf-8").replace(
        '<link name="ee">', f'<link name="ee">{ZERO_INERTIAL}', 1)
    vc.RobotModel.from_urdf_string(xml, "ee", ("x", "y"))
    xml = _second_link(MASS_TAG, '<mass value="0"/>')
    xml = _second_link(INERTIA_TAG, '<inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/>',
                       xml)
    xml = xml.replace('<link name="ee">', f'<link name="ee">{POINT_KG}', 1)
    vc.RobotModel.from_urdf_string(xml, "ee", ("x", "y"))


# ======================================== 27: a moving joint that moves no mass
FOUR_DOF_URDF = FOUR_DOF.with_suffix(".urdf")


def _without_inertial(text: str, link: str) -> str:
    """``text`` with the ``<inertial>`` of ``link`` removed."""
    i = text.index(f'<link name="{link}"')
    j, k = text.index("<inertial>", i), text.index("</inertial>", i) + len("</inertial>")
    assert j < text.index("</link>", i)
    return text[:j] + text[k:]


def _massless_hand_scenario(folder: Path) -> Path:
    """The four-joint fixture arm and its scenario, with no <inertial> on the distal link
    ``hand`` (moved by ``wrist``; the ``tool`` frame link after it has none either)."""
    urdf = folder / "arm.urdf"
    urdf.write_text(_without_inertial(FOUR_DOF_URDF.read_text(encoding="utf-8"), "hand"),
                    encoding="utf-8")
    path = folder / "massless.yaml"
    path.write_text(f"extends: {FOUR_DOF}\nrobot: {{urdf: {urdf}}}\n", encoding="utf-8")
    return path


@pytest.mark.parametrize("command", ["validate", "run"])
def test_massless_distal_link_names_the_joint_exit_2(tmp_path, capfd, command):
    """A moving joint whose links have no mass makes M singular: exit 2 naming the joint and
    the fix (it was an internal error, exit 4, from deep in NumPy)."""
    path = _massless_hand_scenario(tmp_path)
    args = [command, path] + (["--out", tmp_path / "out"] if command == "run" else [])
    code, out, err = cli_in_process(capfd, *args)
    assert code == 2, (out, err)
    line = one_line_error(err)
    assert line.startswith(f"error: {path}: robot: bad URDF joint in {tmp_path / 'arm.urdf'}: "
                           "joint 'wrist' (revolute) moves no mass"), line
    for w in ["links it carries (hand, tool)", "total mass of 0 kg", "M is singular",
              "allowed: a positive mass", "give link 'hand' an <inertial> with a positive mass"]:
        assert w in line, line
    assert not (tmp_path / "out").exists()


def test_massless_subtree_checks():
    """The subtree mass counts locked joints' links upstream; a locked massless joint and a
    mimic follower (locked out of the model) are not checked; a massless prismatic joint and
    a point mass on the axis of the last joint (M singular though the mass is positive) are
    refused, naming the joint."""
    from vicontrol.robot.loading import load_urdf_string

    text = FOUR_DOF_URDF.read_text(encoding="utf-8")
    no_hand = _without_inertial(text, "hand")
    load_urdf_string(no_hand, locked_joints={"wrist": 0.0})  # locked: the forearm carries it
    with pytest.raises(RobotLoadError, match=r"joint 'elbow' \(revolute\) moves no mass: the "
                       r"links it carries \(forearm, hand, tool\)"):
        load_urdf_string(_without_inertial(no_hand, "forearm"), source="arm.urdf")
    slide = no_hand.replace('<joint name="wrist" type="revolute">',
                            '<joint name="wrist" type="prismatic">')
    with pytest.raises(RobotLoadError, match=r"joint 'wrist' \(prismatic\) moves no mass"):
        load_urdf_string(slide)
    # the hand a point mass on the wrist's axis (its origin, y axis): M has a zero eigenvalue
    on_axis = text.replace('<origin xyz="0.05 0 0"/>\n      <mass value="0.4"/>\n      <inertia '
                           'ixx="0.0002" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/>',
                           '<origin xyz="0 0 0"/>\n      <mass value="0.4"/>\n      <inertia '
                           'ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>')
    assert on_axis != text
    with pytest.raises(RobotLoadError, match=r"M is singular at the reference posture .* along "
                       r"joint 'wrist'"):
        load_urdf_string(on_axis)
    mimic = (ROOT / "tests" / "fixtures" / "mimic_gripper_arm.urdf").read_text(encoding="utf-8")
    # a massless mimic follower is locked out of the model: not checked, loads
    assert load_urdf_string(_without_inertial(mimic, "finger_right")).model.nv == 4


# ============================== 28-29: a name or a value reported at its full key path
def _non_convex_obj(folder: Path) -> str:
    """A tetrahedron with a vertex inside it, as an OBJ file in ``folder``."""
    (folder / "dent.obj").write_text(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 0.1 0.1 0.1\n"
        "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 5\nf 2 5 4\nf 3 4 5\n", encoding="utf-8")
    return "dent.obj"


#: (id, make(folder) -> override of Example 2, the full key path, words)
KEY_PATH_CASES = [
    ("task frame", lambda d: {"robot": {"task_frame": "tol"}}, "robot.task_frame",
     ["task frame 'tol' is not in the model", "the model has: ", "ee"]),
    ("locked joint", lambda d: {"robot": {"locked_joints": {"wrist": 0.0}}},
     "robot.locked_joints.wrist", ["locked joint 'wrist' is not a joint of ",
                                   "two_link_paper.urdf", "its joints are: joint1, joint2"]),
    ("nominal link", lambda d: {"nominal": {"links": {"uper": {"mass_scale": 1.1}}}},
     "nominal.links.uper", ["link 'uper' is not in the model", "base, link1, link2, ee"]),
    ("missing mesh file", lambda d: {"environment": {"surface": {"type": "mesh",
                                                                 "file": "nothere.stl"}}},
     "environment.surface.file", ["nothere.stl", "expected an existing mesh file"]),
    ("non-convex mesh file", lambda d: {"environment": {"surface": {
        "type": "mesh", "file": _non_convex_obj(d)}}},
     "environment.surface.file", ["dent.obj", "expected a convex mesh", "inside the hull"]),
    ("normal off the task axes", lambda d: {"environment": {"surface": {
        "point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]}}},
     "environment.surface.normal", ["[0.0, 0.0, 1.0]", "expected a normal with a component "
                                    "along the task's translational axes (x, y)"]),
]


@pytest.mark.parametrize("name, make, key, words", KEY_PATH_CASES,
                         ids=[c[0] for c in KEY_PATH_CASES])
def test_errors_carry_the_full_key_path(tmp_path, name, make, key, words):
    line = _validate_line(tmp_path, EX2, make(tmp_path))
    assert line.startswith(f"error: {tmp_path / 'nominal.yaml'}: {key}: "), line
    for w in words:
        assert w in line, line
    assert "(x, y, z)" not in line, line


def test_normal_off_a_rotation_only_task_names_its_axes():
    from vicontrol.environment import Duffing, Environment, Surface

    env = Environment(Surface([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]), Duffing(1.0, 1.0))
    with pytest.raises(ParameterError, match=r"translational axes \(x, y\)"):
        env.force_direction([0, 1])
    with pytest.raises(ParameterError, match=r"a task with a translational axis .* the task "
                       r"axes are rx, rz"):
        env.force_direction([3, 5])


# ============================================== 30: an initial.q away from X_d(0)
def _off_path(folder: Path, q: list[float], base: Path = FOUR_DOF) -> Path:
    path = folder / "off.yaml"
    path.write_text(yaml.safe_dump({"extends": str(base), "initial": {"q": q}}),
                    encoding="utf-8")
    return path


def test_initial_q_away_from_the_desired_start_warns(tmp_path, capfd, monkeypatch):
    """The fixture's start turned 0.55 rad about the base: the tool is about 19 cm from the
    first waypoint. It validates, with one warning naming initial.q and the distance in mm."""
    from vicontrol import checks

    q = [0.55, -0.6417, 1.6404, 1.761]
    arm = vc.RobotModel.from_urdf(FOUR_DOF_URDF, "tool")
    distance = float(np.linalg.norm(arm.frame_position(q) - [0.35, 0.0, 0.12]))
    assert 0.18 < distance < 0.2
    path = _off_path(tmp_path, q)
    code, out, err = cli_in_process(capfd, "validate", path)
    assert code == 0 and out.startswith("ok: "), (out, err)
    lines = [ln for ln in err.splitlines() if "initial.q" in ln]
    assert len(lines) == 1, err
    line = lines[0]
    assert line.startswith(f"warning: {path}: initial.q: the task point starts "
                           f"{distance * 1e3:.1f} mm from the desired start X_d(0)"), line
    assert "X_d(0) = [0.35, 0.0, 0.12] m" in line and "more than 10 mm" in line, line
    # the threshold is the one constant; the fixture as shipped starts on its path
    monkeypatch.setattr(checks, "INITIAL_OFFSET_WARNING", distance + 1e-3)
    assert "initial.q" not in cli_in_process(capfd, "validate", path)[2]
    monkeypatch.undo()
    assert "initial.q" not in cli_in_process(capfd, "validate", FOUR_DOF)[2]


def test_initial_offset_along_the_force_direction_of_a_contact_start_is_not_flagged(
        tmp_path, capfd):
    """A desired path inside the surface presses from t = 0 (the contact phase is on): the
    position along the force direction is force-controlled, not tracked. The fixture's path
    moved 3 cm down into the table from the start: no warning; moved 3 cm along x: one."""
    from vicontrol.checks import check_initial_position

    base = load_scenario(FOUR_DOF)
    doc = base.document
    waypoints = doc["desired"]["motion"]["waypoints"]
    down = [[x, y, z - 0.03] for x, y, z in waypoints]
    sim = base.with_overrides({"desired.motion.waypoints": down}).build()
    assert sim.generator.d @ sim.trajectory.sample(0.0)[0] >= sim.generator.x_e  # in contact
    assert check_initial_position(sim) == []
    aside = [[x + 0.03, y, z - 0.03] for x, y, z in waypoints]
    (warning,) = check_initial_position(
        base.with_overrides({"desired.motion.waypoints": aside}).build())
    assert "30.0 mm" in warning and "on the tangent plane" in warning, warning


# ================================================= 20: the perturbed nominal model
def _triangle_breaking_plant():
    """The two-link plant, whose URDF text (what perturb_inertials reads) breaks the triangle
    inequality of link1 after it was loaded: the nominal is checked on its own."""
    plant = vc.RobotModel.from_urdf(TWO_LINK, "ee", ("x", "y"))
    plant.urdf_xml = plant.urdf_xml.replace(
        INERTIA_TAG, '<inertia ixx="1e-6" iyy="1e-6" izz="3e-6" ixy="0" ixz="0" iyz="0"/>', 1)
    return plant


#: (id, make(folder) -> the error, key path, words)
NOMINAL_CASES = [
    ("mass overflows to inf", lambda d: _validate_line(d, FOUR_DOF, {
        "nominal": {"links": {"base_link": {"mass_scale": 1.0e308}}}}),
     "nominal.links.base_link.mass", ["mass = inf", "allowed: a finite mass >= 0 [kg]"]),
    ("triangle inequality", lambda d: _error_text(
        lambda: perturb_inertials(_triangle_breaking_plant(), {"link1": {"mass_scale": 1.1}}),
        InvalidInertia),
     "links.link1.inertia", ["violates the triangle inequality", "I1 + I2 >= I3"]),
]


def _validate_line(folder: Path, base: Path, override: dict) -> str:
    doc = {"extends": str(base), **override}
    path = folder / "nominal.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(["validate", str(path)])
    assert code == 2, err.getvalue()
    line = one_line_error(err.getvalue())
    assert str(path) in line, line
    return line


def _error_text(call, kind) -> str:
    with pytest.raises(kind) as e:
        call()
    return str(e.value)


@pytest.mark.parametrize("name, make, key, words", NOMINAL_CASES,
                         ids=[c[0] for c in NOMINAL_CASES])
def test_impossible_nominal_names_the_link(tmp_path, name, make, key, words):
    msg = make(tmp_path)
    assert key in msg, msg
    for w in words:
        assert w in msg, msg


# ======================================================== 21: Python API arguments
def _short_period_scenario(folder: Path):
    path = scenario_text(folder, "extends: BASE\nsimulation: {duration: 0.004, dt: 0.001, "
                 "control_period: 0.005}\n")
    return load_scenario(path).build()


#: (id, call(folder), exception type, words)
API_CASES = [
    ("from_dict robot: 5", lambda d: Scenario.from_dict({"robot": 5}), ConfigError,
     ["robot: ", "expected a mapping", "got integer 5"]),
    ("from_dict of a path", lambda d: Scenario.from_dict(str(EX2)), ConfigError,
     ["Scenario.from_dict takes the scenario document as a mapping", "got str",
      "load_scenario(path)"]),
    ("from_dict of None", lambda d: Scenario.from_dict(None), ConfigError,
     ["takes the scenario document as a mapping", "got NoneType"]),
    ("load_scenario of a dict", lambda d: load_scenario({"robot": {"urdf": "panda"}}),
     ConfigError, ["load_scenario takes the path of a scenario file", "got dict",
                   "Scenario.from_dict(doc)"]),
    ("load_scenario of a number", lambda d: load_scenario(5), ConfigError,
     ["load_scenario takes the path", "got int 5"]),
    ("control_period > duration", lambda d: SimulationSettings(
        duration=0.01, dt=0.001, control_period=0.02), ParameterError,
     ["control_period = 0.02", "at most duration = 0.01 s", "simulate nothing"]),
    ("control_period > duration in a file", _short_period_scenario, ConfigError,
     ["simulation.control_period: ", "at most duration = 0.004 s"]),
]


@pytest.mark.parametrize("name, call, kind, words", API_CASES, ids=[c[0] for c in API_CASES])
def test_python_api_errors_say_what_was_expected(tmp_path, name, call, kind, words):
    msg = _error_text(lambda: call(tmp_path), kind)
    for w in words:
        assert w in msg, msg


def test_control_period_equal_to_duration_is_allowed():
    assert SimulationSettings(duration=0.01, dt=0.001, control_period=0.01).substeps == 10


# ============================================================ property tests
#: Pieces of YAML-like text: structure, anchors and aliases, tags, quotes, escapes, control
#: characters, a byte-order mark, keys of the schema and a valid base.
_PIECES = ["[", "]", "{", "}", ":", ": ", ",", "-", "- ", "?", "? ", "&a ", "*a", "&b ", "*b",
           "<<: ", "!!int ", "!!float ", "!!timestamp ", "!!binary ", "!!python/name:x ", "!x ",
           "'", '"', "\\", "\\x07", "|", ">", "#", "%YAML 1.1\n", "---\n", "...\n", "\n", "\n  ",
           " ", "\t", "\x07", "\x00", "\x1b", "\x85", "\ufeff", "\ud800", "é", "x", "1", "1e3",
           ".nan", "2001-02-30", "0x", "null", "yes", "robot", "urdf", "simulation",
           "duration", "controller", "extends: BASE\n", "extends: [BASE, BASE]\n"]

_structural = st.lists(st.sampled_from(_PIECES), max_size=60).map("".join).map(
    lambda s: s.replace("BASE", str(EX2)).encode("utf-8", "surrogatepass"))
_random_bytes = st.one_of(st.binary(max_size=300), st.builds(
    lambda head, tail: f"extends: {EX2}\n".encode() + head + tail,
    st.binary(max_size=40), st.sampled_from([b"", b"\n", b"a: 1\n", b"\xff\xfe"])))


def _validate_never_raises(data: bytes) -> None:
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "random.yaml"
        path.write_bytes(data)
        err, out = io.StringIO(), io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            code = main(["validate", str(path)])
    assert code in (0, 2), (code, data)
    if code == 2:
        lines = [ln for ln in err.getvalue().splitlines() if ln.strip()]
        assert len(lines) == 1 and lines[0].startswith(f"error: {path}"), err.getvalue()
    else:
        assert out.getvalue().startswith("ok: ")


_PROPERTY = settings(max_examples=200, deadline=None, derandomize=True, database=None,
                     suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@_PROPERTY
@given(_structural)
def test_random_yaml_structure_validates_or_gives_one_line_errors(data):
    """``vicontrol validate`` on random structural YAML text exits 0 or 2, never raises."""
    _validate_never_raises(data)


@_PROPERTY
@given(_random_bytes)
def test_random_bytes_validate_or_give_one_line_errors(data):
    """``vicontrol validate`` on random bytes exits 0 or 2, never raises."""
    _validate_never_raises(data)


@pytest.mark.parametrize("args, words", [
    (["run", "x.yaml", "--bogus"], ["unrecognized arguments: --bogus", "vicontrol --help"]),
    (["sweep", "x.yaml", "--seed", "abc", "--monte-carlo", "2"],
     ["vicontrol sweep: argument --seed: invalid int value: 'abc'", "vicontrol sweep --help"]),
    (["frobnicate"], ["invalid choice: 'frobnicate'", "'run'", "'sweep'"]),
])
def test_bad_command_line_is_one_line_exit_2(capfd, args, words):
    with pytest.raises(SystemExit) as info:
        main(args)
    assert info.value.code == 2
    line = one_line_error(capfd.readouterr().err)
    assert all(w in line for w in words), line


@pytest.mark.parametrize("where, words", [
    (lambda d: d, ["it is a folder"]),
    (lambda d: d / "missing" / "x.md", ["its folder", "missing", "does not exist"]),
    (lambda d: d / "afile" / "x.md", ["a part of its path is a file"]),
])
def test_an_output_file_that_cannot_be_written_is_one_line_exit_2(tmp_path, capfd, where,
                                                                   words):
    (tmp_path / "afile").write_text("x")
    target = where(tmp_path)
    code, _, err = cli_in_process(capfd, "config-docs", "-o", target)
    assert code == 2
    line = one_line_error(err)
    assert str(target) in line and "choose another file" in line
    assert all(w in line for w in words), line


@pytest.mark.parametrize("value, key", [("-5", "controller.k_s"),
                                        ("[500.0, -3.0]", "controller.k_s[1]")])
def test_a_bad_inherited_value_names_the_file_that_sets_it(tmp_path, capfd, value, key):
    """b.yaml extends a.yaml, which sets a bad controller.k_s (a number, or one entry of a
    list): the error names a.yaml (where the value is written) and says that b.yaml extends
    it; a value b.yaml sets names b.yaml."""
    a = tmp_path / "a.yaml"
    a.write_text(f"extends: {EX2}\ncontroller: {{k_s: {value}}}\n", encoding="utf-8")
    b = tmp_path / "b.yaml"
    b.write_text("extends: a.yaml\n", encoding="utf-8")
    code, _, err = cli_in_process(capfd, "validate", b)
    line = one_line_error(err)
    assert code == 2 and line.startswith(f"error: {a}: {key}: got "), line
    assert f"(set in {a}, which {b} extends)" in line
    b.write_text("extends: a.yaml\ncontroller: {k_s: -7}\n", encoding="utf-8")
    code, _, err = cli_in_process(capfd, "validate", b)
    line = one_line_error(err)
    assert line.startswith(f"error: {b}: controller.k_s: got -7") and "set in" not in line


def test_an_output_file_is_written_through_a_link(tmp_path, capfd):
    """`-o link.md` where link.md is a symbolic link: its target gets the text, the link
    stays a link (a file the user names is written through, not replaced)."""
    target = tmp_path / "target.md"
    target.write_text("old", encoding="utf-8")
    link = tmp_path / "link.md"
    link.symlink_to(target)
    code, _, err = cli_in_process(capfd, "signals-docs", "-o", link)
    assert code == 0, err
    assert link.is_symlink() and target.read_text(encoding="utf-8").startswith("# Recorded")


def test_debug_is_kept_without_a_command(monkeypatch):
    """`vicontrol --debug` runs the default scenario with --debug (it was dropped)."""
    import vicontrol.cli as cli

    seen = []
    monkeypatch.setattr(cli, "cmd_run", lambda args: seen.append(args.debug) or 0)
    monkeypatch.setattr("sys.argv", ["vicontrol", "--debug"])
    assert cli.main(None) == 0 and seen == [True]
