"""Several runs overlaid, one fixed colour per method, the proposed method drawn last and
thicker (:func:`plot_compare`); the contact phases of the first run are shaded."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib
import numpy as np

from vicontrol.plots.envelope import line
from vicontrol.plots.panels import force_error_axis, impedance_row, ordered_runs
from vicontrol.plots.robot import torque
from vicontrol.plots.series import (
    IMPEDANCE,
    axes_names,
    axis_unit,
    column,
    contact_phase,
    force_error,
    has_gen,
    impedance_panels,
)
from vicontrol.plots.style import DPI, LINE, RC, REF, figure, finish, prepare, save, shade, title

__all__ = ["plot_compare"]


class _Out:
    """Where and how the figures of one call are written (folder, list written, dpi, the paper
    figure each reproduces)."""

    def __init__(self, out: Path, dpi, paper: Mapping[str, str] | None):
        self.out, self.dpi, self.paper, self.written = out, dpi, dict(paper or {}), []

    def title(self, name: str, base: str) -> str:
        return title(base, None, self.paper.get(name))

    def save(self, fig, name: str) -> None:
        save(fig, self.out / f"compare_{name}.png", self.written, self.dpi)


def _cmp_force(curves, o: _Out) -> None:
    fig, (a, b) = figure(2)
    fig.suptitle(o.title("force", "Force tracking and force error"))
    first = curves[0].result
    shade(a, first.t, contact_phase(first))
    shade(b, first.t, contact_phase(first), label=False)
    errors = []
    for c in curves:
        line(a, c.result.t, c.result.signals["force_normal"], label=c.label, **c.style())
        errors.append(force_error(c.result))
        if errors[-1] is not None:
            line(b, c.result.t, errors[-1], label=c.label, **c.style())
    if "force_normal_desired" in first.signals:
        line(a, first.t, first.signals["force_normal_desired"], label="f_d (desired)", **REF)
    b.axhline(0.0, **LINE["zero"])
    force_error_axis(b, [c.result for c in curves], errors)
    a.set_title("(a) normal contact force f")
    b.set_title("(b) force error f - f_d during contact phases")
    finish(a, "force [N]")
    finish(b, "force error [N]", xlabel=True)
    o.save(fig, "force")


def _cmp_position(curves, o: _Out) -> None:
    first = curves[0].result
    for name in axes_names(first):
        k, unit = axis_unit(name)
        fig, (a, b) = figure(2)
        fig.suptitle(o.title(f"position_{name}",
                             f"Position in the {name} axis and position error"))
        shade(a, first.t, contact_phase(first))
        shade(b, first.t, contact_phase(first), label=False)
        for c in curves:
            axes = axes_names(c.result)
            if name not in axes:
                continue
            j, s, t = axes.index(name), c.result.signals, c.result.t
            line(a, t, k * column(s["X"], j), label=f"{c.label}: {name}", **c.style())
            if "X_r" in s:
                line(a, t, k * column(s["X_r"], j), label=f"{c.label}: {name}_r",
                       **{**c.style(), **LINE["reference"], "lw": 1.0})
            if "X_d" in s:
                line(b, t, k * (column(s["X"], j) - column(s["X_d"], j)), label=c.label,
                       **c.style())
        if "X_d" in first.signals:
            j = axes_names(first).index(name)
            line(a, first.t, k * column(first.signals["X_d"], j), label=f"{name}_d (desired)",
                   **REF)
        b.axhline(0.0, **LINE["zero"])
        a.set_title(f"(a) actual and reference position, {name} axis")
        b.set_title(f"(b) position error {name} - {name}_d")
        finish(a, f"{name} [{unit}]")
        finish(b, f"error [{unit}]", xlabel=True)
        o.save(fig, f"position_{name}")


def _cmp_impedance(curves, o: _Out) -> None:
    have = [c for c in curves if has_gen(c.result.signals)]
    rows, seen = [], set()
    for c in have:
        for spec in impedance_panels(c.result.signals):
            if spec[0] not in seen:
                seen.add(spec[0])
                rows.append(spec)
    order = [sp[0] for sp in (*IMPEDANCE, ("gen_phi",), ("gen_f_r",))]
    rows.sort(key=lambda sp: order.index(sp[0]))
    if not rows:
        return
    fig, axs = figure(len(rows), height=2.1)
    online_any = any(sp[1] in c.result.signals for c in have for sp in rows
                     if sp[1] is not None)
    fig.suptitle(o.title("impedance", "Impedance parameters in use (left axis)"
                         + (": dashed, right axis, the online Eq. (17) values M_d(t), B_d(t), "
                            "K_d(t)\n(clipped to their 1st-99th percentile: they blow up where "
                            "their denominators cross zero)" if online_any else "")),
                 fontsize=10 if online_any else None)
    first = have[0].result
    for k, (ax, (used, online, sym, osym, unit)) in enumerate(zip(axs, rows, strict=True)):
        shade(ax, first.t, contact_phase(first), label=k == 0)
        lines, onl = [], []
        for c in have:
            s = c.result.signals
            if used in s:
                lines.append((c.result.t, s[used], {**c.style(), "label": f"{c.label}: {sym}"}))
            if online is not None and online in s:
                onl.append((c.result.t, s[online], {"color": c.colour,
                                                    "label": f"{c.label}: {osym}"}))
        impedance_row(ax, lines, onl, sym, osym, unit, k, len(rows))
    o.save(fig, "impedance")


def _cmp_fls(curves, o: _Out) -> None:
    have = [c for c in curves if "ctrl_theta_norm" in c.result.signals]
    if not have:
        return
    with_out = [c for c in have if "ctrl_fls_output" in c.result.signals]
    fig, axs = figure(2 if with_out else 1)
    fig.suptitle(o.title("fls", "Adaptive parameters of the fuzzy logic system"))
    first = have[0].result
    shade(axs[0], first.t, contact_phase(first))
    for c in have:
        line(axs[0], c.result.t, c.result.signals["ctrl_theta_norm"], label=c.label,
                    **c.style())
    axs[0].set_title("(a) Frobenius norm of the FLS weights ||Theta||")
    finish(axs[0], "||Theta|| [-]", xlabel=not with_out)
    if with_out:
        ax = axs[1]
        shade(ax, first.t, contact_phase(first), label=False)
        styles = ["-", "--", ":", "-."]
        for c in with_out:
            a = np.asarray(c.result.signals["ctrl_fls_output"], float)
            names = axes_names(c.result)
            for j in range(a.shape[1] if a.ndim > 1 else 1):
                nm = names[j] if j < len(names) else str(j)
                line(ax, c.result.t, column(a, j), label=f"{c.label}: {nm}",
                        **{**c.style(), "ls": styles[j % len(styles)]})
        ax.axhline(0.0, **LINE["zero"])
        ax.set_title("(b) FLS output per axis (line style = axis)")
        finish(ax, "FLS output [N]", xlabel=True)
    o.save(fig, "fls")


def plot_compare(results: dict, out_dir, dpi: float = DPI,
                 title: Mapping[str, str] | None = None) -> list[Path]:
    """Overlay several runs into ``out_dir`` (created if needed): each method in its fixed
    colour, the proposed method (FBAVIC, then PBAVITG) drawn last and thicker, ``f_d`` dashed
    on top.

    Writes ``compare_force.png``, ``compare_position_<axis>.png`` (axes of the first run, in
    mm), ``compare_impedance.png`` when any run has ``gen_*`` signals, ``compare_fls.png``
    when any has ``ctrl_theta_norm`` and ``compare_torque.png`` when any has ``tau_applied``.
    The contact phases of the first run drawn are shaded grey.

    Args:
        results: Label to :class:`~vicontrol.simulation.result.SimulationResult`.
        out_dir: Folder to write into.
        dpi: Resolution of the PNGs [dots per inch].
        title: The paper figure each figure reproduces, by figure name without the
            ``compare_`` prefix (``{"force": "Fig. 6"}``), shown first in its title.

    Returns:
        The paths written, in that order.
    """
    o = _Out(prepare(out_dir), dpi, title)
    if not results:
        return o.written
    curves = ordered_runs(results)
    with matplotlib.rc_context(RC):
        _cmp_force(curves, o)
        _cmp_position(curves, o)
        _cmp_impedance(curves, o)
        _cmp_fls(curves, o)
        fig = torque(results, lambda base: o.title("torque", base))
        if fig is not None:
            o.save(fig, "torque")
    return o.written
