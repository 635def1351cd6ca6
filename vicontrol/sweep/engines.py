"""Where the samples of a sweep run: :func:`run_sample` (one sample, in any process) and the
engines that call it, a local process pool or a Dask cluster.

Workers receive a task (a plain dict) and import :func:`run_sample` by its module path
(``vicontrol.sweep.engines.run_sample``) to build and run the sample themselves.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import shutil
import signal
import time
from collections.abc import Callable
from pathlib import Path

from vicontrol.config.engine import validate
from vicontrol.config.scenario import SCENARIO, Scenario
from vicontrol.exceptions import VicontrolError
from vicontrol.interrupts import StopSignal, stop_check, worker_busy, worker_handlers
from vicontrol.io import write_text_atomic
from vicontrol.sweep.plan import DONE, OVERRIDES

__all__ = ["DASK_HINT", "ENGINES", "WORKER_GRACE_S", "cores", "require_dask", "run_dask",
           "run_local", "run_sample", "stop_workers"]

ENGINES = ("local", "dask")
DASK_HINT = 'pip install "vicontrol[dask]"'
#: How long an interrupted sweep waits for its workers to write the record of the sample they
#: run before it kills them [s].
WORKER_GRACE_S = 30.0


def cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def run_sample(task: dict) -> dict:
    """Run one sample and write its folder (the function the engines call; picklable input).

    ``task`` holds ``index``, ``name``, ``overrides``, ``doc`` (the sample's scenario document),
    ``source``, ``files``, ``folder``, ``plots``, ``csv`` (write ``signals.csv``) and
    ``fingerprint``. The folder is emptied and
    ``overrides.json`` written (a sample started, not finished); then the run folder replaces
    it whole, holding ``overrides.json`` again and ``done.json`` (not for an interrupted run),
    so a sample is done exactly when its folder is complete. Returns ``index``, ``name``,
    ``status``, ``message`` and ``wall_time_s``.
    """
    from vicontrol.runner import simulate, write_run

    folder = Path(task["folder"])
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    markers = {OVERRIDES: json.dumps({"index": task["index"], "name": task["name"],
                                      "overrides": task["overrides"]}, indent=2) + "\n"}
    write_text_atomic(folder / OVERRIDES, markers[OVERRIDES])
    out = {"index": task["index"], "name": task["name"], "status": "error", "message": "",
           "wall_time_s": 0.0}
    t0 = time.perf_counter()
    try:
        cfg = validate(task["doc"], SCENARIO, source=task["source"])
        sc = Scenario(cfg, source=task["source"], files=list(task["files"]))
        result = simulate(sc)
    except VicontrolError as exc:
        out["message"] = str(exc)
        return out
    wall = time.perf_counter() - t0
    result.meta["wall_time_s"] = wall
    result.meta["sweep_sample"] = {"index": task["index"], "name": task["name"],
                                   "overrides": task["overrides"]}
    if result.status != "interrupted":
        markers[DONE] = json.dumps(
            {"fingerprint": task["fingerprint"], "status": result.status,
             "wall_time_s": wall, "finished": time.strftime("%Y-%m-%dT%H:%M:%S")},
            indent=2) + "\n"
    write_run(result, sc, folder, plots=task["plots"], overwrite=True, extra=markers,
              csv=bool(task.get("csv", True) and sc.config["outputs"]["csv"]))
    out.update(status=result.status, message=result.stop_message, wall_time_s=wall)
    return out


def _pooled_sample(task: dict) -> dict:
    """:func:`run_sample` in a pool worker: a SIGTERM or SIGHUP stops the run at its next step,
    its record is written, then the worker exits (see :func:`~vicontrol.interrupts.worker_busy`)."""
    with worker_busy():
        return run_sample(task)


def stop_workers(processes, signum: int = signal.SIGTERM, grace: float = WORKER_GRACE_S) -> None:
    """Send ``signum`` (SIGTERM or SIGHUP) to each living process of ``processes``
    (``multiprocessing`` processes), wait for them at most ``grace`` seconds in all, then kill
    (SIGKILL) any left."""
    alive = [p for p in processes if p.is_alive()]
    for p in alive:
        try:
            os.kill(p.pid, signum)
        except ProcessLookupError:
            pass
    deadline = time.monotonic() + grace
    for p in alive:
        p.join(max(0.0, deadline - time.monotonic()))
    for p in alive:
        if p.is_alive():
            p.kill()
            p.join(5.0)


def _failed(task: dict, exc: BaseException) -> dict:
    return {"index": task["index"], "name": task["name"], "status": "error",
            "message": f"{type(exc).__name__}: {exc}", "wall_time_s": 0.0}


def run_local(tasks: list[dict], workers: int | None, on_done: Callable[[dict], None]) -> None:
    """Run ``tasks`` on ``workers`` spawned processes (default: all cores; 1: in this
    process), calling ``on_done`` with each sample's record as it finishes."""
    from concurrent.futures import ProcessPoolExecutor, as_completed

    n = min(workers or cores(), len(tasks))
    if n <= 1:
        for t in tasks:
            try:
                rec = run_sample(t)
            except Exception as exc:  # noqa: BLE001 - one bad sample must not stop the sweep
                rec = _failed(t, exc)
            on_done(rec)
            stop_check()  # a SIGTERM/SIGHUP the run swallowed as an interruption
            if rec["status"] == "interrupted":  # Ctrl-C: the sweep stops too
                raise KeyboardInterrupt
        return
    ex = ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"),
                             initializer=worker_handlers)
    try:
        futs = {ex.submit(_pooled_sample, t): t for t in tasks}
        for fut in as_completed(futs):
            try:
                rec = fut.result()
            except Exception as exc:  # noqa: BLE001
                rec = _failed(futs[fut], exc)
            on_done(rec)
    except BaseException as exc:  # interrupted: no worker may outlive the sweep
        processes = list((getattr(ex, "_processes", None) or {}).values())
        ex.shutdown(wait=False, cancel_futures=True)
        # the signal the sweep got (Ctrl-C: SIGTERM, which the workers handle)
        stop_workers(processes, exc.signum if isinstance(exc, StopSignal) else signal.SIGTERM)
        raise
    ex.shutdown()


def require_dask():
    """The ``distributed`` module.

    Raises:
        VicontrolError: It is not installed (the message names the extra to install).
    """
    try:
        import distributed
    except ImportError:
        raise VicontrolError("the dask engine needs dask.distributed, which is not installed: "
                             f"{DASK_HINT}") from None
    return distributed


def run_dask(tasks: list[dict], scheduler, workers: int | None,
             on_done: Callable[[dict], None]) -> None:
    """Run ``tasks`` on a Dask cluster: the ``scheduler`` address, a ``distributed.Client``,
    or (None) a ``LocalCluster`` of ``workers`` processes started and closed here; calling
    ``on_done`` with each sample's record as it finishes."""
    distributed = require_dask()
    owned = []
    try:
        if scheduler is None:
            cluster = distributed.LocalCluster(
                n_workers=workers or cores(), threads_per_worker=1,
                processes=True, dashboard_address=None)
            owned.append(cluster)
            client = distributed.Client(cluster)
        elif isinstance(scheduler, distributed.Client):
            client = scheduler
        else:
            try:
                client = distributed.Client(scheduler)
            except (OSError, TimeoutError, ValueError) as exc:
                raise VicontrolError(f"cannot connect to the Dask scheduler {scheduler}: "
                                     f"{exc}") from None
        if client is not scheduler:
            owned.append(client)
        futs = [client.submit(run_sample, t, pure=False) for t in tasks]
        by_key = {f.key: t for f, t in zip(futs, tasks, strict=True)}
        try:
            for fut in distributed.as_completed(futs):
                try:
                    rec = fut.result()
                except Exception as exc:  # noqa: BLE001
                    rec = _failed(by_key[fut.key], exc)
                on_done(rec)
        except BaseException:
            client.cancel(futs)
            raise
    finally:
        for o in reversed(owned):
            o.close()
