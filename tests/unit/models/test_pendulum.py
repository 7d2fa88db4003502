"""simreg_drake.models.pendulum: the paper's pendulum walk (and the baseline on it) as Diagrams, and run_walk."""

import pytest

from simreg_drake.baseline.controller import ZMP_PREVIEW_LOGGED_PORTS
from simreg_drake.config import WalkConfig
from simreg_drake.core.push import Push
from simreg_drake.errors import ConfigError
from simreg_drake.models.controller import LOGGED_PORTS
from simreg_drake.models.pendulum import (CONTROLLERS, build_walking_diagram, build_zmp_preview_diagram,
                                          nominal_schedule, run_walk)
from simreg_drake.plants.pendulum import InvertedPendulumPlant
from simreg_drake.plants.push import PushForce

CFG = WalkConfig().validate()
SIMREG_SYSTEMS = {"plant", "simulated_regulator", "zmp_saturator", "gait_transition", "foot_planner",
                  "foot_target_hold", "foot_filter", "swing_foot", "ip_observer", "push_force"}


def _names(walking):
    return {s.get_name() for s in walking.diagram.GetSystems()}


def test_walking_diagram_systems_and_loggers():
    """build_walking_diagram: the plant, push_force and the controller blocks by name, a logged port per LOGGED_PORTS."""
    walking = build_walking_diagram(CFG)
    assert _names(walking) == SIMREG_SYSTEMS | {"log", "log_ports"}
    assert set(walking.loggers) == {n for n, _, _ in LOGGED_PORTS}
    assert isinstance(walking.system("plant"), InvertedPendulumPlant)
    assert isinstance(walking.system("push_force"), PushForce)
    assert walking.config is CFG and walking.diagram.get_name() == "simreg_walk_pendulum"
    assert _names(build_walking_diagram(CFG, with_loggers=False)) == SIMREG_SYSTEMS


def test_log_period_and_plant_config():
    """log_period_s sets the loggers' period; plant_config gives the plant its own mass."""
    walking = build_walking_diagram(CFG, log_period_s=0.01, plant_config=CFG.with_overrides(mass_kg=4.0))
    assert walking.system("plant").mass_kg == 4.0 and walking.config.mass_kg == CFG.mass_kg
    from simreg_drake.sim.run import simulate_walking
    r = simulate_walking(walking, 0.1)[0]
    assert len(r.t) == 11


def test_invalid_config_is_refused_before_building():
    """build_walking_diagram validates its config."""
    with pytest.raises(ConfigError, match="^stride_m"):
        build_walking_diagram(WalkConfig(stride_m=-1.0))


def test_zmp_preview_diagram_systems_and_loggers():
    """build_zmp_preview_diagram: the baseline's blocks with the simulated regulator's log names."""
    schedule = nominal_schedule(CFG, 1.0)
    assert len(schedule.steps) == 2 and schedule.steps[0].touchdown_s == pytest.approx(0.496, abs=1e-9)
    walking = build_zmp_preview_diagram(CFG, schedule, 1.0)
    assert _names(walking) >= {"plant", "push_force", "scheduled_gait", "zmp_preview", "zmp_saturator",
                               "ip_observer"}
    assert set(walking.loggers) == {n for n, _, _ in ZMP_PREVIEW_LOGGED_PORTS}
    assert walking.diagram.get_name() == "zmp_preview_walk_pendulum"


def test_run_walk_controllers_and_pushes():
    """run_walk takes both controllers (the result says which) and pushes (listed); another controller is refused."""
    assert CONTROLLERS == ("simreg", "zmp-preview")
    r = run_walk(CFG, 0.3, pushes=(Push(0.1, 1.0, 0.0, 0.05),))
    assert r.controller == "simreg" and r.pushes == (Push(0.1, 1.0, 0.0, 0.05),)
    assert run_walk(CFG, 0.3, controller="zmp-preview").controller == "zmp-preview"
    with pytest.raises(ConfigError, match="^controller"):
        run_walk(CFG, 0.3, controller="lqr")
    with pytest.raises(ConfigError, match="^duration"):
        run_walk(CFG, 0.0)
