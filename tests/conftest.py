"""Shared fixtures: the default configuration and the expensive runs several test files read.

Runs are session-scoped and must be treated as read-only by the tests.
"""

import pytest

from simreg_drake.config import WalkConfig

DEFAULT_WALK_S = 5.0
NOMINAL_S = 8.0


@pytest.fixture(scope="session")
def default_config():
    """Section IV's configuration (WalkConfig's defaults), validated."""
    return WalkConfig().validate()


@pytest.fixture(scope="session")
def default_walk(default_config):
    """The paper's pendulum walk, 5 s (run once per session)."""
    from simreg_drake.models.pendulum import run_walk
    return run_walk(default_config, DEFAULT_WALK_S)


@pytest.fixture(scope="session")
def nominal_pendulum(default_config):
    """The undisturbed simreg pendulum walk of 8 s: the sweeps' nominal run (cached by experiments.trials)."""
    from simreg_drake.experiments.trials import nominal_result
    return nominal_result("pendulum", default_config, NOMINAL_S)


@pytest.fixture(scope="session")
def mighty_config():
    """The mighty replay's preset (mighty's own soles, stride 0.1 m, COM 0.26 m)."""
    from simreg_drake.models.mighty_replay import mighty_walk_config
    return mighty_walk_config()


@pytest.fixture(scope="session")
def mighty_ik(mighty_config):
    """An IkObserver of the mighty preset (its constructor solves the standing pose once)."""
    from simreg_drake.models.mighty_replay import ik_observer_for
    return ik_observer_for(mighty_config)
