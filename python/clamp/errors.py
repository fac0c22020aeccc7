"""The exceptions clamp raises.

Every error the library reports is a :class:`ClampError`; its subclass says which part of the
library refused (the demonstrations, the skill, the robot, the obstacles, ...), and its message is
the library's, naming the file, field or value and why. Arguments the binding itself refuses
(an array of the wrong shape, an unknown option) raise :class:`InvalidInputError`, which is also
a :class:`ValueError`.
"""


class ClampError(Exception):
    """Anything clamp's library reports."""


class InvalidInputError(ClampError, ValueError):
    """An argument that cannot be used: a wrong shape, a value out of range, an unknown name."""


class FileError(ClampError, OSError):
    """A file that could not be read or written."""


class DemonstrationError(ClampError):
    """Demonstrations that cannot be read, aligned or resampled."""


class SkillError(ClampError):
    """A skill that cannot be learned, loaded or saved, or states that do not fit it."""


class RobotError(ClampError):
    """A robot description, or a kinematics query, that cannot be used."""


class SceneError(ClampError):
    """Obstacles: a scene file, a dataset or a field that cannot be used."""


class ProblemError(ClampError):
    """A problem whose settings or factors cannot be used (a start inside an obstacle, ...)."""


class SolverError(ClampError):
    """An optimiser that could not run."""


class TrajectoryError(ClampError):
    """A trajectory, or a trajectory file, that does not fit its robot or problem."""


class CheckError(ClampError):
    """The pre-execution check could not run."""


class EvaluationError(ClampError):
    """Leave-one-out evaluation could not run."""


class PlotError(ClampError):
    """A figure, an animation or a viewer page that could not be drawn or written."""


__all__ = [
    "ClampError",
    "InvalidInputError",
    "FileError",
    "DemonstrationError",
    "SkillError",
    "RobotError",
    "SceneError",
    "ProblemError",
    "SolverError",
    "TrajectoryError",
    "CheckError",
    "EvaluationError",
    "PlotError",
]
