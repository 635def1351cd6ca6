"""Compliant environments: a contact plane and force laws (linear, Duffing, Hunt-Crossley)."""

from vicontrol.config.engine import OneOf, Section, Vector
from vicontrol.environment.base import ContactModel, ContactState, Environment
from vicontrol.environment.duffing import Duffing
from vicontrol.environment.hunt_crossley import HuntCrossley
from vicontrol.environment.linear import LinearSpringDamper
from vicontrol.environment.surface import Surface

#: Contact models by name (for scenario files).
CONTACT_MODELS = {
    "duffing": Duffing,
    "linear": LinearSpringDamper,
    "hunt_crossley": HuntCrossley,
}

#: The ``environment`` section of a scenario (null: free space).
SCHEMA = Section({
    "surface": Section({
        "point": Vector("a point of the plane", unit="m", length=3),
        "normal": Vector("normal pointing out of the environment", unit="-", length=3),
    }, "contact plane"),
    "model": OneOf({name: model.SCHEMA for name, model in CONTACT_MODELS.items()},
                   "contact model", default_variant="duffing", default={}),
}, "the contact environment; null for free space", default=None)

__all__ = [
    "CONTACT_MODELS",
    "ContactModel",
    "ContactState",
    "Duffing",
    "Environment",
    "HuntCrossley",
    "SCHEMA",
    "LinearSpringDamper",
    "Surface",
]
