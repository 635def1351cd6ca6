"""What a ``from_config`` needs besides its own section: the models, the environment, the period."""

from __future__ import annotations

from dataclasses import dataclass, replace
from types import SimpleNamespace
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
        initial_q: The scenario's ``initial.q`` (``None``: the robot's ``q0``), where an
            orientation target's ``initial`` orientation is read.
    """

    plant: Any
    nominal: Any
    environment: Any
    period: float
    initial_q: Any = None

    def initial_rotation(self) -> np.ndarray:
        """The task frame's orientation at ``initial_q`` (or the robot's ``q0``), world."""
        plant = self.plant
        q = plant.q0 if self.initial_q is None else plant.check_state(self.initial_q)[0]
        return plant.frame_rotation(q)

    def translation_context(self) -> BuildContext:
        """This context as seen by the translational path of a task with rotation axes: a
        ``plant`` with only the task's translational axes (``n_task``, ``task_axes``)."""
        axes = tuple(a for a in self.plant.task_axes if not a.startswith("r"))
        return replace(self, plant=SimpleNamespace(n_task=len(axes), task_axes=axes))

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
