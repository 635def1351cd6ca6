"""Panels shared by the figures of one run and of an overlay: the drawing order and colour of
each run, the force-error axis range, the impedance rows (in use and online, on two axes)."""

from __future__ import annotations

import numpy as np

from vicontrol.plots.envelope import line
from vicontrol.plots.series import ENTRY_TRANSIENT, entry_transient
from vicontrol.plots.style import (
    LINE,
    METHOD_COLOURS,
    METHOD_RANK,
    RC,
    finish,
    robust_range,
    shade_spans,
)

__all__ = ["Curve", "force_error_axis", "impedance_row", "ordered_runs"]


class Curve:
    """How one run is drawn in an overlay: its label, result, colour and line style."""

    def __init__(self, label: str, result, colour: str, role: str):
        self.label, self.result, self.colour, self.role = label, result, colour, role

    def style(self, role: str | None = None) -> dict:
        """Keyword arguments of ``Axes.plot``: the run's colour and the look of ``role``
        (default its own: ``proposed``, ``baseline`` or ``single``)."""
        return {"color": self.colour, **LINE[role or self.role]}


def ordered_runs(results: dict) -> list[Curve]:
    """The runs of an overlay in drawing order: baselines first, the proposed method (the
    highest :data:`~vicontrol.plots.style.METHOD_RANK`) last and thicker; each method in its
    :data:`~vicontrol.plots.style.METHOD_COLOURS` colour (a repeated or unknown method takes
    the next free colour of the cycle)."""
    from vicontrol.plots.style import method_of

    methods = {k: method_of(k, getattr(r, "meta", {})) for k, r in results.items()}
    order = sorted(results, key=lambda k: METHOD_RANK.get(methods[k], -1))  # stable
    free = [c for c in RC["axes.prop_cycle"].by_key()["color"]
            if c not in METHOD_COLOURS.values()] + list(RC["axes.prop_cycle"].by_key()["color"])
    used, curves = set(), []
    for k, name in enumerate(order):
        colour = METHOD_COLOURS.get(methods[name])
        if colour is None or colour in used:
            colour = next(c for c in free if c not in used) if len(used) < len(free) else "0.4"
        used.add(colour)
        role = "single" if len(order) == 1 else ("proposed" if k == len(order) - 1
                                                  else "baseline")
        curves.append(Curve(name, results[name], colour, role))
    return curves


def force_error_axis(ax, runs: list, errors: list) -> None:
    """Scale the force-error axis ``ax`` to the contact-phase error after the first
    :data:`~vicontrol.plots.series.ENTRY_TRANSIENT` seconds of each contact phase, and mark
    the entry transients (hatched, with the clipped peak in the legend).

    Args:
        ax: The axes.
        runs: The results drawn, each with ``t`` and its contact phases.
        errors: Their force errors ``f - f_d`` [N] (nan outside contact), or ``None``.
    """
    kept, peak, first = [], 0.0, True
    for r, e in zip(runs, errors, strict=True):
        if e is None:
            continue
        mask = entry_transient(r)
        if mask is None:
            kept.append(e)
            continue
        kept.append(np.where(mask, np.nan, e))
        entry = np.abs(e[mask & np.isfinite(e)])
        peak = max(peak, float(entry.max()) if entry.size else 0.0)
        if first and mask.any():
            shade_spans(ax, r.t, mask, "transient", "entry transient (first "
                        f"{1e3 * ENTRY_TRANSIENT:.0f} ms, clipped)")
            first = False
    lim = robust_range(kept, 0.0, 100.0)
    if lim is None:
        return
    ax.set_ylim(*lim)
    if peak > max(abs(lim[0]), abs(lim[1])):
        ax.plot([], [], ls="none", label=f"entry peak |f - f_d| = {peak:.3g} N (off scale)")


def impedance_row(ax, lines_used: list, lines_online: list, sym: str, osym: str | None,
                  unit: str, row: int = 0, n_rows: int = 1):
    """One impedance parameter: the values in use on ``ax``, the online Eq. (17) values (if
    any) on a twin axis on the right, scaled to their 1st-99th percentile.

    Args:
        ax: The axes.
        lines_used: ``(t, values, plot kwargs)`` of the values in use.
        lines_online: ``(t, values, plot kwargs)`` of the online values.
        sym: Symbol of the parameter in use (``m_d``).
        osym: Symbol of the online value (``M_d(t)``), or None.
        unit: Unit of both.
        row, n_rows: This row's index and the number of rows (the title letter; the time
            label on the last row).

    Returns:
        The twin axis, or None when there is no online value.
    """
    for t, v, kw in lines_used:
        line(ax, t, v, **kw)
    lim = robust_range([v for _, v, _ in lines_used], 0.0, 100.0)
    if lim is not None:
        ax.set_ylim(*lim)
    twin = _online_axis(ax, lines_online, osym, unit) if lines_online else None
    ax.set_title(f"({chr(97 + row)}) {sym}" + (f" and {osym}" if lines_online else ""),
                 loc="left")
    finish(ax, f"{sym} [{unit}]", xlabel=row == n_rows - 1, extra=() if twin is None else (twin,))
    return twin


def _online_axis(ax, lines_online: list, osym: str, unit: str):
    """The twin axis on the right with the online Eq. (17) values."""
    twin = ax.twinx()
    for t, v, kw in lines_online:
        line(twin, t, v, **{**kw, **LINE["online"]})
    lim = robust_range([v for _, v, _ in lines_online])
    if lim is not None:
        twin.set_ylim(*lim)
    twin.set_ylabel(f"online {osym} [{unit}]")
    twin.grid(False)
    return twin

