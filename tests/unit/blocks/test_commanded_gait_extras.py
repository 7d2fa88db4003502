"""simreg_drake.blocks.commanded_gait: the commanded body (catch-up), blend_short_steps, min_swing_s, the touchdown
on contact's yaw and the capture-point lift-off condition of CommandedGaitTransition."""


import numpy as np
import pytest

from simreg_drake.blocks.commanded_gait import CommandedGaitTransition
from simreg_drake.core.command import WalkCommand, advance_commanded_body, body_frame, capped_lag, plan_step
from simreg_drake.core.gait import DOUBLE, LEFT, RIGHT, SINGLE, WALKING
from simreg_drake.core.heading import Pose2, compose, rotated_sole_edges
from simreg_drake.core.polygon import inside_edges
from tests.helpers.systems import fix
from tests.unit.blocks.test_commanded_gait import (AHEAD, CFG, FY, LIMITS, R, SIDE, SOLE, TURN, context, gait,
                                                   lifted_right, posed, rot, state, step)

T = CFG.control_period_s
BODY = 2  # the commanded body's discrete state group: pose (3), lag (3), active, last_w, command (vx, vy, wz)


def make(**kwargs) -> CommandedGaitTransition:
    """The CommandedGaitTransition of make_commanded() with the given keyword arguments added."""
    c = CFG
    args = dict(sole=c.sole, r=c.r, limits=c.step_limits(), initial_feet=c.initial_feet,
                initial_com_m=c.initial_com_m, first_swing_foot=c.first_swing_foot,
                settle_speed_mps=c.settle_speed_mps, period_s=c.control_period_s,
                replan_before_theta=c.walk_anywhere.replan_before_theta)
    args.update(kwargs)
    return CommandedGaitTransition(**args)


def body_state(ctx) -> list:
    return ctx.get_discrete_state(BODY).CopyToVector().tolist()


def stance(o, psi, pivot=LEFT, **fields):
    """Feet side by side around ``o`` facing ``psi``, settled, as a gait state, and the left and right poses."""
    left, right = posed(o, psi, 0.0, FY), posed(o, psi, 0.0, -FY)
    return gait(pivot=pivot, left=(*left, psi), right=(*right, psi), **fields), left, right


GT = make()  # pass it to context() explicitly: context()'s default is test_commanded_gait's own system


# ------------------------------------------------------------------------ (a) the commanded body
def touching_down(o, psi, t=0.3):
    """Single support on the left pivot of stance(o, psi), the right foot filtered at its landing 0.1 m ahead."""
    g0, left, right = stance(o, psi)
    land = posed(o, psi, 0.1, -FY)
    g = g0._replace(phase=SINGLE, kick0_x=right[0], kick0_y=right[1], kick0_yaw=psi, landing_x=land[0],
                    landing_y=land[1], landing_yaw=psi, stride_u=0.1, liftoff_t=t - 0.2, t_touchdown=t - 0.4)
    return g, left, land


def heading_uw(psi, origin, point) -> tuple:
    """(u, w) of a world point in the frame at ``origin`` facing ``psi`` (by hand)."""
    return tuple(rot(psi).T @ (np.asarray(point, float) - np.asarray(origin, float)))


def velocity_of(command) -> list:
    return [command.vx_mps, command.vy_mps, command.wz_radps]


@pytest.mark.parametrize("psi", [0.0, 0.5, -2.8])
@pytest.mark.parametrize("command", [WalkCommand.velocity(0.2), WalkCommand.velocity(0.2, 0.05, 0.3),
                                     WalkCommand.velocity(0.0, 0.0, -0.6)])
def test_commanded_body_starts_at_the_walk_and_advances_with_the_command(psi, command):
    """All 0 at first; one update: at the COM facing the feet, lag 0, last_w and the command stored; then advancing."""
    o = np.array([0.3, -0.2])
    g0, _, _ = stance(o, psi)
    com = posed(o, psi, 0.02, 0.013)  # the body frame is at o facing psi: 2 cm ahead, 1.3 cm across it
    ctx = context(GT, g0, com=(*com, 0.1, 0.0), des=tuple(o), command=command)  # ZMP outside the pivot sole
    assert body_state(ctx) == [0.0] * 11
    assert GT.commanded_body(ctx) == (Pose2(0.0, 0.0, 0.0), Pose2(0.0, 0.0, 0.0), False)
    step(GT, ctx)
    assert body_state(ctx) == pytest.approx([*com, psi, 0.0, 0.0, 0.0, 1.0, 0.013, *velocity_of(command)], abs=1e-15)
    body, lag, active = GT.commanded_body(ctx)
    start = Pose2(*com, psi)
    assert active and tuple(lag) == (0.0, 0.0, 0.0)
    assert tuple(body) == pytest.approx(tuple(start), abs=1e-15)
    expected = body
    for _ in range(60):
        g = step(GT, ctx)
        expected = advance_commanded_body(expected, command, T)
    assert g.phase == DOUBLE  # no touchdown on the way: the body only integrates
    body, lag, active = GT.commanded_body(ctx)
    assert active and tuple(lag) == (0.0, 0.0, 0.0)
    assert tuple(body) == pytest.approx(tuple(expected), abs=1e-15)
    assert body_state(ctx)[7:] == pytest.approx([0.013, *velocity_of(command)], abs=1e-15)  # kept while advancing
    # In closed form: one arc of the constant command over 60 T from the start.
    assert tuple(body) == pytest.approx(tuple(advance_commanded_body(start, command, 60 * T)), abs=1e-12)


@pytest.mark.parametrize("off", [AHEAD, WalkCommand.stand(), WalkCommand(0.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)])
def test_commanded_body_is_deactivated_by_a_goal_or_a_stop(off):
    """A goal, the zero command or a velocity with stop = 1: all 11 floats 0; a velocity again restarts at the COM."""
    ctx = context(GT, com=(0.01, 0.0, 0.0, 0.0), command=WalkCommand.velocity(0.3, 0.0, 0.2))
    for _ in range(5):
        step(GT, ctx)
    assert GT.commanded_body(ctx)[2] and body_state(ctx)[0] > 0.01
    fix(GT, ctx, walk_command=list(off))
    step(GT, ctx)
    assert body_state(ctx) == [0.0] * 11
    assert GT.commanded_body(ctx) == (Pose2(0.0, 0.0, 0.0), Pose2(0.0, 0.0, 0.0), False)
    step(GT, ctx)
    assert body_state(ctx) == [0.0] * 11
    fix(GT, ctx, walk_command=list(WalkCommand.velocity(0.3, 0.0, 0.2)), com_state=(0.02, -0.004, 0.0, 0.0))
    step(GT, ctx)
    # Restarted, not resumed: at the COM, facing the feet (yaw 0); the body frame is at the origin.
    assert body_state(ctx) == pytest.approx([0.02, -0.004, 0.0, 0.0, 0.0, 0.0, 1.0, -0.004, 0.3, 0.0, 0.2],
                                            abs=1e-15)


def test_commanded_body_is_not_kept_without_catch_up():
    """catch_up=False: the commanded body stays inactive (all 11 floats 0) under a velocity command."""
    gt = make(catch_up=False)
    ctx = context(gt, com=(0.01, 0.0, 0.0, 0.0), command=WalkCommand.velocity(0.3))
    for _ in range(3):
        step(gt, ctx)
    assert body_state(ctx) == [0.0] * 11


OLD = WalkCommand.velocity(0.2, 0.0, 0.1)


@pytest.mark.parametrize("psi", [0.0, 0.5, -2.8])
@pytest.mark.parametrize("new", [WalkCommand.velocity(0.25, 0.0, 0.1), WalkCommand.velocity(0.2, 0.03, 0.1),
                                 WalkCommand.velocity(0.2, 0.0, -0.2)])
def test_commanded_body_restarts_at_the_com_when_the_velocity_command_changes(psi, new):
    """A new (vx, vy, wz): restart at (COM, feet heading), lag 0, last_w the COM's w now; the same command: advances."""
    o = np.array([-0.4, 0.7])
    left, right = posed(o, psi, 0.0, FY), posed(o, psi, 0.0, -FY)
    g0 = gait(left=(*left, psi + 0.3), right=(*right, psi - 0.1))  # splayed: the feet face psi + 0.1
    com = posed(o, psi, 0.03, -0.012)
    b = posed(left, psi + 0.3, 0.0, -FY)  # the body frame: half the stance width right of the left pivot
    w = heading_uw(psi + 0.3, b, com)[1]
    old = [*posed(o, psi, 0.2, 0.05), psi + 0.4, 0.05, -0.02, 0.1, 1.0, 0.02, *velocity_of(OLD)]
    ctx = context(GT, g0, com=(*com, 0.0, 0.0), des=tuple(o), command=new)
    ctx.SetDiscreteState(BODY, old)
    assert step(GT, ctx).phase == DOUBLE
    start = [*com, psi + 0.1]
    assert body_state(ctx) == pytest.approx([*start, 0.0, 0.0, 0.0, 1.0, w, *velocity_of(new)], abs=1e-15)
    step(GT, ctx)  # the same command again: it advances from the new start
    body, lag, active = GT.commanded_body(ctx)
    assert active and tuple(lag) == (0.0, 0.0, 0.0)
    assert tuple(body) == pytest.approx(tuple(advance_commanded_body(Pose2(*start), new, T)), abs=1e-15)
    assert body_state(ctx)[7:] == pytest.approx([w, *velocity_of(new)], abs=1e-15)
    # The old command unchanged (the COM elsewhere): no restart, the stored pose advances, lag and last_w kept.
    ctx = context(GT, g0, com=(*com, 0.0, 0.0), des=tuple(o), command=OLD)
    ctx.SetDiscreteState(BODY, old)
    step(GT, ctx)
    advanced = advance_commanded_body(Pose2(*old[0:3]), OLD, T)
    assert body_state(ctx) == pytest.approx([*advanced, *old[3:]], abs=1e-15)


def test_commanded_body_restart_on_a_new_command_wins_over_a_touchdown():
    """A touchdown on the tick the command changes: no lag is taken, the commanded body restarts at the COM."""
    psi, o = 0.5, np.array([0.2, 0.1])
    g, _, land = touching_down(o, psi)
    com = posed(o, psi, 0.06, 0.01)
    ctx = context(GT, g, com=(*com, 0.2, 0.0), feet=[*posed(o, psi, 0.0, FY), *land], yaws=[psi, psi],
                  command=WalkCommand.velocity(0.25, 0.0, 0.1), t=0.3)
    ctx.SetDiscreteState(BODY, [*posed(o, psi, 0.3, 0.0), psi + 0.2, 0.02, 0.0, 0.05, 1.0, 0.0, *velocity_of(OLD)])
    g2 = step(GT, ctx)
    assert g2.phase == DOUBLE and g2.pivot_foot == RIGHT
    # The new body frame is 0.1 ahead of o facing psi: the COM is 4 cm behind it and 1 cm left.
    assert body_state(ctx) == pytest.approx([*com, psi, 0.0, 0.0, 0.0, 1.0, 0.01, 0.25, 0.0, 0.1], abs=1e-15)


@pytest.mark.parametrize("commanded, expected_lag", [
    ((0.08, 0.005, 0.02), None),  # within the caps: the lag is the commanded body's offset from the walk
    ((0.6, -0.3, 0.9), (LIMITS.max_stride_change_m, -LIMITS.max_stride_change_m, LIMITS.max_yaw_rad)),  # capped
])
def test_commanded_body_lag_is_taken_at_the_touchdown_and_used_by_the_next_plan(commanded, expected_lag):
    """vy = 0: lag = capped_lag(body frame at the COM's u, advanced body), pulled back to it; the next plan uses it."""
    vel = WalkCommand.velocity(0.25, 0.0, 0.1)
    g, _ = lifted_right()  # right foot swinging to (0.1, -FY, 0)
    ctx = context(GT, g, com=(0.06, 0.01, 0.2, 0.0), feet=[0.0, FY, g.landing_x, g.landing_y],
                  yaws=[0.0, g.landing_yaw], command=vel, t=0.3)
    ctx.SetDiscreteState(BODY, [*commanded, 0.0, 0.0, 0.0, 1.0, 0.02, *velocity_of(vel)])  # last_w ignored: vy = 0
    g2 = step(GT, ctx)
    assert g2.phase == DOUBLE and g2.pivot_foot == RIGHT
    advanced = advance_commanded_body(Pose2(*commanded), vel, T)
    b = body_frame(g2.foot_pose(RIGHT), False, LIMITS.stance_width_m)  # (0.1, 0, 0): beside the new pivot
    assert tuple(b) == pytest.approx((0.1, 0.0, 0.0), abs=1e-15)
    here = Pose2(0.06, 0.0, 0.0)  # the COM's forward position on the body frame's axis; heading 0
    body, got_lag, active = GT.commanded_body(ctx)
    assert active
    assert tuple(got_lag) == pytest.approx(tuple(capped_lag(here, advanced, LIMITS)), abs=1e-15)
    if expected_lag is None:
        assert tuple(got_lag) == pytest.approx((advanced.x - 0.06, advanced.y, advanced.yaw), abs=1e-15)
        assert tuple(body) == pytest.approx(tuple(advanced), abs=1e-15)  # nothing to pull back
    else:
        assert tuple(got_lag) == pytest.approx(expected_lag, abs=1e-15)
        assert tuple(body) == pytest.approx(tuple(compose(here, *expected_lag)), abs=1e-15)  # pulled back
    assert body_state(ctx)[6:] == pytest.approx([1.0, 0.01, *velocity_of(vel)], abs=1e-15)  # last_w: the COM's w
    # The next lift-off (desired ZMP in the new pivot sole) plans with that lag.
    fix(GT, ctx, desired_zmp=[g2.right_x, g2.right_y], filtered_foot_positions=[0.0, FY, g2.right_x, g2.right_y],
        filtered_foot_yaws=[0.0, g2.right_yaw])
    g3 = step(GT, ctx)
    assert g3.phase == SINGLE and g3.kicking_foot == LEFT
    assert GT.commanded_body(ctx)[1] == got_lag  # kept until the next touchdown
    plan = plan_step(g2.foot_pose(RIGHT), g2.foot_pose(LEFT), True, vel, g2.last_step_s, LIMITS, SOLE, got_lag)
    assert plan != plan_step(g2.foot_pose(RIGHT), g2.foot_pose(LEFT), True, vel, g2.last_step_s, LIMITS, SOLE)
    land = plan.landing_pose(g2.foot_pose(RIGHT))
    np.testing.assert_allclose([g3.landing_x, g3.landing_y, g3.landing_yaw], list(land), atol=1e-15)


@pytest.mark.parametrize("psi", [0.0, 0.5, -2.8])
@pytest.mark.parametrize("vy", [0.0, 0.04, -0.04])
@pytest.mark.parametrize("across", [-0.02, -0.3])  # the commanded body's offset across o: within / beyond the cap
def test_commanded_body_lateral_lag_uses_the_mean_com_offset_only_when_walking_sideways(psi, vy, across):
    """At a touchdown the walk's w is the mean of the COM's w now and at the last touchdown if vy != 0, else 0."""
    o = np.array([0.2, 0.1])
    g, _, land = touching_down(o, psi)
    vel = WalkCommand.velocity(0.25, vy, 0.1)
    w_now, w_last = 0.01, -0.03  # the COM's offsets across the body frame (0.1 ahead of o) now and at the last one
    com = posed(o, psi, 0.06, w_now)
    ctx = context(GT, g, com=(*com, 0.2, 0.0), feet=[*posed(o, psi, 0.0, FY), *land], yaws=[psi, psi],
                  command=vel, t=0.3)
    commanded = Pose2(*posed(o, psi, 0.09, across), psi + 0.05)
    ctx.SetDiscreteState(BODY, [*commanded, 0.0, 0.0, 0.0, 1.0, w_last, *velocity_of(vel)])
    g2 = step(GT, ctx)
    assert g2.phase == DOUBLE and g2.pivot_foot == RIGHT
    here_w = 0.5 * (w_now + w_last) if vy != 0.0 else 0.0  # -1 cm sideways; the body frame's axis otherwise
    here = posed(o, psi, 0.06, here_w)
    advanced = advance_commanded_body(commanded, vel, T)
    u, w = heading_uw(psi, here, advanced[0:2])
    cap = LIMITS.max_stride_change_m
    expected_lag = (u, max(-cap, min(cap, w)), advanced.yaw - psi)
    assert abs(u) < cap and abs(advanced.yaw - psi) < LIMITS.max_yaw_rad
    assert (abs(w) < cap) == (across == -0.02)
    body, lag, active = GT.commanded_body(ctx)
    assert active
    assert tuple(lag) == pytest.approx(expected_lag, abs=1e-14)
    # Pulled back to the walk + lag (no pull within the cap), facing the feet's heading + the yaw lag.
    pulled = posed(here, psi, expected_lag[0], expected_lag[1])
    assert tuple(body) == pytest.approx((*pulled, psi + expected_lag[2]), abs=1e-14)
    if across == -0.02:
        assert tuple(body) == pytest.approx(tuple(advanced), abs=1e-14)
    assert body_state(ctx)[6:] == pytest.approx([1.0, w_now, *velocity_of(vel)], abs=1e-15)  # last_w = w now


# ------------------------------------------------------------------------ (b) blend_short_steps
def short_step(psi, sw=0.0):
    """Single support on the left pivot (facing psi): a 2 cm step, its reference inside the pivot sole."""
    g0, left, right = stance((0.0, -FY), psi)
    su = 0.02
    ref = left + R * rot(psi) @ np.array([su, sw])
    landing = posed(left, psi, su, -2.0 * FY + sw)
    g = g0._replace(phase=SINGLE, stage=WALKING, ref_x=ref[0], ref_y=ref[1], kick0_x=right[0], kick0_y=right[1],
                    kick0_yaw=psi, landing_x=landing[0], landing_y=landing[1], landing_yaw=psi, stride_u=su,
                    stride_w=sw)
    return g, left, right, landing


@pytest.mark.parametrize("psi", [0.0, 0.7])
@pytest.mark.parametrize("sw", [0.0, 0.01])
def test_blend_short_steps_moves_the_reference_toward_the_landing(psi, sw):
    """A short step: the default keeps ref; blend_short_steps gives to_world(pivot, r s_u, (1 - theta) r s_w +
    theta w_landing) with theta the swing's progress."""
    g, left, right, landing = short_step(psi, sw)
    assert inside_edges(rotated_sole_edges(*left, psi, *SOLE), g.ref_x, g.ref_y)  # a short step
    blend = make(blend_short_steps=True)
    w_landing = -2.0 * FY + sw
    for theta in (0.0, 0.3, 0.5, 0.9):
        foot = right + theta * (landing - right)
        ctx = context(GT, g, feet=[*left, *foot], yaws=[psi, psi])
        assert GT.progress(g, (*foot, psi), 0.0) == pytest.approx(theta, abs=1e-12)
        np.testing.assert_allclose(GT.reference_com_output.Eval(ctx), [g.ref_x, g.ref_y], rtol=0, atol=0)
        ctx = context(blend, g, feet=[*left, *foot], yaws=[psi, psi])
        expected = left + rot(psi) @ np.array([R * 0.02, (1.0 - theta) * R * sw + theta * w_landing])
        np.testing.assert_allclose(blend.reference_com_output.Eval(ctx), expected, rtol=0, atol=1e-15)
    # Halfway along a straight short step the reference is halfway across to the landing foot.
    ctx = context(blend, g, feet=[*left, *(0.5 * (right + landing))], yaws=[psi, psi])
    if sw == 0.0:
        np.testing.assert_allclose(blend.reference_com_output.Eval(ctx), posed(left, psi, R * 0.02, -FY), atol=1e-15)


def test_blend_short_steps_leaves_long_steps_and_double_support_alone():
    """A long step blends either way (the same reference); in double support reference_com is the state's."""
    blend = make(blend_short_steps=True)
    g, _ = lifted_right()
    for frac in (0.0, 0.5, 0.8):
        feet = [0.0, FY, frac * g.landing_x, -FY]
        np.testing.assert_array_equal(blend.reference_com_output.Eval(context(blend, g, feet=feet)),
                                      GT.reference_com_output.Eval(context(GT, g, feet=feet)))
    d = g._replace(phase=DOUBLE)
    ctx = context(blend, d, feet=[0.0, FY, 0.05, -FY])
    np.testing.assert_array_equal(blend.reference_com_output.Eval(ctx), [d.ref_x, d.ref_y])


# ------------------------------------------------------------------------ (c) min_swing_s
def test_min_swing_holds_theta_to_the_elapsed_fraction():
    """progress(g, foot, t) = min(eq. 10's theta, (t - liftoff_t) / min_swing_s); 0 before the lift-off."""
    gt = make(min_swing_s=0.2)
    g, _ = lifted_right(t=0.1)
    assert g.liftoff_t == 0.1
    at_landing = g.landing_pose
    half = Pose2(0.5 * (g.kick0_x + g.landing_x), 0.5 * (g.kick0_y + g.landing_y), 0.0)
    for t, full, halfway in ((0.1, 0.0, 0.0), (0.15, 0.25, 0.25), (0.14, 0.2, 0.2), (0.2, 0.5, 0.5),
                             (0.25, 0.75, 0.5), (0.3 + 1e-9, 1.0, 0.5), (0.9, 1.0, 0.5), (0.05, 0.0, 0.0)):
        assert gt.progress(g, at_landing, t) == pytest.approx(full, abs=1e-9), t
        assert gt.progress(g, half, t) == pytest.approx(halfway, abs=1e-9), t
    assert GT.progress(g, at_landing, 0.1) == 1.0  # no minimum swing: eq. (10) alone
    assert GT.progress(g, half, 0.1) == pytest.approx(0.5, abs=1e-12)


def test_min_swing_delays_the_touchdown_until_it_has_passed():
    """A foot at its landing pose: no touchdown before liftoff_t + min_swing_s (the state stays), touchdown after."""
    gt = make(min_swing_s=0.2)
    g, _ = lifted_right(t=0.1)
    feet, yaws = [0.0, FY, g.landing_x, g.landing_y], [0.0, g.landing_yaw]
    for t in (0.1, 0.2, 0.29, 0.2999):
        ctx = context(gt, g, feet=feet, yaws=yaws, t=t)
        assert gt.touchdown_output.Eval(ctx)[0] == 0.0, t
        g2 = step(gt, ctx)
        assert g2.phase == SINGLE and g2.steps_done == 0, t
        assert (g2.landing_x, g2.landing_y, g2.landing_yaw) == pytest.approx(
            (g.landing_x, g.landing_y, g.landing_yaw), abs=1e-15)
    ctx = context(gt, g, feet=feet, yaws=yaws, t=0.3001)
    assert gt.touchdown_output.Eval(ctx)[0] == 1.0
    g2 = step(gt, ctx)
    assert g2.phase == DOUBLE and g2.pivot_foot == RIGHT and g2.steps_done == 1 and g2.t_touchdown == 0.3001
    # Without the minimum the same foot lands at once.
    assert GT.touchdown_output.Eval(context(GT, g, feet=feet, yaws=yaws, t=0.1))[0] == 1.0


def test_min_swing_also_holds_a_touchdown_on_contact():
    """With foot_contact the touchdown waits for theta (held by the clock) >= contact_touchdown_theta too."""
    gt = make(min_swing_s=0.2, contact_touchdown_theta=0.8)
    g, _ = lifted_right(t=0.1)
    feet, yaws = [0.0, FY, g.landing_x, g.landing_y], [0.0, g.landing_yaw]
    for t, lands in ((0.2, False), (0.25, False), (0.27, True)):  # theta 0.5, 0.75, 0.85
        ctx = context(gt, g, feet=feet, yaws=yaws, t=t)
        fix(gt, ctx, foot_contact=(1, 1))
        assert gt.touchdown_output.Eval(ctx)[0] == float(lands), t


# ------------------------------------------------------------------------ (d) the touchdown's yaw
@pytest.mark.parametrize("theta", [0.85, 0.95])
def test_touchdown_on_contact_keeps_the_filtered_yaw(theta):
    """foot_contact with the kicking foot grounded at theta in [contact_touchdown_theta, 1): the foot stands
    where it is with its filtered yaw (not the landing's), and heading becomes that yaw."""
    gt = make(contact_touchdown_theta=0.8)
    g, _ = lifted_right(TURN)
    assert abs(g.landing_yaw) > 0.1 and g.kick0_yaw == 0.0
    k0, land = np.array(g.kick0_pose), np.array(g.landing_pose)
    foot = k0 + theta * (land - k0)  # x, y and yaw a fraction theta of the way
    ctx = context(gt, g, feet=[0.0, FY, foot[0], foot[1]], yaws=[0.0, foot[2]])
    assert gt.progress(g, tuple(foot), 0.0) == pytest.approx(theta, abs=1e-12)
    assert gt.touchdown_output.Eval(ctx)[0] == 0.0
    fix(gt, ctx, foot_contact=(1, 0))  # only the pivot on the ground: no touchdown
    assert gt.touchdown_output.Eval(ctx)[0] == 0.0
    assert step(gt, ctx).phase == SINGLE
    ctx = context(gt, g, feet=[0.0, FY, foot[0], foot[1]], yaws=[0.0, foot[2]])
    fix(gt, ctx, foot_contact=(0, 1))  # the kicking (right) foot grounded
    assert gt.touchdown_output.Eval(ctx)[0] == 1.0
    g2 = step(gt, ctx)
    assert g2.phase == DOUBLE and g2.pivot_foot == RIGHT and g2.steps_done == 1
    assert (g2.right_x, g2.right_y) == pytest.approx((foot[0], foot[1]), abs=1e-15)
    assert g2.right_yaw == pytest.approx(theta * g.landing_yaw, abs=1e-15)
    assert g2.right_yaw != pytest.approx(g.landing_yaw, abs=1e-6)
    assert gt.heading_output.Eval(ctx)[0] == g2.right_yaw
    np.testing.assert_allclose(gt.support_output.Eval(ctx)[6:8], [0.0, g2.right_yaw], atol=0)


def test_touchdown_at_theta_one_stands_at_the_landing_yaw_even_on_contact():
    """theta = 1 (the foot overshot the turn by 5 %), kicking foot in contact: it stands with the landing yaw."""
    gt = make(contact_touchdown_theta=0.8)
    g, _ = lifted_right(TURN)
    ctx = context(gt, g, feet=[0.0, FY, g.landing_x, g.landing_y], yaws=[0.0, 1.05 * g.landing_yaw])
    fix(gt, ctx, foot_contact=(1, 1))
    assert gt.progress(g, (g.landing_x, g.landing_y, 1.05 * g.landing_yaw), 0.0) == 1.0
    g2 = step(gt, ctx)
    assert g2.phase == DOUBLE and g2.pivot_foot == RIGHT
    assert g2.right_yaw == g.landing_yaw
    assert gt.heading_output.Eval(ctx)[0] == g.landing_yaw


# ------------------------------------------------------------------------ (e) liftoff_capture_margin_m
MARGIN, OMEGA = 0.005, 5.0


@pytest.mark.parametrize("psi", [0.0, 0.6])
@pytest.mark.parametrize("cu, cw, vu, vw, lifts", [
    (0.0, 0.0, 0.0, 0.0, False),     # capture point 4.5 cm from the pivot's centre line: beyond 3.5 + 0.5 cm
    (0.0, 0.004, 0.0, 0.0, False),   # 4.1 cm
    (0.0, 0.006, 0.0, 0.0, True),    # 3.9 cm: within
    (0.0, 0.0, 0.0, 0.03, True),     # moving toward the pivot: 0.03 / omega = 6 mm -> 3.9 cm
    (0.0, 0.02, 0.0, -0.1, False),   # 2 cm there but moving away: capture point at 0 -> 4.5 cm
    (0.0, 0.006, 1.0, 0.0, True),    # far ahead along the heading: only the lateral distance counts
    (0.0, 0.09, 0.0, 0.0, False),    # beyond the pivot on its outside: 4.5 cm
    (0.0, 0.084, 0.0, 0.0, True),    # 3.9 cm outside
])
def test_liftoff_waits_for_the_capture_point_within_the_margin(psi, cu, cw, vu, vw, lifts):
    """margin >= 0: the kicking foot lifts only when |w| of x + xdot / omega in the pivot's frame is within
    side_m + margin, besides the desired ZMP inside the pivot sole."""
    gt = make(liftoff_capture_margin_m=MARGIN, omega=OMEGA)
    o = np.array([0.1, 0.2])
    g0, left, right = stance(o, psi, stage=0.0)
    com = posed(o, psi, cu, cw)
    vel = rot(psi) @ np.array([vu, vw])
    command = WalkCommand.goal(*posed(o, psi, 1.0, 0.0), psi)
    des = posed(left, psi, 0.005, -0.01)  # inside the pivot sole: the paper's rule holds
    cp_w = (cw + vw / OMEGA) - FY  # the capture point across the left pivot
    assert (abs(cp_w) <= SIDE + MARGIN) == lifts
    ctx = context(gt, g0, com=(*com, *vel), des=tuple(des), command=command)
    g = step(gt, ctx)
    assert (g.phase == SINGLE) == lifts
    assert g.stage == WALKING
    # The default (negative: off) lifts on the desired ZMP alone.
    assert step(GT, context(GT, g0, com=(*com, *vel), des=tuple(des), command=command)).phase == SINGLE


def test_liftoff_follows_once_the_capture_point_comes_within():
    """Held in double support while the capture point is outside; the tick it comes within the margin, lift-off."""
    gt = make(liftoff_capture_margin_m=0.0, omega=OMEGA)
    ctx = context(gt, com=(0.0, 0.0, 0.0, 0.0), des=(0.0, FY), command=AHEAD)
    for y in (0.0, 0.005, 0.0099):
        fix(gt, ctx, com_state=(0.0, y, 0.0, 0.0))
        assert step(gt, ctx).phase == DOUBLE, y
    fix(gt, ctx, com_state=(0.0, 0.0, 0.0, 0.05))  # capture point at 1 cm: exactly on the sole's edge
    g = step(gt, ctx)
    assert g.phase == SINGLE and g.kicking_foot == RIGHT
    assert (g.kick0_x, g.kick0_y) == (0.0, -FY)


def test_liftoff_capture_condition_needs_the_desired_zmp_too():
    """The capture point within the margin does not lift the foot while the desired ZMP is outside the pivot sole."""
    gt = make(liftoff_capture_margin_m=0.01, omega=OMEGA)
    g = step(gt, context(gt, com=(0.0, FY, 0.0, 0.0), des=(0.0, 0.0), command=AHEAD))
    assert g.phase == DOUBLE and g.stage == WALKING
    assert state(context(gt)).phase == DOUBLE
