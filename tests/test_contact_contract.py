"""The contract every contact model keeps, checked on every model of vicontrol.environment.

The models are found by introspection (the registry ``CONTACT_MODELS`` and every concrete
:class:`ContactModel` subclass defined in the package), so a new model is checked without
editing this file. Each is built with seeded random parameters drawn around the defaults of its
constructor (a parameter without a default: 1 to 1e6; a zero default such as a damping: switched
on, 0.1 to 1000; a non-zero default: within a factor 2), plus once with its defaults. The
contract, from the docstrings of :class:`ContactModel` and the models:

* the force is never negative, for every depth and every depth rate (leaving fast included),
  and exactly 0 for ``D <= 0`` (so 0 at zero depth and zero rate);
* ``stiffness(D)`` is ``dF/dD`` at zero rate (0 for ``D < 0``); other derivatives a model
  offers (``force_rate``, ``force_accel``) agree with finite differences in time;
* the force grows strictly with the depth at zero rate;
* an inverse (``depth_for_force``, ``secant_stiffness``), when offered, round-trips.
"""

from __future__ import annotations

import importlib
import inspect
import math
import pkgutil
import zlib

import numpy as np
import pytest

import vicontrol.environment as environment
from vicontrol.environment import CONTACT_MODELS, ContactModel
from vicontrol.exceptions import ParameterError

EPS = np.finfo(float).eps
#: Random parameter sets per model class (besides the one with the constructor's defaults).
N_RANDOM = 3
#: Depths [m] with the force checked (0 and 1 nm to 10 cm) and rates [m/s] (down to -1e6).
DEPTHS = np.concatenate([[0.0], np.logspace(-9, -1, 41)])
RATES = np.concatenate([-np.logspace(-6, 6, 25), [0.0], np.logspace(-6, 6, 25)])
NEGATIVE_DEPTHS = [-1.0, -1e-3, -1e-9, -5e-324]


def _contact_model_classes() -> list[type]:
    """Every concrete ContactModel class registered in, or defined by, vicontrol.environment."""
    found = set(CONTACT_MODELS.values())
    modules = [environment] + [importlib.import_module(info.name) for info in
                               pkgutil.iter_modules(environment.__path__,
                                                    environment.__name__ + ".")]
    for module in modules:
        for _, obj in inspect.getmembers(module, inspect.isclass):
            if (issubclass(obj, ContactModel) and not inspect.isabstract(obj)
                    and obj.__module__.startswith(environment.__name__)):
                found.add(obj)
    return sorted(found, key=lambda cls: cls.__name__)


MODEL_CLASSES = _contact_model_classes()


def _draw_kwargs(cls: type, rng: np.random.Generator | None) -> dict[str, float]:
    """Constructor arguments of ``cls``: its defaults (``rng`` None, 1000 where none) or
    random ones around them."""
    kwargs = {}
    for name, p in inspect.signature(cls).parameters.items():
        default = p.default
        if default is inspect.Parameter.empty:
            kwargs[name] = 1e3 if rng is None else 10.0 ** rng.uniform(0.0, 6.0)
        elif rng is None:
            kwargs[name] = default
        elif default == 0:
            kwargs[name] = 10.0 ** rng.uniform(-1.0, 3.0)
        else:
            kwargs[name] = default * 2.0 ** rng.uniform(-1.0, 1.0)
    return kwargs


def _examples(cls: type) -> list[ContactModel]:
    """The defaults instance and N_RANDOM valid random instances of ``cls`` (seeded by name)."""
    rng = np.random.default_rng(zlib.crc32(cls.__name__.encode()))
    models = [cls(**_draw_kwargs(cls, None))]
    for _ in range(100 * N_RANDOM):  # rejection: draws the constructor refuses are redrawn
        if len(models) > N_RANDOM:
            break
        try:
            models.append(cls(**_draw_kwargs(cls, rng)))
        except ParameterError:
            continue
    assert len(models) == N_RANDOM + 1, f"no valid random parameters found for {cls.__name__}"
    return models


EXAMPLES = [(f"{cls.__name__}-{i}", m) for cls in MODEL_CLASSES
            for i, m in enumerate(_examples(cls))]


def _models(offering: str | None = None) -> list:
    """The example models (those with a method ``offering``), as pytest parameters."""
    return [pytest.param(m, id=name) for name, m in EXAMPLES
            if offering is None or callable(getattr(m, offering, None))]


MODELS = _models()


def _assert_difference_matches(exact: float, quotient, h: float, rounding: float, what: str):
    """``exact`` agrees with the difference quotient ``quotient(h)`` within its error at step
    ``h``: truncation estimated from the same quotient at ``2 h`` (a second-order quotient's
    error grows 4x, so ``|q(h) - q(2h)|`` is 3x the error at ``h``), plus round-off."""
    q_h, q_2h = quotient(h), quotient(2.0 * h)
    tol = 2.0 * abs(q_h - q_2h) + rounding
    assert abs(exact - q_h) <= tol, f"{what}: {exact!r} vs difference {q_h!r} (tol {tol:.3g})"


def test_models_are_found_registered_and_exported():
    assert len(MODEL_CLASSES) >= 3
    for cls in MODEL_CLASSES:
        assert CONTACT_MODELS.get(cls.name) is cls, cls  # scenario files can name it
        assert cls.__name__ in environment.__all__, cls


@pytest.mark.parametrize("model", MODELS)
def test_never_pulls(model):
    forces = np.array([[model.force(d, r) for r in RATES] for d in DEPTHS])
    assert np.all(np.isfinite(forces)) and np.all(forces >= 0.0)
    for d in NEGATIVE_DEPTHS:
        for r in RATES:
            assert model.force(d, r) == 0.0, (d, r)
    assert isinstance(model.force(0.01, 0.0), float)


@pytest.mark.parametrize("model", MODELS)
def test_zero_force_at_zero_depth(model):
    assert model.force(0.0, 0.0) == 0.0
    assert model.force(0.0) == 0.0
    for r in RATES:
        assert model.force(0.0, r) == 0.0, r


@pytest.mark.parametrize("model", MODELS)
def test_stiffness_is_the_depth_derivative(model):
    rng = np.random.default_rng(11)
    for d in 10.0 ** rng.uniform(-4.0, -1.0, 12):
        h = 1e-3 * d  # the quotient at 2 h stays inside the contact (2 h < d)

        def central(step, d=d):
            return (model.force(d + step) - model.force(d - step)) / (2.0 * step)

        rounding = 16.0 * EPS * (abs(model.force(d + 2.0 * h)) / h + abs(model.stiffness(d)))
        _assert_difference_matches(model.stiffness(d), central, h, rounding, f"dF/dD at {d}")
    for d in NEGATIVE_DEPTHS:
        assert model.stiffness(d) == 0.0, d
    k0 = model.stiffness(0.0)
    assert math.isfinite(k0) and k0 >= 0.0


@pytest.mark.parametrize("model", _models("force_rate"))
def test_time_derivatives_match_differences(model):
    """``force_rate(D, D')`` and ``force_accel(D, D', D'')`` along ``D(t) = D + D' t + D''
    t^2 / 2``, against central differences in time."""
    rng = np.random.default_rng(12)
    for d, rate, accel in zip(10.0 ** rng.uniform(-3.0, -1.0, 8), rng.normal(0.0, 0.1, 8),
                              rng.normal(0.0, 1.0, 8), strict=True):
        h = 1e-3 * d / (abs(rate) + math.sqrt(abs(accel) * d) + 1e-12)  # moves 1e-3 d or less

        def force_at(t, d=d, rate=rate, accel=accel):
            return model.force(d + rate * t + 0.5 * accel * t * t)

        def first(step, f=force_at):
            return (f(step) - f(-step)) / (2.0 * step)

        def second(step, f=force_at):
            return (f(step) - 2.0 * f(0.0) + f(-step)) / (step * step)

        f_max = abs(force_at(2.0 * h))
        exact_rate = model.force_rate(d, rate)
        _assert_difference_matches(exact_rate, first, h,
                                   16.0 * EPS * (f_max / h + abs(exact_rate)), "dF/dt")
        if hasattr(model, "force_accel"):
            exact_accel = model.force_accel(d, rate, accel)
            _assert_difference_matches(exact_accel, second, h,
                                       64.0 * EPS * (f_max / h**2 + abs(exact_accel)),
                                       "d2F/dt2")
    assert model.force_rate(-0.01, 1.0) == 0.0
    if hasattr(model, "force_accel"):
        assert model.force_accel(-0.01, 1.0, 1.0) == 0.0


@pytest.mark.parametrize("model", MODELS)
def test_monotone_in_depth_at_zero_rate(model):
    forces = np.array([model.force(d, 0.0) for d in DEPTHS])
    assert forces[0] == 0.0
    assert np.all(np.diff(forces) > 0.0), forces
    assert all(model.stiffness(d) >= 0.0 for d in DEPTHS)


@pytest.mark.parametrize("model", _models("depth_for_force"))
def test_inverse_round_trips(model):
    assert model.depth_for_force(0.0) == 0.0
    for d in DEPTHS[1:]:
        f = model.force(d, 0.0)
        assert model.depth_for_force(f) == pytest.approx(d, rel=1e-12, abs=0.0), d
    rng = np.random.default_rng(13)
    for f in 10.0 ** rng.uniform(-9.0, 6.0, 20):
        d = model.depth_for_force(f)
        assert d > 0.0
        assert model.force(d, 0.0) == pytest.approx(f, rel=1e-12, abs=0.0), f
        if hasattr(model, "secant_stiffness"):
            assert model.secant_stiffness(f) * d == pytest.approx(f, rel=1e-14), f
