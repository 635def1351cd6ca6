"""Contact models, the contact state and the environment (a contact surface plus a contact model).

A :class:`ContactModel` maps the penetration depth ``D`` [m] and its rate ``D'`` [m/s] to the
magnitude of the normal force [N]. Every model is unilateral: the force is exactly 0 for
``D <= 0`` and never negative (the environment pushes, it never pulls).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from vicontrol.environment.surface import ContactSurface
from vicontrol.exceptions import ParameterError
from vicontrol.robot.task_frame import TASK_AXES, task_force_direction


def task_point(point, task_rows) -> np.ndarray:
    """A world point [m] in task coordinates: its x, y, z on the translational rows, 0 on the
    rotation rows (3-5)."""
    return np.concatenate([np.asarray(point, float), np.zeros(3)])[np.asarray(task_rows)]


def check_real(name: str, value: object, minimum: float = 0.0, strict: bool = False) -> float:
    """Return ``value`` as a finite float ``>= minimum`` (``> minimum`` if ``strict``).

    Raises:
        ParameterError: naming ``name`` and the allowed range.
    """
    allowed = f"a finite number {'>' if strict else '>='} {minimum:g}"
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ParameterError(name, value, allowed) from None
    if not math.isfinite(x) or x < minimum or (strict and x == minimum):
        raise ParameterError(name, value, allowed)
    return x


class ContactModel(ABC):
    """Normal-force law of a compliant environment.

    Attributes:
        name: Registry name of the model (``"linear"``, ``"duffing"``, ...).
    """

    name: str = "contact"

    @abstractmethod
    def force(self, depth: float, depth_rate: float = 0.0) -> float:
        """Normal force magnitude [N] at depth ``depth`` [m] and rate ``depth_rate`` [m/s].

        Exactly 0 for ``depth <= 0`` and never negative.
        """

    @abstractmethod
    def stiffness(self, depth: float) -> float:
        """Local stiffness ``dF/dD`` at zero rate [N/m] (right derivative at 0, 0 for D < 0)."""

    @classmethod
    def from_config(cls, cfg: dict) -> ContactModel:
        """From a validated section of this model's ``type:`` (its keys are the constructor's
        arguments)."""
        return cls(**{k: v for k, v in cfg.items() if k != "type"})

    @staticmethod
    def _clip(force: float) -> float:
        """Clip a force to be non-negative (the environment never pulls); NaN propagates."""
        return 0.0 if force < 0.0 else float(force)


@dataclass(frozen=True)
class ContactState:
    """The contact at one instant.

    Attributes:
        depth: Penetration depth ``D`` [m], 0 outside.
        depth_rate: ``dD/dt`` [m/s] (also reported when not in contact).
        force: Normal force magnitude [N], ``>= 0``.
        force_on_robot: Force the environment exerts on the robot, ``force * normal``, world [N].
        in_contact: ``depth > 0``.
        normal: Unit outward normal at the surface point closest to the contact point (the
            direction of ``force_on_robot``), world frame.
    """

    depth: float
    depth_rate: float
    force: float
    force_on_robot: np.ndarray
    in_contact: bool
    normal: np.ndarray | None = None


class Environment:
    """A surface with a contact model, touched by a ball-ended tool.

    The tool tip is a ball of radius ``tool_radius`` centred on the contact point (the task
    frame's origin; radius 0: the point itself). Its depth is ``tool_radius`` minus the
    signed distance of its centre, along the same normal: exactly the contact of the ball with
    a convex solid (the centre against the solid grown by the radius, rounded edges included),
    and the plane's half-space moved out by the radius.

    Args:
        surface: The contact surface (a plane, a solid or a mesh).
        model: The normal-force law, along the local normal.
        tool_radius: Radius of the tool tip [m], ``>= 0``.
        follow_normal: On a curved surface, whether the force direction of the generator and
            the controller follows the local normal at the contact point every control step
            (else it stays that of the reference tangent plane, ``surface.normal``). A plane
            has one normal: no effect.
    """

    __slots__ = ("surface", "model", "tool_radius", "follow_normal")

    def __init__(self, surface: ContactSurface, model: ContactModel, tool_radius: float = 0.0,
                 follow_normal: bool = True):
        if not isinstance(surface, ContactSurface):
            raise ParameterError("surface", surface, "a vicontrol.environment.ContactSurface "
                                 "(Surface, Sphere, Cylinder, Box, ConvexMesh)")
        if not isinstance(model, ContactModel):
            raise ParameterError("model", model, "a vicontrol.environment.ContactModel")
        self.surface = surface
        self.model = model
        self.tool_radius = check_real("tool_radius", tool_radius)
        self.follow_normal = bool(follow_normal)

    def tip_distance_and_normal(self, p) -> tuple[float, np.ndarray]:
        """Signed distance [m] of the tool tip (the ball of ``tool_radius`` centred at world
        position ``p``) to the surface, and the outward normal at the surface point closest to
        ``p``: the centre's distance less the radius (exact against a convex solid)."""
        signed, normal = self.surface.distance_and_normal(p)
        if self.tool_radius:
            signed = signed - self.tool_radius
        return signed, normal

    def contact(self, p, v) -> ContactState:
        """Contact state of the tool tip centred at world position ``p`` [m], velocity ``v``
        [m/s]: depth and rate along the outward normal at the surface point closest to ``p``,
        the force along that normal."""
        signed, normal = self.tip_distance_and_normal(p)
        depth = -signed if signed < 0.0 else 0.0
        rate = self.surface.penetration_rate(v, p)
        f = self.model.force(depth, rate)
        return ContactState(
            depth=depth,
            depth_rate=rate,
            force=f,
            force_on_robot=f * normal,
            in_contact=depth > 0.0,
            normal=normal,
        )

    @classmethod
    def from_config(cls, cfg: dict) -> Environment:
        """From a validated ``environment`` section (its ``surface.type`` and ``model.type``
        resolved by :data:`vicontrol.environment.SURFACES` and
        :data:`~vicontrol.environment.CONTACT_MODELS`)."""
        from vicontrol.environment import CONTACT_MODELS, surface_from_config
        from vicontrol.exceptions import ConfigError

        try:
            surface = surface_from_config(cfg["surface"])
        except ParameterError as exc:
            raise ConfigError(exc.detail, f"surface.{exc.name}") from None
        try:
            model = CONTACT_MODELS[cfg["model"]["type"]].from_config(cfg["model"])
        except ParameterError as exc:
            raise ConfigError(exc.detail, f"model.{exc.name}") from None
        return cls(surface, model, cfg.get("tool_radius", 0.0),
                   cfg.get("follow_normal", True))

    def force_direction(self, task_rows, near=None) -> np.ndarray:
        """The unit task-space direction into the environment: ``-n`` on the translational
        task axes among ``task_rows`` (rows of the 6-row frame Jacobian: 0-2 are x, y, z),
        0 on the rotation axes (rows 3-5), normalised
        (:func:`~vicontrol.robot.task_frame.task_force_direction`).

        ``n`` is the normal of the surface's reference tangent plane (``surface.normal``; the
        plane's own normal), or with ``near`` [m, world] the normal at the surface point closest
        to it. The simulator follows the local normal at the contact point every step on a
        curved surface (``environment.follow_normal``); this is the direction it starts from.

        Raises:
            ParameterError: The normal has no component along the task's translational axes
                (named ``surface.normal``; the message lists the task's axes).
        """
        normal = self.surface.tangent_plane(near).normal if near is not None else (
            self.surface.normal)
        direction = task_force_direction(normal, task_rows)
        if direction is None:
            axes = [TASK_AXES[int(r)] for r in np.asarray(task_rows) if r < 3]
            allowed = (f"a normal with a component along the task's translational axes "
                       f"({', '.join(axes)})" if axes else
                       "a task with a translational axis (x, y or z) to press along: the "
                       f"task axes are {', '.join(TASK_AXES[int(r)] for r in task_rows)}")
            raise ParameterError("surface.normal", normal.tolist(), allowed)
        return direction

    def surface_offset(self, task_rows, near=None) -> float:
        """The surface's position along :meth:`force_direction` [m] (of the same tangent
        plane), as the tool tip's centre meets it: moved out along the normal by the tip's
        radius; ``d . P`` with ``P`` that point in task coordinates (0 on rotation rows, where
        ``d`` is 0)."""
        plane = self.surface.tangent_plane(near) if near is not None else self.surface
        point = plane.point
        if self.tool_radius:
            point = point + self.tool_radius * plane.normal
        return float(self.force_direction(task_rows, near) @ task_point(point, task_rows))

    def __repr__(self) -> str:
        tip = f", tool_radius={self.tool_radius!r}" if self.tool_radius else ""
        return f"Environment({self.surface!r}, {self.model!r}{tip})"
