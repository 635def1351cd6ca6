"""Classic model-based Cartesian impedance controller (a non-fuzzy baseline).

    F = M_0x X_r'' + C_0x X_r' + G_0x + K (X_r - X) + D (X_r' - X') (+ F_e),   tau = J^T F,

with the nominal model's task-space terms. ``D`` is given directly or from a damping ratio
``zeta``: ``D = 2 zeta sqrt(K diag(M_0x))`` per axis, updated every step.
"""

from __future__ import annotations

import numpy as np

from vicontrol.controllers.base import (
    DEFAULT_NULL_SPACE,
    DEFAULT_SINGULARITY,
    Controller,
    NullSpace,
    Singularity,
    positive_vector,
)
from vicontrol.exceptions import ParameterError


class ImpedanceController(Controller):
    """Cartesian impedance control on the nominal model.

    Args:
        model: Nominal model.
        stiffness: ``K`` per axis [N/m].
        damping: ``D`` per axis [N s/m] (exclusive with ``damping_ratio``).
        damping_ratio: ``zeta`` [-]; default 1 when ``damping`` is not given.
        force_feedforward: Add the measured contact force ``F_e``.
        effort_limit, rate_limit, null_space, singularity: see :class:`Controller`.
    """

    def __init__(self, model, stiffness=2000.0, damping=None, damping_ratio=None,
                 force_feedforward=True, effort_limit=None, rate_limit=None,
                 null_space: NullSpace | None = DEFAULT_NULL_SPACE,
                 singularity: Singularity = DEFAULT_SINGULARITY):
        super().__init__(model, effort_limit, rate_limit, null_space, singularity)
        m = model.n_task
        self.K = positive_vector("stiffness", stiffness, m)
        if damping is not None and damping_ratio is not None:
            raise ParameterError("damping", damping, "either damping or damping_ratio, not both")
        self.D = None if damping is None else positive_vector("damping", damping, m)
        zeta = 1.0 if damping_ratio is None else damping_ratio
        self.zeta = positive_vector("damping_ratio", zeta, m)
        self.force_feedforward = bool(force_feedforward)

    def task_force(self, t, state, td, ref, F, f, period):
        D = self.D if self.D is not None else 2 * self.zeta * np.sqrt(self.K * np.diag(td.M_x))
        F_cmd = (td.M_x @ ref.Xddot + td.C_x @ ref.Xdot + td.G_x + self.K * (ref.X - state.X)
                 + D * (ref.Xdot - state.Xdot))
        if self.force_feedforward:
            F_cmd = F_cmd + F
        return F_cmd, {}
