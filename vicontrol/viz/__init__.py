"""Visualisation: watch a run live in meshcat, replay it, export it as one offline HTML file.

meshcat is optional: importing this package never fails, creating a :class:`Viewer` without
meshcat raises :class:`ViewerUnavailable` with the install command.
"""

from vicontrol.viz.meshcat_viewer import LiveView, Viewer, ViewerUnavailable
from vicontrol.viz.replay import load_run_scene, replay

__all__ = ["LiveView", "Viewer", "ViewerUnavailable", "load_run_scene", "replay"]
