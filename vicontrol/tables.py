"""Metric tables: the one list of metric columns (key, header with unit, display scale) and
the Markdown / CSV rendering used by ``vicontrol run``, ``compare``, sweeps and the
reproduction page."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace

__all__ = [
    "METRIC_COLUMNS",
    "RUN_TABLE_METRICS",
    "MetricColumn",
    "format_metric",
    "metric_columns",
    "metric_value",
    "metrics_table",
    "metrics_table_notes",
    "render_table",
]


@dataclass(frozen=True)
class MetricColumn:
    """One metric as a table column.

    Attributes:
        key: Its key in ``metrics.json``; a per-axis metric (a mapping axis -> value) is
            expanded into one column per axis, keyed ``<key>.<axis>``.
        label: The column header with its unit; ``{axis}`` is replaced by the axis name.
        scale: Factor from the stored SI value to the displayed one (``1e3``: m to mm).
        worst: Which value is the worst case over many runs: ``"max"`` (the largest) or
            ``"absmax"`` (the largest magnitude, sign kept).
        optional: Shown only when some run reports it (the orientation metrics of tasks with
            rotation axes).
        effort: A joint effort (over every joint): in N m on a revolute joint, in N on a
            prismatic one. When a run in the table has a prismatic joint, the label says
            ``N m or N``.
    """

    key: str
    label: str
    scale: float = 1.0
    worst: str = "max"
    optional: bool = False
    effort: bool = False

    def for_mixed_efforts(self) -> MetricColumn:
        """The column for runs with prismatic joints, whose efforts are in N, not N m."""
        return replace(self, label=self.label.replace("[N m/s]", "[N m/s or N/s]").replace(
            "[N m]", "[N m or N]"))

    def for_axis(self, axis: str) -> MetricColumn:
        """The column of one axis of a per-axis metric (a rotation axis, ``rx, ry, rz``, holds
        radians: a ``[mm]`` label reads ``[mrad]`` there)."""
        label = self.label.format(axis=axis)
        if axis.startswith("r"):
            label = label.replace("[mm]", "[mrad]")
        return MetricColumn(f"{self.key}.{axis}", label, self.scale, self.worst)


#: Every metric shown in a table, by its ``metrics.json`` key.
METRIC_COLUMNS: dict[str, MetricColumn] = {c.key: c for c in (
    MetricColumn("force_desired_n", "F_d [N]"),
    MetricColumn("force_overshoot_pct", "overshoot [%]"),
    MetricColumn("force_settling_time_s", "settling 2% [s]"),
    MetricColumn("force_settling_time_5pct_s", "settling 5% [s]"),
    MetricColumn("force_steady_state_error_n", "ss error [N]", worst="absmax"),
    MetricColumn("force_rms_error_n", "RMS force error [N]"),
    MetricColumn("force_peak_n", "peak force [N]"),
    MetricColumn("position_rms_error_m", "RMS e_{axis} [mm]", scale=1e3),
    MetricColumn("torque_peak_nm", "peak applied |tau| [N m]", effort=True),
    MetricColumn("torque_commanded_peak_nm", "peak commanded |tau| [N m]", effort=True),
    MetricColumn("saturated_fraction", "saturated [-]"),
    MetricColumn("saturated_time_pct", "saturated [%]"),
    MetricColumn("saturation_longest_episode_s", "longest saturation [s]"),
    MetricColumn("velocity_limit_breaches", "velocity breaches [-]"),
    MetricColumn("torque_total_variation_nm_per_s", "TV(tau) [N m/s]", effort=True),
    MetricColumn("theta_norm_max", "max ||Theta||"),
    MetricColumn("orientation_error_max_deg", "max orientation error [deg]", optional=True),
    MetricColumn("orientation_rms_error_deg", "RMS orientation error [deg]", optional=True),
)}

#: The per-axis metrics (a mapping axis -> value in ``metrics.json``).
PER_AXIS = ("position_rms_error_m",)

#: The columns of the table of ``vicontrol run`` and ``compare`` (:func:`metrics_table`).
RUN_TABLE_METRICS = ("force_desired_n", "force_overshoot_pct", "force_settling_time_s",
                     "force_steady_state_error_n", "force_rms_error_n", "force_peak_n",
                     "torque_commanded_peak_nm", "torque_peak_nm", "saturated_time_pct",
                     "velocity_limit_breaches", "torque_total_variation_nm_per_s",
                     "position_rms_error_m", "orientation_error_max_deg",
                     "orientation_rms_error_deg")


def metric_columns(keys: Sequence[str], metrics: Iterable[dict | None]) -> list[MetricColumn]:
    """The columns of ``keys`` (keys of :data:`METRIC_COLUMNS`), each per-axis metric expanded
    into one column per axis found in ``metrics`` (in order of first appearance)."""
    metrics = [m or {} for m in metrics]
    mixed = any("N" in (m.get("effort_units_per_joint") or ()) for m in metrics)
    cols: list[MetricColumn] = []
    for key in keys:
        col = METRIC_COLUMNS[key]
        if col.optional and not any(key in m for m in metrics):
            continue
        if col.effort and mixed:
            col = col.for_mixed_efforts()
        if key not in PER_AXIS:
            cols.append(col)
            continue
        axes: list[str] = []
        for m in metrics:
            for a in m.get(key) or {}:
                if a not in axes:
                    axes.append(a)
        cols += [col.for_axis(a) for a in axes]
    return cols


def metric_value(metrics: dict | None, key: str) -> float:
    """The number at the dotted ``key`` of ``metrics``, or nan (missing, null, not a number)."""
    v = metrics or {}
    for part in key.split("."):
        v = v.get(part) if isinstance(v, dict) else None
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else math.nan


def format_metric(value: float | None, scale: float = 1.0, exact: bool = False) -> str:
    """``value * scale`` to 4 significant digits (``exact``: every digit); ``"nan"`` for None
    or nan."""
    if value is None or value != value:
        return "nan"
    return repr(value * scale) if exact else f"{value * scale:.4g}"


def render_table(header: list[str], rows: list[list[str]], fmt: str = "markdown") -> str:
    """A table as Markdown (``|`` in cells escaped) or CSV."""
    if fmt == "csv":
        import csv
        import io

        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)
        return buf.getvalue()

    def cell(x):
        return str(x).replace("|", "\\|")

    out = ["| " + " | ".join(map(cell, header)) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(map(cell, r)) + " |" for r in rows]
    return "\n".join(out) + "\n"


def metrics_table(rows: dict[str, dict], fmt: str = "markdown") -> str:
    """A table of the main metrics, one row per run (``markdown`` or ``csv``).

    Args:
        rows: Run name -> its metrics (``result.metrics`` or ``metrics.json``).
        fmt: ``"markdown"`` or ``"csv"``.
    """
    cols = metric_columns(RUN_TABLE_METRICS, rows.values())
    header = ["run", "status"] + [c.label for c in cols]
    lines = [[name, str(m.get("status", ""))]
             + [format_metric(metric_value(m, c.key), c.scale) for c in cols]
             for name, m in rows.items()]
    return render_table(header, lines, fmt)


def metrics_table_notes(rows: dict[str, dict]) -> str:
    """What the columns of :func:`metrics_table` cover, for the runs of ``rows``: which force
    metrics are of the first contact phase, and over which samples each position column is
    taken (one line; ``""`` for no run)."""
    if not rows:
        return ""
    force_axes: list[str] = []
    for m in rows.values():
        for axis, entry in ((m or {}).get("position") or {}).items():
            if isinstance(entry, dict) and entry.get("role") == "force" and axis not in force_axes:
                force_axes.append(axis)
    note = ("Overshoot, settling and ss error: the first contact phase (each phase in "
            "metrics.json, under phases); RMS force error: all contact phases; peak force: the "
            "whole run. RMS e_<axis>: X - X_d over the whole run")
    if force_axes:
        axes = ", ".join(f"e_{a}" for a in force_axes)
        note += (f", except on the force {'axis' if len(force_axes) == 1 else 'axes'} "
                 f"({axes}): free space only (in contact X_d lies inside the surface and the "
                 "task along it is the force; nan for a run always in contact)")
    from vicontrol.simulation.result import reached_end  # not at the top: it loads pinocchio

    stopped = [name for name, m in rows.items()
               if (m or {}).get("status") is not None and not reached_end(m["status"])]
    if stopped:
        note += (". A run that did not reach its end (" + ", ".join(stopped) + ") has the "
                 "metrics of its record up to the stop: a contact phase cut short, its "
                 "settling and steady-state error over what there is")
    return note + "."
