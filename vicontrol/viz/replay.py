"""Replay a run in meshcat with the browser's animation controls, or export it as one
self-contained HTML file that works offline.

:class:`Viewer` is a :class:`~vicontrol.viz.scene.Scene` that can also load a whole run as a
meshcat animation; :func:`replay` does that for a run folder written by ``vicontrol run``.
"""

from __future__ import annotations

import filecmp
import math
import sys
import time
from html import escape
from pathlib import Path

import numpy as np
import pinocchio as pin
import yaml

from vicontrol.environment import surface_from_config
from vicontrol.exceptions import ParameterError, VicontrolError
from vicontrol.viz.geometry import homogeneous
from vicontrol.viz.scene import FORCE_NODE, MARKER_NODE, Scene
from vicontrol.viz.server import ViewerUnavailable, synced


class Viewer(Scene):
    """A meshcat scene of one robot that also replays whole runs and exports them as HTML.

    The arguments are those of :class:`~vicontrol.viz.scene.Scene`.

    Raises:
        ViewerUnavailable: meshcat is not installed, the server did not start, or nothing answers
            at ``zmq_url`` within ``timeout``.
    """

    #: The title of :meth:`static_html`'s page once :meth:`animate` has loaded a run.
    _page_title: str | None = None

    @synced
    def animate(self, result, speed: float = 1.0, fps: int = 30, paths: bool = True):
        """Load the whole run as a meshcat animation (robot, marker, arrow), paused at t = 0.

        The browser's animation controls (play, pause, reset, time) replay it; it is part of
        :meth:`static_html`. The still scene is set to the first sample. The time slider works
        before "play" is pressed (the overlay script activates the animation, see
        :mod:`~vicontrol.viz.overlay`); the overlay reads the time, the normal force, F_d and
        the run's status. The slab covers the recorded task positions in contact.

        Args:
            result: A :class:`~vicontrol.simulation.result.SimulationResult`.
            speed: Simulated seconds per second of playback.
            fps: Frames per second of the animation.
            paths: Also draw ``X_d`` and ``X_r`` (:meth:`set_paths`).

        Returns:
            The ``meshcat.animation.Animation``.
        """
        if not (isinstance(speed, (int, float)) and math.isfinite(speed) and speed > 0):
            raise ParameterError("speed", speed, "a positive playback speed")
        if not (isinstance(fps, (int, float)) and fps >= 1):
            raise ParameterError("fps", fps, "at least 1 frame per second")
        s = result.signals
        t = np.asarray(s["t"], float)
        if t.size == 0:
            raise ParameterError("result", "a run with no samples", "at least one sample")
        q = np.asarray(s["q"], float)
        F = (np.asarray(s["force_task"], float) if "force_task" in s
             else np.zeros((t.size, len(self.robot.rows))))
        contact = (np.asarray(s["in_contact"], bool) if "in_contact" in s
                   else np.zeros(t.size, bool))
        fps = int(fps)
        idx = frame_samples(t, speed, fps)
        n_frames = len(idx)
        anim = self._mca.Animation(default_framerate=fps)
        viz = self._viz
        live = viz.viewer
        free_node, contact_node = f"{FORCE_NODE}/free", f"{FORCE_NODE}/contact"
        prev_contact = None
        try:
            for k, i in enumerate(idx):
                fv = anim.at_frame(self._vis, k)
                viz.viewer = fv  # pinocchio's display() writes placements into this frame
                viz.display(q[i])
                p = np.array(pin.updateFramePlacement(viz.model, viz.data,
                                                      self.robot.frame_id).translation)
                fv[MARKER_NODE].set_transform(homogeneous(p=p))
                T, length = self._arrow(p, self._force_world(F[i]))
                fv[FORCE_NODE].set_transform(T)
                fv[FORCE_NODE].set_property("scale", "vector3", [1.0, length, 1.0])
                c = bool(contact[i])
                if c is not prev_contact or k == n_frames - 1:
                    fv[free_node].set_property("visible", "boolean", not c)
                    fv[contact_node].set_property("visible", "boolean", c)
                    prev_contact = c
        finally:
            viz.viewer = live
        self._frame_qs = [q[i] for i in idx[np.linspace(0, len(idx) - 1, min(len(idx), 12))
                                             .round().astype(int)]]
        if "X" in s and contact.any():
            self.set_contact_points(np.asarray(s["X"], float)[contact])
        if paths and "X_d" in s:
            self.set_paths(s["X_d"], s.get("X_r"))
        else:
            self.frame_camera()
        nan = np.full(t.size, np.nan)
        f_n = np.asarray(s["force_normal"], float) if "force_normal" in s else nan
        f_d = (np.asarray(s["force_normal_desired"], float) if "force_normal_desired" in s
               else np.full(t.size, self.desired_force))
        status = getattr(result, "status", "") or "recorded"
        self.set_readout(t[idx], f_n[idx], f_d[idx], contact[idx], status, speed=speed)
        # the still scene (what the page shows before "play") is the run's first sample
        self.display(q[idx[0]], self._force_world(F[idx[0]]), bool(contact[idx[0]]))
        self._vis.set_animation(anim, play=False)
        name = (getattr(result, "meta", None) or {}).get("scenario_name") or "run"
        self._page_title = f"{name}: {status} (vicontrol replay)"
        return anim

    @synced
    def static_html(self) -> str:
        """The scene (and its animation) as one self-contained HTML page that works offline;
        after :meth:`animate` its title names the run and its status."""
        page = self._vis.static_html()
        if self._page_title:
            page = page.replace("<title>MeshCat</title>",
                                f"<title>{escape(self._page_title)}</title>", 1)
        return page

    def save_html(self, path) -> Path:
        """Write :meth:`static_html` to ``path`` and return it.

        Raises:
            OutputFileError: ``path`` cannot be written (a folder, under a file, no folder).
        """
        from vicontrol.io import write_output_file

        return write_output_file(path, self.static_html())


def frame_samples(t: np.ndarray, speed: float, fps: int) -> np.ndarray:
    """The sample shown by each frame of a replay of the times ``t`` [s] at ``speed`` simulated
    seconds per second and ``fps`` frames per second: the last sample at or before the frame's
    time. The frames cover the record to its last sample (a last part-frame shows the end: a
    run stopped between two frames ends on the step that stopped it)."""
    n_frames = int(math.ceil((t[-1] - t[0]) / speed * fps - 1e-9)) + 1
    times = np.minimum(t[0] + np.arange(n_frames) * speed / fps, t[-1])
    return np.clip(np.searchsorted(t, times + 1e-12, side="right") - 1, 0, t.size - 1)


def viewer_options(config: dict) -> dict:
    """The :class:`Viewer` keywords a validated scenario sets: ``desired_force`` (F_d,
    ``desired.force``), ``force_scale`` and ``camera`` (section ``viz``), and with a
    ball-ended tool (``environment.tool_radius`` > 0) ``marker_radius``: the marker at the task
    frame is then the tool's ball, at its size."""
    viz = config.get("viz") or {}
    options = {"desired_force": float((config.get("desired") or {}).get("force") or 0.0),
               "force_scale": viz.get("force_scale"), "camera": viz.get("camera")}
    tool_radius = float((config.get("environment") or {}).get("tool_radius") or 0.0)
    if tool_radius > 0.0:
        options["marker_radius"] = tool_radius
    return options


def load_run_scene(run_dir):
    """The result, the robot and the surface of a run folder written by ``vicontrol run``.

    Args:
        run_dir: The run folder (it holds ``signals.npz`` and ``scenario.yaml``).

    Returns:
        ``(result, robot, surface)``; ``surface`` is ``None`` for a run in free space.

    Raises:
        VicontrolError: ``run_dir`` is not a run folder, or its scenario is invalid.
    """
    return load_run_view(run_dir)[:3]


def _kept_copy(run_dir: Path, path: str) -> str:
    """The file the run read: ``path`` while it is as it was run (a URDF beside it finds its
    meshes by relative paths), else the run's own copy in ``inputs/`` (digested in
    ``run.json``: the original was edited, deleted or left on another machine), else ``path``
    (a folder written without a copy)."""
    kept = run_dir / "inputs" / Path(path).name
    original = Path(path).expanduser()
    if not kept.is_file() or (original.is_file() and filecmp.cmp(original, kept, shallow=False)):
        return path
    return str(kept)


def load_run_view(run_dir):
    """:func:`load_run_scene` and the run scenario's :func:`viewer_options`: ``(result, robot,
    surface, options)``."""
    from vicontrol.config.engine import validate
    from vicontrol.config.scenario import SCENARIO, build_robot
    from vicontrol.robot.loading import URDF_FILE, resolve_robot_source
    from vicontrol.simulation.result import SimulationResult

    run_dir = Path(run_dir)
    if not run_dir.exists():
        raise VicontrolError(f"run folder {run_dir} does not exist: give a folder written by "
                             "vicontrol run")
    if not (run_dir / "signals.npz").exists() or not (run_dir / "scenario.yaml").exists():
        raise VicontrolError(f"{run_dir} is not a run folder (no signals.npz or scenario.yaml): "
                             "give a folder written by vicontrol run")
    result = SimulationResult.load(run_dir)
    source = str(run_dir / "scenario.yaml")
    cfg = validate(yaml.safe_load((run_dir / "scenario.yaml").read_text(encoding="utf-8")),
                   SCENARIO, source=source)
    robot_cfg = cfg["robot"]
    if resolve_robot_source(robot_cfg["urdf"]).kind == URDF_FILE:
        robot_cfg = {**robot_cfg, "urdf": _kept_copy(run_dir, robot_cfg["urdf"])}
    robot = build_robot(robot_cfg, source)
    surface = None
    if cfg["environment"] is not None:
        surface_cfg = cfg["environment"]["surface"]
        if surface_cfg.get("type") == "mesh" and surface_cfg.get("file"):
            surface_cfg = {**surface_cfg, "file": _kept_copy(run_dir, surface_cfg["file"])}
        surface = surface_from_config(surface_cfg)
    return result, robot, surface, viewer_options(cfg)


def run_viewer(run_dir, zmq_url=None, timeout: float = 5.0):
    """The result of a run folder and a :class:`Viewer` of its scene with the options its
    scenario sets (:func:`viewer_options`: camera, force scale, F_d, the tool's ball), on the
    meshcat server at ``zmq_url`` or a new one: ``(result, viewer)``. The one way a run's
    replay is set up (``vicontrol view`` and the run folder's ``replay.html``).

    Raises:
        VicontrolError: Not a run folder, or the run has fewer than 2 samples.
        ViewerUnavailable: No meshcat server could start.
    """
    result, robot, surface, options = load_run_view(run_dir)
    if result.n_samples < 2:
        raise VicontrolError(f"{run_dir}: the run has {result.n_samples} sample(s), nothing to "
                             "replay")
    return result, Viewer(robot, surface, zmq_url=zmq_url, timeout=timeout,
                          q0=result["q"][0], **options)


def replay(run_dir, html=None, speed: float = 1.0, zmq_url=None, timeout: float = 5.0,
           wait: bool = True) -> int:
    """Replay ``run_dir`` (see ``vicontrol view --help``); returns a CLI exit code.

    Args:
        run_dir: The run folder written by ``vicontrol run``.
        html: Write the replay to this HTML file (offline, self-contained) instead of serving it.
        speed: Simulated seconds per second of playback.
        zmq_url: Use the meshcat server there; ``None`` starts one.
        timeout: Seconds to wait for the server [s].
        wait: Keep serving until Ctrl-C (without ``html``).

    Returns:
        0 on success, 1 when no viewer is available.

    Raises:
        VicontrolError: ``speed`` is not positive, or the run has fewer than 2 samples.
    """
    if not speed > 0:
        raise VicontrolError(f"--speed = {speed!r} is invalid: expected a positive factor")
    try:
        result, viewer = run_viewer(run_dir, zmq_url=zmq_url, timeout=timeout)
    except ViewerUnavailable as exc:
        print(f"no viewer: {exc}", file=sys.stderr)
        return 1
    with viewer:
        viewer.animate(result, speed=speed)
        if html:
            out = viewer.save_html(html)
            print(f"wrote {out} (one self-contained file: open it in a browser, offline)")
            return 0
        print(f"meshcat: {viewer.url}  (use the Animations panel to play; Ctrl-C to quit)",
              flush=True)
        if wait:
            try:
                while True:
                    time.sleep(0.5)
            except KeyboardInterrupt:
                pass
    return 0
