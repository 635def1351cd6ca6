"""Task-space control: task laws (FBAVIC, FBIC, impedance) composed with a null-space posture
and torque limits by one :class:`TaskSpaceController`.

``CONTROLLERS`` is the one place a ``controller.type`` is resolved; :data:`SCHEMA` is the
``controller`` section of a scenario, assembled from each law's own keys and the task-space
controller's (limits, posture, singularity).
"""

from vicontrol.config.engine import OneOf, Section
from vicontrol.controllers.fbavic import FBAVIC, FBIC, paper_fls
from vicontrol.controllers.impedance import ImpedanceController
from vicontrol.controllers.law import TaskGains, TaskLaw, TaskWrench
from vicontrol.controllers.limits import UNLIMITED, EffortLimit, RateLimit, TorqueLimit
from vicontrol.controllers.posture import DEFAULT_POSTURE, NullSpacePosture
from vicontrol.controllers.task_space import (
    COMMON_FIELDS,
    DEFAULT_SINGULARITY,
    ControlOutput,
    Singularity,
    TaskSpaceController,
)

CONTROLLERS = {"fbavic": FBAVIC, "fbic": FBIC, "impedance": ImpedanceController}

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
    "UNLIMITED",
    "paper_fls",
]
