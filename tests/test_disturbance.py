"""Joint-torque disturbances: values, purity in t, bounds, seeding, validation."""

import math

import numpy as np
import pytest

from vicontrol.disturbance import (
    DISTURBANCES,
    ConstantDisturbance,
    Disturbance,
    NoDisturbance,
    PaperDisturbance,
    RandomBoundedDisturbance,
    SinusoidDisturbance,
)
from vicontrol.exceptions import ParameterError


def test_no_disturbance():
    np.testing.assert_array_equal(NoDisturbance().torque(1.3, 7), np.zeros(7))


def test_constant():
    d = ConstantDisturbance([1.0, -2.0])
    np.testing.assert_array_equal(d.torque(0.0, 2), [1.0, -2.0])
    out = d.torque(5.0, 2)
    out[0] = 9.0  # caller may modify the result
    np.testing.assert_array_equal(d.torque(5.0, 2), [1.0, -2.0])
    np.testing.assert_array_equal(ConstantDisturbance(0.5).torque(0.0, 3), [0.5] * 3)


def test_paper_disturbance():
    d = PaperDisturbance()
    t = 0.7
    np.testing.assert_allclose(d.torque(t, 2), [-2.0 * math.cos(1.4), 2.0 * math.sin(1.4)])
    np.testing.assert_array_equal(d.torque(0.0, 2), [-2.0, 0.0])
    expected = [-math.cos(1.5), math.sin(1.5)]
    np.testing.assert_allclose(PaperDisturbance(1.0, 3.0).torque(0.5, 2), expected)


def test_paper_disturbance_needs_two_joints():
    with pytest.raises(ParameterError, match=r"nv = 7 is invalid: expected 2 joints"):
        PaperDisturbance().torque(0.0, 7)


def test_sinusoid():
    d = SinusoidDisturbance([1.0, 2.0, 0.5], [1.0, 2.0, 3.0], [0.0, 0.5, math.pi])
    t = 0.3
    expected = [math.sin(0.3), 2.0 * math.sin(0.6 + 0.5), 0.5 * math.sin(0.9 + math.pi)]
    np.testing.assert_allclose(d.torque(t, 3), expected, rtol=1e-14)
    np.testing.assert_allclose(SinusoidDisturbance(2.0, 1.0).torque(t, 2), [2 * math.sin(t)] * 2)


def test_random_is_pure_function_of_t():
    times = np.random.default_rng(1).uniform(0.0, 2.0, 200)
    d = RandomBoundedDisturbance([1.0, 3.0], period=0.05, seed=4)
    forward = np.array([d.torque(t, 2) for t in times])
    backward = np.array([d.torque(t, 2) for t in times[::-1]])[::-1]
    fresh = RandomBoundedDisturbance([1.0, 3.0], period=0.05, seed=4)
    shuffled_order = np.random.default_rng(2).permutation(len(times))
    shuffled = np.empty_like(forward)
    for i in shuffled_order:
        shuffled[i] = fresh.torque(times[i], 2)
    np.testing.assert_array_equal(forward, backward)
    np.testing.assert_array_equal(forward, shuffled)


def test_random_knots_bounds_and_interpolation():
    bound = np.array([1.0, 3.0])
    d = RandomBoundedDisturbance(bound, period=0.05, seed=4)
    for k in (0, 1, 17):
        expected = bound * np.random.default_rng([4, k]).uniform(-1.0, 1.0, 2)
        np.testing.assert_allclose(d.torque(k * 0.05, 2), expected, rtol=1e-12)
    mid = 0.5 * (d.torque(0.85, 2) + d.torque(0.9, 2))
    np.testing.assert_allclose(d.torque(0.875, 2), mid, rtol=1e-12)
    values = np.array([d.torque(t, 2) for t in np.linspace(0.0, 10.0, 4001)])
    assert np.all(np.abs(values) <= bound)
    assert np.all(values.max(axis=0) > 0.8 * bound)  # actually uses the range
    assert np.all(np.abs(np.diff(values, axis=0)) <= 2 * bound * 0.0025 / 0.05 + 1e-12)


def test_random_seeded():
    t = np.linspace(0.0, 1.0, 21)
    a = np.array([RandomBoundedDisturbance(2.0, seed=1).torque(x, 3) for x in t])
    b = np.array([RandomBoundedDisturbance(2.0, seed=1).torque(x, 3) for x in t])
    c = np.array([RandomBoundedDisturbance(2.0, seed=2).torque(x, 3) for x in t])
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_wrong_length_messages():
    with pytest.raises(ParameterError) as exc:
        ConstantDisturbance([1.0, 2.0, 3.0]).torque(0.0, 2)
    assert exc.value.name == "values"
    assert "2 values (one per joint)" in str(exc.value) and "found 3" in str(exc.value)
    with pytest.raises(ParameterError, match=r"bound = .*7 values .*found 2"):
        RandomBoundedDisturbance([1.0, 2.0]).torque(0.1, 7)
    with pytest.raises(ParameterError, match=r"amplitudes = .*3 values .*found 2"):
        SinusoidDisturbance([1.0, 2.0], 1.0).torque(0.1, 3)
    with pytest.raises(ParameterError, match=r"same length .*found lengths 2, 3"):
        SinusoidDisturbance([1.0, 2.0], [1.0, 2.0, 3.0])


@pytest.mark.parametrize(
    ("build", "name", "allowed"),
    [
        (lambda: RandomBoundedDisturbance(-1.0), "bound", ">= 0"),
        (lambda: RandomBoundedDisturbance(1.0, period=0.0), "period", "> 0"),
        (lambda: RandomBoundedDisturbance(1.0, seed=-1), "seed", "non-negative integer"),
        (lambda: PaperDisturbance(amplitude=-2.0), "amplitude", ">= 0"),
        (lambda: ConstantDisturbance([1.0, np.nan]), "values", "finite"),
    ],
)
def test_bad_parameters(build, name, allowed):
    with pytest.raises(ParameterError) as exc:
        build()
    assert exc.value.name == name and allowed in str(exc.value)


def test_registry():
    assert set(DISTURBANCES) == {"none", "constant", "paper", "sinusoid", "random"}
    assert DISTURBANCES["paper"] is PaperDisturbance
    assert DISTURBANCES["random"] is RandomBoundedDisturbance
    assert all(issubclass(cls, Disturbance) for cls in DISTURBANCES.values())
