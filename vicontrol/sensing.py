"""A force/torque sensor model: bias, seeded Gaussian noise and a first-order low-pass."""

from __future__ import annotations

import math

import numpy as np

from vicontrol.config.defaults import constructor_defaults
from vicontrol.config.engine import Float, Int, Section, Vector
from vicontrol.environment.base import check_real
from vicontrol.exceptions import ParameterError


class ForceSensor:
    """Measured force = low-pass(true force + bias + noise).

    The default is a perfect sensor (returns a copy of the input). When ``cutoff_hz`` is set the
    filter ``y += alpha (x - y)`` uses the exact discretisation ``alpha = 1 - exp(-2 pi fc dt)``
    of a first-order lag; its state starts at the first raw sample (no start-up transient).

    Args:
        noise_std: Standard deviation of the white Gaussian noise per axis [N], ``>= 0``.
        bias: Constant offset [N], a scalar or shape (3,); ``None`` for none.
        cutoff_hz: Low-pass cut-off frequency [Hz], ``> 0``, or ``None`` for no filter.
        seed: Seed of ``numpy.random.default_rng``.
    """

    __slots__ = ("noise_std", "bias", "cutoff_hz", "seed", "_rng", "_y", "_dt", "_alpha")

    def __init__(self, noise_std: float = 0.0, bias=None, cutoff_hz: float | None = None, seed=0):
        self.noise_std = check_real("noise_std", noise_std, 0.0)
        if bias is None:
            b = np.zeros(3)
        else:
            try:
                b = np.broadcast_to(np.asarray(bias, dtype=float), (3,)).copy()
            except (TypeError, ValueError):
                raise ParameterError("bias", bias, "a finite scalar or 3-vector [N]") from None
            if not np.all(np.isfinite(b)):
                raise ParameterError("bias", bias, "a finite scalar or 3-vector [N]")
        b.setflags(write=False)
        self.bias = b
        self.cutoff_hz = (
            None if cutoff_hz is None else check_real("cutoff_hz", cutoff_hz, 0.0, strict=True)
        )
        self.seed = seed
        self._dt = None
        self._alpha = 1.0
        self.reset()

    @classmethod
    def from_config(cls, cfg: dict) -> ForceSensor:
        """From a validated ``sensing`` section."""
        return cls(cfg["noise_std"], cfg["bias"], cfg["cutoff_hz"], cfg["seed"])

    def reset(self) -> None:
        """Restore the initial state: the same noise sequence again and an empty filter."""
        self._rng = np.random.default_rng(self.seed)
        self._y = None

    @property
    def is_perfect(self) -> bool:
        """True when the sensor returns its input unchanged (no noise, bias or filter)."""
        return self.noise_std == 0.0 and not self.bias.any() and self.cutoff_hz is None

    def measure(self, force, dt: float) -> np.ndarray:
        """Measured force [N], shape (3,), for the true ``force`` [N] over a step ``dt`` [s]."""
        x = np.array(force, dtype=float)
        if x.shape != (3,):
            raise ParameterError("force", force, "a 3-vector [N]")
        x += self.bias
        if self.noise_std > 0.0:
            x += self.noise_std * self._rng.standard_normal(3)
        if self.cutoff_hz is None:
            return x
        if self._y is None:
            self._y = x.copy()
            return x
        if dt != self._dt:
            if not dt > 0.0:
                raise ParameterError("dt", dt, "a time step > 0 [s]")
            self._dt = dt
            self._alpha = 1.0 - math.exp(-2.0 * math.pi * self.cutoff_hz * dt)
        y = self._y
        y += self._alpha * (x - y)
        return y.copy()

    def __repr__(self) -> str:
        return (
            f"ForceSensor(noise_std={self.noise_std!r}, bias={self.bias.tolist()}, "
            f"cutoff_hz={self.cutoff_hz!r}, seed={self.seed!r})"
        )


_D = constructor_defaults(ForceSensor)
#: The ``sensing`` section of a scenario.
SCHEMA = Section({
    "noise_std": Float("Gaussian noise std per axis", unit="N", default=_D["noise_std"], min=0.0),
    "bias": Vector("constant bias (world axes, or one)", unit="N", scalar_ok=True,
                   default=_D["bias"]),
    "cutoff_hz": Float("first-order low-pass cut-off; null: none", unit="Hz",
                       default=_D["cutoff_hz"], min=0.0, min_inclusive=False),
    "seed": Int("seed of the noise", default=_D["seed"], min=0),
}, "force sensor", default={})
