"""The meshcat scene of one robot: its geometry, the contact surface, the paths, the marker and
the force arrow, and the camera that frames them.

The scene holds

* the robot, from the visual geometry of its URDF (``/meshcat/robot/visuals/...``), drawn by
  :class:`pinocchio.visualize.MeshcatVisualizer`;
* the contact surface as a translucent slab whose outer face is the plane, over the run's
  contact points (``/meshcat/surface``, :mod:`~vicontrol.viz.slab`);
* an end-effector marker, a small sphere at the task frame's origin (``/meshcat/ee_marker``);
* the contact force on the environment as an arrow from the contact point, scaled by its
  magnitude (``force_scale`` metres per newton), grey out of contact and red in contact
  (``/meshcat/force/free`` and ``/meshcat/force/contact``);
* the desired and the reference paths as lines (``/meshcat/paths/desired`` and
  ``/meshcat/paths/reference``); task positions are embedded in world 3D with the non-task
  coordinates of the task frame at the robot's reference configuration ``q0``;
* the page's text overlay and colour key (``/meshcat/overlay``, :mod:`~vicontrol.viz.overlay`).

Sizes are fractions of the robot's reach (:func:`~vicontrol.viz.visuals.robot_reach`).

The camera looks at the robot and the surface with "up" against gravity (the paper's arm moves in
a vertical x-y plane with gravity along -y, so its y axis is drawn upwards). meshcat's orbit
controls always turn about the world origin with world z up, so ``Scene.frame_camera``
(:mod:`~vicontrol.viz.camera`) sets the transform of the content node ``/meshcat`` (turned
and shifted: the scene's centre at the origin, "up" along z); objects added under
``scene.visualizer`` stay in robot world coordinates.
"""

from __future__ import annotations

import math
import subprocess
import warnings

import numpy as np
import pinocchio as pin

from vicontrol.environment.surface import Surface
from vicontrol.exceptions import ParameterError
from vicontrol.robot.model import RobotModel
from vicontrol.viz.camera import CAMERA_FOV_DEG, CameraFraming, checked_camera
from vicontrol.viz.geometry import UNIT_Y, homogeneous, rotation_from_to
from vicontrol.viz.overlay import OVERLAY_NODE, OVERLAY_SCRIPT_NODE, overlay_command, overlay_data
from vicontrol.viz.server import Connection, import_meshcat, locked, synced
from vicontrol.viz.slab import COLOR_SURFACE, SURFACE_NODE, SurfaceSlab
from vicontrol.viz.visuals import robot_reach, visual_model, without_missing_meshes

__all__ = ["CAMERA_FOV_DEG", "SURFACE_NODE", "Scene", "robot_reach", "visual_model",
           "without_missing_meshes"]

#: Colours (0xRRGGBB); the surface's is :data:`vicontrol.viz.slab.COLOR_SURFACE`.
COLOR_FORCE_FREE = 0x8C8C8C
COLOR_FORCE_CONTACT = 0xFF1A1A
COLOR_MARKER = 0x2CA02C
COLOR_DESIRED = 0x202020
COLOR_REFERENCE = 0xC2185B
#: Background gradient (top, bottom), RGB in [0, 1].
BACKGROUND = ([0.98, 0.98, 0.99], [0.74, 0.77, 0.82])

#: The colour key shown in the page's overlay.
COLOR_KEY = [(COLOR_SURFACE, "contact surface"), (COLOR_MARKER, "end effector"),
             (COLOR_FORCE_CONTACT, "contact force"), (COLOR_FORCE_FREE, "force (no contact)"),
             (COLOR_DESIRED, "desired path X_d"), (COLOR_REFERENCE, "reference path X_r")]
#: Drawn sizes as fractions of the robot's reach (:func:`robot_reach`) [-].
MARKER_PER_REACH = 0.015
SHAFT_PER_REACH = 0.006
HEAD_PER_REACH = 0.0175
THICKNESS_PER_REACH = 0.005
MARGIN_PER_REACH = 0.1
#: Automatic force scale: the arrow at F_d is this fraction of the reach long [-].
ARROW_AT_FD_PER_REACH = 0.2
#: Force drawn at that length without an F_d (free space, F_d = 0) [N].
ARROW_REFERENCE_FORCE = 10.0

#: Scene paths (under meshcat's root ``/meshcat``).
ROBOT_NODE = "robot"
MARKER_NODE = "ee_marker"
FORCE_NODE = "force"
PATHS_NODE = "paths"


class Scene(SurfaceSlab, CameraFraming):
    """A meshcat scene of one robot (and optionally its contact surface).

    Sizes default to fractions of the robot's reach (:func:`robot_reach`, the sum of its link
    lengths): the marker radius 1.5 %, the slab's margin around the contact points 10 %.

    Args:
        robot: The robot to draw (its URDF visuals; a model without URDF text draws only the
            end-effector marker).
        surface: The contact plane, drawn as a translucent slab; ``None`` for free space.
        zmq_url: Connect to a running meshcat server (``tcp://127.0.0.1:6000``); ``None``
            starts a server on localhost (stopped again by :meth:`close`).
        open_browser: Open the viewer's page in the default web browser.
        timeout: Seconds to wait for the server to start or answer.
        force_scale: Arrow length per newton of contact force [m/N]; ``None``: the arrow at
            ``desired_force`` is 20 % of the reach long.
        desired_force: F_d [N], for the automatic ``force_scale`` and the overlay.
        surface_size: Side of the square slab drawn before any contact point is known [m]
            (default the reach).
        surface_thickness: Thickness of the slab [m] (default 0.5 % of the reach); it lies
            inside the environment.
        surface_margin: Margin of the slab around the contact points [m] (default 10 % of
            the reach).
        marker_radius: Radius of the end-effector marker [m] (default 1.5 % of the reach).
        camera_direction: Direction from the scene's centre to the camera (world axes);
            ``None`` chooses one (perpendicular to the plane of motion of a planar arm,
            across the slide of a 3D one).
        camera: ``{"position": (3,), "target": (3,)}`` in world axes [m] (either may be
            ``None``): a fixed camera instead of the automatic framing (scenario key
            ``viz.camera``).
        q0: Configuration drawn first and framed by the camera; it also gives the non-task
            coordinates of drawn paths. Default ``robot.q0`` (pass the run's initial ``q``).

    Raises:
        ViewerUnavailable: meshcat is not installed, the server did not start, or nothing answers
            at ``zmq_url`` within ``timeout``.
    """

    def __init__(self, robot: RobotModel, surface: Surface | None = None,
                 zmq_url: str | None = None, open_browser: bool = False, timeout: float = 5.0,
                 *, force_scale: float | None = None, desired_force: float | None = None,
                 surface_size: float | None = None, surface_thickness: float | None = None,
                 surface_margin: float | None = None, marker_radius: float | None = None,
                 camera_direction=None, camera: dict | None = None, q0=None):
        self.reach = robot_reach(robot)
        r = self.reach
        fd = float(desired_force) if desired_force else 0.0
        for name, val in (("timeout", timeout), ("force_scale", force_scale),
                          ("surface_size", surface_size),
                          ("surface_thickness", surface_thickness),
                          ("surface_margin", surface_margin),
                          ("marker_radius", marker_radius)):
            if val is None and name != "timeout":
                continue
            if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
                raise ParameterError(name, val, "a positive number")
        self.robot = robot
        self.surface = surface
        self.q0 = np.array(robot.q0 if q0 is None else q0, dtype=float)
        if self.q0.shape != (robot.nq,) or not np.all(np.isfinite(self.q0)):
            raise ParameterError("q0", q0, f"{robot.nq} finite joint positions")
        self.desired_force = fd
        self.force_scale = float(force_scale if force_scale is not None else
                                 ARROW_AT_FD_PER_REACH * r / (fd if fd > 0 else
                                                              ARROW_REFERENCE_FORCE))
        self.surface_size = float(surface_size or r)
        self.surface_thickness = float(surface_thickness or THICKNESS_PER_REACH * r)
        self.surface_margin = float(surface_margin or MARGIN_PER_REACH * r)
        self.marker_radius = float(marker_radius or MARKER_PER_REACH * r)
        self.camera_direction = (None if camera_direction is None
                                 else np.asarray(camera_direction, float))
        self.camera = checked_camera(camera)
        self.surface_rectangle: dict | None = None
        self._contact_points = np.zeros((0, 3))
        self._conn: Connection | None = None
        meshcat, MeshcatVisualizer = import_meshcat()
        import meshcat.animation as mca
        import meshcat.geometry as mg

        self._mg = mg
        self._mca = mca
        self._conn = Connection(meshcat, zmq_url, timeout)
        self._vis = self._conn.visualizer
        try:
            self._viz = MeshcatVisualizer(robot.model, None, visual_model(robot))
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", message=".*get_image.*")
                self._viz.initViewer(viewer=self._vis)
            self._viz.loadViewerModel(rootNodeName=ROBOT_NODE)
            self._setup_pipeline()
            self._base3 = self._frame_position(self.q0)
            self._frame_qs = [self.q0]
            self._grid_hidden = False
            self._contact_shown: bool | None = None
            self._path_points = np.zeros((0, 3))
            self._desired_points = np.zeros((0, 3))
            self._build_scene()
            self.display(self.q0)
            self.frame_camera()
            if open_browser:
                self._vis.open()
        except BaseException:
            self.close()
            raise

    # ------------------------------------------------------------------ server
    @property
    def url(self) -> str:
        """The real web address of the viewer (meshcat may have moved to another port)."""
        return self._conn.url

    @property
    def zmq_url(self) -> str:
        """The ZeroMQ address of the server (pass it to another viewer)."""
        return self._conn.zmq_url

    @property
    def server_proc(self) -> subprocess.Popen | None:
        """The server process this viewer started, or ``None`` when it connected to one."""
        return self._conn.server_proc

    @property
    def visualizer(self):
        """The underlying ``meshcat.Visualizer``."""
        return self._vis

    @property
    def closed(self) -> bool:
        """True after :meth:`close`."""
        return self._conn is None or self._conn.closed

    def close(self) -> None:
        """Close the connection and stop the server this viewer started (idempotent)."""
        if self._conn is not None:
            self._conn.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self.closed else self.url
        return f"{type(self).__name__}({self.robot.source!r}, {state})"

    # ------------------------------------------------------------------ scene
    @locked
    def _setup_pipeline(self) -> None:
        self._conn.open_pipeline()
        viz = self._viz
        self._visual_nodes = []
        for go in viz.visual_model.geometryObjects:
            name = viz.getViewerNodeName(go, pin.GeometryType.VISUAL)
            scale = np.asarray(go.meshScale, float).ravel()
            S = None if np.allclose(scale, 1.0) else np.diag(np.concatenate([scale, [1.0]]))
            self._visual_nodes.append((self._vis[name].path, viz.visual_model.getGeometryId(
                go.name), S))
        self._marker_path = self._vis[MARKER_NODE].path
        self._force_path = self._vis[FORCE_NODE].path

    @locked
    def _frame_position(self, q) -> np.ndarray:
        m, d = self._viz.model, self._viz.data
        pin.forwardKinematics(m, d, np.asarray(q, float))
        return np.array(pin.updateFramePlacement(m, d, self.robot.frame_id).translation)

    def _build_scene(self) -> None:
        mg, vis = self._mg, self._vis
        vis["/Background"].set_property("top_color", BACKGROUND[0])
        vis["/Background"].set_property("bottom_color", BACKGROUND[1])
        self._place_surface()
        vis[MARKER_NODE].set_object(mg.Sphere(self.marker_radius),
                                    mg.MeshLambertMaterial(color=COLOR_MARKER))
        # A unit arrow along +y (three.js convention for cylinders): shaft 0.8, head 0.2;
        # the node "force" is rotated onto the force and scaled along y by its length.
        for state, color in (("free", COLOR_FORCE_FREE), ("contact", COLOR_FORCE_CONTACT)):
            mat = mg.MeshLambertMaterial(color=color)
            base = f"{FORCE_NODE}/{state}"
            vis[base + "/shaft"].set_object(
                mg.Cylinder(0.8, radius=SHAFT_PER_REACH * self.reach), mat)
            vis[base + "/shaft"].set_transform(homogeneous(p=[0.0, 0.4, 0.0]))
            vis[base + "/head"].set_object(
                mg.Cylinder(0.2, radiusTop=0.0, radiusBottom=HEAD_PER_REACH * self.reach), mat)
            vis[base + "/head"].set_transform(homogeneous(p=[0.0, 0.9, 0.0]))
        self._show_contact(False)
        self._conn.send_as("set_property", overlay_command(
            COLOR_KEY, self._vis[OVERLAY_SCRIPT_NODE].path.lower()))
        self.set_readout(0.0, 0.0, self.desired_force, False, "not started")

    @synced
    def set_readout(self, t, f, fd, in_contact, status: str, speed: float | None = None):
        """Set the overlay's readout: one live sample, or a replayed run's series (``speed``
        given: simulated seconds per second of playback). See
        :func:`~vicontrol.viz.overlay.overlay_data` for the arguments."""
        self._vis[OVERLAY_NODE].set_property(
            "vicontrol", overlay_data(t, f, fd, in_contact, status, speed))

    def set_readout_nowait(self, t, f, fd, in_contact, status: str) -> None:
        """:meth:`set_readout` of one live sample, sent without waiting (like
        :meth:`display`)."""
        with self._conn.lock:
            self._conn.send_nowait({"type": "set_property",
                                    "path": self._vis[OVERLAY_NODE].path.lower(),
                                    "property": "vicontrol",
                                    "value": overlay_data(t, f, fd, in_contact, status)})

    def _show_contact(self, in_contact: bool) -> None:
        in_contact = bool(in_contact)
        if self._contact_shown is in_contact:
            return  # meshcat's server keeps every property: send only changes
        self._conn.sync()
        self._vis[f"{FORCE_NODE}/free"].set_property("visible", not in_contact)
        self._vis[f"{FORCE_NODE}/contact"].set_property("visible", in_contact)
        self._contact_shown = in_contact

    def _arrow(self, p, force_world):
        """Transform (rotation and origin, no scale) and length [m] of the force arrow."""
        f = np.zeros(3) if force_world is None else np.asarray(force_world, float)
        n = float(np.linalg.norm(f))
        length = n * self.force_scale
        if not (length > 1e-6 and math.isfinite(length)):
            return homogeneous(p=p), 1e-6
        return homogeneous(rotation_from_to(UNIT_Y, f / n), p), length

    def _embed(self, X) -> np.ndarray:
        """Task positions (N, m) -> world points (N, 3), other coordinates from ``q0``."""
        X = np.asarray(X, float)
        if X.ndim == 1:
            X = X[:, None] if len(self.robot.rows) == 1 else X[None, :]
        if X.ndim != 2 or X.shape[1] != len(self.robot.rows):
            raise ParameterError("task positions", f"array of shape {X.shape}",
                                 f"shape (N, {len(self.robot.rows)}) for task axes "
                                 f"{list(self.robot.task_axes)}")
        P = np.tile(self._base3, (X.shape[0], 1))
        rows = np.asarray(self.robot.rows)
        linear = rows < 3  # the translational task axes; rotation rows are no position
        P[:, rows[linear]] = X[:, linear]
        return P

    def _force_world(self, F_task) -> np.ndarray:
        """The force part of a task-space wrench, in world axes (rotation rows: torques,
        dropped)."""
        f = np.zeros(3)
        rows = np.asarray(self.robot.rows)
        linear = rows < 3
        f[rows[linear]] = np.asarray(F_task, float)[linear]
        return f

    # ------------------------------------------------------------------ drawing
    def display(self, q, force_world=None, in_contact: bool = False) -> None:
        """Draw the robot at ``q``, the marker at its task frame and the force arrow.

        The transforms are sent without waiting for meshcat's replies (a fraction of a
        millisecond per call).

        Args:
            q: Joint positions [rad].
            force_world: Force on the environment, world axes [N] (``None``: no force).
            in_contact: Colours the arrow red when true, grey otherwise.
        """
        q = np.asarray(q, float)
        viz, conn = self._viz, self._conn
        with conn.lock:
            m, d = viz.model, viz.data
            pin.forwardKinematics(m, d, q)
            pin.updateGeometryPlacements(m, d, viz.visual_model, viz.visual_data)
            for path, gid, scale in self._visual_nodes:
                T = viz.visual_data.oMg[gid].homogeneous
                if scale is not None:
                    T = T @ scale
                conn.set_transform_nowait(T, path)
            p = np.array(pin.updateFramePlacement(m, d, self.robot.frame_id).translation)
            conn.set_transform_nowait(homogeneous(p=p), self._marker_path)
            T, length = self._arrow(p, force_world)
            T[:3, :3] = T[:3, :3] @ np.diag([1.0, length, 1.0])
            conn.set_transform_nowait(T, self._force_path)
            self._show_contact(in_contact)

    @synced
    def set_paths(self, X_d=None, X_r=None, max_points: int = 2000) -> None:
        """Draw the desired path ``X_d`` and the reference path ``X_r`` (arrays (N, m), task axes).

        Long paths are subsampled to ``max_points``. The camera follows the paths; so does the
        slab, over the desired path's points on or behind the surface, until
        :meth:`set_contact_points` gives the run's contact points.
        """
        mg = self._mg
        pts = []
        for name, X, color in (("desired", X_d, COLOR_DESIRED),
                               ("reference", X_r, COLOR_REFERENCE)):
            if X is None:
                continue
            P = self._embed(X)
            if P.shape[0] > max_points:
                P = P[np.linspace(0, P.shape[0] - 1, max_points).round().astype(int)]
            P = P[np.all(np.isfinite(P), axis=1)]
            if P.shape[0] < 2:
                continue
            self._vis[f"{PATHS_NODE}/{name}"].set_object(
                mg.Line(mg.PointsGeometry(P.T.astype(np.float32)),
                        mg.LineBasicMaterial(color=color, linewidth=2)))
            pts.append(P)
            if name == "desired":
                self._desired_points = P
        if pts:
            self._path_points = np.vstack(pts)
            self._place_surface()
            self.frame_camera()
