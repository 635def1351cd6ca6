"""Run folders as one unit, output problems before the simulation, unreadable run folders
(docs/reliability.md, cases 17 and 22 to 24): one parametrised table per class.

Every case fails without its behaviour: an old file kept beside a new one, a second writer let
in, a hidden folder left behind, an output problem found after the run (or as a traceback), a
run folder that loads with a traceback or silently mixes two runs.
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml

import vicontrol.io as io_mod
import vicontrol.runner as runner
from vicontrol.cli import main
from vicontrol.io import HIDDEN_FOLDER, RunFolderError, clean_stale, folder_atomic, folder_lock
from vicontrol.simulation.result import RUN_ID_ENTRY, SimulationResult
from vicontrol.simulation.simulator import Simulator

from .helpers import EXAMPLE2_FBAVIC, PAPER, cli_in_process, one_line_error


def _scenario(folder: Path, duration: float = 0.2, name: str = "case.yaml", **sections) -> Path:
    doc = {"extends": str(EXAMPLE2_FBAVIC), "simulation": {"duration": duration}, **sections}
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path




def _dead_pid() -> int:
    """The id of a process that has ended."""
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait(timeout=60)
    return p.pid


def _sleeper() -> subprocess.Popen:
    """A living process (another writer) that the test ends itself."""
    return subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])


def _hidden(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if p.name.startswith("."))


def _run_id(folder: Path) -> str:
    return json.loads((folder / "run.json").read_text())["meta"]["run_id"]


# =============================================================== 17: a run folder is one unit
def _overwrite_with_fewer_outputs(tmp_path, capfd):
    """--overwrite with csv and figures off: the old signals.csv, figures and replay go (the
    new folder has its report page, without a replay)."""
    out = tmp_path / "run"
    assert cli_in_process(capfd, "run", _scenario(tmp_path), "--out", out)[0] == 0
    assert (out / "signals.csv").is_file() and (out / "figures").is_dir()
    lean = _scenario(tmp_path, name="lean.yaml", outputs={"csv": False, "plots": False})
    code, _, err = cli_in_process(capfd, "run", lean, "--out", out, "--overwrite")
    assert code == 0, err
    assert sorted(os.listdir(out)) == ["index.html", "inputs", "metrics.json", "run.json",
                                       "scenario.yaml", "signals.npz"]
    assert "lean.yaml" in os.listdir(out / "inputs")
    assert "case.yaml" not in os.listdir(out / "inputs")
    SimulationResult.load(out)
    assert _hidden(tmp_path) == []


def _second_writer_is_refused(tmp_path, capfd):
    """A living process holds the folder's lock: a run into it is refused before it starts."""
    out = tmp_path / "run"
    holder = _sleeper()
    try:
        (tmp_path / ".run.lock").write_text(f"{holder.pid}\n")
        code, _, err = cli_in_process(capfd, "run", _scenario(tmp_path), "--out", out)
        assert code == 2
        line = one_line_error(err)
        assert str(out) in line and f"process {holder.pid}" in line and ".run.lock" in line
        assert not out.exists()
    finally:
        holder.kill()
        holder.wait(timeout=60)
    # its holder gone, the lock is taken over and removed after the run
    code, _, err = cli_in_process(capfd, "run", _scenario(tmp_path), "--out", out)
    assert code == 0, err
    assert _hidden(tmp_path) == []


def _same_file_name_in_two_folders(tmp_path, capfd):
    """compare of a/case.yaml and b/case.yaml keeps both runs."""
    a = _scenario(tmp_path / "a", duration=0.2)
    b = _scenario(tmp_path / "b", duration=0.3)
    out = tmp_path / "cmp"
    code, _, err = cli_in_process(capfd, "compare", a, b, "--out", out, "--no-plots")
    assert code == 0, err
    assert (out / "case" / "run.json").is_file() and (out / "case-2" / "run.json").is_file()
    assert SimulationResult.load(out / "case").n_samples != \
        SimulationResult.load(out / "case-2").n_samples


def _killed_while_overwriting(tmp_path, capfd):
    """A crash half-way through writing the new folder: the old folder stays whole (its
    run.json and signals.npz of one run), no new file beside it, nothing hidden left."""
    out = tmp_path / "run"
    assert cli_in_process(capfd, "run", _scenario(tmp_path), "--out", out, "--no-plots")[0] == 0
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}

    def crash(*_a, **_k):
        raise KeyboardInterrupt("killed while writing")

    real = SimulationResult.save

    def half_save(self, folder, csv_signals=True, **_progress):
        (Path(folder) / "signals.npz").write_bytes(b"new, half")
        crash()

    SimulationResult.save = half_save
    try:
        code, _, err = cli_in_process(capfd, "run", _scenario(tmp_path, duration=0.3), "--out", out,
                                      "--overwrite", "--no-plots")
    finally:
        SimulationResult.save = real
    assert code == 130 and "interrupted" in err
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before
    assert SimulationResult.load(out).meta["run_id"] == _run_id(out)
    assert _hidden(tmp_path) == []


def _killed_write_leaves_no_hidden_folder(tmp_path, capfd):
    """The hidden folders of killed writes (their process gone) go at the next write into the
    parent; those of living writers and other hidden names stay."""
    dead, live = _dead_pid(), os.getppid()
    stale = [f".run.partial-{dead}-abc123", f".old.trash-{dead}-x_y"]
    kept = [f".run.partial-{live}-abc123", ".run.partial-abc123", ".mine", ".run.partialx"]
    for name in stale + kept:
        (tmp_path / name).mkdir()
        (tmp_path / name / "run.json").write_text('{"status": "completed"}')
    code, _, err = cli_in_process(capfd, "run", _scenario(tmp_path), "--out", tmp_path / "run",
                                  "--no-plots")
    assert code == 0, err
    assert _hidden(tmp_path) == sorted(kept)
    assert all(HIDDEN_FOLDER.match(n) for n in stale)


def _new_folder_has_usual_mode_and_a_run_id(tmp_path, capfd):
    """A new folder: the usual permissions, one run id in run.json and signals.npz."""
    out = tmp_path / "runs" / "r1"
    assert cli_in_process(capfd, "run", _scenario(tmp_path), "--out", out, "--no-plots")[0] == 0
    with np.load(out / "signals.npz") as z:
        assert str(z[RUN_ID_ENTRY]) == _run_id(out)
    assert RUN_ID_ENTRY not in SimulationResult.load(out).signals
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o777 & ~umask
    assert _hidden(out.parent) == []


FOLDER_CASES = {
    "overwrite_with_fewer_outputs": _overwrite_with_fewer_outputs,
    "second_writer_is_refused": _second_writer_is_refused,
    "same_file_name_in_two_folders": _same_file_name_in_two_folders,
    "killed_while_overwriting": _killed_while_overwriting,
    "killed_write_leaves_no_hidden_folder": _killed_write_leaves_no_hidden_folder,
    "new_folder_has_usual_mode_and_a_run_id": _new_folder_has_usual_mode_and_a_run_id,
}


@pytest.mark.parametrize("case", FOLDER_CASES)
def test_run_folder_is_one_unit(tmp_path, capfd, case):
    FOLDER_CASES[case](tmp_path, capfd)


def test_folder_atomic_swaps_whole_folders_without_the_exchange_call(tmp_path, monkeypatch):
    """Where renameat2 is missing: two renames through a hidden trash folder, the same
    result."""
    monkeypatch.setattr(io_mod, "_exchange", lambda a, b: False)
    out = tmp_path / "f"
    out.mkdir()
    (out / "old.txt").write_text("old")
    with folder_atomic(out) as tmp:
        (tmp / "new.txt").write_text("new")
    assert os.listdir(out) == ["new.txt"] and _hidden(tmp_path) == []


def test_lock_is_reentrant_in_one_process_and_removed_after(tmp_path):
    out = tmp_path / "f"
    with folder_lock(out), folder_lock(out):
        assert (tmp_path / ".f.lock").read_text().strip() == str(os.getpid())
    assert _hidden(tmp_path) == []
    assert clean_stale(tmp_path / "missing") == []


# ======================================================= 22: output problems before the run
class _NoSpaceOs:
    """``os`` as vicontrol.io sees it, on a file system that is full."""

    def __getattr__(self, name):
        return getattr(os, name)

    def write(self, fd, data):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def _out_under_a_file(tmp_path, monkeypatch):
    (tmp_path / "afile").write_text("x")
    return tmp_path / "afile" / "run", ["afile is a file, not a folder"]


def _full_file_system(tmp_path, monkeypatch):
    monkeypatch.setattr(io_mod, "os", _NoSpaceOs())
    return tmp_path / "run", ["No space left on device", "cannot be written"]


def _read_only_place(tmp_path, monkeypatch):
    proc = Path("/proc/self")  # no one, not even root, creates files here
    assert proc.is_dir(), "this test needs Linux's /proc"
    return proc / "vicontrol-run", ["cannot be written"]


class _DeniedTempfile:
    """``tempfile`` as vicontrol.io sees it, in a folder this user may not write."""

    def __getattr__(self, name):
        return getattr(tempfile, name)

    def mkstemp(self, *args, dir=None, **kwargs):
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(dir))


def _no_permission(tmp_path, monkeypatch):
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    if os.geteuid() == 0:  # root writes into any folder: the refusal is the system's, faked
        monkeypatch.setattr(io_mod, "tempfile", _DeniedTempfile())
    return locked / "run", ["Permission denied"]


PREFLIGHT_CASES = {"out_under_a_file": _out_under_a_file, "full_file_system": _full_file_system,
                   "read_only_place": _read_only_place, "no_permission": _no_permission}


@pytest.mark.parametrize("case", PREFLIGHT_CASES)
@pytest.mark.parametrize("command", ["run", "compare"])
def test_output_problems_surface_before_the_simulation(tmp_path, capfd, monkeypatch, case,
                                                       command):
    sc = _scenario(tmp_path / "in")
    out, words = PREFLIGHT_CASES[case](tmp_path, monkeypatch)
    monkeypatch.setattr(Simulator, "run", lambda *a, **k: pytest.fail("simulated"))
    code, _, err = cli_in_process(capfd, command, sc, "--out", out)
    assert code == 2
    line = one_line_error(err)
    assert "outputs:" in line and all(w in line for w in words), line
    assert str(out) in line or str(out.parent) in line


MEMORY_CASES = {
    # (duration [s], memory share): a duration no machine can record; a budget made tiny
    "duration_too_long": (1.0e7, None),
    "small_budget": (0.5, 1e-9),
}


@pytest.mark.parametrize("case", MEMORY_CASES)
@pytest.mark.parametrize("command", ["validate", "run"])
def test_record_too_large_for_memory_fails_before_the_run(tmp_path, capfd, monkeypatch, case,
                                                          command):
    duration, share = MEMORY_CASES[case]
    if share is not None:
        monkeypatch.setattr(runner, "RECORD_MEMORY_SHARE", share)
    monkeypatch.setattr(Simulator, "run", lambda *a, **k: pytest.fail("simulated"))
    sc = _scenario(tmp_path, duration=duration)
    args = [command, sc] + (["--out", tmp_path / "run"] if command == "run" else [])
    code, out, err = cli_in_process(capfd, *args)
    assert code == 2 and out == ""
    line = one_line_error(err)
    n = int(round(duration / 1e-3)) + 1
    assert "simulation.duration" in line and f"{n} samples x" in line and "GiB" in line, line
    assert "allowed: at most about" in line and str(sc) in line
    assert not (tmp_path / "run").exists()


# ======================================================== 24: unreadable run folders in view
def _truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def _mix(run: Path, other: Path) -> None:
    shutil.copy2(other / "signals.npz", run / "signals.npz")


VIEW_CASES = {
    # name: (damage(run, other), the file the message names, words)
    "truncated_signals_npz": (lambda r, o: _truncate(r / "signals.npz"), "signals.npz",
                              "truncated or damaged"),
    "missing_signals_npz": (lambda r, o: (r / "signals.npz").unlink(), "signals.npz",
                            "not a run folder"),
    "missing_run_json": (lambda r, o: (r / "run.json").unlink(), "run.json",
                         "missing: not a complete run folder"),
    "truncated_run_json": (lambda r, o: _truncate(r / "run.json"), "run.json",
                           "truncated or damaged"),
    "run_json_not_a_record": (lambda r, o: (r / "run.json").write_text("[1, 2]"), "run.json",
                              "not a run record"),
    "npz_of_another_run": (_mix, "signals.npz", "the files are of different runs"),
    "npz_member_damaged": (lambda r, o: _damage_member(r / "signals.npz"), "signals.npz",
                           "truncated or damaged"),
}


def _damage_member(npz: Path) -> None:
    """Keep the zip directory, spoil the compressed bytes of its members."""
    data = bytearray(npz.read_bytes())
    with zipfile.ZipFile(npz) as z:
        infos = z.infolist()
    for info in infos:
        start = info.header_offset + 30 + len(info.filename) + 8
        for i in range(start, min(start + 64, start + info.compress_size)):
            data[i] ^= 0xFF
    npz.write_bytes(bytes(data))


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("runs")
    sc = _scenario(base, duration=0.2, outputs={"plots": False})
    for name in ("a", "b"):
        assert main(["run", str(sc), "--out", str(base / name)]) == 0
    return base


@pytest.mark.parametrize("case", VIEW_CASES)
def test_view_of_an_unreadable_run_folder_is_one_line_exit_2(tmp_path, capfd, two_runs, case):
    damage, file_name, words = VIEW_CASES[case]
    run = tmp_path / "run"
    shutil.copytree(two_runs / "a", run)
    damage(run, two_runs / "b")
    capfd.readouterr()
    code, _, err = cli_in_process(capfd, "view", run, "--html", tmp_path / "v.html")
    assert code == 2
    line = one_line_error(err)
    assert file_name in line and words in line, line
    if case != "missing_signals_npz":  # view's own check comes first there
        with pytest.raises(RunFolderError, match=words):
            SimulationResult.load(run)
    assert not (tmp_path / "v.html").exists()


def test_folders_without_a_run_id_still_load(tmp_path, two_runs):
    """A folder written before run ids (and content digests): neither file has one, it loads
    as before."""
    run = tmp_path / "old"
    shutil.copytree(two_runs / "a", run)
    with np.load(run / "signals.npz") as z:
        signals = {k: z[k] for k in z.files if k != RUN_ID_ENTRY}
    np.savez(run / "signals.npz", **signals)
    doc = json.loads((run / "run.json").read_text())
    del doc["meta"]["run_id"], doc["files"]
    (run / "run.json").write_text(json.dumps(doc))
    assert SimulationResult.load(run).n_samples == signals["t"].size


def test_run_json_records_a_digest_of_every_file_and_load_checks_it(tmp_path):
    """A folder whose files do not belong together is refused, naming the file: a changed
    CSV, a metrics.json of another run, a file the record lists but is gone."""
    import json
    import shutil

    import vicontrol as vc
    from vicontrol.io import RunFolderError
    from vicontrol.runner import write_run

    base = vc.load_scenario(PAPER / "tuned" / "example2_fbavic.yaml")
    a, b = (write_run(vc.simulate(sc), sc, tmp_path / name) for sc, name in (
        (base.with_overrides({"simulation.duration": d, "outputs.plots": False}), name)
        for d, name in ((0.05, "a"), (0.06, "b"))))
    files = json.loads((a / "run.json").read_text())["files"]
    assert {"signals.npz", "signals.csv", "metrics.json", "scenario.yaml"} <= set(files)
    SimulationResult.load(a)  # intact
    broken = tmp_path / "broken"
    for damage, name in ((lambda d: (d / "signals.csv").write_text("t\n0\n"), "signals.csv"),
                         (lambda d: shutil.copy(b / "metrics.json", d / "metrics.json"),
                          "metrics.json"),
                         (lambda d: (d / "scenario.yaml").unlink(), "scenario.yaml")):
        shutil.rmtree(broken, ignore_errors=True)
        shutil.copytree(a, broken)
        damage(broken)
        with pytest.raises(RunFolderError, match=name):
            SimulationResult.load(broken)
    # a folder written before digests (no "files" in run.json) still loads
    run = json.loads((a / "run.json").read_text())
    del run["files"]
    (a / "run.json").write_text(json.dumps(run))
    SimulationResult.load(a)


def test_compare_with_a_bad_scenario_leaves_no_folder(tmp_path, capfd):
    """`vicontrol compare good.yaml missing.yaml --out X`: exit 2 and no X left behind (the
    scenarios are checked before the output folder is made)."""
    out = tmp_path / "cmp"
    code, _, err = cli_in_process(capfd, "compare", _scenario(tmp_path / "in"),
                                  tmp_path / "missing.yaml", "--out", out)
    assert code == 2 and "missing.yaml" in one_line_error(err)
    assert not out.exists()


def test_a_run_folder_keeps_its_urdf_and_replays_after_the_original_is_gone(tmp_path, capfd):
    """The URDF of a run is copied into inputs/ (digested with the rest); `vicontrol view`
    uses that copy when the file the scenario names is no longer there (a folder moved to
    another machine); a missing folder is said to be missing."""
    from vicontrol.robot.paper import TWO_LINK_URDF
    from vicontrol.viz.replay import load_run_view

    arm = tmp_path / "arm"
    arm.mkdir()
    urdf = arm / "my_arm.urdf"
    urdf.write_text(TWO_LINK_URDF.read_text(encoding="utf-8"), encoding="utf-8")
    sc = _scenario(tmp_path / "in", duration=0.05, robot={"urdf": str(urdf)})
    out = tmp_path / "run"
    code, _, err = cli_in_process(capfd, "run", sc, "--out", out, "--no-plots")
    assert code == 0, err
    assert (out / "inputs" / "my_arm.urdf").read_text(encoding="utf-8") == urdf.read_text(
        encoding="utf-8")
    run = json.loads((out / "run.json").read_text())
    assert "inputs/my_arm.urdf" in run["files"]
    shutil.rmtree(arm)
    result, robot, surface, _ = load_run_view(out)
    assert robot.nv == 2 and surface is not None and len(result.t) == 51
    code, _, err = cli_in_process(capfd, "view", tmp_path / "nothere", "--html",
                                  tmp_path / "v.html")
    assert code == 2 and "does not exist" in one_line_error(err)
