"""Errors raised on bad input; each message names the problem and how to fix it.

The CLI prints ``str(error)`` as one line on stderr and exits with code 2, so messages are a
single sentence in the user's terms (a file, a name, a flag), never a traceback.
"""


class RepertoireError(Exception):
    """Base class of every error caused by the user's input rather than by a bug."""


class MapError(RepertoireError):
    """A map file (YAML or image) is missing, unreadable or holds invalid values."""


class UnknownNameError(RepertoireError):
    """A world, teacher, primitive or other named thing does not exist."""


class PoseError(RepertoireError):
    """A start pose or goal is malformed, outside the map or inside an obstacle."""


class DemonstrationError(RepertoireError):
    """A demonstration file is unreadable, empty or lacks the columns a step needs."""


class PolicyError(RepertoireError):
    """A fusion policy file is malformed or names primitives that do not exist."""


class ParameterError(RepertoireError):
    """A parameter value is out of its valid range."""


class SceneError(RepertoireError):
    """A simulation scene (MJCF) failed to compile or lacks a part the robot needs."""


class RenderingError(RepertoireError):
    """Camera images were asked for but no OpenGL backend (EGL, OSMesa) is available."""


class ModelError(RepertoireError):
    """A behavior-recognition model file is not ours, is corrupt, or was never trained."""


class DiagramError(RepertoireError):
    """A behavior diagram XML file is malformed or lacks the parts a diagram needs."""
