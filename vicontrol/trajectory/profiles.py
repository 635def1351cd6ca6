"""The minimum-jerk profile: one home for the waypoint paths, the circle's speed ramp, the slerp
orientation target and the generators' force ramp.

``s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`` on ``tau`` in ``[0, 1]`` rises from 0 to 1 with zero
first and second derivatives at both ends (Flash and Hogan's minimum-jerk blend). The compiled
core writes the position polynomial in the same Horner form (``src/core/generators.hpp``), so the
force ramp is the same to the bit on both engines.
"""

from __future__ import annotations


def minimum_jerk_position(tau: float) -> float:
    """``s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`` (not clipped)."""
    return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau))


def minimum_jerk(tau: float) -> tuple[float, float, float]:
    """``s, ds/dtau, d2s/dtau2`` of the minimum-jerk blend at ``tau`` (not clipped):
    ``30 tau^2 (1 - tau)^2`` and ``60 tau (1 - 3 tau + 2 tau^2)`` for the rates."""
    one_less = 1.0 - tau
    return (minimum_jerk_position(tau), 30.0 * tau * tau * one_less * one_less,
            60.0 * tau * (1.0 + tau * (-3.0 + 2.0 * tau)))


def minimum_jerk_integral(tau: float) -> float:
    """``int_0^tau s = 2.5 tau^4 - 3 tau^5 + tau^6``: the angle a speed ramp ``omega s(tau)``
    has turned, in units of ``omega T`` (``T`` the ramp's duration)."""
    return tau**4 * (2.5 + tau * (-3.0 + tau))


def minimum_jerk_blend(tau: float) -> float:
    """``s(tau)`` with ``tau`` clipped to ``[0, 1]``: 0 before the blend, 1 after it."""
    return minimum_jerk_position(min(max(tau, 0.0), 1.0))
