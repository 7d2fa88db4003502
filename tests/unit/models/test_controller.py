"""simreg_drake.models.controller: the Fig. 8 controller added to a Diagram and wired to a plant's ports."""

import dataclasses

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, PassThrough, ZeroOrderHold

from simreg_drake.blocks.commanded_gait import CommandedGaitTransition
from simreg_drake.blocks.low_pass_filter import FootTargetFilter
from simreg_drake.blocks.walk_command import CommandSchedule, GoalCommand
from simreg_drake.config import WalkAnywhereConfig, WalkConfig
from simreg_drake.core.command import TimedCommand, WalkCommand
from simreg_drake.errors import ConfigError
from simreg_drake.extensions.bounded_swing import BoundedFootTrajectory
from simreg_drake.models.controller import (
    COMMANDED_LOGGED_PORTS,
    LOGGED_PORTS,
    add_walking_controller,
    command_source,
    commanded_config,
    connect_walk_command,
    controller_outputs,
    initialize_feet,
    logged_ports,
)
from simreg_drake.models.mighty_dynamic import mighty_dynamic_walk_config
from simreg_drake.sim.diagram import WalkingDiagram
from tests.helpers.systems import update_once

CFG = WalkConfig().validate()
BLOCKS = {"simulated_regulator", "zmp_saturator", "gait_transition", "foot_planner", "foot_target_hold",
          "foot_filter", "swing_foot", "ip_observer"}


def _controller(config=CFG, offset=None):
    builder = DiagramBuilder()
    com = builder.AddNamedSystem("com", ConstantVectorSource([0.0, 0.0, 0.0, 0.0]))
    off = builder.AddSystem(ConstantVectorSource(offset)).get_output_port() if offset is not None else None
    systems = add_walking_controller(builder, config, com.get_output_port(), None, observer_zmp_offset_port=off)
    return systems, builder.Build()


def test_systems_are_named_and_wired():
    """The eight blocks of Fig. 8 under their names; every input but foot_contact is connected (it builds)."""
    systems, diagram = _controller()
    assert set(systems) == BLOCKS
    for name in BLOCKS:
        assert diagram.GetSubsystemByName(name) is systems[name]
    assert isinstance(systems["foot_target_hold"], ZeroOrderHold)
    ctx = diagram.CreateDefaultContext()
    gait = systems["gait_transition"]
    assert not gait.foot_contact_input.HasValue(gait.GetMyContextFromRoot(ctx))


def test_blocks_get_the_configs_fields():
    """The blocks are built from the config: the regulator's gains, the sole, the filter's time constant."""
    systems, diagram = _controller(CFG.with_overrides(filter_tau_s=0.03, sole_toe_m=0.06))
    ctx = diagram.CreateDefaultContext()
    sat = systems["zmp_saturator"]
    sat_ctx = sat.GetMyContextFromRoot(ctx)
    assert sat.region([0.0, 0.045, 0.0, -0.045, 1.0, 1.0])[:, 0].max() == 0.06
    filt = systems["foot_filter"]
    assert isinstance(filt, FootTargetFilter) and filt.first.get_time_constant() == 0.03
    np.testing.assert_allclose(sat.desired_zmp_output.Eval(sat_ctx), CFG.initial_com_m)


def test_foot_filter_is_the_papers_unless_bounded():
    """The paper's 1/(tau s + 1)^2 filter by default; the bounded trajectory with foot speed bounds."""
    assert isinstance(_controller()[0]["foot_filter"], FootTargetFilter)
    assert isinstance(_controller(mighty_dynamic_walk_config())[0]["foot_filter"], BoundedFootTrajectory)


def test_observer_offset_goes_through_an_adder():
    """An observer ZMP offset adds an Adder 'observer_zmp' between the saturator and the IP observer."""
    systems, diagram = _controller(offset=[0.002, 0.0])
    assert set(systems) == BLOCKS | {"observer_zmp"}
    ctx = diagram.CreateDefaultContext()
    adder = systems["observer_zmp"]
    sat = systems["zmp_saturator"]
    np.testing.assert_allclose(adder.get_output_port().Eval(adder.GetMyContextFromRoot(ctx)),
                               sat.desired_zmp_output.Eval(sat.GetMyContextFromRoot(ctx)) + [0.002, 0.0])


def test_controller_outputs_by_role():
    """controller_outputs names the ports the IK and feed-forward read."""
    systems, _ = _controller()
    roles = controller_outputs(systems)
    assert roles["desired_com"].get_name() == "desired_com" and roles["desired_com"].size() == 3
    assert roles["foot_positions"].get_system() is systems["swing_foot"]
    assert roles["support"].get_system() is roles["gait_state"].get_system() is systems["gait_transition"]
    assert roles["desired_zmp"].get_system() is systems["zmp_saturator"]


def test_logged_ports_exist():
    """Each LOGGED_PORTS entry names an output of a controller block (or the plant's com_state)."""
    systems, _ = _controller()
    for name, system, port in LOGGED_PORTS:
        if system == "plant":
            assert port == "com_state"
            continue
        s = systems[system]
        assert (s.get_output_port() if port is None else s.GetOutputPort(port)).size() > 0, name


def test_initialize_feet_puts_hold_and_filter_on_the_initial_feet():
    """initialize_feet sets the foot-target hold and the filter at rest on the initial stance."""
    systems, diagram = _controller()
    walking = WalkingDiagram(diagram=diagram, config=CFG, loggers={})
    ctx = diagram.CreateDefaultContext()
    initialize_feet(walking, ctx)
    feet = [0.0, CFG.foot_y_m, 0.0, -CFG.foot_y_m]
    hold, filt = systems["foot_target_hold"], systems["foot_filter"]
    np.testing.assert_allclose(hold.get_output_port().Eval(hold.GetMyContextFromRoot(ctx)), feet)
    np.testing.assert_allclose(filt.filtered_foot_positions_output.Eval(filt.GetMyContextFromRoot(ctx)), feet)



# ----------------------------------------------------------------------------
# walk-anywhere

ENABLED = WalkConfig(walk_anywhere=WalkAnywhereConfig(enabled=True)).validate()
COMMANDED_BLOCKS = BLOCKS | {"walk_command", "foot_yaw_hold", "foot_yaw_filter"}


def test_commanded_controller_systems_and_wiring():
    """Enabled: a CommandedGaitTransition, a walk_command PassThrough (8), the yaws' hold and filter (2), wired."""
    systems, diagram = _controller(ENABLED)
    assert set(systems) == COMMANDED_BLOCKS
    gait, reg, swing = systems["gait_transition"], systems["simulated_regulator"], systems["swing_foot"]
    assert isinstance(gait, CommandedGaitTransition)
    assert isinstance(systems["walk_command"], PassThrough) and systems["walk_command"].get_input_port().size() == 8
    assert isinstance(systems["foot_yaw_hold"], ZeroOrderHold) and systems["foot_yaw_hold"].get_input_port().size() == 2
    assert isinstance(systems["foot_yaw_filter"], FootTargetFilter)
    ctx = diagram.CreateDefaultContext()
    assert reg.heading_input.HasValue(reg.GetMyContextFromRoot(ctx))
    assert gait.filtered_foot_yaws_input.HasValue(gait.GetMyContextFromRoot(ctx))
    assert swing.filtered_foot_yaws_input.HasValue(swing.GetMyContextFromRoot(ctx))
    assert gait.walk_command_input.HasValue(gait.GetMyContextFromRoot(ctx))  # through the PassThrough
    # The paper's controller leaves the regulator's heading unconnected.
    paper, paper_diagram = _controller()
    reg0 = paper["simulated_regulator"]
    assert not reg0.heading_input.HasValue(reg0.GetMyContextFromRoot(paper_diagram.CreateDefaultContext()))


def test_commanded_yaw_filter_is_bounded_with_the_feet():
    """With foot_max_speed_mps the soles' yaws get a BoundedFootTrajectory: walk_anywhere's yaw acceleration, or
    (0) the foot's over the sole's half length."""
    import dataclasses
    base = mighty_dynamic_walk_config()
    length = 0.5 * (base.sole_toe_m + base.sole_heel_m)
    for accel, expected in ((base.walk_anywhere.max_yaw_accel_radps2, 40.0), (0.0, base.foot_max_accel_mps2 / length)):
        cfg = dataclasses.replace(base, walk_anywhere=dataclasses.replace(
            base.walk_anywhere, enabled=True, max_yaw_accel_radps2=accel))
        systems, diagram = _controller(cfg)
        yaw = systems["foot_yaw_filter"]
        assert isinstance(yaw, BoundedFootTrajectory)
        ctx = yaw.GetMyContextFromRoot(diagram.CreateDefaultContext())
        yaw.foot_targets_input.FixValue(ctx, [1.0, 0.0])
        for _ in range(3):  # from rest the yaw rate grows by the acceleration bound each tick
            update_once(yaw, ctx)
        rate = ctx.get_discrete_state(1).CopyToVector()
        assert abs(rate[0] - 3 * cfg.control_period_s * expected) < 1e-9 and rate[1] == 0.0


def test_logged_ports_of_a_commanded_walk():
    """logged_ports: LOGGED_PORTS for the paper, plus COMMANDED_LOGGED_PORTS (each an existing output) when enabled."""
    assert logged_ports(CFG) == LOGGED_PORTS
    assert logged_ports(ENABLED) == LOGGED_PORTS + COMMANDED_LOGGED_PORTS
    systems, _ = _controller(ENABLED)
    for name, system, port in COMMANDED_LOGGED_PORTS:
        s = systems[system]
        out = s.get_output_port() if port is None else s.GetOutputPort(port)
        assert out.size() == {"foot_yaws": 2, "walk_command": 8}[name], name


def test_connect_walk_command_source_or_exported_port():
    """connect_walk_command: a source is added as walk_command_source; None exports walk_command; the paper: nothing."""
    builder = DiagramBuilder()
    com = builder.AddNamedSystem("com", ConstantVectorSource([0.0, 0.0, 0.0, 0.0]))
    systems = add_walking_controller(builder, ENABLED, com.get_output_port(), None)
    source = GoalCommand(0.3, 0.0)
    assert connect_walk_command(builder, systems, source) is source
    assert systems["walk_command_source"] is source
    diagram = builder.Build()
    assert diagram.num_input_ports() == 0
    gait = systems["gait_transition"]
    ctx = diagram.CreateDefaultContext()
    assert WalkCommand(*gait.walk_command_input.Eval(gait.GetMyContextFromRoot(ctx)).tolist()) == \
        WalkCommand.goal(0.3, 0.0)

    builder = DiagramBuilder()
    com = builder.AddNamedSystem("com", ConstantVectorSource([0.0, 0.0, 0.0, 0.0]))
    systems = add_walking_controller(builder, ENABLED, com.get_output_port(), None)
    assert connect_walk_command(builder, systems, None) is None
    diagram = builder.Build()
    assert diagram.num_input_ports() == 1 and diagram.get_input_port(0).get_name() == "walk_command"
    assert diagram.get_input_port(0).size() == 8

    builder = DiagramBuilder()
    com = builder.AddNamedSystem("com", ConstantVectorSource([0.0, 0.0, 0.0, 0.0]))
    systems = add_walking_controller(builder, CFG, com.get_output_port(), None)
    assert connect_walk_command(builder, systems, GoalCommand(0.3, 0.0)) is None
    assert "walk_command_source" not in systems and builder.Build().num_input_ports() == 0


def test_command_source_for_each_kind_of_command():
    """command_source: None -> None; a goal -> GoalCommand; a velocity -> a CommandSchedule from 0; a schedule;
    a system with a walk_command_output -> itself."""
    assert command_source(None) is None
    goal = command_source(WalkCommand.goal(0.3, -0.1, 0.5))
    assert isinstance(goal, GoalCommand)
    assert goal.goal(goal.CreateDefaultContext()) == WalkCommand.goal(0.3, -0.1, 0.5)
    velocity = command_source(WalkCommand.velocity(0.2))
    assert isinstance(velocity, CommandSchedule)
    assert velocity.schedule(velocity.CreateDefaultContext()) == (TimedCommand(0.0, WalkCommand.velocity(0.2)),)
    schedule = (TimedCommand(0.0, WalkCommand.velocity(0.1)), TimedCommand(1.0, WalkCommand.stand()))
    timed = command_source(list(schedule))
    assert isinstance(timed, CommandSchedule) and timed.schedule(timed.CreateDefaultContext()) == schedule
    panel_like = GoalCommand(0.0, 0.0)
    assert command_source(panel_like) is panel_like


def test_commanded_config_is_the_config_without_a_command():
    """commanded_config(cfg, None) is cfg; a command turns walk_anywhere on in a copy."""
    assert commanded_config(CFG, None) is CFG
    on = commanded_config(CFG, WalkCommand.velocity(0.1))
    assert on is not CFG and on.walk_anywhere.enabled and not CFG.walk_anywhere.enabled
    assert commanded_config(on, WalkCommand.goal(1.0, 0.0)) is on


def test_a_commanded_walk_lands_on_contact_not_by_descent():
    """A command turns the straight walk's landing by descent off (the full body's preset lands by descent)."""
    from simreg_drake.models.mighty_dynamic import mighty_dynamic_walk_config
    straight = mighty_dynamic_walk_config()
    assert straight.touchdown_clearance_m > 0.0
    on = commanded_config(straight, WalkCommand.goal(0.5, 0.0))
    assert on.walk_anywhere.enabled and on.touchdown_clearance_m == 0.0 and on.validate() == on
    assert straight.touchdown_clearance_m > 0.0  # the straight walk's config untouched


def test_toe_off_is_wired_between_the_swing_and_the_ik():
    """With toe_off_max_deg the ToeOff block gives the IK's feet and sole pitches and the saturator's toe-edge flags;
    walk-anywhere refuses it (the toe-off lifts the rear heel of a walk along +x)."""
    systems, diagram = _controller(CFG.with_overrides(toe_off_max_deg=20.0))
    roles = controller_outputs(systems)
    toe = systems["toe_off"]
    assert roles["foot_positions"].get_system() is toe and roles["sole_pitch"].get_system() is toe
    assert controller_outputs(_controller()[0])["sole_pitch"] is None
    sat = systems["zmp_saturator"]
    # The saturator's toe_off input is wired (a diagram with it unconnected would leave it optional).
    ctx = diagram.CreateDefaultContext()
    assert sat.toe_off_input.HasValue(sat.GetMyContextFromRoot(ctx))
    with pytest.raises(ConfigError, match="^toe_off_max_deg"):
        _controller(dataclasses.replace(ENABLED, toe_off_max_deg=20.0))
