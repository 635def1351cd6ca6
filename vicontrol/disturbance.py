"""Joint-torque disturbances ``tau_d(t)`` [N m].

Every disturbance is a pure function of time: :meth:`Disturbance.torque` may be called at the
intermediate times of a Runge-Kutta step, in any order, and returns the same value for the same
``t``.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numpy as np

from vicontrol.config.defaults import constructor_defaults
from vicontrol.config.engine import Float, Int, OneOf, Section, Vector
from vicontrol.environment.base import check_real
from vicontrol.exceptions import ParameterError


def _array(name: str, value, allowed: str) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, value, allowed) from None
    if arr.ndim > 1 or not np.all(np.isfinite(arr)):
        raise ParameterError(name, value, allowed)
    arr.setflags(write=False)
    return arr


def _fit(name: str, arr: np.ndarray, nv: int) -> np.ndarray:
    """Broadcast a scalar to ``nv`` entries, or check that a vector has ``nv`` entries."""
    if arr.ndim == 0:
        return np.full(nv, float(arr))
    if arr.shape[0] != nv:
        raise ParameterError(
            name, arr.tolist(), f"{nv} values (one per joint) or a scalar, found {arr.shape[0]}"
        )
    return arr


class Disturbance(ABC):
    """A joint-torque disturbance, a pure function of time."""

    @abstractmethod
    def torque(self, t: float, nv: int) -> np.ndarray:
        """Disturbance torque at time ``t`` [s] for ``nv`` joints, shape (nv,) [N m]."""

    @classmethod
    def from_config(cls, cfg: dict, nv: int) -> Disturbance:
        """From a validated section of this disturbance's ``type:`` (its keys are the
        constructor's arguments), checked now against ``nv`` joints rather than mid-run."""
        disturbance = cls(**{k: v for k, v in cfg.items() if k != "type"})
        disturbance.torque(0.0, nv)
        return disturbance


class NoDisturbance(Disturbance):
    """Zero torque."""

    def torque(self, t: float, nv: int) -> np.ndarray:
        return np.zeros(nv)

    def __repr__(self) -> str:
        return "NoDisturbance()"


class ConstantDisturbance(Disturbance):
    """Constant torque.

    Args:
        values: Torque [N m], one per joint (or a scalar applied to every joint).
    """

    def __init__(self, values):
        self.values = _array("values", values, "finite torques [N m], a scalar or one per joint")

    def torque(self, t: float, nv: int) -> np.ndarray:
        return np.array(_fit("values", self.values, nv), dtype=float)

    def __repr__(self) -> str:
        return f"ConstantDisturbance({self.values.tolist()})"


class PaperDisturbance(Disturbance):
    """The paper's disturbance ``[-A cos(w t), A sin(w t)]`` on the two-link arm.

    Args:
        amplitude: ``A`` [N m], ``>= 0``.
        frequency: ``w`` [rad/s], ``>= 0``.
    """

    def __init__(self, amplitude: float = 2.0, frequency: float = 2.0):
        self.amplitude = check_real("amplitude", amplitude, 0.0)
        self.frequency = check_real("frequency", frequency, 0.0)

    def torque(self, t: float, nv: int) -> np.ndarray:
        if nv != 2:
            raise ParameterError(
                "nv", nv, "2 joints: PaperDisturbance is defined for the paper's two-link arm"
            )
        wt = self.frequency * t
        return np.array([-self.amplitude * math.cos(wt), self.amplitude * math.sin(wt)])

    def __repr__(self) -> str:
        return f"PaperDisturbance(amplitude={self.amplitude!r}, frequency={self.frequency!r})"


class SinusoidDisturbance(Disturbance):
    """Per-joint sinusoids ``A_i sin(w_i t + phi_i)``.

    Each argument is a scalar (same for every joint) or one value per joint.

    Args:
        amplitudes: ``A_i`` [N m].
        frequencies: ``w_i`` [rad/s].
        phases: ``phi_i`` [rad].
    """

    def __init__(self, amplitudes, frequencies, phases=0.0):
        self.amplitudes = _array("amplitudes", amplitudes, "finite amplitudes [N m]")
        self.frequencies = _array("frequencies", frequencies, "finite frequencies [rad/s]")
        self.phases = _array("phases", phases, "finite phases [rad]")
        sizes = {a.shape[0] for a in (self.amplitudes, self.frequencies, self.phases) if a.ndim}
        if len(sizes) > 1:
            raise ParameterError(
                "amplitudes, frequencies, phases",
                sorted(sizes),
                "the same length (or scalars), found lengths " + ", ".join(map(str, sorted(sizes))),
            )

    def torque(self, t: float, nv: int) -> np.ndarray:
        a = _fit("amplitudes", self.amplitudes, nv)
        w = _fit("frequencies", self.frequencies, nv)
        phi = _fit("phases", self.phases, nv)
        return a * np.sin(w * t + phi)

    def __repr__(self) -> str:
        return (
            f"SinusoidDisturbance({self.amplitudes.tolist()}, {self.frequencies.tolist()}, "
            f"{self.phases.tolist()})"
        )


class RandomBoundedDisturbance(Disturbance):
    """Bounded random torque: piecewise-linear between knots every ``period`` seconds.

    Knot ``k`` (at ``t = k * period``) is uniform in ``[-bound, bound]`` per joint and drawn from
    ``numpy.random.default_rng([seed, k])``, so the torque is a pure function of ``t`` (a small
    cache of knots only saves time). For ``t < 0`` the value of knot 0 is returned.

    Args:
        bound: Largest absolute torque [N m], a scalar or one per joint, ``>= 0``.
        period: Knot spacing [s], ``> 0``.
        seed: Non-negative integer seed.
    """

    _CACHE_SIZE = 16

    def __init__(self, bound, period: float = 0.05, seed: int = 0):
        self.bound = _array("bound", bound, "finite bounds >= 0 [N m], a scalar or one per joint")
        if np.any(self.bound < 0.0):
            raise ParameterError("bound", bound, "finite bounds >= 0 [N m]")
        self.period = check_real("period", period, 0.0, strict=True)
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ParameterError("seed", seed, "a non-negative integer")
        self.seed = int(seed)
        self._cache: dict[tuple[int, int], np.ndarray] = {}

    def _knot(self, k: int, nv: int) -> np.ndarray:
        key = (k, nv)
        value = self._cache.get(key)
        if value is None:
            bound = _fit("bound", self.bound, nv)
            value = bound * np.random.default_rng([self.seed, k]).uniform(-1.0, 1.0, nv)
            if len(self._cache) >= self._CACHE_SIZE:
                self._cache.clear()
            self._cache[key] = value
        return value

    def torque(self, t: float, nv: int) -> np.ndarray:
        s = max(float(t), 0.0) / self.period
        k = math.floor(s)
        w = s - k
        lo = self._knot(k, nv)
        if w == 0.0:
            return lo.copy()
        return lo + w * (self._knot(k + 1, nv) - lo)

    def __repr__(self) -> str:
        return (
            f"RandomBoundedDisturbance(bound={self.bound.tolist()}, period={self.period!r}, "
            f"seed={self.seed!r})"
        )


#: Disturbances by name (for scenario files).
DISTURBANCES = {
    "none": NoDisturbance,
    "paper": PaperDisturbance,
    "constant": ConstantDisturbance,
    "sinusoid": SinusoidDisturbance,
    "random": RandomBoundedDisturbance,
}

_PAPER = constructor_defaults(PaperDisturbance)
_RANDOM = constructor_defaults(RandomBoundedDisturbance)
NoDisturbance.SCHEMA = Section({}, "no disturbance")
PaperDisturbance.SCHEMA = Section({
    "amplitude": Float("A of [-A cos(w t), A sin(w t)]", unit="N m", default=_PAPER["amplitude"]),
    "frequency": Float("w", unit="rad/s", default=_PAPER["frequency"]),
}, "the paper's tau_d = [-2 cos 2t, 2 sin 2t] (two joints)")
ConstantDisturbance.SCHEMA = Section({
    "values": Vector("torque per joint (or one for all)", unit="N m", scalar_ok=True),
}, "constant torque")
SinusoidDisturbance.SCHEMA = Section({
    "amplitudes": Vector("per joint", unit="N m", scalar_ok=True),
    "frequencies": Vector("per joint", unit="rad/s", scalar_ok=True),
    "phases": Vector("per joint", unit="rad", scalar_ok=True,
                     default=constructor_defaults(SinusoidDisturbance)["phases"]),
}, "a sinusoid per joint")
RandomBoundedDisturbance.SCHEMA = Section({
    "bound": Vector("bound per joint (or one)", unit="N m", scalar_ok=True, min=0.0),
    "period": Float("knot spacing", unit="s", default=_RANDOM["period"], min=0.0,
                    min_inclusive=False),
    "seed": Int("seed", default=_RANDOM["seed"], min=0),
}, "seeded bounded random, piecewise linear")

#: The ``disturbance`` section of a scenario.
SCHEMA = OneOf({name: cls.SCHEMA for name, cls in DISTURBANCES.items()},
               "joint torque disturbance tau_d(t)", default_variant="none", default={})
