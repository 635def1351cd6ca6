"""Reference generators: from the desired motion and the measured force to the reference ``X_r``.

One sign convention, used everywhere: the impedance error is ``E = X_d - X_r`` and the force error
is ``Delta f = f_e - f_d``, with ``f_e >= 0`` the normal force the robot exerts on the environment.
The impedance ``M_d E'' + B_d E' + K_d E = Delta F`` (the paper's Eq. 14) then retracts the
reference when the force is too high. (The printed Eq. 18 has the opposite sign on the
``B_d, K_d`` terms, which would make the free-space filter unstable; see
docs/paper-realisation.md.)

The task space is split into the force direction ``d`` (a unit vector of task coordinates, into
the environment) and its orthogonal complement. Motion along the complement always follows the
free-space impedance filter, which, started on ``X_d``, keeps ``X_r = X_d``. Along ``d`` a
generator runs its own contact law during a contact phase, which starts when the desired
position crosses the generator's model of the surface (``d . X_d >= x_e``, the paper's
"``x >= x_e``") and ends when it comes back. Each law starts from the reference position and
velocity it takes over, so ``X_r`` and ``X_r'`` never jump; a generator may keep the free
filter for a while inside a contact phase (:meth:`ReferenceGenerator._law_may_start`).

Every law is integrated with the same semi-implicit Euler scheme (velocity first, then position
with the new velocity): along ``d`` the reference of step ``k`` satisfies exactly

    x_r'(k) = x_r'(k-1) + lambda x_r''(k),   x_r(k) = x_r(k-1) + lambda x_r'(k),

so the acceleration handed to the controller is the backward difference of the velocity it gets.
(Laws written in the error ``e = x_d - x_r`` satisfy it to ``O(lambda |d^3 x_d / dt^3|)``,
because the desired motion is sampled, not integrated.)

Anti-windup: :meth:`ReferenceGenerator.step` takes ``actuator_saturated``, whether the previous
controller step saturated a joint. While it is true an integrating generator holds its
integrator (conditional integration).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from vicontrol.config.engine import Float, Section
from vicontrol.exceptions import ParameterError, StabilityError
from vicontrol.trajectory.profiles import minimum_jerk_blend


@dataclass(frozen=True)
class Impedance:
    """Target impedance ``m_d E'' + b_d E' + k_d E = Delta f`` of one axis.

    Attributes:
        m_d: Inertia [kg] (> 0).
        b_d: Damping [N s/m] (>= 0).
        k_d: Stiffness [N/m] (>= 0).
    """

    m_d: float
    b_d: float
    k_d: float

    def __post_init__(self):
        if not (math.isfinite(self.m_d) and self.m_d > 0):
            raise ParameterError("m_d", self.m_d, "a positive inertia [kg]")
        if not (math.isfinite(self.b_d) and self.b_d >= 0):
            raise ParameterError("b_d", self.b_d, "a non-negative damping [N s/m]")
        if not (math.isfinite(self.k_d) and self.k_d >= 0):
            raise ParameterError("k_d", self.k_d, "a non-negative stiffness [N/m]")


#: The paper's free-space impedance (Step 1): m_d = 1, b_d = 50, k_d = 500.
PAPER_FREE = Impedance(1.0, 50.0, 500.0)
#: The paper's contact-space impedance (Step 1): m_d = b_d = k_d = 1.
PAPER_CONTACT = Impedance(1.0, 1.0, 1.0)


def routh_bound(m_d: float, b_d: float, period: float) -> float:
    """Upper bound of Eq. (27): ``alpha < lambda b_d / (lambda b_d + m_d)``."""
    return period * b_d / (period * b_d + m_d)


def check_integral_gain(
    name: str,
    value: float,
    imp: Impedance,
    period: float,
    allow_unstable: bool,
    warnings: list[str],
) -> None:
    """Check ``0 < value < routh_bound(...)``; raise :class:`StabilityError` or warn."""
    bound = routh_bound(imp.m_d, imp.b_d, period)
    if math.isfinite(value) and 0.0 < value < bound:
        return
    allowed = (f"0 < {name} < {bound:.6g}, the Routh bound of Eq. (27) lambda b_d / "
               f"(lambda b_d + m_d) for lambda = {period:g} s, m_d = {imp.m_d:g}, "
               f"b_d = {imp.b_d:g}")
    if not math.isfinite(value) or not allow_unstable:
        raise StabilityError(name, value, allowed + " (or set allow_unstable: true)")
    msg = f"{name} = {value!r} violates {allowed}"
    warnings.append(msg + " (allowed by allow_unstable: true)")


def impedance_schema(doc: str, default: Impedance, with_k: bool = True) -> Section:
    """The schema section of one :class:`Impedance` (``m_d``, ``b_d`` and maybe ``k_d``)."""
    fields = {
        "m_d": Float("target inertia", unit="kg", default=default.m_d, min=0.0,
                     min_inclusive=False),
        "b_d": Float("target damping", unit="N s/m", default=default.b_d, min=0.0),
    }
    if with_k:
        fields["k_d"] = Float("target stiffness", unit="N/m", default=default.k_d, min=0.0)
    return Section(fields, doc, default={})


#: The keys every generator has, one field object each, shared by every generator's section:
#: a child file that changes ``generator.type`` keeps them (the ``extends:`` rule).
COMMON_FIELDS = {
    "free": impedance_schema("free-space impedance (paper: 1, 50, 500)", PAPER_FREE),
    "surface_error": Float("error of the generator's surface position along the force "
                           "direction (its x_e = true x_e + this)", unit="m", default=0.0),
    "force_ramp": Float("time over which the desired force rises from 0 to F_d at the start "
                        "of each contact phase, a minimum-jerk blend (0: the step of the "
                        "printed Examples)", unit="s", default=0.0, min=0.0),
}


def generator_schema(fields: dict, doc: str) -> Section:
    """A generator's section: the keys every generator has (:data:`COMMON_FIELDS`), then its
    own."""
    return Section({**COMMON_FIELDS, **fields}, doc)


class NormalMotion(NamedTuple):
    """A motion along the force direction ``d`` at one step.

    Attributes:
        x: Position along ``d`` [m].
        xdot: Velocity [m/s].
        xddot: Acceleration [m/s^2].
    """

    x: float
    xdot: float
    xddot: float


class ContactStep(NamedTuple):
    """What a contact law returns for one period: the reference along ``d`` and its record.

    Attributes:
        x_r, xdot_r, xddot_r: Reference position [m], velocity [m/s], acceleration [m/s^2].
        info: Values recorded as ``gen_<name>``.
    """

    x_r: float
    xdot_r: float
    xddot_r: float
    info: dict


@dataclass
class Reference:
    """What a generator returns at one controller step.

    Attributes:
        X: Reference position ``X_r`` [m] (task axes).
        Xdot: Reference velocity [m/s].
        Xddot: Reference acceleration [m/s^2].
        in_contact: True during a contact phase (force control along ``force_direction``).
        f_d: Desired normal force [N] (0 outside contact phases).
        force_direction: Unit vector of task coordinates into the environment.
        info: Scalars to record (impedance parameters in use, integrator state, ...).
    """

    X: np.ndarray
    Xdot: np.ndarray
    Xddot: np.ndarray
    in_contact: bool
    f_d: float
    force_direction: np.ndarray
    info: dict[str, float] = field(default_factory=dict)


class ReferenceGenerator(ABC):
    """Base of every generator: free-space filter, contact phases and switching.

    Args:
        force_direction: Task-space unit vector into the environment (normalised here).
        surface_offset: The generator's model of the surface position along ``d``, ``x_e`` [m].
        period: Controller (and generator) sampling period ``lambda`` [s].
        free: Free-space impedance (the paper's ``1, 50, 500`` by default).
    """

    #: Names of the ``info`` entries, in a fixed order (recorded as signals ``gen_<name>``).
    info_keys: tuple[str, ...] = ("m_d", "b_d", "k_d")

    def __init__(
        self, force_direction, surface_offset: float, period: float, free: Impedance = PAPER_FREE,
        *, force_ramp: float = 0.0,
    ):
        d = np.asarray(force_direction, dtype=float)
        norm = float(np.linalg.norm(d))
        if d.ndim != 1 or not np.isfinite(norm) or norm < 1e-9:
            raise ParameterError("force_direction", force_direction, "a non-zero task vector")
        if not (math.isfinite(period) and period > 0):
            raise ParameterError("period", period, "a positive controller period [s]")
        if not math.isfinite(surface_offset):
            raise ParameterError("surface_offset", surface_offset, "a finite position [m]")
        if not (math.isfinite(force_ramp) and force_ramp >= 0):
            raise ParameterError("force_ramp", force_ramp, "a duration >= 0 [s] (0: a step)")
        self.force_ramp = float(force_ramp)
        #: The generator's error on the surface position along ``d`` [m] (its ``x_e`` = the
        #: true one + this), kept when the surface is followed per step.
        self.surface_error = 0.0
        self._phase_start = 0.0
        self.d = d / norm
        self.P_t = np.eye(d.shape[0]) - np.outer(self.d, self.d)
        self.x_e = float(surface_offset)
        self.period = float(period)
        self.free = free
        self._cb, self._ck = -free.b_d / free.m_d, -free.k_d / free.m_d
        self.warnings: list[str] = []
        self._in_contact = False
        self._law_active = False  # the contact law runs (a contact phase may begin without)
        self._E_t = np.zeros(d.shape[0])
        self._Ed_t = np.zeros(d.shape[0])
        self._e_n = 0.0
        self._ed_n = 0.0
        # last reference and desired motion along d
        self._last_ref = NormalMotion(0.0, 0.0, 0.0)
        self._last_desired = NormalMotion(0.0, 0.0, 0.0)
        # the last reference and desired motion as task vectors (to re-project them on a new d)
        self._last_ref_vectors = None
        self._last_desired_vectors = None

    # -------------------------------------------------------------- public
    def follow_surface(self, force_direction, surface_offset: float) -> None:
        """Turn the force direction to ``force_direction`` (a unit task vector) and set the
        surface position along it to ``surface_offset`` (the true one; :attr:`surface_error`
        is added): the local tangent plane at the contact point, on a curved surface, each
        step before :meth:`step`.

        The free filter's error ``E = E_t + d e_n`` is split again along the new ``d``; the
        previous step's reference and desired motion along ``d`` (from which a contact law
        starts and the free filter restarts) are projected on it; a contact law's own state is
        measured from the surface (a depth, a force) and carries over.
        """
        d = np.asarray(force_direction, dtype=float)
        self.x_e = float(surface_offset) + self.surface_error
        if d.tolist() == self.d.tolist():  # np.array_equal of two short vectors, in floats
            return
        E = self._E_t + self.d * self._e_n
        Ed = self._Ed_t + self.d * self._ed_n
        self.d = d
        self.P_t = np.eye(d.shape[0]) - np.outer(d, d)
        self._E_t, self._Ed_t = self.P_t @ E, self.P_t @ Ed
        if not self._law_active:
            self._e_n, self._ed_n = float(d @ E), float(d @ Ed)
        if self._last_ref_vectors is not None:
            self._last_ref = NormalMotion(*(float(d @ x) for x in self._last_ref_vectors))
            self._last_desired = NormalMotion(*(float(d @ x) for x in self._last_desired_vectors))

    def reset(self, X_r, Xdot_r, X_d, Xdot_d) -> None:
        """Start the filter at ``X_r, X_r'`` for a desired ``X_d, X_d'`` (free space)."""
        E = np.asarray(X_d, float) - np.asarray(X_r, float)
        Ed = np.asarray(Xdot_d, float) - np.asarray(Xdot_r, float)
        self._E_t = self.P_t @ E
        self._Ed_t = self.P_t @ Ed
        self._e_n = float(self.d @ E)
        self._ed_n = float(self.d @ Ed)
        self._in_contact = False
        self._law_active = False
        self._last_ref = NormalMotion(float(self.d @ np.asarray(X_r, float)),
                                      float(self.d @ np.asarray(Xdot_r, float)), 0.0)
        self._last_desired = NormalMotion(float(self.d @ np.asarray(X_d, float)),
                                          float(self.d @ np.asarray(Xdot_d, float)), 0.0)
        zero = np.zeros(self.d.shape[0])
        self._last_ref_vectors = (np.asarray(X_r, float), np.asarray(Xdot_r, float), zero)
        self._last_desired_vectors = (np.asarray(X_d, float), np.asarray(Xdot_d, float), zero)

    def step(self, t: float, X_d, Xdot_d, Xddot_d, f_d: float, f_meas: float,
             actuator_saturated: bool = False) -> Reference:
        """Advance by one period and return the reference.

        Args:
            t: Time [s].
            X_d, Xdot_d, Xddot_d: Desired task position [m], velocity [m/s], acceleration
                [m/s^2].
            f_d: Desired normal force during contact [N].
            f_meas: Measured normal force the robot exerts on the environment [N].
            actuator_saturated: Whether the previous controller step saturated a joint torque;
                while true, integrators hold (anti-windup by conditional integration).
        """
        lam = self.period
        d = self.d
        imp = self.free
        # motion along the surface: the free-space filter, E = X_d - X_r. It is linear and
        # starts orthogonal to d, so E_t stays orthogonal to d and
        # X_r = P_t (X_d - E_t) + d x_r = X_d - E_t + d (x_r - d . X_d).
        Edd_t = self._cb * self._Ed_t + self._ck * self._E_t
        self._Ed_t = self._Ed_t + lam * Edd_t
        self._E_t = self._E_t + lam * self._Ed_t
        desired = NormalMotion(float(d @ X_d), float(d @ Xdot_d), float(d @ Xddot_d))
        xd_n, xdd_n, xddd_n = desired
        want_contact = xd_n >= self.x_e
        if want_contact and not self._in_contact:
            self._in_contact = True
            self._phase_start = t
        elif not want_contact and self._in_contact:
            self._in_contact = False
            if self._law_active:
                # the free filter restarts from the previous step's reference (no jump)
                ref, prev = self._last_ref, self._last_desired
                self._e_n, self._ed_n = prev.x - ref.x, prev.xdot - ref.xdot
            self._law_active = False
        if self._in_contact and self.force_ramp > 0.0:
            f_d = f_d * minimum_jerk_blend((t - self._phase_start) / self.force_ramp)
        if (self._in_contact and not self._law_active
                and self._law_may_start(self._last_ref, f_d)):
            self._law_active = True
            self._enter_contact(self._last_ref, f_d, f_meas)
        fd_out = f_d if self._in_contact else 0.0
        if self._law_active:
            x_r, xd_r, xdd_r, info = self._contact_step(t, desired, f_d, f_meas,
                                                        bool(actuator_saturated))
        else:
            edd = -(imp.b_d * self._ed_n + imp.k_d * self._e_n) / imp.m_d
            self._ed_n += lam * edd
            self._e_n += lam * self._ed_n
            x_r, xd_r, xdd_r = xd_n - self._e_n, xdd_n - self._ed_n, xddd_n - edd
            info = self._free_info()
        self._last_ref = NormalMotion(x_r, xd_r, xdd_r)
        self._last_desired = desired
        ref = Reference(  # positional: X, Xdot, Xddot, in_contact, f_d, force_direction, info
            X_d - self._E_t + d * (x_r - xd_n),
            Xdot_d - self._Ed_t + d * (xd_r - xdd_n),
            Xddot_d - Edd_t + d * (xdd_r - xddd_n),
            self._in_contact, fd_out, d, info)
        self._last_ref_vectors = (ref.X, ref.Xdot, ref.Xddot)
        self._last_desired_vectors = (X_d, Xdot_d, Xddot_d)
        return ref

    # -------------------------------------------------------------- subclass hooks
    def _free_info(self) -> dict[str, float]:
        nan = float("nan")
        info = {k: nan for k in self.info_keys}
        info.update(m_d=self.free.m_d, b_d=self.free.b_d, k_d=self.free.k_d)
        return info

    def _law_may_start(self, reference: NormalMotion, f_d: float) -> bool:
        """Whether the contact law takes over from ``reference`` (the previous step's) for a
        desired force ``f_d`` [N]; until then, in a contact phase, the free filter keeps
        following the desired motion."""
        return True

    @abstractmethod
    def _enter_contact(self, reference: NormalMotion, f_d: float, f_meas: float) -> None:
        """Start the contact law from the previous step's reference motion along ``d``.

        Args:
            reference: The reference position [m], velocity [m/s] and acceleration [m/s^2]
                of the previous step, which the contact law takes over.
            f_d: Desired normal force [N].
            f_meas: Measured normal force [N].
        """

    @abstractmethod
    def _contact_step(self, t: float, desired: NormalMotion, force_desired: float,
                      force_measured: float, hold_integrator: bool) -> ContactStep:
        """One period of the contact law along ``d``.

        Args:
            t: Time [s].
            desired: The desired motion along ``d``.
            force_desired: Desired normal force [N].
            force_measured: Measured normal force [N].
            hold_integrator: Hold the force-error integrator this period (the previous
                controller step saturated).
        """

    @classmethod
    def from_config(cls, cfg: dict, context) -> ReferenceGenerator:
        """From a validated ``generator`` section of this generator's ``type:``."""
        raise NotImplementedError
