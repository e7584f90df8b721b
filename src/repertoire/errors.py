"""Errors raised on bad input; each message names the problem and how to fix it.

The CLI prints ``str(error)`` as one line on stderr and exits with code 2, so messages are a
single sentence in the user's terms (a file, a name, a flag), never a traceback.
"""


class RepertoireError(Exception):
    """Base class of every error caused by the user's input rather than by a bug.

    ``param`` names the API parameter at fault (``"steps"``, ``"seed"``), when there is one,
    so a front end can say which of its own inputs that is (the CLI prefixes the flag).
    """

    def __init__(self, message: str = "", *, param: str | None = None) -> None:
        super().__init__(_one_line(message))
        self.param = param


def _one_line(message: str) -> str:
    """``message`` with line breaks written as ``\\n`` (a file name may hold one), so it
    stays the one line the CLI promises."""
    if not isinstance(message, str):
        message = str(message)
    return message.replace("\r", "\\r").replace("\n", "\\n")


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


def __getattr__(name: str) -> type:
    """``NotFittedError``, built on first use.

    It subclasses scikit-learn's ``NotFittedError`` as well as ``RepertoireError``, so code
    written for scikit-learn catches it and the CLI prints it as one line. Importing
    scikit-learn takes seconds, so the class is made only when someone asks for it (every
    learner that raises it imports scikit-learn anyway); this module stays instant to import.
    """
    if name == "NotFittedError":
        from sklearn.exceptions import NotFittedError as SklearnNotFittedError

        class NotFittedError(RepertoireError, SklearnNotFittedError):
            """A learner was used before ``fit`` (or ``load``); the message says which to call."""

        NotFittedError.__module__, NotFittedError.__qualname__ = __name__, name
        globals()[name] = NotFittedError
        return NotFittedError
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
