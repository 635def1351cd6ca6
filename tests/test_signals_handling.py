"""SIGTERM and SIGHUP sent to a real ``vicontrol run`` / ``vicontrol sweep`` process
(docs/reliability.md, case 23): the record written, the documented exit code, no process left.

Every wait is bounded (``WAIT_S``); nothing asserts on wall-clock time. A run's handlers are in
place once its lock file ``.<out>.lock`` exists (it is taken after the scenario is built, just
before the loop), a sweep's workers are running once a sample folder holds
``overrides.json``.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest
import yaml

from vicontrol.cli import main
from vicontrol.simulation.result import SimulationResult

from .helpers import EXAMPLE2_FBAVIC

ROOT = Path(__file__).resolve().parents[1]
#: Bound of every wait for a process or a file [s].
WAIT_S = 120.0
#: A duration the signal always interrupts: the run stops at its next step, so it costs
#: nothing [s]. The compiled loop simulates Example 2's 20 s in about 0.1 s, less than a busy
#: machine may take between the marker a test waits for and the signal it sends (20 s let a
#: sweep's long sample finish first); 300 s take about 1.5 s, the record 120 MB.
LONG = 300


def _scenario(folder: Path, duration: float = LONG) -> Path:
    doc = {"extends": str(EXAMPLE2_FBAVIC), "simulation": {"duration": duration},
           "outputs": {"plots": False}}
    path = folder / "sig.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path


def _start(*args, cwd: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    return subprocess.Popen([sys.executable, "-m", "vicontrol.cli", *map(str, args)], cwd=cwd,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _sample(out: Path, index: int) -> Path:
    """The folder of sample ``index`` of the sweep folder ``out`` (``NNNN-<overrides>``)."""
    found = sorted((out / "samples").glob(f"{index:04d}-*"))
    return found[0] if found else out / "samples" / f"{index:04d}-not-yet"


def _wait_for(what, proc: subprocess.Popen, *paths) -> None:
    """Wait (bounded) until every path exists (a path, or a function giving one); fail if the
    process ends first."""
    deadline = time.monotonic() + WAIT_S
    while not all((p() if callable(p) else p).exists() for p in paths):
        if proc.poll() is not None:
            pytest.fail(f"{what}: the process ended first ({proc.returncode}): "
                        f"{proc.communicate()[1]}")
        if time.monotonic() > deadline:
            proc.kill()
            pytest.fail(f"{what}: {paths} never appeared")
        time.sleep(0.02)


def _family(proc: subprocess.Popen) -> list[psutil.Process]:
    """The process and every descendant it has now."""
    me = psutil.Process(proc.pid)
    return [me, *me.children(recursive=True)]


def _finish(proc: subprocess.Popen, family: list[psutil.Process]) -> tuple[int, str, str]:
    """Wait (bounded) for the process; assert that no process of its family is left."""
    try:
        out, err = proc.communicate(timeout=WAIT_S)
    except subprocess.TimeoutExpired:
        for p in family:
            p.kill()
        pytest.fail("the process did not end after the signal")
    _gone, alive = psutil.wait_procs(family, timeout=WAIT_S)
    assert alive == [], f"processes left: {alive}"
    return proc.returncode, out, err


RUN_CASES = {
    # signal: (exit code, stop_reason)
    "SIGTERM": (1, "sigterm"),
    "SIGHUP": (1, "sighup"),
}


@pytest.mark.parametrize("name", RUN_CASES)
def test_signal_ends_vicontrol_run_like_ctrl_c(tmp_path, name):
    code_expected, reason = RUN_CASES[name]
    out = tmp_path / "run"
    proc = _start("run", _scenario(tmp_path), "--out", out, cwd=tmp_path)
    _wait_for("run", proc, tmp_path / ".run.lock")
    family = _family(proc)
    proc.send_signal(getattr(signal, name))
    code, stdout, err = _finish(proc, family)
    assert code == code_expected, err
    assert "Traceback" not in err
    assert f"stop: interrupted by {name} at step" in err and f"wrote {out}" in stdout
    run = json.loads((out / "run.json").read_text())
    assert run["status"] == "interrupted" and run["stop_reason"] == reason
    back = SimulationResult.load(out)  # one complete folder
    assert 0 < back.n_samples < int(LONG / 1e-3) and back.status == "interrupted"
    assert json.loads((out / "metrics.json").read_text())["status"] == "interrupted"
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []


SWEEP_CASES = {
    # signal: (exit code, summary written, statuses of the short and the long samples)
    "SIGTERM": (128 + signal.SIGTERM, True, ("completed", "interrupted")),
    "SIGHUP": (128 + signal.SIGHUP, True, ("completed", "interrupted")),
    # killed outright: the workers die with their parent (no summary, nothing can be written)
    "SIGKILL": (-signal.SIGKILL, False, None),
}


@pytest.mark.parametrize("name", SWEEP_CASES)
def test_signal_ends_a_sweep_and_its_workers(tmp_path, name):
    code_expected, summary, statuses = SWEEP_CASES[name]
    out = tmp_path / "sweep"
    proc = _start("sweep", _scenario(tmp_path), "--grid", f"simulation.duration=0.1,{LONG}",
                  "--workers", "2", "--out", out, "--no-plots", cwd=tmp_path)
    # the long sample runs once its marker is written; the short one is done once its
    # done.json is
    _wait_for("sweep", proc, lambda: _sample(out, 1) / "overrides.json",
              lambda: _sample(out, 0) / "done.json")
    long = _sample(out, 1)
    family = _family(proc)
    assert len(family) >= 3  # the sweep and its two workers
    proc.send_signal(getattr(signal, name))
    code, _, err = _finish(proc, family)
    assert code == code_expected, err
    assert "Traceback" not in err
    if not summary:
        return
    assert f"interrupted by {name}" in err
    done = json.loads((out / "summary.json").read_text())
    assert [s["status"] for s in done["samples"]] == list(statuses)
    assert done["n_completed"] == 1
    rec = SimulationResult.load(long)  # the interrupted sample's folder is complete
    assert rec.status == "interrupted" and rec.stop_reason == name.lower()
    assert not (long / "done.json").exists()
    assert not (out.parent / ".sweep.lock").exists()


def test_a_second_sweep_into_one_folder_is_refused(tmp_path, capfd):
    out = tmp_path / "sweep"
    sc = _scenario(tmp_path)
    proc = _start("sweep", sc, "--grid", f"simulation.duration={LONG}", "--workers", "1",
                  "--out", out, "--no-plots", cwd=tmp_path)
    try:
        _wait_for("first sweep", proc, lambda: _sample(out, 0) / "overrides.json")
        family = _family(proc)
        code = main(["sweep", str(sc), "--grid", f"simulation.duration={LONG}", "--out",
                     str(out), "--no-plots"])
        err = capfd.readouterr().err
        assert code == 2, err
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert len(lines) == 1 and lines[0].startswith("error: sweep folder"), err
        assert f"process {proc.pid}" in lines[0] and ".sweep.lock" in lines[0]
    finally:
        proc.send_signal(signal.SIGTERM)
    code, _, err = _finish(proc, family)
    assert code == 128 + signal.SIGTERM, err
    # the folder is free again: a resumed sweep runs the interrupted sample
    assert not (tmp_path / ".sweep.lock").exists()


#: A `vicontrol run` whose figure process sends ``SIG`` to the whole process group as it
#: starts drawing (as a batch scheduler does to a job), then draws the figures.
_GROUP_SIGNAL_RUN = """
import os, signal, sys
import vicontrol.plots as plots
real = plots.plot_run
run_process = os.getpid()
def signalled(*args, **kwargs):
    with open({marker!r}, "w") as fh:  # drawn in a process of its own?
        fh.write(str(os.getpid() != run_process))
    os.killpg(os.getpgid(0), signal.{sig})
    return real(*args, **kwargs)
plots.plot_run = signalled
from vicontrol.cli import main
sys.exit(main(["run", {scenario!r}, "--out", {out!r}]))
"""


@pytest.mark.parametrize("name", ["SIGTERM", "SIGHUP"])
def test_a_stop_signal_to_the_process_group_keeps_the_figures(tmp_path, name):
    """SIGTERM or SIGHUP to the whole group while the figures are drawn in their own process:
    the run's process finishes writing the folder (it defers the signal), the figure process
    ignores the signal and finishes, so the folder is whole, figures included; exit 128 + N."""
    sc = tmp_path / "group.yaml"
    sc.write_text(yaml.safe_dump({"extends": str(EXAMPLE2_FBAVIC),
                                  "simulation": {"duration": 0.3}}), encoding="utf-8")
    out = tmp_path / "run"
    marker = tmp_path / "forked.txt"
    code = _GROUP_SIGNAL_RUN.format(sig=name, scenario=str(sc), out=str(out),
                                    marker=str(marker))
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, text=True,
                          capture_output=True, timeout=WAIT_S, start_new_session=True)
    assert proc.returncode == 128 + getattr(signal, name), proc.stderr
    assert marker.read_text() == "True"  # the figure process got the signal too, and drew
    assert "figures not written" not in proc.stderr
    figures = {p.name for p in (out / "figures").glob("*.png")}
    assert {"force.png", "torque.png", "joints.png"} <= figures
    run = json.loads((out / "run.json").read_text())
    assert {f"figures/{f}" for f in figures} <= set(run["files"])
    assert len(SimulationResult.load(out).t) == 301
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []


def test_signals_ignored_at_start_stay_ignored(tmp_path):
    """`nohup vicontrol run ...` (SIGHUP ignored when it starts): a SIGHUP does not stop it."""
    code = ("import signal, sys\nsignal.signal(signal.SIGHUP, signal.SIG_IGN)\n"
            "from vicontrol.interrupts import stop_on_signals, pending\n"
            "with stop_on_signals(defer=True):\n"
            "    assert signal.getsignal(signal.SIGHUP) is signal.SIG_IGN\n"
            "    signal.raise_signal(signal.SIGHUP)\n"
            "    assert pending() is None\n"
            "    assert signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL\n"
            "print('ok')\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.run([sys.executable, "-c", code], env=env, text=True,
                          capture_output=True, timeout=WAIT_S)
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stderr


#: A `vicontrol run` whose figure process writes its pid, kills the run's process (SIGKILL:
#: nothing can be handled) and then keeps drawing for a long while.
_PARENT_KILLED_RUN = """
import os, signal, sys, time
import vicontrol.plots as plots
def killer(*args, **kwargs):
    with open({pidfile!r}, "w") as fh:
        fh.write(str(os.getpid()))
    os.kill(os.getppid(), signal.SIGKILL)
    time.sleep({sleep})  # longer than the test waits: only dying with the run ends it in time
plots.plot_run = killer
from vicontrol.cli import main
sys.exit(main(["run", {scenario!r}, "--out", {out!r}]))
"""


def test_the_figure_process_dies_with_a_killed_run(tmp_path):
    """SIGKILL to the run's process while its figures are drawn: the figure process dies with
    it (PR_SET_PDEATHSIG), it does not go on drawing into a folder nobody will finish."""
    sc = tmp_path / "killed.yaml"
    sc.write_text(yaml.safe_dump({"extends": str(EXAMPLE2_FBAVIC),
                                  "simulation": {"duration": 0.2}}), encoding="utf-8")
    pidfile = tmp_path / "figures.pid"
    code = _PARENT_KILLED_RUN.format(pidfile=str(pidfile), scenario=str(sc),
                                     out=str(tmp_path / "run"), sleep=10 * WAIT_S)
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, text=True,
                          capture_output=True, timeout=WAIT_S)
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    child = int(pidfile.read_text())

    def alive() -> bool:
        try:
            return psutil.Process(child).status() != psutil.STATUS_ZOMBIE
        except psutil.NoSuchProcess:
            return False

    deadline = time.monotonic() + WAIT_S
    try:
        while alive():
            assert time.monotonic() < deadline, f"figure process {child} outlived its run"
            time.sleep(0.05)
    finally:
        if alive():
            psutil.Process(child).kill()
    assert not (tmp_path / "run").exists()
