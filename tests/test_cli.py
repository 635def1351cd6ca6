"""The command line: exit codes, one-line errors, run folders, compare tables."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vicontrol.cli import main
from vicontrol.simulation.result import RENAMED, signals_markdown

from .helpers import LOCALHOST, PAPER, refused_port, shortened


def run_cli(*args):
    """Run the CLI in a subprocess (no shared state), return (code, stdout, stderr)."""
    p = subprocess.run([sys.executable, "-m", "vicontrol.cli", *map(str, args)],
                       capture_output=True, text=True, timeout=600)
    return p.returncode, p.stdout, p.stderr


def test_help_on_every_command():
    for cmd in ([], ["run"], ["compare"], ["validate"], ["view"], ["config-docs"],
                ["signals-docs"]):
        with pytest.raises(SystemExit) as e:
            main([*cmd, "--help"])
        assert e.value.code == 0


def test_run_writes_folder_and_metrics(tmp_path, capsys):
    # the tuned Example 2 (within the 200 N m actuator), 0.5 s: free space, then the first
    # contact (at 0.375 s), so every metric has a value
    sc = shortened(tmp_path, PAPER / "tuned" / "example2_fbavic.yaml", 0.5)
    out = tmp_path / "run"
    assert main(["run", str(sc), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "completed" in text and str(out) in text and "| run |" in text
    m = json.loads((out / "metrics.json").read_text())
    # under the table, the line that says what its columns cover (README)
    from vicontrol.tables import metrics_table_notes

    note = metrics_table_notes({"run": m})
    assert note.startswith("Overshoot, settling") and note in text
    for key in ("force_desired_n", "force_overshoot_pct", "force_settling_time_s",
                "force_steady_state_error_n", "force_steady_state_error_pct",
                "force_rms_error_n", "position_rms_error_m"):
        assert key in m
    assert set(m["position_rms_error_m"]) == {"x", "y"}
    for f in ("scenario.yaml", "signals.npz", "signals.csv", "run.json",
              "figures/force.png", "figures/position_x.png", "inputs/example2_fbavic.yaml"):
        assert (out / f).exists(), f
    # an existing folder is refused without --overwrite
    assert main(["run", str(sc), "--out", str(out), "--no-plots"]) == 2
    assert "--overwrite" in capsys.readouterr().err
    assert main(["run", str(sc), "--out", str(out), "--no-plots", "--overwrite"]) == 0


@pytest.mark.parametrize("override, words", [
    ({"generator": {"alpah": 0.001}}, ["generator.alpah", "did you mean 'alpha'"]),
    ({"desired": {"force": [50]}}, ["desired.force", "expected a number"]),
    ({"generator": {"alpha": 0.002}}, ["generator.alpha", "Routh bound"]),
    ({"robot": {"urdf": "nowhere/arm.urdf"}}, ["robot", "not found", "arm.urdf"]),
    ({"robot": {"task_frame": "tool0"}}, ["robot", "'tool0'", "ee"]),
])
def test_bad_input_exit_2_one_line(tmp_path, override, words):
    sc = shortened(tmp_path, PAPER / "example2_fbavic.yaml", 1.0, **override)
    for cmd in ("validate", "run"):
        code, out, err = run_cli(cmd, sc, "--out", tmp_path / "x") if cmd == "run" else \
            run_cli(cmd, sc)
        assert code == 2, (cmd, out, err)
        assert "Traceback" not in err
        lines = [ln for ln in err.strip().splitlines() if ln]
        assert len(lines) == 1 and lines[0].startswith("error: "), err
        assert str(sc) in lines[0]
        for w in words:
            assert w in lines[0], lines[0]


def test_validate_ok(tmp_path, capsys):
    assert main(["validate", str(PAPER / "example2_fbavic.yaml"),
                 str(PAPER / "example1_avitg.yaml")]) == 0
    out = capsys.readouterr().out
    assert out.count("ok: ") == 2


def test_validate_checks_every_file(tmp_path, capsys):
    """A bad file among several is said on its own line; the others are still checked."""
    bad = tmp_path / "bad.yaml"
    bad.write_text(f"extends: {PAPER / 'example2_fbavic.yaml'}\ngenerator: {{alpha: -1}}\n")
    assert main(["validate", str(PAPER / "example1_avitg.yaml"), str(bad),
                 str(PAPER / "example2_fbic.yaml")]) == 2
    captured = capsys.readouterr()
    assert captured.out.count("ok: ") == 2 and "example2_fbic.yaml" in captured.out
    errors = [ln for ln in captured.err.splitlines() if ln.startswith("error: ")]
    assert len(errors) == 1 and str(bad) in errors[0] and "generator.alpha" in errors[0]


def test_realtime_without_a_viewer_is_refused(tmp_path, capsys):
    assert main(["run", str(PAPER / "example2_fbavic.yaml"), "--realtime",
                 "--out", str(tmp_path / "r")]) == 2
    assert "--realtime paces the live view: give --viz too" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_compare_writes_one_table_with_both(tmp_path, capsys):
    a = shortened(tmp_path, PAPER / "example2_fbavic.yaml", 0.5)
    b = shortened(tmp_path, PAPER / "example2_fbic.yaml", 0.5)
    out = tmp_path / "cmp"
    # exit 3: in 0.5 s both runs clip the first-contact torque for more than 1 % of the time
    assert main(["compare", str(a), str(b), "--out", str(out)]) == 3
    md = (out / "metrics.md").read_text()
    csv = (out / "metrics.csv").read_text().strip().splitlines()
    assert "Example 2: FBAVIC" in md and "Example 2: FBIC" in md
    # under the table, what its columns cover: Example 2 presses along x
    assert md.rstrip().splitlines()[-1].startswith("Overshoot, settling and ss error: the "
                                                   "first contact phase")
    assert "except on the force axis (e_x): free space only" in md
    assert len(csv) == 3 and csv[0].startswith("run,status")
    assert (out / "figures" / "compare_force.png").exists()
    assert (out / a.stem / "metrics.json").exists() and (out / b.stem / "metrics.json").exists()


def test_config_docs_command(tmp_path):
    out = tmp_path / "config.md"
    assert main(["config-docs", "-o", str(out)]) == 0
    assert "`generator.alpha`" in out.read_text()


def test_signals_docs_command(tmp_path):
    out = tmp_path / "signals.md"
    assert main(["signals-docs", "-o", str(out)]) == 0
    assert out.read_text(encoding="utf-8") == signals_markdown()


@pytest.mark.parametrize("names", ["current", "before_rename"])
def test_view_writes_offline_html(tmp_path, names):
    sc = shortened(tmp_path, PAPER / "tuned" / "example2_fbavic.yaml", 0.5)
    run = tmp_path / "run"
    assert main(["run", str(sc), "--out", str(run), "--no-plots"]) == 0
    if names == "before_rename":  # a folder written when the signals had their old names
        with np.load(run / "signals.npz") as z:
            signals = {k: z[k] for k in z.files}
        old = {new: old for old, new in RENAMED.items()}
        np.savez(run / "signals.npz", **{old.get(k, k): v for k, v in signals.items()})
        record = json.loads((run / "run.json").read_text())  # then without content digests
        del record["files"]
        (run / "run.json").write_text(json.dumps(record))
    html = tmp_path / "replay.html"
    code, out, err = run_cli("view", run, "--html", html)
    assert code == 0, err
    text = html.read_text()
    assert text.lstrip().lower().startswith("<!doctype html") or "<html" in text[:500].lower()
    assert "animation" in text.lower()


def test_view_bad_folder_exit_2(tmp_path):
    code, out, err = run_cli("view", tmp_path)
    assert code == 2 and "not a run folder" in err and "Traceback" not in err


def test_run_with_dead_viewer_still_completes(tmp_path):
    sc = shortened(tmp_path, PAPER / "example2_fbavic.yaml", 0.3)
    with refused_port() as port:
        code, out, err = run_cli("run", sc, "--out", tmp_path / "r", "--no-plots", "--viz",
                                 "--zmq-url", f"tcp://{LOCALHOST}:{port}", "--viz-timeout", "0.5")
    assert code == 0, err
    assert "no viewer" in err and "completed" in out


@pytest.mark.slow
def test_default_run_is_the_papers_example2_with_figures(tmp_path, monkeypatch, capsys):
    """`vicontrol run` with no scenario runs configs/paper/example2_fbavic.yaml (20 s)."""
    monkeypatch.chdir(tmp_path)
    # exit 3: the run reaches its end, but the printed step F_d = 50 N saturates the 200 N m
    # actuator at contact entry; tests/test_actuator_verdict.py lists it among the known
    # degraded scenarios
    assert main(["run"]) == 3
    err = capsys.readouterr().err
    # the verdict once, as a warning naming the joint; no "stop:" for a run that did not stop
    assert err.count("torque saturated") == 1 and "stop: " not in err
    assert "warning: degraded: torque saturated" in err and "joint 0 (joint1" in err
    runs = list((tmp_path / "runs").iterdir())
    assert len(runs) == 1 and runs[0].name.startswith("example2_fbavic-")
    m = json.loads((runs[0] / "metrics.json").read_text())
    assert m["status"] == "completed_degraded" and m["force_desired_n"] == 50.0
    assert m["saturated_time_pct"] > 2.5 and m["velocity_limit_breaches"] == 0
    assert m["duration_s"] == pytest.approx(20.0)
    for fig in ("force", "position_x", "position_y", "impedance", "fls", "torque"):
        assert (runs[0] / "figures" / f"{fig}.png").stat().st_size > 10_000


def test_library_names_no_command_line_flag(tmp_path):
    """check_out_dir speaks of the library's options; the CLI rewords them (see above)."""
    from vicontrol.runner import OutputFolderError, check_out_dir

    (tmp_path / "keep.txt").write_text("mine")
    with pytest.raises(OutputFolderError) as e:
        check_out_dir(tmp_path)
    msg = str(e.value)
    assert str(tmp_path) in msg and "exists and is not empty" in msg
    assert "choose another folder or pass overwrite=True" in msg and "--" not in msg
    with pytest.raises(OutputFolderError, match="is a file, not a folder: choose another "
                       "folder$"):
        check_out_dir(tmp_path / "keep.txt")


def test_one_build_per_run(tmp_path, monkeypatch):
    """`vicontrol run --viz` builds its scenario once; the viewer gets that build."""
    import vicontrol.cli as cli
    from vicontrol.config.scenario import Scenario

    builds, seen = [], []
    orig = Scenario.build

    def counting_build(self):
        builds.append(self.name)
        return orig(self)

    def open_viewer(args, sc, sim):
        seen.append(sim)
        return None  # no viewer: the run goes on

    monkeypatch.setattr(Scenario, "build", counting_build)
    monkeypatch.setattr(cli, "_open_viewer", open_viewer)
    sc = shortened(tmp_path, PAPER / "example2_fbavic.yaml", 0.2)
    assert main(["run", str(sc), "--out", str(tmp_path / "r"), "--no-plots", "--viz"]) == 0
    assert len(builds) == 1 and len(seen) == 1


def test_reproduce_help_runs_nothing(tmp_path):
    p = subprocess.run([sys.executable, "-m", "vicontrol.reproduce", "--help"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "--out DIR" in p.stdout and p.stderr == ""
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("exc, what", [(RuntimeError("boom"), "internal error"),
                                       (OSError(28, "No space left on device"),
                                        "cannot write or read a file")])
def test_internal_failure_is_one_line_exit_4_and_debug_shows_it(monkeypatch, capsys, exc, what):
    import vicontrol.cli as cli

    def fail(args):
        raise exc

    monkeypatch.setattr(cli, "cmd_validate", fail)
    assert main(["validate", str(PAPER / "example2_fbavic.yaml")]) == cli.EXIT_FAILURE == 4
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {what}: ") and "--debug" in err[0]
    with pytest.raises(type(exc)):
        main(["--debug", "validate", str(PAPER / "example2_fbavic.yaml")])


def test_ctrl_c_while_the_command_line_loads_is_exit_130(monkeypatch, capsys):
    """The `vicontrol` script enters through vicontrol._entry, which imports the command line
    (numpy, then Pinocchio and matplotlib as a command needs them) inside the Ctrl-C handling."""
    import re
    import types

    import vicontrol._entry as entry

    text = (Path(__file__).resolve().parents[1] / "pyproject.toml").read_text(encoding="utf-8")
    assert re.search(r'^vicontrol = "vicontrol\._entry:main"$', text, re.M)

    class Loading(types.ModuleType):
        def __getattr__(self, name):
            raise KeyboardInterrupt

    monkeypatch.setitem(sys.modules, "vicontrol.cli", Loading("vicontrol.cli"))
    assert entry.main() == 130
    assert capsys.readouterr().err.strip() == "interrupted"


def test_python_dash_m_runs_the_command():
    """``python -m vicontrol`` is the ``vicontrol`` command (for a scripts folder off PATH)."""
    import vicontrol

    done = subprocess.run([sys.executable, "-m", "vicontrol", "--version"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert vicontrol.__version__ in done.stdout
