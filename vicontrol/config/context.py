"""What a ``from_config`` needs besides its own section: the models, the environment, the period."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from vicontrol.exceptions import ConfigError


@dataclass
class BuildContext:
    """The parts of a scenario already built when a generator or controller is built.

    Attributes:
        plant: The true model.
        nominal: The controller's model.
        environment: The contact environment, or ``None`` for free space.
        period: Controller period ``lambda`` [s].
    """

    plant: Any
    nominal: Any
    environment: Any
    period: float

    @property
    def force_direction(self) -> np.ndarray:
        """Unit task-space direction into the environment (the first task axis in free
        space, where no contact ever starts)."""
        if self.environment is not None:
            return self.environment.force_direction(self.plant.rows)
        direction = np.zeros(self.plant.n_task)
        direction[0] = 1.0
        return direction

    def surface_offset(self, generator_cfg: dict) -> float:
        """The generator's model of the surface position along the force direction [m]: the
        true one plus ``surface_error``; far away in free space (never in contact)."""
        if self.environment is None:
            return 1e9
        return self.environment.surface_offset(self.plant.rows) + generator_cfg["surface_error"]

    @staticmethod
    def check_size(key: str, value, sizes: tuple[int, ...], per: str, names) -> None:
        """Raise a :class:`ConfigError` at ``key`` unless ``value`` (``None`` passes) has one
        of ``sizes`` entries; the message names the ``per`` items (joints, task axes)."""
        if value is None or np.size(value) in sizes:
            return
        expected = " or ".join(map(str, sizes)).replace("1 or", "one or")
        raise ConfigError(f"got {np.size(value)} values, expected {expected} (one per {per}: "
                          f"{', '.join(names)})", key)
