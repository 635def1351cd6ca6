"""Reference generators: constant impedance, AVITG (Duan et al.) and the paper's PBAVITG."""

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
    "routh_bound",
]
