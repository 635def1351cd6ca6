"""The figures of one run, laid out like the paper's: force, position per axis, impedance, FLS
and torque (:func:`plot_run`)."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np

from vicontrol.plots.series import (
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
    title,
)

__all__ = ["plot_run"]


def _run_force(result, out: Path, label, written) -> None:
    s, t, phase = result.signals, result.t, contact_phase(result)
    fig, (a, b) = figure(2)
    fig.suptitle(title("Force tracking and force error", label))
    shade(a, t, phase)
    a.plot(t, s["force_normal"], color="C0", label="f (actual)")
    if "force_normal_measured" in s and not np.allclose(s["force_normal_measured"],
                                                        s["force_normal"], equal_nan=True):
        a.plot(t, s["force_normal_measured"], color="C1", lw=0.8, alpha=0.7, label="f_meas")
    if "force_normal_desired" in s:
        a.plot(t, s["force_normal_desired"], label="f_d (desired)", **REF)
    a.set_title("(a) normal contact force")
    finish(a, "force [N]")
    shade(b, t, phase)
    e = force_error(result)
    if e is not None:
        b.plot(t, e, color="C3", label="f - f_d")
        b.axhline(0.0, color="k", lw=0.6)
    b.set_title("(b) force error during contact phases")
    finish(b, "force error [N]", xlabel=True)
    save(fig, out / "force.png", written)


def _run_position(result, out: Path, label, written) -> None:
    s, t, phase = result.signals, result.t, contact_phase(result)
    for j, name in enumerate(axes_names(result)):
        fig, (a, b) = figure(2)
        fig.suptitle(title(f"Position in the {name} axis and position error", label))
        shade(a, t, phase)
        a.plot(t, column(s["X"], j), color="C0", label=f"{name} (actual)")
        if "X_d" in s:
            a.plot(t, column(s["X_d"], j), label=f"{name}_d (desired)", **REF)
        if "X_r" in s:
            a.plot(t, column(s["X_r"], j), color="C2", ls=":", lw=1.6,
                   label=f"{name}_r (reference)")
        a.set_title(f"(a) actual, desired and reference position, {name} axis")
        finish(a, f"{name} [m]")
        shade(b, t, phase)
        if "X_d" in s:
            b.plot(t, column(s["X"], j) - column(s["X_d"], j), color="C3",
                   label=f"{name} - {name}_d")
            b.axhline(0.0, color="k", lw=0.6)
        b.set_title(f"(b) position error, {name} axis")
        finish(b, "error [m]", xlabel=True)
        save(fig, out / f"position_{name}.png", written)


def _run_impedance(result, out: Path, label, written) -> None:
    s, t, phase = result.signals, result.t, contact_phase(result)
    rows = impedance_panels(s)
    if not rows:
        return
    fig, axs = figure(len(rows), height=2.1)
    online_any = any(sp[1] in s for sp in rows if sp[1] is not None)
    note = ("\n(y axes of m, b, k clipped to the 1st-99th percentile: the online values blow "
            "up where their denominators cross zero)") if online_any else ""
    fig.suptitle(title("Impedance parameters", label) + note, fontsize=10 if note else None)
    for k, (ax, (used, online, sym, osym, unit)) in enumerate(zip(axs, rows, strict=True)):
        shade(ax, t, phase, label=k == 0)
        arrays = []
        if used in s:
            ax.plot(t, s[used], color="C0", label=f"{sym} (in use)" if osym else sym)
            arrays.append(s[used])
        has_online = online is not None and online in s
        if has_online:
            ax.plot(t, s[online], color="C1", lw=1.0, label=f"{osym} (online)")
            arrays.append(s[online])
            lim = robust_range(arrays)
            if lim is not None:
                ax.set_ylim(*lim)
        ax.set_title(f"({chr(97 + k)}) {sym}" + (f" and {osym}" if has_online else ""),
                     loc="left")
        finish(ax, f"{sym} [{unit}]", xlabel=k == len(rows) - 1)
    save(fig, out / "impedance.png", written)


def _run_fls(result, out: Path, label, written) -> None:
    s, t, phase = result.signals, result.t, contact_phase(result)
    if "ctrl_theta_norm" not in s:
        return
    names = axes_names(result)
    extra = [k for k in ("ctrl_fls_output", "ctrl_s") if k in s]
    fig, axs = figure(1 + len(extra))
    fig.suptitle(title("Adaptive parameters of the fuzzy logic system", label))
    shade(axs[0], t, phase)
    axs[0].plot(t, s["ctrl_theta_norm"], color="C0", label="||Theta||_F")
    axs[0].set_title("(a) Frobenius norm of the FLS weights")
    finish(axs[0], "||Theta|| [-]", xlabel=not extra)
    titles = {"ctrl_fls_output": ("FLS output", "FLS output [N]"),
              "ctrl_s": ("composite error s", "s [m/s]")}
    for k, (ax, key) in enumerate(zip(axs[1:], extra, strict=True), start=1):
        shade(ax, t, phase, label=False)
        a = np.asarray(s[key], float)
        for j in range(a.shape[1] if a.ndim > 1 else 1):
            nm = names[j] if j < len(names) else str(j)
            ax.plot(t, column(a, j), color=f"C{j}", label=f"{titles[key][0]}, {nm}")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_title(f"({chr(97 + k)}) {titles[key][0]} per axis")
        finish(ax, titles[key][1], xlabel=k == len(extra))
    save(fig, out / "fls.png", written)


def _run_torque(result, out: Path, label, written) -> None:
    s, t, phase = result.signals, result.t, contact_phase(result)
    if "tau_applied" not in s:
        return
    tau = np.asarray(s["tau_applied"], float)
    tau = tau[:, None] if tau.ndim == 1 else tau
    sat = s.get("saturated")
    sat = None if sat is None else np.asarray(sat, bool).reshape(tau.shape[0], -1)
    joints = list(result.meta.get("joint_names") or [])
    if len(joints) != tau.shape[1]:
        joints = [f"joint{j + 1}" for j in range(tau.shape[1])]
    fig, axs = figure(tau.shape[1], height=2.3)
    frac = f", saturated {100 * sat.any(axis=1).mean():.1f}% of steps" if sat is not None else ""
    fig.suptitle(title(f"Applied joint torque{frac}", label))
    for j, ax in enumerate(axs):
        shade(ax, t, phase, label=j == 0)
        ax.plot(t, tau[:, j], color=f"C{j}", label=f"tau ({joints[j]})")
        if sat is not None and sat[:, j].any():
            idx = sat[:, j]
            ax.plot(t[idx], tau[idx, j], ls="none", marker="|", ms=6, color="red",
                    label=f"saturated ({int(idx.sum())} steps)")
        ax.set_title(f"({chr(97 + j)}) {joints[j]}", loc="left")
        finish(ax, "torque [N m]", xlabel=j == len(axs) - 1)
    save(fig, out / "torque.png", written)


def plot_run(result, out_dir, label: str | None = None) -> list[Path]:
    """Draw the figures of one run into ``out_dir`` (created if needed).

    Writes ``force.png`` (paper Fig. 3/6), ``position_<axis>.png`` for each task axis (Figs.
    4/5/7/8), ``impedance.png`` when the run has ``gen_*`` signals (Fig. 9), ``fls.png`` when it
    has ``ctrl_theta_norm`` (Fig. 10) and ``torque.png``. Contact phases are shaded grey.

    Args:
        result: A :class:`~vicontrol.simulation.result.SimulationResult`.
        out_dir: Folder to write into.
        label: Name of the method, shown in the titles.

    Returns:
        The paths written, in that order.
    """
    out = prepare(out_dir)
    written: list[Path] = []
    with matplotlib.rc_context(RC):
        _run_force(result, out, label, written)
        _run_position(result, out, label, written)
        if has_gen(result.signals):
            _run_impedance(result, out, label, written)
        _run_fls(result, out, label, written)
        _run_torque(result, out, label, written)
    return written
