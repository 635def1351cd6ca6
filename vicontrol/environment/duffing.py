"""Duffing (cubic) contact of the paper, Eq. (5) / Eq. (15): ``f = a1 D + a2 D^3``."""

from __future__ import annotations

import math

from vicontrol.config.defaults import constructor_defaults
from vicontrol.config.engine import Float, Section
from vicontrol.environment.base import ContactModel, check_real
from vicontrol.exceptions import ParameterError


class Duffing(ContactModel):
    """Cubic hardening spring ``f = a1 D + a2 D^3`` for ``D > 0``, else 0 (no damping).

    ``force``, ``stiffness``, ``force_rate`` and ``force_accel`` are unilateral (0 for ``D < 0``).
    :meth:`depth_for_force` inverts the odd extension ``a1 D + a2 D^3`` for any real force.

    Args:
        a1: Linear coefficient [N/m], ``>= 0``.
        a2: Cubic coefficient [N/m^3], ``>= 0``; ``a1 + a2 > 0``.
    """

    name = "duffing"
    __slots__ = ("a1", "a2")

    def __init__(self, a1: float, a2: float):
        self.a1 = check_real("a1", a1, 0.0)
        self.a2 = check_real("a2", a2, 0.0)
        if self.a1 + self.a2 <= 0.0:
            raise ParameterError("a1 + a2", self.a1 + self.a2, "a1 + a2 > 0 (not both zero)")

    @classmethod
    def from_paper(cls, mass: float, omega0: float = 0.2, beta0_sq_eps: float = 0.4) -> Duffing:
        """The paper's coefficients, Eq. (15), with ``D`` of Eq. (5) in centimetres.

        ``a1 = 1e2 m omega0^2`` and ``a2 = 1e6 m (3/4) beta0^2 eps``; with ``m = 2 kg`` and the
        paper's ``omega0 = 0.2``, ``beta0^2 eps = 0.4``: ``a1 = 8 N/m``, ``a2 = 6e5 N/m^3``.

        Args:
            mass: ``m`` [kg], ``> 0``.
            omega0: ``omega0`` of Eq. (5), ``>= 0``.
            beta0_sq_eps: ``beta0^2 eps`` of Eq. (5), ``>= 0``.
        """
        m = check_real("mass", mass, 0.0, strict=True)
        w0 = check_real("omega0", omega0, 0.0)
        be = check_real("beta0_sq_eps", beta0_sq_eps, 0.0)
        return cls(1e2 * m * w0 * w0, 1e6 * m * 0.75 * be)

    @classmethod
    def from_config(cls, cfg: dict) -> Duffing:
        """From a validated Duffing section: the paper's form, with ``a1`` or ``a2`` replacing
        its coefficient when given (so a sweep over ``a1`` alone keeps the cubic term)."""
        paper = cls.from_paper(cfg["mass"], cfg["omega0"], cfg["beta0_sq_eps"])
        a1 = paper.a1 if cfg["a1"] is None else cfg["a1"]
        a2 = paper.a2 if cfg["a2"] is None else cfg["a2"]
        return cls(a1, a2)

    def force(self, depth: float, depth_rate: float = 0.0) -> float:
        if depth <= 0.0:
            return 0.0
        return float(depth * (self.a1 + self.a2 * depth * depth))

    def stiffness(self, depth: float) -> float:
        """The paper's ``g(D) = a1 + 3 a2 D^2`` [N/m] for ``D >= 0``, 0 for ``D < 0``."""
        if depth < 0.0:
            return 0.0
        return float(self.a1 + 3.0 * self.a2 * depth * depth)

    def force_rate(self, depth: float, depth_rate: float) -> float:
        """``df/dt = g(D) D'`` [N/s]."""
        return self.stiffness(depth) * depth_rate

    def force_accel(self, depth: float, depth_rate: float, depth_accel: float) -> float:
        """``d2f/dt2 = g(D) D'' + 6 a2 D D'^2`` [N/s^2]."""
        if depth < 0.0:
            return 0.0
        return float(
            self.stiffness(depth) * depth_accel + 6.0 * self.a2 * depth * depth_rate * depth_rate
        )

    def depth_for_force(self, force: float) -> float:
        """Unique real ``D`` [m] with ``a1 D + a2 D^3 = force`` (odd extension, any real force)."""
        f = float(force)
        if f == 0.0:
            return 0.0
        a1, a2 = self.a1, self.a2
        af = abs(f)
        if a2 == 0.0:
            d = af / a1
        elif a1 == 0.0:
            d = (af / a2) ** (1.0 / 3.0)
        else:
            # Cardano for D^3 + p D - q = 0, q > 0, in a cancellation-free form:
            # D = u + v with u v = -p/3, u^3 + v^3 = q, so D = q / (u^2 + p/3 + v^2).
            p3 = a1 / (3.0 * a2)
            h = 0.5 * af / a2
            u = (h + math.hypot(h, p3**1.5)) ** (1.0 / 3.0)
            v = p3 / u
            d = 2.0 * h / (u * u + p3 + v * v)
        # One Newton polish (f is increasing and convex for D > 0).
        d -= (d * (a1 + a2 * d * d) - af) / (a1 + 3.0 * a2 * d * d)
        return math.copysign(d, f)

    def secant_stiffness(self, force: float) -> float:
        """``force / depth_for_force(force)`` [N/m]; ``a1`` at zero force."""
        if force == 0.0:
            return self.a1
        return float(force) / self.depth_for_force(force)

    def __repr__(self) -> str:
        return f"Duffing(a1={self.a1!r}, a2={self.a2!r})"


_PAPER = constructor_defaults(Duffing.from_paper)
Duffing.SCHEMA = Section({
    "a1": Float("linear coefficient of f = a1 D + a2 D^3 (Eq. 15); null: from the paper's form "
                "(mass, omega0)", unit="N/m", default=None, min=0.0),
    "a2": Float("cubic coefficient; null: from the paper's form (mass, beta0_sq_eps)",
                unit="N/m^3", default=None, min=0.0),
    "mass": Float("m of Eq. (5), the paper's 'mass of the rigid manipulator'", unit="kg",
                  default=2.0, min=0.0, min_inclusive=False),
    "omega0": Float("omega_0 of Eq. (5)", unit="-", default=_PAPER["omega0"], min=0.0),
    "beta0_sq_eps": Float("beta_0^2 epsilon of Eq. (5)", unit="-",
                          default=_PAPER["beta0_sq_eps"], min=0.0),
}, "Duffing contact model of Eq. (5)/(15), a1 = 1e2 m omega0^2, a2 = 1e6 m 3/4 beta0^2 eps "
   "(the paper's centimetre scaling); a1 or a2 given explicitly replaces that coefficient")
