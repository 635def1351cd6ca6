"""One error tree for vicontrol.

Every error raised on bad user input derives from :class:`VicontrolError`. Messages say what was
wrong, the value that was found and what is allowed, so that a user can fix the input without
reading the code. The command line turns any :class:`VicontrolError` into a one-line message and
exit code 2.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class VicontrolError(Exception):
    """Base class of every error vicontrol raises on purpose.

    Attributes:
        key_path: Dotted path of the key the error is about, relative to the section that
            built the object (``"task_frame"``; a scenario reports it at ``robot.task_frame``),
            or ``""``.
    """

    key_path: str = ""


class ConfigError(VicontrolError, ValueError):
    """A scenario or parameter value is invalid.

    Attributes:
        key_path: Dotted path of the offending key (``"generator.alpha"``), or ``""``.
        source: The file the value came from, or ``None`` when built in code.
    """

    def __init__(self, message: str, key_path: str = "", source: str | None = None):
        self.key_path = key_path
        self.source = source
        self.detail = message
        where = ""
        if source:
            where += f"{source}: "
        if key_path:
            where += f"{key_path}: "
        super().__init__(where + message)


class ParameterError(ConfigError):
    """A numerical parameter is out of its allowed range (raised by constructors)."""

    def __init__(self, name: str, value: object, allowed: str, *, key_path: str = ""):
        self.name = name
        self.value = value
        self.allowed = allowed
        super().__init__(f"{name} = {value!r} is invalid: expected {allowed}", key_path=key_path)


class StabilityError(ParameterError):
    """A gain violates a stability bound (for example the Routh bound of Eq. 27)."""


class InverseKinematicsError(ConfigError):
    """Inverse kinematics found no joint positions ``q`` that put the task point at a target.

    The key path is ``q`` (the joint positions that could not be found), so a scenario reports
    it at ``initial.q``.

    Attributes:
        target: The task target asked for [m].
        residual: Distance from the target at the last iterate [m].
        robot: Where the robot model came from (its ``source``).
    """

    def __init__(self, target: Iterable[float], residual: float, robot: str, iterations: int):
        self.target = [float(x) for x in target]
        self.residual = float(residual)
        self.robot = robot
        super().__init__(
            f"inverse kinematics did not reach X = {self.target} on {robot} (residual "
            f"{self.residual:.3g} m after {iterations} iterations): the point may be out of "
            "reach; move the target into the arm's workspace or start from joint positions "
            "near a solution", key_path="q")


class RobotLoadError(VicontrolError):
    """A robot description could not be loaded (missing file, malformed URDF, unknown name)."""

    def __init__(self, message: str, *, key_path: str = ""):
        self.key_path = key_path
        super().__init__(message)


class RobotSourceNotFound(RobotLoadError):
    """The robot named is not there: no such URDF file, not a file, or an unknown
    example-robot-data name (the value is wrong, not the description it names)."""


class FrameNotFound(VicontrolError, KeyError):
    """A frame name is not in the model.

    Attributes:
        name: The name asked for.
        frames: The frame names the model has.
    """

    def __init__(self, name: str, frames: Iterable[str], what: str = "frame",
                 where: str = "in the model", listing: str = "the model has", *,
                 key_path: str = ""):
        self.key_path = key_path
        self.name = name
        self.frames = list(frames)
        hint = suggest(name, self.frames)
        super().__init__(f"{what} {name!r} is not {where}{hint}; {listing}: "
                         f"{', '.join(self.frames)}")

    def __str__(self) -> str:  # KeyError would add quotes around the message
        return str(self.args[0])


class InvalidInertia(ParameterError):
    """A perturbed inertial would not be physically valid."""


class SimulationStopped(VicontrolError):
    """Raised inside the loop to stop a run; the simulator records the reason."""

    def __init__(self, reason: str, message: str):
        self.reason = reason
        super().__init__(message)


def suggest(name: str, choices: Iterable[str]) -> str:
    """Return ``" (did you mean 'x'?)"`` for the closest choice, or ``""``."""
    close = difflib.get_close_matches(str(name), list(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""
