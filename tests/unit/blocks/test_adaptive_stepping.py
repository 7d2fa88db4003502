"""The gait transition's and the foot planner's adaptive stepping, tick by tick (blocks.gait_transition, blocks.foot_planner)."""

import math

import pytest

from simreg_drake.blocks.foot_planner import FootPlanner
from simreg_drake.blocks.gait_transition import GaitTransition
from simreg_drake.config import WalkConfig
from simreg_drake.core.gait import DOUBLE, LEFT, RIGHT, SETTLED, SINGLE, WALKING, GaitState
from simreg_drake.core.polygon import point_in_polygon, sole_polygon

CONFIG = WalkConfig().validate()
OMEGA = CONFIG.omega


def gait(adaptive=True, steps=6):
    c = CONFIG
    return GaitTransition(sole=c.sole, stride_m=c.stride_m, r=c.r, steps=steps, initial_feet=c.initial_feet,
                          adaptive=c.adaptive if adaptive else None)


def context_with(system, state: GaitState, *, t=0.0, com=(0.0, 0.0, 0.0, 0.0), desired=(0.0, 0.0),
                 simulated=None, feet=None):
    ctx = system.CreateDefaultContext()
    ctx.SetTime(t)
    system.set_gait_state(ctx, state)
    system.com_state_input.FixValue(ctx, list(com))
    system.desired_zmp_input.FixValue(ctx, list(desired))
    system.simulated_zmp_input.FixValue(ctx, list(desired if simulated is None else simulated))
    feet = [state.left_x, state.left_y, state.right_x, state.right_y] if feet is None else feet
    system.filtered_foot_positions_input.FixValue(ctx, list(feet))
    return ctx


def updated(system, ctx) -> GaitState:
    return GaitState(*system.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector().CopyToVector().tolist())


def swing(**kw) -> GaitState:
    """The right foot swinging from (0, -0.045), the left pivoting at (0.3, 0.045): eq. (10)'s radius 0.6."""
    g = GaitState(phase=SINGLE, pivot=float(LEFT), left_x=0.3, left_y=0.045, right_x=0.0, right_y=-0.045,
                  kick0_x=0.0, kick0_y=-0.045, radius=0.6, steps_done=1.0, stage=WALKING, ref_x=0.57,
                  ref_y=0.045, liftoff_t=0.0)
    return g._replace(**kw)


def test_radius_grows_with_the_capture_point():
    """In a swing the landing radius grows to the capture point plus the margin when that is beyond eq. (10)'s."""
    system = gait()
    com = (0.35, 0.0, 2.0, 0.0)  # capture point 0.35 + 2 / omega = 0.68 m
    g = updated(system, context_with(system, swing(), t=0.05, com=com, feet=[0.3, 0.045, 0.1, -0.045]))
    assert g.is_single
    assert g.radius == pytest.approx(0.35 + 2.0 / OMEGA + CONFIG.capture_margin_m)
    # Without adaptive stepping the radius of eq. (10) stays.
    fixed = gait(adaptive=False)
    ctx = context_with(fixed, swing(), t=0.05, com=com, feet=[0.3, 0.045, 0.1, -0.045])
    assert updated(fixed, ctx).radius == 0.6


def test_no_touchdown_before_the_minimum_swing():
    """The foot on the landing circle lands only once min_swing_s has passed since lift-off."""
    system = gait()
    feet = [0.3, 0.045, 0.6, -0.045]  # theta = 1
    early = context_with(system, swing(), t=0.1, com=(0.3, 0.0, 0.5, 0.0), feet=feet)
    assert system.touchdown_output.Eval(early)[0] == 0.0
    assert updated(system, early).is_single
    late = context_with(system, swing(), t=0.16, com=(0.3, 0.0, 0.5, 0.0), feet=feet)
    assert system.touchdown_output.Eval(late)[0] == 1.0
    g = updated(system, late)
    assert not g.is_single and g.pivot_foot == RIGHT and g.steps_done == 2


def test_touchdown_at_the_step_bound():
    """A foot leaving the step bounds lands there, clamped to 0.45 m ahead of the pivot."""
    system = gait()
    feet = [0.3, 0.045, 0.76, -0.045]  # 0.46 m ahead of the pivot, theta < 1 on a grown circle
    ctx = context_with(system, swing(radius=0.9), t=0.2, com=(0.5, 0.0, 2.0, 0.0), feet=feet)
    g = updated(system, ctx)
    assert not g.is_single
    assert g.right_x == pytest.approx(0.3 + CONFIG.max_step_length_m)


def test_push_toward_the_stance_side_lands_the_swing_foot():
    """With the capture point beyond the pivot sole's outer edge the swing foot lands at the minimum swing."""
    system = gait()
    # The left foot pivots at y = 0.045; the capture point runs left beyond its sole (the right foot swings).
    feet = [0.3, 0.045, 0.3, -0.045]
    ctx = context_with(system, swing(), t=0.16, com=(0.3, 0.06, 0.3, 0.3), feet=feet)
    assert updated(system, ctx).phase == DOUBLE
    calm = context_with(system, swing(), t=0.16, com=(0.3, 0.0, 0.3, 0.0), feet=feet)
    assert updated(system, calm).is_single


def double(**kw) -> GaitState:
    """Both feet down, the right foot landed last at (0.3, -0.045): the walk would kick the left foot next."""
    g = GaitState(phase=DOUBLE, pivot=float(RIGHT), left_x=0.0, left_y=0.045, right_x=0.3, right_y=-0.045,
                  kick0_x=0.0, kick0_y=-0.045, radius=0.6, steps_done=1.0, stage=WALKING, ref_x=0.57,
                  ref_y=-0.045)
    return g._replace(**kw)


def test_recovery_step_by_the_foot_on_the_push_side():
    """ZMP and capture point far right: the right foot steps at once, the simulated ZMP reset into the left sole."""
    system = gait()
    com = (0.2, -0.03, 0.5, -0.6)  # capture point (0.28, -0.13): beyond the right sole
    ctx = context_with(system, double(), t=1.0, com=com, desired=(0.25, -0.08), simulated=(0.3, -0.2))
    assert system.touchdown_output.Eval(ctx)[0] == 1.0
    reset = system.zmp_reset_output.Eval(ctx)
    assert point_in_polygon(sole_polygon((0.0, 0.045), *CONFIG.sole), reset)
    g = updated(system, ctx)
    assert g.is_single and g.kicking_foot == RIGHT and g.recovery == 1.0 and g.capture == 1.0
    assert g.liftoff_t == 1.0 and g.steps_done == 1.0
    # Without adaptive stepping the paper's rule waits for the desired ZMP in the pivot sole.
    fixed = gait(adaptive=False)
    ctx = context_with(fixed, double(), t=1.0, com=com, desired=(0.25, -0.08), simulated=(0.3, -0.2))
    assert fixed.touchdown_output.Eval(ctx)[0] == 0.0
    assert updated(fixed, ctx).phase == DOUBLE


def test_no_recovery_step_while_the_capture_point_is_inside():
    """The simulated ZMP outside the support alone does not make a recovery step: the capture point must be out too."""
    system = gait()
    ctx = context_with(system, double(), t=1.0, com=(0.15, 0.0, 0.0, 0.0), desired=(0.25, -0.08),
                       simulated=(0.3, -0.2))
    assert updated(system, ctx).phase == DOUBLE


def test_recovery_step_after_the_walk_is_counted_apart():
    """Settled after its steps, a push makes a recovery step; its touchdown counts in recovery_steps, not steps_done."""
    system = gait(steps=1)
    g0 = double(stage=SETTLED, ref_x=0.15, ref_y=0.0)
    ctx = context_with(system, g0, t=3.0, com=(0.2, 0.0, 0.8, 0.0), desired=(0.355, 0.0), simulated=(0.5, 0.0))
    g = updated(system, ctx)
    assert g.is_single and g.recovery == 1.0 and g.kicking_foot == LEFT
    feet = [0.6, 0.045, 0.3, -0.045]
    ctx = context_with(system, g, t=3.2, com=(0.45, 0.0, 0.5, 0.0), desired=(0.355, 0.0), feet=feet)
    landed = updated(system, ctx)
    assert landed.phase == DOUBLE and landed.recovery_steps == 1.0 and landed.steps_done == 1.0
    assert landed.left_x == pytest.approx(0.6)


def test_planner_sends_a_recovery_swing_to_the_capture_point():
    """A recovery swing's target is the capture point predicted at the minimum swing, kept off the inner boundary."""
    c = CONFIG
    planner = FootPlanner(c.foot_location, adaptive=c.adaptive, stride_m=c.stride_m, lead_s=0.04)
    g = swing(pivot=float(LEFT), left_x=0.0, left_y=0.045, right_x=0.3, right_y=-0.045, kick0_x=0.3,
              kick0_y=-0.045, recovery=1.0, capture=1.0, liftoff_t=1.0)
    ctx = planner.CreateDefaultContext()
    ctx.SetTime(1.05)
    com = (0.2, -0.03, 0.3, -0.6)
    planner.com_state_input.FixValue(ctx, list(com))
    planner.simulated_zmp_input.FixValue(ctx, [0.3, -0.2])
    planner.desired_zmp_input.FixValue(ctx, [0.05, 0.01])
    planner.gait_state_input.FixValue(ctx, list(g))
    planner.filtered_foot_positions_input.FixValue(ctx, [0.0, 0.045, 0.3, -0.045])
    tx, ty = planner.foot_targets_output.Eval(ctx)[2:4]
    dt = 0.1  # the minimum swing's remainder
    xi_x, xi_y = 0.2 + 0.3 / OMEGA, -0.03 - 0.6 / OMEGA
    assert tx == pytest.approx(0.05 + (xi_x - 0.05) * math.exp(OMEGA * dt))
    expected_y = 0.01 + (xi_y - 0.01) * math.exp(OMEGA * dt)
    assert ty == pytest.approx(max(expected_y, -0.25 + 0.045), abs=1e-9)  # clamped to the step width before min swing
    assert ty <= 0.045 - c.inner_boundary_offset_m
