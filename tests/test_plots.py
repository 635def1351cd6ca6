"""Figures of real (short) runs of the paper's Example 2: files exist, are PNGs, are not blank;
the drawing order, the axis ranges, the units and the limits they show."""

import gc
from dataclasses import replace

import matplotlib.image as mpl_image  # noqa: E402
import numpy as np
import pytest

import vicontrol as vc
from vicontrol.controllers import FBAVIC, FBIC, ImpedanceController
from vicontrol.disturbance import PaperDisturbance
from vicontrol.environment import Duffing, Environment, Surface
from vicontrol.generators import PBAVITG, ConstantImpedanceGenerator, Impedance
from vicontrol.plots import plot_compare, plot_run
from vicontrol.plots.style import LINE
from vicontrol.simulation import SimulationSettings, Simulator
from vicontrol.trajectory import paper_sinusoid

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
                     "fls.png", "torque.png", "joints.png", "force_penetration.png"}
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
            "impedance.png", "joints.png", "force_penetration.png"} == names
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
                                       "torque.png", "joints.png", "force_penetration.png"}
    for p in paths:
        _assert_png(p)
    assert not (tmp_path / "bare" / "fls.png").exists()
    assert not (tmp_path / "bare" / "impedance.png").exists()


def test_plot_compare(runs, imp_run, tmp_path):
    paths = plot_compare({**runs, "impedance": imp_run}, tmp_path / "cmp")
    names = {p.name for p in paths}
    assert names == {"compare_force.png", "compare_position_x.png", "compare_position_y.png",
                     "compare_impedance.png", "compare_fls.png", "compare_torque.png"}
    for p in paths:
        _assert_png(p)


def test_plot_compare_without_gen_and_ctrl(imp_run, tmp_path):
    bare = replace(imp_run, signals={k: v for k, v in imp_run.signals.items()
                                     if not k.startswith(("gen_", "ctrl_"))})
    names = {p.name for p in plot_compare({"a": bare, "b": bare}, tmp_path)}
    assert names == {"compare_force.png", "compare_position_x.png", "compare_position_y.png",
                     "compare_torque.png"}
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
    plot_run(runs["FBIC"], tmp_path / "r")  # one more: a leaked figure would stay counted
    gc.collect()
    n1 = sum(isinstance(o, matplotlib.figure.Figure) for o in gc.get_objects())
    assert n1 <= n0


# ------------------------------------------------------------------ what the figures show
@pytest.fixture
def captured(monkeypatch):
    """The figures of a plot call by file name, kept (not written, not cleared)."""
    import vicontrol.plots.compare as compare_module
    import vicontrol.plots.run as run_module

    figs = {}

    def keep(fig, path, written, dpi=None):
        figs[path.name] = fig
        written.append(path)

    monkeypatch.setattr(run_module, "save", keep)
    monkeypatch.setattr(compare_module, "save", keep)
    return figs


def _lines(ax):
    return [ln for ln in ax.get_lines() if ln.get_label() and not ln.get_label().startswith("_")
            and len(ln.get_xdata()) > 0]


def test_proposed_method_drawn_last_and_thicker(runs, imp_run, tmp_path, captured):
    # given in the "wrong" order: the proposed FBAVIC first
    plot_compare({"FBAVIC": runs["FBAVIC"], "FBIC": runs["FBIC"], "impedance": imp_run},
                 tmp_path, dpi=40)
    a, b = captured["compare_force.png"].axes[:2]
    for ax in (a, b):
        runs_drawn = [ln for ln in _lines(ax) if ln.get_label() in ("FBAVIC", "FBIC",
                                                                   "impedance")]
        assert runs_drawn[-1].get_label() == "FBAVIC"
        assert all(runs_drawn[-1].get_linewidth() > ln.get_linewidth() for ln in runs_drawn[:-1])
        assert all(ln.get_alpha() is not None and ln.get_alpha() < 1 for ln in runs_drawn[:-1])
    # f_d dashed, on top of every run
    fd = next(ln for ln in _lines(a) if ln.get_label().startswith("f_d"))
    assert fd.get_linestyle() == "--"
    assert fd.get_zorder() > max(ln.get_zorder() for ln in _lines(a) if ln is not fd)


def test_method_colours_fixed_across_figures(runs, imp_run, tmp_path, captured):
    from vicontrol.plots.style import METHOD_COLOURS

    plot_compare({"FBIC": runs["FBIC"], "FBAVIC": runs["FBAVIC"]}, tmp_path / "a", dpi=40)
    colours = {ln.get_label(): ln.get_color() for ln in _lines(
        captured["compare_force.png"].axes[0])}
    assert colours["FBAVIC"] == METHOD_COLOURS["fbavic"]
    assert colours["FBIC"] == METHOD_COLOURS["fbic"]
    plot_run(runs["FBIC"], tmp_path / "b", label="FBIC", dpi=40)
    f = next(ln for ln in _lines(captured["force.png"].axes[0]) if ln.get_label() == "f (actual)")
    assert f.get_color() == METHOD_COLOURS["fbic"]


def test_force_error_axis_excludes_entry_transient(runs, tmp_path, captured):
    from vicontrol.plots.series import ENTRY_TRANSIENT, entry_transient, force_error

    r = runs["FBIC"]
    plot_run(r, tmp_path, label="FBIC", dpi=40)
    ax = captured["force.png"].axes[1]
    e = force_error(r)
    mask = entry_transient(r)
    assert mask.any() and np.all(r.t[mask] - r.t[np.argmax(mask)] < ENTRY_TRANSIENT)
    after = e[~mask & np.isfinite(e)]
    lo, hi = ax.get_ylim()
    assert lo <= after.min() and after.max() <= hi  # the contact-phase error is in view
    entry_peak = np.nanmax(np.abs(e[mask]))
    assert entry_peak > max(abs(lo), abs(hi))  # the -F_d step at contact is clipped ...
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("entry transient" in t for t in labels)  # ... and marked
    assert any("off scale" in t for t in labels)


def test_positions_in_mm(runs, tmp_path, captured):
    r = runs["FBAVIC"]
    plot_run(r, tmp_path, dpi=40)
    a, b = captured["position_y.png"].axes[:2]
    assert a.get_ylabel() == "y [mm]" and b.get_ylabel() == "error [mm]"
    y = next(ln for ln in _lines(a) if ln.get_label() == "y (actual)")
    np.testing.assert_allclose(y.get_ydata(), 1e3 * r.signals["X"][:, 1])
    plot_compare(runs, tmp_path / "c", dpi=40)
    assert captured["compare_position_x.png"].axes[0].get_ylabel() == "x [mm]"


def test_impedance_online_values_on_their_own_axis(runs, tmp_path, captured):
    r = runs["FBAVIC"]
    plot_run(r, tmp_path, dpi=40)
    fig = captured["impedance.png"]
    m_ax = next(ax for ax in fig.axes if ax.get_ylabel() == "m_d [kg]")
    twin = next(ax for ax in fig.axes if ax.get_ylabel() == "online M_d(t) [kg]")
    lo, hi = m_ax.get_ylim()
    m_d = r.signals["gen_m_d"]
    # the m_d in use fills its axis, not flat on zero under the online M_d(t) scale
    assert lo <= m_d.min() <= m_d.max() <= hi and hi - lo < 10 * max(np.ptp(m_d), 1.0)
    assert any(ln.get_label().startswith("M_d(t)") for ln in twin.get_lines())


def test_joint_torque_and_penetration_figures_show_limits(runs, tmp_path, captured):
    r = runs["FBAVIC"]
    plot_run(r, tmp_path, dpi=40)
    # joint angles: the region beyond each limit shaded, the axis covering the limits
    lo_lim, hi_lim = (np.asarray(v) for v in r.meta["position_limit"])
    for j, ax in enumerate(captured["joints.png"].axes):
        lo, hi = ax.get_ylim()
        assert lo < lo_lim[j] and hi_lim[j] < hi
        assert any(p.get_label() == "beyond the joint limits" for p in ax.patches)
        q = next(ln for ln in _lines(ax) if ln.get_label().startswith("q ("))
        np.testing.assert_allclose(q.get_ydata(), r.signals["q"][:, j])
    # torque: applied and commanded per joint, the effort limit drawn at +-meta["effort_limit"]
    limit = r.meta["effort_limit"]
    for j, ax in enumerate(captured["torque.png"].axes):
        labels = [ln.get_label() for ln in ax.get_lines()]
        assert "applied" in labels and any(lab.startswith("commanded") for lab in labels)
        levels = sorted(ln.get_ydata()[0] for ln in ax.get_lines()
                        if ln.get_color() == LINE["limit"]["color"])
        assert levels[0] == pytest.approx(-limit[j]) and levels[-1] == pytest.approx(limit[j])
    # force-penetration: recorded points in mm, and the contact model's curve
    ax = captured["force_penetration.png"].axes[0]
    assert ax.get_xlabel() == "penetration depth [mm]"
    model = next(ln for ln in ax.get_lines() if "model" in ln.get_label())
    d = model.get_xdata() * 1e-3
    np.testing.assert_allclose(model.get_ydata(), [Duffing.from_paper(2.0).force(x) for x in d])


def test_saturated_samples_shaded(runs, tmp_path, captured):
    sat = np.zeros_like(runs["FBIC"].signals["tau_applied"], bool)
    sat[100:120, 0] = True
    r = replace(runs["FBIC"], signals={**runs["FBIC"].signals, "saturated": sat})
    plot_run(r, tmp_path, dpi=40)
    fig = captured["torque.png"]
    assert "saturated" in fig.get_suptitle()
    assert any(p.get_label() == "saturated (20 steps)" for p in fig.axes[0].patches)


def test_paper_figure_in_title(runs, tmp_path, captured):
    plot_compare(runs, tmp_path, dpi=40, title={"force": "Paper Fig. 6"})
    assert captured["compare_force.png"].get_suptitle().startswith("Paper Fig. 6")
    assert not captured["compare_fls.png"].get_suptitle().startswith("Paper")
