"""vicontrol: task-space force and variable-impedance control of arms in soft, uncertain contact.

The names below are imported when first used (``vicontrol.simulate``, ``from vicontrol import
RobotModel``), so that ``import vicontrol.cli`` stays light: the command line then imports
Pinocchio, matplotlib and meshcat inside its own error handling (a Ctrl-C while they load is
an ``interrupted`` exit 130, not a traceback).
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

#: Each public name and the module it lives in.
_EXPORTS = {
    "Scenario": "vicontrol.config.scenario",
    "load_scenario": "vicontrol.config.scenario",
    "ConfigError": "vicontrol.exceptions",
    "FrameNotFound": "vicontrol.exceptions",
    "InverseKinematicsError": "vicontrol.exceptions",
    "ParameterError": "vicontrol.exceptions",
    "RobotLoadError": "vicontrol.exceptions",
    "StabilityError": "vicontrol.exceptions",
    "VicontrolError": "vicontrol.exceptions",
    "LinkPerturbation": "vicontrol.robot",
    "RobotModel": "vicontrol.robot",
    "paper_robot": "vicontrol.robot",
    "perturb_inertials": "vicontrol.robot",
    "random_perturbation": "vicontrol.robot",
    "simulate": "vicontrol.runner",
    "write_run": "vicontrol.runner",
    "SimulationResult": "vicontrol.simulation",
    "SimulationSettings": "vicontrol.simulation",
    "Simulator": "vicontrol.simulation",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'vicontrol' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # imported once
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
