"""What the figures read from a run: contact phases, axis names and units, columns, impedance
panels, the entry transients, the joint limits and the contact model's curve."""

from __future__ import annotations

import numpy as np

__all__ = ["ENTRY_TRANSIENT", "IMPEDANCE", "axes_names", "axis_unit", "column",
           "contact_model_force",
           "contact_phase", "entry_transient", "force_error", "has_gen", "impedance_panels",
           "position_limits"]

#: Time after the start of each contact phase left out of the force-error axis range [s].
ENTRY_TRANSIENT = 0.05
#: Task axes measured in metres (drawn in millimetres).
_LENGTH_AXES = ("x", "y", "z")

#: (signal in use, online signal, symbol, online symbol, unit) for each impedance parameter.
IMPEDANCE = (("gen_m_d", "gen_M_d_t", "m_d", "M_d(t)", "kg"),
             ("gen_b_d", "gen_B_d_t", "b_d", "B_d(t)", "N s/m"),
             ("gen_k_d", "gen_K_d_t", "k_d", "K_d(t)", "N/m"))


def contact_phase(result) -> np.ndarray | None:
    """The generator's contact-phase flags of a run, or ``None`` when not recorded."""
    p = result.signals.get("contact_phase")
    return None if p is None else np.asarray(p, bool).ravel()


def axes_names(result) -> list[str]:
    """The task axis names of a run (``axis0``, ... when its meta does not match ``X``)."""
    X = result.signals.get("X")
    m = 0 if X is None else (X.shape[1] if X.ndim > 1 else 1)
    names = list(result.meta.get("task_axes") or [])
    return names if len(names) == m else [f"axis{j}" for j in range(m)]


def column(a: np.ndarray, j: int) -> np.ndarray:
    """Column ``j`` of a per-axis signal (the signal itself when it has one column)."""
    a = np.asarray(a, float)
    return a if a.ndim == 1 else a[:, j]


def force_error(result) -> np.ndarray | None:
    """``f - f_d`` during the contact phases, nan elsewhere [N]; ``None`` without ``f_d``."""
    s = result.signals
    if "force_normal_desired" not in s:
        return None
    e = np.asarray(s["force_normal"], float) - np.asarray(s["force_normal_desired"], float)
    phase = contact_phase(result)
    return e if phase is None else np.where(phase, e, np.nan)


def has_gen(signals: dict) -> bool:
    """True when a run recorded the generator's values (``gen_*``)."""
    return any(k.startswith("gen_") for k in signals)


def impedance_panels(signals: dict) -> list[tuple]:
    """The rows of the impedance figure a run has: :data:`IMPEDANCE` entries, ``phi``, ``f_r``."""
    rows = [spec for spec in IMPEDANCE if spec[0] in signals or spec[1] in signals]
    if "gen_phi" in signals:
        rows.append(("gen_phi", None, "phi", None, "-"))
    if "gen_f_r" in signals:
        rows.append(("gen_f_r", None, "f_r", None, "N"))
    return rows


def axis_unit(name: str) -> tuple[float, str]:
    """(scale, unit) to draw the positions of task axis ``name``: metres are drawn in mm."""
    return (1e3, "mm") if name in _LENGTH_AXES else (1.0, "rad")


def entry_transient(result, duration: float = ENTRY_TRANSIENT) -> np.ndarray | None:
    """True during the first ``duration`` [s] of each contact phase; ``None`` without phases."""
    from vicontrol.simulation.metrics import contact_phases

    phase, t = contact_phase(result), np.asarray(result.t, float)
    if phase is None:
        return None
    mask = np.zeros(t.size, bool)
    for start, stop in contact_phases(phase):
        mask[start:stop] = t[start:stop] < t[start] + duration
    return mask


def position_limits(meta: dict, n: int) -> tuple[np.ndarray, np.ndarray] | None:
    """(lower, upper) joint position limits of a run's meta [rad or m] (non-finite or beyond
    1e6 as nan), or ``None`` when the meta has none for ``n`` joints."""
    lim = meta.get("position_limit")
    if not lim or len(lim) != 2 or len(lim[0]) != n or len(lim[1]) != n:
        return None
    lo, hi = (np.asarray(v, float) for v in lim)
    lo[~(np.abs(lo) < 1e6)] = np.nan
    hi[~(np.abs(hi) < 1e6)] = np.nan
    return lo, hi


def contact_model_force(meta: dict, depth: np.ndarray) -> np.ndarray | None:
    """The static force [N] of the run's contact model at penetration ``depth`` [m] (depth
    rate 0), rebuilt from the name and coefficients the simulator records in
    ``meta["contact_model"]``; ``None`` when the meta has no (known) model."""
    from vicontrol.environment import CONTACT_MODELS

    spec = dict(meta.get("contact_model") or {})
    cls = CONTACT_MODELS.get(spec.pop("name", None))
    if cls is None:
        return None
    model = cls.__new__(cls)  # the coefficients are the model's attributes, as recorded
    try:
        for key, value in spec.items():
            setattr(model, key, value)
        return np.array([model.force(float(d)) for d in depth])
    except (AttributeError, TypeError, ValueError):
        return None
