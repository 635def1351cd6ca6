"""Replay a saved run folder in meshcat, or write it as one self-contained HTML file."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import yaml

from vicontrol.exceptions import VicontrolError


def load_run_scene(run_dir):
    """The result, the robot and the surface of a run folder written by ``vicontrol run``."""
    from vicontrol.config.scenario import SCENARIO, build_robot
    from vicontrol.config.schema import validate
    from vicontrol.environment import Surface
    from vicontrol.simulation.result import SimulationResult

    run_dir = Path(run_dir)
    if not (run_dir / "signals.npz").exists() or not (run_dir / "scenario.yaml").exists():
        raise VicontrolError(f"{run_dir} is not a run folder (no signals.npz or scenario.yaml): "
                             "give a folder written by vicontrol run")
    result = SimulationResult.load(run_dir)
    source = str(run_dir / "scenario.yaml")
    cfg = validate(yaml.safe_load((run_dir / "scenario.yaml").read_text(encoding="utf-8")),
                   SCENARIO, source=source)
    robot = build_robot(cfg["robot"], source)
    surface = None
    if cfg["environment"] is not None:
        s = cfg["environment"]["surface"]
        surface = Surface(s["point"], s["normal"])
    return result, robot, surface


def replay(run_dir, html=None, speed: float = 1.0, zmq_url=None, timeout: float = 5.0,
           wait: bool = True) -> int:
    """Replay ``run_dir`` (see ``vicontrol view --help``); returns a CLI exit code."""
    from vicontrol.viz.meshcat_viewer import Viewer, ViewerUnavailable

    if not speed > 0:
        raise VicontrolError(f"--speed = {speed!r} is invalid: expected a positive factor")
    result, robot, surface = load_run_scene(run_dir)
    if result.n_samples < 2:
        raise VicontrolError(f"{run_dir}: the run has {result.n_samples} sample(s), nothing to "
                             "replay")
    try:
        viewer = Viewer(robot, surface, zmq_url=zmq_url, timeout=timeout, q0=result["q"][0])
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
