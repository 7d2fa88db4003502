"""simreg_drake.blocks.gait_transition: GaitTransition, the coupled support / goal-state transition (section III)."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydrake.systems.analysis import Simulator

from simreg_drake.blocks.gait_transition import GaitTransition
from simreg_drake.config import WalkConfig
from simreg_drake.core.gait import (DOUBLE, GAIT_STATE_SIZE, LEFT, RIGHT, SETTLED, SINGLE, STOPPING, SUPPORT_SIZE,
                                    WALKING, GaitState, Support)
from tests.helpers.systems import check_pure_and_side_by_side, feedthrough, fix, ports, update_once

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
CFG = WalkConfig().validate()
FY = CFG.foot_y_m
TOE, HEEL, SIDE = CFG.sole_toe_m, CFG.sole_heel_m, CFG.sole_side_m
FEET0 = np.array([0.0, FY, 0.0, -FY])


def make_gait_transition(config=CFG, contact_touchdown_theta=1.0):
    """The GaitTransition of a config, as the controller factory builds it."""
    c = config
    return GaitTransition(sole=c.sole, stride_m=c.stride_m, r=c.r, steps=c.steps, initial_feet=c.initial_feet,
                          first_swing_foot=c.first_swing_foot, modified_reading=c.reading == "modified",
                          settle_speed_mps=c.settle_speed_mps, period_s=c.control_period_s,
                          contact_touchdown_theta=contact_touchdown_theta)


GT = make_gait_transition()


def gait(phase=DOUBLE, pivot=LEFT, left=(0.0, FY), right=(0.0, -FY), kick0=(0.0, 0.0), radius=0.0, steps=0,
         stage=WALKING, ref=(0.27, FY)) -> GaitState:
    return GaitState(phase=phase, pivot=float(pivot), left_x=left[0], left_y=left[1], right_x=right[0],
                     right_y=right[1], kick0_x=kick0[0], kick0_y=kick0[1], radius=radius, steps_done=float(steps),
                     stage=stage, ref_x=ref[0], ref_y=ref[1])


def single_right_swing(steps=0, radius=0.3, ref=(0.27, FY)) -> GaitState:
    return gait(phase=SINGLE, pivot=LEFT, kick0=(0.0, -FY), radius=radius, steps=steps, ref=ref)


def context(gt=GT, g=None, com=(0, 0, 0, 0), des=(0.0, 0.0), feet=FEET0):
    ctx = gt.CreateDefaultContext()
    fix(gt, ctx, com_state=com, desired_zmp=des, filtered_foot_positions=feet)
    if g is not None:
        gt.set_gait_state(ctx, g)
    return ctx


def state(ctx) -> GaitState:
    return GaitState(*ctx.get_discrete_state(0).CopyToVector().tolist())


def step(gt, ctx) -> GaitState:
    return GaitState(*update_once(gt, ctx).tolist())


def test_gait_transition_ports():
    """Ports: com_state, desired_zmp, simulated_zmp, filtered_foot_positions, foot_contact -> five outputs."""
    assert ports(GT) == (
        [("com_state", 4), ("desired_zmp", 2), ("simulated_zmp", 2), ("filtered_foot_positions", 4),
         ("foot_contact", 2)],
        [("gait_state", GAIT_STATE_SIZE), ("reference_com", 2), ("support", SUPPORT_SIZE), ("touchdown", 1),
         ("zmp_reset", 2)])


def test_gait_transition_feedthrough():
    """gait_state, support: no feedthrough; reference_com from the feet; touchdown, zmp_reset from every input."""
    for (i, o), v in feedthrough(GT).items():
        expected = (o in ("touchdown", "zmp_reset")  # the tick's transition reads every input
                    or (o == "reference_com" and i in ("filtered_foot_positions", "foot_contact")))
        assert v == expected, (i, o)


def test_gait_transition_initial_state():
    """Initially double support, the non-swinging foot pivots and ref = (x_S + r s, y_S)."""
    ctx = context()
    g = state(ctx)
    assert g.phase == DOUBLE and g.pivot_foot == LEFT and g.stage == WALKING
    assert g == GT.initial_gait_state()
    np.testing.assert_allclose([g.left_x, g.left_y, g.right_x, g.right_y], FEET0)
    np.testing.assert_allclose(GT.reference_com_output.Eval(ctx), [CFG.r * CFG.stride_m, FY])
    np.testing.assert_allclose(GT.support_output.Eval(ctx), list(Support(0, FY, 0, -FY, 1, 1)))
    np.testing.assert_array_equal(GT.gait_state_output.Eval(ctx), list(g))
    assert GT.touchdown_output.Eval(ctx)[0] == 0.0
    g2 = state(context(make_gait_transition(WalkConfig(first_swing_foot="left").validate())))
    assert g2.pivot_foot == RIGHT
    np.testing.assert_allclose([g2.ref_x, g2.ref_y], [CFG.r * CFG.stride_m, -FY])


def test_gait_transition_liftoff_when_desired_zmp_in_pivot_sole():
    """One update lifts the kicking foot when the desired ZMP is inside the pivot sole, storing p_K0 and radius."""
    ctx = context(des=(0.01, FY - SIDE + 1e-4))
    g = step(GT, ctx)
    assert g.phase == SINGLE and g.pivot_foot == LEFT
    np.testing.assert_allclose(g.kick0_xy, [0.0, -FY])
    assert g.radius == pytest.approx(abs(0.0 - 0.0 + CFG.stride_m))
    assert g.steps_done == 0
    np.testing.assert_allclose(GT.support_output.Eval(ctx), list(Support(0, FY, 0, -FY, 1, 0)))


@pytest.mark.parametrize("des", [(0.0, 0.0), (0.0, -FY), (TOE + 0.01, FY), (0.0, FY - SIDE - 1e-4)])
def test_gait_transition_no_liftoff_outside_pivot_sole(des):
    """The state does not change when the desired ZMP is outside the pivot sole."""
    ctx = context(des=des)
    before = state(ctx)
    assert step(GT, ctx) == before


def test_gait_transition_liftoff_tolerance():
    """With liftoff_tolerance_m the foot lifts with the desired ZMP that far outside the pivot sole, not farther."""
    c = CFG.with_overrides(liftoff_tolerance_m=0.005)
    gt = GaitTransition(sole=c.sole, stride_m=c.stride_m, r=c.r, steps=c.steps, initial_feet=c.initial_feet,
                        liftoff_tolerance_m=c.liftoff_tolerance_m)
    inner = FY - SIDE  # the pivot (left) sole's inner edge, y
    assert step(gt, context(gt, des=(0.01, inner - 0.004))).phase == SINGLE
    assert step(gt, context(gt, des=(TOE + 0.004, FY))).phase == SINGLE
    for des in ((0.01, inner - 0.006), (TOE + 0.006, FY), (0.0, 0.0)):
        ctx = context(gt, des=des)
        before = state(ctx)
        assert step(gt, ctx) == before, des
    # Without it (the paper): 4 mm outside does not lift.
    ctx = context(des=(0.01, inner - 0.004))
    assert step(GT, ctx) == state(ctx)


@pytest.mark.parametrize("stride,pivot,left,right,expected", [
    (0.3, LEFT, (0.3, FY), (0.0, -FY), 0.6),
    (0.3, RIGHT, (0.3, FY), (0.6, -FY), 0.6),
    (0.2, LEFT, (0.3, FY), (0.0, -FY), 0.5),
    (0.1, RIGHT, (0.5, FY), (0.2, -FY), 0.2),
])
def test_gait_transition_radius_formula(stride, pivot, left, right, expected):
    """The stored landing radius is |x_S - x_K0 + s|."""
    cfg = WalkConfig(stride_m=stride).validate()
    gt = make_gait_transition(cfg)
    p = left if pivot == LEFT else right
    g0 = gait(pivot=pivot, left=left, right=right, ref=(p[0] + cfg.r * stride, p[1]))
    ctx = context(gt, g0, des=p, feet=np.concatenate([left, right]))
    g = step(gt, ctx)
    assert g.phase == SINGLE
    np.testing.assert_allclose(g.kick0_xy, right if pivot == LEFT else left)
    assert g.radius == pytest.approx(expected, rel=1e-12)


def test_gait_transition_touchdown_at_landing_radius():
    """At the landing radius touchdown = 1; the update lands the foot, switches pivot, counts, sets eq. (11)."""
    landed = (0.3, -FY - 0.005)  # |p - p_K0| = hypot(0.3, 0.005) > radius 0.3
    ctx = context(g=single_right_swing(), feet=[0.0, FY, *landed])
    assert GT.touchdown_output.Eval(ctx)[0] == 1.0
    g = step(GT, ctx)
    assert g.phase == DOUBLE and g.pivot_foot == RIGHT and g.steps_done == 1 and g.stage == WALKING
    np.testing.assert_allclose(g.foot_xy(RIGHT), landed)
    np.testing.assert_allclose(g.foot_xy(LEFT), [0.0, FY])
    np.testing.assert_allclose([g.ref_x, g.ref_y], [landed[0] + CFG.r * CFG.stride_m, landed[1]])
    np.testing.assert_allclose(GT.reference_com_output.Eval(ctx), [landed[0] + CFG.r * CFG.stride_m, landed[1]])
    assert GT.touchdown_output.Eval(ctx)[0] == 0.0
    np.testing.assert_allclose(GT.support_output.Eval(ctx), list(Support(0, FY, *landed, 1, 1)))


def test_gait_transition_touchdown_exactly_at_radius():
    """theta = 1 exactly at the radius lands; just inside it does not."""
    ctx = context(g=single_right_swing(), feet=[0.0, FY, 0.3, -FY])
    assert GT.touchdown_output.Eval(ctx)[0] == 1.0
    ctx = context(g=single_right_swing(), feet=[0.0, FY, 0.299, -FY])
    assert GT.touchdown_output.Eval(ctx)[0] == 0.0
    before = state(ctx)
    assert step(GT, ctx) == before


def test_gait_transition_touchdown_on_contact_late_in_the_swing():
    """With foot_contact connected the swinging foot lands on contact once theta >= contact_touchdown_theta."""
    gt = make_gait_transition(contact_touchdown_theta=0.8)
    for x, contact, lands in ((0.27, (1, 1), True), (0.27, (1, 0), False), (0.21, (1, 1), False)):
        ctx = context(gt, single_right_swing(), feet=[0.0, FY, x, -FY])
        assert gt.touchdown_output.Eval(ctx)[0] == 0.0  # not connected: theta = 0.9 or 0.7 < 1
        fix(gt, ctx, foot_contact=contact)
        assert gt.touchdown_output.Eval(ctx)[0] == float(lands), (x, contact)
        g = step(gt, ctx)
        assert (g.phase == DOUBLE) == lands
        if lands:
            np.testing.assert_allclose(g.foot_xy(RIGHT), [x, -FY])  # where it touched
    # The paper's default (1.0): contact before theta = 1 does not land.
    ctx = context(GT, single_right_swing(), feet=[0.0, FY, 0.29, -FY])
    fix(GT, ctx, foot_contact=(1, 1))
    assert GT.touchdown_output.Eval(ctx)[0] == 0.0


def test_gait_transition_landing_by_descent():
    """Landing by descent: theta = 1 stores the arrival; the foot lands on contact, or descent_s after it."""
    c = CFG
    gt = GaitTransition(sole=c.sole, stride_m=c.stride_m, r=c.r, steps=c.steps, initial_feet=c.initial_feet,
                        period_s=c.control_period_s, contact_touchdown_theta=0.8, descent_s=0.16)
    over = [0.0, FY, 0.3, -FY]  # on the landing circle (radius 0.3)
    ctx = context(gt, single_right_swing(), feet=over)
    ctx.SetTime(1.0)
    fix(gt, ctx, foot_contact=(1, 0))
    assert gt.touchdown_output.Eval(ctx)[0] == 0.0  # theta = 1 no longer lands
    g = step(gt, ctx)
    assert g.is_single and g.arrival_t == 1.0
    gt.set_gait_state(ctx, g)
    for t, contact, lands in ((1.1, (1, 0), False), (1.1, (1, 1), True), (1.16, (1, 0), True)):
        ctx.SetTime(t)
        fix(gt, ctx, foot_contact=contact)
        assert gt.touchdown_output.Eval(ctx)[0] == float(lands), (t, contact)
    ctx.SetTime(1.1)
    fix(gt, ctx, foot_contact=(1, 1))
    g = step(gt, ctx)
    assert g.phase == DOUBLE and g.arrival_t == 0.0 and g.steps_done == 1
    np.testing.assert_allclose(g.foot_xy(RIGHT), [0.3, -FY])
    # Before the arrival a contact late in the swing still lands; early in it, not.
    for x, lands in ((0.27, True), (0.2, False)):
        ctx = context(gt, single_right_swing(), feet=[0.0, FY, x, -FY])
        fix(gt, ctx, foot_contact=(1, 1))
        assert gt.touchdown_output.Eval(ctx)[0] == float(lands), x


def test_gait_transition_left_swing_touchdown():
    """A left swing (pivot right) lands the left foot and makes it the pivot."""
    g0 = gait(phase=SINGLE, pivot=RIGHT, right=(0.3, -FY), kick0=(0.0, FY), radius=0.6, steps=1, ref=(0.57, -FY))
    ctx = context(g=g0, feet=[0.6, FY, 0.3, -FY])
    assert GT.touchdown_output.Eval(ctx)[0] == 1.0
    g = step(GT, ctx)
    assert g.pivot_foot == LEFT and g.steps_done == 2 and g.phase == DOUBLE
    np.testing.assert_allclose([g.ref_x, g.ref_y], [0.6 + CFG.r * CFG.stride_m, FY])


def test_gait_transition_stop_modified_reading():
    """Modified: after the last step ref = (mid x, landed y), then the midpoint once the COM is slow."""
    gt = make_gait_transition(WalkConfig(steps=1, reading="modified").validate())
    landed = (0.3, -FY - 0.005)
    ctx = context(gt, single_right_swing(), com=(0.1, 0.0, 0.3, 0.0), feet=[0.0, FY, *landed])
    g = step(gt, ctx)
    assert g.stage == STOPPING and g.steps_done == 1
    np.testing.assert_allclose([g.ref_x, g.ref_y], [0.15, landed[1]])
    np.testing.assert_allclose(gt.reference_com_output.Eval(ctx), [0.15, landed[1]])
    # COM still fast: nothing changes, even with the desired ZMP in the pivot sole (no more lift-off).
    fix(gt, ctx, com_state=(0.1, 0.0, 0.04, 0.04), desired_zmp=landed)
    assert step(gt, ctx) == g
    # COM slower than settle_speed_mps: reference to the feet midpoint.
    fix(gt, ctx, com_state=(0.1, 0.0, 0.03, -0.03))
    g3 = step(gt, ctx)
    assert g3.stage == SETTLED and g3.phase == DOUBLE
    np.testing.assert_allclose([g3.ref_x, g3.ref_y], [0.15, 0.5 * (FY + landed[1])])
    # Settled: the state stays.
    assert step(gt, ctx) == g3


def test_gait_transition_stop_literal_reading():
    """Literal: after the last step the reference goes straight to the feet midpoint."""
    gt = make_gait_transition(WalkConfig(steps=1, reading="literal").validate())
    landed = (0.3, -FY - 0.005)
    ctx = context(gt, single_right_swing(), com=(0.1, 0.0, 0.3, 0.0), feet=[0.0, FY, *landed])
    g = step(gt, ctx)
    assert g.stage == SETTLED and g.steps_done == 1
    np.testing.assert_allclose([g.ref_x, g.ref_y], [0.15, 0.5 * (FY + landed[1])])


def test_gait_transition_zero_steps_never_lifts():
    """With steps = 0 the walk is settled from the start and never lifts a foot."""
    gt = make_gait_transition(WalkConfig(steps=0).validate())
    g = step(gt, context(gt, des=(0.0, FY)))
    assert g.phase == DOUBLE and g.stage == SETTLED


@pytest.mark.parametrize("x", [0.0, 0.075, 0.15, 0.225, 0.3])
def test_gait_transition_modified_blends_lateral_reference(x):
    """Modified single support: ref y = (1 - theta) y_S + theta y_K0; ref x = x_S + r s."""
    ctx = context(g=single_right_swing(), feet=[0.0, FY, x, -FY])
    theta = min(x / 0.3, 1.0)
    np.testing.assert_allclose(GT.reference_com_output.Eval(ctx), [0.27, (1 - theta) * FY + theta * (-FY)],
                               atol=1e-15)


@pytest.mark.parametrize("x", [0.0, 0.15, 0.3])
def test_gait_transition_literal_does_not_blend(x):
    """Literal single support: ref = (x_S + r s, y_S) whatever the swing progress."""
    gt = make_gait_transition(WalkConfig(reading="literal").validate())
    ctx = context(gt, single_right_swing(), feet=[0.0, FY, x, -FY])
    np.testing.assert_allclose(gt.reference_com_output.Eval(ctx), [0.27, FY], atol=1e-15)


def test_gait_transition_two_contexts_side_by_side():
    """Two contexts advanced alternately end as each alone; one's update leaves the other alone."""
    a = context(des=(0.0, FY))
    b = context(des=(0.0, FY))
    before = state(b)
    update_once(GT, a)
    assert state(a).phase == SINGLE and state(b) == before
    np.testing.assert_array_equal(GT.gait_state_output.Eval(b), list(before))

    def lifting():
        return context(des=(0.0, FY), feet=[0.0, FY, 0.15, -FY])

    def standing():
        return context(des=(0.0, 0.0))
    check_pure_and_side_by_side(GT, lifting, standing, 0.01)


def test_gait_transition_simulation_lifts_and_lands():
    """Simulated alone with fixed inputs the transition lifts off, then lands when the foot input arrives."""
    sim = Simulator(GT)
    ctx = sim.get_mutable_context()
    fix(GT, ctx, com_state=(0, 0, 0, 0), desired_zmp=(0.0, FY), filtered_foot_positions=FEET0)
    sim.AdvanceTo(0.005)
    g = state(ctx)
    assert g.phase == SINGLE and g.steps_done == 0
    fix(GT, ctx, filtered_foot_positions=[0.0, FY, 0.31, -FY], desired_zmp=(0.3, -FY))
    sim.AdvanceTo(0.01)
    g = state(ctx)
    assert g.steps_done == 1 and g.pivot_foot == RIGHT
    # After landing with the desired ZMP in the new pivot (right) sole the left foot lifts.
    assert g.phase == SINGLE
    np.testing.assert_allclose(g.kick0_xy, [0.0, FY])
    assert g.radius == pytest.approx(0.31 + 0.3)


coord = st.floats(-1.0, 1.0)
far = st.floats(-1e3, 1e3)


@st.composite
def gait_case(draw, bound=far):
    g = GaitState(phase=draw(st.sampled_from([DOUBLE, SINGLE])), pivot=float(draw(st.sampled_from([LEFT, RIGHT]))),
                  left_x=draw(coord), left_y=draw(coord), right_x=draw(coord), right_y=draw(coord),
                  kick0_x=draw(coord), kick0_y=draw(coord), radius=draw(st.floats(0.0, 1.0)),
                  steps_done=float(draw(st.integers(0, 10))), stage=draw(st.sampled_from([WALKING, STOPPING, SETTLED])),
                  ref_x=draw(coord), ref_y=draw(coord))
    return g, [draw(bound) for _ in range(4)], [draw(bound) for _ in range(2)], [draw(bound) for _ in range(4)]


GAIT_CTX = GT.CreateDefaultContext()


@FAST
@given(gait_case())
def test_gait_transition_outputs_and_update_finite(case):
    """Any gait state with finite inputs (|x| <= 1e3) gives finite outputs and a finite update."""
    g, com, zd, feet = case
    GT.set_gait_state(GAIT_CTX, g)
    fix(GT, GAIT_CTX, com_state=com, desired_zmp=zd, filtered_foot_positions=feet)
    for port in (GT.reference_com_output, GT.support_output, GT.touchdown_output):
        assert np.all(np.isfinite(port.Eval(GAIT_CTX)))
    assert np.all(np.isfinite(GT.EvalUniquePeriodicDiscreteUpdate(GAIT_CTX).get_vector(0).CopyToVector()))
