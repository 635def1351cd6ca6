"""The simulation loop, its settings and its typed records."""

from vicontrol.simulation import compiled  # noqa: F401  (takes the shipped methods first)
from vicontrol.simulation.result import SimulationResult
from vicontrol.simulation.run_metrics import compute_metrics
from vicontrol.simulation.settings import SimulationSettings
from vicontrol.simulation.simulator import Simulator

__all__ = ["SimulationResult", "SimulationSettings", "Simulator", "compute_metrics"]
