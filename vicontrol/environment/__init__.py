"""Compliant environments: a contact surface (plane, sphere, cylinder, box, convex mesh) and
force laws (linear, Duffing, Hunt-Crossley)."""

from vicontrol.config.engine import Bool, Float, OneOf, Section
from vicontrol.environment.base import ContactModel, ContactState, Environment
from vicontrol.environment.duffing import Duffing
from vicontrol.environment.hunt_crossley import HuntCrossley
from vicontrol.environment.linear import LinearSpringDamper
from vicontrol.environment.mesh import ConvexMesh
from vicontrol.environment.solids import Box, Cylinder, Sphere
from vicontrol.environment.surface import ContactSurface, Plane, Surface
from vicontrol.exceptions import ParameterError

#: Contact models by name (for scenario files).
CONTACT_MODELS = {
    "duffing": Duffing,
    "linear": LinearSpringDamper,
    "hunt_crossley": HuntCrossley,
}

#: Contact surfaces by name (``environment.surface.type``; ``plane`` when not given).
SURFACES = {
    "plane": Surface,
    "sphere": Sphere,
    "cylinder": Cylinder,
    "box": Box,
    "mesh": ConvexMesh,
}



def surface_from_config(config) -> ContactSurface:
    """The surface of a validated ``environment.surface`` section (also in a saved run's
    config), by its ``type`` (``plane`` when absent).

    Raises:
        ParameterError: An unknown ``type``, or a bad value (naming its key).
    """
    kind = config.get("type", "plane") if isinstance(config, dict) else "plane"
    if kind not in SURFACES:
        raise ParameterError("type", kind, ", ".join(map(repr, SURFACES)))
    return SURFACES[kind].from_config(config)


#: The ``environment`` section of a scenario (null: free space).
SCHEMA = Section({
    "surface": OneOf({name: surface.SCHEMA for name, surface in SURFACES.items()},
                     "contact surface; without a type, the plane {point, normal}",
                     default_variant="plane"),
    "model": OneOf({name: model.SCHEMA for name, model in CONTACT_MODELS.items()},
                   "contact model", default_variant="duffing", default={}),
    "tool_radius": Float("radius of the tool tip, a ball centred on the task frame's origin "
                         "(0: a point); the depth is the ball's, along the local normal",
                         unit="m", min=0.0, default=0.0),
    "follow_normal": Bool("on a curved surface the force direction of the generator and the "
                          "controller follows the local normal at the contact point every "
                          "step; false: the reference tangent plane's, fixed (a plane has one "
                          "normal)", default=True),
}, "the contact environment; null for free space", default=None)

__all__ = [
    "Box",
    "CONTACT_MODELS",
    "ContactModel",
    "ContactState",
    "ContactSurface",
    "ConvexMesh",
    "Cylinder",
    "Duffing",
    "Environment",
    "HuntCrossley",
    "LinearSpringDamper",
    "Plane",
    "SCHEMA",
    "SURFACES",
    "Sphere",
    "Surface",
    "surface_from_config",
]
