"""Reference generators: constant impedance, AVITG (Duan et al.) and the paper's PBAVITG."""

from vicontrol.config.engine import OneOf
from vicontrol.generators.avitg import AVITG
from vicontrol.generators.base import (
    PAPER_CONTACT,
    PAPER_FREE,
    Impedance,
    Reference,
    ReferenceGenerator,
    routh_bound,
)
from vicontrol.generators.constant import ConstantImpedanceGenerator
from vicontrol.generators.pbavitg import PBAVITG

GENERATORS = {"constant": ConstantImpedanceGenerator, "avitg": AVITG, "pbavitg": PBAVITG}

#: The ``generator`` section of a scenario (each variant owned by its class).
SCHEMA = OneOf({name: cls.SCHEMA for name, cls in GENERATORS.items()}, "reference generator",
               default_variant="constant", default={})

__all__ = [
    "AVITG",
    "GENERATORS",
    "PAPER_CONTACT",
    "PAPER_FREE",
    "PBAVITG",
    "ConstantImpedanceGenerator",
    "Impedance",
    "Reference",
    "ReferenceGenerator",
    "SCHEMA",
    "routh_bound",
]
