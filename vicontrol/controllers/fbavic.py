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

Theta is updated after the torque limits (:meth:`FBAVIC.after_limits`), so the wrench of a
step uses Theta before that step's update (as the printed law integrated by explicit Euler),
and the adaptive law's ``anti_windup`` can hold it while the torque saturates.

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

from vicontrol.config.defaults import constructor_defaults
from vicontrol.config.engine import Bool, Float, Str, Vector
from vicontrol.controllers.law import (
    ROBUST_KINDS,
    TaskGains,
    TaskLaw,
    TaskWrench,
    finite_positive,
    positive_vector,
    robust_term,
)
from vicontrol.exceptions import ParameterError
from vicontrol.fuzzy import AdaptiveLaw, FuzzySystem, GaussianMembership
from vicontrol.fuzzy.adaptive import DEFAULT_ETA, PAPER_GAMMA

CONTACT_ERRORS = ("force", "position")


def paper_fls(rule_base: str = "grid") -> FuzzySystem:
    """The FLS of Step 2: three inputs, five Gaussians each, centres -pi/6..pi/6, width pi/24."""
    return FuzzySystem([GaussianMembership.paper()] * 3, rule_base=rule_base)


class FBAVIC(TaskLaw):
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
        adaptive: The adaptive law; default ``Gamma = 100`` (paper), ``eta = 0.01``.
        model_feedforward: Add the nominal ``Psi_0`` (see the module docstring).
        force_feedforward: Add the measured ``F_e`` (Eq. 36).
        contact_error: ``"force"`` (Eq. 32) or ``"position"`` (``e* = E_s`` in contact too,
            with ``lambda_free`` on the force direction: the inner position loop of a
            position-based impedance scheme, so the generator alone sets the force).
    """

    info_keys = ("theta_norm",)
    summary_signals = {"theta_norm": "Frobenius norm of the FLS weights ||Theta||_F [-]"}

    def __init__(self, model, k_s=500.0, lambda_free=2.0, lambda_contact=0.1,
                 lambda_contact_motion=None, w0=2.0, robust="sign", robust_width=0.01,
                 fls: FuzzySystem | None = None, adaptive: AdaptiveLaw | None = None,
                 model_feedforward=True, force_feedforward=True, contact_error="force"):
        super().__init__(model)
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
        self.adaptive = adaptive if adaptive is not None else AdaptiveLaw(PAPER_GAMMA, DEFAULT_ETA)
        if contact_error not in CONTACT_ERRORS:
            raise ParameterError("contact_error", contact_error,
                                 " or ".join(map(repr, CONTACT_ERRORS)))
        self.contact_error = contact_error
        self.model_feedforward = bool(model_feedforward)
        self.force_feedforward = bool(force_feedforward)
        self.reset()

    def reset(self):
        self.theta = np.zeros((self.fls.n_rules, self.model.n_task))
        # the FLS inputs (X, X', Lambda e*) as rows: three contiguous copies a step, handed
        # to the FLS transposed (one row per axis)
        self._fls_rows = np.empty((3, self.model.n_task))
        self._force_error_prev = None
        self._step = None  # (xi, s) of the last wrench, for the update after the limits

    def task_wrench(self, t, state, task_dynamics, reference, force_task_measured,
                    force_normal_measured, period) -> TaskWrench:
        e_s = reference.X - state.X
        e_s_dot = reference.Xdot - state.Xdot
        force_dir = reference.force_direction
        if reference.in_contact and self.contact_error == "force":
            lambda_motion, lambda_force = self.lambda_contact_motion, self.lambda_contact
            e_tangent = e_s - force_dir * (force_dir @ e_s)
            e_tangent_dot = e_s_dot - force_dir * (force_dir @ e_s_dot)
            force_error = reference.f_d - force_normal_measured
            if self._force_error_prev is None:
                force_error_dot = 0.0
            else:
                force_error_dot = (force_error - self._force_error_prev) / period
            self._force_error_prev = force_error
            lambda_e = lambda_motion * e_tangent + force_dir * (lambda_force * force_error)
            lambda_e_dot = (lambda_motion * e_tangent_dot
                            + force_dir * (lambda_force * force_error_dot))
        elif reference.in_contact:  # contact_error == "position": track X_r on every axis
            self._force_error_prev = None
            lambda_motion, lambda_normal = self.lambda_contact_motion, self.lambda_free
            lambda_e = (lambda_motion * (e_s - force_dir * (force_dir @ e_s))
                        + force_dir * (lambda_normal * (force_dir @ e_s)))
            lambda_e_dot = (lambda_motion * (e_s_dot - force_dir * (force_dir @ e_s_dot))
                            + force_dir * (lambda_normal * (force_dir @ e_s_dot)))
        else:
            self._force_error_prev = None
            lambda_e = self.lambda_free * e_s
            lambda_e_dot = self.lambda_free * e_s_dot
        s = e_s_dot + lambda_e
        fls_rows = self._fls_rows
        fls_rows[0] = state.X
        fls_rows[1] = state.Xdot
        fls_rows[2] = lambda_e
        xi = self.fls.basis_batch_unchecked(fls_rows.T)
        theta = self.theta
        fls_output = np.einsum("jp,pj->j", xi, theta)
        u = robust_term(s, self.w0, self.robust, self.robust_width)
        wrench = self.k_s * s + fls_output + u
        if self.force_feedforward:
            wrench = wrench + force_task_measured
        if self.model_feedforward:
            td = task_dynamics
            wrench = (wrench + td.M_x @ (reference.Xddot + lambda_e_dot)
                      + td.C_x @ (reference.Xdot + lambda_e) + td.G_x)
        self._step = (xi, s)
        return TaskWrench(wrench, {"s": s, "fls_output": fls_output})

    def after_limits(self, saturated, period) -> dict:
        """Eq. (41) with this step's ``xi`` and ``s``, with the adaptive law's anti-windup
        (``Theta`` held while any joint saturates, by default); records ``|Theta|`` after the
        update."""
        theta = self.theta
        if self._step is not None:
            xi, s = self._step
            self._step = None
            # any() of a list: a plain bool without numpy's reduction machinery
            self.adaptive.update(theta, xi, s, period, any(np.ravel(saturated).tolist()))
        flat = theta.ravel()
        return {"theta_norm": math.sqrt(float(flat @ flat))}

    def task_gains(self, task_dynamics) -> TaskGains:
        """In free space ``F = k_s (E_s' + Lambda E_s) + ...``: damping ``k_s``, stiffness
        ``k_s lambda_free``."""
        return TaskGains(self.k_s * self.lambda_free, self.k_s.copy(),
                         "damping = controller.k_s, "
                         "stiffness = controller.k_s * controller.lambda_free")

    @classmethod
    def from_config(cls, cfg: dict, context) -> FBAVIC:
        """From a validated ``controller`` section of ``type: fbavic`` or ``fbic``."""
        return cls(
            context.nominal, k_s=cfg["k_s"], lambda_free=cfg["lambda_free"],
            lambda_contact=cfg["lambda_contact"],
            lambda_contact_motion=cfg["lambda_contact_motion"], w0=cfg["w0"],
            robust=cfg["robust"], robust_width=cfg["robust_width"],
            fls=FuzzySystem.from_config(cfg["fls"]),
            adaptive=AdaptiveLaw.from_config(cfg["adaptive"]),
            model_feedforward=cfg["model_feedforward"],
            force_feedforward=cfg["force_feedforward"], contact_error=cfg["contact_error"])


class FBIC(FBAVIC):
    """The paper's FBIC baseline: FBAVIC's control law, used with a constant-impedance generator.

    The class is the same law; the scenario pairs it with ``generator: {type: constant}``.
    """


_D = constructor_defaults(FBAVIC)
_POS = {"min": 0.0, "min_inclusive": False}

#: The ``controller`` keys of FBAVIC and FBIC (the task-space controller adds its own).
FBAVIC.SCHEMA_FIELDS = {
    "k_s": Vector("gain on s (one, or one per axis)", unit="N s/m", scalar_ok=True,
                  default=_D["k_s"], **_POS),
    "lambda_free": Float("Lambda in free space", unit="1/s", default=_D["lambda_free"], **_POS),
    "lambda_contact": Float("Lambda on the force direction in contact", unit="m/(N s)",
                            default=_D["lambda_contact"], **_POS),
    "lambda_contact_motion": Float("Lambda on motion axes in contact; null: lambda_contact",
                                   unit="1/s", default=_D["lambda_contact_motion"], **_POS),
    "w0": Vector("robust gain of Eq. (40) (one, or one per axis)", unit="N", scalar_ok=True,
                 default=_D["w0"], min=0.0),
    "robust": Str("robust term: sign (Eq. 40), sat or tanh (boundary layer)",
                  default=_D["robust"], choices=ROBUST_KINDS),
    "robust_width": Float("boundary-layer width phi", unit="m/s", default=_D["robust_width"],
                          **_POS),
    "contact_error": Str("e* in contact on the force direction: force (Eq. 32) or position",
                         default=_D["contact_error"], choices=CONTACT_ERRORS),
    "model_feedforward": Bool("add the nominal part of Psi (Eq. 34) computed from the nominal "
                              "model; false: the literal Eq. (36)",
                              default=_D["model_feedforward"]),
    "force_feedforward": Bool("add the measured contact force F_e (Eq. 36)",
                              default=_D["force_feedforward"]),
    "fls": FuzzySystem.SCHEMA,
    "adaptive": AdaptiveLaw.SCHEMA,
}
FBAVIC.SCHEMA_DOC = "the paper's fuzzy controller (Eqs. 30-41)"
