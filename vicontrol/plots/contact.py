"""The force-penetration figure: the recorded normal force against the penetration depth, with
the static curve of the run's contact model."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from vicontrol.plots.panels import ordered_runs
from vicontrol.plots.series import contact_model_force
from vicontrol.plots.style import LINE, figure, finish

__all__ = ["force_penetration"]


def _in_contact(result) -> np.ndarray:
    s = result.signals
    if "in_contact" in s:
        return np.asarray(s["in_contact"], bool).ravel()
    return np.asarray(s["depth"], float).ravel() > 0.0


def force_penetration(results: dict, heading: Callable[[str], str]):
    """Normal force [N] against penetration depth [mm] in contact, and the contact model's
    static force (``meta["contact_model"]``) over the same depths; ``None`` when no run has
    ``depth`` and a sample in contact."""
    curves = [c for c in ordered_runs(results)
              if "depth" in c.result.signals and "force_normal" in c.result.signals
              and _in_contact(c.result).any()]
    if not curves:
        return None
    fig, (ax,) = figure(1, height=4.2, width=8.0, sharex=False)
    meta = curves[0].result.meta
    name = (meta.get("contact_model") or {}).get("name") or meta.get("environment_model")
    fig.suptitle(heading("Contact force against penetration depth"
                         + (f" ({name} model)" if name else "")))
    deepest = 0.0
    for c in curves:
        m = _in_contact(c.result)
        d = np.asarray(c.result.signals["depth"], float).ravel()[m]
        f = np.asarray(c.result.signals["force_normal"], float).ravel()[m]
        deepest = max(deepest, float(np.nanmax(d)) if d.size else 0.0)
        ax.plot(1e3 * d, f, label=f"{c.label}: recorded" if len(curves) > 1 else "recorded",
                **{**c.style(), "ls": "none", "marker": ".", "ms": 2.5})
    depth = np.linspace(0.0, max(deepest, 1e-6) * 1.1, 200)
    model = contact_model_force(meta, depth)
    if model is not None:
        ax.plot(1e3 * depth, model, label=f"{name} model (static, depth rate 0)",
                **LINE["desired"])
    ax.set_xlabel("penetration depth [mm]")
    finish(ax, "normal force f [N]")
    return fig
