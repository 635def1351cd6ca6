"""Task-space controllers on the nominal model: FBAVIC, FBIC and classic impedance."""

from vicontrol.controllers.base import Controller, ControlOutput, NullSpace, Singularity
from vicontrol.controllers.fbavic import FBAVIC, FBIC, paper_fls
from vicontrol.controllers.impedance import ImpedanceController

CONTROLLERS = {"fbavic": FBAVIC, "fbic": FBIC, "impedance": ImpedanceController}

__all__ = [
    "CONTROLLERS",
    "FBAVIC",
    "FBIC",
    "ControlOutput",
    "Controller",
    "ImpedanceController",
    "NullSpace",
    "Singularity",
    "paper_fls",
]
