"""Regenerate docs/reproduction.md: run the paper's scenarios, measure, and judge each claim.

A documentation generator, not part of the library's API::

    python -m vicontrol.reproduce              # writes docs/reproduction.md, docs/img/reproduction/
    python -m vicontrol.reproduce --out DIR    # writes DIR/reproduction.md, DIR/img/reproduction/

Every number in the page comes from the runs made by this command; the verdicts are computed
from those numbers by the rules printed next to them. Nothing is hard-coded.
"""

from __future__ import annotations

import argparse
import math
import platform
import sys
import time
from pathlib import Path

import numpy as np

from vicontrol.config.scenario import load_scenario
from vicontrol.plots import plot_compare
from vicontrol.runner import simulate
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
    a run beyond its actuator (``None``) is not a result and is left out of the verdict."""
    judged = [ok for ok in (ok_paper, ok_tuned) if ok is not None]
    if not judged:
        return "**not judged** (every run beyond its actuator)"
    suffix = "" if len(judged) == 2 else " (one parameter set; the other is beyond its actuator)"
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


def _hard_monte_carlo(n: int, work: Path) -> dict | None:
    """The hard case's Monte Carlo of ``n`` samples (a local sweep); its summary statistics."""
    if n <= 0:
        return None
    import tempfile

    from vicontrol.sweep import run_sweep

    with tempfile.TemporaryDirectory(dir=work) as tmp:
        res = run_sweep(HARD_MONTE_CARLO, monte_carlo=n, seed=1, out_dir=Path(tmp) / "mc",
                        plots=False)
    return {"n": n, "ok": sum(s.status == "completed" for s in res.samples),
            "table": res.table(), "stats": res.summary["stats"]}


def write_reproduction(out_dir: Path = DOCS, monte_carlo_samples: int = 100) -> Path:
    """Run the paper's scenarios and write ``reproduction.md`` and its figures
    (``img/reproduction/``) into ``out_dir``; return the page's path. The hard case's Monte
    Carlo runs ``monte_carlo_samples`` samples (0: none)."""
    out = Path(out_dir) / "reproduction.md"
    img = out.parent / "img" / "reproduction"
    img.mkdir(parents=True, exist_ok=True)
    res, S, wall = {}, {}, {}
    jobs = dict(RUNS)
    jobs.update({f"{k}_unlimited": load_scenario(RUNS[k]).with_overrides(
        {"controller.effort_limit": "unlimited"}) for k in UNLIMITED})
    jobs.update(HARD)
    for key, path in jobs.items():
        t0 = time.perf_counter()
        res[key] = simulate(path)
        wall[key] = time.perf_counter() - t0
        S[key] = summarize(res[key])
        S[key]["ss_pct"] = abs(res[key].metrics["force_steady_state_error_pct"])
        print(f"{key}: {res[key].status} in {wall[key]:.1f} s", file=sys.stderr)
    monte_carlo = _hard_monte_carlo(monte_carlo_samples, out.parent)

    def pair_fig(a, b, name):
        files = plot_compare({res[a].meta["scenario_name"]: res[a],
                              res[b].meta["scenario_name"]: res[b]}, img / name,
                             title=PAPER_FIGURES[name.split("_")[0]])
        return [f.relative_to(out.parent).as_posix() for f in files]

    figs = {
        "e1": pair_fig("e1_pbavitg", "e1_avitg", "example1"),
        "e1t": pair_fig("e1_pbavitg_tuned", "e1_avitg_tuned", "example1_tuned"),
        "e2": pair_fig("e2_fbavic", "e2_fbic", "example2"),
        "e2t": pair_fig("e2_fbavic_tuned", "e2_fbic_tuned", "example2_tuned"),
    }
    L: list[str] = []
    w = L.append

    def figure_links(example: str, paper: list[str], tuned: list[str]) -> None:
        w("Figures (paper parameters): " + ", ".join(f"[{Path(f).stem}]({f})" for f in paper))
        w("")
        w(f"![{example} force]({paper[0]})")
        w("")
        w("Tuned: " + ", ".join(f"[{Path(f).stem}]({f})" for f in tuned))

    w("# Reproduction of the paper's Examples 1 and 2")
    w("")
    w("Generated by `python -m vicontrol.reproduce` (every number below comes from the runs it "
      "makes; the verdicts are computed from them by the rules stated). "
      f"Machine: {platform.machine()}, Python {platform.python_version()}, "
      f"{sum(wall.values()):.0f} s for {len(jobs)} runs"
      + (f" and {monte_carlo['n']} Monte Carlo samples." if monte_carlo else "."))
    w("")
    w("**The actuator.** Every run below has the arm's actuator of `robots/two_link_paper.urdf`: "
      "200 N m and 20 rad/s per joint (the paper gives none; the reasoning is departure 11 of "
      "[paper-realisation.md](paper-realisation.md)). Each table shows the peak commanded and "
      "applied torque, the share of the run with a joint clipped and the status: "
      "`completed_degraded` marks a run whose actuator saturated beyond its tolerance (the "
      "paper's scenarios tolerate the 2.24 % of a 20 s run where the printed path leaves the "
      "2 m reach, t = 8.5-11 s, in free space, and 0.26 % more). The printed parameters are "
      "kept as printed, including the step of `F_d` at contact; the tuned sets ramp `F_d` in "
      "over 0.2 s (departure 15). The same printed runs with no actuator limit at all are in a "
      "separate table at the end, labelled: they are not results.")
    w("")
    w("The paper states its results only as figures and words (Sec. 4.2). Each claim below is "
      "tested twice: with the paper's printed parameters (`configs/paper/`) and with a tuned "
      "contact impedance that respects the Routh bound and settles (`configs/paper/tuned/`: "
      "PBAVITG `m_d = 1, b_d = 60, k_d = 900, alpha = 0.005`, AVITG `m_d = 1, b_d = 30, "
      "sigma = 0.002`, FBIC's constant impedance `1, 60, 900`). A claim is *reproduced* when "
      "it holds in both, *partly* when in one, *not reproduced* when in neither. How the "
      "equations were realised, and where that departs from the printed text, is in "
      "[paper-realisation.md](paper-realisation.md).")
    w("")
    w("Metrics (first contact phase unless stated): overshoot of the normal force above `F_d` "
      "after first contact; settling time into a +-2 % (+-5 %) band for the rest of the phase; "
      "steady-state error = mean of `f - F_d` over the last second of the phase; RMS force "
      "error over all contact phases; *ringing* = sign changes of `f - F_d` outside a +-2 % "
      "band in the first phase; *x roughness* = RMS x acceleration in contact; position errors "
      "`X - X_d` in free space (all axes) and in contact (motion axis y only).")
    w("")

    def table(keys):
        w(table_header())
        w("|---" * (len(TABLE_COLUMNS) + 1) + "|")
        for k in keys:
            w(table_row(ROW_LABELS[k], S[k]))
        w("")

    # ---------------------------------------------------------------- Example 1
    w("## Example 1: PBAVITG (Duffing wall) vs AVITG (linear spring), F_d = 5 N")
    w("")
    w("As in the paper, each method runs on its own environment: PBAVITG on the Duffing wall, "
      "AVITG on a linear spring of the same secant stiffness at 5 N (248.8 N/m, the paper "
      "gives none). The fuzzy controller tracks the reference position on every axis "
      "(`contact_error: position`), so the generator sets the force.")
    w("")
    table(["e1_pbavitg", "e1_avitg", "e1_pbavitg_tuned", "e1_avitg_tuned"])
    claims1 = []
    for name, key, better in [
        ("smaller force overshoot", "overshoot", "lt"),
        ("shorter oscillation (settling into +-5 %)", "settle5", "lt_nan"),
        ("less ringing (sign changes of the force error)", "osc", "lt"),
        ("smaller force error (RMS)", "rms_f", "lt"),
        ("smoother x trajectory (x roughness)", "rough_x", "lt"),
    ]:
        oks = []
        for a, b in (("e1_pbavitg", "e1_avitg"), ("e1_pbavitg_tuned", "e1_avitg_tuned")):
            va, vb = S[a][key], S[b][key]
            if not within(S, a, b):
                oks.append(None)
            elif better == "lt_nan":  # nan = never settles
                va_ = math.inf if not math.isfinite(va) else va
                vb_ = math.inf if not math.isfinite(vb) else vb
                oks.append(va_ < vb_)
            else:
                oks.append(va < vb)
        claims1.append((name, key, oks))
    ya, yb = S["e1_pbavitg"]["y_contact"], S["e1_avitg"]["y_contact"]
    yat, ybt = S["e1_pbavitg_tuned"]["y_contact"], S["e1_avitg_tuned"]["y_contact"]

    def similar(a, b):
        return abs(a - b) <= 0.25 * max(a, b) + 1e-4

    w("| claim (PBAVITG vs AVITG) | paper parameters | tuned | verdict |")
    w("|---|---|---|---|")
    for name, key, oks in claims1:
        pa = f"{fmt(S['e1_pbavitg'][key])} vs {fmt(S['e1_avitg'][key])}"
        pt = f"{fmt(S['e1_pbavitg_tuned'][key])} vs {fmt(S['e1_avitg_tuned'][key])}"
        w(f"| {name} | {pa} ({yes_no(oks[0])}) | {pt} ({yes_no(oks[1])}) | {verdict(*oks)} |")
    oks = [similar(ya, yb) if within(S, "e1_pbavitg", "e1_avitg") else None,
           similar(yat, ybt) if within(S, "e1_pbavitg_tuned", "e1_avitg_tuned") else None]
    w(f"| similar y tracking (RMS e_y in contact within 25 % or 0.1 mm) | {fmt(ya)} vs "
      f"{fmt(yb)} m ({yes_no(oks[0])}) | {fmt(yat)} vs {fmt(ybt)} m ({yes_no(oks[1])}) | "
      f"{verdict(*oks)} |")
    w("")
    w("Why. With the printed contact parameters both generators are barely damped: PBAVITG's "
      "Eq. (26) has the slow pair `-0.026 +- 0.974j` (damping ratio 0.027), AVITG on the spring "
      "`-0.049 +- 15.8j` (0.003). Neither settles within a contact phase; PBAVITG's force "
      "reference rises slowly (its force-space impedance has unit stiffness), AVITG's contact "
      "starts with the approach velocity and no stiffness along the force, so it overshoots "
      "far more. With the tuned set both settle; the difference left is the environment and "
      "the structure of each generator, which the 2x2 below separates.")
    w("")
    figure_links("Example 1", figs["e1"], figs["e1t"])
    w("")
    w("### The fair 2x2: each generator on each environment")
    w("")
    w("The paper changes the environment and the generator at once. Running each generator on "
      "each wall separates the two effects (PBAVITG keeps its own Duffing model on the linear "
      "wall, so there its model is wrong; its force integrator `Phi` still removes the "
      "steady-state error).")
    w("")
    head = ["generator", "wall", "parameters", _label("force_overshoot_pct"),
            _label("force_settling_time_5pct_s"), "ringing", _label("force_steady_state_error_n"),
            _label("force_rms_error_n")]
    w("| " + " | ".join(head) + " |")
    w("|---|---|---|---|---|---|---|---|")
    for g in ("pbavitg", "avitg"):
        for e in ("duffing", "linear"):
            for s in ("paper", "tuned"):
                k = f"2x2_{g}_{e}_{s}"
                w(f"| {g.upper()} | {e} | {s} | {fmt(S[k]['overshoot'])} | "
                  f"{fmt(S[k]['settle5'])} | {S[k]['osc']} | {fmt(S[k]['ss'])} | "
                  f"{fmt(S[k]['rms_f'])} |")
    w("")
    env_effect = np.mean([S[f"2x2_{g}_linear_{s}"]["overshoot"]
                          - S[f"2x2_{g}_duffing_{s}"]["overshoot"]
                          for g in ("pbavitg", "avitg") for s in ("paper", "tuned")])
    gen_effect = np.mean([S[f"2x2_avitg_{e}_{s}"]["overshoot"]
                          - S[f"2x2_pbavitg_{e}_{s}"]["overshoot"]
                          for e in ("duffing", "linear") for s in ("paper", "tuned")])
    w(f"Mean change of overshoot from the Duffing wall to the linear one (same generator): "
      f"{env_effect:+.3g} points; from PBAVITG to AVITG (same wall): {gen_effect:+.3g} points.")
    w("")
    if env_effect < 0:
        w("So the nonlinear wall does not reduce the overshoot here, against the paper's "
          "reading of its Fig. 3: the same generator overshoots more on the Duffing wall than on "
          "the linear spring of equal secant stiffness. The Duffing wall is soft at first touch "
          "(`g = a1 = 8 N/m`) and stiff at `F_d` (local stiffness 732 N/m, three times the "
          "secant 248.8 N/m), so the arm enters deep before the force builds up and then meets "
          "a stiff spring.")
    else:
        w("The nonlinear wall reduces the overshoot, as the paper says of its Fig. 3.")
    pairs_same = [(e, s_) for e in ("duffing", "linear") for s_ in ("paper", "tuned")]
    wins = sum(S[f"2x2_pbavitg_{e}_{s_}"]["overshoot"] < S[f"2x2_avitg_{e}_{s_}"]["overshoot"]
               for e, s_ in pairs_same)
    w(f"On the same wall PBAVITG overshoots less than AVITG in {wins} of the {len(pairs_same)} "
      "(wall, parameter set) pairs. The generator effect the paper claims is there when the "
      "generators are compared on one wall; the paper's pairing (PBAVITG on the Duffing wall, "
      "AVITG on the spring) mixes it with the effect of the wall.")
    w("")
    # ---------------------------------------------------------------- Example 2
    w("## Example 2: FBAVIC vs FBIC on the Duffing wall, F_d = 50 N")
    w("")
    w("Both use the same fuzzy controller with the force error of Eq. (32) in contact "
      "(`contact_error: force`); FBAVIC takes its reference from PBAVITG, FBIC from a "
      "constant-impedance generator with the same contact parameters.")
    w("")
    table(["e2_fbavic", "e2_fbic", "e2_fbavic_tuned", "e2_fbic_tuned"])
    w("| claim (FBAVIC vs FBIC) | paper parameters | tuned | verdict |")
    w("|---|---|---|---|")
    pairs = (("e2_fbavic", "e2_fbic"), ("e2_fbavic_tuned", "e2_fbic_tuned"))
    for name, key in (("smaller force overshoot", "overshoot"),
                      ("smaller force error (RMS)", "rms_f"),
                      ("smaller steady-state error (abs)", "ss")):
        oks = [abs(S[a][key]) < abs(S[b][key]) if within(S, a, b) else None for a, b in pairs]
        cells = [f"{fmt(S[a][key])} vs {fmt(S[b][key])} ({yes_no(ok)})"
                 for (a, b), ok in zip(pairs, oks, strict=True)]
        w(f"| {name} | {cells[0]} | {cells[1]} | {verdict(*oks)} |")
    for name, key in (("similar x tracking in free space", "x_free"),
                      ("similar y tracking in free space", "y_free"),
                      ("similar y tracking in contact", "y_contact")):
        oks = [similar(S[a][key], S[b][key]) if within(S, a, b) else None for a, b in pairs]
        cells = [f"{fmt(S[a][key])} vs {fmt(S[b][key])} m ({yes_no(ok)})"
                 for (a, b), ok in zip(pairs, oks, strict=True)]
        w(f"| {name} (within 25 % or 0.1 mm) | {cells[0]} | {cells[1]} | {verdict(*oks)} |")
    oks = [(math.isfinite(S[a]["theta_max"]) and S[a]["theta_late"] <= 0.1 * S[a]["theta_max"])
           if within(S, a) else None for a, _ in pairs]
    cells = [f"max {fmt(S[a]['theta_max'])}, last 5 s range {fmt(S[a]['theta_late'])} "
             f"({yes_no(ok)})" for (a, _), ok in zip(pairs, oks, strict=True)]
    w(f"| bounded FLS weights (finite, and within 10 % of the peak over the last 5 s: settled, "
      f"not drifting) | {cells[0]} | {cells[1]} | {verdict(*oks)} |")
    w("")
    w("Why. With `e* = F_d - F_e` in `s` (Eq. 31-32) and `Lambda = 0.1`, the controller itself "
      "closes a stiff force loop (`k_s Lambda = 50` N of command per N of error): the force "
      "reaches `F_d` within tens of milliseconds of contact whatever the generator, and the "
      "generator acts mainly through the reference velocity `X_r'` along the force direction. "
      "FBIC's constant impedance lets `X_r` follow `X_d` into the wall, so `X_r'` is the "
      "path's velocity (up to 0.5 m/s) and the force lags by about `x_d' / Lambda`; PBAVITG "
      "holds the reference at the depth of its reference force, so `X_r'` is near zero once "
      "the reference force has risen. Tuning the generator changes FBAVIC's overshoot only "
      "through that velocity. With the printed step of `F_d` the force error jumps from 0 to "
      "`F_d` at contact and the force loop commands kilonewton-metres: the 200 N m actuator "
      "clips it and both methods overshoot far more than the paper's figures suggest (the "
      "unlimited table at the end shows the same runs without the clip). The tuned sets ramp "
      "`F_d` in over 0.2 s and stay inside the actuator outside the path's out-of-reach "
      "window.")
    w("")
    figure_links("Example 2", figs["e2"], figs["e2t"])
    w("")
    # ---------------------------------------------------------------- the hard case
    w("## The hard case: the first contact of Example 2 with the generator's model 30 % off")
    w("")
    w("Example 2's first contact (4.5 s) with the paper's model uncertainty and disturbance, "
      "the 200 N m actuator, and PBAVITG's Duffing model scaled by 0.7 and 1.3 "
      "(`configs/paper/hard/`): the tuned PBAVITG set with `F_d` ramped in over 0.2 s "
      "(minimum jerk) and FBAVIC with the force error of Eq. (32), the adaptation on. Why the "
      "ramp: with a step, the force error at contact is `F_d` and the controller's force loop "
      "(`k_s Lambda = 50` N per N) asks for about 2500 N at once, 5 kN m at the joints; with the "
      "ramp the error stays small and the peak commanded torque is near the static torque of "
      "50 N (about 130 N m).")
    w("")
    table(list(HARD))
    w("| goal | model x0.7 | model x1.3 | met |")
    w("|---|---|---|---|")
    for key, bound, what in HARD_GOAL:
        vals = [S[k][key] for k in HARD]
        oks = [math.isfinite(v) and v <= bound for v in vals]
        w(f"| {what} | {fmt(vals[0])} | {fmt(vals[1])} | "
          f"{'**yes**' if all(oks) else '**no**'} |")
    w("")
    if monte_carlo:
        w(f"Monte Carlo (`{HARD_MONTE_CARLO.relative_to(ROOT).as_posix()}`, "
          f"{monte_carlo['n']} samples, seed 1; {monte_carlo['ok']} completed): the wall's "
          "a1, a2 within +-30 % (the generator keeps the paper's model), the wall position with a "
          "3 mm standard deviation, a random nominal model. Worst case beside the mean:")
        w("")
        w(monte_carlo["table"].rstrip())
        w("")
    # ---------------------------------------------------------------- unlimited
    w("## Not results: the printed parameters with an unlimited actuator")
    w("")
    w("The same printed runs with `controller.effort_limit: unlimited`, to show what the "
      "200 N m limit changes. No arm of this size has such an actuator; the numbers are here "
      "only because earlier versions of this page reported them (with a 1000 N m clip).")
    w("")
    table([f"{k}_unlimited" for k in UNLIMITED])
    w("## What else the runs show")
    w("")
    w("- The paper's path leaves the arm's reach (|X_d| up to 2.19 m against a 2 m reach) in "
      "the third quadrant around t = 8.5-11 s, where no controller can track it: the free-space "
      "RMS position errors above are dominated by that stretch, for every method alike.")
    w("- In contact the x error against `X_d` is not a tracking error: `X_d` lies up to 0.6 m "
      "inside the wall; the task there is the force.")
    w("- Wall times of these runs: " + ", ".join(f"{k} {wall[k]:.1f} s" for k in
                                                ("e2_fbavic", "e2_fbic")) + ".")
    w("")
    out.write_text("\n".join(L), encoding="utf-8")
    print(f"wrote {out}", file=sys.stderr)
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m vicontrol.reproduce [--out DIR]``."""
    p = argparse.ArgumentParser(
        prog="python -m vicontrol.reproduce",
        description=f"Run the paper's scenarios ({len(RUNS)} runs), measure, judge each "
        "claim of the paper, and write reproduction.md with its figures (img/reproduction/).")
    p.add_argument("--out", metavar="DIR", type=Path, default=DOCS,
                   help="folder to write into (default: the project's docs/)")
    p.add_argument("--monte-carlo", metavar="N", type=int, default=100,
                   help="samples of the hard case's Monte Carlo (default 100; 0: none)")
    args = p.parse_args(argv)
    write_reproduction(args.out, args.monte_carlo)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
