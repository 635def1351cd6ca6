"""Run a scenario and write its run folder: the public ``simulate`` and ``write_run``."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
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


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def check_out_dir(out_dir, overwrite: bool = False, what: str = "run folder") -> Path:
    """Refuse an output folder that exists and is not empty (unless ``overwrite``), or that is
    a file; return it as a Path. Called before a run starts, so nothing is simulated for
    nothing."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"{what} {out} is a file, not a folder: choose another --out",
                          "outputs")
    if out.is_dir() and any(out.iterdir()) and not overwrite:
        raise ConfigError(f"{what} {out} exists and is not empty: choose another --out or "
                          "pass --overwrite", "outputs")
    return out


def _copy_atomic(src, dst: Path) -> None:
    fd, tmp = tempfile.mkstemp(dir=dst.parent, prefix=f".{dst.name}.", suffix=".tmp")
    os.close(fd)
    try:
        shutil.copy2(src, tmp)
        os.replace(tmp, dst)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _write_contents(result: SimulationResult, scenario: Scenario, out: Path,
                    plots: bool) -> None:
    write_atomic(out / "scenario.yaml", yaml.safe_dump(scenario.config, sort_keys=False))
    if scenario.files:
        inputs = out / "inputs"
        inputs.mkdir(exist_ok=True)
        for f in scenario.files:
            _copy_atomic(f, inputs / os.path.basename(f))
    if plots and scenario.config["outputs"]["plots"] and result.n_samples > 1:
        from vicontrol.plots import plot_run

        # figures go to a hidden folder first, then each one replaces its old version
        fig_tmp = Path(tempfile.mkdtemp(dir=out, prefix=".figures."))
        try:
            plot_run(result, fig_tmp, label=scenario.name)
            figures = out / "figures"
            figures.mkdir(exist_ok=True)
            for f in sorted(fig_tmp.iterdir()):
                os.replace(f, figures / f.name)
        except Exception as exc:  # the record matters more than its figures
            result.warnings.append(f"figures not written: {type(exc).__name__}: {exc}")
        finally:
            shutil.rmtree(fig_tmp, ignore_errors=True)
    # the record last: run.json (with any warning above) marks a complete folder
    csv_signals = scenario.config["outputs"]["csv"]
    if csv_signals and result.n_samples == 0:
        # a fault at the first step: SimulationResult.save cannot write the CSV of an empty
        # record (it reshapes each signal to (0, -1)); write its header here
        names = []
        for k, a in result.signals.items():
            width = int(np.prod(np.shape(a)[1:], dtype=int))
            names += [k] if np.ndim(a) <= 1 else [f"{k}[{j}]" for j in range(width)]
        write_atomic(out / "signals.csv", ",".join(names) + "\n")
        csv_signals = False
    result.save(out, csv_signals=csv_signals)


def write_run(result: SimulationResult, scenario: Scenario, out_dir, plots: bool = True,
              overwrite: bool = False) -> Path:
    """Write the run folder: inputs, signals, metrics and (optionally) figures.

    Layout: ``scenario.yaml`` (the validated document, defaults filled in, enough to rerun),
    ``inputs/`` (copies of every file read), ``signals.npz``, ``signals.csv``,
    ``metrics.json``, ``run.json`` and ``figures/*.png``.

    Nothing is ever half-written: a new folder is written under a hidden name next to it and
    renamed into place when complete; into an existing folder (``overwrite``) every file is
    written to a temporary name and renamed over the old one. A folder that exists and is not
    empty is refused without ``overwrite``. A record without any sample (a fault at the first
    step) is written too, with an empty time axis.
    """
    out = check_out_dir(out_dir, overwrite)
    if "t" not in result.signals:  # no sample recorded: keep an empty, loadable record
        result.signals["t"] = np.zeros(0)
    if out.is_dir():
        _write_contents(result, scenario, out, plots)
        return out
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.partial-"))
    try:
        os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp makes it private; a run folder is not
        _write_contents(result, scenario, tmp, plots)
        os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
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
    return render_table(header, lines, fmt)


def render_table(header: list[str], rows: list[list[str]], fmt: str = "markdown") -> str:
    """A table as Markdown (``|`` in cells escaped) or CSV."""
    if fmt == "csv":
        import csv
        import io

        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)
        return buf.getvalue()

    def cell(x):
        return str(x).replace("|", "\\|")

    out = ["| " + " | ".join(map(cell, header)) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(map(cell, r)) + " |" for r in rows]
    return "\n".join(out) + "\n"


def load_metrics(run_dir) -> dict:
    """``metrics.json`` of a run folder."""
    return json.loads((Path(run_dir) / "metrics.json").read_text(encoding="utf-8"))
