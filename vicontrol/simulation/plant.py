"""The plant: the true model, its contact with the environment, the disturbance, the integrator.

    M(q) q'' + C(q, q') q' + G(q) + tau_d(t) = tau + J_c^T f_env(q, q'),

where ``f_env`` is the force the environment exerts on the robot at the task frame's origin,
evaluated inside the integrator (at every RK4 stage), along the outward normal of the surface at
the point closest to the task frame's origin. Joint accelerations come from Pinocchio's
ABA on the true model. ``tau_d`` is the disturbance; the paper's ``-tau_e = -J^T F_e`` is the
``J_c^T f_env`` term. The controller never sees this object.
"""

from __future__ import annotations

from functools import partial

import numpy as np
import pinocchio as pin

from vicontrol.disturbance import Disturbance, NoDisturbance
from vicontrol.environment.base import Environment
from vicontrol.environment.surface import Surface
from vicontrol.robot.model import RobotModel


class Plant:
    """The true model under a held torque.

    Args:
        model: The true robot model.
        environment: Contact surface and law; ``None`` for free space.
        disturbance: Joint torque disturbance ``tau_d(t)``.
        dt: Integration step [s].
        integrator: ``"rk4"`` or ``"euler"`` (semi-implicit).
    """

    def __init__(self, model: RobotModel, environment: Environment | None,
                 disturbance: Disturbance, dt: float, integrator: str):
        self.model = model
        self.environment = environment
        self.disturbance = disturbance
        self.dt = dt
        self.integrator = integrator
        self._pm = model.model
        self._pd = model.model.createData()
        self._frame_id = model.frame_id
        self._nv = model.nv
        self._contact_memo = None
        self._has_disturbance = not isinstance(disturbance, NoDisturbance)
        # RK4's factors dt/2, dt, dt/6 and 2 as 0-d arrays: numpy multiplies an array by one
        # about 40 % faster than by a Python float, and the products are the same
        self._rk4_factors = tuple(np.array(x) for x in (0.5 * dt, dt, dt / 6.0, 2.0))
        if environment is not None:
            self._plane = isinstance(environment.surface, Surface)
            self._normal = environment.surface.normal.copy()
            self._normal_offset = float(self._normal @ environment.surface.point)
            self._tool_radius = environment.tool_radius
            if self._tool_radius:  # the tip's centre meets the plane moved out by the radius
                self._normal_offset += self._tool_radius
            self._force_law = environment.model.force

    def contact(self, q, v) -> tuple[float, float]:
        """Contact at the task frame: ``(depth [m], normal force [N])``; ``(0, 0)`` in free
        space.

        The depth is ``-signed distance`` of the task frame's origin to the surface, its rate
        ``-(n . v)`` with ``n`` the outward normal at the closest surface point (the plane's
        normal for a plane). The loop measures the contact at the state it then integrates
        from, so the first RK4 stage asks again for the same ``(q, v)`` objects: the last answer
        is kept for that.
        """
        return self._contact(q, v)[:2]

    def contact_normal(self, q, v):
        """The unit outward normal [world] along which the contact force of :meth:`contact`
        acts on the robot (``None`` in free space)."""
        return None if self.environment is None else self._contact(q, v)[2]

    def _contact(self, q, v):
        """``(depth, force, normal)`` at ``(q, v)``, kept for the same ``(q, v)`` objects."""
        if self.environment is None:
            return 0.0, 0.0, None
        memo = self._contact_memo
        if memo is not None and memo[0] is q and memo[1] is v:
            return memo[2]
        out = self._contact_eval(q, v)
        self._contact_memo = (q, v, out)
        return out

    def _contact_eval(self, q, v):
        m, d = self._pm, self._pd
        pin.forwardKinematics(m, d, q, v)
        p = pin.updateFramePlacement(m, d, self._frame_id).translation
        if self._plane:  # the arithmetic of the recorded runs, kept to the last bit
            normal = self._normal
            signed = float(normal @ p) - self._normal_offset
        else:
            signed, normal = self.environment.tip_distance_and_normal(p)
        if signed >= 0.0:
            return 0.0, 0.0, normal
        vel = pin.getFrameVelocity(m, d, self._frame_id, pin.LOCAL_WORLD_ALIGNED).linear
        depth = -signed
        return depth, self._force_law(depth, -float(normal @ vel)), normal

    def _torque_at(self, tau, t):
        """The torque the joints feel at ``t``: ``tau - tau_d(t)``."""
        return tau - self.disturbance.torque(t, self._nv) if self._has_disturbance else tau

    def acceleration(self, q, v, tau_effective):
        """Joint accelerations under ``tau_effective`` (disturbance included) and contact."""
        m, d = self._pm, self._pd
        if self.environment is not None:
            _, force, normal = self._contact(q, v)
            if force > 0.0:  # along the outward normal at the contact: it only pushes
                J = pin.computeFrameJacobian(m, d, q, self._frame_id, pin.LOCAL_WORLD_ALIGNED)
                tau_effective = tau_effective + force * (normal @ J[:3])
        return pin.aba(m, d, q, v, tau_effective)

    def integrate(self, q, v, tau, t: float, substeps: int):
        """``substeps`` steps of ``dt`` from ``(q, v)`` at time ``t`` with ``tau`` held.

        ``q`` moves by ``add(q, dq)``: ``q + dq`` when ``nq == nv`` (the same arithmetic as
        ever), ``pin.integrate(model, q, dq)`` for an arm with continuous joints, whose ``q``
        holds ``(cos, sin)`` per such joint (``q + dt v`` would leave the unit circle).
        """
        dt = self.dt
        accel = self.acceleration
        add = np.add if self._pm.nq == self._pm.nv else partial(pin.integrate, self._pm)
        if self.integrator == "euler":
            for i in range(substeps):
                a = accel(q, v, self._torque_at(tau, t + i * dt))
                v = v + dt * a
                q = add(q, dt * v)
            return q, v
        h, full, sixth, two = self._rk4_factors
        for i in range(substeps):
            ti = t + i * dt
            if self._has_disturbance:  # the torque at the three distinct stage times
                tau0, tau_h, tau1 = (self._torque_at(tau, ti), self._torque_at(tau, ti + 0.5 * dt),
                                     self._torque_at(tau, ti + dt))
            else:
                tau0 = tau_h = tau1 = tau
            a1 = accel(q, v, tau0)
            q2, v2 = add(q, h * v), v + h * a1
            a2 = accel(q2, v2, tau_h)
            q3, v3 = add(q, h * v2), v + h * a2
            a3 = accel(q3, v3, tau_h)
            q4, v4 = add(q, full * v3), v + full * a3
            a4 = accel(q4, v4, tau1)
            q = add(q, sixth * (v + two * v2 + two * v3 + v4))
            v = v + sixth * (a1 + two * a2 + two * a3 + a4)
        return q, v
