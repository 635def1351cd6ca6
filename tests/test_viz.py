"""The meshcat viewer: live scenes, replay HTML and server handling, checked in a real browser.

Browser tests run headless Chromium (Debian's ``chromium``, found on the PATH) through
playwright (a test extra). Without either they fail and say what to install: they are never
skipped (``.ci/run`` installs Chromium). ``VICONTROL_WRITE_DOC_IMAGES=1`` (re)writes
``docs/img/meshcat_two_link.png`` from what ``vicontrol view --html`` writes for the default run
(at its peak force).
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

import vicontrol as vc  # noqa: E402
import vicontrol.viz.live as live_module  # noqa: E402
from vicontrol.cli import main  # noqa: E402
from vicontrol.controllers import FBAVIC  # noqa: E402
from vicontrol.disturbance import PaperDisturbance  # noqa: E402
from vicontrol.environment import Duffing, Environment, Surface  # noqa: E402
from vicontrol.exceptions import ParameterError, VicontrolError  # noqa: E402
from vicontrol.generators import PBAVITG, Impedance  # noqa: E402
from vicontrol.simulation import SimulationSettings, Simulator  # noqa: E402
from vicontrol.trajectory import paper_sinusoid  # noqa: E402
from vicontrol.viz import LiveView, Viewer, ViewerUnavailable  # noqa: E402
from vicontrol.viz.geometry import framing, plane_rectangle, rotation_from_to  # noqa: E402
from vicontrol.viz.replay import load_run_view  # noqa: E402
from vicontrol.viz.server import default_ports  # noqa: E402

from .helpers import ARMS, PAPER, ROOT, held_port, shortened  # noqa: E402

#: Debian's Chromium (``apt-get install -y chromium``), as ``.ci/run`` installs it.
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser") or "/usr/bin/chromium"
BROWSER_ARGS = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                "--disable-gpu", "--disable-background-networking", "--disable-component-update",
                "--no-first-run"]
VIEWPORT = {"width": 800, "height": 600}
DOC_IMAGE = Path(__file__).resolve().parent.parent / "docs" / "img" / "meshcat_two_link.png"
#: A pixel "differs" when its RGB channels differ by more than this in total.
PIXEL_TOLERANCE = 40
#: Robot region of the live scene: at least this many pixels differ from the empty scene.
MIN_ROBOT_PIXELS = 1500
#: Replay: at least this many pixels differ between t = 0 and the end, around the end effector.
MIN_MOTION_PIXELS = 300


def _env_flag(name: str) -> bool:
    return os.environ.get(name, "").strip().lower() not in ("", "0", "false", "no")


# ---------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def example2():
    """The paper's Example 2 (FBAVIC + PBAVITG on the Duffing wall), shortened to 1 s."""
    plant, nominal = vc.paper_robot(), vc.paper_robot(nominal=True)
    surface = Surface([1.0, 0.0, 0.0], [-1.0, 0.0, 0.0])
    env = Environment(surface, Duffing.from_paper(2.0))
    gen = PBAVITG([1, 0], 1.0, 1e-3, Duffing.from_paper(2.0), contact=Impedance(1, 40, 400),
                  alpha=0.02)
    sim = Simulator(plant, nominal, FBAVIC(nominal), paper_sinusoid(), gen, env, 50.0,
                    PaperDisturbance(), settings=SimulationSettings(duration=1.0))
    result = sim.run()
    assert result.ok and result["in_contact"].any()
    return plant, surface, sim, result


@pytest.fixture(scope="module")
def browser():
    missing = []
    if not os.path.exists(CHROMIUM):
        missing.append(f"{CHROMIUM} (apt-get install -y chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        sync_playwright = None
        missing.append("the Python package playwright (pip install playwright; no "
                       "`playwright install` needed, the tests use Debian's chromium)")
    if missing:
        pytest.fail("browser tests need " + " and ".join(missing))
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=BROWSER_ARGS, headless=True)
        try:
            yield b
        finally:
            b.close()


class Page:
    """A playwright page that records page errors and console errors (favicon 404 ignored)."""

    def __init__(self, browser, block_network: bool = False):
        self.context = browser.new_context(viewport=VIEWPORT)
        self.errors: list[str] = []
        self.blocked: list[str] = []
        if block_network:
            def route(r):
                if r.request.url.startswith("file://"):
                    r.continue_()
                else:
                    self.blocked.append(r.request.url)
                    r.abort()
            self.context.route("**/*", route)
        self.page = self.context.new_page()
        self.page.on("pageerror", lambda e: self.errors.append(f"pageerror: {e}"))
        self.page.on("console", self._console)

    def _console(self, msg):
        if msg.type != "error":
            return
        where = (msg.location or {}).get("url", "")
        if "favicon.ico" in where or "favicon.ico" in msg.text:
            return
        self.errors.append(f"console error: {msg.text} ({where})")

    def wait_frames(self, n: int = 3):
        self.page.evaluate("""(n) => new Promise(res => { const step = (k) =>
            k <= 0 ? res() : requestAnimationFrame(() => step(k - 1)); step(n); })""", n)

    def screenshot(self) -> np.ndarray:
        from io import BytesIO

        from PIL import Image

        self.wait_frames()
        img = Image.open(BytesIO(self.page.screenshot())).convert("RGB")
        return np.asarray(img).astype(int)

    def close(self):
        self.context.close()


# JS: the scene-tree node at a path under /meshcat, or null (without creating it, unlike find()).
_JS_NODE = """
window.__vcNode = (path) => {
  let node = viewer.scene_tree.children["meshcat"];
  for (const name of path.split("/")) {
    if (!node) return null;
    node = node.children[name];
  }
  return node || null;
};
window.__vcDrawable = (path) => {
  const node = window.__vcNode(path);
  if (!node) return null;
  const kinds = [];
  node.object.traverse(o => { if (o.isMesh || o.isLine) kinds.push(o.type); });
  return kinds;
};
"""


def _wait_scene(pg: Page, paths: list[str], timeout_ms: int = 20000) -> dict:
    """Wait until every path holds a drawable (mesh or line); return their kinds."""
    pg.page.wait_for_function("() => window.viewer && viewer.scene_tree", timeout=timeout_ms)
    pg.page.evaluate(f"() => {{ {_JS_NODE} }}")
    pg.page.wait_for_function(
        "(paths) => paths.every(p => { const k = window.__vcDrawable(p); "
        "return k && k.length > 0; })", arg=paths, timeout=timeout_ms)
    return pg.page.evaluate("(paths) => Object.fromEntries(paths.map(p => "
                            "[p, window.__vcDrawable(p)]))", paths)


def _robot_box(pg: Page, pad: int = 15):
    """Pixel bounding box (x0, y0, x1, y1) of the robot's drawn meshes."""
    box = pg.page.evaluate("""() => {
      const V = viewer.camera.position.constructor;
      const node = window.__vcNode("robot");
      const w = viewer.renderer.domElement.clientWidth, h = viewer.renderer.domElement.clientHeight;
      let x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
      viewer.scene.updateMatrixWorld(true);
      node.object.traverse(o => {
        if (!o.isMesh) return;
        const pos = o.geometry.attributes.position;
        const step = Math.max(1, Math.floor(pos.count / 200));
        for (let i = 0; i < pos.count; i += step) {
          const v = new V().fromBufferAttribute(pos, i).applyMatrix4(o.matrixWorld)
            .project(viewer.camera);
          const x = (v.x + 1) / 2 * w, y = (1 - v.y) / 2 * h;
          x0 = Math.min(x0, x); y0 = Math.min(y0, y); x1 = Math.max(x1, x); y1 = Math.max(y1, y);
        }
      });
      return [x0, y0, x1, y1];
    }""")
    w, h = VIEWPORT["width"], VIEWPORT["height"]
    x0, y0, x1, y1 = box
    return (max(0, int(x0) - pad), max(0, int(y0) - pad), min(w, int(x1) + pad),
            min(h, int(y1) + pad))


def _differing(a: np.ndarray, b: np.ndarray, box) -> int:
    x0, y0, x1, y1 = box
    d = np.abs(a[y0:y1, x0:x1] - b[y0:y1, x0:x1]).sum(axis=2)
    return int(np.count_nonzero(d > PIXEL_TOLERANCE))


def _empty_scene(pg: Page) -> np.ndarray:
    """Screenshot with everything under /meshcat hidden (same camera, background and grid)."""
    pg.page.evaluate("() => { viewer.scene_tree.children['meshcat'].object.visible = false; "
                     "viewer.set_dirty(); }")
    img = pg.screenshot()
    pg.page.evaluate("() => { viewer.scene_tree.children['meshcat'].object.visible = true; "
                     "viewer.set_dirty(); }")
    return img


def _robot_nodes(viewer: Viewer) -> list[str]:
    names = [f"robot/visuals/{o.name}" for o in viewer._viz.visual_model.geometryObjects]
    assert names, "the robot has no visual geometry"
    return names


SCENE_PARTS = ["surface", "ee_marker", "force/contact/shaft", "force/contact/head",
               "force/free/shaft", "paths/desired", "paths/reference"]


# ---------------------------------------------------------------------------- live
_JS_MATERIALS_WHOLE = """() => { let whole = true; viewer.scene.traverse(o => {
  if (o.isMesh && Array.isArray(o.material) && !o.material.every(m => m && m.isMaterial))
    whole = false; }); return whole; }"""


def _check_live(browser, viewer: Viewer):
    pg = Page(browser)
    try:
        pg.page.goto(viewer.url)
        nodes = _robot_nodes(viewer)
        kinds = _wait_scene(pg, nodes + SCENE_PARTS)
        assert all(k == ["Line"] for p, k in kinds.items() if p.startswith("paths/")), kinds
        assert all("Mesh" in k for p, k in kinds.items() if not p.startswith("paths/")), kinds
        # the page is live: the websocket is open and delivered the scene
        assert pg.page.evaluate("() => viewer.connection.readyState") == 1
        # every entry of every mesh's material list is a material (meshcat's Collada loading
        # left some of the UR5's .dae parts without one, and they were not drawn)
        pg.page.wait_for_function(_JS_MATERIALS_WHOLE, timeout=10000)
        full = pg.screenshot()
        empty = _empty_scene(pg)
        box = _robot_box(pg)
        n = _differing(full, empty, box)
        assert n > MIN_ROBOT_PIXELS, (
            f"only {n} pixels of the robot region {box} differ from the empty scene "
            f"(need > {MIN_ROBOT_PIXELS})")
        assert not pg.errors, pg.errors
        return pg.page.evaluate("() => [window.__vcNode('force/contact').object.visible, "
                                "window.__vcNode('force/free').object.visible]")
    finally:
        pg.close()


def test_live_two_link(browser, example2):
    plant, surface, sim, r = example2
    with Viewer(plant, surface, q0=sim.q0, timeout=10.0) as viewer:
        viewer.set_paths(r["X_d"], r["X_r"])
        # live: the wall covers the desired path's points behind it (no contact points yet)
        X_d = np.asarray(r["X_d"], float)
        behind = X_d[X_d[:, 0] >= 1.0]
        assert len(behind) and _inside(viewer.surface_rectangle, np.c_[behind,
                                                                        np.zeros(len(behind))])
        i = int(np.argmax(r["force_normal"]))
        F = np.zeros(3)
        F[plant.rows] = r["force_task"][i]
        viewer.display(r["q"][i], F, bool(r["in_contact"][i]))
        contact_visible, free_visible = _check_live(browser, viewer)
        assert contact_visible and not free_visible  # red arrow at the peak force


def test_live_ur5(browser, ur5):
    q0 = ur5.q0.copy()
    p0 = ur5.frame_position(q0)
    wall = Surface(p0 + [0.1, 0.0, 0.0], [-1.0, 0.0, 0.0])
    X = p0 + np.linspace(0.0, 0.15, 50)[:, None] * np.array([1.0, 0.0, -0.5])
    with Viewer(ur5, wall, timeout=10.0) as viewer:
        viewer.set_paths(X, X + [0.0, 0.02, 0.0])
        viewer.display(q0, [30.0, 0.0, 0.0], True)
        assert any(n.endswith(".dae") for n in
                   (o.meshPath for o in viewer._viz.visual_model.geometryObjects))
        _check_live(browser, viewer)


def test_live_run_reaches_browser(browser, example2):
    """A LiveView callback during a real run moves the scene in a connected page and sets its
    overlay (F_d: the scenario's, given to the viewer)."""
    plant, surface, sim, _ = example2
    with Viewer(plant, surface, q0=sim.q0, timeout=10.0, desired_force=50.0) as viewer:
        pg = Page(browser)
        try:
            pg.page.goto(viewer.url)
            _wait_scene(pg, ["robot/visuals/link1_0", "ee_marker", "force/contact/shaft"])
            live = LiveView(viewer, rate_hz=30, environment=sim.environment)
            sim.run(callback=live)
            expected = plant.frame_position(live.last_q)
            pg.page.wait_for_function(
                "(e) => { const p = window.__vcNode('ee_marker').object.position; "
                "return Math.hypot(p.x - e[0], p.y - e[1], p.z - e[2]) < 1e-4; }",
                arg=expected.tolist(), timeout=5000)
            assert pg.page.evaluate("() => window.__vcNode('force/contact').object.visible")
            pg.page.wait_for_function(
                "() => (document.getElementById('vicontrol-readout') || {}).textContent"
                ".includes('run: running')", timeout=5000)
            readout = pg.page.evaluate("() => document.getElementById('vicontrol-readout')"
                                       ".textContent")
            assert "F_d = 50.00 N" in readout and "in contact" in readout, readout
            assert not pg.errors, pg.errors
        finally:
            pg.close()


# ---------------------------------------------------------------------------- replay
def test_replay_html_offline(browser, example2, tmp_path):
    plant, surface, sim, r = example2
    with Viewer(plant, surface, q0=sim.q0, timeout=10.0) as viewer:
        viewer.animate(r, speed=1.0, fps=30)
        html = viewer.static_html()
    assert "<script" in html and "MeshCat.Viewer" in html
    assert f"<title>{r.meta.get('scenario_name') or 'run'}: {r.status} (vicontrol replay)</title>" \
        in html  # a tab says which run it replays
    out = tmp_path / "replay.html"
    out.write_text(html, encoding="utf-8")
    pg = Page(browser, block_network=True)
    try:
        pg.page.goto(out.as_uri())
        _wait_scene(pg, ["robot/visuals/link1_0", "surface", "ee_marker", "paths/desired"])
        pg.page.wait_for_function("() => viewer.animator.actions.length > 0")
        duration = pg.page.evaluate("() => viewer.animator.duration")
        assert duration == pytest.approx(r.t[-1] - r.t[0], abs=1.0 / 30 + 1e-9)
        assert pg.page.evaluate("() => viewer.animator.playing") is False  # loaded paused

        def at(t):
            _slide_to(pg, t)  # the time slider, "play" never pressed
            img = pg.screenshot()
            state = pg.page.evaluate("""() => {
              const V = viewer.camera.position.constructor;
              const m = window.__vcNode('ee_marker').object;
              viewer.scene.updateMatrixWorld(true);
              const v = m.getWorldPosition(new V()).project(viewer.camera);
              const w = viewer.renderer.domElement.clientWidth;
              const h = viewer.renderer.domElement.clientHeight;
              return {p: m.position.toArray(), px: [(v.x + 1) / 2 * w, (1 - v.y) / 2 * h],
                      contact: window.__vcNode('force/contact').object.visible};
            }""")
            return img, state

        img0, s0 = at(0.0)
        img1, s1 = at(duration)
        # the marker follows the recorded task position
        np.testing.assert_allclose(s0["p"][:2], r["X"][0], atol=1e-4)
        np.testing.assert_allclose(s1["p"][:2], r["X"][-1], atol=1e-2)
        assert s0["contact"] is False and s1["contact"] is bool(r["in_contact"][-1])
        (ax, ay), (bx, by) = s0["px"], s1["px"]
        box = (max(0, int(min(ax, bx)) - 40), max(0, int(min(ay, by)) - 40),
               int(max(ax, bx)) + 40, int(max(ay, by)) + 40)
        n = _differing(img0, img1, box)
        assert n > MIN_MOTION_PIXELS, f"only {n} pixels differ around the end effector {box}"
        assert not pg.blocked, f"the replay fetched non-file URLs: {pg.blocked}"
        assert not pg.errors, pg.errors
    finally:
        pg.close()


# ---------------------------------------------------------------------------- run folders
def _run_folder(tmp_path_factory, scenario: Path, duration: float) -> Path:
    tmp = tmp_path_factory.mktemp(scenario.stem)
    sc = shortened(tmp, scenario, duration, outputs={"csv": False})
    out = tmp / "run"
    assert main(["run", str(sc), "--out", str(out), "--no-plots"]) in (0, 3)
    return out


@pytest.fixture(scope="module")
def two_link_run(tmp_path_factory):
    """The default run (the paper's Example 2, FBAVIC), its full 20 s: contact at y = 0.2-1.6."""
    return _run_folder(tmp_path_factory, PAPER / "example2_fbavic.yaml", 20.0)


@pytest.fixture(scope="module")
def panda_run(tmp_path_factory):
    """The Panda on the tilted wall, its full 5 s (a 20 cm slide along y)."""
    return _run_folder(tmp_path_factory, ARMS / "panda" / "fbavic.yaml", 5.0)


def _slide_to(pg: Page, t: float) -> None:
    """Move meshcat's time slider to ``t`` [s] as a user does (its controller's setValue
    runs the slider's onChange), then let the page draw."""
    pg.page.evaluate("(t) => viewer.animator.time_scrubber.setValue(t)", t)
    pg.wait_frames()


def _surface_in_robot_world(pg: Page) -> dict:
    """The drawn slab as sent: its box sides and its transform relative to /meshcat (robot
    world coordinates), read from the page's three.js objects."""
    return pg.page.evaluate("""() => {
      viewer.scene.updateMatrixWorld(true);
      const root = viewer.scene_tree.children["meshcat"].object;
      let mesh = null;
      window.__vcNode("surface").object.traverse(o => { if (o.isMesh) mesh = o; });
      const M = root.matrixWorld.clone().invert().multiply(mesh.matrixWorld);
      const g = mesh.geometry.parameters;
      return {matrix: M.toArray(), size: [g.width, g.height, g.depth]};
    }""")


def _open_replay(browser, html: Path) -> Page:
    pg = Page(browser, block_network=True)
    pg.page.goto(html.as_uri())
    _wait_scene(pg, ["surface", "ee_marker"])
    pg.page.wait_for_function("() => viewer.animator.actions.length > 0 && "
                              "document.getElementById('vicontrol-readout') && "
                              "document.getElementById('vicontrol-readout').textContent")
    return pg


def _check_replay_scene(browser, run: Path, tmp_path: Path, doc_image: Path | None = None):
    """`vicontrol view --html` of ``run`` in the browser: every recorded contact point lies on
    the drawn slab, the overlay is there, the slider moves the robot before "play"."""
    html = tmp_path / "view.html"
    assert main(["view", str(run), "--html", str(html)]) == 0
    result, robot, surface, _ = load_run_view(run)
    contact = np.asarray(result["in_contact"], bool)
    assert contact.any()
    P = np.tile(robot.frame_position(result["q"][0]), (int(contact.sum()), 1))
    P[:, robot.rows] = np.asarray(result["X"], float)[contact]
    depth = float(np.max(result["depth"]))
    pg = _open_replay(browser, html)
    try:
        slab = _surface_in_robot_world(pg)
        T = np.array(slab["matrix"]).reshape(4, 4).T  # three.js arrays are column-major
        w, h, thick = slab["size"]
        local = (np.linalg.inv(T) @ np.c_[P, np.ones(len(P))].T).T[:, :3]
        np.testing.assert_allclose(T[:3, 2], surface.normal, atol=1e-6)  # box z = normal
        tol = 1e-5
        outside = (np.abs(local[:, 0]) > w / 2 + tol) | (np.abs(local[:, 1]) > h / 2 + tol)
        assert not outside.any(), (
            f"{int(outside.sum())} of {len(P)} contact points lie off the drawn surface "
            f"({w:.3f} x {h:.3f} m); first: {P[outside][0]}")
        below = thick / 2 - local[:, 2]  # depth behind the slab's outer face [m]
        assert below.min() > -tol and below.max() < depth + tol
        # the slab does not reach below the robot's base (world z = 0 for the Panda, y = 0 up
        # for the two-link arm: "up" is against gravity)
        up = -robot.model.gravity.linear / np.linalg.norm(robot.model.gravity.linear)
        corners = np.array([T[:3, 3] + a * w / 2 * T[:3, 0] + b * h / 2 * T[:3, 1]
                            for a in (-1, 1) for b in (-1, 1)])
        assert (corners @ up).min() > -tol
        # the overlay: readout and colour key
        text = pg.page.evaluate("() => document.getElementById('vicontrol-overlay').innerText")
        for part in ("t = ", "f = ", "F_d = ", f"run: {result.status}", "contact surface",
                     "end effector", "desired path"):
            assert part in text, (part, text)
        # the slider moves the robot before "play" is pressed
        assert pg.page.evaluate("() => viewer.animator.playing") is False
        nodes = pg.page.evaluate("() => Object.keys(window.__vcNode('robot/visuals').children)")
        node = f"robot/visuals/{nodes[-1]}"
        pose = f"() => window.__vcNode('{node}').object.matrix.toArray()"
        before = np.array(pg.page.evaluate(pose))
        i = int(np.argmax(result["force_normal"]))
        duration = pg.page.evaluate("() => viewer.animator.duration")
        t_peak = min(float(result.t[i] - result.t[0]), duration)
        _slide_to(pg, t_peak)
        after = np.array(pg.page.evaluate(pose))
        assert np.abs(after - before).max() > 1e-3, "the slider did not move the robot"
        assert pg.page.evaluate("() => viewer.animator.playing") is False
        readout = pg.page.evaluate("() => document.getElementById('vicontrol-readout')"
                                   ".textContent")
        assert "in contact" in readout, readout
        if doc_image is not None:
            doc_image.parent.mkdir(parents=True, exist_ok=True)
            pg.page.screenshot(path=str(doc_image))
        assert not pg.blocked and not pg.errors, (pg.blocked, pg.errors)
    finally:
        pg.close()


def test_view_two_link_contact_on_the_wall(browser, two_link_run, tmp_path):
    """The default run as `vicontrol view` draws it (the README's picture, written with
    VICONTROL_WRITE_DOC_IMAGES=1): the wall holds every contact point."""
    doc = DOC_IMAGE if _env_flag("VICONTROL_WRITE_DOC_IMAGES") else None
    _check_replay_scene(browser, two_link_run, tmp_path, doc)


def test_view_panda_contact_on_the_wall(browser, panda_run, tmp_path):
    _check_replay_scene(browser, panda_run, tmp_path)


def test_panda_sizes_follow_the_reach(panda_run):
    """The Panda's marker and arrow are drawn at its scale, not the 2 m arm's."""
    result, robot, surface, options = load_run_view(panda_run)
    # the reach bounds the distance of the task frame from the base over the joint ranges,
    # and not by much (seeded samples of the ranges; the Panda's is 1.59 m against 1.27 m)
    rng = np.random.default_rng(3)
    farthest = max(float(np.linalg.norm(robot.frame_position(rng.uniform(
        robot.limits.lower, robot.limits.upper)))) for _ in range(2000))
    with Viewer(robot, surface, q0=result["q"][0], timeout=10.0, **options) as viewer:
        assert farthest <= viewer.reach < 1.5 * farthest
        assert viewer.marker_radius < 0.025  # was 0.05 m: it hid the fingertips
        assert viewer.force_scale == pytest.approx(0.2 * viewer.reach / 10.0)  # F_d = 10 N
    with Viewer(robot, surface, timeout=10.0, force_scale=0.005,
                camera={"position": [1.5, -1.0, 1.0], "target": [0.5, 0.0, 0.4]}) as viewer:
        assert viewer.force_scale == 0.005
        np.testing.assert_allclose(viewer._camera["position"], [1.5, -1.0, 1.0])
        np.testing.assert_allclose(viewer._camera["target"], [0.5, 0.0, 0.4])


def test_viz_section_of_the_scenario(tmp_path):
    from vicontrol.config.scenario import load_scenario
    from vicontrol.exceptions import ConfigError
    from vicontrol.viz.replay import viewer_options

    sc = load_scenario(PAPER / "example2_fbavic.yaml")
    assert viewer_options(sc.config) == {"desired_force": 50.0, "force_scale": None,
                                         "camera": None}
    path = shortened(tmp_path, PAPER / "example2_fbavic.yaml", 1.0,
                     viz={"force_scale": 0.02, "camera": {"position": [0, 0, 4]}})
    opts = viewer_options(load_scenario(path).config)
    assert opts["force_scale"] == 0.02
    assert opts["camera"] == {"position": [0.0, 0.0, 4.0], "target": None}
    # a ball-ended tool: the marker at the task frame is the ball, at its size
    ball = shortened(tmp_path, ARMS / "ur5" / "sphere" / "fbavic.yaml", 1.0,
                     environment={"tool_radius": 0.012})
    opts = viewer_options(load_scenario(ball).config)
    assert opts["marker_radius"] == 0.012
    assert "marker_radius" not in viewer_options(sc.config)  # a point tool: the default size
    bad = shortened(tmp_path, PAPER / "example2_fbavic.yaml", 1.0, viz={"zoom": 2})
    with pytest.raises(ConfigError, match="viz.*zoom.*allowed keys: camera, force_scale"):
        load_scenario(bad)


# ---------------------------------------------------------------------------- shutdown
def _cli_process(*args) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg", PYTHONUNBUFFERED="1")
    return subprocess.Popen([sys.executable, "-m", "vicontrol.cli", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            cwd=ROOT)


def _wait_for_url(proc: subprocess.Popen, timeout: float = 60.0) -> tuple[str, list[str]]:
    """The first ``meshcat: http...`` line the command prints (and the lines before it)."""
    lines, deadline = [], time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line)
        if line.startswith("meshcat: http"):
            return line.split()[1], lines
    proc.kill()
    raise AssertionError(f"no meshcat URL printed: {lines} {proc.stderr.read()}")


def _meshcat_servers(pid: int):
    import psutil

    out = []
    for p in psutil.Process(pid).children(recursive=True):
        try:
            if "meshcat.servers.zmqserver" in " ".join(p.cmdline()):
                out.append(p)
        except psutil.Error:
            pass
    return out


def _listening(url: str) -> bool:
    port = int(url.split(":")[2].split("/")[0])
    with socket.socket() as s:
        s.settimeout(1.0)
        return s.connect_ex(("127.0.0.1", port)) == 0


def _orphan_servers(url: str) -> list:
    """The meshcat servers listening on ``url``'s port that outlived the process that started
    them (their parent is now init, pid 1). Tests running in parallel may take the freed port
    (meshcat's servers start at port 7000; a test holds it to see a server move): their
    servers have a live parent, a test process, and are not a leak."""
    import psutil

    port = int(url.split(":")[2].split("/")[0])
    orphans = []
    for conn in psutil.net_connections("tcp"):
        if conn.status != psutil.CONN_LISTEN or not conn.laddr or conn.laddr.port != port:
            continue
        try:
            listener = psutil.Process(conn.pid) if conn.pid else None
            if listener is None:  # not ours to inspect: count it
                orphans.append((conn.pid, "unknown"))
            elif ("meshcat.servers.zmqserver" in " ".join(listener.cmdline())
                  and listener.ppid() == 1):
                orphans.append((conn.pid, listener.ppid()))
        except psutil.NoSuchProcess:
            continue
    return orphans


@pytest.mark.parametrize("sig", ["SIGTERM", "SIGHUP"])
@pytest.mark.parametrize("what", ["view", "live run"])
def test_signal_stops_the_meshcat_server(what, sig, two_link_run, tmp_path):
    """SIGTERM or SIGHUP to `vicontrol view` or `vicontrol run --viz`: the meshcat server is
    shut down (no process, no listening port) and the exit code is 128 + the signal."""
    import psutil

    if what == "view":
        proc = _cli_process("view", two_link_run)
    else:
        sc = shortened(tmp_path, PAPER / "example2_fbavic.yaml", 30.0, outputs={"csv": False})
        proc = _cli_process("run", sc, "--out", tmp_path / "r", "--no-plots", "--viz",
                            "--realtime", "--viz-timeout", "20")
    try:
        url, before = _wait_for_url(proc)
        servers = _meshcat_servers(proc.pid)
        assert len(servers) == 1 and _listening(url)
        time.sleep(1.0)  # the replay is served / the run is under way
        signum = getattr(signal, sig)
        proc.send_signal(signum)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 128 + signum, (proc.returncode, out, err)
    assert f"stopped by {sig}" in err
    gone, alive = psutil.wait_procs(servers, timeout=5)
    assert not [p for p in alive if p.status() != psutil.STATUS_ZOMBIE], alive
    assert not _orphan_servers(url), f"{url} still answers"
    printed = "".join(before) + out
    assert printed.count("http://") == 1, printed  # the URL once (meshcat's own line muted)
    if what == "live run":
        assert "interrupted" in out and (tmp_path / "r" / "run.json").exists()
        assert f"replay it: vicontrol view {tmp_path / 'r'}" in out


def test_view_html_prints_no_server_url(two_link_run, tmp_path, capfd):
    """`view --html` writes a file; it does not print the URL of a server that dies on exit."""
    assert main(["view", str(two_link_run), "--html", str(tmp_path / "v.html")]) == 0
    out, err = capfd.readouterr()
    assert "http://" not in out + err and "wrote" in out


# ---------------------------------------------------------------------------- no viewer
def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _silent_listener() -> socket.socket:
    """A TCP socket on a free port that accepts connections but never speaks ZeroMQ."""
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen(1)
    return s


@pytest.mark.parametrize("behind", ["nothing", "a silent listener"])
def test_dead_zmq_url(paper_true, behind):
    """Nothing (or no meshcat) at zmq_url: the probe gives up after the timeout and says so."""
    holder = None if behind == "nothing" else _silent_listener()
    port = _free_port() if holder is None else holder.getsockname()[1]
    url = f"tcp://127.0.0.1:{port}"
    try:
        with pytest.raises(ViewerUnavailable, match="no meshcat server answered") as info:
            Viewer(paper_true, zmq_url=url, timeout=0.5)
    finally:
        if holder is not None:
            holder.close()
    assert url in str(info.value) and "within 0.5 s (timeout)" in str(info.value)
    assert isinstance(info.value, VicontrolError)


def test_missing_meshcat(paper_true, monkeypatch):
    monkeypatch.setitem(sys.modules, "meshcat", None)
    with pytest.raises(ViewerUnavailable, match="pip install meshcat"):
        Viewer(paper_true)


def test_taken_port_reports_real_url(paper_true):
    """meshcat's first ports taken (held by this test, which waits for a parallel test's
    server to let them go): the server moves to free ones and the viewer reports the real
    addresses."""
    web, zmq = default_ports()
    holders = [held_port(web), held_port(zmq)]
    try:
        with Viewer(paper_true, timeout=10.0) as viewer:
            assert f":{web}/" not in viewer.url and not viewer.zmq_url.endswith(f":{zmq}")
            with urllib.request.urlopen(viewer.url, timeout=5) as resp:
                assert resp.status == 200 and b"MeshCat" in resp.read()
            # a second viewer connected to the same server shares its real URL
            with Viewer(paper_true, zmq_url=viewer.zmq_url, timeout=5.0) as other:
                assert other.url == viewer.url and other.server_proc is None
            assert viewer.server_proc.poll() is None  # closing `other` kept the server
    finally:
        for s in holders:
            s.close()


def test_close_leaves_no_server(paper_true):
    viewer = Viewer(paper_true, timeout=10.0)
    proc = viewer.server_proc
    assert proc is not None and proc.poll() is None
    viewer.close()
    viewer.close()  # idempotent
    assert proc.poll() is not None
    try:
        import psutil
    except ImportError:
        return
    alive = [p for p in psutil.process_iter(["pid", "cmdline", "status"])
             if p.info["pid"] == proc.pid and p.info["status"] != psutil.STATUS_ZOMBIE]
    assert not alive
    def is_server(p):
        try:
            return (p.status() != psutil.STATUS_ZOMBIE
                    and "meshcat.servers.zmqserver" in " ".join(p.cmdline() or []))
        except psutil.Error:  # gone or a zombie (of the browser, for example)
            return False

    mine = [p for p in psutil.Process().children(recursive=True) if is_server(p)]
    assert not mine, f"meshcat servers left behind: {mine}"


# ---------------------------------------------------------------------------- live helper
class _CountingViewer:
    surface = None

    def __init__(self):
        self.times = []

    def display(self, q, force_world=None, in_contact=False):
        self.times.append(q[0])


def test_liveview_throttles_on_simulated_time():
    v = _CountingViewer()
    live = LiveView(v, rate_hz=30)
    for k in range(1001):  # 1 s at 1 kHz
        live(k * 1e-3, np.array([k * 1e-3, 0.0]))
    assert live.n_calls == 1001 and live.n_draws == len(v.times)
    assert 30 <= live.n_draws <= 31
    assert np.all(np.diff(v.times) >= 1 / 30 - 1e-9)


class _FakeClock:
    """Stands in for the ``time`` module of :mod:`vicontrol.viz.live`: the wall clock only
    moves when the live view sleeps (or when the test moves it)."""

    def __init__(self):
        self.now = 100.0

    def perf_counter(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        assert seconds > 0.0
        self.now += seconds


def test_liveview_realtime_pacing(monkeypatch):
    clock = _FakeClock()
    monkeypatch.setattr(live_module, "time", clock)
    live = LiveView(_CountingViewer(), rate_hz=30, realtime=True)
    for k in range(201):  # 0.2 s of simulated time, no work: sleeps to wall time
        t = k * 1e-3
        live(t, np.zeros(2))
        assert clock.now - 100.0 == pytest.approx(t, abs=1e-9)  # neither ahead nor behind
    assert live.sleep_time == pytest.approx(0.2, abs=1e-9)
    clock.now += 1.0  # a slow step: the wall clock is ahead of simulated time, no sleep
    live(0.201, np.zeros(2))
    assert live.sleep_time == pytest.approx(0.2, abs=1e-9)


def test_liveview_in_simulation(example2):
    """A live view of a real run draws ~30 times per simulated second and changes nothing."""
    plant, surface, sim, _ = example2
    plain = sim.run()
    with Viewer(plant, surface, q0=sim.q0, timeout=10.0) as viewer:
        live = LiveView(viewer, rate_hz=30, environment=sim.environment)
        viewed = sim.run(callback=live)
    assert 30 <= live.n_draws <= 31 and live.n_calls > live.n_draws
    for key in ("q", "force_task", "in_contact"):
        np.testing.assert_array_equal(viewed[key], plain[key])


# ---------------------------------------------------------------------------- geometry
@pytest.mark.parametrize("a, b", [([0, 0, 1], [1, 0, 0]), ([0, 1, 0], [0, 1, 0]),
                                  ([0, 1, 0], [0, -1, 0]), ([1, 0, 0], [-1, 0, 0]),
                                  ([1, 2, 3], [-3, 0.5, 1])])
def test_rotation_from_to(a, b):
    R = rotation_from_to(a, b)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(R @ np.array(a, float) / np.linalg.norm(a),
                               np.array(b, float) / np.linalg.norm(b), atol=1e-12)


def test_framing_keeps_points_in_view():
    P = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, 1.0, 0.0]])
    center, dist = framing(P, 90.0)
    np.testing.assert_allclose(center, [1.0, 0.5, 0.0])
    assert dist == pytest.approx(1.25 * np.hypot(1.0, 0.5) / np.sin(np.pi / 4))
    assert framing(P[:1], 90.0)[1] == pytest.approx(1.25 * 0.3 / np.sin(np.pi / 4))  # min 0.3 m


# ---------------------------------------------------------------------------- surface
def _inside(rect, P, tol=1e-9) -> bool:
    d = np.asarray(P, float) - rect["center"]
    return bool(np.all(np.abs(d @ rect["u"]) <= rect["half"][0] + tol)
                and np.all(np.abs(d @ rect["v"]) <= rect["half"][1] + tol))


def test_plane_rectangle_covers_clips_and_keeps_off_the_base():
    up = np.array([0.0, 0.0, 1.0])
    # a wall x = 1 (normal -x), points at z 0.2-0.6: covered, lower edge raised to the base
    P = np.array([[1.02, -0.1, 0.2], [1.0, 0.3, 0.6]])
    r = plane_rectangle([1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], P, np.zeros(3), up, 0.5, 0.05)
    assert _inside(r, P)
    low = r["center"] - r["half"][0] * r["u"]
    assert low[2] == pytest.approx(0.0)  # not below the base (margin 0.5 would reach -0.3)
    assert r["half"][1] == pytest.approx(0.5 * 0.4 + 0.5)
    # points below the base's height are kept (no clipping then)
    P2 = np.array([[1.0, 0.0, -0.4], [1.0, 0.0, 0.4]])
    r2 = plane_rectangle([1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], P2, np.zeros(3), up, 0.1, 0.05)
    assert _inside(r2, P2) and r2["half"][0] == pytest.approx(0.5)
    # a floor under the base, points in front of it: the rectangle stops short of the base
    P3 = np.array([[0.3, -0.1, 0.0], [0.6, 0.1, 0.0]])
    r3 = plane_rectangle([0.0, 0.0, 0.0], up, P3, np.zeros(3), up, 0.4, 0.05)
    assert _inside(r3, P3) and not _inside(r3, np.zeros((1, 3)), tol=0.05 - 1e-9)


def test_surface_from_config():
    s = Surface.from_config({"point": [1, 0, 0], "normal": [-2, 0, 0]})
    np.testing.assert_array_equal(s.point, [1.0, 0.0, 0.0])
    np.testing.assert_array_equal(s.normal, [-1.0, 0.0, 0.0])
    with pytest.raises(ParameterError, match="missing: 'normal'"):
        Surface.from_config({"point": [1, 0, 0]})
    with pytest.raises(ParameterError, match="'point' and 'normal'"):
        Surface.from_config([1, 0, 0])
    with pytest.raises(ParameterError, match="normal"):
        Surface.from_config({"point": [1, 0, 0], "normal": [0, 0, 0]})



def test_a_replay_ends_on_the_last_sample():
    """A run stopped between two frames (at 0.391 s, 30 frames per second) ends its replay on
    the step that stopped it, not on the frame before (the contact and the stop were cut off);
    a record that is a whole number of frames keeps its frames; a slower replay too."""
    from vicontrol.viz.replay import frame_samples

    t = np.arange(392) * 1e-3  # 0 .. 0.391 s
    idx = frame_samples(t, 1.0, 30)
    assert len(idx) == 13 and idx[-1] == 391 and idx[-2] == 366  # the frame at 11/30 s
    assert np.all(np.diff(idx) > 0)
    whole = np.arange(1001) * 1e-3  # 1 s: 31 frames, the last at the last sample
    assert len(frame_samples(whole, 1.0, 30)) == 31 and frame_samples(whole, 1.0, 30)[-1] == 1000
    slow = frame_samples(t, 0.5, 30)  # 0.782 s of playback
    assert len(slow) == 25 and slow[-1] == 391


def test_the_camera_frames_a_whole_ball(ur5):
    """A sphere no larger than the reach is framed whole (its six extreme points, the bottom of
    the UR5's ball was cut off); a plane keeps its drawn rectangle's four corners."""
    from vicontrol.environment import Sphere

    ball = Sphere(centre=[0.45, 0.10, -0.10], radius=0.2)
    with Viewer(ur5, ball, timeout=10.0) as viewer:
        corners = viewer.surface_corners()
        assert corners.shape == (6, 3)
        np.testing.assert_allclose(corners.min(axis=0), [0.25, -0.10, -0.30], atol=1e-12)
        np.testing.assert_allclose(corners.max(axis=0), [0.65, 0.30, 0.10], atol=1e-12)
        target = np.asarray(viewer._camera["target"])
        distance = np.linalg.norm(np.asarray(viewer._camera["position"]) - target)
        # every extreme point of the ball inside the view cone of the camera
        view = (target - np.asarray(viewer._camera["position"])) / distance
        for p in corners:
            ray = p - np.asarray(viewer._camera["position"])
            angle = np.degrees(np.arccos(ray @ view / np.linalg.norm(ray)))
            assert angle < 75.0 / 2  # meshcat's vertical field of view, 75 deg
    p0 = ur5.frame_position(ur5.q0)
    with Viewer(ur5, Surface(p0 + [0.1, 0.0, 0.0], [-1.0, 0.0, 0.0]), timeout=10.0) as viewer:
        assert viewer.surface_corners().shape == (4, 3)
