"""Typed run records: every signal at controller rate, metrics, save to and load from a folder."""

from __future__ import annotations

import csv
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vicontrol.io import write_npz_atomic, write_text_atomic
from vicontrol.simulation.metrics import (
    actuator_metrics,
    force_metrics,
    position_metrics,
    torque_metrics,
)

#: The old name of :func:`vicontrol.io.write_text_atomic`, kept for existing imports.
write_atomic = write_text_atomic

#: Status of a run: it reached its duration, it was stopped safely, or an error ended it.
STATUSES = ("completed", "completed_degraded", "stopped", "error", "interrupted")


def reached_end(status: str) -> bool:
    """True for the statuses of a run that reached its duration."""
    return status in ("completed", "completed_degraded")


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.bool_):
        return bool(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def json_clean(o):
    """Replace NaN/inf by None recursively so the JSON is strict (and readable by any tool);
    paths become strings."""
    if isinstance(o, float):
        return o if math.isfinite(o) else None
    if isinstance(o, dict):
        return {k: json_clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [json_clean(v) for v in o]
    if isinstance(o, Path):
        return str(o)
    return o


@dataclass
class SimulationResult:
    """One run.

    Attributes:
        signals: Name to array, first dimension the controller step. The main ones: ``t`` [s],
            ``q`` [rad], ``v`` [rad/s], ``tau`` (applied) and ``tau_cmd`` [N m], ``saturated``,
            ``X``, ``Xdot``, ``X_d``, ``Xdot_d``, ``X_r``, ``Xdot_r``, ``Xddot_r`` (task axes),
            ``F`` and ``F_meas`` (force on the environment, task axes) [N], ``f``, ``f_meas``
            (normal components) and ``f_d`` [N], ``depth`` [m], ``contact`` (true contact) and
            ``contact_phase`` (the generator's contact phase), ``gen_*`` and ``ctrl_*``.
        meta: Task axes, joint names, force direction, settings.
        status: One of :data:`STATUSES`.
        stop_reason: Short machine-readable reason (``"non_finite_torque"``, ...), or ``""``.
        stop_message: A sentence for people, or ``""``.
        warnings: Warnings raised while building or running.
    """

    signals: dict[str, np.ndarray]
    meta: dict = field(default_factory=dict)
    status: str = "completed"
    stop_reason: str = ""
    stop_message: str = ""
    warnings: list[str] = field(default_factory=list)
    _metrics: dict | None = field(default=None, repr=False)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.signals[name]

    @property
    def t(self) -> np.ndarray:
        """Sample times [s] (empty for a run that stopped before its first sample)."""
        return self.signals.get("t", np.zeros(0))

    @property
    def n_samples(self) -> int:
        """Number of recorded controller steps."""
        return int(self.t.shape[0])

    @property
    def ok(self) -> bool:
        """True when the run reached its duration (``completed``, or ``completed_degraded``:
        to the end, but with its actuators beyond the tolerated saturation or velocity)."""
        return reached_end(self.status)

    @property
    def degraded(self) -> bool:
        """True when the run reached its end with its actuators beyond what is tolerated."""
        return self.status == "completed_degraded"

    @property
    def metrics(self) -> dict:
        """Force, position and torque metrics (computed once, see :mod:`.metrics`)."""
        if self._metrics is None:
            self._metrics = compute_metrics(self)
        return self._metrics

    # ------------------------------------------------------------------ files
    def save(self, folder: str | os.PathLike, csv_signals: bool = True) -> Path:
        """Write ``signals.npz``, ``signals.csv``, ``metrics.json`` and ``run.json`` to ``folder``.

        Each file is written atomically. A record without any sample (a fault at the first
        step) gets a ``signals.csv`` with its header line only.
        """
        out = Path(folder)
        out.mkdir(parents=True, exist_ok=True)
        write_npz_atomic(out / "signals.npz", self.signals)
        if csv_signals:
            write_text_atomic(out / "signals.csv", self._csv_text())
        write_text_atomic(out / "metrics.json",
                          json.dumps(json_clean(self.metrics), indent=2, default=_json_default)
                          + "\n")
        run = {"status": self.status, "stop_reason": self.stop_reason,
               "stop_message": self.stop_message, "warnings": self.warnings,
               "n_samples": self.n_samples, "meta": self.meta}
        write_text_atomic(out / "run.json",
                          json.dumps(json_clean(run), indent=2, default=_json_default) + "\n")
        return out

    def _csv_text(self) -> str:
        """The signals as CSV: one column per scalar (``q[0]``, ``q[1]``, ...), one row per
        sample; only the header for an empty record."""
        import io

        cols, names = [], []
        for k, a in self.signals.items():
            a = np.asarray(a)
            width = int(np.prod(a.shape[1:])) if a.ndim > 1 else 1
            a2 = a.reshape(a.shape[0], width)
            for j in range(a2.shape[1]):
                names.append(k if a2.shape[1] == 1 else f"{k}[{j}]")
                cols.append(a2[:, j].astype(float))
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(names)
        if cols and cols[0].size:
            for row in np.column_stack(cols):
                w.writerow([f"{x:.9g}" for x in row])
        return buf.getvalue()

    @classmethod
    def load(cls, folder: str | os.PathLike) -> SimulationResult:
        """Read a folder written by :meth:`save`."""
        folder = Path(folder)
        with np.load(folder / "signals.npz") as z:
            signals = {k: z[k] for k in z.files}
        run = json.loads((folder / "run.json").read_text(encoding="utf-8"))
        return cls(signals=signals, meta=run.get("meta", {}), status=run["status"],
                   stop_reason=run.get("stop_reason", ""),
                   stop_message=run.get("stop_message", ""),
                   warnings=list(run.get("warnings", [])))


def compute_metrics(result: SimulationResult) -> dict:
    """Metrics of a run: force (normal axis), position per axis, torque.

    Position errors ``X - X_d`` are taken on every axis in free space and on the motion axes
    only in contact phases (along the force direction the task is the force, and ``X_d`` lies
    inside the environment). ``tracking`` gives ``X - X_r`` (how well the inner loop follows
    the reference) on every axis.
    """
    s, meta = result.signals, result.meta
    t = s["t"]
    out: dict = {"status": result.status, "stop_reason": result.stop_reason,
                 "duration_s": float(t[-1] - t[0]) if t.size else 0.0,
                 "n_samples": int(t.size)}
    if t.size < 2:
        return out
    phase = s["contact_phase"].astype(bool)
    f_d = s["f_d"]
    fm = force_metrics(t, s["f"], f_d if phase.any() else np.zeros_like(f_d), phase)
    if phase.any():
        fm["force_desired_n"] = float(np.max(f_d[phase]))
    out.update(fm)
    axes = list(meta.get("task_axes", [f"axis{j}" for j in range(s["X"].shape[1])]))
    d = np.asarray(meta.get("force_direction", np.zeros(len(axes))), float)
    pos = position_metrics(t, s["X"], s["X_d"], axes, free_mask=~phase, contact_mask=phase)
    trk = position_metrics(t, s["X"], s["X_r"], axes, free_mask=~phase, contact_mask=phase)
    for j, a in enumerate(axes):
        if abs(d[j]) > 1e-9 and phase.any():
            # the force axis in contact: no position task
            pos[a]["rms_error_contact_m"] = float("nan")
            e = (s["X"][:, j] - s["X_d"][:, j])[~phase]
            pos[a]["rms_error_m"] = float(np.sqrt(np.mean(e**2))) if e.size else float("nan")
        pos[a]["tracking_rms_error_m"] = trk[a]["rms_error_m"]
        pos[a]["role"] = "force" if abs(d[j]) > 1e-9 else "motion"
    out["position"] = pos
    out["position_rms_error_m"] = {a: pos[a]["rms_error_m"] for a in axes}
    out.update(torque_metrics(t, s["tau"], s["saturated"]))
    velocity_limit = meta.get("velocity_limit", np.inf)
    out.update(actuator_metrics(t, s["tau_cmd"], s["tau"], s["saturated"], s["v"],
                                np.inf if velocity_limit is None else velocity_limit))
    if "ctrl_theta_norm" in s:
        th = s["ctrl_theta_norm"]
        out["theta_norm_max"] = float(np.nanmax(th))
        out["theta_norm_final"] = float(th[-1])
    return out
