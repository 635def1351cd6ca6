"""Figures of real (short) runs of the paper's Example 2: files exist, are PNGs, are not blank."""

import gc
from dataclasses import replace

import numpy as np
import pytest

import vicontrol as vc
from vicontrol.controllers import FBAVIC, FBIC, ImpedanceController
from vicontrol.disturbance import PaperDisturbance
from vicontrol.environment import Duffing, Environment, Surface
from vicontrol.generators import PBAVITG, ConstantImpedanceGenerator, Impedance
from vicontrol.plots import plot_compare, plot_run
from vicontrol.simulation import SimulationSettings, Simulator
from vicontrol.trajectory import paper_sinusoid

mpl_image = pytest.importorskip("matplotlib.image")

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
DURATION = 1.5  # s: free space, the contact transition at ~0.4 s and about 1 s in contact
F_D = 50.0  # N, Example 2


def _run(which):
    plant, nom = vc.paper_robot(), vc.paper_robot(nominal=True)
    env = Environment(Surface([1, 0, 0], [-1, 0, 0]), Duffing.from_paper(2.0))
    if which == "fbavic":
        gen, ctrl = PBAVITG([1, 0], 1.0, 1e-3, Duffing.from_paper(2.0)), FBAVIC(nom)
    elif which == "fbic":
        gen = ConstantImpedanceGenerator([1, 0], 1.0, 1e-3, contact=Impedance(1, 1, 1))
        ctrl = FBIC(nom)
    else:
        gen = PBAVITG([1, 0], 1.0, 1e-3, Duffing.from_paper(2.0),
                      contact=Impedance(1, 40, 400), alpha=0.02)
        ctrl = ImpedanceController(nom, stiffness=2000)
    sim = Simulator(plant, nom, ctrl, paper_sinusoid(), gen, env, F_D, PaperDisturbance(),
                    settings=SimulationSettings(duration=DURATION))
    return sim.run()


@pytest.fixture(scope="module")
def runs():
    out = {"FBAVIC": _run("fbavic"), "FBIC": _run("fbic")}
    for r in out.values():
        assert r.ok, r.stop_message
        assert r.signals["contact_phase"].any()
    return out


@pytest.fixture(scope="module")
def imp_run():
    return _run("imp")


def _assert_png(path, min_std=0.02):
    assert path.is_file(), path
    with open(path, "rb") as fh:
        assert fh.read(8) == PNG_SIGNATURE, path
    img = mpl_image.imread(path)
    assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 200
    assert float(np.std(img[..., :3])) > min_std, f"{path.name} looks blank"


def _open_figures():
    from matplotlib import _pylab_helpers

    return len(_pylab_helpers.Gcf.figs)


def test_plot_run_fbavic(runs, tmp_path):
    out = tmp_path / "fbavic" / "nested"
    paths = plot_run(runs["FBAVIC"], out, label="FBAVIC")
    names = {p.name for p in paths}
    assert names == {"force.png", "position_x.png", "position_y.png", "impedance.png",
                     "fls.png", "torque.png"}
    assert all(p.parent == out for p in paths)
    for p in paths:
        _assert_png(p)
    assert sorted(p.name for p in out.iterdir()) == sorted(names)


def test_plot_run_fbic_constant_generator(runs, tmp_path):
    # constant generator: gen_m_d/b_d/k_d but no gen_phi nor online M_d(t) ... still a figure
    r = runs["FBIC"]
    assert "gen_phi" not in r.signals
    paths = plot_run(r, tmp_path)
    names = {p.name for p in paths}
    assert {"force.png", "position_x.png", "position_y.png", "torque.png", "fls.png",
            "impedance.png"} == names
    for p in paths:
        _assert_png(p)


def test_plot_run_without_gen_and_ctrl_signals(imp_run, tmp_path):
    # the impedance controller records no FLS signals: no fls.png
    assert "ctrl_theta_norm" not in imp_run.signals
    names = {p.name for p in plot_run(imp_run, tmp_path / "imp")}
    assert {"force.png", "position_x.png", "position_y.png", "torque.png"} <= names
    assert "fls.png" not in names
    # and with every gen_/ctrl_ signal removed: only force, position and torque
    bare = replace(imp_run, signals={k: v for k, v in imp_run.signals.items()
                                     if not k.startswith(("gen_", "ctrl_"))})
    paths = plot_run(bare, tmp_path / "bare")
    assert {p.name for p in paths} == {"force.png", "position_x.png", "position_y.png",
                                       "torque.png"}
    for p in paths:
        _assert_png(p)
    assert not (tmp_path / "bare" / "fls.png").exists()
    assert not (tmp_path / "bare" / "impedance.png").exists()


def test_plot_compare(runs, imp_run, tmp_path):
    paths = plot_compare({**runs, "impedance": imp_run}, tmp_path / "cmp")
    names = {p.name for p in paths}
    assert names == {"compare_force.png", "compare_position_x.png", "compare_position_y.png",
                     "compare_impedance.png", "compare_fls.png"}
    for p in paths:
        _assert_png(p)


def test_plot_compare_without_gen_and_ctrl(imp_run, tmp_path):
    bare = replace(imp_run, signals={k: v for k, v in imp_run.signals.items()
                                     if not k.startswith(("gen_", "ctrl_"))})
    names = {p.name for p in plot_compare({"a": bare, "b": bare}, tmp_path)}
    assert names == {"compare_force.png", "compare_position_x.png", "compare_position_y.png"}
    assert plot_compare({}, tmp_path / "empty") == []
    assert (tmp_path / "empty").is_dir()


def test_figures_are_released(runs, tmp_path):
    import matplotlib

    before = _open_figures()
    plot_run(runs["FBIC"], tmp_path / "a")
    plot_compare(runs, tmp_path / "b")
    assert _open_figures() == before
    # no growth over repeated calls: the figures are garbage (no global registry holds them)
    gc.collect()
    n0 = sum(isinstance(o, matplotlib.figure.Figure) for o in gc.get_objects())
    for k in range(3):
        plot_run(runs["FBIC"], tmp_path / f"r{k}")
    gc.collect()
    n1 = sum(isinstance(o, matplotlib.figure.Figure) for o in gc.get_objects())
    assert n1 <= n0
