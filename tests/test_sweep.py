"""Sweeps: grids and Monte Carlo on the local pool and Dask, resuming, errors before any run."""

import json
import shutil
import subprocess
import sys

import numpy as np
import pytest
import yaml

import vicontrol as vc
from vicontrol.cli import main
from vicontrol.exceptions import ConfigError, VicontrolError
from vicontrol.runner import OutputFolderError
from vicontrol.sweep import DONE, SweepFolderError, draw_monte_carlo, parse_grid, run_sweep

from .helpers import PAPER, cli_in_process

GRID = ["generator.alpha=0.0005,0.0009", "controller.k_s=300,500"]
MC = {
    "environment.model.a1": {"dist": "uniform", "low": 6, "high": 10},
    "environment.surface.point": {"dist": "normal", "mean": [1.0, 0.0, 0.0],
                                  "std": [0.003, 0.0, 0.0]},
    "nominal.random.seed": {"dist": "integers", "low": 0, "high": 1000000},
}


@pytest.fixture(scope="module")
def scenario(tmp_path_factory):
    """Example 2 (tuned: within the 200 N m actuator) for 0.5 s, without per-run figures, with a
    Monte Carlo section."""
    path = tmp_path_factory.mktemp("sweep") / "short.yaml"
    doc = {"extends": str(PAPER / "tuned" / "example2_fbavic.yaml"),
           "simulation": {"duration": 0.5},
           "outputs": {"plots": False, "csv": False}, "sweep": {"monte_carlo": MC}}
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def local_grid(scenario, tmp_path_factory):
    """The 2x2 grid on the local process pool (2 workers)."""
    out = tmp_path_factory.mktemp("sweep") / "local"
    return run_sweep(scenario, grid=GRID, out_dir=out, workers=2, plots=False, progress=False)


def test_grid_local_pool_and_dask_give_identical_metrics(local_grid, scenario, tmp_path):
    import distributed
    r = local_grid
    assert r.kind == "grid" and r.ok and r.ran == [0, 1, 2, 3]
    assert [s.overrides for s in r.samples] == [
        {"generator.alpha": a, "controller.k_s": k} for a in (0.0005, 0.0009) for k in (300, 500)]
    assert r.metrics[0] != r.metrics[1]  # k_s changed the run
    cfg = yaml.safe_load((r.samples[1].folder / "scenario.yaml").read_text())
    assert cfg["controller"]["k_s"] == 500.0 and cfg["generator"]["alpha"] == 0.0005
    assert json.loads((r.samples[1].folder / "overrides.json").read_text())["overrides"] == \
        r.samples[1].overrides
    with distributed.LocalCluster(processes=False, n_workers=1, threads_per_worker=1,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        d = run_sweep(scenario, grid=GRID, out_dir=tmp_path / "dask", engine="dask",
                      scheduler=client, plots=False, progress=False)
    assert d.ok and [s.name for s in d.samples] == [s.name for s in r.samples]
    for a, b in zip(r.samples, d.samples, strict=True):
        assert a.metrics == b.metrics, a.name
    assert d.summary["stats"] == r.summary["stats"]
    # summary table: one row per sample, then mean, std and worst
    rows = (r.out_dir / "summary.csv").read_text().strip().splitlines()
    assert len(rows) == 1 + 4 + 3 and rows[-1].startswith("worst,")
    assert "RMS e_y [mm]" in rows[0] and "controller.k_s" in rows[0]
    st = r.summary["stats"]["force_rms_error_n"]
    vals = [m["force_rms_error_n"] for m in r.metrics]
    assert st["worst"] == max(vals) and st["mean"] == pytest.approx(sum(vals) / 4)
    assert "| overshoot [%] |" in (r.out_dir / "summary.md").read_text()


def test_rerun_only_runs_the_missing_samples(local_grid, scenario, tmp_path):
    out = tmp_path / "resume"
    shutil.copytree(local_grid.out_dir, out)
    names = [s.name for s in local_grid.samples]
    (out / "samples" / names[2] / DONE).unlink()  # interrupted before its marker
    shutil.rmtree(out / "samples" / names[3])  # never started
    mtimes = {n: (out / "samples" / n / "metrics.json").stat().st_mtime_ns for n in names[:2]}
    r = run_sweep(scenario, grid=GRID, out_dir=out, workers=1, plots=False, progress=False)
    assert r.ran == [2, 3] and r.skipped == [0, 1] and r.ok
    for n in names[:2]:
        assert (out / "samples" / n / "metrics.json").stat().st_mtime_ns == mtimes[n]
    assert r.metrics == local_grid.metrics
    # all done: nothing runs
    again = run_sweep(scenario, grid=GRID, out_dir=out, workers=1, plots=False, progress=False)
    assert again.ran == [] and again.skipped == [0, 1, 2, 3]
    # a finished folder of another scenario is never mixed in
    done = out / "samples" / names[0] / DONE
    done.write_text(json.dumps({"fingerprint": "other", "status": "completed"}))
    with pytest.raises(VicontrolError, match="another scenario"):
        run_sweep(scenario, grid=GRID, out_dir=out, workers=1, plots=False, progress=False)


def _snapshot(folder):
    """Every path under ``folder`` with its bytes and modification time."""
    return {p.relative_to(folder): (p.read_bytes() if p.is_file() else None, p.stat().st_mtime_ns)
            for p in sorted(folder.rglob("*"))}


@pytest.mark.parametrize("kw, why", [
    ({"grid": ["generator.alpha=0.0005"]},
     "its grid is generator.alpha=0.0005,0.0009; controller.k_s=300,500, not "
     "generator.alpha=0.0005"),
    ({"grid": ["generator.alpha=0.0005,0.0009", "controller.k_s=300"]}, "its grid is"),
    ({"grid": [GRID[1], GRID[0]]}, "its grid is"),  # the same values, another order
    ({"monte_carlo": 2}, "it holds a grid sweep, not a Monte Carlo one"),
    ({"grid": GRID, "other": "moved"}, "it is a sweep of "),
    ({"grid": GRID, "other": "edited"}, "the scenario files changed since it ran: sample 0000-"),
])
def test_a_different_plan_is_refused_and_leaves_the_folder_as_it_was(local_grid, scenario,
                                                                     tmp_path, kw, why):
    out = tmp_path / "grid"
    shutil.copytree(local_grid.out_dir, out)
    other = kw.pop("other", None)
    if other:  # the same grid of another scenario file, or of this one edited since
        doc = yaml.safe_load(scenario.read_text())
        doc["simulation"]["duration"] = 0.4
        old, scenario = scenario, tmp_path / "short.yaml"
        scenario.write_text(yaml.safe_dump(doc), encoding="utf-8")
        why += str(old) if other == "moved" else ""
        if other == "edited":
            plan = json.loads((out / "sweep.json").read_text())
            (out / "sweep.json").write_text(json.dumps({**plan, "scenario": str(scenario)}))
    before = _snapshot(out)
    with pytest.raises(SweepFolderError) as e:
        run_sweep(scenario, out_dir=out, workers=1, progress=False, **kw)
    assert isinstance(e.value, OutputFolderError) and e.value.folder == out
    assert str(e.value).startswith(f"outputs: sweep folder {out} holds a different sweep (")
    assert why in str(e.value) and str(e.value).endswith("choose another folder or pass "
                                                         "overwrite=True")
    assert "\n" not in str(e.value)
    assert _snapshot(out) == before
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []  # no lock


def test_cli_refuses_a_different_plan_in_one_line_exit_2(local_grid, scenario, tmp_path, capfd):
    out = tmp_path / "grid"
    shutil.copytree(local_grid.out_dir, out)
    before = _snapshot(out)
    code, _, err = cli_in_process(capfd, "sweep", scenario, "--grid", "generator.alpha=0.002",
                                  "--out", out, "--workers", "1", "--no-plots")
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1, err
    assert lines[0].startswith(f"error: outputs: sweep folder {out} holds a different sweep (")
    assert "not generator.alpha=0.002" in lines[0]
    assert lines[0].endswith("choose another --out or pass --overwrite")
    assert _snapshot(out) == before
    # --overwrite replaces the old sweep with the new plan's samples, nothing else left
    code, _, err = cli_in_process(capfd, "sweep", scenario, "--grid", "generator.alpha=0.002",
                                  "--out", out, "--workers", "1", "--no-plots", "--overwrite")
    assert code == 0, err
    assert sorted(p.name for p in (out / "samples").iterdir()) == ["0000-alpha=0.002"]


def test_a_moved_scenario_with_the_same_documents_resumes(local_grid, scenario, tmp_path):
    out = tmp_path / "grid"
    shutil.copytree(local_grid.out_dir, out)
    moved = tmp_path / scenario.name
    shutil.copy(scenario, moved)
    r = run_sweep(moved, grid=GRID, out_dir=out, workers=1, plots=False, progress=False)
    assert r.ran == [] and r.skipped == [0, 1, 2, 3]
    assert json.loads((out / "sweep.json").read_text())["scenario"] == str(moved)


def test_a_folder_already_mixing_two_plans_is_refused(local_grid, scenario, tmp_path):
    """A samples/ folder holding a sample of no plan (as the sweep wrote before plans were
    compared) is not resumed into: its summary would leave that sample out."""
    out = tmp_path / "mixed"
    shutil.copytree(local_grid.out_dir, out)
    stray = out / "samples" / local_grid.samples[0].name
    shutil.copytree(stray, stray.with_name("0000-alpha=0.002"))
    with pytest.raises(SweepFolderError, match=r"samples/0000-alpha=0.002 is not one of this "
                                               "sweep's samples"):
        run_sweep(scenario, grid=GRID, out_dir=out, workers=1, progress=False)
    (out / "sweep.json").write_text("{")  # a plan that cannot be read is not a plan to resume
    with pytest.raises(SweepFolderError, match="its sweep.json cannot be read"):
        run_sweep(scenario, grid=GRID, out_dir=out, workers=1, progress=False)


def test_overwrite_replaces_the_old_sweep_whole(local_grid, scenario, tmp_path):
    out = tmp_path / "grid"
    shutil.copytree(local_grid.out_dir, out)
    r = run_sweep(scenario, grid=["controller.k_s=400"], out_dir=out, workers=1, plots=False,
                  progress=False, overwrite=True)
    assert r.ok and r.ran == [0]
    assert [p.name for p in (out / "samples").iterdir()] == ["0000-k_s=400"]
    plan = json.loads((out / "sweep.json").read_text())
    assert plan["grid"] == {"controller.k_s": [400]} and len(plan["samples"]) == 1
    # overwrite runs every sample again, also of the same plan; a bad plan leaves it as it was
    before = _snapshot(out / "samples")
    with pytest.raises(ConfigError):
        run_sweep(scenario, grid=["generator.alpah=1"], out_dir=out, progress=False,
                  overwrite=True)
    assert _snapshot(out / "samples") == before
    again = run_sweep(scenario, grid=["controller.k_s=400"], out_dir=out, workers=1,
                      plots=False, progress=False, overwrite=True)
    assert again.ran == [0] and again.skipped == []
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []


def test_monte_carlo_draws_depend_on_seed_and_index_only(scenario, tmp_path):
    a = draw_monte_carlo(MC, 5, seed=7)
    assert a == draw_monte_carlo(MC, 5, seed=7)
    assert draw_monte_carlo(MC, 3, seed=7) == a[:3]  # not on the number of samples
    b = draw_monte_carlo(MC, 5, seed=8)
    assert all(x != y for x, y in zip(a, b, strict=True))
    for d in a:
        assert 6 <= d["environment.model.a1"] < 10
        p = d["environment.surface.point"]
        assert p[1:] == [0.0, 0.0] and abs(p[0] - 1.0) < 0.02 and p[0] != 1.0
        assert isinstance(d["nominal.random.seed"], int)
    # adding a distribution leaves the other keys' draws alone
    more = draw_monte_carlo({**MC, "desired.force": {"dist": "choice", "values": [40, 50]}},
                            5, seed=7)
    assert [{k: v for k, v in d.items() if k != "desired.force"} for d in more] == a
    with pytest.raises(ConfigError, match="sweep.monte_carlo.x.high"):
        draw_monte_carlo({"x": {"dist": "uniform", "low": 2, "high": 1}}, 1)

    # a single run ignores the sweep section; a sweep draws from it
    assert vc.load_scenario(scenario).build() is not None
    r = run_sweep(scenario, monte_carlo=2, seed=7, out_dir=tmp_path / "mc", workers=1,
                  progress=False)
    assert r.kind == "monte_carlo" and r.ok
    assert [s.overrides for s in r.samples] == a[:2]
    cfg = yaml.safe_load((r.samples[1].folder / "scenario.yaml").read_text())
    assert cfg["environment"]["model"]["a1"] == a[1]["environment.model.a1"]
    assert cfg["nominal"]["random"]["seed"] == a[1]["nominal.random.seed"]
    figs = {p.name for p in (r.out_dir / "figures").glob("*.png")}
    assert {"force_rms_error_n.png", "torque_peak_nm.png", "position_rms_error_m_y.png"} <= figs
    assert not (r.samples[0].folder / "figures").exists()  # outputs.plots: false

    # more samples extend the sweep (the first ones are the same); fewer, or another seed, are
    # another plan
    more = run_sweep(scenario, monte_carlo=3, seed=7, out_dir=tmp_path / "mc", workers=1,
                     plots=False, progress=False)
    assert more.ran == [2] and more.skipped == [0, 1]
    for kw, why in (({"monte_carlo": 2, "seed": 7}, "it has 3 samples, not 2"),
                    ({"monte_carlo": 3, "seed": 8}, "its seed is 7, not 8")):
        with pytest.raises(SweepFolderError, match=why):
            run_sweep(scenario, out_dir=tmp_path / "mc", workers=1, progress=False, **kw)


@pytest.mark.parametrize("grid, key", [
    (["controller.k_s=300,500", "generator.alpah=0.001"], "generator.alpah"),
    (["desired.force=50,-5"], "desired.force"),          # the second sample is bad
    (["generator.alpha=0.005,0.06"], "generator.alpha"),  # Routh bound 0.0566, found by building
])
def test_bad_grid_is_refused_before_anything_runs(scenario, tmp_path, grid, key):
    out = tmp_path / "bad"
    with pytest.raises(ConfigError) as e:
        run_sweep(scenario, grid=grid, out_dir=out, workers=2, progress=False)
    assert e.value.key_path == key and key in str(e.value)
    assert not out.exists()


def test_cli_sweep(scenario, tmp_path, capsys):
    p = subprocess.run([sys.executable, "-m", "vicontrol.cli", "sweep", str(scenario), "--grid",
                        "generator.alpah=0.001,0.0009", "--out", str(tmp_path / "x")],
                       capture_output=True, text=True, timeout=300)
    lines = [ln for ln in p.stderr.strip().splitlines() if ln]
    assert p.returncode == 2, p.stderr
    assert len(lines) == 1 and lines[0].startswith("error: ") and "generator.alpah" in lines[0]
    assert "did you mean 'alpha'" in lines[0]
    out = tmp_path / "ok"
    assert main(["sweep", str(scenario), "--grid", "desired.force=40,50", "--out", str(out),
                 "--workers", "1", "--no-plots"]) == 0
    text = capsys.readouterr().out
    assert "2 of 2 samples reached their end (" in text and "| RMS force error [N] |" in text
    assert sorted(p.name for p in (out / "samples").iterdir()) == ["0000-force=40",
                                                                   "0001-force=50"]


def test_missing_dask_names_the_extra(scenario, tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed fails
    with pytest.raises(VicontrolError, match=r'pip install "vicontrol\[dask\]"'):
        run_sweep(scenario, grid=GRID, out_dir=tmp_path / "d", engine="dask", progress=False)
    assert main(["sweep", str(scenario), "--grid", "desired.force=40", "--engine", "dask",
                 "--out", str(tmp_path / "d")]) == 2
    assert 'pip install "vicontrol[dask]"' in capsys.readouterr().err
    assert not (tmp_path / "d").exists()


def test_parse_grid_values_are_yaml():
    g = parse_grid(["environment.surface.point=[1, 0, 0],[1.01,0,0]", "generator.alpha=0.02,1",
                    "generator.type=avitg,pbavitg"])
    assert g == {"environment.surface.point": [[1, 0, 0], [1.01, 0, 0]],
                 "generator.alpha": [0.02, 1], "generator.type": ["avitg", "pbavitg"]}
    for bad in (["generator.alpha"], ["a.b=1", "a.b=2"], ["a..b=1"], ["a.b=1,,2"]):
        with pytest.raises(ConfigError):
            parse_grid(bad)


def test_resume_reruns_a_sample_whose_files_do_not_match_its_record(scenario, tmp_path):
    """A finished sample whose metrics.json was replaced (its digest in run.json differs) is
    not taken as done by a resumed sweep: it runs again; the intact one is skipped."""
    out = tmp_path / "resume"
    grid = ["desired.force=40,50"]
    first = run_sweep(scenario, grid=grid, out_dir=out, workers=1, plots=False)
    assert sorted(first.ran) == [0, 1]
    tampered = first.samples[1].folder / "metrics.json"
    tampered.write_text(tampered.read_text().replace('"status"', '"status" ', 1))
    again = run_sweep(scenario, grid=grid, out_dir=out, workers=1, plots=False)
    assert again.ran == [1] and again.skipped == [0]


def test_sample_figures_off_by_default_on_when_asked(tmp_path):
    """A sample's figures and replay cost about its simulation: a sweep writes them only with
    sample_figures=True (--sample-figures); the summary figures are written either way."""
    path = tmp_path / "plotted.yaml"
    doc = {"extends": str(PAPER / "tuned" / "example2_fbavic.yaml"),
           "simulation": {"duration": 0.05}, "outputs": {"csv": False}}
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    lean = run_sweep(path, grid=["controller.k_s=300"], out_dir=tmp_path / "lean", workers=1,
                     progress=False)
    folder = lean.samples[0].folder
    assert lean.ok and (folder / "signals.npz").is_file() and (folder / "index.html").is_file()
    assert not (folder / "figures").exists() and not (folder / "replay.html").exists()
    assert any((lean.out_dir / "figures").glob("*.png"))  # the sweep's own figures
    full = run_sweep(path, grid=["controller.k_s=300"], out_dir=tmp_path / "full", workers=1,
                     progress=False, sample_figures=True)
    assert {p.name for p in (full.samples[0].folder / "figures").glob("*.png")} >= {
        "force.png", "torque.png"}
    # the scenario's outputs.plots: false still turns them off (and its csv: false the CSV,
    # with sample_csv asked)
    doc["outputs"] = {"plots": False, "csv": False}
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    off = run_sweep(path, grid=["controller.k_s=300"], out_dir=tmp_path / "off", workers=1,
                    progress=False, sample_figures=True, sample_csv=True)
    folder = off.samples[0].folder
    assert off.ok and (folder / "signals.npz").is_file()
    assert not (folder / "figures").exists() and not (folder / "replay.html").exists()
    assert not (folder / "signals.csv").exists()


def test_sample_csv_off_by_default_on_when_asked(tmp_path, capfd):
    """A sample's signals.csv costs more than its compiled simulation: a sweep writes only the
    npz (the same signals) unless sample_csv=True (--sample-csv); the npz then matches the CSV."""
    from vicontrol.simulation.result import SimulationResult

    path = tmp_path / "short.yaml"
    doc = {"extends": str(PAPER / "tuned" / "example2_fbavic.yaml"),
           "simulation": {"duration": 0.05}}
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    lean = run_sweep(path, grid=["controller.k_s=300"], out_dir=tmp_path / "lean", workers=1,
                     progress=False, plots=False)
    folder = lean.samples[0].folder
    assert lean.ok and (folder / "signals.npz").is_file()
    assert not (folder / "signals.csv").exists()
    code, out, err = cli_in_process(capfd, "sweep", path, "--grid", "controller.k_s=300",
                                    "--out", tmp_path / "full", "--workers", "1", "--no-plots",
                                    "--sample-csv")
    assert code == 0, err
    full = tmp_path / "full" / "samples" / lean.samples[0].name
    csv = np.loadtxt(full / "signals.csv", delimiter=",", skiprows=1)
    record = SimulationResult.load(full)
    np.testing.assert_allclose(csv[:, 0], record.t, atol=1e-9)
    assert csv.shape[0] == len(record.t)
    # resumed with --sample-csv: the finished sample is kept as it was, and the sweep says so
    code, out, err = cli_in_process(capfd, "sweep", path, "--grid", "controller.k_s=300",
                                    "--out", tmp_path / "lean", "--workers", "1",
                                    "--no-plots", "--sample-csv")
    assert code == 0, err
    assert "1 finished sample(s) keep the outputs they were written with" in err
    assert not (folder / "signals.csv").exists()
