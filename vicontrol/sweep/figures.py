"""The summary figures of a sweep, one PNG per main metric: the metric against the parameter
(a 1-D grid), a heat map (2-D), grouped lines (more keys), or a histogram (Monte Carlo)."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np

from vicontrol.config.engine import show
from vicontrol.simulation.result import reached_end
from vicontrol.sweep.plan import sample_slug
from vicontrol.tables import metric_value

__all__ = ["plot_summary"]


def _fig(width=7.0, height=4.2):
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots()


def _png(fdir: Path, column: str) -> Path:
    return fdir / f"{sample_slug(column.replace('.', '_'))}.png"


def _scaled(records, column: str, stats: dict, keep=lambda r: True) -> list[float]:
    """The displayed value of ``column`` for each record kept (nan when not completed)."""
    return [metric_value(r.metrics, column) * stats["scale"] if reached_end(r.status)
            else math.nan for r in records if keep(r)]


def _finish(fig, ax, title: str, label: str, path: Path, written: list[Path]) -> None:
    from vicontrol.plots.style import save

    ax.set_ylabel(label)
    ax.set_title(title)
    ax.grid(True, alpha=0.4)
    save(fig, path, written)


def _numeric(values: list) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _axis(ax, which: str, values: list, label: str):
    """Positions of ``values`` on an axis: the numbers, or 0..n-1 with text ticks."""
    if _numeric(values):
        pos = [float(v) for v in values]
        if min(pos) > 0 and max(pos) / min(pos) > 50:
            (ax.set_xscale if which == "x" else ax.set_yscale)("log")
    else:
        pos = list(range(len(values)))
        (ax.set_xticks if which == "x" else ax.set_yticks)(
            pos, [show(v, 24) for v in values])
    (ax.set_xlabel if which == "x" else ax.set_ylabel)(label)
    return pos


def _plot_grid_1d(records, key, axes, summary, fdir, written):
    values = axes[key]
    for c in summary["columns"]:
        s = summary["stats"][c]
        y = _scaled(records, c, s)
        if not np.isfinite(y).any():
            continue
        fig, ax = _fig()
        x = _axis(ax, "x", values, key)
        ax.plot(x, y, "o-", color="C0")
        _finish(fig, ax, f"{s['label']} against {key}", s["label"], _png(fdir, c), written)


def _plot_grid_2d(records, keys, axes, summary, fdir, written):
    from vicontrol.plots.style import save

    ka, kb = keys
    na, nb = len(axes[ka]), len(axes[kb])
    for c in summary["columns"]:
        s = summary["stats"][c]
        z = np.array(_scaled(records, c, s), float).reshape(na, nb)
        if not np.isfinite(z).any():
            continue
        fig, ax = _fig(width=7.5, height=max(3.5, 1.0 + 0.55 * na))
        import matplotlib

        cmap = matplotlib.colormaps["viridis"].copy()
        cmap.set_bad("0.8")
        im = ax.imshow(np.ma.masked_invalid(z), cmap=cmap, aspect="auto", origin="lower")
        ax.set_xticks(range(nb), [show(v, 16) for v in axes[kb]])
        ax.set_yticks(range(na), [show(v, 16) for v in axes[ka]])
        ax.set_xlabel(kb)
        ax.set_ylabel(ka)
        fin = z[np.isfinite(z)]
        mid = (fin.min() + fin.max()) / 2 if fin.size else 0.0
        for i in range(na):
            for j in range(nb):
                txt = "nan" if not np.isfinite(z[i, j]) else f"{z[i, j]:.4g}"
                ax.text(j, i, txt, ha="center", va="center", fontsize=8,
                        color="k" if np.isfinite(z[i, j]) and z[i, j] > mid else "w")
        fig.colorbar(im, ax=ax, label=s["label"])
        ax.set_title(s["label"])
        save(fig, _png(fdir, c), written)


def _plot_grid_nd(records, keys, axes, summary, fdir, written):
    """Grouped lines: the metric against the first key, one line per value of the others."""
    first, rest = keys[0], keys[1:]
    for c in summary["columns"]:
        s = summary["stats"][c]
        fig, ax = _fig(width=8.5)
        x = _axis(ax, "x", axes[first], first)
        any_line = False
        for j, combo in enumerate(itertools.product(*(axes[k] for k in rest))):
            want = dict(zip(rest, combo, strict=True))
            y = _scaled(records, c, s,
                        lambda r, want=want: all(r.overrides[k] == want[k] for k in rest))
            if np.isfinite(y).any():
                any_line = True
            ax.plot(x, y, "o-", color=f"C{j % 10}",
                    label=", ".join(f"{k.rsplit('.', 1)[-1]}={show(v, 16)}"
                                    for k, v in want.items()))
        if not any_line:
            fig.clear()
            continue
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), framealpha=0.9)
        _finish(fig, ax, f"{s['label']} against {first}", s["label"], _png(fdir, c), written)


def _plot_histograms(records, summary, fdir, written):
    from matplotlib.ticker import MaxNLocator

    for c in summary["columns"]:
        s = summary["stats"][c]
        v = np.array([metric_value(r.metrics, c) * s["scale"] for r in records
                      if reached_end(r.status)], float)
        v = v[np.isfinite(v)]
        if not v.size:
            continue
        fig, ax = _fig()
        ax.hist(v, bins=min(30, max(5, int(np.sqrt(v.size)) + 1)), color="C0", alpha=0.8)
        ax.axvline(s["mean"] * s["scale"], color="k", ls="--", lw=1.1, label="mean")
        ax.axvline(s["worst"] * s["scale"], color="C3", lw=1.3, label="worst")
        ax.set_xlabel(s["label"])
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        ax.legend(loc="upper right", framealpha=0.9)
        _finish(fig, ax, f"{s['label']}: {v.size} samples", "samples", _png(fdir, c), written)


def plot_summary(records, kind: str, params: list[str], spec: dict, summary: dict,
                 out_dir) -> list[Path]:
    """The summary figures (see the module docs), one PNG per main metric.

    Args:
        records: The :class:`~vicontrol.sweep.summary.SampleRecord` of every sample.
        kind: ``"grid"`` or ``"monte_carlo"``.
        params: The swept key paths.
        spec: The plan's ``{"grid": axes}`` (grids).
        summary: :func:`~vicontrol.sweep.summary.summarize` of the records.
        out_dir: The folder to write (created if missing).

    Returns:
        The PNG files written.
    """
    import matplotlib

    from vicontrol.plots.style import RC

    fdir = Path(out_dir)
    fdir.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    with matplotlib.rc_context(RC):
        if kind == "monte_carlo":
            _plot_histograms(records, summary, fdir, written)
        elif len(params) == 1:
            _plot_grid_1d(records, params[0], spec["grid"], summary, fdir, written)
        elif len(params) == 2:
            _plot_grid_2d(records, params, spec["grid"], summary, fdir, written)
        else:
            _plot_grid_nd(records, params, spec["grid"], summary, fdir, written)
    return written

