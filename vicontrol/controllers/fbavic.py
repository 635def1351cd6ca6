"""FBAVIC: the paper's fuzzy-based adaptive variable impedance controller (Eqs. 30-41).

    E_s = X_r - X,  s = E_s' + Lambda e*,                               (30), (31)
    e* = E_s in free space; in contact, along the force direction d,
         e*_d = f_d - f (the force error, sign chosen so that s pushes harder when the force is
         too low; the printed Delta F = F_e - F_d would push harder when it is too high), and
         E_s on the other axes,                                        (32)
    F  = k_s s + F_e + Theta^T xi(X, X', Lambda e*) + u  (+ Psi_0),      (36)
    u  = w0 sgn(s) (or w0 sat(s/phi), w0 tanh(s/phi)),                  (40)
    Theta' = Gamma (xi s^T - eta Theta),                                (41)
    tau = J^T F.

``Psi`` (Eq. 34) holds known nominal terms and the unknown ``Y_x``. With
``model_feedforward=True`` (default) the nominal part
``Psi_0 = M_0x (X_r'' + Lambda e*') + C_0x (X_r' + Lambda e*) + G_0x`` is computed from the
nominal model and the FLS learns only the rest; ``False`` is the literal Eq. (36), where the
FLS must learn gravity too.

One FLS per task axis, with the three inputs ``(X_j, X_j', (Lambda e*)_j)`` of the paper's
Step 2 and its own column of ``Theta``.

FBIC, the paper's Example 2 baseline, is this controller driven by a constant-impedance
generator (see :class:`FBIC`).
"""

from __future__ import annotations

import math

import numpy as np

from vicontrol.controllers.base import (
    DEFAULT_NULL_SPACE,
    DEFAULT_SINGULARITY,
    ROBUST_KINDS,
    Controller,
    NullSpace,
    Singularity,
    finite_positive,
    positive_vector,
    robust_term,
)
from vicontrol.exceptions import ParameterError
from vicontrol.fuzzy import AdaptiveLaw, FuzzySystem, GaussianMembership

CONTACT_ERRORS = ("force", "position")


def paper_fls(rule_base: str = "grid") -> FuzzySystem:
    """The FLS of Step 2: three inputs, five Gaussians each, centres -pi/6..pi/6, width pi/24."""
    return FuzzySystem([GaussianMembership.paper()] * 3, rule_base=rule_base)


class FBAVIC(Controller):
    """The paper's controller (see the module docstring).

    Args:
        model: Nominal model.
        k_s: Gain on ``s`` per axis [N s/m] (paper 500).
        lambda_free: ``Lambda`` in free space [1/s] (paper 2).
        lambda_contact: ``Lambda`` on the force direction in contact [m/(N s)] (paper 0.1).
        lambda_contact_motion: ``Lambda`` on the motion axes in contact [1/s]; ``None`` uses
            ``lambda_contact`` (the paper's ``Lambda = 0.1 I``).
        w0: Robust gain per axis [N] (paper 2).
        robust: ``"sign"`` (Eq. 40), ``"sat"`` or ``"tanh"`` (boundary layer ``robust_width``).
        robust_width: Boundary-layer width ``phi`` [m/s].
        fls: The fuzzy system (three inputs); default :func:`paper_fls`.
        adaptive: The adaptive law; default ``Gamma = 100``, ``eta = 0.01``.
        model_feedforward: Add the nominal ``Psi_0`` (see the module docstring).
        force_feedforward: Add the measured ``F_e`` (Eq. 36).
        contact_error: ``"force"`` (Eq. 32) or ``"position"`` (``e* = E_s`` in contact too,
            with ``lambda_free`` on the force direction: the inner position loop of a
            position-based impedance scheme, so the generator alone sets the force).
        effort_limit, rate_limit, null_space, singularity: see :class:`Controller`.
    """

    info_keys = ("theta_norm",)

    def __init__(self, model, k_s=500.0, lambda_free=2.0, lambda_contact=0.1,
                 lambda_contact_motion=None, w0=2.0, robust="sign", robust_width=0.01,
                 fls: FuzzySystem | None = None, adaptive: AdaptiveLaw | None = None,
                 model_feedforward=True, force_feedforward=True, contact_error="force",
                 effort_limit=None, rate_limit=None,
                 null_space: NullSpace | None = DEFAULT_NULL_SPACE,
                 singularity: Singularity = DEFAULT_SINGULARITY):
        super().__init__(model, effort_limit, rate_limit, null_space, singularity)
        m = model.n_task
        self.k_s = positive_vector("k_s", k_s, m)
        self.lambda_free = finite_positive("lambda_free", lambda_free)
        self.lambda_contact = finite_positive("lambda_contact", lambda_contact)
        self.lambda_contact_motion = finite_positive(
            "lambda_contact_motion",
            lambda_contact if lambda_contact_motion is None else lambda_contact_motion)
        self.w0 = positive_vector("w0", w0, m, allow_zero=True)
        if robust not in ROBUST_KINDS:
            raise ParameterError("robust", robust, " or ".join(map(repr, ROBUST_KINDS)))
        self.robust = robust
        self.robust_width = finite_positive("robust_width", robust_width)
        self.fls = fls if fls is not None else paper_fls()
        if self.fls.n_inputs != 3:
            raise ParameterError("fls", self.fls, "a fuzzy system with 3 inputs (X, X', Lambda e*)")
        self.adaptive = adaptive if adaptive is not None else AdaptiveLaw(100.0, 0.01)
        if contact_error not in CONTACT_ERRORS:
            raise ParameterError("contact_error", contact_error,
                                 " or ".join(map(repr, CONTACT_ERRORS)))
        self.contact_error = contact_error
        self.model_feedforward = bool(model_feedforward)
        self.force_feedforward = bool(force_feedforward)
        self.reset()

    def reset(self):
        super().reset()
        self.theta = np.zeros((self.fls.n_rules, self.model.n_task))
        self._fls_in = np.empty((self.model.n_task, 3))
        self._force_err_prev = None

    def task_force(self, t, state, td, ref, F, f, period):
        E = ref.X - state.X
        Ed = ref.Xdot - state.Xdot
        d = ref.force_direction
        if ref.in_contact and self.contact_error == "force":
            lt, ln = self.lambda_contact_motion, self.lambda_contact
            Et = E - d * (d @ E)
            Edt = Ed - d * (d @ Ed)
            ferr = ref.f_d - f
            if self._force_err_prev is None:
                ferr_dot = 0.0
            else:
                ferr_dot = (ferr - self._force_err_prev) / period
            self._force_err_prev = ferr
            le = lt * Et + d * (ln * ferr)
            le_dot = lt * Edt + d * (ln * ferr_dot)
        elif ref.in_contact:  # contact_error == "position": track X_r on every axis
            self._force_err_prev = None
            lt, ln = self.lambda_contact_motion, self.lambda_free
            le = lt * (E - d * (d @ E)) + d * (ln * (d @ E))
            le_dot = lt * (Ed - d * (d @ Ed)) + d * (ln * (d @ Ed))
        else:
            self._force_err_prev = None
            le = self.lambda_free * E
            le_dot = self.lambda_free * Ed
        s = Ed + le
        X_in = self._fls_in
        X_in[:, 0] = state.X
        X_in[:, 1] = state.Xdot
        X_in[:, 2] = le
        xi = self.fls.basis_batch_unchecked(X_in)
        theta = self.theta
        fuzzy = np.einsum("jp,pj->j", xi, theta)
        u = robust_term(s, self.w0, self.robust, self.robust_width)
        F_cmd = self.k_s * s + fuzzy + u
        if self.force_feedforward:
            F_cmd = F_cmd + F
        if self.model_feedforward:
            F_cmd = F_cmd + td.M_x @ (ref.Xddot + le_dot) + td.C_x @ (ref.Xdot + le) + td.G_x
        self.adaptive.step_inplace(theta, xi, s, period)
        flat = theta.ravel()
        info = {"s": s, "fls_output": fuzzy, "theta_norm": math.sqrt(float(flat @ flat))}
        return F_cmd, info


class FBIC(FBAVIC):
    """The paper's FBIC baseline: FBAVIC's control law, used with a constant-impedance generator.

    The class is the same law; the scenario pairs it with ``generator: {type: constant}``.
    """
