"""Visualisation: watch a run live in meshcat, replay it, export it as one offline HTML file.

meshcat is optional: importing this package never fails, creating a :class:`Viewer` without
meshcat raises :class:`ViewerUnavailable` with the install command.

Modules: :mod:`~vicontrol.viz.server` (the meshcat server and the link to it),
:mod:`~vicontrol.viz.scene` (the scene of a robot: geometry, paths, marker, arrow), with
:mod:`~vicontrol.viz.slab` (the contact surface over the run's contact points),
:mod:`~vicontrol.viz.camera` (the framing, or the scenario's ``viz.camera``) and
:mod:`~vicontrol.viz.overlay` (the page's text overlay and colour key);
:mod:`~vicontrol.viz.visuals` (the robot's visual geometry and reach),
:mod:`~vicontrol.viz.live` (the live view during a run), :mod:`~vicontrol.viz.replay`
(replay, animation and HTML export) and :mod:`~vicontrol.viz.geometry` (rotations, planes,
camera directions).
"""

from vicontrol.viz.live import LiveView
from vicontrol.viz.replay import Viewer, load_run_scene, replay
from vicontrol.viz.scene import Scene
from vicontrol.viz.server import ViewerUnavailable

__all__ = ["LiveView", "Scene", "Viewer", "ViewerUnavailable", "load_run_scene", "replay"]
