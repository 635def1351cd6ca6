"""Input hardening (issue "Reliability outside the loop"): docs/reliability.md, cases 18 to 21.

One parametrised table per class: ``YAML_CASES`` (the YAML front end: aliases, nesting, control
characters, bytes that are not UTF-8, size; through ``vicontrol validate``), ``BODY_CASES``
(physically impossible robot links, in the URDF), ``NOMINAL_CASES`` (the perturbed nominal model)
and ``API_CASES`` (wrong arguments of the Python API), then hypothesis property tests feeding
``vicontrol validate`` random bytes and random YAML-like text.
"""

from __future__ import annotations

import contextlib
import io
import tempfile
from pathlib import Path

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


def test_massless_frame_link_still_loads():
    xml = _second_link(MASS_TAG, '<mass value="0"/>')
    xml = _second_link(INERTIA_TAG, '<inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/>',
                       xml)
    vc.RobotModel.from_urdf_string(xml, "ee", ("x", "y"))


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
