"""Run a scenario and write its run folder: the public ``simulate`` and ``write_run``."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import yaml

from vicontrol.config.scenario import Scenario, load_scenario
from vicontrol.exceptions import ConfigError
from vicontrol.io import copy_atomic, files_atomic, folder_atomic, write_text_atomic
from vicontrol.report import write_run_report
from vicontrol.simulation.result import SimulationResult
from vicontrol.tables import metrics_table, render_table

# metrics_table and render_table live in vicontrol.tables; imported from here by older code
__all__ = ["OutputFolderError", "check_out_dir", "load_metrics", "metrics_table", "prepare",
           "render_table", "simulate", "write_run"]


def _as_scenario(scenario) -> Scenario:
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, (str, os.PathLike)):
        return load_scenario(scenario)
    if isinstance(scenario, dict):
        return Scenario.from_dict(scenario)
    raise TypeError(f"expected a Scenario, a path or a dict, got {type(scenario).__name__}")


def prepare(scenario):
    """Load (if needed) and build a scenario: ``(Scenario, Simulator)``, ready to run.

    Args:
        scenario: A :class:`Scenario`, a YAML path or a dict.

    Raises:
        ConfigError: A bad key or value (naming its file and key path).
    """
    sc = _as_scenario(scenario)
    return sc, sc.build()


def simulate(scenario, progress=None, callback=None, simulator=None) -> SimulationResult:
    """Build and run a scenario (a :class:`Scenario`, a YAML path or a dict).

    Args:
        scenario: The scenario.
        progress: Called with the fraction done (0 to 1), or None.
        callback: Called with ``(t, q)`` after every controller step (live viewers), or None.
        simulator: The simulator :func:`prepare` built from this same scenario, to run it
            without building it again; None builds it here.

    Returns:
        The run's :class:`SimulationResult`; ``result.metrics`` is a dict. A run that stops
        early (safe stop, error, Ctrl-C) still returns every sample up to the stop.
    """
    sc = _as_scenario(scenario)
    sim = sc.build() if simulator is None else simulator
    result = sim.run(progress=progress, callback=callback)
    result.meta["scenario_name"] = sc.name
    result.meta["scenario_files"] = [os.path.basename(f) for f in sc.files]
    return result


class OutputFolderError(ConfigError):
    """An output folder that cannot be written: it is a file, or it exists and is not empty.

    Attributes:
        what: What the folder is for (``"run folder"``).
        folder: The folder.
        not_empty: True when it exists and is not empty (False: it is a file).
    """

    def __init__(self, what: str, folder: Path, not_empty: bool,
                 choose: str = "choose another folder", force: str = "pass overwrite=True"):
        self.what, self.folder, self.not_empty = what, folder, not_empty
        problem = "exists and is not empty" if not_empty else "is a file, not a folder"
        remedy = f"{choose} or {force}" if not_empty else choose
        super().__init__(f"{what} {folder} {problem}: {remedy}", "outputs")

    def reworded(self, choose: str, force: str) -> OutputFolderError:
        """The same error with other remedies (``"choose another --out"``, ``"pass
        --overwrite"``): how a caller with its own options says it."""
        return OutputFolderError(self.what, self.folder, self.not_empty, choose, force)


def check_out_dir(out_dir, overwrite: bool = False, what: str = "run folder") -> Path:
    """Refuse an output folder that exists and is not empty (unless ``overwrite``), or that is
    a file; return it as a Path. Called before a run starts, so nothing is simulated for
    nothing.

    Raises:
        OutputFolderError: The folder is a file, or is not empty without ``overwrite``.
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise OutputFolderError(what, out, not_empty=False)
    if out.is_dir() and any(out.iterdir()) and not overwrite:
        raise OutputFolderError(what, out, not_empty=True)
    return out


def _write_contents(result: SimulationResult, scenario: Scenario, out: Path,
                    plots: bool) -> None:
    write_text_atomic(out / "scenario.yaml", yaml.safe_dump(scenario.config, sort_keys=False))
    if scenario.files:
        inputs = out / "inputs"
        inputs.mkdir(exist_ok=True)
        for f in scenario.files:
            copy_atomic(f, inputs / os.path.basename(f))
    if plots and scenario.config["outputs"]["plots"] and result.n_samples > 1:
        from vicontrol.plots import plot_run

        # figures go to a hidden folder first, then each one replaces its old version
        try:
            with files_atomic(out / "figures") as fig_tmp:
                plot_run(result, fig_tmp, label=scenario.name)
        except Exception as exc:  # the record matters more than its figures
            result.warnings.append(f"figures not written: {type(exc).__name__}: {exc}")
    # the record last: run.json (with any warning above) marks a complete folder
    result.save(out, csv_signals=scenario.config["outputs"]["csv"])
    write_run_report(out, replay=plots and scenario.config["outputs"]["plots"])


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
    with folder_atomic(out) as tmp:
        _write_contents(result, scenario, tmp, plots)
    return out


def load_metrics(run_dir) -> dict:
    """``metrics.json`` of a run folder."""
    return json.loads((Path(run_dir) / "metrics.json").read_text(encoding="utf-8"))
