"""Figures of the arm itself: joint torques (commanded and applied, saturation, effort limit)
and joint angles (with the joint limits shaded), for one run or overlaid for several."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from vicontrol.plots.envelope import line
from vicontrol.plots.panels import ordered_runs
from vicontrol.plots.series import contact_phase, position_limits
from vicontrol.plots.style import LINE, SPAN, figure, finish, robust_range, shade, shade_spans
from vicontrol.robot.joints import effort_unit

__all__ = ["joint_angles", "torque"]


def _per_joint(result, key: str) -> np.ndarray | None:
    a = result.signals.get(key)
    if a is None:
        return None
    a = np.asarray(a, float)
    return a[:, None] if a.ndim == 1 else a


def _joint_names(result, n: int) -> list[str]:
    names = list(result.meta.get("joint_names") or [])
    return names if len(names) == n else [f"joint{j + 1}" for j in range(n)]


def _joint_units(result, n: int) -> list[str]:
    """Each joint's position unit, ``"rad"`` or ``"m"`` (``"rad or m"`` for a record written
    before ``meta["joint_units"]``)."""
    units = list(result.meta.get("joint_units") or [])
    return units if len(units) == n else ["rad or m"] * n


def _effort_limit(result, n: int) -> np.ndarray | None:
    lim = result.meta.get("effort_limit")
    if lim is None or np.size(lim) != n:
        return None
    lim = np.asarray(lim, float).ravel()
    return np.where(np.isfinite(lim) & (lim > 0), lim, np.nan)


def _steps(n: int) -> str:
    return f"{n} step" if n == 1 else f"{n} steps"


def torque(results: dict, heading: Callable[[str], str]):
    """Joint torques, one panel per joint; ``None`` when no run recorded ``tau_applied``.

    One run: the applied torque solid, the commanded one thin, the saturated samples shaded
    red and the effort limit ``+-meta["effort_limit"]`` dotted. Several runs: the applied
    torques overlaid (proposed method last), the effort limit of the first.

    Args:
        results: Label to result.
        heading: The figure's title from its base text.
    """
    curves = [c for c in ordered_runs(results) if "tau_applied" in c.result.signals]
    if not curves:
        return None
    first = curves[0].result
    n = _per_joint(first, "tau_applied").shape[1]
    single = len(curves) == 1
    sat = _per_joint(first, "saturated") if single else None
    frac = (f": saturated {100 * sat.astype(bool).any(axis=1).mean():.3g} % of steps "
            "(shaded red, a red band below)" if sat is not None else "")
    fig, axs = figure(n, height=2.3)
    fig.suptitle(heading(("Commanded and applied joint torque" if single
                          else "Applied joint torque") + frac))
    joints, limit = _joint_names(first, n), _effort_limit(first, n)
    units = _joint_units(first, n)
    for j, ax in enumerate(axs):
        shade(ax, first.t, contact_phase(first), label=j == 0)
        for c in curves:
            tau = _per_joint(c.result, "tau_applied")
            if j < tau.shape[1]:
                line(ax, c.result.t, tau[:, j], label="applied" if single else c.label,
                        **c.style())
        cmd = _per_joint(first, "tau_commanded") if single else None
        if cmd is not None and j < cmd.shape[1]:
            line(ax, first.t, cmd[:, j], color="k", label="commanded (cut to the axis)",
                    **LINE["secondary"])
        if sat is not None and j < sat.shape[1] and sat[:, j].any():
            shade_spans(ax, first.t, sat[:, j].astype(bool), "saturated",
                        f"saturated ({_steps(int(sat[:, j].astype(bool).sum()))})")
        if limit is not None and np.isfinite(limit[j]):
            for sign in (1.0, -1.0):
                ax.axhline(sign * limit[j], label="effort limit" if sign > 0 else None,
                           **LINE["limit"])
        # the axis covers the applied torques and the limit; commanded spikes beyond are cut
        shown = [_per_joint(c.result, "tau_applied")[:, j] for c in curves]
        lim = robust_range(shown + ([] if limit is None else [np.array([-1, 1]) * limit[j]]),
                           0.0, 100.0)
        if lim is not None:
            ax.set_ylim(*lim)
        ax.set_title(f"({chr(97 + j)}) {joints[j]}", loc="left")
        effort = {"m": "force", "rad": "torque"}.get(units[j])  # else an old record's "rad or m"
        finish(ax, f"{effort} [{effort_unit(units[j])}]" if effort
               else "torque [N m] or force [N]", xlabel=j == len(axs) - 1)
    return fig


def joint_angles(results: dict, heading: Callable[[str], str]):
    """Joint angles, one panel per joint, the region beyond each joint's position limits
    (``meta["position_limit"]``) shaded red; ``None`` when no run recorded ``q``."""
    curves = [c for c in ordered_runs(results) if "q" in c.result.signals]
    if not curves:
        return None
    first = curves[0].result
    n = _per_joint(first, "q").shape[1]
    lim = position_limits(first.meta, n)
    fig, axs = figure(n, height=2.1)
    fig.suptitle(heading("Joint angles and joint limits"))
    joints, units = _joint_names(first, n), _joint_units(first, n)
    for j, ax in enumerate(axs):
        shade(ax, first.t, contact_phase(first), label=j == 0)
        for c in curves:
            q = _per_joint(c.result, "q")
            if j < q.shape[1]:
                line(ax, c.result.t, q[:, j], label=f"q ({joints[j]})" if len(curves) == 1
                        else c.label, **c.style())
        if lim is not None:
            _limits(ax, lim[0][j], lim[1][j])
        ax.set_title(f"({chr(97 + j)}) {joints[j]}", loc="left")
        finish(ax, "position [m]" if units[j] == "m" else f"angle [{units[j]}]",
               xlabel=j == len(axs) - 1)
    return fig


def _limits(ax, lower: float, upper: float) -> None:
    """Show the limits ``lower``/``upper`` on ``ax``: the axis covers them, beyond is shaded."""
    lo, hi = ax.get_ylim()
    finite = [v for v in (lower, upper) if np.isfinite(v)]
    if not finite:
        return
    span = max(hi, *finite) - min(lo, *finite)
    lo, hi = min(lo, *finite) - 0.05 * span, max(hi, *finite) + 0.05 * span
    label = "beyond the joint limits"
    if np.isfinite(lower):
        ax.axhspan(lo, lower, label=label, **SPAN["outside_limits"])
        label = None
    if np.isfinite(upper):
        ax.axhspan(upper, hi, label=label, **SPAN["outside_limits"])
    ax.set_ylim(lo, hi)
