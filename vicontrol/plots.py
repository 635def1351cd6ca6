"""Figures of runs, laid out like the paper's (force, position per axis, impedance, FLS, torque).

:func:`plot_run` draws one run, :func:`plot_compare` overlays several (one colour per label).
Figures are built as :class:`matplotlib.figure.Figure` objects on an Agg canvas, so the global
pyplot state and the interactive backend (if any) are left alone, and nothing stays registered
after a call: the figures are cleared and released before returning.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

import matplotlib
import numpy as np

# Select Agg when no backend has been chosen yet (does nothing once pyplot set one up).
matplotlib.use("Agg", force=False)

from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

__all__ = ["plot_compare", "plot_run"]

DPI = 120
_RC = {"font.size": 10, "axes.titlesize": 11, "axes.labelsize": 10, "legend.fontsize": 9,
       "xtick.labelsize": 9, "ytick.labelsize": 9, "lines.linewidth": 1.3}
_SHADE = {"color": "0.88", "zorder": 0, "lw": 0}
_PHASE_LABEL = "contact phase"
_REF = {"color": "k", "ls": "--", "lw": 1.1}


# --------------------------------------------------------------------------------- helpers
def _figure(nrows: int, ncols: int = 1, height: float = 2.6, width: float = 9.5):
    fig = Figure(figsize=(width, 0.6 + height * nrows), layout="constrained")
    FigureCanvasAgg(fig)
    axs = fig.subplots(nrows, ncols, sharex=True, squeeze=False)
    return fig, [ax for row in axs for ax in row]


def _save(fig: Figure, path: Path, written: list[Path]) -> None:
    try:
        fig.savefig(path, dpi=DPI)
        written.append(path)
    finally:
        fig.clear()


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Start and end (inclusive) indices of the runs of True in ``mask``."""
    m = np.asarray(mask, bool).ravel()
    if not m.any():
        return []
    d = np.diff(np.concatenate(([0], m.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    return list(zip(starts.tolist(), ends.tolist(), strict=True))


def _shade(ax, t: np.ndarray, phase: np.ndarray | None, label: bool = True) -> None:
    """Shade the contact phases light grey."""
    if phase is None or t.size == 0:
        return
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    for k, (i, j) in enumerate(_runs(phase)):
        ax.axvspan(t[i], t[j] + dt, label=_PHASE_LABEL if (label and k == 0) else None, **_SHADE)


def _finish(ax, ylabel: str, xlabel: bool = False, legend: bool = True) -> None:
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.4)
    if xlabel:
        ax.set_xlabel("time t [s]")
    if legend and ax.get_legend_handles_labels()[0]:
        # outside on the right, so that it never hides a curve
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), framealpha=0.9)


def _phase(result) -> np.ndarray | None:
    s = result.signals
    p = s.get("contact_phase")
    return None if p is None else np.asarray(p, bool).ravel()


def _axes_names(result) -> list[str]:
    X = result.signals.get("X")
    m = 0 if X is None else (X.shape[1] if X.ndim > 1 else 1)
    names = list(result.meta.get("task_axes") or [])
    return names if len(names) == m else [f"axis{j}" for j in range(m)]


def _col(a: np.ndarray, j: int) -> np.ndarray:
    a = np.asarray(a, float)
    return a if a.ndim == 1 else a[:, j]


def _robust_range(arrays: Iterable[np.ndarray], lo: float = 1.0, hi: float = 99.0):
    """(low, high) of the finite values between the ``lo`` and ``hi`` percentiles, padded."""
    vals = [np.asarray(a, float).ravel() for a in arrays if a is not None]
    vals = [v[np.isfinite(v)] for v in vals]
    v = np.concatenate(vals) if vals else np.empty(0)
    if v.size == 0:
        return None
    a, b = np.percentile(v, [lo, hi])
    if b - a < 1e-12 * max(1.0, abs(a)):
        pad = max(abs(a) * 0.1, 1e-3)
    else:
        pad = 0.08 * (b - a)
    return float(a - pad), float(b + pad)


def _has_gen(s: dict) -> bool:
    return any(k.startswith("gen_") for k in s)


def _title(base: str, label: str | None) -> str:
    return f"{base} — {label}" if label else base


def _prepare(out_dir) -> Path:
    out = Path(os.fspath(out_dir))
    out.mkdir(parents=True, exist_ok=True)
    return out


#: (signal in use, online signal, symbol, unit) for each impedance parameter.
_IMP = (("gen_m_d", "gen_M_d_t", "m_d", "M_d(t)", "kg"),
        ("gen_b_d", "gen_B_d_t", "b_d", "B_d(t)", "N s/m"),
        ("gen_k_d", "gen_K_d_t", "k_d", "K_d(t)", "N/m"))


# --------------------------------------------------------------------------------- one run
def _run_force(result, out: Path, label, written) -> None:
    s, t, phase = result.signals, result.t, _phase(result)
    fig, (a, b) = _figure(2)
    fig.suptitle(_title("Force tracking and force error", label))
    _shade(a, t, phase)
    a.plot(t, s["f"], color="C0", label="f (actual)")
    if "f_meas" in s and not np.allclose(s["f_meas"], s["f"], equal_nan=True):
        a.plot(t, s["f_meas"], color="C1", lw=0.8, alpha=0.7, label="f_meas")
    if "f_d" in s:
        a.plot(t, s["f_d"], label="f_d (desired)", **_REF)
    a.set_title("(a) normal contact force")
    _finish(a, "force [N]")
    _shade(b, t, phase)
    if "f_d" in s:
        e = np.asarray(s["f"], float) - np.asarray(s["f_d"], float)
        if phase is not None:
            e = np.where(phase, e, np.nan)
        b.plot(t, e, color="C3", label="f - f_d")
        b.axhline(0.0, color="k", lw=0.6)
    b.set_title("(b) force error during contact phases")
    _finish(b, "force error [N]", xlabel=True)
    _save(fig, out / "force.png", written)


def _run_position(result, out: Path, label, written) -> None:
    s, t, phase = result.signals, result.t, _phase(result)
    for j, name in enumerate(_axes_names(result)):
        fig, (a, b) = _figure(2)
        fig.suptitle(_title(f"Position in the {name} axis and position error", label))
        _shade(a, t, phase)
        a.plot(t, _col(s["X"], j), color="C0", label=f"{name} (actual)")
        if "X_d" in s:
            a.plot(t, _col(s["X_d"], j), label=f"{name}_d (desired)", **_REF)
        if "X_r" in s:
            a.plot(t, _col(s["X_r"], j), color="C2", ls=":", lw=1.6, label=f"{name}_r (reference)")
        a.set_title(f"(a) actual, desired and reference position, {name} axis")
        _finish(a, f"{name} [m]")
        _shade(b, t, phase)
        if "X_d" in s:
            b.plot(t, _col(s["X"], j) - _col(s["X_d"], j), color="C3", label=f"{name} - {name}_d")
            b.axhline(0.0, color="k", lw=0.6)
        b.set_title(f"(b) position error, {name} axis")
        _finish(b, "error [m]", xlabel=True)
        _save(fig, out / f"position_{name}.png", written)


def _impedance_panels(s: dict) -> list[tuple]:
    rows = [spec for spec in _IMP if spec[0] in s or spec[1] in s]
    if "gen_phi" in s:
        rows.append(("gen_phi", None, "phi", None, "-"))
    if "gen_f_r" in s:
        rows.append(("gen_f_r", None, "f_r", None, "N"))
    return rows


def _run_impedance(result, out: Path, label, written) -> None:
    s, t, phase = result.signals, result.t, _phase(result)
    rows = _impedance_panels(s)
    if not rows:
        return
    fig, axs = _figure(len(rows), height=2.1)
    online_any = any(sp[1] in s for sp in rows if sp[1] is not None)
    note = ("\n(y axes of m, b, k clipped to the 1st-99th percentile: the online values blow "
            "up where their denominators cross zero)") if online_any else ""
    fig.suptitle(_title("Impedance parameters", label) + note, fontsize=10 if note else None)
    for k, (ax, (used, online, sym, osym, unit)) in enumerate(zip(axs, rows, strict=True)):
        _shade(ax, t, phase, label=k == 0)
        arrays = []
        if used in s:
            ax.plot(t, s[used], color="C0", label=f"{sym} (in use)" if osym else sym)
            arrays.append(s[used])
        has_online = online is not None and online in s
        if has_online:
            ax.plot(t, s[online], color="C1", lw=1.0, label=f"{osym} (online)")
            arrays.append(s[online])
            lim = _robust_range(arrays)
            if lim is not None:
                ax.set_ylim(*lim)
        ax.set_title(f"({chr(97 + k)}) {sym}" + (f" and {osym}" if has_online else ""),
                     loc="left")
        _finish(ax, f"{sym} [{unit}]", xlabel=k == len(rows) - 1)
    _save(fig, out / "impedance.png", written)


def _run_fls(result, out: Path, label, written) -> None:
    s, t, phase = result.signals, result.t, _phase(result)
    if "ctrl_theta_norm" not in s:
        return
    names = _axes_names(result)
    extra = [k for k in ("ctrl_fls_output", "ctrl_s") if k in s]
    fig, axs = _figure(1 + len(extra))
    fig.suptitle(_title("Adaptive parameters of the fuzzy logic system", label))
    _shade(axs[0], t, phase)
    axs[0].plot(t, s["ctrl_theta_norm"], color="C0", label="||Theta||_F")
    axs[0].set_title("(a) Frobenius norm of the FLS weights")
    _finish(axs[0], "||Theta|| [-]", xlabel=not extra)
    titles = {"ctrl_fls_output": ("FLS output", "FLS output [N]"),
              "ctrl_s": ("composite error s", "s [m/s]")}
    for k, (ax, key) in enumerate(zip(axs[1:], extra, strict=True), start=1):
        _shade(ax, t, phase, label=False)
        a = np.asarray(s[key], float)
        for j in range(a.shape[1] if a.ndim > 1 else 1):
            nm = names[j] if j < len(names) else str(j)
            ax.plot(t, _col(a, j), color=f"C{j}", label=f"{titles[key][0]}, {nm}")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_title(f"({chr(97 + k)}) {titles[key][0]} per axis")
        _finish(ax, titles[key][1], xlabel=k == len(extra))
    _save(fig, out / "fls.png", written)


def _run_torque(result, out: Path, label, written) -> None:
    s, t, phase = result.signals, result.t, _phase(result)
    if "tau" not in s:
        return
    tau = np.asarray(s["tau"], float)
    tau = tau[:, None] if tau.ndim == 1 else tau
    sat = s.get("saturated")
    sat = None if sat is None else np.asarray(sat, bool).reshape(tau.shape[0], -1)
    joints = list(result.meta.get("joint_names") or [])
    if len(joints) != tau.shape[1]:
        joints = [f"joint{j + 1}" for j in range(tau.shape[1])]
    fig, axs = _figure(tau.shape[1], height=2.3)
    frac = f", saturated {100 * sat.any(axis=1).mean():.1f}% of steps" if sat is not None else ""
    fig.suptitle(_title(f"Applied joint torque{frac}", label))
    for j, ax in enumerate(axs):
        _shade(ax, t, phase, label=j == 0)
        ax.plot(t, tau[:, j], color=f"C{j}", label=f"tau ({joints[j]})")
        if sat is not None and sat[:, j].any():
            idx = sat[:, j]
            ax.plot(t[idx], tau[idx, j], ls="none", marker="|", ms=6, color="red",
                    label=f"saturated ({int(idx.sum())} steps)")
        ax.set_title(f"({chr(97 + j)}) {joints[j]}", loc="left")
        _finish(ax, "torque [N m]", xlabel=j == len(axs) - 1)
    _save(fig, out / "torque.png", written)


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
    out = _prepare(out_dir)
    written: list[Path] = []
    with matplotlib.rc_context(_RC):
        _run_force(result, out, label, written)
        _run_position(result, out, label, written)
        if _has_gen(result.signals):
            _run_impedance(result, out, label, written)
        _run_fls(result, out, label, written)
        _run_torque(result, out, label, written)
    return written


# --------------------------------------------------------------------------------- compare
def _colours(results: dict) -> dict[str, str]:
    return {k: f"C{i % 10}" for i, k in enumerate(results)}


def _cmp_force(results, col, out, written) -> None:
    fig, (a, b) = _figure(2)
    fig.suptitle("Force tracking and force error")
    first = next(iter(results.values()))
    _shade(a, first.t, _phase(first))
    _shade(b, first.t, _phase(first), label=False)
    for name, r in results.items():
        s, t, phase = r.signals, r.t, _phase(r)
        a.plot(t, s["f"], color=col[name], label=name)
        if "f_d" in s:
            e = np.asarray(s["f"], float) - np.asarray(s["f_d"], float)
            if phase is not None:
                e = np.where(phase, e, np.nan)
            b.plot(t, e, color=col[name], label=name)
    if "f_d" in first.signals:
        a.plot(first.t, first.signals["f_d"], label="f_d (desired)", **_REF)
    b.axhline(0.0, color="k", lw=0.6)
    a.set_title("(a) normal contact force f")
    b.set_title("(b) force error f - f_d during contact phases")
    _finish(a, "force [N]")
    _finish(b, "force error [N]", xlabel=True)
    _save(fig, out / "compare_force.png", written)


def _cmp_position(results, col, out, written) -> None:
    first = next(iter(results.values()))
    for name in _axes_names(first):
        fig, (a, b) = _figure(2)
        fig.suptitle(f"Position in the {name} axis and position error")
        _shade(a, first.t, _phase(first))
        _shade(b, first.t, _phase(first), label=False)
        for lab, r in results.items():
            axes = _axes_names(r)
            if name not in axes:
                continue
            j, s, t = axes.index(name), r.signals, r.t
            a.plot(t, _col(s["X"], j), color=col[lab], label=f"{lab}: {name}")
            if "X_r" in s:
                a.plot(t, _col(s["X_r"], j), color=col[lab], ls=":", lw=1.0,
                       label=f"{lab}: {name}_r")
            if "X_d" in s:
                b.plot(t, _col(s["X"], j) - _col(s["X_d"], j), color=col[lab], label=lab)
        if "X_d" in first.signals:
            j = _axes_names(first).index(name)
            a.plot(first.t, _col(first.signals["X_d"], j), label=f"{name}_d (desired)", **_REF)
        b.axhline(0.0, color="k", lw=0.6)
        a.set_title(f"(a) actual and reference position, {name} axis")
        b.set_title(f"(b) position error {name} - {name}_d")
        _finish(a, f"{name} [m]")
        _finish(b, "error [m]", xlabel=True)
        _save(fig, out / f"compare_position_{name}.png", written)


def _cmp_impedance(results, col, out, written) -> None:
    have = {k: r for k, r in results.items() if _has_gen(r.signals)}
    if not have:
        return
    rows, seen = [], set()
    for r in have.values():
        for spec in _impedance_panels(r.signals):
            if spec[0] not in seen:
                seen.add(spec[0])
                rows.append(spec)
    order = [sp[0] for sp in (*_IMP, ("gen_phi",), ("gen_f_r",))]
    rows.sort(key=lambda sp: order.index(sp[0]))
    if not rows:
        return
    fig, axs = _figure(len(rows), height=2.1)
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
        _shade(ax, first.t, _phase(first), label=k == 0)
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
            lim = _robust_range(arrays)
            if lim is not None:
                ax.set_ylim(*lim)
        ax.set_title(f"({chr(97 + k)}) {sym}" + (f" and {osym}" if has_online else ""),
                     loc="left")
        _finish(ax, f"{sym} [{unit}]", xlabel=k == len(rows) - 1)
    _save(fig, out / "compare_impedance.png", written)


def _cmp_fls(results, col, out, written) -> None:
    have = {k: r for k, r in results.items() if "ctrl_theta_norm" in r.signals}
    if not have:
        return
    with_out = {k: r for k, r in have.items() if "ctrl_fls_output" in r.signals}
    fig, axs = _figure(2 if with_out else 1)
    fig.suptitle("Adaptive parameters of the fuzzy logic system")
    first = next(iter(have.values()))
    _shade(axs[0], first.t, _phase(first))
    for lab, r in have.items():
        axs[0].plot(r.t, r.signals["ctrl_theta_norm"], color=col[lab], label=lab)
    axs[0].set_title("(a) Frobenius norm of the FLS weights ||Theta||")
    _finish(axs[0], "||Theta|| [-]", xlabel=not with_out)
    if with_out:
        ax = axs[1]
        _shade(ax, first.t, _phase(first), label=False)
        styles = ["-", "--", ":", "-."]
        for lab, r in with_out.items():
            a = np.asarray(r.signals["ctrl_fls_output"], float)
            names = _axes_names(r)
            for j in range(a.shape[1] if a.ndim > 1 else 1):
                nm = names[j] if j < len(names) else str(j)
                ax.plot(r.t, _col(a, j), color=col[lab], ls=styles[j % len(styles)],
                        label=f"{lab}: {nm}")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_title("(b) FLS output per axis (line style = axis)")
        _finish(ax, "FLS output [N]", xlabel=True)
    _save(fig, out / "compare_fls.png", written)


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
    out = _prepare(out_dir)
    written: list[Path] = []
    if not results:
        return written
    col = _colours(results)
    with matplotlib.rc_context(_RC):
        _cmp_force(results, col, out, written)
        _cmp_position(results, col, out, written)
        _cmp_impedance(results, col, out, written)
        _cmp_fls(results, col, out, written)
    return written
