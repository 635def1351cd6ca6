"""How the figures look and are written: sizes, fonts, colours per method, line roles, shading.

Every style choice lives here: :data:`RC` (matplotlib rcParams), :data:`METHOD_COLOURS` (one
fixed colour per method across all figures), :data:`LINE` (the look of each line role: the
proposed method, a baseline, the desired value, a limit) and the shading of contact phases,
saturated samples and joint limits. Figures are :class:`matplotlib.figure.Figure` objects on an
Agg canvas, so the global pyplot state and the interactive backend (if any) are left alone;
:func:`save` clears a figure after writing it, so nothing stays registered.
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

from vicontrol.simulation.metrics import contact_phases  # noqa: E402

__all__ = ["DPI", "LINE", "METHOD_COLOURS", "RC", "REF", "SPAN", "figure", "finish",
           "method_of", "prepare", "robust_range", "save", "shade", "shade_spans", "title"]

#: Resolution of every PNG [dots per inch] (the default of ``dpi`` arguments).
DPI = 120
#: The matplotlib rcParams of every figure (use with :func:`matplotlib.rc_context`).
RC = {"font.size": 10, "axes.titlesize": 11, "axes.labelsize": 10, "legend.fontsize": 9,
      "xtick.labelsize": 9, "ytick.labelsize": 9, "lines.linewidth": 1.3,
      "axes.grid": True, "grid.alpha": 0.4, "figure.titlesize": 12,
      "axes.prop_cycle": matplotlib.cycler(color=["#1f4e9c", "#e07b00", "#2a9d3a", "#7b3fa0",
                                                   "#8c564b", "#d6277f", "#17becf", "#7f7f7f"])}
#: One colour per method, the same in every figure (keys are lower case, see
#: :func:`method_of`); a run of another method takes the next free colour of ``RC``'s cycle.
METHOD_COLOURS = {"fbavic": "#1f4e9c", "fbic": "#e07b00", "impedance": "#2a9d3a",
                  "pbavitg": "#7b3fa0", "avitg": "#8c564b", "constant": "#d6277f"}
#: Methods in the order they are drawn: the later, the more "proposed" (drawn on top).
METHOD_RANK = {"constant": 0, "impedance": 0, "fbic": 1, "avitg": 1, "pbavitg": 2,
               "fbavic": 3}
#: The look of each line role; ``proposed`` is the method drawn last in an overlay.
LINE = {"proposed": {"lw": 2.3, "alpha": 1.0, "zorder": 4},
        "baseline": {"lw": 1.2, "alpha": 0.7, "zorder": 3},
        "single": {"lw": 1.4, "zorder": 3},
        "secondary": {"lw": 0.9, "alpha": 0.75, "zorder": 2},
        "desired": {"color": "k", "ls": "--", "lw": 1.2, "zorder": 6},
        "reference": {"ls": ":", "lw": 1.4, "zorder": 3},
        "online": {"ls": "--", "lw": 0.9, "alpha": 0.8, "zorder": 2},
        "limit": {"color": "#c62828", "ls": ":", "lw": 1.2, "zorder": 5},
        "zero": {"color": "k", "lw": 0.6, "zorder": 1}}
#: Line style of desired (reference) curves (drawn dashed, on top of the runs).
REF = LINE["desired"]
#: Shading of time or value spans, by what they mark.
SPAN = {"contact": {"color": "0.88", "zorder": 0, "lw": 0},
        "transient": {"facecolor": "none", "edgecolor": "0.55", "hatch": "///", "lw": 0,
                      "zorder": 0},
        "saturated": {"color": "#ef9a9a", "alpha": 0.5, "zorder": 0, "lw": 0},
        "outside_limits": {"color": "#ef9a9a", "alpha": 0.35, "zorder": 0, "lw": 0}}
_PHASE_LABEL = "contact phase"


def method_of(label: str | None, meta: dict | None = None) -> str | None:
    """The method of a run (a key of :data:`METHOD_COLOURS`), or ``None`` when unknown.

    Read from the run's meta (``controller``, then ``generator``), else from its label.
    """
    meta = meta or {}
    ctrl, gen = str(meta.get("controller") or "").lower(), str(meta.get("generator") or "")
    if ctrl in ("fbavic", "fbic"):
        return ctrl
    if gen.lower() in METHOD_COLOURS:
        return gen.lower()
    text = (label or "").lower()
    for name in ("fbavic", "fbic", "pbavitg", "avitg", "impedance", "constant"):
        if name in text:
            return name
    return ctrl if ctrl in METHOD_COLOURS else None


def figure(nrows: int, ncols: int = 1, height: float = 2.6, width: float = 9.5,
           sharex: bool = True):
    """A constrained-layout figure of ``nrows`` by ``ncols`` axes (sharing x unless told), and
    the flat list of its axes (``height`` per row and ``width`` in inches)."""
    fig = Figure(figsize=(width, 0.6 + height * nrows), layout="constrained")
    FigureCanvasAgg(fig)
    axs = fig.subplots(nrows, ncols, sharex=sharex, squeeze=False)
    return fig, [ax for row in axs for ax in row]


def save(fig: Figure, path: Path, written: list[Path], dpi: float = DPI) -> None:
    """Write ``fig`` to ``path`` at ``dpi``, append the path to ``written``, then clear the
    figure (also when writing fails)."""
    try:
        fig.savefig(path, dpi=dpi)
        written.append(path)
    finally:
        fig.clear()


def shade_spans(ax, t: np.ndarray, mask, role: str, label: str | None = None) -> None:
    """Shade the time spans where ``mask`` (sampled at times ``t`` [s]) is true, in the style
    :data:`SPAN` gives ``role``; the first span carries ``label`` for the legend."""
    if mask is None or t.size == 0:
        return
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    for k, (start, stop) in enumerate(contact_phases(mask)):
        ax.axvspan(t[start], t[stop - 1] + dt, label=label if k == 0 else None, **SPAN[role])


def shade(ax, t: np.ndarray, phase: np.ndarray | None, label: bool = True) -> None:
    """Shade the contact phases (``phase`` true, sampled at times ``t`` [s]) light grey; the
    first shaded span is labelled for the legend when ``label``."""
    shade_spans(ax, t, phase, "contact", _PHASE_LABEL if label else None)


def finish(ax, ylabel: str, xlabel: bool = False, legend: bool = True, extra=()) -> None:
    """Label the y axis (and the time axis when ``xlabel``) and add the legend, with the
    entries of the ``extra`` axes too (a twin axis)."""
    ax.set_ylabel(ylabel)
    if xlabel:
        ax.set_xlabel("time t [s]")
    handles, labels = ax.get_legend_handles_labels()
    for other in extra:
        h, lab = other.get_legend_handles_labels()
        handles, labels = handles + h, labels + lab
    if legend and handles:
        # outside on the right, so that it never hides a curve
        ax.legend(handles, labels, loc="center left",
                  bbox_to_anchor=(1.09 if extra else 1.01, 0.5), framealpha=0.9)


def robust_range(arrays: Iterable[np.ndarray], lo: float = 1.0, hi: float = 99.0):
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


def title(base: str, label: str | None, paper: str | None = None) -> str:
    """``base``, followed by the method's ``label`` when there is one, preceded by the paper
    figure it reproduces (``"Fig. 6"``) when given."""
    text = f"{base} — {label}" if label else base
    return f"{paper}: {text}" if paper else text


def prepare(out_dir) -> Path:
    """The output folder as a path, created if needed."""
    out = Path(os.fspath(out_dir))
    out.mkdir(parents=True, exist_ok=True)
    return out
