"""The metrics of one run, from its record: force, position (per axis and of the motion task),
orientation, torque and actuator (:func:`compute_metrics`, what ``metrics.json`` holds)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from vicontrol.robot.joints import effort_unit
from vicontrol.simulation.metrics import (
    actuator_metrics,
    force_metrics,
    motion_metrics,
    orientation_metrics,
    position_metrics,
    torque_metrics,
)

if TYPE_CHECKING:
    from vicontrol.simulation.result import SimulationResult

__all__ = ["compute_metrics"]


def compute_metrics(result: SimulationResult) -> dict:
    """Metrics of a run: force (normal axis), position per axis, torque.

    Position errors ``X - X_d`` are taken on every axis in free space and on the motion axes
    only in contact phases (along the force direction the task is the force, and ``X_d`` lies
    inside the environment). ``tracking`` gives ``X - X_r`` (how well the inner loop follows
    the reference) on every axis. Each entry ``metric: signal`` of ``meta["summary_signals"]``
    (bounded weights a law declares, e.g. ``theta_norm: ctrl_theta_norm``) adds
    ``<metric>_max`` (over the run) and ``<metric>_final`` (last sample). A task with
    rotation axes adds ``orientation_error_max_deg`` and ``orientation_rms_error_deg``, the
    angle of ``log3(R_d R^T)`` over the contact phases [deg] (its position entries of the
    rotation axes are in rad). ``position_motion_rms_error_contact_m`` (and ``_max_``) is the
    error of the motion task in contact: ``X - X_d`` off the force direction, the true force's
    per sample where it follows a curved surface's normal (``meta``'s
    ``force_direction_follows_normal``), else the fixed one. The torque metrics are in N m on
    a revolute joint and in N on a prismatic one: ``effort_units_per_joint`` (from
    ``meta["joint_units"]``, absent in records written before it) says which.
    """
    s, meta = result.signals, result.meta
    t = s["t"]
    out: dict = {"status": result.status, "stop_reason": result.stop_reason,
                 "duration_s": float(t[-1] - t[0]) if t.size else 0.0,
                 "n_samples": int(t.size)}
    if t.size < 2:
        return out
    phase = s["contact_phase"].astype(bool)
    f_d = s["force_normal_desired"]
    fm = force_metrics(t, s["force_normal"], f_d if phase.any() else np.zeros_like(f_d), phase)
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
    linear = [j for j, a in enumerate(axes) if not str(a).startswith("r")]
    if phase.any() and linear and np.any(d[linear] != 0.0):
        # the force direction: the true force's, per sample, where it follows the normal
        direction = (-s["force_task"][:, linear] if meta.get("force_direction_follows_normal")
                     else d[linear])
        out.update(motion_metrics(s["X"][:, linear], s["X_d"][:, linear], direction, phase))
    if any(str(a).startswith("r") for a in axes) and "orientation_error" in s:
        out.update(orientation_metrics(s["orientation_error"], phase))
    out.update(torque_metrics(t, s["tau_applied"], s["saturated"]))
    if meta.get("joint_units"):
        out["effort_units_per_joint"] = [effort_unit(u) for u in meta["joint_units"]]
    velocity_limit = meta.get("velocity_limit", np.inf)
    out.update(actuator_metrics(t, s["tau_commanded"], s["tau_applied"], s["saturated"],
                                s["v"], np.inf if velocity_limit is None else velocity_limit))
    for metric, signal in meta.get("summary_signals", {}).items():
        if signal in s:
            out[f"{metric}_max"] = float(np.nanmax(s[signal]))
            out[f"{metric}_final"] = float(s[signal][-1])
    return out
