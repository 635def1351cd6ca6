"""Contact surfaces beyond the plane: sphere, cylinder, box and a convex coal mesh.

* distances and normals against analytic values on seeded random points (a mesh of a box
  exactly, an icosphere within its resolution);
* the plane equals the implementation before the surfaces were generalised, bit for bit;
* the contract of every registered surface: never NaN, unit normals, a 1-Lipschitz signed
  distance whose finite differences are the normal away from edges;
* the plant's contact force acts along the outward normal and never pulls;
* a ball-ended tool tip (``environment.tool_radius``): its clearance is coal's distance between
  the ball and the solid, its depth that of the grown solid.
"""

from __future__ import annotations

import json
import math

import coal
import numpy as np
import pinocchio as pin
import pytest

import vicontrol as vc
from vicontrol.disturbance import NoDisturbance
from vicontrol.environment import (
    SURFACES,
    Box,
    ContactSurface,
    ConvexMesh,
    Cylinder,
    Duffing,
    Environment,
    LinearSpringDamper,
    Sphere,
    Surface,
)
from vicontrol.environment.mesh import load_mesh
from vicontrol.exceptions import ConfigError, ParameterError
from vicontrol.robot.model import RobotModel
from vicontrol.simulation.plant import Plant

N_POINTS = 400
ROTATION = pin.rpy.rpyToMatrix(0.3, -0.5, 1.1)


def _points(seed: int, n: int = N_POINTS, scale: float = 1.0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-scale, scale, (n, 3))


# --- analytic references -----------------------------------------------------------------------


def _box_reference(p, centre, half, R):
    """Closest point and signed distance of a box by clamping (outside) or the nearest face."""
    local = R.T @ (p - centre)
    clamped = np.clip(local, -half, half)
    if np.any(clamped != local):
        return float(np.linalg.norm(local - clamped)), centre + R @ clamped
    gaps = half - np.abs(local)
    k = int(np.argmin(gaps))
    on_face = local.copy()
    on_face[k] = math.copysign(half[k], local[k])
    return -float(gaps[k]), centre + R @ on_face


def _cylinder_reference(p, centre, axis, radius, length):
    """Signed distance of a capped cylinder from its 2-D (radial, axial) profile."""
    r = p - centre
    along = float(r @ axis)
    rho = float(np.linalg.norm(r - along * axis))
    dr, da = rho - radius, abs(along) - 0.5 * length
    return math.hypot(max(dr, 0.0), max(da, 0.0)) + min(max(dr, da), 0.0)


def test_sphere_against_analytic():
    s = Sphere([0.1, -0.2, 0.3], 0.25)
    for p in _points(1):
        d, n = s.distance_and_normal(p)
        r = p - s.centre
        assert d == pytest.approx(np.linalg.norm(r) - 0.25, abs=1e-15)
        np.testing.assert_allclose(n, r / np.linalg.norm(r), atol=1e-15)
        np.testing.assert_allclose(s.closest_point(p), s.centre + 0.25 * n, atol=1e-15)


@pytest.mark.parametrize("length", [None, 0.6])
def test_cylinder_against_analytic(length):
    axis = ROTATION[:, 2]
    c = Cylinder([0.0, 0.1, -0.1], axis * 3.0, 0.3, length)
    for p in _points(2):
        d, n = c.distance_and_normal(p)
        if length is None:
            r = p - c.centre
            radial = r - (r @ axis) * axis
            assert d == pytest.approx(np.linalg.norm(radial) - 0.3, abs=1e-14)
            np.testing.assert_allclose(n, radial / np.linalg.norm(radial), atol=1e-12)
        else:
            assert d == pytest.approx(_cylinder_reference(p, c.centre, axis, 0.3, length),
                                      abs=1e-14)
        assert _cylinder_reference(c.closest_point(p), c.centre, axis, 0.3,
                                   length or 1e9) == pytest.approx(0.0, abs=1e-12)


def test_box_against_analytic():
    half = np.array([0.3, 0.2, 0.1])
    b = Box([0.2, 0.0, -0.1], half, ROTATION)
    for p in _points(3, scale=0.6):
        d, n = b.distance_and_normal(p)
        d_ref, closest = _box_reference(p, b.centre, half, ROTATION)
        assert d == pytest.approx(d_ref, abs=1e-14)
        np.testing.assert_allclose(b.closest_point(p), closest, atol=1e-13)


def _box_mesh(half):
    v = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float) * half
    f = [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1], [2, 3, 7], [2, 7, 6],
         [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
    return v, np.array(f)


def _icosphere(subdivisions: int):
    """Unit icosphere: vertices on the sphere, faces outward."""
    g = (1.0 + 5.0**0.5) / 2.0
    v = [[-1, g, 0], [1, g, 0], [-1, -g, 0], [1, -g, 0], [0, -1, g], [0, 1, g], [0, -1, -g],
         [0, 1, -g], [g, 0, -1], [g, 0, 1], [-g, 0, -1], [-g, 0, 1]]
    f = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
         [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
         [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]
    v = [np.array(x, float) / np.linalg.norm(x) for x in v]
    mid: dict[tuple[int, int], int] = {}  # edge -> its midpoint's vertex (edges never repeat)

    def middle(a, b):
        key = (min(a, b), max(a, b))
        if key not in mid:
            m = v[a] + v[b]
            v.append(m / np.linalg.norm(m))
            mid[key] = len(v) - 1
        return mid[key]

    for _ in range(subdivisions):
        faces = []
        for a, b, c in f:
            ab, bc, ca = middle(a, b), middle(b, c), middle(c, a)
            faces += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
        f = faces
    return np.array(v), np.array(f)


def test_box_mesh_equals_the_analytic_box():
    half = np.array([0.3, 0.2, 0.1])
    centre = np.array([0.2, 0.0, -0.1])
    v, f = _box_mesh(half)
    mesh = ConvexMesh(v, f, centre, ROTATION)
    box = Box(centre, half, ROTATION)
    for p in _points(4, scale=0.6):
        dm, nm = mesh.distance_and_normal(p)
        db, nb = box.distance_and_normal(p)
        assert dm == pytest.approx(db, abs=1e-9)
        np.testing.assert_allclose(mesh.closest_point(p), box.closest_point(p), atol=1e-8)


def test_icosphere_mesh_matches_the_sphere_within_its_resolution():
    v, f = _icosphere(3)
    radius, centre = 0.2, np.array([0.5, 0.0, 0.3])
    mesh = ConvexMesh(v * radius, f, centre)
    sphere = Sphere(centre, radius)
    tri = v[f]  # the deepest gap between the sphere and a facet: its plane's distance
    inradius = np.min(np.abs(np.einsum("ij,ij->i", np.cross(tri[:, 1] - tri[:, 0],
                                                               tri[:, 2] - tri[:, 0]),
                                       tri[:, 0])) / np.linalg.norm(
        np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1))
    gap = radius * (1.0 - inradius)
    edge = max(np.linalg.norm(tri[:, 1] - tri[:, 0], axis=1)) * radius
    for p in centre + _points(5, scale=0.4):
        dm, nm = mesh.distance_and_normal(p)
        ds, ns = sphere.distance_and_normal(p)
        assert ds - 1e-9 <= dm <= ds + gap + 1e-9  # the mesh is inscribed in the sphere
        if abs(ds) > edge:  # far enough for the facet's normal to be the sphere's
            assert math.degrees(math.acos(min(1.0, nm @ ns))) < 2.0 * math.degrees(edge / radius)


def test_mesh_from_an_obj_file(tmp_path):
    v, f = _box_mesh(np.array([0.1, 0.2, 0.3]))
    path = tmp_path / "box.obj"
    path.write_text("".join(f"v {a} {b} {c}\n" for a, b, c in v)
                    + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in f), encoding="utf-8")
    vertices, faces = load_mesh(str(path))
    assert len(vertices) == 8 and len(faces) == 12
    env = _env_from({"type": "mesh", "file": str(path), "position": [1.0, 0.0, 0.0]})
    # assimp reads the file in single precision
    assert env.surface.signed_distance([1.0, 0.0, 0.5]) == pytest.approx(0.2, abs=1e-7)


def test_non_convex_mesh_is_refused():
    v, f = _box_mesh(np.array([0.5, 0.5, 0.5]))
    v = np.vstack([v, [0.0, 0.0, 0.2]])  # a vertex inside the hull
    f = np.vstack([f, [[8, 0, 1]]])
    with pytest.raises(ParameterError, match="convex mesh"):
        ConvexMesh(v, f)


# --- the plane is the one of before ----------------------------------------------------------


class _PlaneBefore:
    """The plane's arithmetic before ContactSurface (copied from the previous surface.py)."""

    def __init__(self, point, normal):
        n = np.array(normal, dtype=float)
        n = n / math.sqrt(float(n @ n))
        self.point, self.normal = np.array(point, dtype=float), n
        self._p, self._n = tuple(float(c) for c in self.point), tuple(float(c) for c in n)

    def signed_distance(self, p):
        (px, py, pz), (nx, ny, nz) = self._p, self._n
        return float((p[0] - px) * nx + (p[1] - py) * ny + (p[2] - pz) * nz)

    def penetration(self, p):
        d = -self.signed_distance(p)
        return d if d > 0.0 else 0.0

    def penetration_rate(self, v):
        nx, ny, nz = self._n
        return float(-(v[0] * nx + v[1] * ny + v[2] * nz))


def test_plane_equals_the_plane_before_bit_for_bit():
    rng = np.random.default_rng(6)
    model = Duffing(300.0, 1e5)
    for _ in range(20):
        point, normal = rng.normal(size=3), rng.normal(size=3) * rng.uniform(0.1, 10.0)
        new, old = Surface(point, normal), _PlaneBefore(point, normal)
        assert new.point.tobytes() == old.point.tobytes()
        assert new.normal.tobytes() == old.normal.tobytes()
        env = Environment(new, model)
        for p, v in zip(rng.normal(size=(50, 3)), rng.normal(size=(50, 3)), strict=True):
            assert new.signed_distance(p) == old.signed_distance(p)
            assert new.penetration(p) == old.penetration(p)
            assert new.penetration_rate(v) == old.penetration_rate(v)
            assert new.penetration_rate(v, p) == old.penetration_rate(v)
            state = env.contact(p, v)
            depth, rate = old.penetration(p), old.penetration_rate(v)
            f = model.force(depth, rate)
            assert (state.depth, state.depth_rate, state.force) == (depth, rate, f)
            assert (state.force_on_robot == f * old.normal).all()


def test_a_plane_without_type_stays_a_plane():
    env = _env_from({"point": [1.0, 0.0, 0.0], "normal": [-2.0, 0.0, 0.0]})
    assert type(env.surface) is Surface
    assert env.surface.normal.tolist() == [-1.0, 0.0, 0.0]


# --- the contract of every registered surface ----------------------------------------------------


def _examples() -> dict[str, ContactSurface]:
    v, f = _icosphere(2)
    return {
        "plane": Surface([0.1, 0.2, 0.3], [1.0, -2.0, 0.5]),
        "sphere": Sphere([0.1, 0.0, 0.0], 0.3),
        "cylinder": Cylinder([0.0, 0.1, 0.0], [1.0, 1.0, 0.0], 0.25, 0.5),
        "box": Box([0.0, 0.0, 0.1], [0.3, 0.2, 0.25], ROTATION),
        "mesh": ConvexMesh(v * 0.3, f, [0.0, 0.05, 0.0]),
    }


EXAMPLES = _examples()


def test_every_registered_surface_has_an_example():
    assert sorted(EXAMPLES) == sorted(SURFACES)
    for name, surface in EXAMPLES.items():
        assert isinstance(surface, SURFACES[name]) and surface.name == name


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_surface_contract(name):
    s = EXAMPLES[name]
    h = 1e-6
    smooth = 0
    points = _points(7, n=200, scale=0.6)
    for p in points:
        d, n = s.distance_and_normal(p)
        assert math.isfinite(d) and np.all(np.isfinite(n)) and isinstance(d, float)
        assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-12)
        assert s.signed_distance(p) == d and (s.normal_at(p) == n).all()
        assert s.penetration(p) == max(0.0, -d)
        # continuity: the signed distance is 1-Lipschitz
        q = p + np.random.default_rng(int(1e6 * abs(p[0]))).normal(size=3) * 1e-3
        assert abs(s.signed_distance(q) - d) <= np.linalg.norm(q - p) * (1 + 1e-6) + 1e-9
        # the closest point is on the surface, along the normal
        c = s.closest_point(p)
        assert abs(s.signed_distance(c)) < 1e-8
        # finite differences equal the normal where the normal does not change nearby
        steps = np.eye(3) * h
        near = [s.normal_at(p + e) for e in steps] + [s.normal_at(p - e) for e in steps]
        if all(np.allclose(m, n, atol=1e-6) for m in near):
            smooth += 1
            grad = [(s.signed_distance(p + e) - s.signed_distance(p - e)) / (2 * h)
                    for e in steps]
            np.testing.assert_allclose(grad, n, atol=1e-6 if name != "mesh" else 1e-4)
            assert s.penetration_rate(n, p) == pytest.approx(-1.0, abs=1e-12)
    assert smooth >= len(points) // 2


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_reference_tangent_plane(name):
    s = EXAMPLES[name]
    assert np.linalg.norm(s.normal) == pytest.approx(1.0, abs=1e-12)
    assert abs(s.signed_distance(s.point)) < 1e-8
    near = np.array([0.9, -0.4, 0.7])
    plane = s.tangent_plane(near)
    np.testing.assert_allclose(plane.normal, s.normal_at(near), atol=1e-12)
    assert abs(plane.signed_distance(s.closest_point(near))) < 1e-12  # it touches there


def test_reference_point_sets_the_generators_direction():
    s = Sphere([0.0, 0.0, 0.0], 0.5, reference_point=[0.0, 0.0, 2.0])
    np.testing.assert_allclose(s.normal, [0.0, 0.0, 1.0])
    np.testing.assert_allclose(s.point, [0.0, 0.0, 0.5])
    env = Environment(s, LinearSpringDamper(1000.0))
    np.testing.assert_allclose(env.force_direction([0, 1, 2]), [0.0, 0.0, -1.0])
    assert env.surface_offset([0, 1, 2]) == pytest.approx(-0.5)
    np.testing.assert_allclose(env.force_direction([0, 1, 2], near=[3.0, 0.0, 0.0]),
                               [-1.0, 0.0, 0.0])
    assert env.surface_offset([0, 1, 2], near=[3.0, 0.0, 0.0]) == pytest.approx(-0.5)


def _env_from(surface: dict) -> Environment:
    from vicontrol.config.engine import validate
    from vicontrol.environment import SCHEMA

    return Environment.from_config(validate({"surface": surface}, SCHEMA))


@pytest.mark.parametrize("surface, key", [
    ({"type": "sphere", "centre": [0, 0, 0], "radius": -1.0}, "surface.radius"),
    ({"type": "cylinder", "centre": [0, 0, 0], "axis": [0, 0, 0], "radius": 1.0},
     "surface.axis"),
    ({"type": "box", "centre": [0, 0, 0], "half_extents": [1, 1]}, "surface.half_extents"),
    ({"type": "mesh"}, "surface.file"),
    ({"type": "torus"}, "surface.type"),
])
def test_bad_surfaces_name_the_key(surface, key):
    with pytest.raises(ConfigError) as err:
        _env_from(surface)
    assert key in str(err.value)


# --- the plant's contact ---------------------------------------------------------------------


def _prismatic(name, parent, child, axis):
    return (f'<joint name="{name}" type="prismatic"><parent link="{parent}"/>'
            f'<child link="{child}"/><axis xyz="{axis}"/>'
            '<limit lower="-5" upper="5" effort="100" velocity="10"/></joint>')


POINT_MASS = ('<robot name="point_mass"><link name="base"/><link name="lx"/><link name="ly"/>'
              '<link name="mass"><inertial><mass value="2.0"/><inertia ixx="1e-3" iyy="1e-3" '
              'izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>'
              + _prismatic("x", "base", "lx", "1 0 0") + _prismatic("y", "lx", "ly", "0 1 0")
              + _prismatic("z", "ly", "mass", "0 0 1") + "</robot>")


@pytest.mark.parametrize("name", ["sphere", "cylinder", "box", "mesh"])
def test_point_mass_feels_the_force_along_the_outward_normal(name):
    robot = RobotModel.from_urdf_string(POINT_MASS, "mass", ("x", "y", "z"), [0.0, 0.0, 0.0])
    surface = EXAMPLES[name]
    model = LinearSpringDamper(2000.0, 30.0)
    plant = Plant(robot, Environment(surface, model), NoDisturbance(), 1e-3, "rk4")
    rng = np.random.default_rng(8)
    pushed = 0
    for p in _points(9, n=100, scale=0.5):
        v = rng.normal(size=3)
        d, n = surface.distance_and_normal(p)
        depth, force = plant.contact(p, v)
        a = plant.acceleration(p, v, np.zeros(3))  # world acceleration of the 2 kg mass
        assert force >= 0.0
        if d >= 0.0:
            assert (depth, force) == (0.0, 0.0) and not a.any()
            continue
        assert depth == pytest.approx(-d, abs=1e-15)
        assert force == pytest.approx(model.force(-d, -(n @ v)), rel=1e-12)
        np.testing.assert_allclose(a, force * n / 2.0, atol=1e-9 * max(1.0, force))
        np.testing.assert_allclose(plant.contact_normal(p, v), n, atol=1e-12)
        pushed += force > 0.0
    assert pushed >= 5


def test_paper_arm_pressing_on_a_sphere_is_pushed_along_the_normal(paper_true):
    robot = paper_true
    q = np.array([0.3, 0.9])
    p = robot.frame_position(q)
    # a ball whose surface passes 5 mm beyond the tool, seen from a tilted direction
    n_true = np.array([-math.cos(0.4), -math.sin(0.4), 0.0])
    ball = Sphere(p - (0.3 - 0.005) * n_true, 0.3)
    plant = Plant(robot, Environment(ball, Duffing(8.0, 6e5)), NoDisturbance(), 1e-3, "rk4")
    free = Plant(robot, None, NoDisturbance(), 1e-3, "rk4")
    v = np.zeros(robot.nv)
    depth, force = plant.contact(q, v)
    assert depth == pytest.approx(0.005, abs=1e-12) and force > 0.0
    tau_contact = pin.crba(robot.model, robot.model.createData(), q) @ (
        plant.acceleration(q, v, np.zeros(2)) - free.acceleration(q, v, np.zeros(2)))
    J = pin.computeFrameJacobian(robot.model, robot.model.createData(), q, robot.frame_id,
                                 pin.LOCAL_WORLD_ALIGNED)[:3]
    np.testing.assert_allclose(tau_contact, J.T @ (force * n_true), rtol=1e-9, atol=1e-9)


def test_panda_on_a_ball_reaches_the_force():
    """The shipped scenario, first 1.5 s: the force within 6 % of F_d at the end of the hold
    (the full run: 1.25 % steady-state error)."""
    scenario = vc.load_scenario("configs/arms/panda/sphere.yaml")
    scenario.config["simulation"]["duration"] = 1.5
    result = vc.simulate(scenario)
    assert result.metrics["status"] == "completed"
    f = np.asarray(result["force_normal"])
    assert abs(np.mean(f[-200:]) - 10.0) <= 0.6


def test_a_run_on_a_sphere_replays_with_its_sphere(tmp_path):
    """The replay reads the surface by its type (a sphere here), not as a plane."""
    import vicontrol as vc
    from vicontrol.environment import Sphere
    from vicontrol.runner import write_run
    from vicontrol.viz.replay import load_run_scene

    from .helpers import ARMS

    sc = vc.load_scenario(ARMS / "panda" / "sphere.yaml").with_overrides(
        {"simulation.duration": 0.05, "outputs.plots": False})
    folder = write_run(vc.simulate(sc), sc, tmp_path / "run")
    _, _, surface = load_run_scene(folder)
    assert isinstance(surface, Sphere)
    assert surface.radius == sc.config["environment"]["surface"]["radius"]


def test_a_mesh_file_is_read_relative_to_the_scenario_that_names_it(tmp_path, monkeypatch):
    """environment.surface.file resolves against the scenario file's folder, like robot.urdf,
    so a scenario runs from any working directory."""
    import vicontrol as vc
    from vicontrol.environment import ConvexMesh

    from .helpers import ARMS

    folder = tmp_path / "scene"
    folder.mkdir()
    corners = [(x, y, z) for x in (-0.1, 0.1) for y in (-0.1, 0.1) for z in (-0.1, 0.1)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    obj = "".join(f"v {x} {y} {z}\n" for x, y, z in corners)
    obj += "".join(f"f {a + 1} {b + 1} {c + 1}\nf {a + 1} {c + 1} {d + 1}\n"
                   for a, b, c, d in quads)
    (folder / "cube.obj").write_text(obj)
    (folder / "on_cube.yaml").write_text(
        f"extends: {ARMS / 'panda' / 'sphere.yaml'}\n"
        "environment:\n  surface: {type: mesh, file: cube.obj, position: [0.5, 0.0, 0.2]}\n")
    monkeypatch.chdir(tmp_path)  # not the scenario's folder
    sc = vc.load_scenario(folder / "on_cube.yaml")
    assert sc.config["environment"]["surface"]["file"] == str(folder / "cube.obj")
    surface = vc.environment.surface_from_config(sc.config["environment"]["surface"])
    assert isinstance(surface, ConvexMesh) and len(surface.vertices) == 8
    # the run folder keeps the mesh in inputs/ (digested), and the replay uses that copy, also
    # when the file the scenario names was edited or is gone
    from vicontrol.runner import write_run
    from vicontrol.viz.replay import load_run_scene

    sc = sc.with_overrides({"simulation.duration": 0.05, "outputs.plots": False})
    run = write_run(vc.simulate(sc), sc, tmp_path / "run")
    assert (run / "inputs" / "cube.obj").read_text() == (folder / "cube.obj").read_text()
    assert "inputs/cube.obj" in json.loads((run / "run.json").read_text())["files"]
    (folder / "cube.obj").write_text(obj.replace("0.1", "0.3"))  # edited after the run
    _, _, kept = load_run_scene(run)
    np.testing.assert_array_equal(kept.vertices, surface.vertices)
    (folder / "cube.obj").unlink()
    _, _, kept = load_run_scene(run)
    np.testing.assert_array_equal(kept.vertices, surface.vertices)


def test_curved_surfaces_are_drawn_as_they_are():
    """The viewer's geometry of each solid: its shape, size and placement (a plane: None)."""
    import meshcat.geometry as mg

    from vicontrol.environment import Box, Cylinder, Sphere, Surface
    from vicontrol.viz.slab import solid_geometry

    geometry, T = solid_geometry(Sphere([0.5, 0.0, 0.2], 0.2), mg, 1.4)
    assert isinstance(geometry, mg.Sphere) and geometry.radius == 0.2
    np.testing.assert_allclose(T[:3, 3], [0.5, 0.0, 0.2])
    geometry, T = solid_geometry(Cylinder([0, 0, 0], [1.0, 0, 0], 0.1, 0.4), mg, 1.4)
    assert isinstance(geometry, mg.Cylinder) and (geometry.height, geometry.radiusTop) == (0.4, 0.1)
    np.testing.assert_allclose(T[:3, :3] @ [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], atol=1e-12)
    geometry, _ = solid_geometry(Box([0, 0, 0], [0.1, 0.2, 0.3]), mg, 1.4)
    assert isinstance(geometry, mg.Box) and list(geometry.lengths) == [0.2, 0.4, 0.6]
    assert solid_geometry(Surface([1, 0, 0], [-1, 0, 0]), mg, 1.4) is None


def test_a_sphere_run_replays_offline_with_the_sphere(tmp_path):
    import vicontrol as vc
    from vicontrol.cli import main
    from vicontrol.runner import write_run

    from .helpers import ARMS

    sc = vc.load_scenario(ARMS / "panda" / "sphere.yaml").with_overrides(
        {"simulation.duration": 0.05, "outputs.plots": False})
    folder = write_run(vc.simulate(sc), sc, tmp_path / "run")
    html = tmp_path / "replay.html"
    assert main(["view", str(folder), "--html", str(html)]) == 0
    assert "SphereGeometry" in html.read_text(encoding="utf-8")


# --- a ball-ended tool tip ---------------------------------------------------------------------

TIP = 0.02  # tool tip radius [m]


def _coal_shape(name):
    """coal's own shape and placement for the analytic examples (an independent distance)."""
    s = EXAMPLES[name]
    if name == "sphere":
        return coal.Sphere(s.radius), pin.SE3(np.eye(3), s.centre)
    if name == "box":
        return coal.Box(*(2.0 * s.half_extents)), pin.SE3(s.rotation, s.centre)
    # the capped cylinder: coal's axis is its local z
    z = s.axis
    x = np.cross(z, [0.0, 0.0, 1.0]) if abs(z[2]) < 0.9 else np.cross(z, [1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    R = np.column_stack([x, np.cross(z, x), z])
    return coal.Cylinder(s.radius, s.length), pin.SE3(R, s.centre)


@pytest.mark.parametrize("name", ["sphere", "cylinder", "box"])
def test_tool_tip_ball_against_coal_distance_between_the_ball_and_the_solid(name):
    """The clearance of a ball of radius TIP at p from the solid: coal's GJK distance between
    the two shapes, the environment's ``-depth`` (positive distances only: outside the grown
    solid the depth is 0, inside it is the overlap)."""
    shape, placement = _coal_shape(name)
    ball = coal.Sphere(TIP)
    env = Environment(EXAMPLES[name], LinearSpringDamper(1000.0, 0.0), tool_radius=TIP)
    checked = overlapping = 0
    for p in _points(12, scale=0.6):
        signed = EXAMPLES[name].signed_distance(p)
        if signed <= 0.0:
            continue
        result = coal.DistanceResult()
        gap = coal.distance(shape, coal.Transform3s(placement.rotation, placement.translation),
                            ball, coal.Transform3s(np.eye(3), p), coal.DistanceRequest(), result)
        state = env.contact(p, np.zeros(3))
        if gap > 1e-6:
            assert state.depth == 0.0 and state.force == 0.0
            assert signed - TIP == pytest.approx(gap, abs=1e-7)
            checked += 1
        elif signed < TIP - 1e-6:  # the ball overlaps the solid, its centre is outside
            assert state.depth == pytest.approx(TIP - signed, abs=1e-15)
            np.testing.assert_allclose(state.normal, EXAMPLES[name].normal_at(p), atol=1e-15)
            overlapping += 1
    assert checked > 50 and overlapping > 0


def test_tool_tip_on_a_sphere_is_the_grown_sphere_and_moves_the_generators_plane():
    model = LinearSpringDamper(1000.0, 10.0)
    tip = Environment(Sphere([0.1, 0.0, 0.0], 0.3, [0.1, 0.0, 1.0]), model, tool_radius=TIP)
    grown = Environment(Sphere([0.1, 0.0, 0.0], 0.3 + TIP, [0.1, 0.0, 1.0]), model)
    rng = np.random.default_rng(13)
    for p in [0.1, 0.0, 0.0] + _points(14, n=50, scale=0.4):
        v = rng.normal(size=3)
        a, b = tip.contact(p, v), grown.contact(p, v)
        assert a.depth == pytest.approx(b.depth, abs=1e-15)
        assert a.force == pytest.approx(b.force, abs=1e-12)
    rows = [0, 1, 2]
    assert tip.surface_offset(rows) == pytest.approx(grown.surface_offset(rows), abs=1e-15)
    assert tip.surface_offset(rows) == pytest.approx(-0.32, abs=1e-15)  # d = -z, top at 0.32
    np.testing.assert_array_equal(tip.force_direction(rows), grown.force_direction(rows))


def test_tool_tip_in_a_scenario_presses_with_the_ball():
    """The plant and the generator see the tip: the Kinova's press with a 1 cm ball ends with
    the ball's centre 1 cm further out along the normal, at the same force. The hold before the
    slide is stretched to 2.5 s so the force (ramped in over 0.4 s) has settled at 2 s."""
    base = vc.load_scenario("configs/arms/kinova/impedance.yaml").with_overrides(
        {"simulation.duration": 2.0, "desired.motion.times": [0.0, 0.8, 2.5, 4.5, 5.5]})
    assert base.config["environment"]["tool_radius"] == 0.0  # the default: a point
    point, ball = (vc.simulate(base.with_overrides({"environment.tool_radius": r}))
                   for r in (0.0, 0.01))
    f_point, f_ball = (np.mean(r["force_normal"][-100:]) for r in (point, ball))
    assert point.status == ball.status == "completed"
    assert f_point == pytest.approx(10.0, abs=0.5) and f_ball == pytest.approx(f_point, abs=0.15)
    y_point, y_ball = (np.mean(r["X"][-100:, 1]) for r in (point, ball))
    assert y_ball - y_point == pytest.approx(0.01, abs=1e-3)
    depth = np.asarray(ball["depth"][-100:])
    np.testing.assert_allclose(depth, np.asarray(point["depth"][-100:]), atol=1e-3)
    with pytest.raises(ConfigError, match="environment.tool_radius"):
        base.with_overrides({"environment.tool_radius": -0.01})


@pytest.mark.parametrize("engine", ["compiled", "python"])
def test_a_fixed_force_direction_on_a_ball_records_the_true_force(engine):
    """``follow_normal: false`` on the Panda's ball: the plant pushes along the local normal,
    so the recorded true force (``force_task``) lies along that normal, at the tool's closest
    surface point, while ``force_normal`` (and the perfect sensor's reading the controller
    uses) is its component along the run's fixed force direction. Sliding over the ball tilts
    the two apart (they were once recorded as the same vector)."""
    sc = vc.load_scenario("configs/arms/panda/sphere.yaml").with_overrides(
        {"simulation.engine": engine, "simulation.duration": 4.0})
    sim = sc.build()
    r = sim.run()
    assert r.meta["engine"] == engine
    env, plant = sim.environment, sim.plant
    reference = np.asarray(env.surface.normal, float)  # the fixed direction is -reference
    k = int(np.flatnonzero(r["in_contact"])[-1])  # late in the slide: the normal has turned
    p = plant.frame_position(r["q"][k])
    _, local = env.tip_distance_and_normal(p)
    tilt = math.degrees(math.acos(float(local @ reference)))
    assert tilt > 10.0
    force = r["force_task"][k]  # task axes x, y, z: the world force on the environment
    np.testing.assert_allclose(force / np.linalg.norm(force), -local, atol=1e-12)
    assert r["force_normal"][k] == pytest.approx(float(-(reference @ force)), rel=1e-12)
    assert r["force_normal"][k] < np.linalg.norm(force) * math.cos(math.radians(tilt - 1.0))
    assert np.all(r["force_normal"] >= 0.0)
    # a noisy sensor measures the whole force; the controller reads its part along the fixed
    # direction
    noisy = sc.with_overrides({"sensing.noise_std": 0.2, "sensing.seed": 4}).build().run()
    assert noisy.meta["engine"] == engine
    touching = np.flatnonzero(noisy["in_contact"])
    measured = noisy["force_task_measured"][touching]
    assert np.max(np.abs(measured - noisy["force_task"][touching])) > 0.05  # the noise
    np.testing.assert_allclose(noisy["force_normal_measured"][touching],
                               -(measured @ reference), rtol=1e-12, atol=1e-12)


def test_a_bad_mesh_file_is_named_by_its_path(tmp_path):
    """A file whose contents make no convex solid (a flat square: no extent along its
    normal) is reported at ``file`` with the path, not at ``vertices`` with the array."""
    path = tmp_path / "flat.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n", encoding="utf-8")
    with pytest.raises(ConfigError) as info:
        _env_from({"type": "mesh", "file": str(path)})
    assert info.value.key_path == "surface.file"
    assert f"file = {str(path)!r} is invalid: expected a mesh file whose faces are" in str(
        info.value)
