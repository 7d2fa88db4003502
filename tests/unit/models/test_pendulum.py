"""simreg_drake.models.pendulum: the paper's pendulum walk (and the baseline on it) as Diagrams, and run_walk."""

import dataclasses

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from simreg_drake.baseline.controller import ZMP_PREVIEW_LOGGED_PORTS
from simreg_drake.blocks.commanded_gait import CommandedGaitTransition
from simreg_drake.blocks.gait_transition import GaitTransition
from simreg_drake.blocks.walk_command import GoalCommand
from simreg_drake.config import WalkAnywhereConfig, WalkConfig
from simreg_drake.core.command import WalkCommand
from simreg_drake.core.gait import GaitState
from simreg_drake.core.push import Push
from simreg_drake.errors import ConfigError
from simreg_drake.models.controller import LOGGED_PORTS, commanded_config, initialize_feet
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



# ----------------------------------------------------------------------------
# walk-anywhere

ENABLED = WalkConfig(walk_anywhere=WalkAnywhereConfig(enabled=True)).validate()
COMMANDED_SYSTEMS = SIMREG_SYSTEMS | {"walk_command", "foot_yaw_hold", "foot_yaw_filter"}


def _input_ports(walking):
    d = walking.diagram
    return [(d.get_input_port(i).get_name(), d.get_input_port(i).size()) for i in range(d.num_input_ports())]


def test_enabled_without_a_command_exports_the_walk_command_port():
    """walk_anywhere.enabled and no walk_command: an input port walk_command (8); a CommandedGaitTransition."""
    walking = build_walking_diagram(ENABLED)
    assert _input_ports(walking) == [("walk_command", 8)]
    assert walking.diagram.HasInputPort("walk_command")
    assert isinstance(walking.system("gait_transition"), CommandedGaitTransition)
    assert _names(walking) == COMMANDED_SYSTEMS | {"log", "log_ports"}
    assert "walk_command_source" not in _names(walking)
    assert {"foot_yaws", "walk_command"} <= set(walking.loggers)
    assert walking.config is ENABLED


def test_a_walk_command_gets_a_source_and_no_input_port():
    """walk_command=WalkCommand.goal(0.3, 0, 0): no input port, a system walk_command_source; walk-anywhere on."""
    walking = build_walking_diagram(CFG, walk_command=WalkCommand.goal(0.3, 0.0, 0.0))
    assert _input_ports(walking) == []
    assert not walking.diagram.HasInputPort("walk_command")
    assert _names(walking) == COMMANDED_SYSTEMS | {"walk_command_source", "log", "log_ports"}
    source = walking.system("walk_command_source")
    assert isinstance(source, GoalCommand)
    ctx = walking.diagram.CreateDefaultContext()
    assert WalkCommand(*source.walk_command_output.Eval(source.GetMyContextFromRoot(ctx)).tolist()) == \
        WalkCommand.goal(0.3, 0.0, 0.0)
    assert isinstance(walking.system("gait_transition"), CommandedGaitTransition)
    assert walking.config.walk_anywhere.enabled and not CFG.walk_anywhere.enabled


def test_the_papers_default_diagram_has_neither():
    """The paper's default: no walk_command port, no source, no walk_command system; the paper's GaitTransition."""
    walking = build_walking_diagram(CFG)
    assert _input_ports(walking) == []
    assert not ({"walk_command", "walk_command_source", "foot_yaw_hold", "foot_yaw_filter"} & _names(walking))
    gait = walking.system("gait_transition")
    assert isinstance(gait, GaitTransition) and not isinstance(gait, CommandedGaitTransition)
    assert set(walking.loggers) == {n for n, _, _ in LOGGED_PORTS}


def test_commanded_config_turns_walk_anywhere_on_only_with_a_command():
    """commanded_config(cfg, None) is cfg; with a command a copy with enabled (cfg untouched); enabled stays itself."""
    assert commanded_config(CFG, None) is CFG
    assert commanded_config(ENABLED, None) is ENABLED
    assert commanded_config(ENABLED, WalkCommand.goal(0.3, 0.0)) is ENABLED
    on = commanded_config(CFG, WalkCommand.goal(0.3, 0.0))
    assert on.walk_anywhere.enabled and not CFG.walk_anywhere.enabled
    assert on.walk_anywhere == WalkAnywhereConfig(enabled=True)
    assert dataclasses.replace(on, walk_anywhere=CFG.walk_anywhere) == CFG  # nothing else changed


def _walk_on_port(command, t_end=1.5):
    walking = build_walking_diagram(ENABLED, with_loggers=False)
    ctx = walking.diagram.CreateDefaultContext()
    walking.diagram.GetInputPort("walk_command").FixValue(ctx, np.array(list(command), float))
    initialize_feet(walking, ctx)
    Simulator(walking.diagram, ctx).AdvanceTo(t_end)
    gait = walking.system("gait_transition")
    return GaitState(*gait.gait_state_output.Eval(gait.GetMyContextFromRoot(ctx)).tolist())


def test_the_exported_port_drives_a_short_walk():
    """The exported walk_command fixed to a goal 0.3 m ahead: steps are taken forward in 1.5 s; stand: none."""
    g = _walk_on_port(WalkCommand.goal(0.3, 0.0, 0.0))
    assert g.steps_done >= 2 and g.commanded == 1.0
    assert min(g.left_x, g.right_x) > 0.05 and max(g.left_x, g.right_x) <= 0.3 + 0.01
    assert abs(g.left_y - CFG.foot_y_m) < 0.01 and abs(g.right_y + CFG.foot_y_m) < 0.01
    still = _walk_on_port(WalkCommand.stand(), 0.3)
    assert still.steps_done == 0 and (still.left_x, still.right_x) == (0.0, 0.0)
