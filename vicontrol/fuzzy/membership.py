"""Gaussian membership functions for one input of a fuzzy logic system.

A :class:`GaussianMembership` holds ``q`` Gaussian fuzzy sets of one scalar input ``x``:

    ``mu_l(x) = exp(-((x - c_l) / w_l)^2)``,  ``l = 1..q``,

with centres ``c_l`` and widths ``w_l`` in the unit of ``x``. The fuzzy system works with
``log mu_l(x) = -((x - c_l) / w_l)^2`` (:meth:`GaussianMembership.log_membership`), which never
underflows, so that the basis of :class:`~vicontrol.fuzzy.system.FuzzySystem` stays finite far
outside the centres.
"""

from __future__ import annotations

import math

import numpy as np

from vicontrol.exceptions import ParameterError

#: Default ratio ``width / spacing`` of :meth:`GaussianMembership.uniform`: neighbouring sets
#: cross at ``exp(-1) ~= 0.37``.
DEFAULT_OVERLAP = 0.5


class GaussianMembership:
    """``q`` Gaussian membership functions of one scalar input.

    Args:
        centres: Centres ``c_l`` [unit of the input], ``q >= 1`` finite numbers.
        widths: Widths ``w_l`` [unit of the input], ``q`` finite numbers ``> 0`` (a scalar is
            used for every set).

    Raises:
        ParameterError: Empty or non-finite centres, widths of another length, widths ``<= 0``.
    """

    def __init__(self, centers, widths):
        c = np.atleast_1d(np.asarray(centers, dtype=float))
        if c.ndim != 1 or c.size == 0 or not np.all(np.isfinite(c)):
            raise ParameterError("centers", centers, "a non-empty 1-D sequence of finite numbers")
        w = np.asarray(widths, dtype=float)
        if w.ndim == 0:
            w = np.full(c.shape, float(w))
        if w.shape != c.shape:
            raise ParameterError(
                "widths", widths, f"a positive number or {c.size} positive numbers (one per centre)"
            )
        if not np.all(np.isfinite(w)) or np.any(w <= 0.0):
            raise ParameterError("widths", widths, "finite numbers > 0")
        self._centers = c
        self._widths = w
        self._centers.setflags(write=False)
        self._widths.setflags(write=False)

    @property
    def centers(self) -> np.ndarray:
        """Centres ``c_l`` (read-only, shape ``(q,)``) [unit of the input]."""
        return self._centers

    @property
    def widths(self) -> np.ndarray:
        """Widths ``w_l`` (read-only, shape ``(q,)``) [unit of the input]."""
        return self._widths

    @property
    def count(self) -> int:
        """Number ``q`` of membership functions."""
        return int(self._centers.size)

    def __len__(self) -> int:
        return self.count

    def __repr__(self) -> str:
        return (
            f"GaussianMembership(centers={self._centers.tolist()!r}, "
            f"widths={self._widths.tolist()!r})"
        )

    def log_membership(self, x) -> np.ndarray:
        """Return ``log mu_l(x) = -((x - c_l) / w_l)^2`` (dimensionless).

        Args:
            x: Input values of any shape ``(...)`` [unit of the input].

        Returns:
            Array of shape ``(..., q)``; finite for every finite ``x``.
        """
        x = np.asarray(x, dtype=float)
        z = (x[..., None] - self._centers) / self._widths
        return -(z * z)

    def membership(self, x) -> np.ndarray:
        """Return ``mu_l(x)`` in ``[0, 1]``, shape ``(..., q)`` (may underflow to 0 far away)."""
        return np.exp(self.log_membership(x))

    __call__ = membership

    @classmethod
    def paper(cls) -> GaussianMembership:
        """The paper's Step 2: five sets, centres ``-pi/6 + (l-1) pi/12`` and width ``pi/24``.

        The centres ``-pi/6, -pi/12, 0, pi/12, pi/6`` suit inputs of a few tenths of a radian
        (or metre); scale other inputs or use :meth:`uniform`.
        """
        centres = -math.pi / 6.0 + np.arange(5) * math.pi / 12.0
        return cls(centres, math.pi / 24.0)

    @classmethod
    def uniform(
        cls, low: float, high: float, count: int, overlap: float = DEFAULT_OVERLAP
    ) -> GaussianMembership:
        """``count`` sets with centres evenly spaced from ``low`` to ``high`` (both included).

        Every width is ``overlap * spacing`` with ``spacing = (high - low) / (count - 1)``; the
        default ``overlap = 0.5`` (width = spacing / 2) makes neighbouring sets cross at
        ``exp(-1)``. With ``count = 1`` the single set is centred at ``(low + high) / 2`` with
        width ``overlap * (high - low)``.

        Args:
            low: Lowest centre [unit of the input].
            high: Highest centre [unit of the input], ``> low``.
            count: Number of sets, ``>= 1``.
            overlap: Width divided by the centre spacing, ``> 0``.
        """
        if not (math.isfinite(low) and math.isfinite(high)):
            raise ParameterError("low, high", (low, high), "finite numbers")
        if not high > low:
            raise ParameterError("high", high, f"a number > low = {low!r}")
        if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
            raise ParameterError("count", count, "an integer >= 1")
        if not (math.isfinite(overlap) and overlap > 0.0):
            raise ParameterError("overlap", overlap, "a finite number > 0")
        if count == 1:
            return cls([0.5 * (low + high)], overlap * (high - low))
        centres = np.linspace(low, high, int(count))
        return cls(centres, overlap * (high - low) / (count - 1))
