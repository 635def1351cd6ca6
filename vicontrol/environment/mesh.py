"""A convex triangle mesh as the environment, through ``coal`` (the collision library of the
``pin`` wheels).

The signed distance and normal are coal's GJK/EPA distance between the mesh's convex hull and a
point (a sphere of radius 0): positive outside, the normal pointing out of the mesh at the
closest point. The mesh must be convex (every vertex on its convex hull): a non-convex mesh is
refused, naming the mesh, rather than silently replaced by its hull.
"""

from __future__ import annotations

import os

import coal
import numpy as np
import pinocchio as pin

from vicontrol.config.engine import Matrix, Section, Str, Vector
from vicontrol.environment.surface import REFERENCE_POINT, ContactSurface, frozen, vector3
from vicontrol.exceptions import ParameterError

#: Relative tolerance (of the mesh's size) of the convexity check and of GJK/EPA.
CONVEX_TOLERANCE = 1e-7


def _triangles(vertices, faces) -> tuple[np.ndarray, np.ndarray]:
    """``vertices`` (n, 3) [m] and ``faces`` (m, 3) vertex indices, checked."""
    try:
        v = np.array(vertices, dtype=float)
        f = np.array(faces, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError("vertices", vertices, "an (n, 3) array of numbers and (m, 3) "
                             "faces") from None
    if v.ndim != 2 or v.shape[1] != 3 or len(v) < 4 or not np.all(np.isfinite(v)):
        raise ParameterError("vertices", vertices, "an (n, 3) array of finite numbers, n >= 4")
    if (f.ndim != 2 or f.shape[1] != 3 or len(f) < 4 or not np.all(f == np.round(f))
            or f.min() < 0 or f.max() >= len(v)):
        raise ParameterError("faces", faces, f"an (m, 3) array of vertex indices 0..{len(v) - 1}"
                             ", m >= 4")
    return v, f.astype(np.int64)


def load_mesh(path: str) -> tuple[np.ndarray, np.ndarray]:
    """The vertices (n, 3) and faces (m, 3) of a mesh file (STL, OBJ, DAE, ... through coal's
    assimp loader, which reads the coordinates in single precision).

    Raises:
        ParameterError: naming ``file`` (the key of the ``mesh`` surface) when the file is
            missing or cannot be read.
    """
    if not os.path.isfile(path):
        raise ParameterError("file", path, "an existing mesh file (STL, OBJ, ...)")
    try:
        bvh = coal.MeshLoader().load(path)
    except Exception as exc:  # coal raises its own types on unreadable files
        raise ParameterError("file", path, f"a mesh file coal can read ({exc})") from None
    vertices = np.array(bvh.vertices(), dtype=float).reshape(-1, 3)
    faces = np.array([[bvh.tri_indices(k)[i] for i in range(3)] for k in range(bvh.num_tris)],
                     dtype=np.int64).reshape(-1, 3)
    return vertices, faces


class ConvexMesh(ContactSurface):
    """A convex solid bounded by a triangle mesh; the environment is inside it.

    Args:
        vertices: Vertex positions (n, 3) [m], in the mesh's own frame.
        faces: Triangles (m, 3), indices into ``vertices``.
        position: The mesh frame's origin in the world [m]; zero when ``None``.
        rotation: The mesh frame's rotation in the world (3x3); identity when ``None``.
        reference_point: See :data:`~vicontrol.environment.surface.REFERENCE_POINT` [m].

    Raises:
        ParameterError: Bad arrays, or a non-convex mesh (a vertex inside the hull).
    """

    name = "mesh"

    def __init__(self, vertices, faces, position=None, rotation=None, reference_point=None):
        v, f = _triangles(vertices, faces)
        R = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
        t = np.zeros(3) if position is None else vector3("position", position)
        v = v @ R.T + t
        self.vertices, self.faces = frozen(v), frozen(f)
        bvh = coal.BVHModelOBBRSS()
        bvh.beginModel(len(f), len(v))
        bvh.addVertices(v)
        bvh.addTriangles(f)
        bvh.endModel()
        bvh.buildConvexHull(True, "Qt")
        self._hull = bvh.convex
        self._hull_owner = bvh  # the hull is owned by the BVH model: keep it alive
        size = float(np.max(np.ptp(v, axis=0)))
        if not size > 0.0:
            raise ParameterError("vertices", vertices, "a mesh with a non-zero extent")
        self._request = coal.DistanceRequest()
        self._request.enable_signed_distance = True
        self._request.gjk_tolerance = CONVEX_TOLERANCE * size
        self._request.epa_tolerance = CONVEX_TOLERANCE * size
        self._result = coal.DistanceResult()
        self._point = coal.Sphere(0.0)
        self._identity = coal.Transform3s()
        self._at = coal.Transform3s()
        inside = [i for i, x in enumerate(v) if self.signed_distance(x) < -1e-6 * size]
        if inside:
            raise ParameterError("mesh", f"{len(v)} vertices", f"a convex mesh (vertex "
                                 f"{inside[0]} at {v[inside[0]].tolist()} is inside the hull "
                                 "of the others)")
        self._set_reference(reference_point)

    @classmethod
    def from_config(cls, config) -> ConvexMesh:
        """From a validated ``mesh`` section: a ``file`` or ``vertices`` and ``faces``.

        Raises:
            ParameterError: Both or neither of ``file`` and ``vertices``/``faces``; a file
                that is missing or unreadable; a mesh that is not convex, flat or too small
                (named ``file`` with its path when it comes from one, else ``vertices`` or
                ``faces``).
        """
        given = config["file"] is not None, config["vertices"] is not None
        if given[0] == given[1] or (config["vertices"] is None) != (config["faces"] is None):
            raise ParameterError("file", config["file"], "either a mesh file or vertices and "
                                 "faces (not both)")
        if given[0]:
            vertices, faces = load_mesh(os.path.expanduser(config["file"]))
        else:
            vertices, faces = config["vertices"], config["faces"]
        try:
            return cls(vertices, faces, config["position"],
                       pin.rpy.rpyToMatrix(*map(float, config["rpy"])),
                       config["reference_point"])
        except ParameterError as exc:
            if given[0] and exc.name in ("vertices", "faces", "mesh"):
                # what the file holds: the error is about the key that gave it, the path
                allowed = (exc.allowed if exc.name == "mesh"
                           else f"a mesh file whose {exc.name} are {exc.allowed}")
                raise ParameterError("file", config["file"], allowed) from None
            if exc.name == "mesh":  # a convexity failure: about the vertices given
                raise ParameterError("vertices", exc.value, exc.allowed) from None
            raise

    def distance_and_normal(self, p) -> tuple[float, np.ndarray]:
        self._at.setTranslation(np.asarray(p, dtype=float))
        self._result.clear()
        d = coal.distance(self._hull, self._identity, self._point, self._at, self._request,
                          self._result)
        n = np.array(self._result.normal, dtype=float)
        return float(d), n / np.linalg.norm(n)

    def __repr__(self) -> str:
        return f"ConvexMesh({len(self.vertices)} vertices, {len(self.faces)} faces)"


ConvexMesh.SCHEMA = Section({
    "file": Str("a mesh file (STL, OBJ, DAE, ...; relative to the scenario file); or give "
                "vertices and faces", default=None),
    "vertices": Matrix("vertex positions, one row per vertex, in the mesh frame", unit="m",
                       shape=(None, 3), default=None),
    "faces": Matrix("triangles, one row of three vertex indices (0-based) each", unit="-",
                    shape=(None, 3), default=None),
    "position": Vector("origin of the mesh frame in the world", unit="m", length=3,
                       default=[0.0, 0.0, 0.0]),
    "rpy": Vector("roll, pitch, yaw of the mesh frame in the world", unit="rad", length=3,
                  default=[0.0, 0.0, 0.0]),
    "reference_point": REFERENCE_POINT,
}, "convex triangle mesh through coal (the environment is inside it; non-convex is refused)")
