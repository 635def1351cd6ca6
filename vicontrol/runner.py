"""Run a scenario and write its run folder: the public ``simulate`` and ``write_run``."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import yaml

from vicontrol.config.scenario import Scenario, load_scenario
from vicontrol.exceptions import ConfigError
from vicontrol.simulation.result import SimulationResult, write_atomic


def _as_scenario(scenario) -> Scenario:
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, (str, os.PathLike)):
        return load_scenario(scenario)
    if isinstance(scenario, dict):
        return Scenario.from_dict(scenario)
    raise TypeError(f"expected a Scenario, a path or a dict, got {type(scenario).__name__}")


def simulate(scenario, progress=None, callback=None) -> SimulationResult:
    """Build and run a scenario (a :class:`Scenario`, a YAML path or a dict).

    Returns:
        The run's :class:`SimulationResult`; ``result.metrics`` is a dict. A run that stops
        early (safe stop, error, Ctrl-C) still returns every sample up to the stop.
    """
    sc = _as_scenario(scenario)
    sim = sc.build()
    result = sim.run(progress=progress, callback=callback)
    result.meta["scenario_name"] = sc.name
    result.meta["scenario_files"] = [os.path.basename(f) for f in sc.files]
    return result


def write_run(result: SimulationResult, scenario: Scenario, out_dir, plots: bool = True,
              overwrite: bool = False) -> Path:
    """Write the run folder: inputs, signals, metrics and (optionally) figures.

    Layout: ``scenario.yaml`` (the validated document, defaults filled in, enough to rerun),
    ``inputs/`` (copies of every file read), ``signals.npz``, ``signals.csv``,
    ``metrics.json``, ``run.json`` and ``figures/*.png``.
    """
    out = Path(out_dir)
    if out.exists() and any(out.iterdir()) and not overwrite:
        raise ConfigError(f"run folder {out} exists and is not empty: choose another --out or "
                          "pass --overwrite", "outputs")
    out.mkdir(parents=True, exist_ok=True)
    write_atomic(out / "scenario.yaml", yaml.safe_dump(scenario.config, sort_keys=False))
    if scenario.files:
        inputs = out / "inputs"
        inputs.mkdir(exist_ok=True)
        for f in scenario.files:
            shutil.copy2(f, inputs / os.path.basename(f))
    result.save(out, csv_signals=scenario.config["outputs"]["csv"])
    if plots and scenario.config["outputs"]["plots"] and result.n_samples > 1:
        from vicontrol.plots import plot_run

        plot_run(result, out / "figures", label=scenario.name)
    return out


def metrics_table(rows: dict[str, dict], fmt: str = "markdown") -> str:
    """A table of the main metrics, one row per run (``markdown`` or ``csv``)."""
    cols = [("force_desired_n", "F_d [N]"), ("force_overshoot_pct", "overshoot [%]"),
            ("force_settling_time_s", "settling 2% [s]"),
            ("force_steady_state_error_n", "ss error [N]"),
            ("force_rms_error_n", "RMS force error [N]"), ("force_peak_n", "peak force [N]"),
            ("torque_peak_nm", "peak |tau| [N m]"), ("saturated_fraction", "saturated [-]"),
            ("torque_total_variation_nm_per_s", "TV(tau) [N m/s]")]
    axes = []
    for m in rows.values():
        for a in m.get("position_rms_error_m", {}):
            if a not in axes:
                axes.append(a)
    header = ["run", "status"] + [c[1] for c in cols] + [f"RMS e_{a} [mm]" for a in axes]

    def num(v, scale=1.0):
        if v is None or (isinstance(v, float) and v != v):
            return "nan"
        return f"{v * scale:.4g}"

    lines = []
    for name, m in rows.items():
        vals = [name, str(m.get("status", ""))] + [num(m.get(k)) for k, _ in cols]
        vals += [num(m.get("position_rms_error_m", {}).get(a), 1e3) for a in axes]
        lines.append(vals)
    if fmt == "csv":
        import csv
        import io

        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(header)
        w.writerows(lines)
        return buf.getvalue()
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(v) + " |" for v in lines]
    return "\n".join(out) + "\n"


def load_metrics(run_dir) -> dict:
    """``metrics.json`` of a run folder."""
    return json.loads((Path(run_dir) / "metrics.json").read_text(encoding="utf-8"))
