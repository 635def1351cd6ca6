"""Several runs overlaid, one colour per label (:func:`plot_compare`); the contact phases of
the first run are shaded."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np

from vicontrol.plots.series import (
    IMPEDANCE,
    axes_names,
    column,
    contact_phase,
    force_error,
    has_gen,
    impedance_panels,
)
from vicontrol.plots.style import (
    RC,
    REF,
    figure,
    finish,
    prepare,
    robust_range,
    save,
    shade,
)

__all__ = ["plot_compare"]


def _colours(results: dict) -> dict[str, str]:
    return {k: f"C{i % 10}" for i, k in enumerate(results)}


def _cmp_force(results, col, out, written) -> None:
    fig, (a, b) = figure(2)
    fig.suptitle("Force tracking and force error")
    first = next(iter(results.values()))
    shade(a, first.t, contact_phase(first))
    shade(b, first.t, contact_phase(first), label=False)
    for name, r in results.items():
        a.plot(r.t, r.signals["force_normal"], color=col[name], label=name)
        e = force_error(r)
        if e is not None:
            b.plot(r.t, e, color=col[name], label=name)
    if "force_normal_desired" in first.signals:
        a.plot(first.t, first.signals["force_normal_desired"], label="f_d (desired)", **REF)
    b.axhline(0.0, color="k", lw=0.6)
    a.set_title("(a) normal contact force f")
    b.set_title("(b) force error f - f_d during contact phases")
    finish(a, "force [N]")
    finish(b, "force error [N]", xlabel=True)
    save(fig, out / "compare_force.png", written)


def _cmp_position(results, col, out, written) -> None:
    first = next(iter(results.values()))
    for name in axes_names(first):
        fig, (a, b) = figure(2)
        fig.suptitle(f"Position in the {name} axis and position error")
        shade(a, first.t, contact_phase(first))
        shade(b, first.t, contact_phase(first), label=False)
        for lab, r in results.items():
            axes = axes_names(r)
            if name not in axes:
                continue
            j, s, t = axes.index(name), r.signals, r.t
            a.plot(t, column(s["X"], j), color=col[lab], label=f"{lab}: {name}")
            if "X_r" in s:
                a.plot(t, column(s["X_r"], j), color=col[lab], ls=":", lw=1.0,
                       label=f"{lab}: {name}_r")
            if "X_d" in s:
                b.plot(t, column(s["X"], j) - column(s["X_d"], j), color=col[lab], label=lab)
        if "X_d" in first.signals:
            j = axes_names(first).index(name)
            a.plot(first.t, column(first.signals["X_d"], j), label=f"{name}_d (desired)", **REF)
        b.axhline(0.0, color="k", lw=0.6)
        a.set_title(f"(a) actual and reference position, {name} axis")
        b.set_title(f"(b) position error {name} - {name}_d")
        finish(a, f"{name} [m]")
        finish(b, "error [m]", xlabel=True)
        save(fig, out / f"compare_position_{name}.png", written)


def _cmp_impedance(results, col, out, written) -> None:
    have = {k: r for k, r in results.items() if has_gen(r.signals)}
    if not have:
        return
    rows, seen = [], set()
    for r in have.values():
        for spec in impedance_panels(r.signals):
            if spec[0] not in seen:
                seen.add(spec[0])
                rows.append(spec)
    order = [sp[0] for sp in (*IMPEDANCE, ("gen_phi",), ("gen_f_r",))]
    rows.sort(key=lambda sp: order.index(sp[0]))
    if not rows:
        return
    fig, axs = figure(len(rows), height=2.1)
    online_any = any(sp[1] in r.signals for r in have.values() for sp in rows
                     if sp[1] is not None)
    if online_any:
        fig.suptitle("Impedance parameters: solid in use, dashed online M_d(t), B_d(t), K_d(t)\n"
                     "(y axes of m, b, k clipped to the 1st-99th percentile: the online values "
                     "blow up where their denominators cross zero)", fontsize=10)
    else:
        fig.suptitle("Impedance parameters in use")
    first = next(iter(have.values()))
    for k, (ax, (used, online, sym, osym, unit)) in enumerate(zip(axs, rows, strict=True)):
        shade(ax, first.t, contact_phase(first), label=k == 0)
        arrays, has_online = [], False
        for lab, r in have.items():
            s = r.signals
            if used in s:
                ax.plot(r.t, s[used], color=col[lab], label=f"{lab}: {sym}")
                arrays.append(s[used])
            if online is not None and online in s:
                ax.plot(r.t, s[online], color=col[lab], ls="--", lw=1.0,
                        label=f"{lab}: {osym}")
                arrays.append(s[online])
                has_online = True
        if has_online:
            lim = robust_range(arrays)
            if lim is not None:
                ax.set_ylim(*lim)
        ax.set_title(f"({chr(97 + k)}) {sym}" + (f" and {osym}" if has_online else ""),
                     loc="left")
        finish(ax, f"{sym} [{unit}]", xlabel=k == len(rows) - 1)
    save(fig, out / "compare_impedance.png", written)


def _cmp_fls(results, col, out, written) -> None:
    have = {k: r for k, r in results.items() if "ctrl_theta_norm" in r.signals}
    if not have:
        return
    with_out = {k: r for k, r in have.items() if "ctrl_fls_output" in r.signals}
    fig, axs = figure(2 if with_out else 1)
    fig.suptitle("Adaptive parameters of the fuzzy logic system")
    first = next(iter(have.values()))
    shade(axs[0], first.t, contact_phase(first))
    for lab, r in have.items():
        axs[0].plot(r.t, r.signals["ctrl_theta_norm"], color=col[lab], label=lab)
    axs[0].set_title("(a) Frobenius norm of the FLS weights ||Theta||")
    finish(axs[0], "||Theta|| [-]", xlabel=not with_out)
    if with_out:
        ax = axs[1]
        shade(ax, first.t, contact_phase(first), label=False)
        styles = ["-", "--", ":", "-."]
        for lab, r in with_out.items():
            a = np.asarray(r.signals["ctrl_fls_output"], float)
            names = axes_names(r)
            for j in range(a.shape[1] if a.ndim > 1 else 1):
                nm = names[j] if j < len(names) else str(j)
                ax.plot(r.t, column(a, j), color=col[lab], ls=styles[j % len(styles)],
                        label=f"{lab}: {nm}")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_title("(b) FLS output per axis (line style = axis)")
        finish(ax, "FLS output [N]", xlabel=True)
    save(fig, out / "compare_fls.png", written)


def plot_compare(results: dict, out_dir) -> list[Path]:
    """Overlay several runs (one colour per label) into ``out_dir`` (created if needed).

    Writes ``compare_force.png``, ``compare_position_<axis>.png`` (axes of the first run),
    ``compare_impedance.png`` when any run has ``gen_*`` signals and ``compare_fls.png`` when
    any has ``ctrl_theta_norm``. The contact phases of the first run are shaded grey.

    Args:
        results: Label to :class:`~vicontrol.simulation.result.SimulationResult`.
        out_dir: Folder to write into.

    Returns:
        The paths written, in that order.
    """
    out = prepare(out_dir)
    written: list[Path] = []
    if not results:
        return written
    col = _colours(results)
    with matplotlib.rc_context(RC):
        _cmp_force(results, col, out, written)
        _cmp_position(results, col, out, written)
        _cmp_impedance(results, col, out, written)
        _cmp_fls(results, col, out, written)
    return written
