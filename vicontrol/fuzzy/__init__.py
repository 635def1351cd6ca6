"""Fuzzy logic systems (Eqs. 1-2) and the sigma-modification adaptive law (Eq. 41)."""

from vicontrol.fuzzy.adaptive import PAPER_GAMMA, AdaptiveLaw
from vicontrol.fuzzy.membership import DEFAULT_OVERLAP, GaussianMembership
from vicontrol.fuzzy.system import RULE_BASES, FuzzySystem

__all__ = [
    "DEFAULT_OVERLAP",
    "PAPER_GAMMA",
    "RULE_BASES",
    "AdaptiveLaw",
    "FuzzySystem",
    "GaussianMembership",
]
