"""The controller of the paper's Fig. 8: its blocks added to a Diagram and wired to a plant's ports."""

import math

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import PassThrough, ZeroOrderHold

from ..blocks.commanded_gait import CommandedGaitTransition
from ..blocks.foot_planner import FootPlanner
from ..blocks.gait_transition import GaitTransition
from ..blocks.ip_observer import IpObserver, connect_desired_zmp
from ..blocks.low_pass_filter import FootTargetFilter
from ..blocks.simulated_regulator import SimulatedRegulator
from ..blocks.swing_foot import SwingFootTrajectory
from ..blocks.zmp_saturator import ZmpSaturator
from ..config import WalkConfig
from ..core.command import WALK_COMMAND_SIZE
from ..errors import ConfigError
from ..extensions.bounded_swing import BoundedFootTrajectory
from ..extensions.toe_off import ToeOff

#: Ports logged every control tick by the model factories, as (log name, system name, output port
#: name; None for the system's only port).  The ``plant`` entry is the model's measured COM state.
LOGGED_PORTS = (
    ("reference_com", "gait_transition", "reference_com"),
    ("com_state", "plant", "com_state"),
    ("simulated_zmp", "simulated_regulator", "simulated_zmp"),
    ("desired_zmp", "zmp_saturator", "desired_zmp"),
    ("foot_targets", "foot_target_hold", None),
    ("foot_positions", "swing_foot", "foot_positions"),
    ("gait_state", "gait_transition", "gait_state"),
    ("support", "gait_transition", "support"),
    ("desired_com_state", "ip_observer", "desired_com_state"),
)
#: Logged besides :data:`LOGGED_PORTS` when a walk is commanded (walk-anywhere).
COMMANDED_LOGGED_PORTS = (
    ("foot_yaws", "swing_foot", "foot_yaws"),
    ("walk_command", "walk_command", None),
)


def logged_ports(config: WalkConfig) -> tuple:
    """The ports the model factories log for ``config``: :data:`LOGGED_PORTS`, and
    :data:`COMMANDED_LOGGED_PORTS` when ``walk_anywhere.enabled``."""
    return LOGGED_PORTS + (COMMANDED_LOGGED_PORTS if config.walk_anywhere.enabled else ())


def add_walking_controller(builder: DiagramBuilder, config: WalkConfig, com_state_port, zmp_input_port,
                           observer_zmp_offset_port=None, *, contact_touchdown_theta: float = 1.0) -> dict:
    """Adds the controller blocks of Fig. 8 and wires them to a plant's ports.

    ``config`` is a validated :class:`~simreg_drake.config.WalkConfig`; each
    block gets the fields it uses.  ``com_state_port`` is an output [x, y,
    xdot, ydot] of the measured COM; ``zmp_input_port`` the plant input that
    realises the desired ZMP (or None).  ``observer_zmp_offset_port``
    (beyond the paper, the full-body model's momentum compensation; None
    for the paper): an output (2, m) added to the desired ZMP that drives
    the IP observer only, in a Drake ``Adder`` named ``observer_zmp``.
    ``contact_touchdown_theta``: the swing progress from which the gait
    transition's ``foot_contact`` input (left unconnected here; the full
    body connects it) lands the foot.
    Returns a dict of the added systems by name: ``simulated_regulator``,
    ``zmp_saturator``, ``gait_transition``, ``foot_planner``,
    ``foot_target_hold``, ``foot_filter``, ``swing_foot``, ``ip_observer``.

    With ``walk_anywhere.enabled`` (docs/walk_anywhere.md) the gait
    transition is a :class:`~simreg_drake.blocks.commanded_gait.CommandedGaitTransition`
    whose ``heading`` realigns the simulated regulator, the soles' yaws get
    their own hold and filter (``foot_yaw_hold``, ``foot_yaw_filter``: the paper's filter, or with
    ``foot_max_speed_mps`` a bounded trajectory of the toe's speed and acceleration), and
    a ``PassThrough`` named ``walk_command`` (8) feeds the command: connect
    a source to its input or export it.
    Beyond the paper, with ``toe_off_max_deg`` > 0, ``toe_off``
    (:class:`~simreg_drake.extensions.toe_off.ToeOff`: the rear heel lifted
    in double support, its toe edge the support the saturator sees).
    """
    c = config
    s = {}
    commanded = c.walk_anywhere.enabled
    s["simulated_regulator"] = builder.AddNamedSystem("simulated_regulator", SimulatedRegulator(
        omega2=c.omega2, poles_x=c.poles_x, poles_y=c.poles_y, period_s=c.control_period_s,
        initial_zmp_m=c.initial_com_m))
    s["zmp_saturator"] = builder.AddNamedSystem("zmp_saturator", ZmpSaturator(c.sole, c.toe_off_edge_m))
    if commanded:
        s["gait_transition"] = builder.AddNamedSystem("gait_transition", CommandedGaitTransition(
            sole=c.sole, r=c.r, limits=c.step_limits(), initial_feet=c.initial_feet, initial_com_m=c.initial_com_m,
            first_swing_foot=c.first_swing_foot, settle_speed_mps=c.settle_speed_mps, period_s=c.control_period_s,
            contact_touchdown_theta=contact_touchdown_theta,
            replan_before_theta=c.walk_anywhere.replan_before_theta, min_swing_s=c.walk_anywhere.min_swing_s,
            liftoff_capture_margin_m=c.walk_anywhere.liftoff_capture_margin_m, omega=c.omega,
            catch_up=c.walk_anywhere.catch_up, blend_short_steps=c.walk_anywhere.blend_short_steps))
    else:
        s["gait_transition"] = builder.AddNamedSystem("gait_transition", GaitTransition(
            sole=c.sole, stride_m=c.stride_m, r=c.r, steps=c.steps, initial_feet=c.initial_feet,
            first_swing_foot=c.first_swing_foot, modified_reading=c.reading == "modified",
            settle_speed_mps=c.settle_speed_mps, period_s=c.control_period_s,
            contact_touchdown_theta=contact_touchdown_theta, adaptive=c.adaptive,
            liftoff_tolerance_m=c.liftoff_tolerance_m, descent_s=c.touchdown_descent_s))
    s["foot_planner"] = builder.AddNamedSystem("foot_planner", FootPlanner(
        c.foot_location, land_on_circle=c.land_on_circle, swing_to_landing=c.swing_to_landing_point,
        adaptive=None if commanded else c.adaptive,
        stride_m=c.stride_m, lead_s=2.0 * c.filter_tau_s, sole=c.sole,
        target_beyond=c.walk_anywhere.target_beyond, iota_deadband_m2=c.walk_anywhere.iota_deadband_m2))
    # The planner's output is sampled like every other controller signal, so
    # the continuous filters see a piecewise-constant input.
    s["foot_target_hold"] = builder.AddNamedSystem("foot_target_hold", ZeroOrderHold(c.control_period_s, 4))
    if c.foot_max_speed_mps > 0.0:
        # Beyond the paper (config ``foot_max_speed_mps``): a bounded trajectory replaces the filter.
        s["foot_filter"] = builder.AddNamedSystem("foot_filter", BoundedFootTrajectory(
            c.control_period_s, c.foot_max_speed_mps, c.foot_max_accel_mps2, 4))
    else:
        s["foot_filter"] = builder.AddNamedSystem("foot_filter", FootTargetFilter(c.filter_tau_s, 4))
    s["swing_foot"] = builder.AddNamedSystem("swing_foot", SwingFootTrajectory(
        c.swing_height_m, c.swing_profile, yaw_length_m=c.sole_half_length_m,
        min_swing_s=c.walk_anywhere.min_swing_s if commanded else 0.0, clearance_m=c.touchdown_clearance_m,
        descent_mps=c.touchdown_descent_mps, search_depth_m=c.touchdown_search_depth_m))
    s["ip_observer"] = builder.AddNamedSystem("ip_observer", IpObserver(
        gravity_mps2=c.gravity_mps2, com_height_m=c.com_height_m,
        observer_bandwidth_radps=c.observer_bandwidth_radps, initial_com_m=c.initial_com_m))

    reg, sat, gait = s["simulated_regulator"], s["zmp_saturator"], s["gait_transition"]
    plan, hold, filt, swing, obs = (s[n] for n in ("foot_planner", "foot_target_hold", "foot_filter",
                                                   "swing_foot", "ip_observer"))
    for port in (reg.com_state_input, gait.com_state_input, plan.com_state_input, obs.com_state_input):
        builder.Connect(com_state_port, port)
    builder.Connect(gait.reference_com_output, reg.reference_com_input)
    builder.Connect(gait.touchdown_output, reg.touchdown_input)
    builder.Connect(gait.zmp_reset_output, reg.zmp_reset_input)
    builder.Connect(gait.support_output, sat.support_input)
    builder.Connect(reg.simulated_zmp_output, sat.simulated_zmp_input)
    builder.Connect(reg.simulated_zmp_output, plan.simulated_zmp_input)
    builder.Connect(reg.simulated_zmp_output, gait.simulated_zmp_input)
    for port in (reg.desired_zmp_input, gait.desired_zmp_input, plan.desired_zmp_input):
        builder.Connect(sat.desired_zmp_output, port)
    adder = connect_desired_zmp(builder, obs, sat.desired_zmp_output, observer_zmp_offset_port)
    if adder is not None:
        s["observer_zmp"] = adder
    if zmp_input_port is not None:
        builder.Connect(sat.desired_zmp_output, zmp_input_port)
    builder.Connect(gait.gait_state_output, plan.gait_state_input)
    builder.Connect(gait.gait_state_output, swing.gait_state_input)
    builder.Connect(plan.foot_targets_output, hold.get_input_port())
    builder.Connect(hold.get_output_port(), filt.foot_targets_input)
    for port in (gait.filtered_foot_positions_input, plan.filtered_foot_positions_input,
                 swing.filtered_foot_positions_input):
        builder.Connect(filt.filtered_foot_positions_output, port)
    if commanded:
        s["walk_command"] = builder.AddNamedSystem("walk_command", PassThrough(WALK_COMMAND_SIZE))
        s["foot_yaw_hold"] = builder.AddNamedSystem("foot_yaw_hold", ZeroOrderHold(c.control_period_s, 2))
        if c.foot_max_speed_mps > 0.0:
            # As the positions: bounded, by walk_anywhere's yaw rate and acceleration, else the toe's speed
            # and acceleration (yaw times the half length L) within the foot's.  One foot turns at a time,
            # so bounding the (left, right) pair is per foot.
            w, length = c.walk_anywhere, c.sole_half_length_m
            yaw_filter = BoundedFootTrajectory(
                c.control_period_s, w.max_yaw_rate_radps or c.foot_max_speed_mps / length,
                w.max_yaw_accel_radps2 or c.foot_max_accel_mps2 / length, 2)
        else:
            yaw_filter = FootTargetFilter(c.filter_tau_s, 2)
        s["foot_yaw_filter"] = builder.AddNamedSystem("foot_yaw_filter", yaw_filter)
        builder.Connect(s["walk_command"].get_output_port(), gait.walk_command_input)
        builder.Connect(gait.heading_output, reg.heading_input)
        builder.Connect(plan.foot_yaw_targets_output, s["foot_yaw_hold"].get_input_port())
        builder.Connect(s["foot_yaw_hold"].get_output_port(), s["foot_yaw_filter"].foot_targets_input)
        yaws = s["foot_yaw_filter"].filtered_foot_positions_output
        builder.Connect(yaws, gait.filtered_foot_yaws_input)
        builder.Connect(yaws, swing.filtered_foot_yaws_input)
    if c.toe_off_max_deg > 0.0:  # beyond the paper (config toe_off_max_deg)
        if commanded:
            raise ConfigError("toe_off_max_deg: the toe-off lifts the rear heel of a walk along +x; set it to 0 "
                              "for walk-anywhere")
        toe = s["toe_off"] = builder.AddNamedSystem("toe_off", ToeOff(
            edge_m=c.toe_off_edge_m, start_m=c.toe_off_start_m, full_m=c.toe_off_full_m,
            max_rad=math.radians(c.toe_off_max_deg), rate_radps=math.radians(c.toe_off_rate_dps),
            unpitch_theta=c.toe_off_unpitch_theta, period_s=c.control_period_s))
        builder.Connect(gait.gait_state_output, toe.gait_state_input)
        builder.Connect(obs.desired_com_output, toe.desired_com_input)
        builder.Connect(sat.desired_zmp_output, toe.desired_zmp_input)
        builder.Connect(swing.foot_positions_output, toe.foot_positions_input)
        builder.Connect(toe.toe_off_output, sat.toe_off_input)
    return s


def connect_walk_command(builder: DiagramBuilder, systems: dict, source=None):
    """Feeds a commanded controller's ``walk_command``: from ``source`` (a system with a
    ``walk_command_output``, added to ``builder`` here if it is not yet), or, with None, an input port
    ``walk_command`` (8) of the Diagram for a user's joystick or planner.  Nothing without the
    ``walk_command`` system (the paper's walk).  Returns the source, or None."""
    if "walk_command" not in systems:
        return None
    sink = systems["walk_command"].get_input_port()
    if source is None:
        builder.ExportInput(sink, "walk_command")
        return None
    builder.AddNamedSystem("walk_command_source", source)
    builder.Connect(source.walk_command_output, sink)
    systems["walk_command_source"] = source
    return source


def add_live_panel(builder: DiagramBuilder, systems: dict, meshcat, push_system):
    """``walk --interactive``: a :class:`~simreg_drake.viz.live_control.LiveControlPanel` on ``meshcat`` as
    the ``walk_command`` source, its pushes along the gait transition's ``heading`` into ``push_system``'s
    ``requested_pushes`` (a :class:`~simreg_drake.plants.push.PushForce` or ``PushSpatialForce``).
    Returns the panel (also ``systems["walk_command_source"]``)."""
    from ..viz.live_control import LiveControlPanel
    if meshcat is None:
        raise ConfigError("--interactive: needs a Meshcat (--meshcat)")
    panel = connect_walk_command(builder, systems, LiveControlPanel(meshcat))
    builder.Connect(systems["gait_transition"].heading_output, panel.heading_input)
    builder.Connect(panel.pushes_output, push_system.requested_pushes_input)
    return panel


def add_panel_pushes(walking, context, result) -> None:
    """Appends the pushes the live panel requested during the run to ``result.pushes`` and its events (they
    live in the panel's state)."""
    from ..sim.run import add_push_events
    panel = walking.system("walk_command_source")
    requested = panel.pushes(walking.diagram.GetSubsystemContext(panel, context))
    if requested:
        scripted = tuple(result.pushes)
        result.events = [e for e in result.events if e["event"] != "push"]
        add_push_events(result, scripted + tuple(requested))


def goal_of(walk_command):
    """The goal pose (x, y, yaw: m, m, rad) of a runner's ``walk_command`` argument when it is a goal
    :class:`~simreg_drake.core.command.WalkCommand` (``--goal``), else None."""
    from ..core.command import WalkCommand
    if isinstance(walk_command, WalkCommand) and walk_command.is_goal:
        return walk_command.goal_pose
    return None


def add_goal_marker(builder: DiagramBuilder, markers, walk_command) -> None:
    """Shows a goal ``walk_command``'s pose on the markers' ``goal_pose`` (nothing for another command)."""
    pose = goal_of(walk_command)
    if pose is None:
        return
    from pydrake.systems.primitives import ConstantVectorSource
    goal = builder.AddNamedSystem("goal_pose", ConstantVectorSource(list(pose)))
    builder.Connect(goal.get_output_port(), markers.goal_pose_input)


def command_source(walk_command):
    """The ``walk_command`` source system for a runner's ``walk_command`` argument.

    None: None (the paper's walk, or the Diagram's exported port); a goal
    :class:`~simreg_drake.core.command.WalkCommand` (``--goal``): a
    :class:`~simreg_drake.blocks.walk_command.GoalCommand`; another
    WalkCommand: that command from t = 0; a sequence of
    :class:`~simreg_drake.core.command.TimedCommand` (``--command``): a
    :class:`~simreg_drake.blocks.walk_command.CommandSchedule`; a system
    with a ``walk_command_output`` (e.g. the live panel): itself.
    """
    from ..blocks.walk_command import CommandSchedule, GoalCommand
    from ..core.command import TimedCommand, WalkCommand
    if walk_command is None or hasattr(walk_command, "walk_command_output"):
        return walk_command
    if isinstance(walk_command, WalkCommand):
        if walk_command.is_goal:
            return GoalCommand(*walk_command.goal_pose)
        return CommandSchedule((TimedCommand(0.0, walk_command),))
    return CommandSchedule(tuple(walk_command))


def commanded_config(config: WalkConfig, walk_command, interactive: bool = False) -> WalkConfig:
    """``config`` with ``walk_anywhere.enabled`` when a ``walk_command`` is given or the walk is
    ``interactive`` (a command source turns walk-anywhere on); ``config`` itself otherwise.

    A straight walk turned into a commanded one also lands on contact instead of by descent
    (``touchdown_clearance_m`` 0, the straight walk's only: the full body's preset lands by descent).
    """
    if (walk_command is None and not interactive) or config.walk_anywhere.enabled:
        return config
    import dataclasses
    return dataclasses.replace(config, walk_anywhere=dataclasses.replace(config.walk_anywhere, enabled=True),
                               touchdown_clearance_m=0.0)


def controller_outputs(systems: dict) -> dict:
    """Either controller's output ports by role: ``desired_com`` (3, m, for the IK), ``foot_positions``
    (6, m), ``support`` (6), ``gait_state``, ``desired_zmp`` (2, m), ``sole_pitch`` (2, rad, the IK's; None
    when the soles stay flat).

    ``systems`` as returned by :func:`add_walking_controller` or
    :func:`~simreg_drake.baseline.controller.add_zmp_preview_controller`.
    """
    if "scheduled_gait" in systems:
        gait = feet = systems["scheduled_gait"]
    else:
        gait, feet = systems["gait_transition"], systems["swing_foot"]
    toe = systems.get("toe_off")
    return {"desired_com": systems["ip_observer"].desired_com_output,
            "foot_positions": (toe or feet).foot_positions_output,
            "sole_pitch": toe.sole_pitch_output if toe is not None else None,
            "support": gait.support_output,
            "gait_state": gait.gait_state_output,
            "desired_zmp": systems["zmp_saturator"].desired_zmp_output}


def initialize_feet(walking, context) -> None:
    """Puts the foot-target hold and the foot filter at rest on the initial feet (their default is 0)."""
    (lx, ly), (rx, ry) = walking.config.initial_feet
    feet = [lx, ly, rx, ry]
    f = walking.system("foot_filter")
    f.set_steady_output(walking.diagram.GetMutableSubsystemContext(f, context), feet)
    hold = walking.system("foot_target_hold")
    walking.diagram.GetMutableSubsystemContext(hold, context).SetDiscreteState(feet)
