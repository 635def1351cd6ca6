"""Typed run records: every signal at controller rate, metrics, save to and load from a folder."""

from __future__ import annotations

import csv
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from vicontrol.io import RunFolderError, write_npz_atomic, write_text_atomic
from vicontrol.simulation.digests import check_digests, content_digests
from vicontrol.simulation.run_metrics import compute_metrics  # importable here: its old home

#: The old name of :func:`vicontrol.io.write_text_atomic`, kept for existing imports.
write_atomic = write_text_atomic

#: The entry of ``signals.npz`` holding the run id (``meta["run_id"]``, also in ``run.json``):
#: a folder whose two files name different runs is refused by :meth:`SimulationResult.load`.
RUN_ID_ENTRY = "__run_id__"

#: Status of a run: it reached its duration, it was stopped safely, or an error ended it.
STATUSES = ("completed", "completed_degraded", "stopped", "error", "interrupted")


class Signal(NamedTuple):
    """One recorded signal: its shape per sample, type, unit and meaning.

    Attributes:
        shape: ``""`` (a scalar per sample), ``"nv"`` (one value per joint) or ``"m"`` (one
            value per task axis).
        unit: SI unit, ``"-"`` for flags.
        meaning: What the signal holds, one sentence.
        dtype: ``float`` or ``bool``.
    """

    shape: str
    unit: str
    meaning: str
    dtype: type = float


#: Every signal a run records, in recording order: the one home of their names and units.
#: ``force_*`` is the force the robot exerts on the environment; ``*_task`` is in task
#: coordinates, ``*_normal`` its component along the force direction; ``*_measured`` is what
#: the force sensor gave the controller (the plain name is the true value).
SIGNALS: dict[str, Signal] = {
    "t": Signal("", "s", "time of the controller step"),
    "q": Signal("nv", "rad", "joint positions of the true plant"),
    "v": Signal("nv", "rad/s", "joint velocities of the true plant"),
    "tau_applied": Signal("nv", "N m", "joint torque applied to the plant, after the limits"),
    "tau_commanded": Signal("nv", "N m", "joint torque the controller asked for, before the "
                            "limits"),
    "X": Signal("m", "m", "task position (nominal kinematics at the measured joints)"),
    "Xdot": Signal("m", "m/s", "task velocity (nominal kinematics at the measured joints)"),
    "X_d": Signal("m", "m", "desired task position of the trajectory"),
    "Xdot_d": Signal("m", "m/s", "desired task velocity of the trajectory"),
    "X_r": Signal("m", "m", "reference task position of the generator"),
    "Xdot_r": Signal("m", "m/s", "reference task velocity of the generator"),
    "Xddot_r": Signal("m", "m/s^2", "reference task acceleration of the generator"),
    "force_task": Signal("m", "N", "true contact force the robot exerts on the "
                          "environment, task axes"),
    "force_task_measured": Signal("m", "N", "measured contact force, task axes"),
    "force_normal": Signal("", "N", "true contact force along the force direction"),
    "force_normal_measured": Signal("", "N", "measured contact force along the force "
                                    "direction"),
    "force_normal_desired": Signal("", "N", "desired normal force of the generator"),
    "depth": Signal("", "m", "penetration into the environment (0 when apart)"),
    "saturated": Signal("nv", "-", "true where a torque limit clipped the joint", bool),
    "in_contact": Signal("", "-", "true where the robot touches the environment "
                         "(depth > 0)", bool),
    "contact_phase": Signal("", "-", "true in the generator's contact phase", bool),
    "orientation_error": Signal("", "rad", "angle of log3(R_d R^T), the rotation from the "
                                "task frame's orientation R to its target R_d (NaN without "
                                "rotation task axes)"),
}

#: Families of signals named by a prefix and a key of the component's ``info``.
SIGNAL_PREFIXES: dict[str, str] = {
    "gen_": "every entry of the reference generator's ``info`` at each step (the impedance "
            "parameters in use, ...)",
    "ctrl_": "every entry of the controller's ``info`` at each step (the law's values, then "
             "``manipulability`` and ``damping`` of the task-space inverse)",
}

#: The names of signals before their rename: old name to new name (old run folders load).
RENAMED: dict[str, str] = {
    "tau": "tau_applied", "tau_cmd": "tau_commanded", "F": "force_task",
    "F_meas": "force_task_measured", "f": "force_normal", "f_meas": "force_normal_measured",
    "f_d": "force_normal_desired", "contact": "in_contact",
}

#: Rows of ``signals.csv`` formatted at once (bounds the memory of the formatting).
CSV_BLOCK = 5000

_SHAPES = {"": "(N,)", "nv": "(N, nv)", "m": "(N, m)"}


def signals_markdown() -> str:
    """The page ``docs/signals.md``: one table row per recorded signal, from :data:`SIGNALS`."""
    lines = ["# Recorded signals", "",
             "Every run records these signals at the controller rate (`signals.npz`, "
             "`signals.csv`; `result[name]` in Python). `N` is the number of samples, `nv` the "
             "number of joints, `m` the number of task axes. This page is generated from "
             "`SIGNALS` in `vicontrol/simulation/result.py` by `vicontrol signals-docs -o "
             "docs/signals.md`; a test fails when it is out of date. The joint units are a "
             "revolute joint's: a prismatic joint's `q` is in m, its `v` in m/s and its "
             "`tau_applied`, `tau_commanded` in N. `run.json` says which in "
             "`meta.joint_units` (`rad` or `m` per joint), `metrics.json` in "
             "`effort_units_per_joint`; a metric table with such a run labels its torque "
             "peaks `[N m or N]`, and the figures label each joint's axes in its units.", "",
             "| name | shape | unit | meaning |", "| --- | --- | --- | --- |"]
    lines += [f"| `{name}` | {_SHAPES[sig.shape]} | {sig.unit} | {sig.meaning} |"
              for name, sig in SIGNALS.items()]
    lines += [f"| `{prefix}<key>` | (N,) or (N, m) | per key | {meaning.replace('``', '`')} |"
              for prefix, meaning in SIGNAL_PREFIXES.items()]
    lines += ["", "Renamed signals (folders written before the rename load under the new "
              "names):", "", "| old name | new name |", "| --- | --- |"]
    lines += [f"| `{old}` | `{new}` |" for old, new in RENAMED.items()]
    return "\n".join(lines) + "\n"


def _unknown_signal(name: str, available) -> KeyError:
    """The error for a signal name not in a record: the new name of an old one, or the list."""
    if name in RENAMED:
        return KeyError(f"signal {name!r} was renamed {RENAMED[name]!r}")
    listed = ", ".join(f"{k} [{SIGNALS[k].unit}]" if k in SIGNALS else k for k in available)
    return KeyError(f"no signal {name!r}; available: {listed}")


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
        signals: Name to array, first dimension the controller step: every name of
            :data:`SIGNALS` (units and meanings there, and in ``docs/signals.md``), then the
            ``gen_*`` and ``ctrl_*`` values.
        meta: Task axes, joint names, force direction, settings, ``summary_signals``.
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
        """The signal ``name``.

        Raises:
            KeyError: For a name not recorded: it gives the new name of a renamed signal
                (``'f' was renamed 'force_normal'``), else the names available with units.
        """
        try:
            return self.signals[name]
        except KeyError:
            raise _unknown_signal(name, self.signals) from None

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
    def save(self, folder: str | os.PathLike, csv_signals: bool = True, stage=None) -> Path:
        """Write ``signals.npz``, ``signals.csv``, ``metrics.json`` and ``run.json`` to ``folder``.

        Each file is written atomically. A record without any sample (a fault at the first
        step) gets a ``signals.csv`` with its header line only. ``stage`` (or None) is called
        with ``"npz"``, ``"csv"`` and ``"metrics"`` as each part starts (a progress line).
        """
        stage = stage or (lambda name: None)
        out = Path(folder)
        out.mkdir(parents=True, exist_ok=True)
        run_id = self.meta.get("run_id")
        stage("npz")
        write_npz_atomic(out / "signals.npz", self.signals if run_id is None else
                         {**self.signals, RUN_ID_ENTRY: np.array(str(run_id))})
        if csv_signals:
            stage("csv")
            write_text_atomic(out / "signals.csv", self._csv_text())
        stage("metrics")
        write_text_atomic(out / "metrics.json",
                          json.dumps(json_clean(self.metrics), indent=2, default=_json_default)
                          + "\n")
        return self.write_record(out)

    def write_record(self, folder: str | os.PathLike) -> Path:
        """Write ``run.json`` (status, warnings, meta and the digests of the folder's files) to
        ``folder``; again after files were added beside the record (the figures)."""
        out = Path(folder)
        run = {"status": self.status, "stop_reason": self.stop_reason,
               "stop_message": self.stop_message, "warnings": self.warnings,
               "n_samples": self.n_samples, "meta": self.meta, "files": content_digests(out)}
        write_text_atomic(out / "run.json",
                          json.dumps(json_clean(run), indent=2, default=_json_default) + "\n")
        return out

    def _csv_text(self) -> str:
        """The signals as CSV: one column per scalar (``q[0]``, ``q[1]``, ...), one row per
        sample, each value as ``%.9g`` (flags as 0 and 1); only the header for an empty record.

        Formatted a block of :data:`CSV_BLOCK` rows at a time by one ``%`` of a row template
        repeated over the block (no Python loop per row or per value)."""
        import io

        blocks, names = [], []
        for k, a in self.signals.items():
            a = np.asarray(a)
            width = int(np.prod(a.shape[1:])) if a.ndim > 1 else 1
            names += [k] if width == 1 else [f"{k}[{j}]" for j in range(width)]
            blocks.append(a.reshape(a.shape[0], width).astype(float))
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(names)
        table = np.hstack(blocks) if blocks else np.zeros((0, 0))
        if table.size:
            row = ",".join(["%.9g"] * table.shape[1]) + "\n"
            for start in range(0, table.shape[0], CSV_BLOCK):
                part = table[start:start + CSV_BLOCK]
                buf.write((row * part.shape[0]) % tuple(part.ravel().tolist()))
        return buf.getvalue()

    @classmethod
    def load(cls, folder: str | os.PathLike) -> SimulationResult:
        """Read a folder written by :meth:`save`; signals saved under a name of :data:`RENAMED`
        (folders written before the rename) are read under their new name.

        Raises:
            RunFolderError: The folder, ``run.json`` or ``signals.npz`` is missing, truncated
                or unreadable, or the two files carry different run ids (a folder mixing two
                runs); the message names the file.
        """
        import zipfile
        import zlib

        folder = Path(folder)
        if not folder.is_dir():
            raise RunFolderError(folder, "no such folder" if not folder.exists() else
                                 "not a folder (give a run folder written by vicontrol run)")
        run_file, npz_file = folder / "run.json", folder / "signals.npz"
        try:
            run = json.loads(run_file.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise RunFolderError(run_file, "missing: not a complete run folder") from None
        except (OSError, ValueError) as exc:
            raise RunFolderError(run_file, f"not readable JSON ({exc}): the file is truncated "
                                 "or damaged") from None
        if not isinstance(run, dict) or run.get("status") not in STATUSES:
            raise RunFolderError(run_file, "not a run record (no status among "
                                 f"{', '.join(STATUSES)})")
        try:
            with np.load(npz_file) as z:
                signals = {RENAMED.get(k, k): z[k] for k in z.files}
        except FileNotFoundError:
            raise RunFolderError(npz_file, "missing: not a complete run folder") from None
        except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile, zlib.error) as exc:
            raise RunFolderError(npz_file, f"not readable ({type(exc).__name__}: {exc}): the "
                                 "file is truncated or damaged") from None
        meta = run.get("meta") if isinstance(run.get("meta"), dict) else {}
        npz_id = signals.pop(RUN_ID_ENTRY, None)
        npz_id = None if npz_id is None else str(npz_id)
        if npz_id != meta.get("run_id"):
            raise RunFolderError(folder, f"the files are of different runs: {npz_file.name} "
                                 f"has run id {npz_id}, {run_file.name} has "
                                 f"{meta.get('run_id')}; rerun the scenario into a new folder")
        if "t" not in signals:
            raise RunFolderError(npz_file, "no time signal t: not a run record")
        check_digests(folder, run.get("files"))
        return cls(signals=signals, meta=meta, status=run["status"],
                   stop_reason=run.get("stop_reason", ""),
                   stop_message=run.get("stop_message", ""),
                   warnings=list(run.get("warnings", [])))
