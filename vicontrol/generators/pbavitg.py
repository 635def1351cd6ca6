"""PBAVITG: the paper's position-based adaptive variable impedance trajectory generator.

Eqs. (14)-(18) of the paper, substituted into each other, reduce to Eq. (21) (with the typo of
Eq. 17 corrected, see docs/paper-realisation.md):

    m_d (r'' - c'') + b_d (r' - c') + k_d (r - c + Phi) = 0,
    c = f_e - f_d,   Phi(t) = Phi(t - lambda) - alpha c(t - lambda).

Taken literally (``r = g(x) x_d - f_d`` with the absolute ``x_d``) this is ill-posed: ``r`` is
hundreds of newtons and depends on the state through ``g(x)``. vicontrol realises it in force
space, keeping the paper's structure:

1. a reference force ``f_r`` obeys the contact impedance in force space,
   ``m_d c_r'' + b_d c_r' + k_d c_r = k_d Phi`` with ``c_r = f_r - f_d`` (Eq. 21 with ``r = 0``:
   the desired motion into the wall does not drive the force);
2. ``Phi`` integrates the *measured* force error, ``Phi_k = Phi_{k-1} - alpha c_{k-1}``, so an
   environment unlike the generator's model still gives zero steady-state force error;
3. the reference force is mapped to a reference position through the inverse of the
   generator's own contact model (Eq. 15 used backwards): ``x_r = x_e + D(f_r)``,
   ``x_r' = f_r' / g``, with ``g = a_1 + 3 a_2 D^2``; ``x_r''`` is the backward difference
   of ``x_r'`` (``(f_r'' - g' x_r'^2) / g`` to first order), so that the controller gets the
   acceleration of the velocity it gets.

Contact entry (see docs/paper-realisation.md, section 3), in three stages:

- outside the model surface (``x_r < x_e``) the free filter keeps following ``X_d``;
- from the surface, an approach: the free impedance pulls the reference depth towards the
  depth ``D_h`` where the force law's first acceleration with ``Phi = 0``,
  ``k_d (f_d - f(D)) / (m_d g)``, is at most ``f_d / m_d``; the force law takes over once it is
  at most ``2 f_d / m_d``;
- the force law, from the depth and velocity it takes over (``f_r = f(D)``,
  ``f_r' = g x_r'``) and ``Phi = 0``.

(Starting the force law at the surface put the step ``k_d f_d / m_d`` of ``f_r''`` through
``1 / g = 1 / a_1``: 5600 m/s^2 in ``x_r''`` for the tuned set at 50 N.)

``Phi`` holds while the actuator saturates (conditional integration).

With an ideal inner loop the closed loop has the characteristic equation
``lambda m_d s^3 + lambda b_d s^2 + lambda k_d (1 - alpha) s + k_d alpha = 0``: the paper's
Eq. (26), hence its Routh bound Eq. (27), which the constructor checks.

The online ``M_d(t), B_d(t), K_d(t)`` of Eq. (17) (the paper's Fig. 9) are reported as
diagnostics, computed on the reference motion with positions measured from ``x_e``, and NaN where
their denominators ``e'', e', e`` are within ``1e-6`` of zero (they divide by them).
"""

from __future__ import annotations

import math

from vicontrol.config.defaults import constructor_defaults
from vicontrol.config.engine import Bool, Float, Section
from vicontrol.environment.duffing import Duffing
from vicontrol.exceptions import ConfigError, ParameterError
from vicontrol.generators.base import (
    PAPER_CONTACT,
    PAPER_FREE,
    ContactStep,
    Impedance,
    ReferenceGenerator,
    check_integral_gain,
    generator_schema,
    impedance_schema,
)

_EPS = 1e-6


class PBAVITG(ReferenceGenerator):
    """The paper's generator, realised in force space (see the module docstring).

    Args:
        force_direction, surface_offset, period, free: see :class:`ReferenceGenerator`;
            ``surface_offset`` is the generator's model of ``x_e``.
        contact_model: The generator's own Duffing model ``a_1, a_2`` (may differ from the
            true environment).
        contact: Contact impedance ``m_d, b_d, k_d`` (paper: ``1, 1, 1``).
        alpha: Integral gain of ``Phi`` [-], ``0 < alpha < lambda b_d / (lambda b_d + m_d)``.
        allow_unstable: Accept an ``alpha`` outside the bound, with a warning.
        min_stiffness: Floor on ``g`` when mapping force rates to velocities [N/m].
    """

    info_keys = ("m_d", "b_d", "k_d", "phi", "f_r", "M_d_t", "B_d_t", "K_d_t")

    def __init__(self, force_direction, surface_offset, period, contact_model: Duffing,
                 free: Impedance = PAPER_FREE, contact: Impedance = PAPER_CONTACT,
                 alpha: float = 0.0009, allow_unstable: bool = False,
                 min_stiffness: float = 1.0, **common):
        super().__init__(force_direction, surface_offset, period, free, **common)
        if not isinstance(contact_model, Duffing):
            raise ParameterError("contact_model", contact_model, "a Duffing contact model")
        if contact.k_d <= 0:
            raise ParameterError("contact.k_d", contact.k_d, "a positive stiffness [N/m]")
        if not min_stiffness > 0:
            raise ParameterError("min_stiffness", min_stiffness, "a positive stiffness [N/m]")
        self.model = contact_model
        self.contact = contact
        self.alpha = float(alpha)
        self.min_stiffness = float(min_stiffness)
        check_integral_gain("alpha", self.alpha, contact, self.period, allow_unstable,
                            self.warnings)

    def _g(self, D: float) -> float:
        return max(self.model.a1 + 3.0 * self.model.a2 * D * D, self.min_stiffness)

    def _force(self, D: float) -> float:
        """The model force at depth ``D``, odd extension (negative outside the surface) [N]."""
        return self.model.a1 * D + self.model.a2 * D**3

    def _law_may_start(self, reference, f_d):
        return reference.x >= self.x_e  # the approach starts at the model surface

    def _force_law_may_start(self, D: float, f_d: float, slack: float = 2.0) -> bool:
        """Whether the force law's first acceleration from depth ``D``, ``k_d (f_d - f(D)) /
        (m_d g)``, is at most ``slack`` times that of a position impedance, ``f_d / m_d``."""
        f = self._force(D)
        return f >= f_d or self.contact.k_d * (f_d - f) <= slack * f_d * self._g(D)

    def _handover_depth(self, f_d: float) -> float:
        """The smallest depth where :meth:`_force_law_may_start` holds without slack [m]."""
        lo, hi = 0.0, max(self.model.depth_for_force(max(f_d, 0.0)), 0.0)
        if self._force_law_may_start(lo, f_d, 1.0):
            return lo
        for _ in range(60):  # bisection: the condition is monotonic in D
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if self._force_law_may_start(mid, f_d, 1.0) else (mid, hi)
        return hi

    def _enter_contact(self, reference, f_d, f_meas):
        self._D, self._Dd = reference.x - self.x_e, reference.xdot
        self._approach = True
        self._phi = 0.0
        self._c_prev = f_meas - f_d

    def _start_force_law(self, f_d: float, f_meas: float) -> None:
        self._approach = False
        self._f = self._force(self._D)
        self._fd = self._g(self._D) * self._Dd
        self._xd_prev = self._Dd
        self._phi = 0.0
        self._c_prev = f_meas - f_d

    def _approach_step(self, f_d: float):
        """The approach: the free impedance pulls the reference depth to the hand-over depth."""
        imp, lam = self.free, self.period
        Ddd = -(imp.b_d * self._Dd + imp.k_d * (self._D - self._handover_depth(f_d))) / imp.m_d
        self._Dd += lam * Ddd
        self._D += lam * self._Dd
        return self._D, self._Dd, Ddd

    def _contact_step(self, t, desired, force_desired, force_measured, hold_integrator):
        f_d, f_meas = force_desired, force_measured
        imp, lam = self.contact, self.period
        if self._approach and self._force_law_may_start(self._D, f_d):
            self._start_force_law(f_d, f_meas)
        if self._approach:
            D, xd, xdd = self._approach_step(f_d)
            info = {"m_d": self.free.m_d, "b_d": self.free.b_d, "k_d": self.free.k_d,
                    "phi": self._phi, "f_r": self._force(D)}
            info.update(self._eq17(D, xd, xdd, desired, f_d, f_meas))
            return ContactStep(self.x_e + D, xd, xdd, info)
        if not hold_integrator:
            self._phi -= self.alpha * self._c_prev
        self._c_prev = f_meas - f_d
        fdd = (imp.k_d * self._phi - imp.b_d * self._fd - imp.k_d * (self._f - f_d)) / imp.m_d
        self._fd += lam * fdd
        self._f += lam * self._fd
        D = self.model.depth_for_force(self._f)
        xd = self._fd / self._g(D)
        xdd = (xd - self._xd_prev) / lam  # the backward difference the scheme integrates
        self._xd_prev = xd
        info = {"m_d": imp.m_d, "b_d": imp.b_d, "k_d": imp.k_d, "phi": self._phi, "f_r": self._f}
        info.update(self._eq17(D, xd, xdd, desired, f_d, f_meas))
        return ContactStep(self.x_e + D, xd, xdd, info)

    def _eq17(self, D, xd, xdd, desired, f_d, f_meas):
        """The paper's online M_d(t), B_d(t), K_d(t) (Eq. 17, corrected), NaN where undefined."""
        xd_n, xdd_n, xddd_n = desired
        imp, a2 = self.contact, self.model.a2
        g = self.model.a1 + 3.0 * a2 * D * D
        gd = 6.0 * a2 * D * xd
        gdd = 6.0 * a2 * (xd * xd + D * xdd)
        Xd = xd_n - self.x_e
        e = xd_n - (self.x_e + D)
        ed, edd = xdd_n - xd, xddd_n - xdd
        df = f_meas - f_d
        nan = math.nan
        ok_g = abs(g) > _EPS
        M_t = (imp.m_d + df / edd + imp.m_d / (g * edd) * (-6 * a2 * D * xd**2 + 2 * gd * xdd_n
                                                            + gdd * Xd)
               if abs(edd) > _EPS and ok_g else nan)
        B_t = imp.b_d + imp.b_d * gd * Xd / (g * ed) if abs(ed) > _EPS and ok_g else nan
        K_t = (imp.k_d + imp.k_d * (g * D - f_d - df + self._phi) / (g * e)
               if abs(e) > _EPS and ok_g else nan)
        return {"M_d_t": M_t, "B_d_t": B_t, "K_d_t": K_t}

    @classmethod
    def from_config(cls, cfg, context):
        """The generator's Duffing model is ``generator.model`` or the environment's, times
        ``model_scale``."""
        if cfg["model"] is not None:
            model = Duffing.from_config(cfg["model"])
        elif context.environment is not None and isinstance(context.environment.model, Duffing):
            model = context.environment.model
        else:
            raise ConfigError("pbavitg needs a Duffing model: set generator.model, or use a "
                              "duffing environment", "model")
        if cfg["model_scale"] != 1.0:
            model = Duffing(model.a1 * cfg["model_scale"], model.a2 * cfg["model_scale"])
        return cls(context.force_direction, context.surface_offset(cfg), context.period, model,
                   Impedance(**cfg["free"]), Impedance(**cfg["contact"]), cfg["alpha"],
                   cfg["allow_unstable"], cfg["min_stiffness"], force_ramp=cfg["force_ramp"])


_D = constructor_defaults(PBAVITG)
PBAVITG.SCHEMA = generator_schema({
    "contact": impedance_schema("contact impedance (paper: 1, 1, 1)", PAPER_CONTACT),
    "alpha": Float("integral gain of Phi, 0 < alpha < lambda b_d / (lambda b_d + m_d) "
                   "(Eq. 27)", unit="-", default=_D["alpha"]),
    "allow_unstable": Bool("accept alpha outside the Routh bound (with a warning)",
                           default=_D["allow_unstable"]),
    "model": Section(dict(Duffing.SCHEMA.fields), "the generator's own Duffing model; null: "
                     "the environment's", default=None),
    "model_scale": Float("factor on the generator's a1 and a2 (model error)", unit="-",
                         default=1.0, min=0.0, min_inclusive=False),
    "min_stiffness": Float("floor on g when mapping force rates to velocities", unit="N/m",
                           default=_D["min_stiffness"], min=0.0, min_inclusive=False),
}, "the paper's PBAVITG (Eqs. 14-18), realised in force space")
