"""``extends:`` when a child file changes the kind of a one-of section (``type:``, ``dist:``).

One rule, whether the base writes its kind or leaves it to the section's default: a change of
kind keeps of the base only the settings the two kinds share (one field of the schema for both)
and keys the old kind does not have, and the child's keys are merged onto them; the same kind
merges key by key. The selecting key is the schema's (``dist:`` for the Monte Carlo
distributions), for scenarios (``load_scenario``) and for sweeps (``make_plan``, what
``vicontrol sweep`` and ``run_sweep`` read a file with).
"""

from pathlib import Path

import pytest

import vicontrol as vc
from vicontrol.config.scenario import Scenario
from vicontrol.exceptions import ConfigError
from vicontrol.sweep import run_sweep
from vicontrol.sweep.plan import check_sample, make_plan

from .helpers import ARMS, EXAMPLE2_FBAVIC, PAPER, scenario_text

PANDA_BASE = ARMS / "panda" / "base.yaml"  # no controller section: its kind is the default
MONTE_CARLO = PAPER / "montecarlo" / "example2_fbavic.yaml"
POINT = "environment.surface.point"  # a normal distribution in MONTE_CARLO


def write(path: Path, text: str) -> Path:
    """``path`` from YAML text, ``PANDA`` replaced by the Panda base."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text.replace("PANDA", str(PANDA_BASE)), encoding="utf-8")
    return path


def controller_base(folder: Path, written: bool) -> Path:
    """A Panda base whose FBAVIC controller writes ``type: fbavic`` or leaves it implied."""
    kind = "  type: fbavic\n" if written else ""
    return write(folder / "base.yaml", "extends: PANDA\ncontroller:\n" + kind + (
        "  k_s: 400.0\n"
        "  w0: 3.0\n"
        "  force_feedforward: false\n"
        "  null_space: {stiffness: 7.0, damping: 1.5}\n"
        "  singularity: {threshold: 0.05, max_damping: 0.01}\n"))


def flat(doc_controller: dict) -> dict:
    """The validated controller of the Panda base with ``doc_controller`` written whole (no
    ``extends`` change of kind): what a merge must give."""
    doc = vc.load_scenario(PANDA_BASE).document
    doc = {**doc, "controller": doc_controller}
    return Scenario.from_dict(doc).config["controller"]


@pytest.mark.parametrize("written", [True, False], ids=["written", "implied"])
def test_a_b_change_of_controller_type_keeps_the_settings_both_types_share(tmp_path, written):
    """(a) base ``type: fbavic`` written, (b) implied: the same result. The impedance
    controller keeps the base's null_space and singularity (settings of every controller), not
    k_s or w0 (FBAVIC's only) nor force_feedforward (a key of both, not the same setting)."""
    controller_base(tmp_path, written)
    child = write(tmp_path / "child.yaml", "extends: base.yaml\n"
                  "controller: {type: impedance, stiffness: 900.0, null_space: {damping: 2.5}}\n")
    sc = vc.load_scenario(child)
    expected_doc = {"type": "impedance",
                    "null_space": {"stiffness": 7.0, "damping": 2.5},
                    "singularity": {"threshold": 0.05, "max_damping": 0.01},
                    "stiffness": 900.0}
    assert sc.document["controller"] == expected_doc
    assert sc.config["controller"] == flat(expected_doc)
    assert sc.config["controller"]["null_space"]["stiffness"] == 7.0
    assert sc.config["controller"]["force_feedforward"] is True  # impedance's default
    # the same change by dotted overrides (a sweep's grid, with_overrides), in either order
    base = vc.load_scenario(tmp_path / "base.yaml")
    dotted = {"controller.type": "impedance", "controller.stiffness": 900.0,
              "controller.null_space.damping": 2.5}
    for order in (dotted, dict(reversed(dotted.items()))):
        assert base.with_overrides(order).config["controller"] == sc.config["controller"]


@pytest.mark.parametrize("written", [True, False], ids=["written", "implied"])
def test_a_b_fbavic_to_fbic_keeps_every_key(tmp_path, written):
    """FBIC has every setting of FBAVIC (the same fields): a change between them keeps all."""
    controller_base(tmp_path, written)
    child = write(tmp_path / "child.yaml", "extends: base.yaml\ncontroller: {type: fbic}\n")
    assert vc.load_scenario(child).document["controller"] == {
        "type": "fbic", "k_s": 400.0, "w0": 3.0, "force_feedforward": False,
        "null_space": {"stiffness": 7.0, "damping": 1.5},
        "singularity": {"threshold": 0.05, "max_damping": 0.01}}


@pytest.mark.parametrize("written", [True, False], ids=["written", "implied"])
def test_a_b_change_of_generator_type_keeps_the_keys_every_generator_has(tmp_path, written):
    """free, surface_error and force_ramp are the same settings in every generator: they come
    along; the contact impedance is each type's own (a pbavitg's has k_d, an avitg's has not)
    and does not, with or without a written base type (the default type is constant)."""
    head = "  type: pbavitg\n  alpha: 0.002\n" if written else ""
    write(tmp_path / "base.yaml", "extends: PANDA\ngenerator:\n" + head + (
        "  free: {m_d: 1.0, b_d: 60.0, k_d: 600.0}\n"
        "  contact: {m_d: 2.0, b_d: 30.0, k_d: 40.0}\n"
        "  surface_error: 0.002\n"
        "  force_ramp: 0.1\n"))
    child = write(tmp_path / "child.yaml", "extends: base.yaml\n"
                  "generator: {type: avitg, sigma: 0.0005, contact: {b_d: 20.0}}\n")
    sc = vc.load_scenario(child)
    assert sc.document["generator"] == {
        "type": "avitg", "sigma": 0.0005, "contact": {"b_d": 20.0},
        "free": {"m_d": 1.0, "b_d": 60.0, "k_d": 600.0}, "surface_error": 0.002,
        "force_ramp": 0.1}
    gen = sc.config["generator"]
    assert gen["contact"] == {"m_d": 1.0, "b_d": 20.0}
    assert (gen["force_ramp"], gen["surface_error"]) == (0.1, 0.002)
    assert gen["free"] == {"m_d": 1.0, "b_d": 60.0, "k_d": 600.0}


def test_a_a_motion_replaced_by_another_type_keeps_no_key_of_the_same_name(tmp_path):
    """A sinusoid's phase (one per axis) is not a circle's (one angle): a circle written over
    a sinusoid validates, with the circle's default phase."""
    circle = "{type: circle, centre: [0.45, 0.1, 0.08], radius: 0.08, omega: 1.5}"
    child = write(tmp_path / "child.yaml", f"extends: {ARMS / 'ur5' / 'fbavic.yaml'}\n"
                  f"desired:\n  motion: {circle}\n")
    sc = vc.load_scenario(child)
    assert sc.document["desired"]["motion"] == {
        "type": "circle", "centre": [0.45, 0.1, 0.08], "radius": 0.08, "omega": 1.5}
    assert sc.config["desired"]["motion"]["phase"] == 0.0


def monte_carlo_child(tmp_path: Path, dist: str) -> Path:
    return scenario_text(tmp_path, f"extends: {MONTE_CARLO}\nsweep:\n  monte_carlo:\n"
                                   f"    {POINT}: {dist}\n")


def test_c_a_monte_carlo_distribution_changed_from_normal_to_uniform(tmp_path):
    """(c) The child's uniform distribution, with none of the base's normal keys (mean, std),
    read by the scenario loader and by the sweep's; the other distributions are the base's."""
    child = monte_carlo_child(tmp_path, "{dist: uniform, low: [0.99, 0.0, 0.0], "
                                        "high: [1.01, 0.0, 0.0]}")
    uniform = {"dist": "uniform", "low": [0.99, 0.0, 0.0], "high": [1.01, 0.0, 0.0]}
    base = vc.load_scenario(MONTE_CARLO).config["sweep"]["monte_carlo"]
    assert base[POINT]["dist"] == "normal"  # the premise: the base's is normal
    sc = vc.load_scenario(child)
    assert sc.document["sweep"]["monte_carlo"][POINT] == uniform
    assert sc.config["sweep"]["monte_carlo"] == {**base, POINT: uniform}
    plan = make_plan(child, None, 5, 3)
    assert plan.spec["monte_carlo"] == {**base, POINT: uniform}
    for sample in plan.samples:
        x = sample.overrides[POINT]
        assert 0.99 <= x[0] < 1.01 and x[1:] == [0.0, 0.0]
        assert sample.doc["environment"]["surface"]["point"] == x
        check_sample(sample, plan.source, plan.files, build=False)


def test_c_a_changed_distribution_runs_in_a_sweep(tmp_path):
    """``run_sweep`` (``vicontrol sweep``) records and draws the child's distribution."""
    child = monte_carlo_child(tmp_path, "{dist: uniform, low: [0.99, 0.0, 0.0], "
                                        "high: [1.01, 0.0, 0.0]}")
    short = write(tmp_path / "short.yaml", f"extends: {child.name}\n"
                  "simulation: {duration: 0.02}\noutputs: {plots: false, csv: false}\n")
    r = run_sweep(short, monte_carlo=2, seed=1, out_dir=tmp_path / "out", workers=1,
                  plots=False, progress=False)
    assert r.ok and r.kind == "monte_carlo"
    assert all(0.99 <= s.overrides[POINT][0] < 1.01 for s in r.samples)


def test_c_other_changes_of_distribution(tmp_path):
    """normal -> lognormal keeps no mean (the mean of x is not the mean of log x): a child that
    writes none is told its mean is missing; integers -> choice keeps no low or high."""
    child = monte_carlo_child(tmp_path, "{dist: lognormal, sigma: [0.01, 0.0, 0.0]}")
    with pytest.raises(ConfigError, match="missing required key 'mean'") as e:
        vc.load_scenario(child)
    assert e.value.key_path == f"sweep.monte_carlo.{POINT}" and e.value.source == str(child)
    child = monte_carlo_child(tmp_path, "{dist: lognormal, mean: [0.0, -9.0, -9.0], "
                                        "sigma: [0.01, 0.0, 0.0]}")
    assert vc.load_scenario(child).document["sweep"]["monte_carlo"][POINT] == {
        "dist": "lognormal", "mean": [0.0, -9.0, -9.0], "sigma": [0.01, 0.0, 0.0]}
    seed = "nominal.random.seed"  # integers in the base
    path = scenario_text(tmp_path, f"extends: {MONTE_CARLO}\nsweep:\n  monte_carlo:\n"
                                   f"    {seed}: {{dist: choice, values: [1, 2]}}\n")
    assert make_plan(path, None, 1, 0).spec["monte_carlo"][seed] == {
        "dist": "choice", "values": [1, 2]}


@pytest.mark.parametrize("head", ["", "  type: fbavic\n"], ids=["implied", "written"])
def test_d_same_kind_merges_key_by_key(tmp_path, head):
    """(d) No change of kind (the base's type implied or written, the child's not written or
    the same): every key merged one by one, as before."""
    controller_base(tmp_path, written=False)
    child = write(tmp_path / "child.yaml", "extends: base.yaml\ncontroller:\n" + head +
                  "  k_s: 450.0\n  null_space: {damping: 2.5}\n")
    assert vc.load_scenario(child).document["controller"] == {
        **({"type": "fbavic"} if head else {}), "k_s": 450.0, "w0": 3.0,
        "force_feedforward": False, "null_space": {"stiffness": 7.0, "damping": 2.5},
        "singularity": {"threshold": 0.05, "max_damping": 0.01}}
    mc = monte_carlo_child(tmp_path, "{std: [0.001, 0.0, 0.0]}")
    normal = {"dist": "normal", "mean": [1.0, 0.0, 0.0], "std": [0.001, 0.0, 0.0]}
    assert vc.load_scenario(mc).config["sweep"]["monte_carlo"][POINT] == normal
    assert make_plan(mc, None, 1, 0).spec["monte_carlo"][POINT] == normal
    surface = scenario_text(tmp_path, "extends: BASE\nenvironment:\n"
                                      "  surface: {type: plane, point: [1.1, 0.0, 0.0]}\n")
    assert vc.load_scenario(surface).config["environment"]["surface"] == {
        "type": "plane", "point": [1.1, 0.0, 0.0], "normal": [-1.0, 0.0, 0.0]}


def test_e_a_bad_key_in_a_child_names_the_file_and_the_key_path(tmp_path):
    """(e) A typo in a child that changes a kind: the error names the child and the key."""
    controller_base(tmp_path, written=False)
    child = write(tmp_path / "child.yaml", "extends: base.yaml\n"
                  "controller: {type: impedance, stifness: 900.0}\n")
    with pytest.raises(ConfigError) as e:
        vc.load_scenario(child)
    assert e.value.source == str(child) and e.value.key_path == "controller.stifness"
    assert str(e.value).startswith(f"{child}: controller.stifness: unknown key 'stifness'")
    assert "did you mean 'stiffness'" in str(e.value)
    mc = monte_carlo_child(tmp_path, "{dist: uniform, low: 0.99, hihg: 1.01}")
    key = f"sweep.monte_carlo.{POINT}.hihg"
    for load in (vc.load_scenario, lambda p: make_plan(p, None, 2, 0)):
        with pytest.raises(ConfigError) as e:
            load(mc)
        assert e.value.source == str(mc) and e.value.key_path == key
        assert str(e.value).startswith(f"{mc}: {key}: unknown key 'hihg'")


def test_e_a_bad_value_carried_from_the_base_names_the_base(tmp_path):
    """A key the new kind keeps from the base with a bad value: the error names the base."""
    base = write(tmp_path / "base.yaml", "extends: PANDA\n"
                 "controller: {k_s: 400.0, null_space: {stiffness: -7.0}}\n")
    child = write(tmp_path / "child.yaml", "extends: base.yaml\ncontroller: {type: impedance}\n")
    with pytest.raises(ConfigError) as e:
        vc.load_scenario(child)
    assert e.value.key_path == "controller.null_space.stiffness"
    assert e.value.source == str(base.resolve()) and f"which {child} extends" in str(e.value)


@pytest.mark.parametrize("text", ["controller: {type: [impedance]}",
                                  "controller: {type: {a: 1}}",
                                  f"sweep: {{monte_carlo: {{{POINT}: {{dist: [uniform]}}}}}}"])
def test_a_kind_that_is_not_a_string_is_a_config_error(tmp_path, text):
    """A list or mapping as the kind of a child over an implied base: the usual error (was a
    TypeError from the merge, unhashable list)."""
    controller_base(tmp_path, written=False)
    child = write(tmp_path / "child.yaml", f"extends: {MONTE_CARLO}\n{text}\n")
    with pytest.raises(ConfigError, match=r"\.(type|dist): expected a string, got"):
        vc.load_scenario(child)
    child = write(tmp_path / "child2.yaml", f"extends: base.yaml\n{text}\n")
    with pytest.raises(ConfigError, match=r"\.(type|dist): expected a string, got"):
        vc.load_scenario(child)


def test_shipped_scenario_chains_unchanged():
    """The shipped files that rely on the rule: an impedance child of a base with an implied
    FBAVIC controller keeps its null space; a sphere over a base plane keeps none of its
    keys."""
    z1 = vc.load_scenario(ARMS / "z1" / "impedance.yaml").config["controller"]
    assert z1["type"] == "impedance" and z1["null_space"]["stiffness"] == 5.0
    assert z1["null_space"]["posture"] == [0.0, 1.8537, -1.2788, 1.049, 0.0, 0.0]
    ball = vc.load_scenario(ARMS / "ur5" / "sphere" / "fbavic.yaml").config
    assert ball["environment"]["surface"] == {
        "type": "sphere", "centre": [0.45, 0.10, -0.10], "radius": 0.2,
        "reference_point": [0.45, 0.10, 0.10]}
    assert vc.load_scenario(EXAMPLE2_FBAVIC).config["controller"]["type"] == "fbavic"


def test_e_a_bad_distribution_in_a_base_names_the_base(tmp_path):
    """``sweep.monte_carlo`` is keyed by key paths (``environment.surface.point``): a bad
    value a base sets there is blamed on the base, through the dotted key."""
    base = write(tmp_path / "base.yaml", f"extends: {MONTE_CARLO}\nsweep:\n  monte_carlo:\n"
                 f"    {POINT}: {{dist: normal, mean: [1.0, 0.0, 0.0], std: -0.1}}\n")
    child = write(tmp_path / "child.yaml", "extends: base.yaml\nsimulation: {duration: 0.1}\n")
    with pytest.raises(ConfigError) as e:
        vc.load_scenario(child)
    assert e.value.key_path.startswith(f"sweep.monte_carlo.{POINT}.")
    assert e.value.source == str(base.resolve()) and f"which {child} extends" in str(e.value)
