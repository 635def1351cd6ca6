"""Sigma-modification adaptive law of the paper's Eq. (41), with an optional projection.

    ``Theta' = Gamma (xi s^T - eta Theta)``

integrated by one explicit Euler step per control period. ``Theta`` has shape ``(p, m)``: ``p``
fuzzy rules, ``m`` outputs (task axes). Either one basis ``xi`` (shape ``(p,)``) is shared by all
outputs, or each output column ``j`` has its own basis ``xi[j]`` (shape ``(m, p)``), as when
each task axis feeds its own inputs ``(x1, x2, Lambda e*)`` to the FLS.

Anti-windup: the law is told, after the torque limits, whether any joint was clipped
(:meth:`AdaptiveLaw.update`). While the actuator saturates, ``s`` does not fall however large
the wrench asked for, so the gradient term ``xi s^T`` would keep growing ``Theta`` (windup) and
the learnt wrench would overshoot once the limit releases. ``anti_windup`` chooses what to do
on a saturated step:

- ``conditional`` (default): conditional integration, ``Theta`` is held (no update at all);
- ``leakage``: only the leakage term, ``Theta' = -Gamma eta Theta`` (``Theta`` decays);
- ``none``: Eq. (41) as printed, saturated or not.

Units: ``xi`` is dimensionless; if ``Theta`` is in ``[U]`` (the unit of the approximated
function, e.g. N) and ``s`` in ``[S]``, then ``Gamma`` is in ``[U / (S s)]`` and ``eta`` in
``[S / U]``, so that ``Gamma * eta`` is a rate [1/s]: with ``s = 0`` every entry decays as
``exp(-Gamma eta t)``.
"""

from __future__ import annotations

import math

import numpy as np

from vicontrol.config.engine import Float, Section, Str
from vicontrol.exceptions import ParameterError

#: The paper's adaptation gain (Step 3).
PAPER_GAMMA = 100.0
#: The leakage used when none is given in a scenario (the paper gives none).
DEFAULT_ETA = 0.01
#: What the law does on a step where the torque saturates (see the module docstring).
ANTI_WINDUP = ("conditional", "leakage", "none")

_SCHEMA = Section({
    "gamma": Float("Gamma of Eq. (41)", default=PAPER_GAMMA, min=0.0, min_inclusive=False),
    "eta": Float("sigma-modification eta of Eq. (41) (not given in the paper)",
                 default=DEFAULT_ETA, min=0.0),
    "theta_bound": Float("bound on ||Theta||_F (projection); null: none", default=None,
                         min=0.0, min_inclusive=False),
    "anti_windup": Str("on a step where the torque limits clip any joint: conditional (Theta "
                       "held), leakage (only the -eta Theta term) or none (Eq. 41 as printed)",
                       default="conditional", choices=("conditional", "leakage", "none")),
}, "adaptive law Eq. (41)", default={})


class AdaptiveLaw:
    """Eq. (41): ``Theta' = Gamma (xi s^T - eta Theta)``, explicit Euler, optional projection.

    Args:
        gamma: Adaptation gain ``Gamma > 0`` [U / (S s)] (paper: 100).
        eta: Sigma-modification (leakage) coefficient ``eta >= 0`` [S / U] (not given in the
            paper; ``0`` is the pure gradient law, which can drift).
        theta_bound: Optional bound ``E_Theta > 0`` on the Frobenius norm of ``Theta`` [U];
            after every step a ``Theta`` outside the ball is scaled back onto it.
        anti_windup: What :meth:`update` does on a saturated step: ``"conditional"`` (hold
            ``Theta``), ``"leakage"`` (only ``-Gamma eta Theta``) or ``"none"`` (Eq. 41).

    Raises:
        ParameterError: ``gamma <= 0``, ``eta < 0``, ``theta_bound <= 0``, non-finite values or
            an unknown ``anti_windup``.
    """

    #: The ``adaptive`` section of a fuzzy controller.
    SCHEMA = _SCHEMA

    def __init__(self, gamma: float = PAPER_GAMMA, eta: float = 0.0,
                 theta_bound: float | None = None, anti_windup: str = "conditional") -> None:
        gamma = _as_float("gamma", gamma)
        eta = _as_float("eta", eta)
        if not gamma > 0.0:
            raise ParameterError("gamma", gamma, "a finite number > 0 (paper: 100)")
        if not eta >= 0.0:
            raise ParameterError("eta", eta, "a finite number >= 0")
        if theta_bound is not None:
            theta_bound = _as_float("theta_bound", theta_bound)
            if not theta_bound > 0.0:
                raise ParameterError("theta_bound", theta_bound, "None or a finite number > 0")
        if anti_windup not in ANTI_WINDUP:
            raise ParameterError("anti_windup", anti_windup, " or ".join(map(repr, ANTI_WINDUP)))
        self.gamma = gamma
        self.eta = eta
        self.theta_bound = theta_bound
        self.anti_windup = anti_windup

    @classmethod
    def from_config(cls, cfg: dict) -> AdaptiveLaw:
        """From a validated ``adaptive`` section."""
        return cls(cfg["gamma"], cfg["eta"], cfg["theta_bound"], cfg["anti_windup"])

    def __repr__(self) -> str:
        return (f"AdaptiveLaw(gamma={self.gamma!r}, eta={self.eta!r}, "
                f"theta_bound={self.theta_bound!r}, anti_windup={self.anti_windup!r})")

    @property
    def decay_rate(self) -> float:
        """Leak rate ``Gamma * eta`` [1/s]: with ``s = 0``, ``Theta(t) = Theta(0) e^(-rate t)``."""
        return self.gamma * self.eta

    @property
    def units(self) -> str:
        """A one-line description of the units of the law's quantities."""
        return ("Theta [U], xi [-], s [S], gamma [U/(S s)], eta [S/U], gamma*eta [1/s], "
                "theta_bound [U], dt [s]")

    def rate(self, theta, xi, s) -> np.ndarray:
        """Return ``Theta' = Gamma (xi s^T - eta Theta)``, same shape as ``theta`` [U/s].

        Args:
            theta: Current parameters, shape ``(p, m)`` (or ``(p,)`` with a scalar ``s``).
            xi: Basis, shape ``(p,)`` (shared) or ``(m, p)`` (one row per output column).
            s: Composite error, shape ``(m,)`` (or a scalar for a 1-D ``theta``) [S].
        """
        theta = np.asarray(theta, dtype=float)
        one_d = theta.ndim == 1
        th = theta[:, None] if one_d else theta
        if th.ndim != 2:
            raise ParameterError("theta", theta.shape, "shape (p, m) or (p,)")
        p, m = th.shape
        s = np.atleast_1d(np.asarray(s, dtype=float))
        if s.shape != (m,):
            raise ParameterError("s", s.shape, f"shape ({m},) to match theta of shape {th.shape}")
        xi = np.asarray(xi, dtype=float)
        if xi.shape == (p,):
            drive = np.outer(xi, s)
        elif xi.shape == (m, p):
            drive = xi.T * s
        else:
            raise ParameterError(
                "xi", xi.shape, f"shape ({p},) (shared basis) or ({m}, {p}) (one per output)"
            )
        out = self.gamma * (drive - self.eta * th)
        return out[:, 0] if one_d else out

    def step(self, theta, xi, s, dt: float) -> np.ndarray:
        """One explicit Euler step of Eq. (41), then the projection (if ``theta_bound``).

        Args:
            theta: Current parameters, shape ``(p, m)`` (or ``(p,)`` with a scalar ``s``) [U];
                not modified.
            xi: Basis, shape ``(p,)`` (shared) or ``(m, p)`` (one row per output column) [-].
            s: Composite error, shape ``(m,)`` [S].
            dt: Step length [s], ``> 0``. The leakage is stable for ``Gamma eta dt < 2``.

        Returns:
            The new parameters, a new array of the shape of ``theta`` [U].
        """
        if not (isinstance(dt, (int, float, np.floating, np.integer)) and math.isfinite(dt)
                and dt > 0):
            raise ParameterError("dt", dt, "a finite number > 0 [s]")
        theta = np.asarray(theta, dtype=float)
        new = theta + dt * self.rate(theta, xi, s)
        return self.project(new)

    def step_inplace(self, theta: np.ndarray, xi: np.ndarray, s: np.ndarray, dt: float) -> None:
        """:meth:`step` for control loops: updates ``theta`` in place, without input checks.

        ``theta`` is ``(p, m)`` float, ``xi`` is ``(m, p)`` (one basis per output column) or
        ``(p,)`` (shared), ``s`` is ``(m,)``.
        """
        drive = xi.T * s if xi.ndim == 2 else np.outer(xi, s)
        theta += (dt * self.gamma) * (drive - self.eta * theta)
        if self.theta_bound is not None:
            flat = theta.ravel()
            norm = math.sqrt(float(flat @ flat))
            if norm > self.theta_bound:
                theta *= self.theta_bound / norm

    def update(self, theta: np.ndarray, xi: np.ndarray, s: np.ndarray, dt: float,
               saturated: bool) -> None:
        """One control step of the law with anti-windup: :meth:`step_inplace`, unless the
        torque saturated on this step (then as ``anti_windup`` says).

        Args:
            theta: Parameters, ``(p, m)``, updated in place [U].
            xi: Basis of this step, ``(m, p)`` or ``(p,)`` [-].
            s: Composite error of this step, ``(m,)`` [S].
            dt: Step length [s].
            saturated: Whether the torque limits clipped any joint on this step.
        """
        if saturated and self.anti_windup != "none":
            if self.anti_windup == "conditional":
                return
            s = np.zeros_like(s)  # leakage only
        self.step_inplace(theta, xi, s, dt)

    def project(self, theta) -> np.ndarray:
        """Scale ``theta`` onto the ball ``||Theta||_F <= theta_bound`` (a new array)."""
        theta = np.array(theta, dtype=float)
        if self.theta_bound is not None:
            norm = float(np.linalg.norm(theta))
            if norm > self.theta_bound:
                theta *= self.theta_bound / norm
        return theta


def _as_float(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, value, "a finite number") from None
    if not math.isfinite(v):
        raise ParameterError(name, value, "a finite number")
    return v
