"""Tests of vicontrol.fuzzy: Gaussian sets, the log-space basis of Eq. (1) and Eq. (41)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from vicontrol.exceptions import ParameterError
from vicontrol.fuzzy import AdaptiveLaw, FuzzySystem, GaussianMembership


def naive_basis(mfs, x, rule_base):
    """Eq. (1) with plain memberships and Python loops over the rules."""
    counts = [len(mf.centers) for mf in mfs]
    if rule_base == "grid":
        rules = list(itertools.product(*[range(q) for q in counts]))
    else:
        rules = [(l,) * len(mfs) for l in range(counts[0])]
    w = []
    for rule in rules:
        prod = 1.0
        for i, l in enumerate(rule):
            c, s = mfs[i].centers[l], mfs[i].widths[l]
            prod *= math.exp(-(((x[i] - c) / s) ** 2))
        w.append(prod)
    w = np.array(w)
    return w / w.sum()


# ---------------------------------------------------------------- membership functions


def test_paper_membership():
    mf = GaussianMembership.paper()
    assert mf.count == 5
    np.testing.assert_allclose(
        mf.centers, [-math.pi / 6, -math.pi / 12, 0.0, math.pi / 12, math.pi / 6], atol=1e-15
    )
    np.testing.assert_allclose(mf.widths, math.pi / 24)
    assert mf.membership(0.0)[2] == pytest.approx(1.0)
    assert mf.membership(math.pi / 24)[2] == pytest.approx(math.exp(-1.0))


def test_log_membership_shape_and_value():
    mf = GaussianMembership([0.0, 1.0], [0.5, 2.0])
    x = np.zeros((4, 3))
    assert mf.log_membership(x).shape == (4, 3, 2)
    np.testing.assert_allclose(mf.log_membership(1.0), [-4.0, 0.0])
    # Far away the log stays finite where the membership underflows.
    assert np.all(np.isfinite(mf.log_membership(1e200 ** 0.5)))
    assert mf.membership(1e3)[0] == 0.0


def test_uniform_membership():
    mf = GaussianMembership.uniform(-1.0, 1.0, 5)
    np.testing.assert_allclose(mf.centers, [-1, -0.5, 0, 0.5, 1])
    np.testing.assert_allclose(mf.widths, 0.25)  # width = spacing / 2 by default
    mf = GaussianMembership.uniform(-1.0, 1.0, 5, overlap=1.0)
    np.testing.assert_allclose(mf.widths, 0.5)
    one = GaussianMembership.uniform(0.0, 2.0, 1)
    np.testing.assert_allclose(one.centers, [1.0])


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"centers": [0, 1], "widths": [1.0]}, "widths"),
        ({"centers": [0, 1], "widths": [1.0, 0.0]}, "widths"),
        ({"centers": [0, 1], "widths": [1.0, -2.0]}, "widths"),
        ({"centers": [0, np.nan], "widths": 1.0}, "centers"),
        ({"centers": [], "widths": []}, "centers"),
        ({"centers": [0, 1], "widths": [1.0, np.inf]}, "widths"),
    ],
)
def test_membership_validation(kwargs, name):
    with pytest.raises(ParameterError, match=rf"^{name} = .* is invalid: expected"):
        GaussianMembership(**kwargs)


def test_uniform_validation():
    with pytest.raises(ParameterError, match="high"):
        GaussianMembership.uniform(1.0, 1.0, 3)
    with pytest.raises(ParameterError, match="count"):
        GaussianMembership.uniform(0.0, 1.0, 0)
    with pytest.raises(ParameterError, match="overlap"):
        GaussianMembership.uniform(0.0, 1.0, 3, overlap=0.0)


# ---------------------------------------------------------------- fuzzy system


def test_rule_counts():
    mf = GaussianMembership.paper()
    grid = FuzzySystem([mf, mf, mf], "grid")
    diag = FuzzySystem([mf, mf, mf], "diagonal")
    assert (grid.n_inputs, grid.n_rules) == (3, 125)
    assert (diag.n_inputs, diag.n_rules) == (3, 5)
    # Grid order: numpy C order, last input fastest.
    np.testing.assert_array_equal(grid.rule_indices[:, 1], [0, 0, 1])
    np.testing.assert_array_equal(grid.rule_indices[:, 5], [0, 1, 0])
    np.testing.assert_array_equal(diag.rule_indices[:, 3], [3, 3, 3])
    mixed = FuzzySystem([mf, GaussianMembership.uniform(0, 1, 3)], "grid")
    assert mixed.n_rules == 15


@pytest.mark.parametrize("rule_base", ["grid", "diagonal"])
def test_basis_matches_eq1(rule_base):
    rng = np.random.default_rng(1)
    mfs = [
        GaussianMembership.paper(),
        GaussianMembership(rng.uniform(-1, 1, 5), rng.uniform(0.3, 1.0, 5)),
        GaussianMembership.uniform(-2.0, 2.0, 5),
    ]
    fs = FuzzySystem(mfs, rule_base)
    X = rng.uniform(-0.6, 0.6, size=(20, 3))
    B = fs.basis_batch(X)
    for k in range(len(X)):
        expected = naive_basis(mfs, X[k], rule_base)
        np.testing.assert_allclose(B[k], expected, rtol=0, atol=1e-12)
        np.testing.assert_allclose(fs.basis(X[k]), expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("rule_base", ["grid", "diagonal"])
def test_basis_finite_far_outside(rule_base):
    mf = GaussianMembership.paper()
    fs = FuzzySystem([mf, mf, mf], rule_base)
    X = np.array([[1e3, -1e3, 1e3], [1e3 + 0.3, 0.0, -1e3], [-1e3, -1e3, -1e3]])
    # Plain Eq. (1) is 0/0 here.
    with np.errstate(invalid="ignore"):
        for x in X:
            assert np.all(np.isnan(naive_basis([mf, mf, mf], x, rule_base)))
    B = fs.basis_batch(X)
    assert np.all(np.isfinite(B))
    assert np.all(B >= 0.0)
    np.testing.assert_allclose(B.sum(axis=1), 1.0, atol=1e-12)
    # The rule nearest the input takes the weight: [1e3, -1e3, 1e3] -> last, first, last set.
    if rule_base == "grid":
        assert np.argmax(B[0]) == np.ravel_multi_index((4, 0, 4), (5, 5, 5))


def test_output_theta_xi():
    mf = GaussianMembership.uniform(-1, 1, 4)
    fs = FuzzySystem([mf, mf])
    theta = np.arange(16.0)
    x = np.array([0.1, -0.3])
    assert fs.output(theta, x) == pytest.approx(theta @ fs.basis(x))
    theta2 = np.stack([theta, -theta], axis=1)
    np.testing.assert_allclose(fs.output(theta2, x), [theta @ fs.basis(x), -theta @ fs.basis(x)])
    # A constant theta gives the constant (the basis sums to one).
    assert fs.output(np.full(16, 3.0), [50.0, -40.0]) == pytest.approx(3.0)


def test_fuzzy_system_validation():
    mf = GaussianMembership.paper()
    with pytest.raises(ParameterError, match="rule_base"):
        FuzzySystem([mf], "full")
    with pytest.raises(ParameterError, match="memberships"):
        FuzzySystem([])
    with pytest.raises(ParameterError, match="memberships"):
        FuzzySystem([mf, GaussianMembership.uniform(0, 1, 3)], "diagonal")
    fs = FuzzySystem([mf, mf])
    with pytest.raises(ParameterError, match=r"^x = .*shape \(2,\)"):
        fs.basis([0.0, 0.0, 0.0])
    with pytest.raises(ParameterError, match=r"^X = "):
        fs.basis_batch(np.zeros((3, 3)))
    with pytest.raises(ParameterError, match="finite"):
        fs.basis([np.nan, 0.0])
    with pytest.raises(ParameterError, match="theta"):
        fs.output(np.zeros(7), [0.0, 0.0])


# ---------------------------------------------------------------- adaptive law


def _train_sin(overlap, n_samples=30000, dt=1e-3):
    fs = FuzzySystem([GaussianMembership.uniform(-math.pi, math.pi, 15, overlap=overlap)])
    law = AdaptiveLaw(gamma=100.0, eta=1e-5)
    rng = np.random.default_rng(0)
    theta = np.zeros((fs.n_rules, 1))
    for x in rng.uniform(-math.pi, math.pi, n_samples):
        xi = fs.basis([x])
        s = np.array([math.sin(x) - theta[:, 0] @ xi])
        theta = law.step(theta, xi, s, dt)
    grid = np.linspace(-math.pi, math.pi, 2001)
    y = fs.basis_batch(grid[:, None]) @ theta[:, 0]
    return float(np.max(np.abs(y - np.sin(grid))))


def test_adaptation_learns_sin():
    # Measured: 0.025 with width = spacing (the best least-squares fit is 0.024).
    assert _train_sin(overlap=1.0) < 0.05
    # Default width = spacing / 2 (the paper's ratio) is a coarser staircase fit: measured 0.067
    # (best least-squares fit 0.062).
    assert _train_sin(overlap=0.5) < 0.1


def test_sigma_modification_decay():
    gamma, eta, dt = 100.0, 0.02, 1e-4
    law = AdaptiveLaw(gamma, eta)
    assert law.decay_rate == pytest.approx(2.0)
    theta0 = np.array([[1.0, -2.0], [0.5, 3.0], [4.0, 0.0]])
    theta = theta0
    xi = np.full(3, 1.0 / 3.0)
    n = 10000
    for _ in range(n):
        theta = law.step(theta, xi, np.zeros(2), dt)
    t = n * dt
    # Closed form exp(-gamma eta t); explicit Euler gives (1 - gamma eta dt)^n exactly.
    np.testing.assert_allclose(theta, theta0 * (1 - gamma * eta * dt) ** n, rtol=1e-10)
    # Euler vs exp: relative error about n (gamma eta dt)^2 / 2 = 2e-4.
    np.testing.assert_allclose(theta, theta0 * math.exp(-gamma * eta * t), rtol=3e-4)


def test_step_shapes_and_no_mutation():
    law = AdaptiveLaw(gamma=10.0, eta=0.1)
    theta = np.ones((4, 2))
    before = theta.copy()
    s = np.array([1.0, -2.0])
    xi = np.array([0.1, 0.2, 0.3, 0.4])
    new = law.step(theta, xi, s, 0.01)
    np.testing.assert_array_equal(theta, before)
    assert new is not theta
    np.testing.assert_allclose(new, theta + 0.01 * 10.0 * (np.outer(xi, s) - 0.1 * theta))
    # One basis per output column.
    xis = np.array([xi, xi[::-1]])
    new2 = law.step(theta, xis, s, 0.01)
    for j in range(2):
        np.testing.assert_allclose(
            new2[:, j], theta[:, j] + 0.1 * (xis[j] * s[j] - 0.1 * theta[:, j])
        )
    # Shared basis equals the per-column form with identical rows.
    np.testing.assert_allclose(law.step(theta, np.array([xi, xi]), s, 0.01), new)
    # 1-D theta with a scalar s.
    new1 = law.step(np.ones(4), xi, 2.0, 0.01)
    assert new1.shape == (4,)
    np.testing.assert_allclose(new1, 1.0 + 0.1 * (xi * 2.0 - 0.1 * 1.0))


def test_projection_keeps_norm_bounded():
    law = AdaptiveLaw(gamma=100.0, eta=0.0, theta_bound=2.0)
    rng = np.random.default_rng(3)
    theta = np.zeros((5, 2))
    for _ in range(200):
        theta = law.step(theta, rng.uniform(0, 1, 5), rng.normal(0, 10, 2), 1e-2)
        assert np.linalg.norm(theta) <= 2.0 + 1e-12
    assert np.linalg.norm(theta) == pytest.approx(2.0)
    # Inside the ball the projection does nothing.
    small = np.full((5, 2), 0.1)
    np.testing.assert_array_equal(law.project(small), small)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"gamma": 0.0, "eta": 0.1}, "gamma"),
        ({"gamma": -1.0, "eta": 0.1}, "gamma"),
        ({"gamma": 100.0, "eta": -0.1}, "eta"),
        ({"gamma": 100.0, "eta": 0.1, "theta_bound": 0.0}, "theta_bound"),
        ({"gamma": np.nan, "eta": 0.1}, "gamma"),
        ({"gamma": "x", "eta": 0.1}, "gamma"),
    ],
)
def test_adaptive_law_validation(kwargs, name):
    with pytest.raises(ParameterError, match=rf"^{name} = .* is invalid: expected"):
        AdaptiveLaw(**kwargs)


def test_step_validation():
    law = AdaptiveLaw(100.0, 0.1)
    theta = np.zeros((3, 2))
    with pytest.raises(ParameterError, match=r"^dt = "):
        law.step(theta, np.ones(3) / 3, np.zeros(2), 0.0)
    with pytest.raises(ParameterError, match=r"^s = "):
        law.step(theta, np.ones(3) / 3, np.zeros(3), 1e-3)
    with pytest.raises(ParameterError, match=r"^xi = "):
        law.step(theta, np.ones(4) / 4, np.zeros(2), 1e-3)
