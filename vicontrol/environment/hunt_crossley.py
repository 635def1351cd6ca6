"""Hunt-Crossley contact: nonlinear spring with depth-dependent damping."""

from __future__ import annotations

from vicontrol.config.defaults import constructor_defaults
from vicontrol.config.engine import Float, Section
from vicontrol.environment.base import ContactModel, check_real


class HuntCrossley(ContactModel):
    """``F = max(0, k D^n + lam D^n D')`` for ``D > 0``, else 0.

    The damping vanishes with the depth, so the force is continuous at first contact; it is
    clipped so that it never pulls when the point leaves fast.

    Args:
        stiffness: ``k`` [N/m^n], ``> 0``.
        exponent: ``n`` [-], ``>= 1`` (1.5 for Hertzian contact).
        damping: ``lam`` [N s/m^(n+1)], ``>= 0``.
    """

    name = "hunt_crossley"
    __slots__ = ("k", "n", "lam")

    def __init__(self, stiffness: float, exponent: float = 1.5, damping: float = 0.0):
        self.k = check_real("stiffness", stiffness, 0.0, strict=True)
        self.n = check_real("exponent", exponent, 1.0)
        self.lam = check_real("damping", damping, 0.0)

    def force(self, depth: float, depth_rate: float = 0.0) -> float:
        if depth <= 0.0:
            return 0.0
        return self._clip(depth**self.n * (self.k + self.lam * depth_rate))

    def stiffness(self, depth: float) -> float:
        if depth > 0.0:
            return self.k * self.n * depth ** (self.n - 1.0)
        if depth == 0.0 and self.n == 1.0:
            return self.k
        return 0.0

    def __repr__(self) -> str:
        return f"HuntCrossley(stiffness={self.k!r}, exponent={self.n!r}, damping={self.lam!r})"


_D = constructor_defaults(HuntCrossley)
HuntCrossley.SCHEMA = Section({
    "stiffness": Float("k of F = k D^n + lambda D^n D'", unit="N/m^n", min=0.0,
                       min_inclusive=False),
    "exponent": Float("n", unit="-", default=_D["exponent"], min=1.0),
    "damping": Float("lambda", unit="N s/m^(n+1)", default=_D["damping"], min=0.0),
}, "Hunt-Crossley F = k D^n + lambda D^n D'")
