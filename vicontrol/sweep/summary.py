"""What a sweep returns and writes: one record per sample, statistics of the main metrics over
the completed samples (mean, std, worst case) and the summary tables."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vicontrol.config.engine import show
from vicontrol.io import read_json, write_text_atomic
from vicontrol.report import write_collection_report
from vicontrol.simulation.result import json_clean, reached_end
from vicontrol.sweep.plan import Sample, finished
from vicontrol.tables import (
    METRIC_COLUMNS,
    format_metric,
    metric_columns,
    metric_value,
    metrics_table_notes,
    render_table,
)

__all__ = ["MAIN_METRICS", "SampleRecord", "SweepResult", "collect_records", "reached_end_text",
           "summarize", "write_summary", "write_sweep_page"]

#: Main metrics of the summary (their columns in :data:`vicontrol.tables.METRIC_COLUMNS`:
#: label, scale for display, worst-case rule). The RMS position error is one column per task
#: axis (``position_rms_error_m.<axis>``).
SUMMARY_METRICS = ("force_overshoot_pct", "force_settling_time_s", "force_steady_state_error_n",
                   "force_rms_error_n", "position_rms_error_m", "torque_commanded_peak_nm",
                   "torque_peak_nm", "saturated_time_pct")
MAIN_METRICS = tuple(METRIC_COLUMNS[k] for k in SUMMARY_METRICS)


@dataclass
class SampleRecord:
    """One sample of a sweep.

    Attributes:
        index: Position in the sweep (grid order, or Monte Carlo draw number).
        name: Folder name under ``samples/`` (``NNNN-<slug>``).
        overrides: Dotted key path -> value set in this sample.
        folder: Its run folder.
        status: The run's status (``completed``, ``stopped``, ``error``, ``interrupted``), or
            ``"unfinished"`` (started, not finished) or ``"not run"`` after an interruption.
        metrics: Its ``metrics.json`` (``None`` when it has none).
        ran: True when this call ran it, False when a finished folder was reused.
        message: Stop or error message, or ``""``.
    """

    index: int
    name: str
    overrides: dict
    folder: Path
    status: str
    metrics: dict | None = None
    ran: bool = False
    message: str = ""


@dataclass
class SweepResult:
    """What :func:`run_sweep` returns.

    Attributes:
        out_dir: The sweep folder.
        kind: ``"grid"`` or ``"monte_carlo"``.
        parameters: The swept key paths.
        samples: One :class:`SampleRecord` per sample, in index order.
        summary: ``{"columns": [...], "stats": {column: {mean, std, worst, worst_sample,
            defined}}, "n_samples", "n_completed"}`` over the completed samples.
        files: The summary files and figures written.
        notes: What the sweep says besides its table (a resumed sweep's finished samples
            that keep the outputs they were written with).
    """

    out_dir: Path
    kind: str
    parameters: list[str]
    samples: list[SampleRecord]
    summary: dict
    files: list[Path] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def metrics(self) -> list[dict | None]:
        """The metrics of each sample, in index order."""
        return [s.metrics for s in self.samples]

    @property
    def ran(self) -> list[int]:
        """Indices of the samples this call ran."""
        return [s.index for s in self.samples if s.ran]

    @property
    def skipped(self) -> list[int]:
        """Indices of the samples reused from a previous call."""
        return [s.index for s in self.samples
                if not s.ran and s.status not in ("not run", "unfinished")]

    @property
    def ok(self) -> bool:
        """True when every sample reached its end (completed, or completed_degraded)."""
        return all(reached_end(s.status) for s in self.samples)

    def table(self, fmt: str = "markdown") -> str:
        """The statistics table (``markdown`` or ``csv``)."""
        return _stats_table(self.summary, fmt)


def summarize(records: list[SampleRecord]) -> dict:
    """Statistics of the main metrics over the completed samples (see
    :attr:`SweepResult.summary`)."""
    cols = metric_columns(SUMMARY_METRICS, [r.metrics for r in records])
    done = [r for r in records if reached_end(r.status)]
    stats = {}
    for col in cols:
        vals = np.array([metric_value(r.metrics, col.key) for r in done], float)
        ok = np.isfinite(vals)
        v = vals[ok]
        names = [r.name for r, o in zip(done, ok, strict=True) if o]
        if v.size:
            i = int(np.argmax(np.abs(v) if col.worst == "absmax" else v))
            w, wname = float(v[i]), names[i]
        else:
            w, wname = math.nan, None
        stats[col.key] = {"label": col.label, "scale": col.scale, "worst_rule": col.worst,
                          "mean": float(v.mean()) if v.size else math.nan,
                          "std": float(v.std(ddof=1)) if v.size > 1 else math.nan,
                          "worst": w, "worst_sample": wname, "defined": int(v.size)}
    return {"columns": [c.key for c in cols], "stats": stats, "n_samples": len(records),
            "n_completed": len(done)}


def _sample_table(records, params, summary, fmt: str) -> str:
    stats = summary["stats"]
    cols = summary["columns"]
    csv = fmt == "csv"
    header = ["sample", *params, "status"] + [stats[c]["label"] for c in cols]
    rows = []
    for r in records:
        rows.append([r.name, *[show(r.overrides.get(p), 1000 if csv else 40) for p in params],
                     r.status] + [format_metric(metric_value(r.metrics, c), stats[c]["scale"],
                                                csv) for c in cols])
    for what in ("mean", "std", "worst"):
        rows.append([what, *[""] * len(params), f"n={summary['n_completed']}"]
                    + [format_metric(stats[c][what], stats[c]["scale"], csv) for c in cols])
    return render_table(header, rows, fmt)


def _stats_table(summary: dict, fmt: str = "markdown") -> str:
    header = ["metric", "mean", "std", "worst", "worst sample", "defined"]
    rows = []
    for c in summary["columns"]:
        s = summary["stats"][c]
        rows.append([s["label"], format_metric(s["mean"], s["scale"]),
                     format_metric(s["std"], s["scale"]), format_metric(s["worst"], s["scale"]),
                     s["worst_sample"] or "", f"{s['defined']}/{summary['n_completed']}"])
    return render_table(header, rows, fmt)


def reached_end_text(records) -> str:
    """``"N of M samples reached their end"`` of ``records``, with how many of those are
    ``completed_degraded`` (the sweep's CLI line, its summary and the reproduction say the
    same)."""
    n_end = sum(reached_end(r.status) for r in records)
    degraded = sum(r.status == "completed_degraded" for r in records)
    return (f"{n_end} of {len(records)} samples reached their end" + (
        f" ({degraded} of them completed_degraded: beyond their actuator; the statistics "
        "include them)"
        if degraded else ""))


def write_summary(out: Path, records: list[SampleRecord], params: list[str], kind: str,
                  summary: dict, title: str) -> list[Path]:
    """Write ``summary.md``, ``summary.csv`` and ``summary.json`` into ``out``; return them."""
    md = (f"# Sweep: {title}\n\n{kind.replace('_', ' ')} over {', '.join(params)}: "
          f"{reached_end_text(records)}. "
          "Statistics over the samples that reached their end (worst: the largest value; for "
          "the steady-state error the largest magnitude; nan settling: never settled).\n\n"
          + _stats_table(summary) + "\n## Samples\n\n"
          + _sample_table(records, params, summary, "markdown"))
    write_text_atomic(out / "summary.md", md)
    write_text_atomic(out / "summary.csv", _sample_table(records, params, summary, "csv"))
    data = {"kind": kind, "parameters": params, **summary,
            "samples": [{"index": r.index, "name": r.name, "overrides": r.overrides,
                         "status": r.status, "message": r.message,
                         "metrics": {c: metric_value(r.metrics, c) for c in summary["columns"]}}
                        for r in records]}
    write_text_atomic(out / "summary.json", json.dumps(json_clean(data), indent=2) + "\n")
    return [out / "summary.md", out / "summary.csv", out / "summary.json"]


def write_sweep_page(out: Path, records: list[SampleRecord], title: str) -> Path:
    """Write the sweep's ``index.html`` (after its figures, which it shows)."""
    return write_collection_report(out, f"Sweep: {title}", {r.name: (r.folder, r.status)
                                                            for r in records}, "summary.csv",
                                   note=metrics_table_notes({r.name: r.metrics
                                                             for r in records if r.metrics}))


def collect_records(samples: list[Sample], samples_dir: Path, results: dict[int, dict],
                    reused: dict[int, dict]) -> list[SampleRecord]:
    """The record of every sample after (part of) a sweep ran.

    Args:
        samples: The plan's samples.
        samples_dir: The sweep's ``samples/`` folder.
        results: Index -> the record :func:`~vicontrol.sweep.engines.run_sample` returned, for
            the samples run by this call.
        reused: Index -> the done marker of the samples finished by an earlier call.
    """
    records = []
    for s in samples:
        folder = samples_dir / s.name
        rec = results.get(s.index)
        done = reused.get(s.index) or (finished(folder) if rec else None)
        if done is not None:
            status = done.get("status", "completed")
        elif rec:
            status = rec["status"]
        else:
            status = "unfinished" if folder.exists() else "not run"
        metrics = read_json(folder / "metrics.json") if done is not None else None
        message = (rec or {}).get("message", "")
        if rec is None and done is not None:
            message = (read_json(folder / "run.json") or {}).get("stop_message") or ""
        records.append(SampleRecord(s.index, s.name, s.overrides, folder, status, metrics,
                                    ran=rec is not None, message=message))
    return records
