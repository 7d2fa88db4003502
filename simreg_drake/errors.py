"""The exceptions and warnings simreg_drake raises on purpose.

Every error derives from :class:`SimregError`; an error about a value names
the field (or command-line option) and its accepted range.
"""


class SimregError(Exception):
    """Base class of every error simreg_drake raises on purpose."""


class ConfigError(SimregError, ValueError):
    """A configuration field, option or argument is out of its accepted range."""


class ModelFilesNotFoundError(SimregError, FileNotFoundError):
    """The folder with ``mighty.urdf`` and ``package.xml`` cannot be found."""


class StandingPoseError(ConfigError):
    """No pose of mighty within its joint limits meets the requested standing posture."""


class IkUnreachableWarning(UserWarning):
    """The IK targets are farther than the tolerance from every pose mighty can take."""
