"""Exceptions of simreg_drake."""
class SimregError(Exception):
    """Base class of every error simreg_drake raises on purpose."""
class ConfigError(SimregError, ValueError):
    """A configuration field or option is out of its accepted range."""
