"""Linear spring-damper contact (the "traditional spring")."""

from __future__ import annotations

from vicontrol.config.defaults import constructor_defaults
from vicontrol.config.engine import Float, Section
from vicontrol.environment.base import ContactModel, check_real


class LinearSpringDamper(ContactModel):
    """``F = max(0, k D + b D')`` for ``D > 0``, else 0.

    The damping force is clipped so that the total force never pulls, even when the point leaves
    the surface fast.

    Args:
        stiffness: ``k`` [N/m], ``> 0``.
        damping: ``b`` [N s/m], ``>= 0``.
    """

    name = "linear"
    __slots__ = ("k", "b")

    def __init__(self, stiffness: float, damping: float = 0.0):
        self.k = check_real("stiffness", stiffness, 0.0, strict=True)
        self.b = check_real("damping", damping, 0.0)

    def force(self, depth: float, depth_rate: float = 0.0) -> float:
        if depth <= 0.0:
            return 0.0
        return self._clip(self.k * depth + self.b * depth_rate)

    def stiffness(self, depth: float) -> float:
        return self.k if depth >= 0.0 else 0.0

    def __repr__(self) -> str:
        return f"LinearSpringDamper(stiffness={self.k!r}, damping={self.b!r})"


LinearSpringDamper.SCHEMA = Section({
    "stiffness": Float("spring stiffness k", unit="N/m", min=0.0, min_inclusive=False),
    "damping": Float("damping b (the total force is clipped so it never pulls)", unit="N s/m",
                     default=constructor_defaults(LinearSpringDamper)["damping"], min=0.0),
}, "linear spring-damper F = k D + b D'")
