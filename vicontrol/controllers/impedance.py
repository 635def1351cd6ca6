"""Classic model-based Cartesian impedance law (a non-fuzzy baseline).

    F = M_0x X_r'' + C_0x X_r' + G_0x + K (X_r - X) + D (X_r' - X') (+ F_e),

with the nominal model's task-space terms. ``D`` is given directly or from a damping ratio
``zeta``: ``D = 2 zeta sqrt(K diag(M_0x))`` per axis, updated every step.
"""

from __future__ import annotations

import numpy as np

from vicontrol.config.defaults import constructor_defaults
from vicontrol.config.engine import Bool, Float, Vector
from vicontrol.controllers.law import TaskGains, TaskLaw, TaskWrench, positive_vector
from vicontrol.exceptions import ParameterError


class ImpedanceController(TaskLaw):
    """Cartesian impedance law on the nominal model.

    Args:
        model: Nominal model.
        stiffness: ``K`` per axis [N/m].
        damping: ``D`` per axis [N s/m] (exclusive with ``damping_ratio``).
        damping_ratio: ``zeta`` [-]; default 1 when ``damping`` is not given.
        force_feedforward: Add the measured contact force ``F_e``.
    """

    def __init__(self, model, stiffness=2000.0, damping=None, damping_ratio=None,
                 force_feedforward=True):
        super().__init__(model)
        m = model.n_task
        self.K = positive_vector("stiffness", stiffness, m)
        if damping is not None and damping_ratio is not None:
            raise ParameterError("damping", damping, "either damping or damping_ratio, not both")
        self.D = None if damping is None else positive_vector("damping", damping, m)
        zeta = 1.0 if damping_ratio is None else damping_ratio
        self.zeta = positive_vector("damping_ratio", zeta, m)
        self.force_feedforward = bool(force_feedforward)

    def _damping(self, task_dynamics) -> np.ndarray:
        """``D``, given or ``2 zeta sqrt(K diag(M_0x))`` [N s/m]."""
        if self.D is not None:
            return self.D
        return 2 * self.zeta * np.sqrt(self.K * np.diag(task_dynamics.M_x))

    def task_gains(self, task_dynamics) -> TaskGains:
        """Stiffness ``K``, damping ``D`` (given, or from ``zeta`` and ``M_0x``)."""
        keys = ("damping = controller.damping" if self.D is not None else
                "damping = 2 controller.damping_ratio sqrt(controller.stiffness M_x)")
        return TaskGains(self.K.copy(), np.array(self._damping(task_dynamics)),
                         f"stiffness = controller.stiffness, {keys}")

    def task_wrench(self, t, state, task_dynamics, reference, force_task_measured,
                    force_normal_measured, period) -> TaskWrench:
        td = task_dynamics
        D = self._damping(td)
        wrench = (td.M_x @ reference.Xddot + td.C_x @ reference.Xdot + td.G_x
                  + self.K * (reference.X - state.X) + D * (reference.Xdot - state.Xdot))
        if self.force_feedforward:
            wrench = wrench + force_task_measured
        return TaskWrench(wrench, {})

    @classmethod
    def from_config(cls, cfg: dict, context) -> ImpedanceController:
        """From a validated ``controller`` section of ``type: impedance``."""
        return cls(context.nominal, stiffness=cfg["stiffness"], damping=cfg["damping"],
                   damping_ratio=None if cfg["damping"] is not None else cfg["damping_ratio"],
                   force_feedforward=cfg["force_feedforward"])


_D = constructor_defaults(ImpedanceController)
_POS = {"min": 0.0, "min_inclusive": False}

#: The ``controller`` keys of the impedance law (the task-space controller adds its own).
ImpedanceController.SCHEMA_FIELDS = {
    "stiffness": Vector("K per axis (one, or one per axis)", unit="N/m", scalar_ok=True,
                        default=_D["stiffness"], **_POS),
    "damping": Vector("D per axis; null: from damping_ratio", unit="N s/m", scalar_ok=True,
                      default=_D["damping"], **_POS),
    "damping_ratio": Float("zeta (used when damping is null)", unit="-", default=1.0, **_POS),
    "force_feedforward": Bool("add the measured contact force",
                              default=_D["force_feedforward"]),
}
ImpedanceController.SCHEMA_DOC = "classic Cartesian impedance control on the nominal model"
