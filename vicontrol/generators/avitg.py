"""AVITG: adaptive variable impedance trajectory generator of Duan et al. (2018).

The paper's Example 1 baseline. Along the force direction the stiffness is zero and only the
damping adapts, driven by the integral of the force error:

    m_d e'' + (b_d + Delta b_d(t)) e' = Delta f,   e = x_e - x_r,
    Delta b_d(t) = b_d Phi(t) / e'(t),   Phi(t) = Phi(t - lambda) - sigma Delta f(t - lambda) / b_d.

Only the product ``Delta b_d e' = b_d Phi`` enters, so nothing divides by ``e'``. The sign of the
``Phi`` update is the one that makes the loop stable (checked by a test): with a linear spring
``k_e`` and an ideal inner loop, the characteristic equation is
``lambda m_d s^3 + lambda b_d s^2 + lambda k_e (1 - sigma) s + sigma k_e = 0``, which is the
paper's Eq. (26) with ``alpha -> sigma``, hence the same Routh bound
``0 < sigma < lambda b_d / (lambda b_d + m_d)``.

Entry takes over the reference position and velocity (``e = x_e - x_r``, ``e' = -x_r'``) and
starts ``Phi`` at 0; ``Phi`` holds while the actuator saturates (conditional integration).
"""

from __future__ import annotations

import math

from vicontrol.config.defaults import constructor_default
from vicontrol.config.engine import Bool, Float
from vicontrol.exceptions import ParameterError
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


class AVITG(ReferenceGenerator):
    """Duan et al.'s generator. ``contact.k_d`` is ignored (zero stiffness along the force).

    Args:
        force_direction, surface_offset, period, free: see :class:`ReferenceGenerator`;
            ``surface_offset`` is the generator's estimate of the environment position ``x_e``.
        contact: ``m_d, b_d`` in contact (default the paper's ``1, 1``).
        sigma: Adaptation rate [-], ``0 < sigma < lambda b_d / (lambda b_d + m_d)``.
        allow_unstable: Accept a ``sigma`` outside the bound, with a warning.
    """

    info_keys = ("m_d", "b_d", "k_d", "phi", "B_d_t")

    def __init__(self, force_direction, surface_offset, period, free: Impedance = PAPER_FREE,
                 contact: Impedance = PAPER_CONTACT, sigma: float = 0.0009,
                 allow_unstable: bool = False, **common):
        super().__init__(force_direction, surface_offset, period, free, **common)
        if not contact.b_d > 0.0:  # the adaptation divides by it
            raise ParameterError("contact.b_d", contact.b_d,
                                 "b_d > 0 [N s/m]: AVITG's adaptation Phi -= sigma Delta f / b_d "
                                 "divides by it (PBAVITG or constant impedance take b_d = 0)")
        self.contact = contact
        self.sigma = float(sigma)
        check_integral_gain("sigma", self.sigma, contact, self.period, allow_unstable,
                            self.warnings)

    def _enter_contact(self, reference, f_d, f_meas):
        self._e = self.x_e - reference.x
        self._ed = -reference.xdot
        self._phi = 0.0
        self._df_prev = f_meas - f_d

    def _contact_step(self, t, desired, force_desired, force_measured, hold_integrator):
        imp = self.contact
        df = force_measured - force_desired
        if not hold_integrator:
            self._phi -= self.sigma * self._df_prev / imp.b_d
        self._df_prev = df
        edd = (df - imp.b_d * self._ed - imp.b_d * self._phi) / imp.m_d
        self._ed += self.period * edd
        self._e += self.period * self._ed
        B_t = imp.b_d + imp.b_d * self._phi / self._ed if abs(self._ed) > 1e-9 else math.nan
        info = {"m_d": imp.m_d, "b_d": imp.b_d, "k_d": 0.0, "phi": self._phi, "B_d_t": B_t}
        return ContactStep(self.x_e - self._e, -self._ed, -edd, info)

    @classmethod
    def from_config(cls, cfg, context):
        contact = cfg["contact"]
        return cls(context.force_direction, context.surface_offset(cfg), context.period,
                   Impedance(**cfg["free"]), Impedance(contact["m_d"], contact["b_d"], 0.0),
                   cfg["sigma"], cfg["allow_unstable"], force_ramp=cfg["force_ramp"])


AVITG.SCHEMA = generator_schema({
    "contact": impedance_schema("contact m_d, b_d (paper: 1, 1)", PAPER_CONTACT, with_k=False),
    "sigma": Float("adaptation rate, 0 < sigma < lambda b_d / (lambda b_d + m_d)", unit="-",
                   default=constructor_default(AVITG, "sigma")),
    "allow_unstable": Bool("accept sigma outside the Routh bound (with a warning)",
                           default=False),
}, "AVITG of Duan et al. (2018): only the damping adapts")
