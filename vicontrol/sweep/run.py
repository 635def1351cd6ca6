"""``run_sweep``: plan a sweep, skip its finished samples, run the others on an engine, then
write the summary (also after an interruption)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import yaml

from vicontrol.exceptions import ConfigError, VicontrolError
from vicontrol.io import folder_lock, read_json, remove_folder, write_text_atomic
from vicontrol.progress import SweepProgress
from vicontrol.simulation.result import json_clean
from vicontrol.sweep.engines import ENGINES, cores, require_dask, run_dask, run_local
from vicontrol.sweep.figures import plot_summary
from vicontrol.sweep.plan import (
    PLAN,
    Sample,
    SweepFolderError,
    check_sample,
    finished,
    make_plan,
    plan_difference,
    sample_slug,
)
from vicontrol.sweep.summary import (
    SweepResult,
    collect_records,
    summarize,
    write_summary,
    write_sweep_page,
)

__all__ = ["run_sweep"]


def run_sweep(scenario_path, grid=None, monte_carlo: int | None = None, seed: int = 0,
              out_dir=None, engine: str = "local", scheduler=None, workers: int | None = None,
              plots: bool = True, progress: bool = True,
              sample_figures: bool = False, sample_csv: bool = False,
              overwrite: bool = False) -> SweepResult:
    """Run a grid or Monte Carlo sweep of a scenario file (see the module docs).

    Args:
        scenario_path: The scenario YAML (its ``extends:`` chain is read as usual).
        grid: ``KEY=V1,V2,...`` strings, or a mapping key path -> list of values.
        monte_carlo: Number of Monte Carlo samples drawn from the scenario's
            ``sweep.monte_carlo`` distributions (instead of ``grid``).
        seed: Monte Carlo seed, a whole number >= 0.
        out_dir: Sweep folder (default ``runs/sweep-<scenario file stem>``); rerunning the
            same plan into the same folder skips the samples already finished (a plan that only
            adds samples at the end, such as a larger ``monte_carlo``, extends it); a folder
            holding another plan's sweep is refused (:class:`~vicontrol.sweep.plan.
            SweepFolderError`) unless ``overwrite``.
        engine: ``"local"`` (process pool) or ``"dask"``.
        scheduler: Dask scheduler address (``tcp://host:8786``) or a ``distributed.Client``;
            ``None`` with ``engine="dask"`` starts a ``LocalCluster``.
        workers: Processes (local) or LocalCluster workers; default: all cores.
        plots: Write the summary figures (and, with ``sample_figures``, each run's).
        progress: Show a progress line on stderr.
        sample_figures: Also write each sample's figures and 3D replay (``replay.html``), as
            ``vicontrol run`` does; off by default: they cost about as much as a sample's
            simulation, and the summary figures are what a sweep is read by
            (``vicontrol sweep --sample-figures``).
        sample_csv: Also write each sample's ``signals.csv`` (its ``signals.npz`` holds the
            same signals and is written always); off by default: the CSV of a 20 s run costs
            more than its compiled simulation (``vicontrol sweep --sample-csv``).
        overwrite: Replace the sweep in ``out_dir``: once every sample of this plan is
            validated and built, the folder's old sweep is removed whole and every sample
            runs (nothing is resumed). A non-empty folder that is not a sweep folder is still
            refused.

    Returns:
        A :class:`SweepResult`.

    Raises:
        ConfigError: A bad grid, distribution or seed, or a sample that does not validate or
            build (raised before any sample runs).
        SweepFolderError: The folder holds a different sweep (another scenario, grid, Monte
            Carlo distributions, seed or sample count; the message says which) and not
            ``overwrite``; raised before anything in the folder changes.
        VicontrolError: The folder holds other files or a different sweep's finished sample,
            another sweep is writing it (:class:`~vicontrol.io.FolderBusy`, the lock file
            ``.<folder>.lock`` next to it), or dask is missing (for ``engine="dask"``).
        KeyboardInterrupt: Ctrl-C, or :class:`~vicontrol.interrupts.StopSignal` (SIGTERM,
            SIGHUP under :func:`~vicontrol.interrupts.stop_on_signals`): the workers are
            stopped and the summary of what finished is written first.
    """
    if engine not in ENGINES:
        raise ConfigError(f"got {engine!r}: allowed {', '.join(map(repr, ENGINES))}", "engine")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise ConfigError(f"got {workers!r}: expected a whole number >= 1", "workers")
    if engine == "local" and scheduler is not None:
        raise ConfigError("a scheduler needs the dask engine (--engine dask)", "scheduler")
    if engine == "dask":
        require_dask()
    plan = make_plan(scenario_path, grid, monte_carlo, seed)
    stem = sample_slug(Path(plan.source).stem)
    out = Path(out_dir) if out_dir is not None else Path("runs") / f"sweep-{stem}"
    if out.exists() and not out.is_dir():
        raise VicontrolError(f"sweep folder {out} is a file")
    if out.is_dir() and any(out.iterdir()) and not (out / PLAN).is_file():
        raise VicontrolError(f"folder {out} exists, is not empty and is not a sweep folder: "
                             "choose another --out")
    with folder_lock(out, what="sweep folder"):  # one sweep per folder at a time
        return _run_locked(plan, out, engine, scheduler, workers, plots, progress,
                           sample_figures, sample_csv, overwrite)


def _csv_wanted(folder: Path) -> bool:
    """Whether the scenario a sample folder ran asks for ``signals.csv`` (``outputs.csv``)."""
    try:
        cfg = yaml.safe_load((folder / "scenario.yaml").read_text(encoding="utf-8"))
        return bool(cfg["outputs"]["csv"])
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return True


def _recover(todo: list[Sample], sdir: Path, results: dict[int, dict]) -> None:
    """Add to ``results`` the samples of ``todo`` an interrupted engine did not report but
    whose folder is complete: finished (``done.json`` of this sample) or with the record of
    an interrupted run."""
    for s in todo:
        if s.index in results:
            continue
        folder = sdir / s.name
        done = finished(folder)
        run = read_json(folder / "run.json")
        if done is not None and done.get("fingerprint") == s.fingerprint:
            status, message = done.get("status", "completed"), ""
        elif isinstance(run, dict) and "status" in run:
            status, message = run["status"], run.get("stop_message") or ""
        else:
            continue
        results[s.index] = {"index": s.index, "name": s.name, "status": status,
                            "message": message, "wall_time_s": 0.0}


def _run_locked(plan, out: Path, engine: str, scheduler, workers, plots: bool,
                progress: bool, sample_figures: bool = False,
                sample_csv: bool = False, overwrite: bool = False) -> SweepResult:
    """:func:`run_sweep` once its folder is checked and locked."""
    source, files, samples = plan.source, plan.files, plan.samples
    sdir = out / "samples"
    resume = (out / PLAN).is_file() and not overwrite

    # validate every sample first (its fingerprint); a folder of another plan is refused
    # before anything is built
    for s in samples:
        check_sample(s, source, files, build=False)
    plan_doc = {"scenario": os.path.abspath(source), "files": files, "kind": plan.kind,
                "parameters": plan.params, **plan.spec, "engine": engine,
                "samples": [{"index": s.index, "name": s.name, "overrides": s.overrides,
                             "fingerprint": s.fingerprint} for s in samples]}
    plan_text = json.dumps(json_clean(plan_doc), indent=2, default=str) + "\n"
    if resume:  # never mix two plans in one folder
        why = plan_difference(read_json(out / PLAN), json.loads(plan_text), sdir)
        if why is not None:
            raise SweepFolderError(out, why)
    # build what is still to run (a bad build is refused before any sample runs); keep the
    # finished samples
    todo, reused = [], {}
    for s in samples:
        done = finished(sdir / s.name) if resume else None
        if done is None:
            check_sample(s, source, files, build=True)
            todo.append(s)
        elif done.get("fingerprint") != s.fingerprint:
            # the plan matched: a sample folder edited or copied in by hand
            raise VicontrolError(
                f"{sdir / s.name} holds a finished run of another scenario or other "
                "overrides (the scenario files or the sweep changed): choose another --out "
                "or delete that folder")
        else:
            reused[s.index] = done

    if overwrite and out.is_dir() and any(out.iterdir()):
        remove_folder(out)
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out / PLAN, plan_text)

    tasks = [{"index": s.index, "name": s.name, "overrides": s.overrides, "doc": s.doc,
              "source": source, "files": list(files), "folder": str(sdir / s.name),
              "plots": bool(plots and sample_figures), "csv": bool(sample_csv),
              "fingerprint": s.fingerprint}
             for s in todo]
    results: dict[int, dict] = {}
    bar = SweepProgress(len(tasks), len(samples), progress)
    notes = []
    kept = [s.name for s in samples if s.index in reused and sample_csv
            and not (sdir / s.name / "signals.csv").exists() and _csv_wanted(sdir / s.name)]
    if kept:  # a finished sample is reused as it is: its folder is not written again
        notes.append(f"{len(kept)} finished sample(s) keep the outputs they were written with "
                     f"(no signals.csv, first {kept[0]}): --sample-csv applies to the samples "
                     "run now; their signals.npz holds the same signals, or sweep into a new "
                     "--out")

    if progress:
        n_workers = min(workers or cores(), max(len(tasks), 1))
        if engine == "local":
            where = f"{n_workers} local process{'es' if n_workers > 1 else ''}"
        elif scheduler is None:
            where = "a dask LocalCluster"
        else:
            where = f"dask ({scheduler if isinstance(scheduler, str) else 'the given client'})"
        bar.write(f"sweep: {len(samples)} samples in {out}, {len(reused)} already done, "
                  f"running {len(tasks)} on {where}\n")

    def on_done(rec: dict) -> None:
        results[rec["index"]] = rec
        bar(rec)

    try:
        if tasks:
            if engine == "local":
                run_local(tasks, workers, on_done)
            else:
                run_dask(tasks, scheduler, workers, on_done)
    finally:  # an interrupted sweep still gets a summary of what finished
        _recover(todo, sdir, results)
        records = collect_records(samples, sdir, results, reused)
        summary = summarize(records)
        written = write_summary(out, records, plan.params, plan.kind, summary, plan.title)
        if plots and any(r.metrics for r in records):
            written += plot_summary(records, plan.kind, plan.params, plan.spec, summary,
                                    out / "figures")
        written.append(write_sweep_page(out, records, plan.title))
    return SweepResult(out, plan.kind, plan.params, records, summary, written, notes)
