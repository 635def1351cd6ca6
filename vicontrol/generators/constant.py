"""Constant-impedance reference generator (the classical position-based impedance)."""

from __future__ import annotations

from vicontrol.generators.base import (
    PAPER_CONTACT,
    PAPER_FREE,
    ContactStep,
    Impedance,
    ReferenceGenerator,
    generator_schema,
    impedance_schema,
)


class ConstantImpedanceGenerator(ReferenceGenerator):
    """``m_d E'' + b_d E' + k_d E = Delta f`` along the force direction, constant parameters.

    In free space ``Delta f = 0`` and the free impedance applies; in a contact phase the contact
    impedance applies with ``Delta f = f_meas - f_d``. This drives the FBIC baseline of the
    paper's Example 2.

    Args:
        force_direction, surface_offset, period, free: see :class:`ReferenceGenerator`.
        contact: Impedance during contact (default: the free one).
    """

    def __init__(self, force_direction, surface_offset, period, free: Impedance = PAPER_FREE,
                 contact: Impedance | None = None, **common):
        super().__init__(force_direction, surface_offset, period, free, **common)
        self.contact = contact or free

    def _enter_contact(self, reference, f_d, f_meas):
        pass  # the filter state (_e_n, _ed_n) carries over unchanged

    def _contact_step(self, t, desired, force_desired, force_measured, hold_integrator):
        # no integrator: hold_integrator has nothing to hold
        imp = self.contact
        e_ddot = ((force_measured - force_desired) - imp.b_d * self._ed_n
                  - imp.k_d * self._e_n) / imp.m_d
        self._ed_n += self.period * e_ddot
        self._e_n += self.period * self._ed_n
        info = {"m_d": imp.m_d, "b_d": imp.b_d, "k_d": imp.k_d}
        return ContactStep(desired.x - self._e_n, desired.xdot - self._ed_n,
                           desired.xddot - e_ddot, info)

    @classmethod
    def from_config(cls, cfg, context):
        return cls(context.force_direction, context.surface_offset(cfg), context.period,
                   Impedance(**cfg["free"]), Impedance(**cfg["contact"]),
                   force_ramp=cfg["force_ramp"])


ConstantImpedanceGenerator.SCHEMA = generator_schema({
    "contact": impedance_schema("contact impedance (null fields: the paper's 1, 1, 1)",
                                PAPER_CONTACT),
}, "constant impedance m_d E'' + b_d E' + k_d E = Delta f")
