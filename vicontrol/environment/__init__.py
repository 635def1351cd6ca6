"""Compliant environments: a contact plane and force laws (linear, Duffing, Hunt-Crossley)."""

from vicontrol.environment.base import ContactModel, ContactState, Environment
from vicontrol.environment.duffing import Duffing
from vicontrol.environment.hunt_crossley import HuntCrossley
from vicontrol.environment.linear import LinearSpringDamper
from vicontrol.environment.surface import Surface

#: Contact models by name (for scenario files).
CONTACT_MODELS = {
    "linear": LinearSpringDamper,
    "duffing": Duffing,
    "hunt_crossley": HuntCrossley,
}

__all__ = [
    "CONTACT_MODELS",
    "ContactModel",
    "ContactState",
    "Duffing",
    "Environment",
    "HuntCrossley",
    "LinearSpringDamper",
    "Surface",
]
