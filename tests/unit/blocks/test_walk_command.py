"""simreg_drake.blocks.walk_command: the sources of the walk_command port (a schedule in time, a goal)."""

import math

import pytest
from pydrake.systems.analysis import Simulator

from simreg_drake.blocks.walk_command import CommandSchedule, GoalCommand
from simreg_drake.core.command import WalkCommand, parse_command
from simreg_drake.errors import ConfigError
from tests.helpers.systems import ports

SCHEDULE = [parse_command("0,0.2,0,0"), parse_command("3,0,0,30"), parse_command("6,0,0.05,0"),
            parse_command("9,0,0,0")]


def _eval(system, context, t):
    context.SetTime(t)
    return WalkCommand(*system.get_output_port().Eval(context).tolist())


def test_schedule_ports():
    """CommandSchedule has no input and one output, walk_command (8); no state."""
    s = CommandSchedule(SCHEDULE)
    assert ports(s) == ([], [("walk_command", 8)])
    assert s.walk_command_output is s.GetOutputPort("walk_command")
    ctx = s.CreateDefaultContext()
    assert ctx.num_total_states() == 0


def test_schedule_output_is_piecewise_constant_in_time():
    """The output is the command of the last entry whose time has come; stand before the first."""
    s = CommandSchedule([parse_command("0.5,0.2,0,0"), parse_command("3,0,0,30")])
    ctx = s.CreateDefaultContext()
    assert _eval(s, ctx, 0.0).is_stop
    assert _eval(s, ctx, 0.5) == WalkCommand.velocity(0.2)
    assert _eval(s, ctx, 2.9) == WalkCommand.velocity(0.2)
    assert _eval(s, ctx, 3.0).wz_radps == pytest.approx(math.radians(30))
    assert _eval(s, ctx, 1.0) == WalkCommand.velocity(0.2)  # a pure function of the time, not of the history


def test_schedule_is_a_parameter_of_the_context():
    """set_schedule changes one context's schedule; a fresh context has the constructor's."""
    s = CommandSchedule(SCHEDULE)
    ctx = s.CreateDefaultContext()
    s.set_schedule(ctx, [parse_command("0,0,0.1,0")])
    assert _eval(s, ctx, 5.0) == WalkCommand.velocity(0.0, 0.1)
    assert _eval(s, s.CreateDefaultContext(), 5.0).wz_radps == pytest.approx(math.radians(30))
    with pytest.raises(ConfigError, match="two commands"):
        s.set_schedule(ctx, [parse_command("1,0,0,0"), parse_command("1,0.1,0,0")])


def test_schedule_in_a_simulation_follows_the_clock():
    """Run in a Simulator, the output at t = 7 s is the leftward command."""
    s = CommandSchedule(SCHEDULE)
    sim = Simulator(s)
    sim.AdvanceTo(7.0)
    assert _eval(s, sim.get_mutable_context(), sim.get_context().get_time()) == WalkCommand.velocity(0.0, 0.05)


def test_goal_command_is_a_constant_goal():
    """GoalCommand outputs the goal vector; set_goal changes it per context; non-finite goals are refused."""
    g = GoalCommand(0.6, 0.4, math.pi / 2)
    assert ports(g) == ([], [("walk_command", 8)])
    ctx = g.CreateDefaultContext()
    assert _eval(g, ctx, 0.0) == WalkCommand.goal(0.6, 0.4, math.pi / 2)
    assert _eval(g, ctx, 100.0) == WalkCommand.goal(0.6, 0.4, math.pi / 2)
    g.set_goal(ctx, -0.5, 0.0)
    assert g.goal(ctx) == WalkCommand.goal(-0.5, 0.0, 0.0)
    assert _eval(g, g.CreateDefaultContext(), 0.0).goal_x_m == 0.6
    with pytest.raises(ConfigError, match=r"^goal\.goal_x_m"):
        GoalCommand(math.inf, 0.0)
    with pytest.raises(ConfigError, match=r"^goal"):
        g.set_goal(ctx, "north", 0.0)
