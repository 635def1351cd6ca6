"""A meshcat viewer for vicontrol runs: live view, replay animation and offline HTML export.

The scene holds

* the robot, from the visual geometry of its URDF (``/meshcat/robot/visuals/...``), drawn by
  :class:`pinocchio.visualize.MeshcatVisualizer`;
* the contact surface as a translucent slab whose outer face is the plane
  (``/meshcat/surface``);
* an end-effector marker, a small sphere at the task frame's origin (``/meshcat/ee_marker``);
* the contact force on the environment as an arrow from the contact point, scaled by its
  magnitude (``force_scale`` metres per newton), grey out of contact and red in contact
  (``/meshcat/force/free`` and ``/meshcat/force/contact``);
* the desired and the reference paths as lines (``/meshcat/paths/desired`` and
  ``/meshcat/paths/reference``); task positions are embedded in world 3D with the non-task
  coordinates of the task frame at the robot's reference configuration ``q0``.

The camera looks at the robot and the surface with "up" against gravity (the paper's arm moves in
a vertical x-y plane with gravity along -y, so its y axis is drawn upwards). meshcat's orbit
controls always turn about the world origin with world z up, so :meth:`Viewer.frame_camera` sets
the transform of the content node ``/meshcat`` (turned and shifted: the scene's centre at the
origin, "up" along z); objects added under ``viewer.visualizer`` stay in robot world
coordinates.

meshcat 0.3.2 notes: it moves to the next free port when one is taken (the real address is
:attr:`Viewer.url`); a ``zmq_url`` with nothing behind it makes it wait forever (bounded here by
``timeout``); ``Visualizer.close()`` raises (the server process is terminated here instead).
"""

from __future__ import annotations

import atexit
import functools
import math
import subprocess
import threading
import time
import warnings
import weakref
from pathlib import Path

import numpy as np
import pinocchio as pin

from vicontrol.environment.surface import Surface
from vicontrol.exceptions import ParameterError, RobotLoadError, VicontrolError
from vicontrol.robot.model import RobotModel

#: Vertical field of view of meshcat's default camera [deg] (``PerspectiveCamera(75, ...)``).
CAMERA_FOV_DEG = 75.0
#: Colours (0xRRGGBB).
COLOR_FORCE_FREE = 0x8C8C8C
COLOR_FORCE_CONTACT = 0xFF1A1A
COLOR_SURFACE = 0x4F8FD0
COLOR_MARKER = 0x2CA02C
COLOR_DESIRED = 0x202020
COLOR_REFERENCE = 0xC2185B
#: Background gradient (top, bottom), RGB in [0, 1].
BACKGROUND = ([0.98, 0.98, 0.99], [0.74, 0.77, 0.82])

#: Scene paths (under meshcat's root ``/meshcat``).
ROBOT_NODE = "robot"
SURFACE_NODE = "surface"
MARKER_NODE = "ee_marker"
FORCE_NODE = "force"
PATHS_NODE = "paths"

_SERVER_STOP_TIMEOUT = 3.0


class ViewerUnavailable(VicontrolError):
    """The meshcat viewer cannot be used: meshcat is missing or no server answers."""


def _import_meshcat():
    try:
        import meshcat
        import meshcat.animation
        import meshcat.geometry
    except ImportError as exc:
        raise ViewerUnavailable(
            f"the meshcat viewer needs the meshcat package ({exc}): pip install meshcat"
        ) from None
    try:
        from pinocchio.visualize import MeshcatVisualizer
    except ImportError as exc:  # pragma: no cover - part of pinocchio
        raise ViewerUnavailable(
            f"pinocchio.visualize.MeshcatVisualizer is unavailable ({exc}): pip install meshcat"
        ) from None
    return meshcat, MeshcatVisualizer


def _stop_server(proc, timeout: float = _SERVER_STOP_TIMEOUT) -> None:
    """Terminate a meshcat server process, kill it if it does not stop, and reap it."""
    if proc is None:
        return
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=timeout)
    for pipe in (proc.stdout, proc.stderr, proc.stdin):
        if pipe is not None:
            try:
                pipe.close()
            except OSError:  # pragma: no cover
                pass


def _close_socket(window) -> None:
    sock = getattr(window, "zmq_socket", None)
    if sock is not None:
        try:
            sock.close(linger=0)
        except Exception:  # pragma: no cover - best effort
            pass


def _probe_server(zmq_url: str, timeout: float) -> str | None:
    """Ask a meshcat server at ``zmq_url`` for its web URL; ``None`` when none answers in time."""
    import zmq

    ctx = zmq.Context.instance()
    sock = ctx.socket(zmq.REQ)
    sock.setsockopt(zmq.LINGER, 0)
    try:
        sock.connect(zmq_url)
        sock.send(b"url")
        if not sock.poll(max(1, int(timeout * 1000))):
            return None
        return sock.recv().decode("utf-8")
    except zmq.ZMQError as exc:
        raise ViewerUnavailable(
            f"cannot connect to a meshcat server at {zmq_url!r}: {exc}") from None
    finally:
        sock.close(linger=0)


def _create_visualizer(meshcat, zmq_url: str | None, timeout: float):
    """``meshcat.Visualizer(zmq_url)`` in a daemon thread, bounded by ``timeout`` seconds.

    A visualizer that arrives after the timeout is shut down by the worker thread (no server is
    left behind).
    """
    box: dict = {}
    lock = threading.Lock()

    def work():
        try:
            vis = meshcat.Visualizer(zmq_url=zmq_url)
        except BaseException as exc:  # noqa: BLE001 - reported to the caller
            with lock:
                box["error"] = exc
            return
        with lock:
            box["vis"] = vis
            abandoned = box.get("abandoned", False)
        if abandoned:
            _close_socket(vis.window)
            if zmq_url is None:
                _stop_server(getattr(vis.window, "server_proc", None))

    th = threading.Thread(target=work, name="vicontrol-meshcat-connect", daemon=True)
    th.start()
    th.join(timeout)
    with lock:
        if "vis" in box:
            return box["vis"]
        if "error" in box:
            exc = box["error"]
            what = ("start a meshcat server" if zmq_url is None
                    else f"connect to the meshcat server at {zmq_url}")
            raise ViewerUnavailable(f"could not {what}: {type(exc).__name__}: {exc}") from exc
        box["abandoned"] = True
    if zmq_url is None:
        raise ViewerUnavailable(
            f"the meshcat server did not start within {timeout:g} s (timeout); try a longer "
            "timeout or start one with `meshcat-server` and pass its zmq_url")
    raise ViewerUnavailable(
        f"no meshcat server answered at {zmq_url} within {timeout:g} s (timeout): start one with "
        "`meshcat-server` and pass the zmq_url it prints, or pass zmq_url=None to start one")


def _without_missing_meshes(robot: RobotModel) -> str:
    """The robot's URDF without the visuals whose mesh cannot be found (each one is a warning
    of the robot already, see :func:`vicontrol.robot.urdf_checks.check_urdf`)."""
    import xml.etree.ElementTree as ET

    from vicontrol.robot.urdf_checks import resolve_mesh

    root = ET.fromstring(robot.urdf_xml)
    src = Path(robot.source)
    base_dir = src.parent if src.is_file() else None
    dropped = False
    for link in root.findall("link"):
        for visual in link.findall("visual"):
            mesh = visual.find("geometry/mesh")
            if mesh is None:
                continue
            name = (mesh.get("filename") or "").strip()
            if resolve_mesh(name, robot.package_dirs, base_dir)[0] is None:
                link.remove(visual)
                dropped = True
    return ET.tostring(root, encoding="unicode") if dropped else robot.urdf_xml


def _rotation_from_to(a, b) -> np.ndarray:
    """The smallest rotation taking unit vector ``a`` to unit vector ``b``."""
    a = np.asarray(a, float) / np.linalg.norm(a)
    b = np.asarray(b, float) / np.linalg.norm(b)
    v = np.cross(a, b)
    c = float(a @ b)
    if c < -1.0 + 1e-12:  # opposite: half turn about any axis orthogonal to a
        axis = np.cross(a, [1.0, 0.0, 0.0])
        if np.linalg.norm(axis) < 1e-6:
            axis = np.cross(a, [0.0, 1.0, 0.0])
        axis /= np.linalg.norm(axis)
        return 2.0 * np.outer(axis, axis) - np.eye(3)
    vx = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + vx + vx @ vx / (1.0 + c)


def _homogeneous(R=None, p=None) -> np.ndarray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = p
    return T


def _locked(method):
    """Run a Viewer method holding its lock (the zmq socket and pinocchio data are shared)."""

    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        with self._lock:
            return method(self, *args, **kwargs)

    return wrapper


def _synced(method):
    """A locked Viewer method that waits first for the replies to pipelined commands."""

    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        with self._lock:
            self._sync()
            return method(self, *args, **kwargs)

    return wrapper


_E_Y = np.array([0.0, 1.0, 0.0])


class Viewer:
    """A meshcat scene of one robot (and optionally its contact surface).

    Args:
        robot: The robot to draw (its URDF visuals; a model without URDF text draws only the
            end-effector marker).
        surface: The contact plane, drawn as a translucent slab; ``None`` for free space.
        zmq_url: Connect to a running meshcat server (``tcp://127.0.0.1:6000``); ``None``
            starts a server on localhost (stopped again by :meth:`close`).
        open_browser: Open the viewer's page in the default web browser.
        timeout: Seconds to wait for the server to start or answer.
        force_scale: Arrow length per newton of contact force [m/N].
        surface_size: Side of the square slab [m].
        surface_thickness: Thickness of the slab [m]; it lies inside the environment.
        marker_radius: Radius of the end-effector marker [m].
        camera_direction: Direction from the scene's centre to the camera (world axes);
            ``None`` chooses one (perpendicular to the plane of motion of a planar arm).
        q0: Configuration drawn first and framed by the camera; it also gives the non-task
            coordinates of drawn paths. Default ``robot.q0`` (pass the run's initial ``q``).

    Raises:
        ViewerUnavailable: meshcat is not installed, the server did not start, or nothing answers
            at ``zmq_url`` within ``timeout``.
    """

    def __init__(self, robot: RobotModel, surface: Surface | None = None,
                 zmq_url: str | None = None, open_browser: bool = False, timeout: float = 5.0,
                 *, force_scale: float = 0.01, surface_size: float = 2.0,
                 surface_thickness: float = 0.01, marker_radius: float = 0.05,
                 camera_direction=None, q0=None):
        for name, val in (("timeout", timeout), ("force_scale", force_scale),
                          ("surface_size", surface_size),
                          ("surface_thickness", surface_thickness),
                          ("marker_radius", marker_radius)):
            if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
                raise ParameterError(name, val, "a positive number")
        self.robot = robot
        self.surface = surface
        self.q0 = np.array(robot.q0 if q0 is None else q0, dtype=float)
        if self.q0.shape != (robot.nq,) or not np.all(np.isfinite(self.q0)):
            raise ParameterError("q0", q0, f"{robot.nq} finite joint positions")
        self.force_scale = float(force_scale)
        self.surface_size = float(surface_size)
        self.surface_thickness = float(surface_thickness)
        self.marker_radius = float(marker_radius)
        self.camera_direction = (None if camera_direction is None
                                 else np.asarray(camera_direction, float))
        self._closed = True
        self._owns_server = zmq_url is None
        self._lock = threading.RLock()  # one zmq socket: one thread at a time
        self._timeout = float(timeout)
        self._dealer = None
        self._outstanding = 0
        meshcat, MeshcatVisualizer = _import_meshcat()
        import meshcat.animation as mca
        import meshcat.geometry as mg

        self._mg = mg
        self._mca = mca
        if zmq_url is not None and _probe_server(zmq_url, timeout) is None:
            raise ViewerUnavailable(
                f"no meshcat server answered at {zmq_url} within {timeout:g} s (timeout): start "
                "one with `meshcat-server` and pass the zmq_url it prints, or pass zmq_url=None "
                "to start one")
        self._vis = _create_visualizer(meshcat, zmq_url, timeout)
        self._closed = False
        atexit.register(_close_at_exit, weakref.ref(self))
        try:
            self._viz = MeshcatVisualizer(robot.model, None, self._visual_model())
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
        return self._vis.url()

    @property
    def zmq_url(self) -> str:
        """The ZeroMQ address of the server (pass it to another :class:`Viewer`)."""
        return self._vis.window.zmq_url

    @property
    def server_proc(self) -> subprocess.Popen | None:
        """The server process this viewer started, or ``None`` when it connected to one."""
        return self._vis.window.server_proc if self._owns_server else None

    @property
    def visualizer(self):
        """The underlying ``meshcat.Visualizer``."""
        return self._vis

    @property
    def closed(self) -> bool:
        """True after :meth:`close`."""
        return self._closed

    def close(self) -> None:
        """Close the connection and stop the server this viewer started (idempotent)."""
        with self._lock:
            self._close()

    def _close(self) -> None:
        if self._closed:
            return
        self._closed = True
        if self._dealer is not None:
            self._sync()
            self._dealer.close(linger=0)
        window = self._vis.window
        _close_socket(window)
        if self._owns_server:
            _stop_server(getattr(window, "server_proc", None))

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self._closed else self.url
        return f"Viewer({self.robot.source!r}, {state})"

    # ------------------------------------------------------------------ scene
    def _visual_model(self) -> pin.GeometryModel:
        r = self.robot
        if r.urdf_xml is None:
            return pin.GeometryModel()
        try:
            return pin.buildGeomFromUrdfString(r.model, _without_missing_meshes(r),
                                               pin.GeometryType.VISUAL,
                                               package_dirs=list(r.package_dirs))
        except Exception as exc:  # pinocchio raises ValueError/RuntimeError with C++ text
            raise RobotLoadError(
                f"{r.source}: could not load the visual geometry (searched "
                f"{list(r.package_dirs)} for package:// meshes): {exc}") from None

    @_locked
    def _setup_pipeline(self) -> None:
        import zmq
        from meshcat.commands import SetTransform

        self._SetTransform = SetTransform
        self._outstanding = 0
        self._dealer = zmq.Context.instance().socket(zmq.DEALER)
        self._dealer.setsockopt(zmq.LINGER, 0)
        self._dealer.connect(self._vis.window.zmq_url)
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

    @_locked
    def _frame_position(self, q) -> np.ndarray:
        m, d = self._viz.model, self._viz.data
        pin.forwardKinematics(m, d, np.asarray(q, float))
        return np.array(pin.updateFramePlacement(m, d, self.robot.frame_id).translation)

    def _build_scene(self) -> None:
        mg, vis = self._mg, self._vis
        vis["/Background"].set_property("top_color", BACKGROUND[0])
        vis["/Background"].set_property("bottom_color", BACKGROUND[1])
        if self.surface is not None:
            vis[SURFACE_NODE].set_object(
                mg.Box([self.surface_size, self.surface_size, self.surface_thickness]),
                mg.MeshLambertMaterial(color=COLOR_SURFACE, opacity=0.25, transparent=True))
            self._place_surface()
        vis[MARKER_NODE].set_object(mg.Sphere(self.marker_radius),
                                    mg.MeshLambertMaterial(color=COLOR_MARKER))
        # A unit arrow along +y (three.js convention for cylinders): shaft 0.8, head 0.2;
        # the node "force" is rotated onto the force and scaled along y by its length.
        for state, color in (("free", COLOR_FORCE_FREE), ("contact", COLOR_FORCE_CONTACT)):
            mat = mg.MeshLambertMaterial(color=color)
            base = f"{FORCE_NODE}/{state}"
            vis[base + "/shaft"].set_object(mg.Cylinder(0.8, radius=0.012), mat)
            vis[base + "/shaft"].set_transform(_homogeneous(p=[0.0, 0.4, 0.0]))
            vis[base + "/head"].set_object(
                mg.Cylinder(0.2, radiusTop=0.0, radiusBottom=0.035), mat)
            vis[base + "/head"].set_transform(_homogeneous(p=[0.0, 0.9, 0.0]))
        self._show_contact(False)

    def _place_surface(self) -> None:
        """Put the slab's outer face on the plane, centred near the end effector and paths."""
        s = self.surface
        if s is None:
            return
        if self._path_points.size:
            c = 0.5 * (self._path_points.min(axis=0) + self._path_points.max(axis=0))
        else:
            c = self._base3
        c = c - s.signed_distance(c) * s.normal  # projection on the plane
        R = _rotation_from_to([0.0, 0.0, 1.0], s.normal)
        self._surface_center = c
        self._vis[SURFACE_NODE].set_transform(
            _homogeneous(R, c - 0.5 * self.surface_thickness * s.normal))

    def _show_contact(self, in_contact: bool) -> None:
        in_contact = bool(in_contact)
        if self._contact_shown is in_contact:
            return  # meshcat's server keeps every property: send only changes
        self._sync()
        self._vis[f"{FORCE_NODE}/free"].set_property("visible", not in_contact)
        self._vis[f"{FORCE_NODE}/contact"].set_property("visible", in_contact)
        self._contact_shown = in_contact

    def _arrow(self, p, force_world):
        """Transform (rotation and origin, no scale) and length [m] of the force arrow."""
        f = np.zeros(3) if force_world is None else np.asarray(force_world, float)
        n = float(np.linalg.norm(f))
        length = n * self.force_scale
        if not (length > 1e-6 and math.isfinite(length)):
            return _homogeneous(p=p), 1e-6
        return _homogeneous(_rotation_from_to(_E_Y, f / n), p), length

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
        P[:, self.robot.rows] = X
        return P

    def _force_world(self, F_task) -> np.ndarray:
        f = np.zeros(3)
        f[self.robot.rows] = np.asarray(F_task, float)
        return f

    # ------------------------------------------------------------------ drawing
    def display(self, q, force_world=None, in_contact: bool = False) -> None:
        """Draw the robot at ``q``, the marker at its task frame and the force arrow.

        Args:
            q: Joint positions [rad].
            force_world: Force on the environment, world axes [N] (``None``: no force).
            in_contact: Colours the arrow red when true, grey otherwise.
        """
        q = np.asarray(q, float)
        viz = self._viz
        with self._lock:
            m, d = viz.model, viz.data
            pin.forwardKinematics(m, d, q)
            pin.updateGeometryPlacements(m, d, viz.visual_model, viz.visual_data)
            for path, gid, scale in self._visual_nodes:
                T = viz.visual_data.oMg[gid].homogeneous
                if scale is not None:
                    T = T @ scale
                self._send_nowait(self._SetTransform(T, path))
            p = np.array(pin.updateFramePlacement(m, d, self.robot.frame_id).translation)
            self._send_nowait(self._SetTransform(_homogeneous(p=p), self._marker_path))
            T, length = self._arrow(p, force_world)
            T[:3, :3] = T[:3, :3] @ np.diag([1.0, length, 1.0])
            self._send_nowait(self._SetTransform(T, self._force_path))
            self._show_contact(in_contact)

    # ------------------------------------------------------------------ pipelined sending
    # meshcat's client waits for the server's reply after every command (REQ/REP), about
    # 0.1 ms each. display() instead sends its transforms through a DEALER socket without
    # waiting, and collects the replies later; every other command first waits for them
    # (_sync), so the server always sees the commands in the order they were made.
    def _send_nowait(self, command) -> None:
        import umsgpack

        data = command.lower()
        self._dealer.send_multipart([b"", data["type"].encode("utf-8"),
                                     data["path"].encode("utf-8"), umsgpack.packb(data)])
        self._outstanding += 1
        self._drain(block=self._outstanding > 256)  # back-pressure on a slow server

    def _drain(self, block: bool = False) -> None:
        timeout = 1000 * self._timeout if block else 0
        while self._outstanding and self._dealer.poll(timeout):
            self._dealer.recv_multipart()
            self._outstanding -= 1
            if block and self._outstanding <= 64:
                block, timeout = False, 0

    def _sync(self) -> None:
        """Wait for the replies to every command sent without waiting."""
        if not self._outstanding:
            return
        deadline = time.monotonic() + self._timeout
        while self._outstanding and time.monotonic() < deadline:
            if self._dealer.poll(100):
                self._dealer.recv_multipart()
                self._outstanding -= 1
        self._outstanding = 0

    @_synced
    def set_paths(self, X_d=None, X_r=None, max_points: int = 2000) -> None:
        """Draw the desired path ``X_d`` and the reference path ``X_r`` (arrays (N, m), task axes).

        Long paths are subsampled to ``max_points``. The slab and the camera follow the paths.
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
        if pts:
            self._path_points = np.vstack(pts)
            self._place_surface()
            self.frame_camera()

    @_synced
    def frame_camera(self, direction=None) -> None:
        """Place the camera to see the robot (at ``q0``, or along the run after
        :meth:`animate`), the contact region and the paths.

        Args:
            direction: Direction from the scene's centre to the camera, world axes; default the
                constructor's ``camera_direction`` or an automatic choice.
        """
        m, d = self._viz.model, self._viz.data
        pts = []
        for q in self._frame_qs:
            pts.append(self._frame_position(q))
            pts.extend(np.array(d.oMi[j].translation) for j in range(m.njoints))
        if self.surface is not None:
            pts.append(self._surface_center)
        if self._path_points.size:
            pts.extend(self._path_points[:: max(1, len(self._path_points) // 200)])
        P = np.array(pts)
        center = 0.5 * (P.min(axis=0) + P.max(axis=0))
        radius = max(0.3, float(np.max(np.linalg.norm(P - center, axis=1))))
        g = np.array(m.gravity.linear, float)
        up = -g / np.linalg.norm(g) if np.linalg.norm(g) > 1e-9 else np.array([0.0, 0.0, 1.0])
        if direction is None:
            direction = self.camera_direction
        view = (self._default_view(up) if direction is None
                else np.asarray(direction, float) / np.linalg.norm(direction))
        dist = 1.25 * radius / math.sin(math.radians(CAMERA_FOV_DEG) / 2.0)
        # meshcat's OrbitControls always look at the world origin with "up" world +z (three.js
        # y, undone by the fixed quarter turn of /Cameras/default/rotated); so the content
        # node /meshcat is turned ("up" against gravity onto +z) and shifted (the centre onto
        # the origin), and the camera is placed at `dist` along the turned `view`, in three.js
        # coordinates (x, z, -y).
        R_up = _rotation_from_to(up, [0.0, 0.0, 1.0])
        self._vis.set_transform(_homogeneous(R_up, -R_up @ center))
        cam = R_up @ (dist * view)
        self._vis["/Cameras/default"].set_transform(np.eye(4))
        self._vis["/Cameras/default/rotated/<object>"].set_property(
            "position", [float(cam[0]), float(cam[2]), float(-cam[1])])
        # meshcat's grid would lie at the scene's centre, not on a floor: hide it
        if not self._grid_hidden:
            self._vis["/Grid"].set_property("visible", False)
            self._grid_hidden = True
        # the axes at the robot's world origin
        self._vis["/Axes"].set_transform(_homogeneous(R_up, -R_up @ center))
        self._camera = {"target": center, "position": center + dist * view, "up": up,
                        "scene_transform": _homogeneous(R_up, -R_up @ center)}

    def _default_view(self, up) -> np.ndarray:
        """Perpendicular to a planar arm's plane of motion (or beside the contact), tilted up
        and towards the outer side of the surface."""
        axes = self.robot.task_axes
        n = None if self.surface is None else np.asarray(self.surface.normal, float)
        base = None
        if len(axes) == 2:
            k = [i for i, a in enumerate("xyz") if a not in axes][0]
            base = np.eye(3)[k]
        elif n is not None:
            side = np.cross(up, n)
            if np.linalg.norm(side) > 1e-6:
                base = side / np.linalg.norm(side)
        if base is None or abs(float(base @ up)) > 0.99:
            side = np.cross(up, [1.0, 0.0, 0.0])
            if np.linalg.norm(side) < 1e-6:
                side = np.cross(up, [0.0, 1.0, 0.0])
            base = -side / np.linalg.norm(side) + 0.5 * np.cross(side, up) / np.linalg.norm(side)
        v = base / np.linalg.norm(base) + (0.4 if len(axes) == 3 else 0.25) * up
        if n is not None:
            v = v + 0.35 * n
        return v / np.linalg.norm(v)

    # ------------------------------------------------------------------ replay and export
    @_synced
    def animate(self, result, speed: float = 1.0, fps: int = 30, paths: bool = True):
        """Load the whole run as a meshcat animation (robot, marker, arrow), paused at t = 0.

        The browser's animation controls (play, pause, reset, time) replay it; it is part of
        :meth:`static_html`. The still scene is set to the first sample. (meshcat's time slider
        only moves the scene once "play" has been pressed; from JavaScript:
        ``viewer.animator.play(); viewer.animator.pause(); viewer.animator.seek(t)``.)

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
        F = np.asarray(s["F"], float) if "F" in s else np.zeros((t.size, len(self.robot.rows)))
        contact = np.asarray(s["contact"], bool) if "contact" in s else np.zeros(t.size, bool)
        fps = int(fps)
        n_frames = int(math.floor((t[-1] - t[0]) / speed * fps + 1e-9)) + 1
        times = t[0] + np.arange(n_frames) * speed / fps
        idx = np.clip(np.searchsorted(t, times + 1e-12, side="right") - 1, 0, t.size - 1)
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
                fv[MARKER_NODE].set_transform(_homogeneous(p=p))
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
        if paths and "X_d" in s:
            self.set_paths(s["X_d"], s.get("X_r"))
        else:
            self.frame_camera()
        # the still scene (what the page shows before "play") is the run's first sample
        self.display(q[idx[0]], self._force_world(F[idx[0]]), bool(contact[idx[0]]))
        self._vis.set_animation(anim, play=False)
        return anim

    @_synced
    def static_html(self) -> str:
        """The scene (and its animation) as one self-contained HTML page that works offline."""
        return self._vis.static_html()

    def save_html(self, path) -> Path:
        """Write :meth:`static_html` to ``path`` and return it."""
        path = Path(path)
        path.write_text(self.static_html(), encoding="utf-8")
        return path


def _close_at_exit(ref) -> None:
    viewer = ref()
    if viewer is not None:
        try:
            viewer.close()
        except Exception:  # pragma: no cover - interpreter shutdown
            pass


class LiveView:
    """A throttled ``callback`` for :meth:`Simulator.run`: redraws at most ``rate_hz`` times per
    simulated second.

    Each redraw costs a fraction of a millisecond: :meth:`Viewer.display` sends its updates
    without waiting for meshcat's replies.

    Args:
        viewer: The :class:`Viewer` to draw in.
        rate_hz: Redraws per second of simulated time.
        realtime: Sleep so that simulated time never runs ahead of wall-clock time.
        environment: The :class:`~vicontrol.environment.base.Environment`; when given, the force
            arrow shows its force (velocity from consecutive calls). Without it, the arrow only
            turns red while the task frame is behind ``viewer.surface``.

    Attributes:
        n_calls: Calls so far. ``n_draws``: redraws so far. ``last_q``: the configuration drawn
            last. ``draw_time``: wall seconds spent drawing. ``sleep_time``: wall seconds slept
            for real-time pacing.
    """

    def __init__(self, viewer: Viewer, rate_hz: float = 30.0, realtime: bool = False,
                 environment=None):
        if not (isinstance(rate_hz, (int, float)) and math.isfinite(rate_hz) and rate_hz > 0):
            raise ParameterError("rate_hz", rate_hz, "a positive rate [Hz]")
        self.viewer = viewer
        self.rate_hz = float(rate_hz)
        self.period = 1.0 / self.rate_hz
        self.realtime = bool(realtime)
        self.environment = environment
        self.reset()

    def reset(self) -> None:
        """Forget the previous run (the next call draws and restarts the real-time clock)."""
        self._last_draw = -math.inf
        self._t0 = None
        self._wall0 = 0.0
        self._prev = None
        self.last_q: np.ndarray | None = None
        self.n_calls = 0
        self.n_draws = 0
        self.draw_time = 0.0
        self.sleep_time = 0.0

    def __call__(self, t: float, q) -> None:
        self.n_calls += 1
        if self._t0 is None or t < self._last_draw:
            self._t0, self._wall0 = t, time.perf_counter()
            self._last_draw = -math.inf
        if t - self._last_draw >= self.period * (1.0 - 1e-9):
            w = time.perf_counter()
            self._draw(t, q)
            self._last_draw = t
            self.last_q = np.array(q, float)
            self.n_draws += 1
            self.draw_time += time.perf_counter() - w
        if self.environment is not None:
            self._prev = (t, np.array(q, float))
        if self.realtime:
            ahead = (t - self._t0) - (time.perf_counter() - self._wall0)
            if ahead > 0.0:
                time.sleep(ahead)
                self.sleep_time += ahead

    def _draw(self, t, q) -> None:
        v = self.viewer
        force, in_contact = None, False
        if self.environment is not None:
            p = v._frame_position(q)
            vel = np.zeros(3)
            if self._prev is not None and t > self._prev[0]:
                vel = (p - v._frame_position(self._prev[1])) / (t - self._prev[0])
            c = self.environment.contact(p, vel)
            force, in_contact = -np.asarray(c.force_on_robot, float), bool(c.in_contact)
        elif v.surface is not None:
            in_contact = v.surface.penetration(v._frame_position(q)) > 0.0
        v.display(q, force, in_contact)
