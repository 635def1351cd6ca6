"""Desired paths: the circle in space against finite differences and its closed form."""

import numpy as np
import pytest

import vicontrol as vc
from vicontrol.exceptions import ConfigError, ParameterError
from vicontrol.trajectory import Circle

from .helpers import ARMS

H = 1e-6  # finite-difference step [s]


def _tilted_circle(**kw) -> Circle:
    args = dict(centre=[0.4, -0.1, 0.3], radius=0.05, omega=2.0, normal=[0.3, -0.2, 1.0],
                phase=0.7, start=0.5, ramp=1.2)
    return Circle(**{**args, **kw})


@pytest.mark.parametrize("t", [0.2, 0.5 + 1e-3, 0.8, 1.1, 1.69, 1.7 + 1e-3, 2.5, 4.0])
def test_circle_derivatives_match_finite_differences(t):
    c = _tilted_circle()
    X, V, A = c.sample(t)
    Xp, Vp, _ = c.sample(t + H)
    Xm, Vm, _ = c.sample(t - H)
    np.testing.assert_allclose(V, (Xp - Xm) / (2 * H), atol=1e-8)
    np.testing.assert_allclose(A, (Vp - Vm) / (2 * H), atol=1e-6)


def test_circle_geometry_and_speed():
    c = _tilted_circle()
    n = c.normal
    assert np.linalg.norm(n) == pytest.approx(1.0)
    np.testing.assert_allclose([c.u @ n, c.v @ n, c.u @ c.v], 0.0, atol=1e-15)
    np.testing.assert_allclose(np.cross(c.u, c.v), n, atol=1e-15)  # turns positively about n
    for t in np.linspace(0.0, 6.0, 61):
        X, V, A = c.sample(t)
        assert np.linalg.norm(X - c.centre) == pytest.approx(0.05, abs=1e-15)
        assert (X - c.centre) @ n == pytest.approx(0.0, abs=1e-15)
    # at rest at the start point before `start`, full speed r omega after the ramp
    X0, V0, A0 = c.sample(0.0)
    np.testing.assert_allclose(X0, c.centre + 0.05 * (np.cos(0.7) * c.u + np.sin(0.7) * c.v))
    assert not V0.any() and not A0.any()
    _, V, A = c.sample(3.0)
    assert np.linalg.norm(V) == pytest.approx(0.05 * 2.0)
    assert np.linalg.norm(A) == pytest.approx(0.05 * 2.0**2)  # centripetal only
    # after the ramp the angle lags the full-speed circle by omega * ramp / 2
    assert c.angle(3.0)[0] == pytest.approx(0.7 + 2.0 * (3.0 - 0.5 - 0.6))
    # the speed profile is continuous at both ends of the ramp
    assert c.angle(0.5 + 1e-9)[1] == pytest.approx(0.0, abs=1e-12)
    assert c.angle(1.7 - 1e-9)[1] == pytest.approx(2.0, abs=1e-6)


def test_circle_without_ramp_is_the_sinusoid():
    c = Circle(centre=[0.45, 0.1, 0.08], radius=0.08, omega=1.5, phase=0.0)
    s = vc.trajectory.Sinusoid(amplitude=[0.08, 0.08, 0.0], omega=1.5,
                               phase=[np.pi / 2, 0.0, 0.0], offset=[0.45, 0.1, 0.08])
    for t in (0.0, 0.3, 2.0):
        for a, b in zip(c.sample(t), s.sample(t), strict=True):
            np.testing.assert_allclose(a, b, rtol=0.0, atol=1e-14)


@pytest.mark.parametrize("kw, key", [({"radius": 0.0}, "radius"), ({"normal": [0, 0, 0]}, "normal"),
                                     ({"ramp": -1.0}, "ramp"), ({"centre": [0.0, 0.0]}, "centre")])
def test_bad_circles_name_the_argument(kw, key):
    with pytest.raises(ParameterError, match=key):
        _tilted_circle(**kw)


def test_circle_in_a_scenario_needs_three_task_axes():
    circle = {"type": "circle", "centre": [0.45, 0.1, 0.08], "radius": 0.08, "omega": 1.5}
    sc = vc.load_scenario(ARMS / "ur5" / "fbavic.yaml").with_overrides(
        {"desired.motion": circle})
    assert sc.config["desired"]["motion"]["normal"] == [0.0, 0.0, 1.0]
    sc.build()
    with pytest.raises(ConfigError, match="desired.motion.radius"):
        sc.with_overrides({"desired.motion.radius": -0.1})
    # without the table, whose normal (z) a planar task could not press along either
    planar = sc.with_overrides({"robot.task_axes": ["x", "y"], "initial.q": None,
                                "environment": None})
    with pytest.raises(ConfigError, match=r"circle needs the task axes \[x, y, z\]"):
        planar.build()


# ------------------------------------------------------------------ the minimum-jerk profile
@pytest.mark.parametrize("tau", [0.0, 0.13, 0.5, 0.77, 1.0])
def test_minimum_jerk_profile_against_its_polynomial_and_finite_differences(tau):
    """The one minimum-jerk profile (paths, circle ramp, slerp, force ramp): the polynomial
    10 t^3 - 15 t^4 + 6 t^5, its rates by central differences, its integral by Simpson's rule,
    and the clipped blend."""
    from vicontrol.trajectory.profiles import (
        minimum_jerk,
        minimum_jerk_blend,
        minimum_jerk_integral,
    )

    s, ds, dds = minimum_jerk(tau)
    assert s == pytest.approx(10 * tau**3 - 15 * tau**4 + 6 * tau**5, abs=1e-15)
    h = 1e-5
    assert ds == pytest.approx((minimum_jerk(tau + h)[0] - minimum_jerk(tau - h)[0]) / (2 * h),
                               abs=1e-8)
    assert dds == pytest.approx((minimum_jerk(tau + h)[1] - minimum_jerk(tau - h)[1]) / (2 * h),
                                abs=1e-7)
    grid = np.linspace(0.0, tau, 2001)
    values = np.array([minimum_jerk(x)[0] for x in grid])
    simpson = (tau / 6000) * (values[0] + values[-1] + 4 * values[1:-1:2].sum()
                             + 2 * values[2:-1:2].sum())
    assert minimum_jerk_integral(tau) == pytest.approx(simpson, abs=1e-12)
    assert minimum_jerk_blend(tau) == s
    assert minimum_jerk_blend(-0.3) == 0.0 and minimum_jerk_blend(1.7) == 1.0
    if tau in (0.0, 1.0):  # at rest at both ends
        assert (s, ds, dds) == (tau, 0.0, 0.0)
