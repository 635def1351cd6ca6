"""A planar environment surface.

The surface is the plane through ``point`` with unit ``normal`` pointing OUT of the environment
(into free space). The paper's wall at ``x = 1 m`` is ``Surface((1, 0, 0), (-1, 0, 0))``: the
robot lives at ``x < 1`` and penetrates the wall when ``x > 1``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from vicontrol.exceptions import ParameterError


def _vector3(name: str, value: object) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError(name, value, "a finite 3-vector") from None
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ParameterError(name, value, "a finite 3-vector")
    return arr


class Surface:
    """A plane given by a point [m] and an outward normal (normalised on construction).

    Args:
        point: A point on the plane, world frame [m], shape (3,).
        normal: Normal pointing out of the environment, shape (3,); any non-zero length.

    Raises:
        ParameterError: ``point`` or ``normal`` is not a finite 3-vector, or ``normal`` is zero.
    """

    __slots__ = ("point", "normal", "_px", "_py", "_pz", "_nx", "_ny", "_nz")

    def __init__(self, point, normal):
        p = _vector3("point", point)
        n = _vector3("normal", normal)
        length = math.sqrt(float(n @ n))
        if not length > 0.0 or not math.isfinite(length):
            raise ParameterError("normal", normal, "a finite 3-vector of non-zero length")
        n = n / length
        p.setflags(write=False)
        n.setflags(write=False)
        self.point = p
        self.normal = n
        self._px, self._py, self._pz = (float(c) for c in p)
        self._nx, self._ny, self._nz = (float(c) for c in n)

    @classmethod
    def from_config(cls, config) -> Surface:
        """The surface of a scenario's ``environment.surface`` section (also in a saved run).

        Args:
            config: A mapping with ``point`` [m] and ``normal`` (each a 3-vector, world frame);
                other keys are ignored.

        Raises:
            ParameterError: ``config`` is not a mapping with both keys, or a value is not a
                valid 3-vector (see the constructor).
        """
        missing = ([key for key in ("point", "normal") if key not in config]
                   if isinstance(config, Mapping) else ["point", "normal"])
        if missing:
            raise ParameterError("surface", config, "a mapping with the keys 'point' and "
                                 f"'normal' (missing: {', '.join(map(repr, missing))})")
        return cls(config["point"], config["normal"])

    def signed_distance(self, p) -> float:
        """Signed distance ``(p - point) . normal`` [m], positive outside the environment."""
        return float(
            (p[0] - self._px) * self._nx
            + (p[1] - self._py) * self._ny
            + (p[2] - self._pz) * self._nz
        )

    def penetration(self, p) -> float:
        """Penetration depth ``D = max(0, -signed_distance(p))`` [m]."""
        d = -self.signed_distance(p)
        return d if d > 0.0 else 0.0

    def penetration_rate(self, v) -> float:
        """Rate ``dD/dt = -(v . normal)`` [m/s] of the depth for a point moving at ``v`` [m/s]."""
        return float(-(v[0] * self._nx + v[1] * self._ny + v[2] * self._nz))

    def __repr__(self) -> str:
        return f"Surface(point={self.point.tolist()}, normal={self.normal.tolist()})"
