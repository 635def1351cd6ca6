"""A 6-axis force/torque sensor model: bias, seeded Gaussian noise and a first-order low-pass.

The sensor reads the wrench ``[f; tau]`` the robot exerts on the environment at the task frame
(world axes, torque about the frame's origin; :func:`~vicontrol.robot.task_frame.contact_wrench`).
The force and the torque have their own noise, bias and generator: the force noise draws from
``default_rng(seed)`` exactly as the 3-axis sensor of earlier versions did (the same sequence),
the torque noise from ``default_rng([seed, 1])``. Both pass through the same filter. A sensor
at another ``frame`` measures the torque about that frame's origin ``p_s``:
:func:`wrench_about` moves a wrench from one origin to another.
"""

from __future__ import annotations

import math

import numpy as np

from vicontrol.config.defaults import constructor_defaults
from vicontrol.config.engine import Float, Int, Section, Str, Vector
from vicontrol.environment.base import check_real
from vicontrol.exceptions import ParameterError


class ForceSensor:
    """Measured force = low-pass(true force + bias + noise).

    The default is a perfect sensor (returns a copy of the input). When ``cutoff_hz`` is set the
    filter ``y += alpha (x - y)`` uses the exact discretisation ``alpha = 1 - exp(-2 pi fc dt)``
    of a first-order lag; its state starts at the first raw sample (no start-up transient).

    Args:
        noise_std: Standard deviation of the white Gaussian force noise per axis [N], ``>= 0``.
        bias: Constant force offset [N], a scalar or shape (3,); ``None`` for none.
        cutoff_hz: Low-pass cut-off frequency [Hz], ``> 0``, or ``None`` for no filter.
        seed: Seed of ``numpy.random.default_rng``.
        torque_noise_std: Standard deviation of the torque noise per axis [N m], ``>= 0``.
        torque_bias: Constant torque offset [N m], a scalar or shape (3,); ``None`` for none.
        frame: The frame whose origin the sensor measures the torque about (world axes);
            ``None``: the task frame. The simulator moves the measured wrench to the task frame
            (``tau_o = tau_s - (p_o - p_s) x f``), so the force noise reaches the task torque
            through the lever arm.
    """

    __slots__ = ("noise_std", "bias", "torque_noise_std", "torque_bias", "cutoff_hz", "seed",
                 "frame", "_rng", "_torque_rng", "_y", "_ty", "_dt", "_alpha")

    def __init__(self, noise_std: float = 0.0, bias=None, cutoff_hz: float | None = None, seed=0,
                 torque_noise_std: float = 0.0, torque_bias=None, frame: str | None = None):
        self.noise_std = check_real("noise_std", noise_std, 0.0)
        self.bias = _bias("bias", bias, "N")
        self.torque_noise_std = check_real("torque_noise_std", torque_noise_std, 0.0)
        self.torque_bias = _bias("torque_bias", torque_bias, "N m")
        if frame is not None and not isinstance(frame, str):
            raise ParameterError("frame", frame, "a frame name of the robot, or None (the task "
                                 "frame)")
        self.frame = frame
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
        return cls(cfg["noise_std"], cfg["bias"], cfg["cutoff_hz"], cfg["seed"],
                   cfg["torque_noise_std"], cfg["torque_bias"], cfg["frame"])

    def reset(self) -> None:
        """Restore the initial state: the same noise sequences again and empty filters."""
        self._rng = np.random.default_rng(self.seed)
        self._torque_rng = np.random.default_rng([self.seed, 1])
        self._y = None
        self._ty = None

    @property
    def is_perfect(self) -> bool:
        """True when the sensor returns its input unchanged (no noise, bias or filter)."""
        return (self.noise_std == 0.0 and not self.bias.any() and self.cutoff_hz is None
                and self.torque_noise_std == 0.0 and not self.torque_bias.any())

    def measure_wrench(self, wrench, dt: float) -> np.ndarray:
        """Measured wrench ``[f; tau]`` [N, N m], shape (6,), for the true ``wrench`` over a
        step ``dt`` [s]: the force as :meth:`measure`, the torque with its own noise and bias
        through the same filter."""
        w = np.asarray(wrench, dtype=float)
        if w.shape != (6,):
            raise ParameterError("wrench", wrench, "a 6-vector [N, N m] (force; torque)")
        force = self.measure(w[:3], dt)
        tau = w[3:] + self.torque_bias
        if self.torque_noise_std > 0.0:
            tau = tau + self.torque_noise_std * self._torque_rng.standard_normal(3)
        if self.cutoff_hz is not None:
            if self._ty is None:
                self._ty = tau.copy()
            else:
                self._ty += self._alpha * (tau - self._ty)
                tau = self._ty.copy()
        return np.concatenate([force, tau])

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

    def reading(self, wrench, period: float, origins=None):
        """The reading of the true ``wrench`` at the task frame (the force alone, 3 values,
        without rotation task axes; ``[f; tau]`` with them), moved back to the task frame's
        origin when the sensor measures about another frame's: ``origins`` then gives
        ``(p_o, p_s)``, the task frame's and the sensor frame's origins [m, world] (a
        callable, called only then)."""
        if len(wrench) == 3:
            return self.measure(wrench, period)
        if origins is None:
            return self.measure_wrench(wrench, period)
        p_o, p_s = origins()
        return wrench_about(self.measure_wrench(wrench_about(wrench, p_o, p_s), period),
                            p_s, p_o)

    def __repr__(self) -> str:
        return (
            f"ForceSensor(noise_std={self.noise_std!r}, bias={self.bias.tolist()}, "
            f"cutoff_hz={self.cutoff_hz!r}, seed={self.seed!r}, "
            f"torque_noise_std={self.torque_noise_std!r}, "
            f"torque_bias={self.torque_bias.tolist()}, frame={self.frame!r})"
        )


def wrench_about(wrench, origin, new_origin) -> np.ndarray:
    """The wrench ``[f; tau]`` about ``origin`` [m, world] taken about ``new_origin``:
    ``[f; tau + (origin - new_origin) x f]`` (world axes)."""
    w = np.asarray(wrench, float)
    r = np.asarray(origin, float) - np.asarray(new_origin, float)
    return np.concatenate([w[:3], w[3:] + np.cross(r, w[:3])])


def _bias(name: str, value, unit: str) -> np.ndarray:
    """A bias as a read-only 3-vector (``None``: zeros)."""
    if value is None:
        b = np.zeros(3)
    else:
        try:
            b = np.broadcast_to(np.asarray(value, dtype=float), (3,)).copy()
        except (TypeError, ValueError):
            raise ParameterError(name, value, f"a finite scalar or 3-vector [{unit}]") from None
        if not np.all(np.isfinite(b)):
            raise ParameterError(name, value, f"a finite scalar or 3-vector [{unit}]")
    b.setflags(write=False)
    return b


_D = constructor_defaults(ForceSensor)
#: The ``sensing`` section of a scenario.
SCHEMA = Section({
    "noise_std": Float("Gaussian noise std per axis", unit="N", default=_D["noise_std"], min=0.0),
    "bias": Vector("constant bias (world axes, or one)", unit="N", scalar_ok=True,
                   default=_D["bias"]),
    "cutoff_hz": Float("first-order low-pass cut-off; null: none", unit="Hz",
                       default=_D["cutoff_hz"], min=0.0, min_inclusive=False),
    "seed": Int("seed of the noise (the torque noise draws from the seed sequence [seed, 1])",
                default=_D["seed"], min=0),
    "torque_noise_std": Float("Gaussian noise std of the torque per axis", unit="N m",
                              default=_D["torque_noise_std"], min=0.0),
    "torque_bias": Vector("constant torque bias (world axes, or one)", unit="N m",
                          scalar_ok=True, default=_D["torque_bias"]),
    "frame": Str("frame about whose origin the sensor measures the torque (world axes; the "
                 "wrench is moved to the task frame for the controller); null: the task frame",
                 default=_D["frame"]),
}, "6-axis force/torque sensor at the task frame", default={})
