"""Contact surface, contact models (linear, Duffing, Hunt-Crossley) and the environment."""

import math

import numpy as np
import pytest

from vicontrol.environment import (
    CONTACT_MODELS,
    ContactModel,
    Duffing,
    Environment,
    HuntCrossley,
    LinearSpringDamper,
    Surface,
)
from vicontrol.exceptions import ParameterError

WALL = Surface((1.0, 0.0, 0.0), (-1.0, 0.0, 0.0))  # the paper's wall at x = 1 m


# --- surface -----------------------------------------------------------------------------------


def test_tilted_surface_geometry():
    s = Surface((0.0, 0.0, 1.0), (1.0, 1.0, 0.0))
    r = 1.0 / math.sqrt(2.0)
    np.testing.assert_allclose(s.normal, [r, r, 0.0], rtol=0, atol=1e-15)
    assert s.signed_distance(np.array([1.0, 1.0, 5.0])) == pytest.approx(math.sqrt(2.0), rel=1e-14)
    assert s.penetration(np.array([1.0, 1.0, 5.0])) == 0.0
    assert s.penetration(np.array([-1.0, -2.0, 0.0])) == pytest.approx(3.0 * r, rel=1e-14)
    assert s.penetration_rate(np.array([1.0, 0.0, 0.0])) == pytest.approx(-r, rel=1e-14)
    assert s.penetration_rate([0.0, 0.0, 7.0]) == 0.0  # moving along the plane
    assert isinstance(s.signed_distance(np.zeros(3)), float)


def test_paper_wall_geometry():
    assert WALL.penetration(np.array([1.02, 0.3, 0.0])) == pytest.approx(0.02, rel=1e-12)
    assert WALL.penetration(np.array([0.99, 0.0, 0.0])) == 0.0
    assert WALL.penetration_rate(np.array([0.5, 0.0, 0.0])) == 0.5


@pytest.mark.parametrize("normal", [(0.0, 0.0, 0.0), (np.nan, 1.0, 0.0), (1.0, 0.0)])
def test_bad_normal(normal):
    with pytest.raises(ParameterError) as exc:
        Surface((0.0, 0.0, 0.0), normal)
    assert exc.value.name == "normal"
    assert "normal" in str(exc.value) and "3-vector" in str(exc.value)


def test_zero_normal_message():
    with pytest.raises(ParameterError, match=r"normal = .* non-zero length"):
        Surface((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


def test_bad_point():
    with pytest.raises(ParameterError, match=r"point = .*finite 3-vector"):
        Surface((0.0, np.inf, 0.0), (1.0, 0.0, 0.0))


# --- contact models ----------------------------------------------------------------------------

MODELS = {
    "linear": LinearSpringDamper(1000.0, 20.0),
    "duffing": Duffing.from_paper(1.0),
    "hunt_crossley": HuntCrossley(2.0e4, 1.5, 50.0),
}


def static_depth(model, f):
    if isinstance(model, LinearSpringDamper):
        return f / model.k
    if isinstance(model, HuntCrossley):
        return (f / model.k) ** (1.0 / model.n)
    return model.depth_for_force(f)


@pytest.mark.parametrize("key", sorted(MODELS))
def test_static_push_settles_at_model_depth(key):
    """A 1 kg point mass pushed into the paper's wall with 5 N settles at the static depth."""
    model = MODELS[key]
    env = Environment(WALL, model)
    m, push, dt = 1.0, 5.0, 1e-4
    d_eq = static_depth(model, push)
    c = 2.0 * math.sqrt(model.stiffness(d_eq) * m)  # extra (critical) damping
    x, v = 1.0, 0.0
    for _ in range(40000):  # 4 s, semi-implicit Euler
        state = env.contact(np.array([x, 0.0, 0.0]), np.array([v, 0.0, 0.0]))
        a = (push + state.force_on_robot[0] - c * v) / m
        v += dt * a
        x += dt * v
    state = env.contact(np.array([x, 0.0, 0.0]), np.array([v, 0.0, 0.0]))
    assert state.in_contact
    assert state.depth == pytest.approx(d_eq, rel=1e-4)
    assert state.force == pytest.approx(push, rel=1e-4)
    np.testing.assert_allclose(state.force_on_robot, [-state.force, 0.0, 0.0], atol=1e-15)


@pytest.mark.parametrize("key", sorted(MODELS))
def test_force_is_unilateral_and_never_pulls(key):
    model = MODELS[key]
    for depth in (-1.0, -1e-9, 0.0):
        for rate in (-100.0, 0.0, 100.0):
            assert model.force(depth, rate) == 0.0
    depths = np.linspace(1e-6, 0.1, 50)
    rates = np.concatenate([-np.logspace(-3, 3, 25), [0.0], np.logspace(-3, 3, 25)])
    forces = np.array([[model.force(d, r) for r in rates] for d in depths])
    assert np.all(forces >= 0.0)
    assert isinstance(model.force(0.01, 0.0), float)


@pytest.mark.parametrize("key", ["linear", "hunt_crossley"])
def test_no_pull_when_leaving_fast(key):
    model = MODELS[key]
    assert model.force(1e-3, -1e3) == 0.0  # spring + damping would be strongly negative
    assert model.force(1e-3, 0.0) > 0.0
    assert model.force(1e-3, 1.0) > model.force(1e-3, 0.0)  # damping resists entering


def test_linear_values():
    m = LinearSpringDamper(1000.0, 20.0)
    assert m.force(0.01, 0.1) == pytest.approx(12.0, rel=1e-14)
    assert m.force(0.01, -0.4) == pytest.approx(2.0, rel=1e-12)
    assert m.stiffness(0.01) == 1000.0 and m.stiffness(-0.01) == 0.0


def test_hunt_crossley_values():
    m = HuntCrossley(2.0e4, 1.5, 50.0)
    d = 0.01
    assert m.force(d, 0.0) == pytest.approx(2.0e4 * d**1.5, rel=1e-14)
    assert m.force(d, 2.0) == pytest.approx((2.0e4 + 100.0) * d**1.5, rel=1e-14)
    h = 1e-7
    fd = (m.force(d + h) - m.force(d - h)) / (2 * h)
    assert m.stiffness(d) == pytest.approx(fd, rel=1e-8)
    assert m.stiffness(0.0) == 0.0 and HuntCrossley(10.0, 1.0).stiffness(0.0) == 10.0


@pytest.mark.parametrize(
    ("mass", "push", "depth_mm", "g"),
    [(1, 5, 25.4, 583), (1, 50, 55.0, 2722), (2, 5, 20.1, 732), (2, 50, 43.6, 3426)],
)
def test_paper_duffing_table(mass, push, depth_mm, g):
    model = Duffing.from_paper(mass)
    assert model.a1 == pytest.approx(4.0 * mass, rel=1e-12)
    assert model.a2 == pytest.approx(3.0e5 * mass, rel=1e-12)
    d = model.depth_for_force(push)
    assert round(d * 1e3, 1) == depth_mm
    assert round(model.stiffness(d)) == g
    assert model.force(d) == pytest.approx(push, rel=1e-12)
    assert model.secant_stiffness(push) == pytest.approx(push / d, rel=1e-14)


def test_paper_duffing_m2_coefficients():
    model = Duffing.from_paper(2.0, omega0=0.2, beta0_sq_eps=0.4)
    assert model.a1 == pytest.approx(8.0, rel=1e-12)
    assert model.a2 == pytest.approx(6.0e5, rel=1e-12)


@pytest.mark.parametrize(
    "model",
    [Duffing(4.0, 3.0e5), Duffing(0.0, 3.0e5), Duffing(4.0, 0.0), Duffing(1e6, 1e-3)],
    ids=["paper", "a1=0", "a2=0", "nearly-linear"],
)
def test_depth_for_force_round_trip(model):
    for f in (-1e4, -50.0, -5.0, -1e-9, 1e-12, 1e-3, 5.0, 50.0, 1e6):
        d = model.depth_for_force(f)
        assert math.copysign(1.0, d) == math.copysign(1.0, f)
        odd = model.a1 * d + model.a2 * d**3
        assert abs(odd - f) <= 1e-12 * abs(f)
        assert model.depth_for_force(-f) == -d
    assert model.depth_for_force(0.0) == 0.0


def test_duffing_derivatives_match_finite_differences():
    model = Duffing.from_paper(2.0)

    def depth(t):
        return 0.03 + 0.01 * math.sin(3.0 * t), 0.03 * math.cos(3.0 * t), -0.09 * math.sin(3.0 * t)

    def f(t):
        return model.force(depth(t)[0])

    h = 1e-4
    for t in np.linspace(0.0, 2.0, 11):
        d, dd, ddd = depth(t)
        rate = model.force_rate(d, dd)
        accel = model.force_accel(d, dd, ddd)
        fd_rate = (f(t + h) - f(t - h)) / (2 * h)
        fd_accel = (f(t + h) - 2 * f(t) + f(t - h)) / h**2
        # central differences: truncation h^2 |f'''|/6 and h^2 |f''''|/12, both < 1e3 h^2 on
        # this trajectory; the second difference also has round-off ~ 4 eps |f| / h^2 (|f| < 40 N)
        assert abs(rate - fd_rate) <= 1e3 * h**2
        assert abs(accel - fd_accel) <= 1e3 * h**2 + 4 * 2.3e-16 * 40 / h**2
    assert model.force_rate(-0.01, 1.0) == 0.0 and model.force_accel(-0.01, 1.0, 1.0) == 0.0


def test_duffing_stiffness_is_paper_g():
    model = Duffing(8.0, 6.0e5)
    assert model.stiffness(0.02) == pytest.approx(8.0 + 3 * 6.0e5 * 0.0004, rel=1e-14)
    assert model.stiffness(0.0) == 8.0 and model.stiffness(-0.02) == 0.0
    assert model.secant_stiffness(0.0) == 8.0


# --- validation --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("build", "name", "allowed"),
    [
        (lambda: LinearSpringDamper(-1.0), "stiffness", "> 0"),
        (lambda: LinearSpringDamper(0.0), "stiffness", "> 0"),
        (lambda: LinearSpringDamper(1.0, -2.0), "damping", ">= 0"),
        (lambda: HuntCrossley(-5.0), "stiffness", "> 0"),
        (lambda: HuntCrossley(5.0, 0.5), "exponent", ">= 1"),
        (lambda: HuntCrossley(5.0, 1.5, -1.0), "damping", ">= 0"),
        (lambda: Duffing(-1.0, 1.0), "a1", ">= 0"),
        (lambda: Duffing(1.0, float("nan")), "a2", ">= 0"),
        (lambda: Duffing(0.0, 0.0), "a1 + a2", "> 0"),
        (lambda: Duffing.from_paper(0.0), "mass", "> 0"),
    ],
)
def test_bad_model_parameters(build, name, allowed):
    with pytest.raises(ParameterError) as exc:
        build()
    assert exc.value.name == name
    assert str(exc.value).startswith(f"{name} = ")
    assert allowed in str(exc.value)


def test_negative_stiffness_message():
    expected = r"^stiffness = -1\.0 is invalid: expected a finite number > 0$"
    with pytest.raises(ParameterError, match=expected):
        LinearSpringDamper(-1.0)


def test_environment_rejects_wrong_types():
    with pytest.raises(ParameterError, match="model"):
        Environment(WALL, "duffing")
    with pytest.raises(ParameterError, match="surface"):
        Environment((1, 0, 0), Duffing(1.0, 1.0))


def test_environment_out_of_contact():
    env = Environment(WALL, Duffing.from_paper(2.0))
    s = env.contact(np.array([0.9, 0.0, 0.0]), np.array([0.3, 0.0, 0.0]))
    assert not s.in_contact and s.depth == 0.0 and s.force == 0.0
    assert s.depth_rate == pytest.approx(0.3)
    np.testing.assert_array_equal(s.force_on_robot, np.zeros(3))


def test_registry():
    assert CONTACT_MODELS == {
        "linear": LinearSpringDamper,
        "duffing": Duffing,
        "hunt_crossley": HuntCrossley,
    }
    for name, cls in CONTACT_MODELS.items():
        assert cls.name == name and issubclass(cls, ContactModel)
