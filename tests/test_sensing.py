"""Force sensor model: perfect default, bias, seeded noise, low-pass, reset."""

import math

import numpy as np
import pytest

from vicontrol.exceptions import ParameterError
from vicontrol.sensing import ForceSensor


def test_perfect_sensor_returns_a_copy():
    sensor = ForceSensor()
    f = np.array([1.0, -2.0, 3.5])
    y = sensor.measure(f, 1e-3)
    np.testing.assert_array_equal(y, f)
    y[0] = 99.0
    assert f[0] == 1.0


def test_bias_scalar_and_vector():
    np.testing.assert_array_equal(ForceSensor(bias=0.5).measure(np.zeros(3), 1e-3), [0.5] * 3)
    y = ForceSensor(bias=[1.0, 2.0, 3.0]).measure(np.ones(3), 1e-3)
    np.testing.assert_array_equal(y, [2.0, 3.0, 4.0])


def test_noise_statistics():
    sensor = ForceSensor(noise_std=0.5, bias=[0.0, 1.0, -2.0], seed=3)
    n = 20000
    y = np.array([sensor.measure(np.zeros(3), 1e-3) for _ in range(n)])
    # std of the sample std ~ sigma / sqrt(2 n) = 0.0025; of the mean ~ sigma / sqrt(n) = 0.0035
    np.testing.assert_allclose(y.std(axis=0), 0.5, atol=0.0125)
    np.testing.assert_allclose(y.mean(axis=0), [0.0, 1.0, -2.0], atol=0.0175)
    assert abs(np.corrcoef(y[:-1, 0], y[1:, 0])[0, 1]) < 0.05  # white


def test_low_pass_step_response_one_time_constant():
    fc = 5.0
    tau = 1.0 / (2.0 * math.pi * fc)
    dt = tau / 1000.0
    sensor = ForceSensor(cutoff_hz=fc)
    assert np.all(sensor.measure(np.zeros(3), dt) == 0.0)  # filter starts at the first sample
    step = np.array([10.0, -4.0, 0.0])
    for _ in range(1000):
        y = sensor.measure(step, dt)
    np.testing.assert_allclose(y, step * (1.0 - math.exp(-1.0)), rtol=1e-9, atol=1e-12)
    for _ in range(20000):
        y = sensor.measure(step, dt)
    np.testing.assert_allclose(y, step, rtol=1e-8, atol=1e-12)


def test_low_pass_starts_at_first_sample():
    sensor = ForceSensor(cutoff_hz=2.0)
    f = np.array([3.0, 0.0, -1.0])
    np.testing.assert_array_equal(sensor.measure(f, 1e-3), f)
    np.testing.assert_array_equal(sensor.measure(f, 1e-3), f)


def test_reset_reproduces_sequence():
    sensor = ForceSensor(noise_std=0.2, bias=0.1, cutoff_hz=20.0, seed=7)
    forces = np.random.default_rng(0).normal(size=(50, 3))
    first = np.array([sensor.measure(f, 1e-3) for f in forces])
    sensor.reset()
    second = np.array([sensor.measure(f, 1e-3) for f in forces])
    np.testing.assert_array_equal(first, second)
    other = ForceSensor(noise_std=0.2, bias=0.1, cutoff_hz=20.0, seed=8)
    third = np.array([other.measure(f, 1e-3) for f in forces])
    assert not np.allclose(first, third)


@pytest.mark.parametrize(
    ("kwargs", "name", "allowed"),
    [
        ({"noise_std": -0.1}, "noise_std", ">= 0"),
        ({"cutoff_hz": 0.0}, "cutoff_hz", "> 0"),
        ({"cutoff_hz": -3.0}, "cutoff_hz", "> 0"),
        ({"bias": [0.0, np.nan, 0.0]}, "bias", "finite"),
        ({"bias": [1.0, 2.0]}, "bias", "3-vector"),
    ],
)
def test_bad_parameters(kwargs, name, allowed):
    with pytest.raises(ParameterError) as exc:
        ForceSensor(**kwargs)
    assert exc.value.name == name
    assert str(exc.value).startswith(f"{name} = ") and allowed in str(exc.value)


def test_negative_noise_message():
    with pytest.raises(ParameterError, match=r"^noise_std = -0\.1 is invalid: expected .*>= 0$"):
        ForceSensor(noise_std=-0.1)


def test_bad_measure_input():
    with pytest.raises(ParameterError, match="force"):
        ForceSensor().measure(np.zeros(2), 1e-3)
    sensor = ForceSensor(cutoff_hz=10.0)
    sensor.measure(np.zeros(3), 1e-3)
    with pytest.raises(ParameterError, match="dt"):
        sensor.measure(np.zeros(3), 0.0)
