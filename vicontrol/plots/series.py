"""What the figures read from a run: contact phases, axis names, columns, impedance panels."""

from __future__ import annotations

import numpy as np

__all__ = ["IMPEDANCE", "axes_names", "column", "contact_phase", "force_error", "has_gen",
           "impedance_panels"]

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
