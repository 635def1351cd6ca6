"""Time series drawn at the figure's resolution: a min/max envelope per pixel column.

A 20 s run holds 20 001 samples per signal; a figure 9.5 inches wide at 120 dpi has 1 140 pixel
columns. :func:`envelope` cuts a series into that many buckets of consecutive samples and keeps,
per bucket, its smallest and its largest value, at their own times and in time order, so the
line drawn through them covers exactly the pixels the full series covers: a spike of one
sample stays visible, and a line has at most two points per pixel column. :func:`line` is the
``Axes.plot`` of every time-series panel; it decimates when a series has more than two samples
per column and draws it unchanged otherwise.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["envelope", "line", "pixel_columns"]


def pixel_columns(ax, dpi: float | None = None) -> int:
    """The pixel columns of ``ax``'s figure at ``dpi`` (default the figures' ``DPI``): an
    upper bound of the axes' own width in pixels, so decimating to it loses nothing visible."""
    from vicontrol.plots.style import DPI

    return max(1, math.ceil(ax.figure.get_figwidth() * (dpi or DPI)))


def envelope(t, y, columns: int) -> tuple[np.ndarray, np.ndarray]:
    """The min/max envelope of the series ``y`` sampled at times ``t``, in ``columns`` buckets.

    The samples are cut into ``columns`` buckets of ``ceil(n / columns)`` consecutive samples
    (the last one shorter); each bucket gives two points, its minimum and its maximum (nan
    values ignored; an all-nan bucket gives two nan points, a gap in the line), each at the
    time it occurs, the earlier first, so the times never decrease. A series of at most
    ``2 * columns`` samples is returned as it is (as float arrays).

    Args:
        t: Sample times, shape ``(n,)``, non-decreasing.
        y: Values, shape ``(n,)``.
        columns: Buckets (pixel columns), at least 1.

    Returns:
        ``(t, y)`` of at most ``2 * columns`` points.
    """
    t = np.asarray(t, float).ravel()
    y = np.asarray(y, float).ravel()
    if t.shape != y.shape:
        raise ValueError(f"t and y differ in length: {t.size} and {y.size}")
    n, columns = t.size, max(1, int(columns))
    if n <= 2 * columns:
        return t, y
    k = -(-n // columns)  # samples per bucket
    rows = -(-n // k)
    pad = rows * k - n
    Y = np.concatenate([y, np.full(pad, np.nan)]).reshape(rows, k)
    T = np.concatenate([t, np.full(pad, t[-1])]).reshape(rows, k)
    valid = ~np.isnan(Y)
    i_min = np.argmin(np.where(valid, Y, np.inf), axis=1)
    i_max = np.argmax(np.where(valid, Y, -np.inf), axis=1)
    first, second = np.minimum(i_min, i_max), np.maximum(i_min, i_max)
    r = np.arange(rows)
    t_out = np.column_stack([T[r, first], T[r, second]]).ravel()
    y_out = np.column_stack([Y[r, first], Y[r, second]]).ravel()
    return t_out, y_out


def line(ax, t, y, *args, **kwargs):
    """``ax.plot(t, y, ...)`` with the series reduced to its :func:`envelope` at the figure's
    :func:`pixel_columns`; returns the lines ``ax.plot`` returns."""
    te, ye = envelope(t, y, pixel_columns(ax))
    return ax.plot(te, ye, *args, **kwargs)
