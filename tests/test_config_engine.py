"""The generic schema engine and the strict YAML loader of vicontrol.config."""

import math
import os
import textwrap

import pytest

from vicontrol.config import (
    Bool,
    Float,
    Int,
    ListOf,
    Mapping,
    Matrix,
    OneOf,
    Section,
    Str,
    Vector,
    deep_merge,
    load_document,
    load_yaml,
    schema_markdown,
    validate,
)
from vicontrol.exceptions import ConfigError

GEN = OneOf(
    {
        "constant": Section({"b_d": Float("damping", unit="N s/m", min=0, default=10.0)}),
        "avitg": Section({"alpha": Float("adaptation rate", min=0, max=1, min_inclusive=False,
                                         default=0.5)}),
        "pbavitg": Section({
            "alpha": Float("adaptation rate", min=0, max=1, min_inclusive=False, default=0.5),
            "beta": Float("penalty gain", unit="1/s", min=0, default=2.0),
        }, doc="Penalty-based adaptive generator."),
    },
    "impedance generator",
    default_variant="constant",
)

SCHEMA = Section({
    "robot": Section({
        "urdf": Str("URDF file or example-robot-data name"),
        "frame": Str("task frame", default="ee"),
    }, "The arm."),
    "controller": Section({
        "k_s": Vector("stiffness per axis", unit="N/m", length=2, min=0, min_inclusive=False,
                      default=[100.0, 100.0]),
        "m_d": Matrix("desired inertia", unit="kg", shape=(2, 2), positive_definite=True,
                      diagonal_ok=True, default=[1.0, 1.0]),
        "mode": Str("force law", choices=["constant", "avitg", "pbavitg"], default="constant"),
        "gain": Float("outer gain", default=None),
        "steps": Int("iterations", min=1, default=10),
        "log": Bool("log every step", default=False),
        "timing": Section({"dt": Float("time step", unit="s", min=0, min_inclusive=False,
                                       default=1e-3)}, "Timing.", default={}),
    }, "The force controller.", default={}),
    "generator": GEN,
    "perturb": Mapping(Section({"mass_scale": Float("mass factor", min=0, default=1.0)}),
                       "inertial perturbations", key_doc="link name", default={}),
    "probes": ListOf(Vector("point", length=2), "probe points", default=[]),
})


def check(data, match):
    with pytest.raises(ConfigError) as e:
        validate(data, SCHEMA, source="s.yaml")
    assert match in str(e.value), str(e.value)
    return e.value


BASE = {"robot": {"urdf": "arm.urdf"}, "generator": {"type": "avitg"}}


def doc(**sections):
    d = {k: dict(v) for k, v in BASE.items()}
    for k, v in sections.items():
        d[k] = v
    return d


def test_valid_document_fills_nested_defaults():
    out = validate(doc(controller={"k_s": [1, 2]}), SCHEMA, "s.yaml")
    c = out["controller"]
    assert c["k_s"] == [1.0, 2.0] and isinstance(c["k_s"][0], float)
    assert c["m_d"] == [[1.0, 0.0], [0.0, 1.0]]
    assert c["timing"] == {"dt": 1e-3} and c["gain"] is None and c["steps"] == 10
    assert out["generator"] == {"type": "avitg", "alpha": 0.5}
    assert out["robot"]["frame"] == "ee" and out["perturb"] == {} and out["probes"] == []
    # null for a field with a default means "the default"; a null section reads as {}
    out = validate(doc(controller={"steps": None, "timing": None}), SCHEMA)
    assert out["controller"]["steps"] == 10 and out["controller"]["timing"]["dt"] == 1e-3
    # the default variant when `type` is missing
    assert validate(doc(generator={}), SCHEMA)["generator"] == {"type": "constant", "b_d": 10.0}


def test_defaults_are_fresh_copies():
    a = validate(doc(), SCHEMA)
    a["controller"]["k_s"].append(1.0)
    assert validate(doc(), SCHEMA)["controller"]["k_s"] == [100.0, 100.0]


def test_unknown_key_suggests_and_lists_allowed():
    e = check(doc(controller={"k_z": [1, 2]}), "unknown key 'k_z' (did you mean 'k_s'?)")
    assert e.key_path == "controller.k_z" and e.source == "s.yaml"
    assert "allowed keys: k_s, m_d, mode, gain, steps, log, timing" in str(e)
    assert str(e).startswith("s.yaml: controller.k_z: ")


def test_unknown_key_of_a_variant_names_the_owner():
    e = check(doc(generator={"type": "avitg", "beta": 1.0}), "unknown key 'beta'")
    assert e.key_path == "generator.beta"
    assert "allowed keys for type 'avitg': type, alpha" in str(e)
    assert "'beta' is a key of type 'pbavitg'" in str(e)
    out = validate(doc(generator={"type": "pbavitg", "beta": 3}), SCHEMA)
    assert out["generator"] == {"type": "pbavitg", "alpha": 0.5, "beta": 3.0}


def test_oneof_unknown_type_suggests():
    e = check(doc(generator={"type": "pbavtig"}),
              "unknown type 'pbavtig' (did you mean 'pbavitg'?); "
              "allowed: 'constant', 'avitg', 'pbavitg'")
    assert e.key_path == "generator.type"
    check(doc(generator={"type": 3}), "expected a string, got integer 3")


def test_str_choice_suggests():
    e = check(doc(controller={"mode": "pbavtig"}),
              "got 'pbavtig' (did you mean 'pbavitg'?); allowed: 'constant', 'avitg', 'pbavitg'")
    assert e.key_path == "controller.mode"
    check(doc(controller={"mode": True}), "expected a string, got boolean true (YAML reads")


def test_missing_required_key_names_its_doc():
    e = check({"generator": {}, "robot": {}},
              "robot: missing required key 'urdf' (URDF file or example-robot-data name)")
    assert e.key_path == "robot"
    check({"generator": {}}, "s.yaml: missing required key 'robot'")


@pytest.mark.parametrize("text, fixed", [("1e3", "1.0e+3"), ("1.0e3", "1.0e+3"),
                                         ("-2.5E4", "-2.5e+4"), ("1e-4", "1.0e-4")])
def test_yaml11_exponent_string_hint(text, fixed):
    check(doc(controller={"gain": text}),
          f"controller.gain: got the string '{text}': YAML 1.1 reads a number with an exponent "
          f"but no decimal point")
    check(doc(controller={"gain": text}), f"; write {fixed}")


def test_exponent_hint_matches_what_pyyaml_reads(tmp_path):
    f = tmp_path / "n.yaml"
    f.write_text("a: 1e3\nb: 1.0e+3\nc: 1.0e-4\n")
    d = load_yaml(f)
    assert d == {"a": "1e3", "b": 1000.0, "c": 1e-4}  # the hint's spelling is a float


def test_non_finite_bool_and_wrong_types():
    check(doc(controller={"gain": math.nan}), "controller.gain: got nan: expected a finite number")
    check(doc(controller={"gain": math.inf}), "got inf: expected a finite number")
    check(doc(controller={"gain": -math.inf}), "got -inf: expected a finite number")
    check(doc(controller={"gain": False}),
          "got the boolean false (YAML reads yes/no/on/off as booleans)")
    check(doc(controller={"gain": [1]}), "expected a number, got list [1]")
    check(doc(controller={"gain": "12"}), "got string '12' (a quoted number is text")
    check(doc(controller={"steps": 3.0}), "expected an integer, got the number 3.0; write 3")
    check(doc(controller={"steps": 0}), "controller.steps: got 0, allowed: x >= 1")
    check(doc(controller={"log": "maybe"}), "expected true or false, got string 'maybe'")


def test_off_read_from_yaml_where_a_number_is_expected(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("robot: {urdf: a.urdf}\ngenerator: {type: pbavitg, beta: off}\n")
    with pytest.raises(ConfigError, match=r"generator\.beta: expected a number, got the boolean "
                                          r"false \(YAML reads yes/no/on/off as booleans\)"):
        validate(load_yaml(f), SCHEMA, str(f))


def test_out_of_range():
    check(doc(generator={"type": "pbavitg", "beta": -1}),
          "generator.beta: got -1, allowed: x >= 0")
    check(doc(generator={"type": "avitg", "alpha": 0}), "got 0, allowed: 0 < x <= 1")
    check(doc(generator={"type": "avitg", "alpha": 1.5}), "got 1.5, allowed: 0 < x <= 1")


def test_vector_length_and_bad_item():
    e = check(doc(controller={"k_s": [1, 2, 3]}), "expected 2 numbers, got 3")
    assert e.key_path == "controller.k_s"
    e = check(doc(controller={"k_s": [1, -3.0]}), "controller.k_s[1]: got -3.0, allowed: x > 0")
    assert e.key_path == "controller.k_s[1]"
    check(doc(controller={"k_s": 5}), "expected a list of 2 numbers, got integer 5")
    e = check(doc(probes=[[0, 0], [1, "x"]]), "probes[1][1]: expected a number, got string 'x'")
    assert e.key_path == "probes[1][1]"
    assert Vector(scalar_ok=True, min=0).validate(2, "v") == 2.0


def test_matrix_checks():
    e = check(doc(controller={"m_d": [[1, 0], [0, -1.2]]}),
              "controller.m_d: not positive definite: smallest eigenvalue -1.2")
    assert e.key_path == "controller.m_d"
    check(doc(controller={"m_d": [[1, 2], [0, 1]]}), "not symmetric: [0][1] = 2.0 but [1][0] = 0.0")
    check(doc(controller={"m_d": [[1, 0, 0], [0, 1, 0]]}), "expected a 2x2 matrix, got 2x3")
    check(doc(controller={"m_d": [[1, 0], [0]]}), "row 0 has 2 numbers, row 1 has 1")
    check(doc(controller={"m_d": [[1, 0], [0, ".nan"]]}), "controller.m_d[1][1]: expected a num")
    check(doc(controller={"m_d": [1, 2, 3]}), "controller.m_d: expected 2 numbers, got 3")


def test_mapping_paths_and_non_string_keys():
    e = check(doc(perturb={"link1": {"mass_scale": -1}}),
              "perturb.link1.mass_scale: got -1, allowed: x >= 0")
    assert e.key_path == "perturb.link1.mass_scale"
    out = validate(doc(perturb={"a": {}, "b": None}), SCHEMA)
    assert out["perturb"] == {"a": {"mass_scale": 1.0}, "b": {"mass_scale": 1.0}}
    check(doc(controller={True: 1}), "key true is not a string (YAML reads yes/no/on/off")
    check(doc(controller=[1]), "controller: expected a mapping (key: value lines), got list [1]")


def test_invalid_schema_default_fails_at_definition():
    with pytest.raises(TypeError, match="invalid default for 'x'"):
        Section({"x": Float(min=0, default=-1.0)})


# --------------------------------------------------------------------------------- loader


def write(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(textwrap.dedent(text))
    return path


def test_duplicate_key_names_both_lines(tmp_path):
    f = write(tmp_path / "d.yaml", """\
        generator:
          type: pbavitg
          alpha: 0.1
          beta: 2.0
          alpha: 0.2
        """)
    with pytest.raises(ConfigError) as e:
        load_yaml(f)
    assert str(e.value) == (f"{f}: duplicate key 'alpha' at line 5 (first at line 3): "
                            "PyYAML would silently keep the last one")
    assert e.value.source == str(f)


def test_merge_key_override_is_not_a_duplicate(tmp_path):
    f = write(tmp_path / "m.yaml", """\
        base: &b {alpha: 1, beta: 2}
        gen:
          <<: *b
          alpha: 3
        """)
    assert load_yaml(f)["gen"] == {"alpha": 3, "beta": 2}


def test_yaml_errors(tmp_path):
    with pytest.raises(ConfigError, match="scenario file not found: .*nope.yaml"):
        load_yaml(tmp_path / "nope.yaml")
    f = write(tmp_path / "bad.yaml", "a: [1, 2\nb: 3\n")
    with pytest.raises(ConfigError) as e:
        load_yaml(f)
    assert str(e.value).startswith(f"{f}: YAML error at line ")
    assert "column" in str(e.value) and "expected ',' or ']'" in str(e.value)
    f = write(tmp_path / "tab.yaml", "a:\n\tb: 1\n")
    with pytest.raises(ConfigError, match=r"line 2, column 1: found character '\\t'"):
        load_yaml(f)
    f = write(tmp_path / "list.yaml", "- 1\n- 2\n")
    with pytest.raises(ConfigError, match="top level must be a mapping .*got a list"):
        load_yaml(f)
    f = write(tmp_path / "empty.yaml", "# nothing\n")
    with pytest.raises(ConfigError, match="the file is empty"):
        load_yaml(f)


def test_extends_chain_in_subfolders_and_path_keys(tmp_path):
    write(tmp_path / "common" / "robots" / "arm.urdf", "<robot/>")
    write(tmp_path / "common" / "root.yaml", """\
        robot: {urdf: robots/arm.urdf, frame: ee}
        controller: {k_s: [1, 2], steps: 5}
        generator: {type: pbavitg, alpha: 0.3, beta: 4.0}
        """)
    write(tmp_path / "common" / "mid.yaml", """\
        extends: root.yaml
        controller: {steps: 7}
        """)
    top = write(tmp_path / "runs" / "top.yaml", """\
        extends: [../common/mid.yaml]
        robot: {frame: tool}
        controller: {k_s: [3, 4], gain: null}
        """)
    d, files = load_document(top)
    assert files == [str((tmp_path / p).resolve()) for p in
                     ("common/root.yaml", "common/mid.yaml", "runs/top.yaml")]
    assert "extends" not in d
    assert d["robot"] == {"urdf": str((tmp_path / "common/robots/arm.urdf").resolve()),
                          "frame": "tool"}
    assert d["controller"] == {"k_s": [3, 4], "steps": 7, "gain": None}  # lists replaced
    assert d["generator"] == {"type": "pbavitg", "alpha": 0.3, "beta": 4.0}
    out = validate(d, SCHEMA, str(top))
    assert out["controller"]["steps"] == 7 and out["generator"]["beta"] == 4.0


def test_path_keys_relative_to_the_file_that_sets_them(tmp_path):
    write(tmp_path / "base" / "b.yaml", "robot: {urdf: arm.urdf}\nother: {urdf: panda}\n")
    top = write(tmp_path / "top" / "t.yaml", "extends: ../base/b.yaml\nmesh: {urdf: m/x.urdf}\n")
    d, _ = load_document(top)
    assert d["robot"]["urdf"] == os.path.normpath(tmp_path.resolve() / "base" / "arm.urdf")
    assert d["mesh"]["urdf"] == os.path.normpath(tmp_path.resolve() / "top" / "m" / "x.urdf")
    assert d["other"]["urdf"] == "panda"  # a robot name, not a path
    d, _ = load_document(top, path_keys=())
    assert d["robot"]["urdf"] == "arm.urdf"
    # the child overriding the path makes it relative to the child
    top2 = write(tmp_path / "top" / "t2.yaml", "extends: ../base/b.yaml\nrobot: {urdf: c.urdf}\n")
    d, _ = load_document(top2)
    assert d["robot"]["urdf"] == os.path.normpath(tmp_path.resolve() / "top" / "c.urdf")


def test_type_switch_replaces_the_base_mapping(tmp_path):
    write(tmp_path / "b.yaml", "generator: {type: pbavitg, alpha: 0.3, beta: 4.0}\n")
    write(tmp_path / "same.yaml", "extends: b.yaml\ngenerator: {type: pbavitg, beta: 1.0}\n")
    top = write(tmp_path / "t.yaml", "extends: b.yaml\ngenerator: {type: avitg}\n")
    assert load_document(top)[0]["generator"] == {"type": "avitg"}
    assert load_document(tmp_path / "same.yaml")[0]["generator"] == {
        "type": "pbavitg", "alpha": 0.3, "beta": 1.0}
    assert deep_merge({"a": {"type": "x", "k": 1}}, {"a": {"k": 2}}) == {"a": {"type": "x", "k": 2}}



def test_a_surface_switched_from_a_base_plane_keeps_no_plane_key(tmp_path):
    """A base plane has no ``type:`` (its default); a sphere over it, by ``extends`` or by
    dotted overrides in either order, keeps none of the plane's keys; keys both types have
    stay (the controller's null space under another controller type)."""
    from pathlib import Path

    import vicontrol as vc
    from vicontrol.config.overrides import apply_overrides
    from vicontrol.config.scenario import SCENARIO

    ur5 = Path(__file__).resolve().parents[1] / "configs" / "arms" / "ur5"
    sphere = {"type": "sphere", "centre": [0.45, 0.1, -0.1], "radius": 0.2}
    top = write(tmp_path / "t.yaml", f"extends: {ur5 / 'fbavic.yaml'}\n"
                f"environment: {{surface: {sphere}}}\n".replace("'", ""))
    expected = {**sphere, "reference_point": None}
    assert vc.load_scenario(top).config["environment"]["surface"] == expected
    base = vc.load_scenario(ur5 / "fbavic.yaml")
    assert base.with_overrides({"environment.surface": sphere}).config[
        "environment"]["surface"] == expected
    dotted = {f"environment.surface.{k}": v for k, v in sphere.items()}
    for order in (dotted, dict(reversed(dotted.items()))):
        assert base.with_overrides(order).config["environment"]["surface"] == expected
    # without the schema the merge cannot know the plane's type: the keys leak (as before)
    doc = {"environment": {"surface": {"point": [0, 0, 0.1], "normal": [0, 0, 1]}}}
    leaked = apply_overrides(doc, {"environment.surface": sphere})["environment"]["surface"]
    assert set(leaked) == {"point", "normal", *sphere}
    kept = apply_overrides(doc, {"environment.surface": sphere}, SCENARIO)
    assert kept["environment"]["surface"] == sphere
    # a key of both types stays: the base's null space under the impedance controller
    impedance = vc.load_scenario(ur5 / "impedance.yaml").config["controller"]
    assert impedance["type"] == "impedance" and impedance["null_space"]["stiffness"] == 10.0
    # a sweep's grid over the type and the sphere's keys: each sample is a sphere alone
    from vicontrol.sweep.plan import check_sample, make_plan

    plan = make_plan(ur5 / "fbavic.yaml", {"environment.surface.type": ["sphere"],
                                           "environment.surface.centre": [sphere["centre"]],
                                           "environment.surface.radius": [0.2, 0.25]}, None, 0)
    for sample in plan.samples:
        assert set(sample.doc["environment"]["surface"]) == set(sphere)
        check_sample(sample, plan.source, plan.files, build=False)
    # the same type, explicit over implicit: merged key by key
    plane = apply_overrides(doc, {"environment.surface.type": "plane"}, SCENARIO)
    assert plane["environment"]["surface"] == {**doc["environment"]["surface"], "type": "plane"}

def test_extends_cycle_and_errors(tmp_path):
    write(tmp_path / "a.yaml", "extends: sub/b.yaml\nx: 1\n")
    write(tmp_path / "sub" / "b.yaml", "extends: ../a.yaml\n")
    with pytest.raises(ConfigError) as e:
        load_document(tmp_path / "a.yaml")
    a, b = (str((tmp_path / p).resolve()) for p in ("a.yaml", "sub/b.yaml"))
    assert f"extends cycle: {a} -> {b} -> {a}" in str(e.value)
    assert e.value.key_path == "extends"
    write(tmp_path / "m.yaml", "extends: missing.yaml\n")
    with pytest.raises(ConfigError, match="extends: base file not found: .*missing.yaml"):
        load_document(tmp_path / "m.yaml")
    write(tmp_path / "n.yaml", "extends: {a: 1}\n")
    with pytest.raises(ConfigError, match="extends: expected a file name or a list of file names"):
        load_document(tmp_path / "n.yaml")


# --------------------------------------------------------------------------------- docs


def test_schema_markdown():
    md = schema_markdown(SCHEMA, "Scenario file")
    assert md == schema_markdown(SCHEMA, "Scenario file")  # deterministic
    assert md.startswith("# Scenario file\n\n## top level\n")
    assert "| key | type | unit | default | allowed | description |" in md
    assert "## controller.timing\n\nTiming.\n" in md
    assert "| `controller.timing.dt` | number | s | `0.001` | x > 0 | time step |" in md
    assert ("| `controller.k_s` | list of 2 numbers | N/m | `[100.0, 100.0]` | each x > 0 | "
            "stiffness per axis |") in md
    assert "| `robot.urdf` | string |  | required |  | URDF file or example-robot-data name |" in md
    assert "| `controller.gain` | number or null |  | `null` |  | outer gain |" in md
    assert "## generator (type: pbavitg)\n\nPenalty-based adaptive generator.\n" in md
    assert "| `generator.beta` | number | 1/s | `2.0` | x >= 0 | penalty gain |" in md
    assert "| `generator.type` | string |  | `'constant'` | 'constant' |" in md
    assert "## perturb.<link name>" in md
    assert "| `perturb.<link name>.mass_scale` | number |  | `1.0` | x >= 0 | mass factor |" in md


def test_old_import_paths_are_the_engine_and_the_renderer():
    import vicontrol.config as config
    from vicontrol.config import docs, engine, schema

    for name in schema.__all__:
        home = docs if name == "schema_markdown" else engine
        assert getattr(schema, name) is getattr(home, name), name
        assert getattr(config, name) is getattr(home, name), name
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        _ = schema.nope


def test_engine_re_exports_the_leaf_fields_and_the_text_helpers():
    from vicontrol.config import engine, fields, text

    for name in engine.__all__:
        home = fields if name in fields.__all__ else text if name in text.__all__ else engine
        assert getattr(engine, name) is getattr(home, name), name
    assert set(fields.__all__) <= set(engine.__all__)
    assert {"join_key", "show"} <= set(engine.__all__)


def test_config_docs_module_writes_the_page_without_warnings(tmp_path):
    # importing vicontrol (and so vicontrol.config) must not import vicontrol.config.docs: runpy
    # warns when the module it is about to run as __main__ is already imported
    import subprocess
    import sys

    from vicontrol.config.docs import config_markdown

    out = tmp_path / "config.md"
    env = {**os.environ, "PYTHONWARNINGS": "error::RuntimeWarning"}
    run = subprocess.run([sys.executable, "-m", "vicontrol.config.docs", str(out)], env=env,
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0 and run.stderr == "", run.stderr
    assert out.read_text(encoding="utf-8") == config_markdown()
