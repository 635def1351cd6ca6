"""Run a scenario and write its run folder: the public ``simulate`` and ``write_run``."""

from __future__ import annotations

import json
import os
import uuid
from pathlib import Path

import numpy as np
import yaml

from vicontrol.config.scenario import Scenario, load_scenario
from vicontrol.exceptions import ConfigError
from vicontrol.interrupts import StopSignal, pending, stop_check
from vicontrol.io import (
    copy_atomic,
    folder_atomic,
    folder_lock,
    probe_writable,
    write_text_atomic,
)
from vicontrol.report import replay_or_why, write_run_report
from vicontrol.simulation.result import SIGNALS, SimulationResult
from vicontrol.tables import metrics_table, render_table

# metrics_table and render_table live in vicontrol.tables; imported from here by older code
__all__ = ["INFO_ALLOWANCE", "OutputFolderError", "OutputNotWritable", "RECORD_MEMORY_SHARE",
           "check_out_dir", "check_record_memory", "load_metrics", "memory_budget",
           "metrics_table", "prepare", "record_bytes", "render_table", "run_folder_names",
           "simulate", "write_run"]

#: Share of the machine's available memory a run's record may take (see
#: :func:`check_record_memory`).
RECORD_MEMORY_SHARE = 0.5
#: Values per step allowed for the generator's and controller's ``info`` signals (``gen_*``,
#: ``ctrl_*``) in the record estimate; their number is known only once the run starts.
INFO_ALLOWANCE = 32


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
    sim = sc.build()
    check_record_memory(sc, sim)
    return sc, sim


def record_bytes(sim) -> tuple[int, int, int]:
    """The size of the record a built simulator ``sim`` will allocate: ``(bytes, samples,
    values per sample)``, 8 bytes a value, with :data:`INFO_ALLOWANCE` values for the
    ``gen_*``/``ctrl_*`` signals."""
    st = sim.settings
    n = st.n_steps
    size = {"": 1, "nv": sim.plant.nv, "m": len(sim.plant.task_axes)}
    width = sum(size[sig.shape] for sig in SIGNALS.values()) + INFO_ALLOWANCE
    return n * width * 8, n, width


def _available_memory() -> int | None:
    """Bytes of memory available to new processes (``MemAvailable``), or None if unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def memory_budget() -> int:
    """The bytes a run's record may take: :data:`RECORD_MEMORY_SHARE` of the available memory
    (16 GiB assumed available where the system does not say)."""
    available = _available_memory()
    return int(RECORD_MEMORY_SHARE * (available if available else 16 * 2**30))


def check_record_memory(sc: Scenario, sim) -> None:
    """Refuse a run whose record would not fit in :func:`memory_budget` (before it starts).

    Raises:
        ConfigError: At ``simulation.duration``, with the estimate and the longest duration
            that fits.
    """
    need, n, width = record_bytes(sim)
    budget = memory_budget()
    if need <= budget:
        return
    st = sim.settings
    longest = (budget // (width * 8) - 1) * st.control_period
    raise ConfigError(
        f"got {st.duration:g} s: its record needs about {need / 2**30:.3g} GiB ({n} samples x "
        f"{width} values x 8 bytes), more than the budget of {budget / 2**30:.3g} GiB "
        f"({RECORD_MEMORY_SHARE:g} of the available memory); allowed: at most about "
        f"{max(longest, 0.0):.6g} s at control_period = {st.control_period:g} s (or a longer "
        "control_period)", "simulation.duration", sc.source)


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
    stops: list[StopSignal] = []

    def checked() -> None:  # a SIGTERM/SIGHUP noted by vicontrol.interrupts stops here
        try:
            stop_check()
        except StopSignal as stop:
            stops.append(stop)
            raise

    # the stop check is not a per-step callback, so it keeps the compiled engine
    result = sim.run(progress=progress, callback=callback, stop_check=checked)
    signum = stops[0].signum if stops else pending()  # noted, or raised in the loop
    if signum is not None and result.status == "interrupted":
        name = StopSignal(signum).name
        result.stop_reason = name.lower()
        result.stop_message = result.stop_message.replace("by the user", f"by {name}")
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
                 choose: str = "choose another folder", force: str = "pass overwrite=True",
                 problem: str | None = None):
        self.what, self.folder, self.not_empty = what, folder, not_empty
        if problem is None:
            problem = "exists and is not empty" if not_empty else "is a file, not a folder"
        remedy = f"{choose} or {force}" if not_empty else choose
        super().__init__(f"{what} {folder} {problem}: {remedy}", "outputs")

    def reworded(self, choose: str, force: str) -> OutputFolderError:
        """The same error with other remedies (``"choose another --out"``, ``"pass
        --overwrite"``): how a caller with its own options says it."""
        return OutputFolderError(self.what, self.folder, self.not_empty, choose, force)


class OutputNotWritable(ConfigError):
    """An output folder whose place cannot be written: under a file, no permission, a
    read-only or full file system.

    Attributes:
        what: What the folder is for (``"run folder"``).
        folder: The folder.
    """

    def __init__(self, what: str, folder: Path, reason: str):
        self.what, self.folder = what, folder
        super().__init__(f"{what} {folder} cannot be written: {reason}; choose another "
                         "folder", "outputs")

    def reworded(self, choose: str, force: str) -> OutputNotWritable:  # noqa: ARG002
        """The same error (it has no remedy to reword)."""
        return self


def _file_above(out: Path) -> Path | None:
    """The first ancestor of ``out`` that exists and is not a folder, or None."""
    for parent in out.absolute().parents:
        if parent.exists():
            return None if parent.is_dir() else parent
    return None


def check_out_dir(out_dir, overwrite: bool = False, what: str = "run folder") -> Path:
    """Refuse an output folder that exists and is not empty (unless ``overwrite``), that is a
    file, that lies under a file, or whose parent cannot be written (a probe file is created,
    written and removed there; missing parents are created); return it as a Path. Called
    before a run starts, so nothing is simulated for nothing.

    Raises:
        OutputFolderError: The folder is a file, or is not empty without ``overwrite``.
        OutputNotWritable: It lies under a file, or its parent cannot be written.
    """
    out = Path(out_dir)
    above = _file_above(out)
    if above is not None:
        raise OutputNotWritable(what, out, f"{above} is a file, not a folder")
    if out.exists() and not out.is_dir():
        raise OutputFolderError(what, out, not_empty=False)
    if out.is_dir() and any(out.iterdir()) and not overwrite:
        raise OutputFolderError(what, out, not_empty=True)
    try:
        probe_writable(out.absolute().parent)
    except OSError as exc:
        raise OutputNotWritable(what, out, f"{exc.strerror or exc} ({exc.filename or out.parent})"
                                ) from None
    return out


def run_folder_names(paths) -> list[str]:
    """One folder name per scenario file, unique: the file stem as a slug, ``-2``, ``-3``, ...
    added to a stem seen before (two ``scenario.yaml`` of different folders keep both runs)."""
    from vicontrol.naming import slug

    names: list[str] = []
    for p in paths:
        base = slug(Path(p).stem)
        name, k = base, 1
        while name in names:
            k += 1
            name = f"{base}-{k}"
        names.append(name)
    return names


def _input_files(scenario: Scenario) -> list[str]:
    """The files a run needs besides its scenario files, copied into ``inputs/`` (where
    ``vicontrol view`` finds them when the folder moved): the URDF file (none for an
    example-robot-data name) and a mesh surface's ``file``."""
    from vicontrol.robot.loading import URDF_FILE, resolve_robot_source

    files = []
    urdf = scenario.config["robot"]["urdf"]
    if resolve_robot_source(urdf).kind == URDF_FILE and os.path.isfile(urdf):
        files.append(str(urdf))
    surface = (scenario.config.get("environment") or {}).get("surface") or {}
    mesh = surface.get("file") if surface.get("type") == "mesh" else None
    if mesh and os.path.isfile(os.path.expanduser(mesh)):
        files.append(os.path.expanduser(mesh))
    return files


def _write_contents(result: SimulationResult, scenario: Scenario, out: Path,
                    plots: bool, stage=None, replay: bool | None = None,
                    csv: bool | None = None) -> None:
    stage = stage or (lambda name: None)
    stage("inputs")
    write_text_atomic(out / "scenario.yaml", yaml.safe_dump(scenario.config, sort_keys=False))
    files = scenario.files + _input_files(scenario)
    if files:
        inputs = out / "inputs"
        inputs.mkdir(exist_ok=True)
        for f in files:
            copy_atomic(f, inputs / os.path.basename(f))
    figures = None
    if plots and scenario.config["outputs"]["plots"] and result.n_samples > 1:
        stage("figures")  # drawn beside the record and the replay (vicontrol.figure_job)
        from vicontrol.figure_job import FigureJob

        figures = FigureJob(result, out / "figures", label=scenario.name)
    plotted = plots and scenario.config["outputs"]["plots"]
    replay_error = ""
    try:
        result.save(out, csv_signals=scenario.config["outputs"]["csv"] if csv is None else csv,
                    stage=stage)
        if plotted if replay is None else replay:
            stage("replay")
            replay_error = replay_or_why(out)
        why = figures.wait() if figures is not None else None
    except BaseException:  # Ctrl-C, a full disk: no figure is moved into place
        if figures is not None:
            figures.cancel()
        raise
    if figures is not None:
        if why is not None:
            result.warnings.append(f"figures not written: {why}")
        result.write_record(out)  # run.json again: with the figures' digests, any warning
    write_run_report(out, replay=False, stage=stage, replay_error=replay_error)


def write_run(result: SimulationResult, scenario: Scenario, out_dir, plots: bool = True,
              overwrite: bool = False, extra: dict[str, str] | None = None,
              stage=None, replay: bool | None = None, csv: bool | None = None) -> Path:
    """Write the run folder: inputs, signals, metrics and (optionally) figures.

    Layout: ``scenario.yaml`` (the validated document, defaults filled in, enough to rerun),
    ``inputs/`` (copies of every scenario file read and of the URDF file, if the robot is one),
    ``signals.npz``, ``signals.csv``,
    ``metrics.json``, ``run.json`` and ``figures/*.png``.

    The folder is one unit: it is written whole under a hidden name next to it and swapped
    in when complete (:func:`vicontrol.io.folder_atomic`), so it appears complete or not at
    all and an old folder (``overwrite``) is replaced whole, none of its files left beside the
    new ones. The lock file ``.<name>.lock`` next to it refuses a second process writing it at
    once (:class:`~vicontrol.io.FolderBusy`). ``run.json`` and ``signals.npz`` carry one new
    ``run_id``. A folder that exists and is not empty is refused without ``overwrite``. A
    record without any sample (a fault at the first step) is written too, with an empty time
    axis.

    Args:
        extra: File name -> text, written into the folder with the run (a sweep's markers).
        stage: Called with the name of each part as its writing starts (``"inputs"``,
            ``"figures"``, ``"npz"``, ``"csv"``, ``"metrics"``, ``"replay"``, ``"report"``):
            :meth:`vicontrol.progress.RunProgress.stage` shows them; None: nothing.
        replay: Write the 3D replay (``replay.html``); None: when the figures are written.
        csv: Write ``signals.csv``; None: as the scenario's ``outputs.csv`` says.
    """
    out = check_out_dir(out_dir, overwrite)
    if "t" not in result.signals:  # no sample recorded: keep an empty, loadable record
        result.signals["t"] = np.zeros(0)
    result.meta["run_id"] = uuid.uuid4().hex
    with folder_lock(out), folder_atomic(out) as tmp:
        for name, text in (extra or {}).items():
            write_text_atomic(tmp / name, text)
        _write_contents(result, scenario, tmp, plots, stage, replay, csv)
    return out


def load_metrics(run_dir) -> dict:
    """``metrics.json`` of a run folder."""
    return json.loads((Path(run_dir) / "metrics.json").read_text(encoding="utf-8"))
