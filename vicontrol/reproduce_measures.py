"""What docs/reproduction.md measures: the runs, their summary, the tables and the verdicts.

The page itself is written by :mod:`vicontrol.reproduce`; the tests compare its tables with
fresh runs through :func:`table_row`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from vicontrol.tables import METRIC_COLUMNS

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "configs" / "paper"
#: Where the page and its figures go by default: the project's docs/ folder.
DOCS = ROOT / "docs"

RUNS = {
    "e1_pbavitg": PAPER / "example1_pbavitg.yaml",
    "e1_avitg": PAPER / "example1_avitg.yaml",
    "e2_fbavic": PAPER / "example2_fbavic.yaml",
    "e2_fbic": PAPER / "example2_fbic.yaml",
    "e1_pbavitg_tuned": PAPER / "tuned" / "example1_pbavitg.yaml",
    "e1_avitg_tuned": PAPER / "tuned" / "example1_avitg.yaml",
    "e2_fbavic_tuned": PAPER / "tuned" / "example2_fbavic.yaml",
    "e2_fbic_tuned": PAPER / "tuned" / "example2_fbic.yaml",
}
for _g in ("pbavitg", "avitg"):
    for _e in ("duffing", "linear"):
        for _s in ("paper", "tuned"):
            RUNS[f"2x2_{_g}_{_e}_{_s}"] = PAPER / "example1_2x2" / f"{_g}_{_e}_{_s}.yaml"


def x_roughness(r) -> float:
    """RMS of the x acceleration in contact phases [m/s^2] (smoothness of the x trajectory)."""
    phase = r["contact_phase"].astype(bool)
    a = np.gradient(r["Xdot"][:, 0], r.t)
    return float(np.sqrt(np.mean(a[phase] ** 2))) if phase.any() else math.nan


def oscillation_count(r) -> int:
    """Sign changes of f - F_d in the first contact phase after first contact (ringing)."""
    phase = r["contact_phase"].astype(bool)
    idx = np.where(phase)[0]
    if idx.size == 0:
        return 0
    stop = idx[0] + np.argmax(~phase[idx[0]:]) if (~phase[idx[0]:]).any() else len(phase)
    e = (r["force_normal"] - r["force_normal_desired"])[idx[0]:stop]
    first = np.argmax(r["force_normal"][idx[0]:stop] > 0)
    e = e[first:]
    band = 0.02 * float(np.max(r["force_normal_desired"][idx[0]:stop]))
    s = np.sign(np.where(np.abs(e) < band, 0.0, e))
    s = s[s != 0]
    return int(np.sum(s[1:] != s[:-1]))


def fmt(v, nd=3):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "n/a"
    if isinstance(v, int):
        return str(v)
    return f"{v:.{nd}g}"


def summarize(r) -> dict:
    m = r.metrics
    return {
        "status": r.status,
        "overshoot": m["force_overshoot_pct"],
        "settle2": m["force_settling_time_s"],
        "settle5": m["force_settling_time_5pct_s"],
        "ss": m["force_steady_state_error_n"],
        "rms_f": m["force_rms_error_n"],
        "peak_f": m["force_peak_n"],
        "osc": oscillation_count(r),
        "rough_x": x_roughness(r),
        "x_free": m["position"]["x"]["rms_error_free_m"],
        "y_free": m["position"]["y"]["rms_error_free_m"],
        "y_contact": m["position"]["y"]["rms_error_contact_m"],
        "theta_max": m.get("theta_norm_max", math.nan),
        "theta_final": m.get("theta_norm_final", math.nan),
        "tau_cmd": m["torque_commanded_peak_nm"],
        "tau_peak": m["torque_peak_nm"],
        "sat": m["saturated_time_pct"],
        "vel": m["velocity_limit_breaches"],
        "theta_late": _late_spread(r),
    }


def _late_spread(r, window: float = 5.0) -> float:
    """Range of ``|Theta|`` over the last ``window`` seconds [same unit], nan without it."""
    if "ctrl_theta_norm" not in r.signals or r.n_samples == 0:
        return math.nan
    th = r["ctrl_theta_norm"][r.t >= r.t[-1] - window]
    return float(np.nanmax(th) - np.nanmin(th))


def verdict(ok_paper: bool | None, ok_tuned: bool | None) -> str:
    """Reproduced when the claim holds for both parameter sets, partly when for one. A pair with
    a run beyond its actuator (``None``) is not a result and is left out of the verdict, which
    then names the one set it rests on."""
    judged = [ok for ok in (ok_paper, ok_tuned) if ok is not None]
    if not judged:
        return "**not judged** (every run beyond its actuator)"
    suffix = "" if len(judged) == 2 else (
        " on the tuned set only (the printed runs are beyond the actuator)" if ok_paper is None
        else " on the printed set only (the tuned runs are beyond the actuator)")
    if all(judged):
        return "**reproduced**" + suffix
    if any(judged):
        return "**partly**" + suffix
    return "**not reproduced**" + suffix


def within(S: dict, *keys: str) -> bool:
    """Whether every run of ``keys`` stayed inside its actuator (status ``completed``)."""
    return all(S[k]["status"] == "completed" for k in keys)


def yes_no(ok: bool | None) -> str:
    """A claim's cell: yes, no, or not a result."""
    return {True: "yes", False: "no", None: "beyond the actuator: not a result"}[ok]


def _label(key: str) -> str:
    return METRIC_COLUMNS[key].label


#: The columns of the run tables: (key of :func:`summarize`, header). Metrics of
#: ``metrics.json`` take their header from :data:`vicontrol.tables.METRIC_COLUMNS`; the others
#: are computed here.
TABLE_COLUMNS = (
    ("status", "status"), ("overshoot", _label("force_overshoot_pct")),
    ("settle2", _label("force_settling_time_s")), ("settle5", _label("force_settling_time_5pct_s")),
    ("ss", _label("force_steady_state_error_n")), ("rms_f", _label("force_rms_error_n")),
    ("peak_f", _label("force_peak_n")), ("osc", "ringing [-]"),
    ("rough_x", "x roughness [m/s^2]"), ("x_free", "RMS e_x free [m]"),
    ("y_free", "RMS e_y free [m]"), ("y_contact", "RMS e_y contact [m]"),
    ("theta_max", _label("theta_norm_max")), ("tau_cmd", _label("torque_commanded_peak_nm")),
    ("tau_peak", _label("torque_peak_nm")), ("sat", _label("saturated_time_pct")),
    ("vel", _label("velocity_limit_breaches")))


def table_header() -> str:
    """The header line of a run table (``|`` in cells escaped)."""
    return "| run | " + " | ".join(c[1].replace("|", "\\|") for c in TABLE_COLUMNS) + " |"


def table_row(label: str, summary: dict) -> str:
    """One run's line of a run table, from :func:`summarize`."""
    return f"| {label} | " + " | ".join(
        fmt(summary[c]) if c != "status" else summary[c] for c, _ in TABLE_COLUMNS) + " |"


def two_by_two_row(key: str, summary: dict) -> str:
    """One line of the Example 1 2x2 table, for the run ``2x2_<generator>_<wall>_<set>``."""
    _, generator, wall, parameters = key.split("_")
    return (f"| {generator.upper()} | {wall} | {parameters} | {fmt(summary['overshoot'])} | "
            f"{fmt(summary['settle5'])} | {summary['osc']} | {fmt(summary['ss'])} | "
            f"{fmt(summary['rms_f'])} |")


#: The printed parameters again, with no actuator limit at all: not results (no arm has such an
#: actuator), only what the 200 N m limit changes.
UNLIMITED = ("e1_pbavitg", "e1_avitg", "e2_fbavic", "e2_fbic")
#: The hard case (configs/paper/hard/): the generator's model 30 % off either way.
HARD = {"hard_low": PAPER / "hard" / "model_low.yaml",
        "hard_high": PAPER / "hard" / "model_high.yaml"}
HARD_MONTE_CARLO = PAPER / "hard" / "montecarlo.yaml"
#: The label of each run in the tables.
ROW_LABELS = {
    "e1_pbavitg": "PBAVITG, paper", "e1_avitg": "AVITG, paper",
    "e1_pbavitg_tuned": "PBAVITG, tuned", "e1_avitg_tuned": "AVITG, tuned",
    "e2_fbavic": "FBAVIC, paper", "e2_fbic": "FBIC, paper",
    "e2_fbavic_tuned": "FBAVIC, tuned", "e2_fbic_tuned": "FBIC, tuned",
    "hard_low": "model x0.7", "hard_high": "model x1.3",
    **{f"{k}_unlimited": f"{lab}, paper, unlimited" for k, lab in (
        ("e1_pbavitg", "PBAVITG"), ("e1_avitg", "AVITG"), ("e2_fbavic", "FBAVIC"),
        ("e2_fbic", "FBIC"))},
}
#: The hard case's goal: (summary key, bound, what).
HARD_GOAL = (("overshoot", 5.0, "force overshoot <= 5 %"),
             ("settle2", 0.5, "settling into +-2 % of F_d within 0.5 s"),
             ("ss_pct", 0.2, "steady-state error (magnitude) <= 0.2 % of F_d"),
             ("sat", 0.0, "no saturated sample"))


#: The paper figure each overlay reproduces, by example (figure names of ``plot_compare``).
PAPER_FIGURES = {
    "example1": {"force": "Paper Fig. 3", "position_x": "Paper Fig. 4",
                 "position_y": "Paper Fig. 5"},
    "example2": {"force": "Paper Fig. 6", "position_x": "Paper Fig. 7",
                 "position_y": "Paper Fig. 8", "impedance": "Paper Fig. 9",
                 "fls": "Paper Fig. 10"},
}


def saturated_in_contact(result) -> int:
    """The samples of a run with a joint clipped while the tool touches the surface."""
    saturated = np.asarray(result["saturated"], bool).reshape(result.n_samples, -1).any(axis=1)
    return int(np.sum(saturated & np.asarray(result["in_contact"], bool)))


def hard_monte_carlo(n: int, work: Path) -> dict | None:
    """The hard case's Monte Carlo of ``n`` samples (a local sweep); its summary statistics."""
    if n <= 0:
        return None
    import tempfile

    from vicontrol.sweep import run_sweep
    from vicontrol.sweep.engines import cores
    from vicontrol.sweep.summary import reached_end_text

    with tempfile.TemporaryDirectory(dir=work) as tmp:
        res = run_sweep(HARD_MONTE_CARLO, monte_carlo=n, seed=1, out_dir=Path(tmp) / "mc",
                        plots=False)
    return {"n": n, "reached": reached_end_text(res.samples), "workers": min(cores(), n),
            "table": res.table(), "stats": res.summary["stats"]}
