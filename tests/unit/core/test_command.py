"""simreg_drake.core.command: the walk command, its command-line forms and schedule, and the step planner."""

import argparse
import math

import pytest

from simreg_drake.config import WalkConfig
from simreg_drake.core.command import (GOAL, VELOCITY, WALK_COMMAND_SIZE, StepLimits, TimedCommand,
                                       WalkCommand, advance_commanded_body, attach_option_values, body_frame,
                                       braking_stride, capped_lag, clamp_landing, clamp_landing_yaw, command_at,
                                       command_schedule, foot_slot, goal_facing, goal_reached, goal_strategy,
                                       lateral_range, parse_command, parse_goal, plan_goal_step, plan_step,
                                       plan_velocity_step, previous_stride, step_duration, yaw_limit)
from simreg_drake.core.heading import (Pose2, angle_difference, compose, disjoint_lateral_offset,
                                       feet_heading, inner_boundary_offset, relative_pose, rotated_sole_polygon,
                                       separating_gap, to_heading)
from simreg_drake.errors import ConfigError

CFG = WalkConfig().validate()
SOLE = CFG.sole
LIMITS = StepLimits.for_walk(CFG.stride_m, CFG.foot_y_m).validate(SOLE)
LIMITS_ANY_CHANGE = LIMITS._replace(max_stride_change_m=10.0)
MIGHTY_SOLE = (0.0564, 0.0426, 0.036)  # models.mighty_replay.mighty_walk_config(): sole, stride 0.1, foot_y 0.042
MIGHTY_LIMITS = StepLimits.for_walk(0.1, 0.042).validate(MIGHTY_SOLE)
DEG = math.pi / 180.0


def test_command_vector_fields_and_constructors():
    """WalkCommand is 8 named floats; a zero velocity is a stop, a goal is not; goal_pose reads the goal."""
    assert WALK_COMMAND_SIZE == 8
    v = WalkCommand.velocity(0.2, -0.05, 0.3)
    assert (v.mode, v.vx_mps, v.vy_mps, v.wz_radps, v.stop) == (VELOCITY, 0.2, -0.05, 0.3, 0.0)
    assert not v.is_goal and not v.is_stop
    assert WalkCommand.velocity().is_stop and WalkCommand.stand() == WalkCommand.velocity(0, 0, 0)
    g = WalkCommand.goal(0.6, 0.4, math.pi / 2)
    assert g.mode == GOAL and g.is_goal and not g.is_stop and g.goal_pose == (0.6, 0.4, math.pi / 2)
    assert WalkCommand(*list(g)) == g


def test_command_validation_names_the_field():
    """A non-finite value, an unknown mode or stop flag is refused naming the field."""
    with pytest.raises(ConfigError, match=r"^walk_command\.vx_mps"):
        WalkCommand.velocity(math.nan).validate()
    with pytest.raises(ConfigError, match=r"^walk_command\.mode"):
        WalkCommand(2.0, 0, 0, 0, 0, 0, 0, 0).validate()
    with pytest.raises(ConfigError, match=r"^walk_command\.stop"):
        WalkCommand(0.0, 0, 0, 0, 0, 0, 0, 0.5).validate()


def test_parse_command_reads_deg_per_second_as_rad():
    """--command T,VX,VY,WZ: seconds, m/s, m/s and deg/s (stored in rad/s)."""
    tc = parse_command("3, 0.2, -0.05, 30")
    assert tc == TimedCommand(3.0, WalkCommand.velocity(0.2, -0.05, 30 * DEG))
    assert parse_command("9,0,0,0").command.is_stop


@pytest.mark.parametrize("text, match", [
    ("1,0.2,0", r"^--command: needs T,VX,VY,WZ, 4 numbers"),
    ("1,fast,0,0", r"^--command VX: must be a number"),
    ("-1,0,0,0", r"^--command T: must be in \[0, 3600\] s"),
    ("0,2,0,0", r"^--command VX: must be in \[-1, 1\] m/s, got 2"),
    ("0,0,0.6,0", r"^--command VY: must be in \[-0.5, 0.5\] m/s"),
    ("0,0,0,200", r"^--command WZ: must be in \[-180, 180\] deg/s"),
    ("0,nan,0,0", r"^--command VX: must be a finite number"),
])
def test_parse_command_errors_name_the_option_and_range(text, match):
    """A bad --command is a ConfigError naming the option, the field and its range."""
    with pytest.raises(ConfigError, match=match):
        parse_command(text)


def test_parse_goal_with_and_without_yaw():
    """--goal X,Y[,YAW_DEG]: metres, metres and degrees (stored in rad); the yaw defaults to 0; X may be negative."""
    assert parse_goal("1.0,0") == WalkCommand.goal(1.0, 0.0, 0.0)
    assert parse_goal("-0.5,0").goal_pose == (-0.5, 0.0, 0.0)
    assert parse_goal("0.6,0.4,90").goal_pose == pytest.approx((0.6, 0.4, math.pi / 2))


@pytest.mark.parametrize("text, match", [
    ("1.0", r"^--goal: needs X,Y,YAW_DEG, 2 or 3 numbers"),
    ("1,2,3,4", r"^--goal: needs X,Y,YAW_DEG"),
    ("1,north", r"^--goal Y: must be a number"),
    ("200,0", r"^--goal X: must be in \[-100, 100\] m"),
    ("0,0,400", r"^--goal YAW_DEG: must be in \[-360, 360\] deg"),
])
def test_parse_goal_errors_name_the_option_and_range(text, match):
    """A bad --goal is a ConfigError naming the option, the field and its range."""
    with pytest.raises(ConfigError, match=match):
        parse_goal(text)


def test_attach_option_values_lets_argparse_read_a_negative_goal():
    """argparse refuses '--goal -0.5,0'; joined into '--goal=-0.5,0' it reads it, other arguments untouched."""
    parser = argparse.ArgumentParser(exit_on_error=False)
    parser.add_argument("--goal")
    parser.add_argument("--command", action="append")
    parser.add_argument("--out")
    argv = ["--goal", "-0.5,0", "--command", "0,-0.1,0,0", "--out", "x"]
    assert attach_option_values(argv) == ["--goal=-0.5,0", "--command=0,-0.1,0,0", "--out", "x"]
    args = parser.parse_args(attach_option_values(argv))
    assert (args.goal, args.command, args.out) == ("-0.5,0", ["0,-0.1,0,0"], "x")


def test_schedule_is_piecewise_constant():
    """command_at: stand before the first entry, then each entry's command from its time on (sorted)."""
    s = command_schedule([parse_command("3,0,0,30"), parse_command("0.5,0.2,0,0"), parse_command("6,0,0,0")])
    assert [e.t_s for e in s] == [0.5, 3.0, 6.0]
    assert command_at(s, 0.0) == WalkCommand.stand()
    assert command_at(s, 0.5) == WalkCommand.velocity(0.2)
    assert command_at(s, 2.999) == WalkCommand.velocity(0.2)
    assert command_at(s, 3.0 - 1e-12) == WalkCommand.velocity(0.0, 0.0, 30 * DEG)
    assert command_at(s, 100.0).is_stop
    assert command_at((), 1.0) == WalkCommand.stand()


def test_schedule_refuses_two_commands_at_one_time():
    """Two entries at the same T, or a negative time, are refused."""
    with pytest.raises(ConfigError, match=r"^--command T: two commands at 1 s"):
        command_schedule([parse_command("1,0.1,0,0"), parse_command("1,0,0,0")])
    with pytest.raises(ConfigError, match=r"^commands\[0\]\.t_s"):
        command_schedule([TimedCommand(-1.0, WalkCommand.stand())])


def test_limits_for_a_walk_and_their_validation():
    """for_walk scales the limits with the stride; a stance narrower than the soles' clearance is refused."""
    assert (LIMITS.max_forward_m, LIMITS.max_backward_m, LIMITS.stance_width_m) == pytest.approx((0.3, 0.15, 0.09))
    with pytest.raises(ConfigError, match=r"^step_limits\.stance_width_m: must be > 0\.072"):
        LIMITS._replace(stance_width_m=0.07).validate(SOLE)
    with pytest.raises(ConfigError, match=r"^step_limits\.max_yaw_rad"):
        LIMITS._replace(max_yaw_rad=1.0).validate(SOLE)
    with pytest.raises(ConfigError, match=r"^step_limits\.max_forward_m"):
        LIMITS._replace(max_forward_m=0.0).validate(SOLE)


def test_body_frame_and_slots_of_the_initial_stance():
    """The body frame of either initial foot is the origin; its slots are the feet."""
    left, right = (0.0, 0.045, 0.0), (0.0, -0.045, 0.0)
    assert body_frame(left, True, 0.09) == pytest.approx((0, 0, 0))
    assert body_frame(right, False, 0.09) == pytest.approx((0, 0, 0))
    assert foot_slot((0, 0, 0), True, 0.09) == pytest.approx(left)
    assert goal_reached(left, right, (0, 0, 0), LIMITS)
    assert not goal_reached(left, right, (0.01, 0, 0), LIMITS)


def _within_limits(pivot, landing, kick0, kicking_left, limits, sole):
    """The landing is where clamp_landing leaves it, and its sole is disjoint from the pivot's by the clearance."""
    rel = relative_pose(pivot, landing)
    k0 = relative_pose(pivot, kick0).yaw
    assert clamp_landing(rel, k0, kicking_left, limits, sole) == pytest.approx(rel, abs=1e-12)
    assert abs(angle_difference(landing[2], kick0[2])) <= limits.max_yaw_rad + 1e-12
    gap = separating_gap(rotated_sole_polygon(pivot, sole), rotated_sole_polygon(landing, sole))
    assert gap >= limits.clearance_m - 1e-12


def test_velocity_step_of_the_papers_stride():
    """0.75 m/s over a 0.4 s step after a 0.3 m step: the right foot lands 0.3 m ahead of the left, s = (0.3, 0)."""
    left, right = Pose2(0.3, 0.045, 0.0), Pose2(0.0, -0.045, 0.0)
    assert previous_stride(left, right, False, LIMITS) == pytest.approx((0.3, 0.0))
    plan = plan_velocity_step(left, right, False, WalkCommand.velocity(0.75), 0.4, LIMITS, SOLE)
    assert tuple(plan) == pytest.approx((1.0, 0.3, -0.09, 0.0, 0.3, 0.0, 0.0))
    assert plan.landing_pose(left) == pytest.approx((0.6, -0.045, 0.0))


def test_velocity_step_from_rest_speeds_up_over_steps():
    """From standing the body moves at most max_stride_change_m in the first step, then that much more each step."""
    log = _walk(lambda t: WalkCommand.velocity(0.75), 4)
    strides = [round(p.stride_u_m, 9) for _, _, _, p in log]
    assert strides == [0.1, 0.2, 0.3, 0.3]


def test_velocity_step_is_bounded():
    """A command beyond the limits is held to them: forward, backward, sideways and in yaw."""
    LIMITS = LIMITS_ANY_CHANGE
    left, right = Pose2(0.0, 0.045, 0.0), Pose2(0.0, -0.045, 0.0)
    fast = plan_velocity_step(left, right, False, WalkCommand.velocity(1.0), 0.4, LIMITS, SOLE)
    assert fast.landing_u_m == pytest.approx(0.3)
    back = plan_velocity_step(left, right, False, WalkCommand.velocity(-1.0), 0.4, LIMITS, SOLE)
    assert back.landing_u_m == pytest.approx(-0.15)
    side = plan_velocity_step(right, left, True, WalkCommand.velocity(0.0, 0.5), 0.4, LIMITS, SOLE)
    assert side.landing_w_m == pytest.approx(LIMITS.stance_width_m + LIMITS.max_sideways_m)
    turn = plan_velocity_step(right, left, True, WalkCommand.velocity(0.0, 0.0, 3.0), 0.4, LIMITS, SOLE)
    assert turn.landing_yaw_rad == pytest.approx(LIMITS.max_yaw_rad)
    _within_limits(right, turn.landing_pose(right), left, True, LIMITS, SOLE)


def test_velocity_step_duration_defaults_and_bounds():
    """The planned step lasts the last measured one, the nominal one before any, within the bounds."""
    assert step_duration(0.0, LIMITS) == LIMITS.nominal_step_s
    assert step_duration(0.33, LIMITS) == 0.33
    assert step_duration(5.0, LIMITS) == LIMITS.max_step_s
    a = plan_velocity_step((0, 0.045, 0), (0, -0.045, 0), False, WalkCommand.velocity(0.2), 0.5, LIMITS, SOLE)
    assert a.stride_u_m == pytest.approx(0.1)


def test_stop_after_a_long_step_brakes_first():
    """A stop right after a 0.3 m step takes a 0.2 m step straight ahead (braking), not a square-up."""
    pivot, kick = Pose2(0.3, -0.045, 0.0), Pose2(0.0, 0.045, 0.0)
    plan = plan_velocity_step(pivot, kick, True, WalkCommand.stand(), 0.4, LIMITS, SOLE)
    assert plan.step == 1.0 and plan.stride_u_m == pytest.approx(0.2) and plan.landing_yaw_rad == 0.0
    log = _walk(lambda t: WalkCommand.velocity(0.75) if t < 2.0 else WalkCommand.stand(), 14)
    strides = [round(p.stride_u_m, 9) for t, _, _, p in log if t > 2.0 and p.step]
    assert strides[:3] == [0.2, 0.1, 0.0] and strides[-1] == 0.0
    assert not log[-1][3].step


def test_stop_squares_the_feet_then_stands():
    """A stop after a short step puts the kicking foot beside the pivot (s = 0); once there, no step."""
    pivot, kick = Pose2(0.05, -0.045, 0.1), Pose2(0.0, 0.06, 0.0)
    plan = plan_velocity_step(pivot, kick, True, WalkCommand.stand(), 0.4, LIMITS, SOLE)
    assert plan.step == 1.0 and (plan.stride_u_m, plan.stride_w_m) == (0.0, 0.0)
    assert (plan.landing_u_m, plan.landing_w_m, plan.landing_yaw_rad) == pytest.approx((0.0, 0.09, 0.0))
    square = plan.landing_pose(pivot)
    assert plan_velocity_step(pivot, square, True, WalkCommand.stand(), 0.4, LIMITS, SOLE).step == 0.0


def _walk(command_at_t, n_steps, limits=LIMITS, sole=SOLE, fy=0.045, step_s=0.4):
    """Ideal steps (each lands where planned, every step_s): returns [(t, left, right, plan)] after each.

    Every step is checked: within the limits, soles disjoint, its s within max_stride_change_m of the last
    (unless the reach or the soles' clearance holds it, which win)."""
    feet = [Pose2(0.0, fy, 0.0), Pose2(0.0, -fy, 0.0)]
    kick, t, log = 1, 0.0, []
    for _ in range(n_steps):
        pivot = 1 - kick
        plan = plan_step(feet[pivot], feet[kick], kick == 0, command_at_t(t), step_s, limits, sole)
        if plan.step:
            landing = plan.landing_pose(feet[pivot])
            _within_limits(feet[pivot], landing, feet[kick], kick == 0, limits, sole)
            prev = previous_stride(feet[pivot], feet[kick], kick == 0, limits)
            k0 = relative_pose(feet[pivot], feet[kick]).yaw
            least, most = lateral_range(plan.landing_yaw_rad, k0, kick == 0, limits, sole)
            side = 1.0 if kick == 0 else -1.0
            on_reach = plan.landing_u_m in (limits.max_forward_m, -limits.max_backward_m)
            on_clearance = abs(side * plan.landing_w_m - least) < 1e-12 or abs(side * plan.landing_w_m - most) < 1e-12
            assert abs(plan.stride_u_m - prev[0]) <= limits.max_stride_change_m + 1e-9 or on_reach
            assert abs(plan.stride_w_m - prev[1]) <= limits.max_stride_change_m + 1e-9 or on_clearance
            feet[kick] = landing
        t += step_s
        log.append((t, feet[0], feet[1], plan))
        kick = 1 - kick
    return log


def test_command_sequence_of_ideal_steps_tracks_each_segment():
    """Forward 0.2 m/s, 30 deg/s, 0.05 m/s leftward, stop (3 s each): the feet's mean speeds within 10 %, then rest."""
    schedule = command_schedule([parse_command("0,0.2,0,0"), parse_command("3,0,0,30"),
                                 parse_command("6,0,0.05,0"), parse_command("9,0,0,0")])
    log = _walk(lambda t: command_at(schedule, t), 30)
    heads = [(t, feet_heading(lf, rf)) for t, lf, rf, _ in log]

    def rates(t0, t1):
        seg = [h for h in heads if t0 + 0.4 < h[0] <= t1 + 1e-9]
        (ta, a), (tb, b) = seg[0], seg[-1]
        u, w = to_heading(a, b.x, b.y)
        return u / (tb - ta), w / (tb - ta), angle_difference(b.yaw, a.yaw) / (tb - ta)

    vx, vy, wz = rates(0.0, 3.0)
    assert vx == pytest.approx(0.2, rel=0.1) and abs(vy) < 0.01 and abs(wz) < 1e-9
    vx, vy, wz = rates(3.0, 6.0)
    assert wz == pytest.approx(30 * DEG, rel=0.1) and abs(vx) < 0.02
    vx, vy, wz = rates(6.0, 9.0)
    assert vy == pytest.approx(0.05, rel=0.1) and abs(vx) < 0.005 and abs(wz) < 1e-9
    rest = [p.step for t, _, _, p in log if t > 10.0]
    assert rest and not any(rest)


def test_turning_in_place_keeps_the_soles_disjoint():
    """Turning on the spot at the yaw limit: every landing within limits and disjoint from the pivot (checked per step)."""
    log = _walk(lambda t: WalkCommand.velocity(0.0, 0.0, 2.0), 24)
    yaw = feet_heading(log[-1][1], log[-1][2]).yaw
    assert abs(yaw) > 0.0
    for _, lf, rf, _ in log:
        assert separating_gap(rotated_sole_polygon(lf, SOLE), rotated_sole_polygon(rf, SOLE)) >= LIMITS.clearance_m - 1e-12


def test_goal_facing_prefers_the_shorter_direction():
    """Ahead: no turn; 0.5 m behind: walk backward (no turn); 5 m behind: turn round; near: the goal's yaw."""
    body = Pose2(0.0, 0.0, 0.0)
    assert goal_facing(body, (2.0, 0.0, 0.0), LIMITS, SOLE) == pytest.approx(0.0)
    assert goal_facing(body, (-0.5, 0.0, 0.0), LIMITS, SOLE) == pytest.approx(0.0)
    assert abs(goal_facing(body, (-5.0, 0.0, 0.0), LIMITS, SOLE)) == pytest.approx(math.pi)
    assert goal_facing(body, (0.05, 0.0, 1.0), LIMITS, SOLE) == pytest.approx(1.0)
    assert goal_facing(body, (0.6, 0.4, math.pi / 2), LIMITS, SOLE) == pytest.approx(math.atan2(0.4, 0.6))


GOALS = [(1.0, 0.0, 0.0), (0.0, 0.3, 0.0), (-0.5, 0.0, 0.0), (0.6, 0.4, 90 * DEG), (0.0, 0.0, 180 * DEG),
         (0.5, 0.0, 0.0), (0.0, 0.2, 0.0), (0.3, 0.3, 90 * DEG)]


def _to_goal(goal, limits, sole, fy):
    log = _walk(lambda t: WalkCommand.goal(*goal), 60, limits, sole, fy)
    done = [i for i, entry in enumerate(log) if entry[3].reached]
    return log, done


@pytest.mark.parametrize("goal", GOALS)
@pytest.mark.parametrize("model", ["pendulum", "mighty"])
def test_goal_is_reached_with_ideal_steps(goal, model):
    """Ideal steps planned toward each goal reach it (feet in their slots) within limits, soles disjoint, then stand."""
    limits, sole, fy = (LIMITS, SOLE, 0.045) if model == "pendulum" else (MIGHTY_LIMITS, MIGHTY_SOLE, 0.042)
    log, done = _to_goal(goal, limits, sole, fy)
    assert done, "the goal was not reached in 60 steps"
    _, left, right, _ = log[done[0]]
    assert goal_reached(left, right, goal, limits)
    body = feet_heading(left, right)
    assert math.hypot(body.x - goal[0], body.y - goal[1]) <= limits.position_tolerance_m
    assert abs(angle_difference(body.yaw, goal[2])) <= limits.yaw_tolerance_rad
    assert all(entry[3].reached and not entry[3].step for entry in log[done[0]:])


def test_goal_behind_walks_backward_and_beside_sideways():
    """(-0.5, 0): backward steps, never turning; (0, 0.3): side steps, never turning; (1, 0): strides of 0.3 m."""
    for goal in ((-0.5, 0.0, 0.0), (0.0, 0.3, 0.0)):
        log, done = _to_goal(goal, LIMITS, SOLE, 0.045)
        assert all(lf.yaw == 0.0 and rf.yaw == 0.0 for _, lf, rf, _ in log[:done[0] + 1])
    log, _ = _to_goal((-0.5, 0.0, 0.0), LIMITS, SOLE, 0.045)
    assert all(p.landing_u_m <= 1e-12 for _, _, _, p in log if p.step)
    log, done = _to_goal((1.0, 0.0, 0.0), LIMITS, SOLE, 0.045)
    strides = [round(p.stride_u_m, 9) for _, _, _, p in log[:done[0]]]
    assert strides[:3] == [0.1, 0.2, 0.3] and max(strides) == 0.3
    assert sum(strides) == pytest.approx(1.0) and all(s >= 0.0 for s in strides)


def test_goal_turn_in_place_turns_the_short_way_and_at_the_limit():
    """(0, 0, 180 deg): the sole turns at most max_yaw_rad per step and the feet end facing the goal's yaw."""
    log, done = _to_goal((0.0, 0.0, 180 * DEG), LIMITS, SOLE, 0.045)
    prev = [Pose2(0.0, 0.045, 0.0), Pose2(0.0, -0.045, 0.0)]
    for _, lf, rf, _ in log[:done[0] + 1]:
        for a, b in zip(prev, (lf, rf)):
            assert abs(angle_difference(b.yaw, a.yaw)) <= LIMITS.max_yaw_rad + 1e-12
        prev = [lf, rf]
    assert done[0] <= 14


def test_plan_step_dispatches_on_the_mode():
    """plan_step plans toward a goal in goal mode, with the velocity otherwise."""
    left, right = Pose2(0.0, 0.045, 0.0), Pose2(0.0, -0.045, 0.0)
    assert plan_step(left, right, False, WalkCommand.goal(1.0, 0.0), 0.4, LIMITS, SOLE) == \
        plan_goal_step(left, right, False, (1.0, 0.0, 0.0), LIMITS, SOLE)
    assert plan_step(left, right, False, WalkCommand.velocity(0.1), 0.4, LIMITS, SOLE) == \
        plan_velocity_step(left, right, False, WalkCommand.velocity(0.1), 0.4, LIMITS, SOLE)


def test_braking_stride_brakes_within_the_distance():
    """The longest step that can still brake by max_stride_change_m a step within a distance, by hand."""
    assert braking_stride(0.05, LIMITS) == pytest.approx(0.05)       # one step of 0.05, then 0
    assert braking_stride(0.3, LIMITS) == pytest.approx(0.2)         # 0.2 + 0.1
    assert braking_stride(0.6, LIMITS) == pytest.approx(0.3)         # 0.3 + 0.2 + 0.1
    assert braking_stride(0.0, LIMITS) == 0.0
    for d in (0.07, 0.25, 0.61, 1.7):
        s, total = braking_stride(d, LIMITS), 0.0
        k = s
        while k > 1e-12:
            total, k = total + k, k - LIMITS.max_stride_change_m
        assert total <= d + 1e-12


def test_yaw_limit_falls_with_the_stride():
    """The full yaw limit in place, the configured fraction of it at the full forward stride."""
    assert yaw_limit(0.0, LIMITS) == LIMITS.max_yaw_rad
    assert yaw_limit(0.3, LIMITS) == pytest.approx(0.5 * LIMITS.max_yaw_rad)
    assert yaw_limit(-0.15, LIMITS) == pytest.approx(0.75 * LIMITS.max_yaw_rad)
    assert clamp_landing_yaw(1.0, 0.0, LIMITS, 0.3) == pytest.approx(0.5 * LIMITS.max_yaw_rad)


def test_goal_strategy_is_holonomic_only_near():
    """Far goals are walked to along one axis (no crab walk); within max_forward_m, holonomically."""
    body = Pose2(0.0, 0.0, 0.0)
    assert goal_strategy(body, (0.6, 0.4, math.pi / 2), LIMITS, SOLE)[1] == 0.0
    assert goal_strategy(body, (-0.5, 0.0, 0.0), LIMITS, SOLE)[1] == pytest.approx(math.pi)
    assert goal_strategy(body, (0.2, 0.1, 0.0), LIMITS, SOLE)[1] is None


def test_lateral_range_grows_with_the_yaw():
    """The least lateral distance is the disjoint offset of the larger yaw plus the clearance."""
    least, most = lateral_range(20 * DEG, 0.0, True, LIMITS, SOLE)
    assert least == pytest.approx(disjoint_lateral_offset(20 * DEG, SOLE, 1.0) + LIMITS.clearance_m)
    assert most == pytest.approx(LIMITS.stance_width_m + LIMITS.max_sideways_m)


# ----------------------------------------------------------------------------
# the commanded body of the velocity mode's catch-up, and the planner's lag


def test_advance_commanded_body_straight_moves_v_dt_along_the_heading():
    """wz = 0: the body moves (vx, vy) dt in its own heading frame, its yaw unchanged."""
    body = Pose2(0.2, -0.1, 0.6)
    ahead = advance_commanded_body(body, WalkCommand.velocity(0.3), 0.5)
    assert tuple(ahead) == pytest.approx((0.2 + 0.15 * math.cos(0.6), -0.1 + 0.15 * math.sin(0.6), 0.6), abs=1e-15)
    assert ahead.yaw == 0.6
    both = advance_commanded_body(body, WalkCommand.velocity(0.3, 0.1), 0.5)
    c, s = math.cos(0.6), math.sin(0.6)
    assert tuple(both) == pytest.approx((0.2 + 0.5 * (0.3 * c - 0.1 * s), -0.1 + 0.5 * (0.3 * s + 0.1 * c), 0.6),
                                        abs=1e-15)
    back = advance_commanded_body(Pose2(0.0, 0.0, math.pi / 2), WalkCommand.velocity(-0.2), 1.0)
    assert tuple(back) == pytest.approx((0.0, -0.2, math.pi / 2), abs=1e-15)


@pytest.mark.parametrize("vx, vy, wz", [(0.2, 0.0, 0.5), (0.2, -0.1, 0.5), (0.0, 0.1, -0.8), (0.3, 0.05, 2.0)])
def test_advance_commanded_body_turning_ends_on_the_arc(vx, vy, wz):
    """wz != 0: the end point is the integral of R(wz t) v over dt (an arc of radius |v| / |wz|), yaw + wz dt."""
    body, dt = Pose2(1.0, 2.0, 0.3), 1.2
    a = wz * dt
    du = (math.sin(a) * vx - (1.0 - math.cos(a)) * vy) / wz
    dw = ((1.0 - math.cos(a)) * vx + math.sin(a) * vy) / wz
    c, s = math.cos(0.3), math.sin(0.3)
    end = advance_commanded_body(body, WalkCommand.velocity(vx, vy, wz), dt)
    assert tuple(end) == pytest.approx((1.0 + c * du - s * dw, 2.0 + s * du + c * dw, 0.3 + a), abs=1e-14)
    # On the circle around the turn's centre, at the radius |v| / |wz|.
    cx, cy = 1.0 + (c * -vy - s * vx) / wz, 2.0 + (s * -vy + c * vx) / wz
    radius = math.hypot(vx, vy) / abs(wz)
    assert math.hypot(end.x - cx, end.y - cy) == pytest.approx(radius, rel=1e-12)
    assert math.hypot(body.x - cx, body.y - cy) == pytest.approx(radius, rel=1e-12)
    # n ticks of dt / n compose into the one arc of dt (a constant command's flow).
    tick = body
    for _ in range(40):
        tick = advance_commanded_body(tick, WalkCommand.velocity(vx, vy, wz), dt / 40)
    assert tuple(tick) == pytest.approx(tuple(end), abs=1e-12)


def test_advance_commanded_body_wraps_the_yaw_and_zero_is_unchanged():
    """The yaw is wrapped into [-pi, pi); a zero command (or dt = 0) leaves the body exactly where it is."""
    turned = advance_commanded_body(Pose2(0.0, 0.0, 3.0), WalkCommand.velocity(0.0, 0.0, 1.0), 0.5)
    assert turned.yaw == pytest.approx(3.5 - 2.0 * math.pi, abs=1e-15)
    assert (turned.x, turned.y) == (0.0, 0.0)
    body = Pose2(0.37, -1.2, -2.1)
    assert advance_commanded_body(body, WalkCommand.stand(), 0.4) == body
    assert advance_commanded_body(body, WalkCommand.velocity(0.0, 0.0, 0.0), 10.0) == body
    assert advance_commanded_body(body, WalkCommand.velocity(0.4, 0.1, 0.3), 0.0) == body


def test_capped_lag_is_the_relative_pose_in_the_body_frame():
    """Within the caps the lag is the commanded body's pose relative to the walk's body (u, w, yaw)."""
    body = Pose2(0.5, 0.2, math.pi / 2)
    lag = capped_lag(body, (0.5 + 0.02, 0.2 + 0.03, math.pi / 2 + 0.1), LIMITS)
    # Facing +y: a world +y offset is ahead (u), a world +x offset to the right (w < 0).
    assert tuple(lag) == pytest.approx((0.03, -0.02, 0.1), abs=1e-15)
    assert capped_lag(body, body, LIMITS) == pytest.approx((0.0, 0.0, 0.0), abs=0.0)
    # A whole turn more is no lag in yaw.
    assert capped_lag(body, (0.5, 0.2, math.pi / 2 + 2.0 * math.pi + 0.1), LIMITS).yaw == pytest.approx(0.1)


def test_capped_lag_caps_each_part():
    """Each part is capped on its own: u and w at +-max_stride_change_m, the yaw at +-max_yaw_rad."""
    d, a = LIMITS.max_stride_change_m, LIMITS.max_yaw_rad
    body = Pose2(-0.3, 0.1, 0.4)
    far = compose(body, 0.5, -0.4, 1.0)
    assert tuple(capped_lag(body, far, LIMITS)) == pytest.approx((d, -d, a), abs=1e-15)
    behind = compose(body, -0.5, 0.4, -1.0)
    assert tuple(capped_lag(body, behind, LIMITS)) == pytest.approx((-d, d, -a), abs=1e-15)
    mixed = compose(body, 0.04, 0.3, -0.2)  # only w beyond its cap
    assert tuple(capped_lag(body, mixed, LIMITS)) == pytest.approx((0.04, d, -0.2), abs=1e-15)
    small = LIMITS._replace(max_stride_change_m=0.01, max_yaw_rad=0.05)
    assert tuple(capped_lag(body, mixed, small)) == pytest.approx((0.01, 0.01, -0.05), abs=1e-15)


STEADY_LEFT, STEADY_RIGHT = Pose2(0.3, 0.045, 0.0), Pose2(0.0, -0.045, 0.0)  # after a 0.3 m step, right to kick


@pytest.mark.parametrize("lag_u, stride", [(0.05, 0.25), (0.1, 0.3), (-0.05, 0.2), (-0.08, 0.2), (0.2, 0.3)])
def test_velocity_step_forward_lag_lengthens_the_step_within_the_limits(lag_u, stride):
    """0.5 m/s over 0.4 s (s = 0.2 m) plus a forward lag: s = 0.2 + lag, held to max_forward_m (0.3) and to
    the last step's 0.3 m -+ max_stride_change_m (0.1)."""
    no_lag = plan_velocity_step(STEADY_LEFT, STEADY_RIGHT, False, WalkCommand.velocity(0.5), 0.4, LIMITS, SOLE)
    assert no_lag.stride_u_m == pytest.approx(0.2)
    plan = plan_velocity_step(STEADY_LEFT, STEADY_RIGHT, False, WalkCommand.velocity(0.5), 0.4, LIMITS, SOLE,
                              lag=(lag_u, 0.0, 0.0))
    assert plan.step == 1.0
    assert plan.stride_u_m == pytest.approx(stride, abs=1e-12)
    assert plan.landing_u_m == pytest.approx(stride, abs=1e-12)  # the same yaw: the landing moves with the body
    assert (plan.stride_w_m, plan.landing_w_m, plan.landing_yaw_rad) == pytest.approx((0.0, -0.09, 0.0), abs=1e-15)


def test_velocity_step_lateral_lag_moves_the_landing_across():
    """A small lateral lag toward the pivot (a trailing step) moves the landing and s across by the lag."""
    plan = plan_velocity_step(STEADY_LEFT, STEADY_RIGHT, False, WalkCommand.velocity(0.5), 0.4, LIMITS, SOLE,
                              lag=(0.0, 0.01, 0.0))
    assert (plan.stride_u_m, plan.stride_w_m) == pytest.approx((0.2, 0.01), abs=1e-12)
    assert plan.landing_w_m == pytest.approx(-0.08, abs=1e-12)


@pytest.mark.parametrize("pivot, kicking, kicking_left, command, last", [
    (STEADY_LEFT, STEADY_RIGHT, False, WalkCommand.velocity(0.5), 0.4),
    (Pose2(0.0, 0.045, 0.0), Pose2(0.0, -0.045, 0.0), False, WalkCommand.velocity(0.75), 0.0),
    (Pose2(0.0, -0.045, 0.0), Pose2(0.0, 0.045, 0.0), True, WalkCommand.velocity(0.0, 0.0, 0.6), 0.35),
    (Pose2(0.1, 0.2, 0.7), Pose2(0.05, 0.1, 0.65), True, WalkCommand.velocity(0.1, 0.05, -0.3), 0.5),
    (Pose2(0.0, -0.045, 0.0), Pose2(0.0, 0.045, 0.0), True, WalkCommand.velocity(0.0, 0.3), 0.4),
    (Pose2(0.3, -0.045, 0.0), Pose2(0.0, 0.045, 0.0), True, WalkCommand.stand(), 0.4),
])
def test_velocity_step_zero_lag_is_the_call_without_lag(pivot, kicking, kicking_left, command, last):
    """lag = (0, 0, 0) plans exactly (==) the step of the call without a lag, and plan_step passes it on."""
    plain = plan_velocity_step(pivot, kicking, kicking_left, command, last, LIMITS, SOLE)
    assert plan_velocity_step(pivot, kicking, kicking_left, command, last, LIMITS, SOLE, lag=(0.0, 0.0, 0.0)) == plain
    assert plan_velocity_step(pivot, kicking, kicking_left, command, last, LIMITS, SOLE,
                              lag=Pose2(0.0, 0.0, 0.0)) == plain
    assert plan_step(pivot, kicking, kicking_left, command, last, LIMITS, SOLE, (0.0, 0.0, 0.0)) == plain


def test_plan_step_passes_the_lag_in_velocity_mode_only():
    """plan_step: a velocity command's plan takes the lag; a goal's and a stop's ignore it."""
    lag = (0.05, 0.0, 0.1)
    pivot, kick = Pose2(0.0, 0.045, 0.0), Pose2(0.0, -0.045, 0.0)
    v = WalkCommand.velocity(0.2)
    assert plan_step(pivot, kick, False, v, 0.4, LIMITS, SOLE, lag) == plan_velocity_step(
        pivot, kick, False, v, 0.4, LIMITS, SOLE, lag=lag)
    assert plan_step(pivot, kick, False, v, 0.4, LIMITS, SOLE, lag) != plan_step(pivot, kick, False, v, 0.4,
                                                                                  LIMITS, SOLE)
    goal = WalkCommand.goal(1.0, 0.0, 0.0)
    assert plan_step(pivot, kick, False, goal, 0.4, LIMITS, SOLE, lag) == plan_step(pivot, kick, False, goal, 0.4,
                                                                                     LIMITS, SOLE)
    stop = WalkCommand.stand()
    assert plan_step(STEADY_LEFT, STEADY_RIGHT, False, stop, 0.4, LIMITS, SOLE, lag) == plan_step(
        STEADY_LEFT, STEADY_RIGHT, False, stop, 0.4, LIMITS, SOLE)


@pytest.mark.parametrize("wz, lag_yaw, expected", [
    (0.25, 0.1, 0.2),        # wz T = 0.1 rad, plus 0.1
    (0.25, -0.1, 0.0),       # the lag takes the turn back out
    (-0.5, -0.1, -0.3),
    (1.0, 0.5, 30 * DEG),    # 0.9 rad: held to max_yaw_rad in place
    (0.0, 0.15, 0.15),       # a yaw lag alone turns
])
def test_velocity_step_yaw_lag_adds_turn_within_clamp_landing_yaw(wz, lag_yaw, expected):
    """Turning in place for T = 0.4 s: the landing yaw is clamp_landing_yaw(wz T + lag yaw, ...)."""
    pivot, kick = Pose2(0.0, -0.045, 0.0), Pose2(0.0, 0.045, 0.0)
    plan = plan_velocity_step(pivot, kick, True, WalkCommand.velocity(0.0, 0.0, wz) if wz else
                              WalkCommand(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), 0.4, LIMITS, SOLE,
                              lag=(0.0, 0.0, lag_yaw))
    assert plan.step == 1.0
    assert plan.landing_yaw_rad == pytest.approx(expected, abs=1e-12)
    assert plan.landing_yaw_rad == pytest.approx(clamp_landing_yaw(wz * 0.4 + lag_yaw, 0.0, LIMITS, 0.0), abs=1e-12)
    if abs(expected) <= 0.3:  # a turn in place (at 30 deg the soles' clearance moves the landing out)
        assert (plan.stride_u_m, plan.stride_w_m) == pytest.approx((0.0, 0.0), abs=1e-12)
    _within_limits(pivot, plan.landing_pose(pivot), kick, True, LIMITS, SOLE)


def test_velocity_step_yaw_lag_is_limited_by_the_stride():
    """With a full forward step the yaw (wz T + lag) is held to yaw_fraction_at_full_stride of max_yaw_rad."""
    plan = plan_velocity_step(STEADY_LEFT, STEADY_RIGHT, False, WalkCommand.velocity(0.75, 0.0, 0.25), 0.4,
                              LIMITS_ANY_CHANGE, SOLE, lag=(0.0, 0.0, 0.4))
    assert plan.landing_yaw_rad == pytest.approx(clamp_landing_yaw(0.5, 0.0, LIMITS, 0.3), abs=1e-12)
    assert plan.landing_yaw_rad <= 0.5 * LIMITS.max_yaw_rad + 1e-12


# ----------------------------------------------------------------------------
# StepLimits.inner_boundary_offset_m: the planner keeps landings beyond eq. (8)'s y-bar


@pytest.mark.parametrize("kicking_left", [True, False])
@pytest.mark.parametrize("landing_yaw, kick0_yaw", [(0.0, 0.0), (20 * DEG, 0.0), (-15 * DEG, 10 * DEG),
                                                    (0.0, -25 * DEG), (30 * DEG, 30 * DEG)])
@pytest.mark.parametrize("base", [0.0, 0.05, 0.07, 0.085, 0.25])
def test_lateral_range_least_is_beyond_the_inner_boundary(kicking_left, landing_yaw, kick0_yaw, base):
    """least = max(disjoint offsets, inner_boundary_offset(base, yaws)) + clearance; most = max(least, w + side)."""
    limits = LIMITS._replace(inner_boundary_offset_m=base)
    side = 1.0 if kicking_left else -1.0
    yaws = (landing_yaw, kick0_yaw) if kicking_left else (-landing_yaw, -kick0_yaw)  # mirrored for the right
    disjoint = max(disjoint_lateral_offset(yaws[0], SOLE, side), disjoint_lateral_offset(yaws[1], SOLE, side))
    boundary = inner_boundary_offset(base, yaws, SOLE, side) if base > 0.0 else 0.0
    least, most = lateral_range(yaws[0], yaws[1], kicking_left, limits, SOLE)
    assert least == pytest.approx(max(disjoint, boundary) + limits.clearance_m, abs=1e-15)
    assert most == pytest.approx(max(least, limits.stance_width_m + limits.max_sideways_m), abs=1e-15)
    # The boundary in closed form: base grown by side_m (cos a - 1) + (heel or toe) |sin a| (the heel swings
    # inward when the sole turns toward the kicking side, the toe when away), the most over the two yaws.
    if base > 0.0:
        grow = max(SOLE.side_m * (math.cos(y) - 1.0) + (SOLE.heel_m if side * y > 0 else SOLE.toe_m) * abs(math.sin(y))
                   for y in yaws)
        assert boundary == pytest.approx(base + max(grow, 0.0), abs=1e-15)
    # 0 keeps the old value; the paper's two half widths (0.07 m) add nothing either.
    old = lateral_range(yaws[0], yaws[1], kicking_left, LIMITS, SOLE)
    assert old[0] == pytest.approx(disjoint + LIMITS.clearance_m, abs=1e-15)
    if base in (0.0, 0.05, 0.07):
        assert least == pytest.approx(old[0], abs=1e-15)
    if base > 0.07 + 1e-9:
        assert least == pytest.approx(boundary + limits.clearance_m, abs=1e-15) and least > old[0]


def test_lateral_range_inner_boundary_at_yaw_zero_and_beyond_the_reach():
    """At yaw 0 an offset of 8 cm gives least = 0.082 m; one beyond the reach makes most = least."""
    limits = LIMITS._replace(inner_boundary_offset_m=0.08)
    assert lateral_range(0.0, 0.0, True, limits, SOLE) == pytest.approx((0.082, 0.19), abs=1e-15)
    assert lateral_range(0.0, 0.0, False, limits, SOLE) == pytest.approx((0.082, 0.19), abs=1e-15)
    assert lateral_range(0.0, 0.0, True, LIMITS, SOLE) == pytest.approx((0.072, 0.19), abs=1e-15)
    wide = LIMITS._replace(inner_boundary_offset_m=0.25)
    assert lateral_range(0.0, 0.0, True, wide, SOLE) == pytest.approx((0.252, 0.252), abs=1e-15)
    # The planner lands a square-up step there: beside the pivot, at least the offset away.
    plan = plan_velocity_step(Pose2(0.0, -0.045, 0.0), Pose2(0.0, 0.045, 0.0), True, WalkCommand.velocity(0.1),
                              0.4, limits, SOLE)
    assert plan.landing_w_m >= 0.082 - 1e-15
