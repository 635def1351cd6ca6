"""How the figures look and are written: sizes, fonts, shading of contact phases, legends.

Figures are :class:`matplotlib.figure.Figure` objects on an Agg canvas, so the global pyplot
state and the interactive backend (if any) are left alone; :func:`save` clears a figure after
writing it, so nothing stays registered.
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

__all__ = ["DPI", "RC", "REF", "figure", "finish", "prepare", "robust_range", "save", "shade",
           "title"]

#: Resolution of every PNG [dots per inch].
DPI = 120
#: The matplotlib rcParams of every figure (use with :func:`matplotlib.rc_context`).
RC = {"font.size": 10, "axes.titlesize": 11, "axes.labelsize": 10, "legend.fontsize": 9,
      "xtick.labelsize": 9, "ytick.labelsize": 9, "lines.linewidth": 1.3}
#: Line style of desired (reference) curves.
REF = {"color": "k", "ls": "--", "lw": 1.1}
_SHADE = {"color": "0.88", "zorder": 0, "lw": 0}
_PHASE_LABEL = "contact phase"


def figure(nrows: int, ncols: int = 1, height: float = 2.6, width: float = 9.5):
    """A constrained-layout figure of ``nrows`` by ``ncols`` axes sharing x, and the flat list
    of its axes (``height`` per row and ``width`` in inches)."""
    fig = Figure(figsize=(width, 0.6 + height * nrows), layout="constrained")
    FigureCanvasAgg(fig)
    axs = fig.subplots(nrows, ncols, sharex=True, squeeze=False)
    return fig, [ax for row in axs for ax in row]


def save(fig: Figure, path: Path, written: list[Path]) -> None:
    """Write ``fig`` to ``path`` at :data:`DPI`, append the path to ``written``, then clear the
    figure (also when writing fails)."""
    try:
        fig.savefig(path, dpi=DPI)
        written.append(path)
    finally:
        fig.clear()


def shade(ax, t: np.ndarray, phase: np.ndarray | None, label: bool = True) -> None:
    """Shade the contact phases (``phase`` true, sampled at times ``t`` [s]) light grey; the
    first shaded span is labelled for the legend when ``label``."""
    if phase is None or t.size == 0:
        return
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    for k, (start, stop) in enumerate(contact_phases(phase)):
        ax.axvspan(t[start], t[stop - 1] + dt,
                   label=_PHASE_LABEL if (label and k == 0) else None, **_SHADE)


def finish(ax, ylabel: str, xlabel: bool = False, legend: bool = True) -> None:
    """Label the y axis (and the time axis when ``xlabel``), add the grid and the legend."""
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.4)
    if xlabel:
        ax.set_xlabel("time t [s]")
    if legend and ax.get_legend_handles_labels()[0]:
        # outside on the right, so that it never hides a curve
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), framealpha=0.9)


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


def title(base: str, label: str | None) -> str:
    """``base``, followed by the method's ``label`` when there is one."""
    return f"{base} — {label}" if label else base


def prepare(out_dir) -> Path:
    """The output folder as a path, created if needed."""
    out = Path(os.fspath(out_dir))
    out.mkdir(parents=True, exist_ok=True)
    return out
