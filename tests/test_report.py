"""The report pages (``index.html``) of a run folder and of a compare folder, opened from disk in
the real headless Chromium with the network blocked: every image loads, the embedded 3D replay
renders, the links resolve, no console error."""

from __future__ import annotations

import html
import json
import re
from pathlib import Path

import numpy as np
import pytest

from vicontrol.config.scenario import load_scenario  # noqa: E402
from vicontrol.report import REPLAY_FILE, REPORT_FILE, write_collection_report  # noqa: E402
from vicontrol.runner import simulate, write_run  # noqa: E402

from . import test_viz  # noqa: E402
from .helpers import shortened  # noqa: E402

Page = test_viz.Page
browser = test_viz.browser  # the headless Chromium fixture of the viewer tests

PAPER = Path(__file__).resolve().parent.parent / "configs" / "paper"


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("report")
    sc = load_scenario(shortened(tmp, PAPER / "example2_fbavic.yaml", 0.6))
    result = simulate(sc)
    assert result.ok
    return write_run(result, sc, tmp / "runs" / "fbavic"), sc


def _images(pg: Page) -> list[dict]:
    pg.page.wait_for_function("() => [...document.images].every(i => i.complete)")
    return pg.page.evaluate("() => [...document.images].map(i => ({src: i.getAttribute('src'),"
                            " w: i.naturalWidth}))")


def test_run_folder_has_its_page(run_folder, capsys):
    folder, sc = run_folder
    page = (folder / REPORT_FILE).read_text(encoding="utf-8")
    record = json.loads((folder / "run.json").read_text(encoding="utf-8"))
    assert record["status"] in page and "Example 2: FBAVIC" in page
    assert "force_overshoot_pct" not in page  # the table shows the labels, not the keys
    # under the table, the line that says what its columns cover (README)
    from vicontrol.tables import metrics_table_notes

    metrics = json.loads((folder / "metrics.json").read_text(encoding="utf-8"))
    note = metrics_table_notes({"run": metrics})  # the names matter only for a stopped run
    assert "first contact phase" in note and html.escape(note) in page
    for png in (folder / "figures").glob("*.png"):
        assert f'src="figures/{png.name}"' in page
    assert "scenario.yaml" in page and "controller:" in page  # the scenario as run
    assert f'<iframe src="{REPLAY_FILE}"' in page and (folder / REPLAY_FILE).is_file()
    # offline: no link or source on another host
    assert "http://" not in page and "https://" not in page
    assert not list(folder.parent.glob(".*"))  # nothing left of the atomic write


def test_run_page_without_plots_has_no_replay(run_folder, tmp_path):
    _, sc = run_folder
    result = simulate(sc)
    folder = write_run(result, sc, tmp_path / "bare", plots=False)
    page = (folder / REPORT_FILE).read_text(encoding="utf-8")
    assert not (folder / REPLAY_FILE).exists() and "No replay" in page
    assert "No figures" in page


def test_a_replay_written_into_the_run_folder_is_embedded_in_its_page(run_folder, tmp_path,
                                                                     capsys):
    """The page's advice for a missing replay works: `vicontrol view RUN --html
    RUN/replay.html` writes the replay and the page again, now embedding it; a replay written
    elsewhere leaves the page as it was."""
    from vicontrol.cli import main

    _, sc = run_folder
    folder = write_run(simulate(sc), sc, tmp_path / "later", plots=False, replay=False)
    assert "No replay" in (folder / REPORT_FILE).read_text(encoding="utf-8")
    assert main(["view", str(folder), "--html", str(tmp_path / "elsewhere.html")]) == 0
    assert "No replay" in (folder / REPORT_FILE).read_text(encoding="utf-8")
    assert main(["view", str(folder), "--html", str(folder / REPLAY_FILE)]) == 0
    page = (folder / REPORT_FILE).read_text(encoding="utf-8")
    assert f'<iframe src="{REPLAY_FILE}"' in page and "No replay" not in page
    assert f"wrote {folder / REPORT_FILE} (its 3D replay embedded)" in capsys.readouterr().out


def test_replay_options_of_write_run_and_write_run_report(run_folder, tmp_path):
    """``write_run(replay=False)`` keeps the figures and writes no replay; a later
    ``write_run_report(folder)`` (its default ``replay=True``) writes it and embeds it."""
    from vicontrol.report import write_run_report

    _, sc = run_folder
    folder = write_run(simulate(sc), sc, tmp_path / "no_replay", plots=True, replay=False)
    page = (folder / REPORT_FILE).read_text(encoding="utf-8")
    assert list((folder / "figures").glob("*.png"))
    assert not (folder / REPLAY_FILE).exists() and "No replay" in page
    write_run_report(folder)
    page = (folder / REPORT_FILE).read_text(encoding="utf-8")
    assert (folder / REPLAY_FILE).stat().st_size > 0 and f'<iframe src="{REPLAY_FILE}"' in page


def test_run_page_in_browser(browser, run_folder):
    folder, _ = run_folder
    pg = Page(browser, block_network=True)
    try:
        pg.page.goto((folder / REPORT_FILE).as_uri())
        images = _images(pg)
        assert len(images) == len(list((folder / "figures").glob("*.png"))) > 5
        assert all(i["w"] > 0 for i in images), images
        frame = pg.page.locator("iframe").element_handle().content_frame()
        frame.wait_for_function("() => window.viewer && viewer.renderer && "
                                "viewer.animator.actions.length > 0", timeout=20000)
        size = frame.evaluate("() => [viewer.renderer.domElement.width, "
                              "viewer.renderer.domElement.height]")
        assert size[0] > 100 and size[1] > 100
        pg.wait_frames()
        from io import BytesIO

        from PIL import Image

        shot = np.asarray(Image.open(BytesIO(pg.page.locator("iframe").screenshot()))
                          .convert("RGB")).astype(int)
        # the scene is drawn: far from one flat colour
        assert shot.reshape(-1, 3).std(axis=0).sum() > 10
        assert not pg.blocked, pg.blocked
        assert not pg.errors, pg.errors
    finally:
        pg.close()


def test_compare_page_links_its_runs(browser, run_folder):
    from vicontrol.plots import plot_compare
    from vicontrol.simulation.result import SimulationResult

    folder, _ = run_folder
    top = folder.parent
    plot_compare({"FBAVIC": SimulationResult.load(folder)}, top / "figures", dpi=40)
    out = write_collection_report(top, "Comparison", {"FBAVIC": (folder, "completed")})
    page = out.read_text(encoding="utf-8")
    assert f'href="fbavic/{REPORT_FILE}"' in page
    pg = Page(browser, block_network=True)
    try:
        pg.page.goto(out.as_uri())
        images = _images(pg)
        assert images and all(i["w"] > 0 for i in images), images
        pg.page.click("text=FBAVIC")
        pg.page.wait_for_load_state()
        assert pg.page.url == (folder / REPORT_FILE).as_uri()
        assert all(i["w"] > 0 for i in _images(pg))
        assert not pg.blocked and not pg.errors, (pg.blocked, pg.errors)
    finally:
        pg.close()


def test_progress_covers_writing_the_folder():
    import io

    from vicontrol.progress import RunProgress

    stream = io.StringIO()
    progress = RunProgress("e2", enabled=True, stream=stream)
    progress(0.5)
    progress(1.0)
    assert re.search(r"100\.0% +[0-9.]+ s\ne2 " + RunProgress.WRITING + r" \.\.\.$",
                     stream.getvalue())
    progress.written()
    assert re.search(r" \.\.\. done in [0-9.]+ s\n$", stream.getvalue())


def test_the_run_folders_replay_has_the_scenarios_viewer_options(tmp_path, monkeypatch):
    """``replay.html`` of a run folder is set up as ``vicontrol view`` sets it up (one
    :func:`~vicontrol.viz.replay.run_viewer`): the scenario's camera, force scale and F_d reach
    the viewer (the folder's replay once took none of them)."""
    import importlib

    from vicontrol.report import write_replay

    # the module (vicontrol.viz.replay, the attribute, is its function replay)
    replay_module = importlib.import_module("vicontrol.viz.replay")

    made = []

    class Recorded:
        def __init__(self, robot, surface, **options):
            made.append(options)

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            return False

        def animate(self, result):
            self.n_samples = result.n_samples

        def static_html(self):
            return "<html></html>"

    sc = load_scenario(shortened(tmp_path, PAPER / "example2_fbavic.yaml", 0.05,
                                 viz={"force_scale": 0.02,
                                      "camera": {"position": [0.5, -3.0, 1.0]}}))
    folder = write_run(simulate(sc), sc, tmp_path / "run", plots=False, replay=False)
    monkeypatch.setattr(replay_module, "Viewer", Recorded)
    assert write_replay(folder).read_text(encoding="utf-8") == "<html></html>"
    assert len(made) == 1
    assert made[0]["force_scale"] == 0.02 and made[0]["desired_force"] == 50.0
    assert made[0]["camera"] == {"position": [0.5, -3.0, 1.0], "target": None}
