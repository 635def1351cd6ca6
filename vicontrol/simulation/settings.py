"""Time and safety settings of a run, and their scenario section (``simulation``)."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from vicontrol.config.engine import Bool, Float, Int, Section, Str
from vicontrol.exceptions import ParameterError

INTEGRATORS = ("rk4", "euler")
LIMIT_POLICIES = ("stop", "warn", "ignore")
ENGINES = ("compiled", "python")


@dataclass(frozen=True)
class SimulationSettings:
    """Time and safety settings of a run.

    Attributes:
        duration: Simulated time [s] (> 0).
        dt: Integration step [s] (> 0).
        control_period: Controller and generator period ``lambda`` [s], a whole multiple of
            ``dt`` and at most ``duration``.
        integrator: ``"rk4"`` or ``"euler"`` (semi-implicit Euler).
        joint_limits: What a joint outside its URDF position limits does: ``"stop"`` the run,
            ``"warn"`` once per joint, or ``"ignore"``.
        divergence_bound: Stop when ``|X - X_r|`` exceeds this [m].
        max_force: Stop when the contact force exceeds this [N] (``None``: no limit).
        max_depth: Stop when the penetration exceeds this [m], the contact model's valid range
            (``None``: no limit).
        strict_limits: Stop when the controller's torque was clipped by the effort or rate
            limit (otherwise it is clipped and counted).
        manipulability_warning: Warn (once) when the manipulability the controller reports
            drops below this [m^m]; ``None`` never warns.
        saturation_tolerance_pct: A run that reaches its end with a torque clipped during more
            than this share of its time ends ``completed_degraded`` [%].
        velocity_breaches_tolerated: A run with more episodes of a joint above its URDF
            velocity limit ends ``completed_degraded``.
        engine: The loop that runs: ``"compiled"`` (the C++ core; it falls back to the Python
            loop, with a warning, for what it does not cover) or ``"python"`` (the readable
            reference loop).
    """

    duration: float = 20.0
    dt: float = 1e-3
    control_period: float = 1e-3
    integrator: str = "rk4"
    joint_limits: str = "stop"
    divergence_bound: float = 1.0
    max_force: float | None = None
    max_depth: float | None = None
    strict_limits: bool = False
    manipulability_warning: float | None = 1e-3
    saturation_tolerance_pct: float = 1.0
    velocity_breaches_tolerated: int = 0
    engine: str = "compiled"

    def __post_init__(self):
        for name in ("duration", "dt", "control_period", "divergence_bound"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ParameterError(name, v, "a positive number of seconds" if name != \
                                     "divergence_bound" else "a positive distance [m]")
        if self.control_period > self.duration:
            raise ParameterError(
                "control_period", self.control_period,
                f"at most duration = {self.duration:g} s (with a longer period the run would "
                "end before its first control step and simulate nothing)")
        ratio = self.control_period / self.dt
        if abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio) or round(ratio) < 1:
            raise ParameterError(
                "control_period", self.control_period,
                f"a whole multiple of dt = {self.dt:g} s (got {ratio:.6g} dt)")
        if self.integrator not in INTEGRATORS:
            raise ParameterError("integrator", self.integrator, " or ".join(map(repr, INTEGRATORS)))
        if self.joint_limits not in LIMIT_POLICIES:
            raise ParameterError("joint_limits", self.joint_limits,
                                 " or ".join(map(repr, LIMIT_POLICIES)))
        if self.max_force is not None and not (math.isfinite(self.max_force)
                                               and self.max_force > 0):
            raise ParameterError("max_force", self.max_force, "a positive force [N] or None")
        if self.max_depth is not None and not (math.isfinite(self.max_depth)
                                               and self.max_depth > 0):
            raise ParameterError("max_depth", self.max_depth, "a positive depth [m] or None")
        if not (math.isfinite(self.saturation_tolerance_pct)
                and 0.0 <= self.saturation_tolerance_pct <= 100.0):
            raise ParameterError("saturation_tolerance_pct", self.saturation_tolerance_pct,
                                 "a share of the run's time, 0 <= x <= 100 [%]")
        if not (isinstance(self.velocity_breaches_tolerated, int)
                and self.velocity_breaches_tolerated >= 0):
            raise ParameterError("velocity_breaches_tolerated", self.velocity_breaches_tolerated,
                                 "a non-negative whole number")
        if self.engine not in ENGINES:
            raise ParameterError("engine", self.engine, " or ".join(map(repr, ENGINES)))
        mw = self.manipulability_warning
        if mw is not None and not (math.isfinite(mw) and mw >= 0):
            raise ParameterError("manipulability_warning", mw, "a non-negative number or None")

    @classmethod
    def from_config(cls, cfg: dict) -> SimulationSettings:
        """From a validated ``simulation`` section (its keys are the fields)."""
        return cls(**cfg)

    @property
    def substeps(self) -> int:
        """Integration steps per controller step."""
        return int(round(self.control_period / self.dt))

    @property
    def n_steps(self) -> int:
        """Controller steps of a run (the record's samples): ``t = 0, T, ..., duration``."""
        return int(math.floor(self.duration / self.control_period + 1e-9)) + 1


_D = {f.name: f.default for f in fields(SimulationSettings)}
_POS = {"min": 0.0, "min_inclusive": False}
#: The ``simulation`` section of a scenario (its keys are the settings' fields).
SCHEMA = Section({
    "duration": Float("simulated time", unit="s", default=_D["duration"], **_POS),
    "dt": Float("integration step", unit="s", default=_D["dt"], **_POS),
    "control_period": Float("controller period lambda, a whole multiple of dt", unit="s",
                            default=_D["control_period"], **_POS),
    "integrator": Str("rk4 or euler (semi-implicit)", default=_D["integrator"],
                      choices=INTEGRATORS),
    "joint_limits": Str("on leaving URDF joint limits: stop, warn or ignore",
                        default=_D["joint_limits"], choices=LIMIT_POLICIES),
    "divergence_bound": Float("stop when |X - X_r| exceeds this", unit="m",
                              default=_D["divergence_bound"], **_POS),
    "max_force": Float("stop when the contact force exceeds this; null: no limit", unit="N",
                       default=_D["max_force"], **_POS),
    "max_depth": Float("stop when the penetration exceeds this (the contact model's valid "
                       "range); null: no limit", unit="m", default=_D["max_depth"], **_POS),
    "strict_limits": Bool("stop when a torque is clipped by the effort or rate limit "
                          "(false: clip and count)", default=_D["strict_limits"]),
    "manipulability_warning": Float("warn once when the manipulability drops below this; "
                                    "0: never", unit="m^m",
                                    default=_D["manipulability_warning"], min=0.0),
    "saturation_tolerance_pct": Float(
        "a run with a torque clipped for more than this share of its time ends "
        "completed_degraded", unit="%", default=_D["saturation_tolerance_pct"], min=0.0,
        max=100.0),
    "velocity_breaches_tolerated": Int(
        "a run with more episodes of a joint above its URDF velocity limit ends "
        "completed_degraded", default=_D["velocity_breaches_tolerated"], min=0),
    "engine": Str("the loop: compiled (the C++ core, falling back to python with a warning for "
                  "what it does not cover) or python (the reference loop)",
                  default=_D["engine"], choices=ENGINES),
}, "time and safety", default={})
