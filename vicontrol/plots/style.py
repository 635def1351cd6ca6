"""How the figures look and are written: sizes, fonts, colours per method, line roles, shading.

Every style choice lives here: :data:`RC` (matplotlib rcParams), :data:`METHOD_COLOURS` (one
fixed colour per method across all figures), :data:`LINE` (the look of each line role: the
proposed method, a baseline, the desired value, a limit) and the shading of contact phases,
saturated samples and joint limits. Figures are :class:`matplotlib.figure.Figure` objects on an
Agg canvas, so the global pyplot state and the interactive backend (if any) are left alone;
:func:`save` lays a figure out (:func:`fit`) and writes it; no registry keeps it.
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

__all__ = ["DPI", "LINE", "MARGIN", "METHOD_COLOURS", "RC", "REF", "SPAN", "figure", "finish",
           "fit",
           "method_of", "prepare", "robust_range", "save", "shade", "shade_spans", "title"]

#: Resolution of every PNG [dots per inch] (the default of ``dpi`` arguments).
DPI = 120
#: The matplotlib rcParams of every figure (use with :func:`matplotlib.rc_context`).
#: (``axes.titley`` fixed: matplotlib then does not measure the tick labels to place titles.)
RC = {"font.size": 10, "axes.titlesize": 11, "axes.titley": 1.0, "axes.labelsize": 10,
      "legend.fontsize": 9,
      "xtick.labelsize": 9, "ytick.labelsize": 9, "lines.linewidth": 1.3,
      "axes.grid": True, "grid.alpha": 0.4, "figure.titlesize": 12,
      # tick labels hold the values themselves, never an offset ("+5.504e1") to add
      "axes.formatter.useoffset": False,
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
        # a solid band along the bottom of the axes under each saturated span (the spans
        # of a few ms are too thin to see at full height)
        "saturated_rug": {"color": "#c62828", "ymin": 0.0, "ymax": 0.045, "zorder": 6,
                          "lw": 0},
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


#: The fixed margins of every figure [inches]: left (y tick labels and label), bottom (time
#: tick labels and label), the gap between rows (a panel title), the room of the axes titles
#: under the figure title, and the free edge right of the widest legend.
MARGIN = {"left": 0.85, "bottom": 0.55, "gap": 0.42, "title": 0.32, "edge": 0.08}


def figure(nrows: int, ncols: int = 1, height: float = 2.6, width: float = 9.5,
           sharex: bool = True):
    """A figure of ``nrows`` by ``ncols`` axes (the same time range unless ``sharex`` is
    False; only the last row labels it), and the flat list of its axes (``height`` per row and
    ``width`` in inches).

    The layout is :func:`fit` at :func:`save`: fixed margins (:data:`MARGIN`) and the room the
    widest legend needs on the right, measured once, not matplotlib's constrained layout
    (which measures every tick label of every axes twice a figure: most of a figure's cost).
    The axes are not matplotlib-shared (sharing makes every row measure the tick labels of
    every other row); :func:`save` gives them the union of their time ranges.
    """
    fig = Figure(figsize=(width, 0.6 + height * nrows))
    FigureCanvasAgg(fig)
    axs = fig.subplots(nrows, ncols, squeeze=False)
    flat = [ax for row in axs for ax in row]
    fig._vicontrol_rows = nrows
    if sharex:
        for row in axs[:-1]:
            for ax in row:
                ax.tick_params(labelbottom=False)
        fig._vicontrol_shared_x = flat
    return fig, flat


def _union_xlim(fig: Figure) -> None:
    """The axes of a ``sharex`` :func:`figure` all take the union of their x ranges."""
    shared = getattr(fig, "_vicontrol_shared_x", None)
    if not shared:
        return
    lims = [ax.get_xlim() for ax in shared]
    lo, hi = min(lim[0] for lim in lims), max(lim[1] for lim in lims)
    for ax in shared:
        ax.set_xlim(lo, hi)


def fit(fig: Figure) -> None:
    """Place the axes of a :func:`figure`: :data:`MARGIN` on the left, at the bottom and
    between rows, the figure title's height (measured; a title wider than the figure is set
    smaller to fit) on top, and on the right the room the
    widest legend (outside the axes, see :func:`finish`) and a twin axis need. A figure with
    a layout engine of its own (a sweep's summary figures) is left to it."""
    if fig.get_layout_engine() is not None:
        return
    renderer = fig.canvas.get_renderer()
    w, h = fig.get_size_inches()
    px = fig.dpi
    rows = getattr(fig, "_vicontrol_rows", 1)
    suptitle = fig._suptitle  # noqa: SLF001 - no public accessor of the Text itself
    top = MARGIN["title"] + 0.1
    if suptitle is not None and suptitle.get_text():
        # its top a fixed 0.1 in below the figure's edge (matplotlib's y = 0.98 is a share of
        # the height: in a tall figure the title sank onto the first panel's title)
        suptitle.set_y(1.0 - 0.1 / h)
        box = suptitle.get_window_extent(renderer)
        if box.width > 0.98 * w * px:  # a title wider than the figure: smaller, not cut
            suptitle.set_fontsize(suptitle.get_fontsize() * 0.98 * w * px / box.width)
            box = suptitle.get_window_extent(renderer)
        top += box.height / px
    left = MARGIN["left"]
    axes_width = w - left - MARGIN["edge"]
    beside_twin = []  # (legend, inches right of its axes that the twin axis's labels take)
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is None:
            continue
        lw = legend.get_window_extent(renderer).width / px
        twins = getattr(ax, "_vicontrol_twins", ())
        if twins:
            beyond = max(t.get_tightbbox(renderer).x1 for t in twins) - ax.bbox.x1
            beyond = beyond / px + 0.1
            beside_twin.append((legend, beyond))
            axes_width = min(axes_width, w - left - beyond - lw - MARGIN["edge"])
            continue
        anchor = legend.get_bbox_to_anchor()
        a = (anchor.x0 - ax.bbox.x0) / max(ax.bbox.width, 1e-9)  # in axes widths
        axes_width = min(axes_width, (w - left - lw - MARGIN["edge"]) / max(a, 1.0))
    axes_width = max(axes_width, 0.3 * w)
    for legend, beyond in beside_twin:
        legend.set_bbox_to_anchor((1.0 + beyond / axes_width, 0.5))
    row_h = (h - top - MARGIN["bottom"] - (rows - 1) * MARGIN["gap"]) / rows
    fig.subplots_adjust(left=left / w, right=(left + axes_width) / w, top=1 - top / h,
                        bottom=MARGIN["bottom"] / h, hspace=MARGIN["gap"] / max(row_h, 1e-3))


def save(fig: Figure, path: Path, written: list[Path], dpi: float = DPI) -> None:
    """Lay out ``fig`` (:func:`fit`), write it to ``path`` at ``dpi`` and append the path to
    ``written``. Nothing keeps the figure: it is garbage once the caller drops it."""
    _union_xlim(fig)
    fit(fig)
    # zlib level 1: a third less encoding time than the default 6, files about 15 % larger
    fig.savefig(path, dpi=dpi, pil_kwargs={"compress_level": 1})
    written.append(path)


def shade_spans(ax, t: np.ndarray, mask, role: str, label: str | None = None) -> None:
    """Shade the time spans where ``mask`` (sampled at times ``t`` [s]) is true, in the style
    :data:`SPAN` gives ``role``; the first span carries ``label`` for the legend."""
    if mask is None or t.size == 0:
        return
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    rug = SPAN.get(f"{role}_rug")
    # a rugged span is drawn at least 0.3 % of the time axis wide (2-3 pixels)
    least = 0.003 * float(t[-1] - t[0]) if rug is not None else 0.0
    for k, (start, stop) in enumerate(contact_phases(mask)):
        lo, hi = t[start], max(t[stop - 1] + dt, t[start] + least)
        ax.axvspan(lo, hi, label=label if k == 0 else None, **SPAN[role])
        if rug is not None:
            ax.axvspan(lo, hi, **rug)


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
        # outside on the right, so that it never hides a curve (right of a twin axis's
        # labels: fit() moves it there once they are measured)
        ax.legend(handles, labels, loc="center left",
                  bbox_to_anchor=(1.09 if extra else 1.01, 0.5), framealpha=0.9)
        ax._vicontrol_twins = tuple(extra)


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
