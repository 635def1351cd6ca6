"""Task-space control: task laws (FBAVIC, FBIC, impedance) composed with a null-space posture
and torque limits by one :class:`TaskSpaceController`.

``CONTROLLERS`` is the one place a ``controller.type`` is resolved; :data:`SCHEMA` is the
``controller`` section of a scenario, assembled from each law's own keys and the task-space
controller's (limits, posture, singularity).
"""

from vicontrol.config.engine import Float, OneOf, Section, Vector
from vicontrol.controllers.fbavic import FBAVIC, FBIC, paper_fls
from vicontrol.controllers.impedance import ImpedanceController
from vicontrol.controllers.law import TaskGains, TaskLaw, TaskWrench
from vicontrol.controllers.limits import UNLIMITED, EffortLimit, RateLimit, TorqueLimit
from vicontrol.controllers.posture import DEFAULT_POSTURE, NullSpacePosture
from vicontrol.controllers.task_space import (
    DEFAULT_SINGULARITY,
    ControlOutput,
    Singularity,
    TaskSpaceController,
)

CONTROLLERS = {"fbavic": FBAVIC, "fbic": FBIC, "impedance": ImpedanceController}

_POS = {"min": 0.0, "min_inclusive": False}
_NONNEG = {"min": 0.0}
_P = DEFAULT_POSTURE
_S = DEFAULT_SINGULARITY

class _EffortLimitField(Vector):
    """Torque limits per joint, or ``unlimited`` (an actuator without limit, for comparison)."""

    def _type_name(self) -> str:
        return "'unlimited', " + super()._type_name()

    def _validate(self, value, path, source):
        if value == UNLIMITED:
            return value
        return super()._validate(value, path, source)


#: The task-space controller's own keys, common to every law.
COMMON_FIELDS = {
    "effort_limit": _EffortLimitField(
        "torque limit per joint; null: the URDF's; 'unlimited': no limit at all (only to show "
        "what a limit changes: such a run is labelled as having an unlimited actuator)",
        unit="N m", scalar_ok=True, default=None, **_POS),
    "rate_limit": Vector("torque-rate limit per joint; null: none", unit="N m/s",
                         scalar_ok=True, default=None, **_POS),
    "null_space": Section({
        "stiffness": Float("joint stiffness towards the posture", unit="N m/rad",
                           default=_P.stiffness, **_NONNEG),
        "damping": Float("joint damping", unit="N m s/rad", default=_P.damping, **_NONNEG),
        "posture": Vector("posture q_0; null: the model's reference posture", unit="rad",
                          default=_P.posture),
        "limit_margin": Float("joint-limit avoidance band, a fraction of each joint's range "
                              "(0: off)", unit="-", default=_P.limit_margin, min=0.0, max=0.5,
                              max_inclusive=False),
        "limit_stiffness": Float("stiffness of the push away from a joint limit inside the "
                                 "band", unit="N m/rad", default=_P.limit_stiffness, **_NONNEG),
    }, "null-space posture task and joint-limit avoidance (redundant arms only)", default={}),
    "singularity": Section({
        "threshold": Float("damp the task-space inverse when the smallest eigenvalue of "
                           "J M^-1 J^T is below this", unit="1/kg", default=_S.threshold,
                           **_NONNEG),
        "max_damping": Float("damping d added to J M^-1 J^T at an exact singularity, "
                             "d = max_damping (1 - s/threshold)^2 below the threshold "
                             "(recorded as ctrl_damping)", unit="1/kg",
                             default=_S.max_damping, **_NONNEG),
    }, "damped least squares near singularities", default={}),
}

#: The ``controller`` section of a scenario: one variant per registered law, each with the law's
#: own keys (``SCHEMA_FIELDS`` beside its class) and the common keys above.
SCHEMA = OneOf({name: Section({**law.SCHEMA_FIELDS, **COMMON_FIELDS}, law.SCHEMA_DOC)
                for name, law in CONTROLLERS.items()},
               "task-space controller", default_variant="fbavic", default={})

__all__ = [
    "CONTROLLERS",
    "DEFAULT_POSTURE",
    "DEFAULT_SINGULARITY",
    "FBAVIC",
    "FBIC",
    "SCHEMA",
    "ControlOutput",
    "EffortLimit",
    "ImpedanceController",
    "NullSpacePosture",
    "RateLimit",
    "Singularity",
    "TaskGains",
    "TaskLaw",
    "TaskSpaceController",
    "TaskWrench",
    "TorqueLimit",
    "paper_fls",
]
