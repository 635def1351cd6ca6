"""The figures of one run, laid out like the paper's: force, position per axis, impedance, FLS,
and the run's joint angles, torques and force-penetration curve (:func:`plot_run`)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib
import numpy as np

from vicontrol.plots.contact import force_penetration
from vicontrol.plots.envelope import line
from vicontrol.plots.panels import force_error_axis, impedance_row, ordered_runs
from vicontrol.plots.robot import joint_angles, torque
from vicontrol.plots.series import (
    axes_names,
    axis_unit,
    column,
    contact_phase,
    force_error,
    has_gen,
    impedance_panels,
)
from vicontrol.plots.style import DPI, LINE, RC, REF, figure, finish, prepare, save, shade, title

__all__ = ["plot_run"]


class _Out:
    """Where and how the figures of one call are written: folder, list written, dpi, the
    method's label and colour, and the paper figure each one reproduces."""

    def __init__(self, out: Path, label, dpi, paper: Mapping[str, str] | None, colour: str):
        self.out, self.label, self.dpi, self.written = out, label, dpi, []
        self.paper, self.colour = dict(paper or {}), colour

    def title(self, name: str, base: str) -> str:
        """The suptitle of figure ``name``: ``base``, the label, the paper figure."""
        return title(base, self.label, self.paper.get(name))

    def save(self, fig, name: str) -> None:
        """Write ``fig`` as ``<name>.png``."""
        save(fig, self.out / f"{name}.png", self.written, self.dpi)


def _run_force(result, o: _Out) -> None:
    s, t, phase = result.signals, result.t, contact_phase(result)
    fig, (a, b) = figure(2)
    fig.suptitle(o.title("force", "Force tracking and force error"))
    shade(a, t, phase)
    line(a, t, s["force_normal"], color=o.colour, label="f (actual)", **LINE["single"])
    if "force_normal_measured" in s and not np.allclose(s["force_normal_measured"],
                                                        s["force_normal"], equal_nan=True):
        line(a, t, s["force_normal_measured"], color="C1", label="f_meas", **LINE["secondary"])
    if "force_normal_desired" in s:
        line(a, t, s["force_normal_desired"], label="f_d (desired)", **REF)
    a.set_title("(a) normal contact force")
    finish(a, "force [N]")
    shade(b, t, phase)
    e = force_error(result)
    if e is not None:
        line(b, t, e, color=o.colour, label="f - f_d", **LINE["single"])
        b.axhline(0.0, **LINE["zero"])
        force_error_axis(b, [result], [e])
    b.set_title("(b) force error during contact phases")
    finish(b, "force error [N]", xlabel=True)
    o.save(fig, "force")


def _run_position(result, o: _Out) -> None:
    s, t, phase = result.signals, result.t, contact_phase(result)
    for j, name in enumerate(axes_names(result)):
        k, unit = axis_unit(name)
        fig, (a, b) = figure(2)
        fig.suptitle(o.title(f"position_{name}",
                             f"Position in the {name} axis and position error"))
        shade(a, t, phase)
        line(a, t, k * column(s["X"], j), color=o.colour, label=f"{name} (actual)",
               **LINE["single"])
        if "X_r" in s:
            line(a, t, k * column(s["X_r"], j), color="C2", label=f"{name}_r (reference)",
                   **LINE["reference"])
        if "X_d" in s:
            line(a, t, k * column(s["X_d"], j), label=f"{name}_d (desired)", **REF)
        a.set_title(f"(a) actual, desired and reference position, {name} axis")
        finish(a, f"{name} [{unit}]")
        shade(b, t, phase)
        if "X_d" in s:
            line(b, t, k * (column(s["X"], j) - column(s["X_d"], j)), color=o.colour,
                   label=f"{name} - {name}_d", **LINE["single"])
            b.axhline(0.0, **LINE["zero"])
        b.set_title(f"(b) position error, {name} axis")
        finish(b, f"error [{unit}]", xlabel=True)
        o.save(fig, f"position_{name}")


def _run_impedance(result, o: _Out) -> None:
    s, t, phase = result.signals, result.t, contact_phase(result)
    rows = impedance_panels(s)
    if not rows:
        return
    fig, axs = figure(len(rows), height=2.1)
    online_any = any(sp[1] in s for sp in rows if sp[1] is not None)
    note = ("\n(left axis: the values in use; right axis, dashed: the online Eq. (17) values, "
            "clipped to their 1st-99th percentile)") if online_any else ""
    fig.suptitle(o.title("impedance", "Impedance parameters") + note,
                 fontsize=10 if note else None)
    for k, (ax, (used, online, sym, osym, unit)) in enumerate(zip(axs, rows, strict=True)):
        shade(ax, t, phase, label=k == 0)
        style = {"color": o.colour, **LINE["single"]}
        lines = [(t, s[used], {**style, "label": f"{sym} (in use)"})] if used in s else []
        onl = ([(t, s[online], {"color": "C1", "label": f"{osym} (online, right axis)"})]
               if online is not None and online in s else [])
        impedance_row(ax, lines, onl, sym, osym, unit, k, len(rows))
    o.save(fig, "impedance")


def _run_fls(result, o: _Out) -> None:
    s, t, phase = result.signals, result.t, contact_phase(result)
    if "ctrl_theta_norm" not in s:
        return
    names = axes_names(result)
    extra = [k for k in ("ctrl_fls_output", "ctrl_s") if k in s]
    fig, axs = figure(1 + len(extra))
    fig.suptitle(o.title("fls", "Adaptive parameters of the fuzzy logic system"))
    shade(axs[0], t, phase)
    line(axs[0], t, s["ctrl_theta_norm"], color=o.colour, label="||Theta||_F", **LINE["single"])
    axs[0].set_title("(a) Frobenius norm of the FLS weights")
    finish(axs[0], "||Theta|| [-]", xlabel=not extra)
    titles = {"ctrl_fls_output": ("FLS output", "FLS output [N]"),
              "ctrl_s": ("composite error s", "s [m/s]")}
    for k, (ax, key) in enumerate(zip(axs[1:], extra, strict=True), start=1):
        shade(ax, t, phase, label=False)
        a = np.asarray(s[key], float)
        for j in range(a.shape[1] if a.ndim > 1 else 1):
            nm = names[j] if j < len(names) else str(j)
            line(ax, t, column(a, j), color=f"C{j}", label=f"{titles[key][0]}, {nm}")
        ax.axhline(0.0, **LINE["zero"])
        ax.set_title(f"({chr(97 + k)}) {titles[key][0]} per axis")
        finish(ax, titles[key][1], xlabel=k == len(extra))
    o.save(fig, "fls")


def plot_run(result, out_dir, label: str | None = None, dpi: float = DPI,
             title: Mapping[str, str] | None = None) -> list[Path]:
    """Draw the figures of one run into ``out_dir`` (created if needed).

    Writes ``force.png`` (paper Fig. 3/6), ``position_<axis>.png`` for each task axis (Figs.
    4/5/7/8, in mm), ``impedance.png`` when the run has ``gen_*`` signals (Fig. 9),
    ``fls.png`` when it has ``ctrl_theta_norm`` (Fig. 10), ``torque.png`` (commanded and
    applied, saturated samples shaded, effort limit drawn), ``joints.png`` (joint angles, the
    limits shaded) and ``force_penetration.png`` when the run touched the surface. Contact
    phases are shaded grey.

    Args:
        result: A :class:`~vicontrol.simulation.result.SimulationResult`.
        out_dir: Folder to write into.
        label: Name of the method, shown in the titles.
        dpi: Resolution of the PNGs [dots per inch].
        title: The paper figure each figure reproduces, by figure name (``{"force": "Fig.
            6"}``), shown first in its title.

    Returns:
        The paths written, in that order.
    """
    colour = ordered_runs({label or "": result})[0].colour
    o = _Out(prepare(out_dir), label, dpi, title, colour)
    with matplotlib.rc_context(RC):
        _run_force(result, o)
        _run_position(result, o)
        if has_gen(result.signals):
            _run_impedance(result, o)
        _run_fls(result, o)
        for name, draw in (("torque", torque), ("joints", joint_angles),
                           ("force_penetration", force_penetration)):
            fig = draw({label or "run": result}, lambda base, n=name: o.title(n, base))
            if fig is not None:
                o.save(fig, name)
    return o.written
