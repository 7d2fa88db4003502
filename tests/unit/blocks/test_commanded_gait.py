"""simreg_drake.blocks.commanded_gait: CommandedGaitTransition, the gait transition of walk-anywhere (rules 1-8)."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from simreg_drake.blocks.commanded_gait import CommandedGaitTransition, continuous_yaw, reference_stride
from simreg_drake.config import WalkAnywhereConfig, WalkConfig
from simreg_drake.core.command import WALK_COMMAND_SIZE, WalkCommand, plan_step
from simreg_drake.core.gait import (DOUBLE, GAIT_STATE_SIZE, LEFT, RIGHT, SETTLED, SINGLE, STOPPING, SUPPORT_SIZE,
                                    WALKING, GaitState, Support)
from tests.helpers.systems import check_pure_and_side_by_side, feedthrough, fix, ports, update_once

CFG = WalkConfig(walk_anywhere=WalkAnywhereConfig(enabled=True)).validate()
LIMITS = CFG.step_limits()
SOLE = CFG.sole
FY = CFG.foot_y_m
R = CFG.r
TOE, HEEL, SIDE = CFG.sole_toe_m, CFG.sole_heel_m, CFG.sole_side_m
FEET0 = [0.0, FY, 0.0, -FY]
AHEAD = WalkCommand.goal(1.0, 0.0, 0.0)
TURN = WalkCommand.goal(0.0, 0.0, math.pi)


def make_commanded(config=CFG, contact_touchdown_theta=1.0, initial_com_m=None):
    """The CommandedGaitTransition of a config, as add_walking_controller builds it."""
    c = config
    return CommandedGaitTransition(
        sole=c.sole, r=c.r, limits=c.step_limits(), initial_feet=c.initial_feet,
        initial_com_m=c.initial_com_m if initial_com_m is None else initial_com_m,
        first_swing_foot=c.first_swing_foot, settle_speed_mps=c.settle_speed_mps, period_s=c.control_period_s,
        contact_touchdown_theta=contact_touchdown_theta, replan_before_theta=c.walk_anywhere.replan_before_theta)


GT = make_commanded()


def rot(yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


def posed(origin, yaw, u, w):
    """The world point (u forward, w leftward) of the frame at ``origin`` turned by ``yaw`` (by hand)."""
    return np.asarray(origin, float) + rot(yaw) @ np.array([u, w])


def gait(phase=DOUBLE, pivot=LEFT, left=(0.0, FY, 0.0), right=(0.0, -FY, 0.0), stage=WALKING, ref=(0.0, 0.0),
         **fields) -> GaitState:
    """A commanded gait state: feet as poses (x, y, yaw)."""
    return GaitState(phase=phase, pivot=float(pivot), left_x=left[0], left_y=left[1], right_x=right[0],
                     right_y=right[1], kick0_x=0.0, kick0_y=0.0, radius=0.0, steps_done=0.0, stage=stage,
                     ref_x=ref[0], ref_y=ref[1], commanded=1.0, left_yaw=left[2], right_yaw=right[2])._replace(
                         **fields)


def context(gt=GT, g=None, com=(0, 0, 0, 0), des=(0.0, 0.0), feet=None, yaws=None, command=AHEAD, t=0.0):
    """A context with every input fixed; the filtered feet default to the gait state's standing poses."""
    ctx = gt.CreateDefaultContext()
    if g is not None:
        gt.set_gait_state(ctx, g)
    s = state(ctx)
    if feet is None:
        feet = [s.left_x, s.left_y, s.right_x, s.right_y]
    if yaws is None:
        yaws = [s.left_yaw, s.right_yaw]
    fix(gt, ctx, com_state=com, desired_zmp=des, simulated_zmp=des, filtered_foot_positions=feet,
        filtered_foot_yaws=yaws, walk_command=list(command))
    ctx.SetTime(t)
    return ctx


def state(ctx) -> GaitState:
    return GaitState(*ctx.get_discrete_state(0).CopyToVector().tolist())


def step(gt, ctx) -> GaitState:
    return GaitState(*update_once(gt, ctx).tolist())


def planned(g: GaitState, command, kicking=None):
    """plan_step for the gait state's pivot and kicking foot (its standing pose unless given)."""
    p = g.pivot_foot
    k = 1 - p
    return plan_step(g.foot_pose(p), g.foot_pose(k) if kicking is None else kicking, k == LEFT, command,
                     g.last_step_s, LIMITS, SOLE)


def lifted_right(command=AHEAD, t=0.0):
    """The state right after the right foot's lift-off from the initial stance for ``command``, and its plan."""
    ctx = context(des=(0.0, FY), command=command, t=t)
    return step(GT, ctx), planned(state(context()), command)


def test_commanded_gait_ports_and_sizes():
    """Seven inputs (walk_command 8, filtered_foot_yaws 2) -> gait_state, reference_com, support, touchdown,
    zmp_reset, heading (1)."""
    assert WALK_COMMAND_SIZE == 8
    assert ports(GT) == (
        [("com_state", 4), ("desired_zmp", 2), ("simulated_zmp", 2), ("filtered_foot_positions", 4),
         ("filtered_foot_yaws", 2), ("walk_command", 8), ("foot_contact", 2)],
        [("gait_state", GAIT_STATE_SIZE), ("reference_com", 2), ("support", SUPPORT_SIZE), ("touchdown", 1),
         ("zmp_reset", 2), ("heading", 1)])
    assert GT.walk_command_input is GT.GetInputPort("walk_command")
    assert GT.heading_output is GT.GetOutputPort("heading")


def test_commanded_gait_feedthrough():
    """State outputs and heading: none; reference_com from the feet; touchdown from all but simulated_zmp;
    zmp_reset from desired_zmp."""
    feet = ("filtered_foot_positions", "filtered_foot_yaws", "foot_contact")
    for (i, o), v in feedthrough(GT).items():
        if o == "touchdown":
            expected = i != "simulated_zmp"
        elif o == "reference_com":
            expected = i in feet
        elif o == "zmp_reset":
            expected = i == "desired_zmp"
        else:
            expected = False
        assert v == expected, (i, o)


def test_commanded_gait_initial_state():
    """Initially commanded, double support, settled, the reference on the initial COM, both yaws 0."""
    gt = make_commanded(initial_com_m=(0.01, -0.002))
    ctx = context(gt, command=WalkCommand.stand())
    g = state(ctx)
    assert g == gt.initial_gait_state()
    assert g.commanded == 1.0 and g.phase == DOUBLE and g.stage == SETTLED and g.pivot_foot == LEFT
    assert (g.left_yaw, g.right_yaw, g.kick0_yaw, g.landing_yaw) == (0.0, 0.0, 0.0, 0.0)
    assert (g.steps_done, g.last_step_s) == (0.0, 0.0)
    np.testing.assert_array_equal([g.left_x, g.left_y, g.right_x, g.right_y], FEET0)
    np.testing.assert_array_equal(gt.reference_com_output.Eval(ctx), [0.01, -0.002])
    np.testing.assert_array_equal(gt.support_output.Eval(ctx), list(Support(0.0, FY, 0.0, -FY, 1.0, 1.0, 0.0, 0.0)))
    np.testing.assert_array_equal(gt.gait_state_output.Eval(ctx), list(g))
    assert gt.heading_output.Eval(ctx)[0] == 0.0
    assert gt.touchdown_output.Eval(ctx)[0] == 0.0
    right_first = make_commanded(WalkConfig(first_swing_foot="left").validate())
    assert state(context(right_first)).pivot_foot == RIGHT


@pytest.mark.parametrize("psi", [0.0, 0.4, -2.5])
def test_commanded_gait_double_support_reference_is_realigned_eq11(psi):
    """Goal ahead, desired ZMP outside the pivot sole: WALKING, ref = p_S + r R(yaw_S) s, no lift-off."""
    o = np.array([0.2, -0.1])
    left, right = posed(o, psi, 0.0, FY), posed(o, psi, 0.0, -FY)
    g0 = gait(left=(*left, psi), right=(*right, psi), stage=SETTLED)
    goal = posed(o, psi, 1.0, 0.0)
    command = WalkCommand.goal(goal[0], goal[1], psi)
    ctx = context(g=g0, des=tuple(o), command=command)  # the feet midpoint: outside the pivot sole
    g = step(GT, ctx)
    plan = planned(g0, command)
    assert plan.step == 1.0 and plan.stride_u_m > 0.0
    su, sw = plan.stride_u_m, plan.stride_w_m  # a forward step: nothing dropped
    expected = left + R * rot(psi) @ np.array([su, sw])
    assert g.stage == WALKING and g.phase == DOUBLE and g.steps_done == 0
    np.testing.assert_allclose([g.ref_x, g.ref_y], expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(GT.reference_com_output.Eval(ctx), expected, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(GT.support_output.Eval(ctx)[4:6], [1.0, 1.0])
    if psi == 0.0:  # the paper's frame: ref = (x_S + r s, y_S) with the plan's first stride
        np.testing.assert_allclose([g.ref_x, g.ref_y], [o[0] + R * LIMITS.max_stride_change_m, o[1] + FY],
                                   atol=1e-15)
    # The same inputs again: the state stays (no lift-off while the desired ZMP is outside).
    assert step(GT, ctx) == g


def test_commanded_gait_leading_side_step_reference_drops_the_lateral_part():
    """A goal to the right: the right foot leads, so eq. (11)'s s_w is dropped from the reference."""
    command = WalkCommand.goal(0.0, -0.3, 0.0)
    g0 = GT.initial_gait_state()
    plan = planned(g0, command)
    assert plan.step == 1.0 and plan.stride_w_m < 0.0  # the kicking (right) foot leads
    g = step(GT, context(command=command))
    np.testing.assert_allclose([g.ref_x, g.ref_y], [R * plan.stride_u_m, FY], atol=1e-15)


@pytest.mark.parametrize("psi", [0.0, 0.3])
def test_commanded_gait_liftoff_stores_kick0_and_the_planned_landing(psi):
    """Desired ZMP inside the pivot sole: SINGLE, kick0 = the kicking foot's pose, landing = plan.landing_pose."""
    left, right = posed((0.0, 0.0), psi, 0.0, FY), posed((0.0, 0.0), psi, 0.0, -FY)
    g0 = gait(left=(*left, psi), right=(*right, psi), stage=SETTLED)
    goal = posed((0.0, 0.0), psi, 1.0, 0.0)
    command = WalkCommand.goal(goal[0], goal[1], psi)
    des = posed(left, psi, 0.01, -SIDE + 1e-4)  # just inside the turned pivot sole
    ctx = context(g=g0, des=tuple(des), command=command, t=0.25)
    g = step(GT, ctx)
    plan = planned(g0, command)
    land = plan.landing_pose(g0.foot_pose(LEFT))
    assert g.phase == SINGLE and g.pivot_foot == LEFT and g.stage == WALKING and g.steps_done == 0
    np.testing.assert_allclose([g.kick0_x, g.kick0_y, g.kick0_yaw], [*right, psi], atol=1e-15)
    np.testing.assert_allclose([g.landing_x, g.landing_y, g.landing_yaw], list(land), atol=1e-15)
    np.testing.assert_allclose([g.stride_u, g.stride_w], reference_stride(plan.stride_u_m, plan.stride_w_m, False),
                               atol=1e-15)
    np.testing.assert_allclose([g.ref_x, g.ref_y], left + R * rot(psi) @ np.array([g.stride_u, g.stride_w]),
                               atol=1e-15)
    assert g.liftoff_t == 0.25
    assert g.t_touchdown == pytest.approx(0.25 - LIMITS.nominal_step_s, abs=1e-15)  # the first step: nominal
    np.testing.assert_array_equal(GT.support_output.Eval(ctx), list(Support(*left, *right, 1.0, 0.0, psi, psi)))
    assert GT.touchdown_output.Eval(ctx)[0] == 0.0  # the foot is still at p_K0: theta = 0


def test_commanded_gait_no_liftoff_without_a_step():
    """A stand command with the desired ZMP inside the pivot sole: no lift-off (the stop has no step)."""
    g = step(GT, context(des=(0.0, FY), command=WalkCommand.stand()))
    assert g.phase == DOUBLE and g.stage == SETTLED


def test_commanded_gait_single_support_reference_blends_across():
    """A long step (reference outside the pivot sole): ref = to_world(pivot, r s_u, (1 - theta) r s_w + theta w_L)."""
    g, plan = lifted_right()
    assert (g.landing_x, g.landing_y) == pytest.approx((0.1, -FY), abs=1e-15)
    for frac in (0.0, 0.5, 0.8):
        ctx = context(g=g, feet=[0.0, FY, frac * g.landing_x, -FY])
        np.testing.assert_allclose(GT.reference_com_output.Eval(ctx),
                                   [R * g.stride_u, (1.0 - frac) * (FY + R * g.stride_w) + frac * -FY], atol=1e-15)


def test_commanded_gait_touchdown_at_the_landing_pose():
    """The filtered foot at the landing pose: touchdown 1; the update lands it, switches pivot, counts, times."""
    g, _ = lifted_right()
    landing = [g.landing_x, g.landing_y]
    ctx = context(g=g, feet=[0.0, FY, *landing], yaws=[0.0, g.landing_yaw], t=0.37)
    assert GT.touchdown_output.Eval(ctx)[0] == 1.0
    g2 = step(GT, ctx)
    assert g2.phase == DOUBLE and g2.pivot_foot == RIGHT and g2.steps_done == g.steps_done + 1
    assert g2.stage == WALKING
    np.testing.assert_allclose([g2.right_x, g2.right_y, g2.right_yaw], [*landing, g.landing_yaw], atol=1e-15)
    assert (g2.left_x, g2.left_y, g2.left_yaw) == (0.0, FY, 0.0)
    assert g2.last_step_s == pytest.approx(0.37 - g.t_touchdown, abs=1e-15)
    assert g2.t_touchdown == 0.37
    np.testing.assert_allclose(GT.support_output.Eval(ctx), [0.0, FY, *landing, 1.0, 1.0, 0.0, g.landing_yaw],
                               atol=1e-15)
    assert GT.heading_output.Eval(ctx)[0] == g2.right_yaw


def test_commanded_gait_no_touchdown_short_of_the_landing():
    """Short of the landing pose (theta < 1): touchdown 0 and, past the re-planning theta, the state stays."""
    g, _ = lifted_right()
    ctx = context(g=g, feet=[0.0, FY, 0.99 * g.landing_x, g.landing_y])
    assert GT.touchdown_output.Eval(ctx)[0] == 0.0
    assert step(GT, ctx) == g


def test_commanded_gait_turning_goal_lands_turned_and_heading_follows_the_pivot():
    """Goal (0, 0, 180 deg): the landing yaw is the plan's (not 0); after touchdown heading = the new pivot's yaw."""
    g, plan = lifted_right(TURN)
    assert plan.step == 1.0
    land = plan.landing_pose(GT.initial_gait_state().foot_pose(LEFT))
    assert g.landing_yaw != 0.0 and abs(g.landing_yaw) <= LIMITS.max_yaw_rad + 1e-12
    assert g.landing_yaw == pytest.approx(land.yaw, abs=1e-15)
    ctx = context(g=g, feet=[0.0, FY, g.landing_x, g.landing_y], yaws=[0.0, 0.0])
    assert GT.heading_output.Eval(ctx)[0] == 0.0  # the left pivot's
    assert GT.touchdown_output.Eval(ctx)[0] == 0.0  # at the landing point but not turned: theta < 1
    # Overshooting the turn by 5 % lands; the foot stands with the landing yaw, not the filtered one.
    ctx = context(g=g, feet=[0.0, FY, g.landing_x, g.landing_y], yaws=[0.0, 1.05 * g.landing_yaw])
    assert GT.touchdown_output.Eval(ctx)[0] == 1.0
    g2 = step(GT, ctx)
    assert g2.right_yaw == g.landing_yaw and g2.pivot_foot == RIGHT
    assert GT.heading_output.Eval(ctx)[0] == g.landing_yaw
    # Any pivot's yaw: heading reads the state.
    ctx = context(g=gait(left=(0.0, FY, 0.7), right=(0.0, -FY, -0.2), pivot=LEFT))
    assert GT.heading_output.Eval(ctx)[0] == 0.7
    ctx = context(g=gait(left=(0.0, FY, 0.7), right=(0.0, -FY, -0.2), pivot=RIGHT))
    assert GT.heading_output.Eval(ctx)[0] == -0.2


def test_commanded_gait_replans_the_landing_before_mid_swing():
    """Rule 3: a new command before theta = replan_before_theta moves the landing; after it, not."""
    g, _ = lifted_right(AHEAD)
    early = context(g=g, feet=[0.0, FY, 0.2 * g.landing_x, -FY], command=TURN)
    g2 = step(GT, early)
    plan = planned(g, TURN, kicking=g.kick0_pose)
    land = plan.landing_pose(g.foot_pose(LEFT))
    assert g2.phase == SINGLE
    np.testing.assert_allclose([g2.landing_x, g2.landing_y, g2.landing_yaw], list(land), atol=1e-15)
    assert g2.landing_yaw != g.landing_yaw
    late = context(g=g, feet=[0.0, FY, 0.6 * g.landing_x, -FY], command=TURN)
    assert step(GT, late) == g


def test_commanded_gait_stop_in_the_feet_heading_frame():
    """Stand in double support walking: STOPPING, ref = (feet midpoint along the heading, the pivot across it);
    SETTLED at the midpoint once the COM is slower than settle_speed; a step command walks again."""
    psi, o = 0.6, np.array([0.3, 0.2])
    left, right = posed(o, psi, 0.004, FY), posed(o, psi, 0.0, -FY)  # square within the 5 mm tolerance
    g0 = gait(pivot=RIGHT, left=(*left, psi), right=(*right, psi), stage=WALKING, ref=(0.5, 0.5),
              steps_done=3.0)
    stand = WalkCommand.stand()
    assert planned(g0, stand).step == 0.0
    ctx = context(g=g0, com=(*o, 0.3, 0.1), des=tuple(right), command=stand)
    g = step(GT, ctx)
    assert g.stage == STOPPING and g.phase == DOUBLE and g.steps_done == 3.0
    np.testing.assert_allclose([g.ref_x, g.ref_y], posed(o, psi, 0.002, -FY), atol=1e-15)
    np.testing.assert_allclose(GT.reference_com_output.Eval(ctx), posed(o, psi, 0.002, -FY), atol=1e-15)
    fix(GT, ctx, com_state=(*o, 0.04, 0.04))  # 0.057 m/s: still too fast
    assert step(GT, ctx) == g
    fix(GT, ctx, com_state=(*o, 0.03, -0.03))  # 0.042 m/s < 0.05
    g3 = step(GT, ctx)
    assert g3.stage == SETTLED and g3.phase == DOUBLE
    np.testing.assert_allclose([g3.ref_x, g3.ref_y], posed(o, psi, 0.002, 0.0), atol=1e-15)
    assert step(GT, ctx) == g3
    # A goal again: walking, eq. (11) from the pivot.
    fix(GT, ctx, walk_command=list(WalkCommand.goal(*posed(o, psi, 1.0, 0.0), psi)))
    assert step(GT, ctx).stage == WALKING


def test_commanded_gait_lands_on_contact_late_in_the_swing():
    """foot_contact [1, 1] lands the swinging foot once theta >= contact_touchdown_theta, where it touched."""
    gt = make_commanded(contact_touchdown_theta=0.8)
    g, _ = lifted_right()
    for frac, contact, lands in ((0.9, (1, 1), True), (0.9, (1, 0), False), (0.7, (1, 1), False)):
        x = frac * g.landing_x
        ctx = context(gt, g, feet=[0.0, FY, x, -FY])
        assert gt.touchdown_output.Eval(ctx)[0] == 0.0, frac  # not connected: theta < 1
        fix(gt, ctx, foot_contact=contact)
        assert gt.touchdown_output.Eval(ctx)[0] == float(lands), (frac, contact)
        g2 = step(gt, ctx)
        assert (g2.phase == DOUBLE) == lands
        if lands:
            assert (g2.right_x, g2.right_y, g2.right_yaw) == pytest.approx((x, -FY, g.landing_yaw), abs=1e-15)
            assert g2.pivot_foot == RIGHT and g2.steps_done == 1
    # The default (1.0): contact before theta = 1 does not land.
    ctx = context(GT, g, feet=[0.0, FY, 0.95 * g.landing_x, -FY])
    fix(GT, ctx, foot_contact=(1, 1))
    assert GT.touchdown_output.Eval(ctx)[0] == 0.0


def test_commanded_gait_zmp_reset_is_the_desired_zmp():
    """zmp_reset passes the desired ZMP through."""
    ctx = context(des=(0.013, -0.021))
    np.testing.assert_array_equal(GT.zmp_reset_output.Eval(ctx), [0.013, -0.021])


def test_commanded_gait_two_contexts_side_by_side():
    """Two contexts advanced alternately end as each alone; one's update leaves the other alone."""
    a = context(des=(0.0, FY))
    b = context(des=(0.0, FY), command=WalkCommand.stand())
    before = state(b)
    update_once(GT, a)
    assert state(a).phase == SINGLE and state(b) == before
    np.testing.assert_array_equal(GT.gait_state_output.Eval(b), list(before))
    assert GT.reference_com_output.Eval(b).tolist() == [0.0, 0.0]

    def lifting():
        return context(des=(0.0, FY), feet=[0.0, FY, 0.03, -FY])

    def turning():
        return context(des=(0.0, FY), command=TURN)
    check_pure_and_side_by_side(GT, lifting, turning, 0.01)


def test_commanded_gait_simulation_lifts_lands_and_lifts_the_other_foot():
    """Simulated alone: lift-off at once, touchdown when the foot input reaches the landing, then the left lifts."""
    sim = Simulator(GT)
    ctx = sim.get_mutable_context()
    fix(GT, ctx, com_state=(0, 0, 0, 0), desired_zmp=(0.0, FY), simulated_zmp=(0.0, FY), filtered_foot_positions=FEET0,
        filtered_foot_yaws=[0.0, 0.0], walk_command=list(AHEAD))
    sim.AdvanceTo(0.005)
    g = state(ctx)
    assert g.phase == SINGLE and g.steps_done == 0 and g.liftoff_t == 0.0
    landing = [g.landing_x, g.landing_y]
    fix(GT, ctx, filtered_foot_positions=[0.0, FY, *landing], desired_zmp=landing)
    sim.AdvanceTo(0.01)
    g2 = state(ctx)
    assert g2.steps_done == 1 and g2.pivot_foot == RIGHT
    assert 0.005 - 1e-12 <= g2.t_touchdown <= 0.006 + 1e-12
    assert g2.t_touchdown - g2.last_step_s == pytest.approx(-LIMITS.nominal_step_s, abs=1e-12)
    # With the desired ZMP in the new pivot (right) sole the left foot lifts, toward its plan.
    assert g2.phase == SINGLE and g2.kicking_foot == LEFT
    assert (g2.kick0_x, g2.kick0_y, g2.kick0_yaw) == (0.0, FY, 0.0)
    plan = planned(g2._replace(phase=DOUBLE), AHEAD, kicking=g2.kick0_pose)
    np.testing.assert_allclose([g2.landing_x, g2.landing_y, g2.landing_yaw],
                               list(plan.landing_pose(g2.foot_pose(RIGHT))), atol=1e-12)
    assert g2.landing_x > landing[0]


def test_commanded_gait_yaws_stay_continuous_beyond_pi():
    """Feet turned 3.3 rad (beyond pi, never wrapped): the landing and the landed foot keep 3.3, not 3.3 - 2 pi."""
    psi = 3.3
    left, right = posed((0.0, 0.0), psi, 0.0, FY), posed((0.0, 0.0), psi, 0.0, -FY)
    g0 = gait(left=(*left, psi), right=(*right, psi), stage=SETTLED)
    goal = posed((0.0, 0.0), psi, 1.0, 0.0)
    for goal_yaw in (psi, psi - 2.0 * math.pi):  # the goal's yaw wrapped or not: the same walk
        g = step(GT, context(g=g0, des=tuple(posed(left, psi, 0.01, 0.0)),
                             command=WalkCommand.goal(goal[0], goal[1], goal_yaw)))
        assert g.phase == SINGLE and g.kick0_yaw == psi
        assert g.landing_yaw == pytest.approx(psi, abs=1e-12)
        np.testing.assert_allclose([g.landing_x, g.landing_y], posed(left, psi, LIMITS.max_stride_change_m, -2 * FY),
                                   atol=1e-12)
    ctx = context(g=g, feet=[*left, g.landing_x, g.landing_y], yaws=[psi, g.landing_yaw])
    g2 = step(GT, ctx)
    assert g2.pivot_foot == RIGHT and g2.right_yaw == pytest.approx(psi, abs=1e-12)
    assert GT.heading_output.Eval(ctx)[0] == pytest.approx(psi, abs=1e-12)


def test_commanded_gait_reference_com_follows_the_clock_with_min_swing():
    """With min_swing_s the single-support blend depends on the time, so reference_com must follow SetTime."""
    gt = CommandedGaitTransition(sole=SOLE, r=R, limits=LIMITS, initial_feet=CFG.initial_feet, min_swing_s=0.2)
    g, _ = lifted_right()
    ctx = context(gt, g, feet=[0.0, FY, 0.5 * g.landing_x, -FY], t=0.01)
    early = gt.reference_com_output.Eval(ctx).copy()
    fresh = gt.reference_com_output.Eval(context(gt, g, feet=[0.0, FY, 0.5 * g.landing_x, -FY], t=0.15)).copy()
    assert not np.allclose(early, fresh)  # theta 0.05 vs 0.5: the blend differs
    ctx.SetTime(0.15)
    np.testing.assert_array_equal(gt.reference_com_output.Eval(ctx), fresh)


@pytest.mark.parametrize("k", [-2, -1, 0, 1, 3])
def test_continuous_yaw_moves_by_whole_turns(k):
    """continuous_yaw(3.1 + 2 pi k, 3.0) is 3.1: within pi of the near angle, never a 2 pi jump."""
    assert continuous_yaw(3.1 + 2.0 * math.pi * k, 3.0) == pytest.approx(3.1, abs=1e-12)
    assert continuous_yaw(-3.1 + 2.0 * math.pi * k, 3.0) == pytest.approx(2.0 * math.pi - 3.1, abs=1e-12)
    assert continuous_yaw(0.2 + 2.0 * math.pi * k, -12.4) == pytest.approx(0.2 - 4.0 * math.pi, abs=1e-12)


@pytest.mark.parametrize("su, sw, kicking_left, expected", [
    (0.1, 0.05, True, (0.1, 0.0)),     # left foot kicks leftward: leading, dropped
    (0.1, -0.05, True, (0.1, -0.05)),  # left foot kicks, the body moves right: trailing, kept
    (0.1, -0.05, False, (0.1, 0.0)),   # right foot kicks rightward: leading, dropped
    (0.1, 0.05, False, (0.1, 0.05)),   # right foot kicks, the body moves left: kept
    (-0.05, 0.0, True, (-0.05, 0.0)),  # no lateral part
    (0.2, 0.0, False, (0.2, 0.0)),
])
def test_reference_stride_drops_only_a_leading_lateral_part(su, sw, kicking_left, expected):
    """reference_stride keeps s_u and drops s_w only when it points to the kicking foot's side."""
    assert reference_stride(su, sw, kicking_left) == expected
