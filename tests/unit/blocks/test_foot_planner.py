"""simreg_drake.blocks.foot_planner: FootPlanner, the kicking foot's target from the simulated ZMP (eq. 6-8)."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from simreg_drake.blocks.foot_planner import FootPlanner
from simreg_drake.config import WalkConfig
from simreg_drake.core.foot_location import iota
from simreg_drake.core.command import WalkCommand, plan_step
from simreg_drake.core.gait import (DOUBLE, GAIT_STATE_SIZE, LEFT, RIGHT, SETTLED, SINGLE, STOPPING, WALKING,
                                    GaitState)
from tests.helpers.systems import feedthrough, fix, ports, simulate_open_loop

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
# Eq. (6)-(8) as printed: adaptive stepping off, so eq. (6)'s lateral ratio is lambda_y.
CFG = WalkConfig(adaptive_stepping=False).validate()
# The defaults: adaptive stepping on (reading modified), eq. (6)'s lateral ratio adaptive_lambda_y.
ADAPTIVE_CFG = WalkConfig().validate()
FY = CFG.foot_y_m
FEET0 = [0.0, FY, 0.0, -FY]


def factory_planner(c):
    """The FootPlanner of a config, as the controller factory builds it."""
    return FootPlanner(c.foot_location, land_on_circle=c.land_on_circle, adaptive=c.adaptive, stride_m=c.stride_m,
                       lead_s=2.0 * c.filter_tau_s)


PLANNER = factory_planner(CFG)
ADAPTIVE_PLANNER = factory_planner(ADAPTIVE_CFG)
# Eq. (6)-(8)'s cases hold in both variants (a step asked on the axis, within the step bounds, no grown circle).
BOTH_VARIANTS = pytest.mark.parametrize("planner, lambda_y", [
    (PLANNER, CFG.lambda_y), (ADAPTIVE_PLANNER, ADAPTIVE_CFG.adaptive_lambda_y)], ids=["paper", "adaptive"])


def gait(phase=DOUBLE, pivot=LEFT, left=(0.0, FY), right=(0.0, -FY), kick0=(0.0, 0.0), radius=0.0, steps=0,
         stage=WALKING, ref=(0.27, FY)) -> GaitState:
    return GaitState(phase=phase, pivot=float(pivot), left_x=left[0], left_y=left[1], right_x=right[0],
                     right_y=right[1], kick0_x=kick0[0], kick0_y=kick0[1], radius=radius, steps_done=float(steps),
                     stage=stage, ref_x=ref[0], ref_y=ref[1])


def single_right_swing(radius=0.3) -> GaitState:
    return gait(phase=SINGLE, pivot=LEFT, kick0=(0.0, -FY), radius=radius)


def plan(g, com=(0, 0, 0, 0), zs=(0, 0), zd=(0, 0), feet=FEET0, planner=PLANNER):
    ctx = planner.CreateDefaultContext()
    fix(planner, ctx, com_state=com, simulated_zmp=zs, desired_zmp=zd, gait_state=list(g),
        filtered_foot_positions=feet)
    y1 = planner.foot_targets_output.Eval(ctx).copy()
    np.testing.assert_array_equal(planner.foot_targets_output.Eval(ctx), y1)  # pure
    return y1


def yaw_targets(g, planner=PLANNER):
    ctx = planner.CreateDefaultContext()
    fix(planner, ctx, gait_state=list(g))  # the yaw targets read the gait state only
    return planner.foot_yaw_targets_output.Eval(ctx).copy()


def _eq8(y_prime, y_bar, a, sign):
    d = y_prime - y_bar
    return y_bar + 0.5 * (d + sign * math.sqrt(d * d + a))


def test_planner_ports_and_feedthrough():
    """FootPlanner: five inputs (gait_state GAIT_STATE_SIZE) -> foot_targets(4) with feedthrough from every input,
    foot_yaw_targets(2) from the gait state only."""
    for planner in (PLANNER, ADAPTIVE_PLANNER):
        assert ports(planner) == (
            [("com_state", 4), ("simulated_zmp", 2), ("desired_zmp", 2), ("gait_state", GAIT_STATE_SIZE),
             ("filtered_foot_positions", 4)], [("foot_targets", 4), ("foot_yaw_targets", 2)])
        for (i, o), v in feedthrough(planner).items():
            assert v == (o == "foot_targets" or i == "gait_state"), (i, o)
        assert planner.foot_yaw_targets_output is planner.GetOutputPort("foot_yaw_targets")


def test_planner_double_support_holds_standing_feet():
    """In double support the targets are the standing positions, whatever the ZMPs."""
    out = plan(gait(left=(0.3, FY), right=(0.0, -FY)), com=(0.1, 0, 0.3, 0), zs=(0.4, -0.1), zd=(0.055, 0.0),
               feet=[0.29, FY, 0.01, -FY])
    np.testing.assert_array_equal(out, [0.3, FY, 0.0, -FY])


@BOTH_VARIANTS
def test_planner_iota_negative_both_axes_right_leg(planner, lambda_y):
    """iota < 0: x target = lambda_x x~_Z + (1 - lambda_x) x_S; y from eq. (6) (the variant's ratio) then eq. (8)."""
    com, zs, zd = (0.1, 0.0, 0.3, 0.0), (0.2, -0.02), (0.055, 0.01)
    out = plan(single_right_swing(), com=com, zs=zs, zd=zd, feet=[0.0, FY, 0.05, -FY], planner=planner)
    assert (com[0] - zs[0]) * (com[0] - zd[0]) < 0 and (com[1] - zs[1]) * (com[1] - zd[1]) < 0
    x = CFG.lambda_x * zs[0] + (1 - CFG.lambda_x) * 0.0
    y_bar = FY - CFG.inner_boundary_offset_m
    y = _eq8(lambda_y * zs[1] + (1 - lambda_y) * FY, y_bar, CFG.a_m2, -1.0)
    np.testing.assert_allclose(out, [0.0, FY, x, y], rtol=1e-12)
    assert out[3] < y_bar


def test_planner_iota_nonnegative_holds_current_position():
    """iota >= 0 on an axis: the kicking foot target holds its current filtered position on that axis."""
    com, zs, zd = (0.05, 0.0, 0.3, 0.0), (0.2, 0.02), (0.055, 0.01)
    assert (com[0] - zs[0]) * (com[0] - zd[0]) >= 0 and (com[1] - zs[1]) * (com[1] - zd[1]) >= 0
    out = plan(single_right_swing(), com=com, zs=zs, zd=zd, feet=[0.0, FY, 0.123, -0.051])
    np.testing.assert_array_equal(out, [0.0, FY, 0.123, -0.051])


def test_planner_iota_per_axis():
    """Paper variant: each axis follows its own iota: x jumps while y holds, and the other way round."""
    g = single_right_swing()
    feet = [0.0, FY, 0.05, -0.05]
    out = plan(g, com=(0.1, 0.0, 0, 0), zs=(0.2, 0.02), zd=(0.055, 0.01), feet=feet)  # x: iota < 0, y: > 0
    np.testing.assert_allclose(out[2:], [CFG.lambda_x * 0.2, -0.05], rtol=1e-12)
    out = plan(g, com=(0.05, 0.0, 0, 0), zs=(0.2, -0.02), zd=(0.055, 0.01), feet=feet)  # x: iota > 0, y: < 0
    y = _eq8(CFG.lambda_y * -0.02 + (1 - CFG.lambda_y) * FY, FY - CFG.inner_boundary_offset_m, CFG.a_m2, -1.0)
    np.testing.assert_allclose(out[2:], [0.05, y], rtol=1e-12)


def test_planner_adaptive_no_lateral_step_holds_the_stance_width():
    """Adaptive variant: with iota_y >= 0 the lateral target is the stance width from the pivot, not the held y."""
    g = single_right_swing()
    feet = [0.0, FY, 0.05, -0.05]
    out = plan(g, com=(0.1, 0.0, 0, 0), zs=(0.2, 0.02), zd=(0.055, 0.01), feet=feet, planner=ADAPTIVE_PLANNER)
    stance = 2.0 * ADAPTIVE_CFG.foot_y_m
    np.testing.assert_allclose(out[2:], [ADAPTIVE_CFG.lambda_x * 0.2, FY - stance], rtol=1e-12)
    assert out[3] != feet[3]  # the paper's planner holds it (test_planner_iota_per_axis)


@BOTH_VARIANTS
def test_planner_eq8_keeps_right_kicking_foot_outside_ybar(planner, lambda_y):
    """A lateral target across y-bar (toward the pivot) is pulled back below y-bar for the right leg."""
    out = plan(single_right_swing(), com=(0.0, 0.02, 0, 0), zs=(0.0, 0.03), zd=(0.0, 0.01),
               feet=[0.0, FY, 0.0, -FY], planner=planner)
    y_prime = lambda_y * 0.03 + (1 - lambda_y) * FY
    y_bar = FY - CFG.inner_boundary_offset_m
    assert y_prime > y_bar  # eq. (6) alone would cross the inner boundary
    assert out[3] == pytest.approx(_eq8(y_prime, y_bar, CFG.a_m2, -1.0), rel=1e-12)
    assert out[3] < y_bar


@BOTH_VARIANTS
def test_planner_eq8_keeps_left_kicking_foot_outside_ybar(planner, lambda_y):
    """Left kicking foot (pivot right): eq. (8) with sign +1 keeps the target above y-bar."""
    g = gait(phase=SINGLE, pivot=RIGHT, right=(0.3, -FY), kick0=(0.0, FY), radius=0.6, steps=1, ref=(0.57, -FY))
    out = plan(g, com=(0.0, -0.02, 0, 0), zs=(0.0, -0.03), zd=(0.0, -0.01), feet=[0.1, FY, 0.3, -FY],
               planner=planner)
    y_prime = lambda_y * -0.03 + (1 - lambda_y) * -FY
    y_bar = -FY + CFG.inner_boundary_offset_m
    assert y_prime < y_bar
    np.testing.assert_allclose(out, [0.1, _eq8(y_prime, y_bar, CFG.a_m2, +1.0), 0.3, -FY], rtol=1e-12)
    assert out[1] > y_bar


def test_planner_land_on_circle_keeps_the_target_on_the_landing_circle():
    """Beyond the paper (land_on_circle): a target beyond the landing circle of eq. (10) is put on it."""
    args = dict(com=(0.1, 0.0, 0.3, 0.0), zs=(0.4, 0.0), zd=(0.055, 0.0), feet=[0.0, FY, 0.05, -FY])
    free = plan(single_right_swing(), **args)
    assert free[2] == pytest.approx(CFG.lambda_x * 0.4)  # 0.8 m: beyond the 0.3 m circle
    clamped = plan(single_right_swing(), planner=FootPlanner(CFG.foot_location, land_on_circle=True), **args)
    assert math.hypot(clamped[2] - 0.0, clamped[3] + FY) == pytest.approx(0.3, rel=1e-8)
    assert clamped[2] == pytest.approx(0.3, rel=1e-8)


def test_planner_swing_to_landing_point_targets_the_circles_forward_point():
    """Beyond the paper (swing_to_landing_point): the target is the landing circle's forward point at eq. (6)'s y,
    wherever eq. (6)'s x is (ahead of the circle, or still behind the foot)."""
    to_landing = FootPlanner(CFG.foot_location, swing_to_landing=True)
    for zs in ((0.4, 0.0), (0.0, 0.0)):
        args = dict(com=(0.1, 0.0, 0.3, 0.0), zs=zs, zd=(0.055, 0.0), feet=[0.0, FY, 0.05, -FY])
        free = plan(single_right_swing(), **args)
        out = plan(single_right_swing(), planner=to_landing, **args)
        dy = free[3] + FY
        assert out[3] == free[3] and out[2] == pytest.approx(math.sqrt(0.3 ** 2 - dy ** 2), rel=1e-8)
        assert out[0:2].tolist() == free[0:2].tolist()  # the pivot stands
    # Adaptive stepping: at the walk's stance width, on the grown circle (not shifted beyond it).
    c = ADAPTIVE_CFG
    adaptive = FootPlanner(c.foot_location, swing_to_landing=True, adaptive=c.adaptive, stride_m=c.stride_m,
                           lead_s=2.0 * c.filter_tau_s)
    g = single_right_swing(radius=0.45)._replace(liftoff_t=-1.0)
    out = plan(g, planner=adaptive, com=(0.1, 0.0, 0.3, 0.0), zs=(0.4, 0.0), zd=(0.055, 0.0),
               feet=[0.0, FY, 0.05, -FY])
    assert out[3] == pytest.approx(-c.adaptive.stance_width_m + FY) and math.hypot(out[2], out[3] + FY) == \
        pytest.approx(0.45, rel=1e-8)


def test_planner_short_simulation_targets_follow_the_simulated_zmp():
    """Simulated 50 ms with a ramping simulated ZMP, the swing foot's x target is eq. (6) each tick."""
    out = simulate_open_loop(FootPlanner(CFG.foot_location), {
        "com_state": [0.1, 0.0, 0.3, 0.0], "simulated_zmp": ([0.0, 0.05], [[0.2, 0.0], [0.3, 0.0]]),
        "desired_zmp": [0.055, 0.0], "gait_state": list(single_right_swing()),
        "filtered_foot_positions": [0.0, FY, 0.05, -FY]}, 0.05)
    t, targets = out["foot_targets"]
    zs = 0.2 + 2.0 * t  # the ramp
    np.testing.assert_allclose(targets[:, 2], CFG.lambda_x * zs, rtol=1e-9)
    np.testing.assert_array_equal(targets[:, 0:2], [[0.0, FY]] * len(t))


coord = st.floats(-1.0, 1.0)
far = st.floats(-1e3, 1e3)


@st.composite
def planner_case(draw, phase=None, bound=coord):
    g = GaitState(phase=draw(st.sampled_from([DOUBLE, SINGLE])) if phase is None else phase,
                  pivot=float(draw(st.sampled_from([LEFT, RIGHT]))), left_x=draw(coord), left_y=draw(coord),
                  right_x=draw(coord), right_y=draw(coord), kick0_x=draw(coord), kick0_y=draw(coord),
                  radius=draw(st.floats(0.0, 1.0)), steps_done=float(draw(st.integers(0, 10))),
                  stage=draw(st.sampled_from([WALKING, STOPPING, SETTLED])), ref_x=draw(coord), ref_y=draw(coord))
    return (g, [draw(bound) for _ in range(4)], [draw(bound) for _ in range(2)], [draw(bound) for _ in range(2)],
            [draw(bound) for _ in range(4)])


PLANNER_CTX = PLANNER.CreateDefaultContext()


def _plan_fast(g, com, zs, zd, feet):
    fix(PLANNER, PLANNER_CTX, gait_state=list(g), com_state=com, simulated_zmp=zs, desired_zmp=zd,
        filtered_foot_positions=feet)
    return PLANNER.foot_targets_output.Eval(PLANNER_CTX).copy()


@FAST
@given(planner_case(phase=SINGLE))
def test_planner_kicking_foot_never_across_inner_boundary(case):
    """When eq. (8) acts (iota_y < 0) the kicking foot's target stays on its side of y_S +- y-bar."""
    g, com, zs, zd, feet = case
    out = _plan_fast(g, com, zs, zd, feet)
    k, p = g.kicking_foot, g.pivot_foot
    pivot_y = g.foot_xy(p)[1]
    y = out[2 * k + 1]
    if iota(com[1], zs[1], zd[1]) < 0.0:
        if k == LEFT:
            assert y >= pivot_y + CFG.inner_boundary_offset_m
        else:
            assert y <= pivot_y - CFG.inner_boundary_offset_m
    else:
        assert y == feet[2 * k + 1]  # held
    np.testing.assert_array_equal(out[2 * p:2 * p + 2], g.foot_xy(p))  # the pivot keeps its stand


@FAST
@given(planner_case(bound=far))
def test_planner_output_finite(case):
    """Finite inputs (|x| <= 1e3 m) give finite foot targets."""
    assert np.all(np.isfinite(_plan_fast(*case)))


# ----------------------------------------------------------------------------
# Walk-anywhere: the yaw targets and eq. (6)-(8) realigned around the planned landing (rule 4)

WA_CFG = WalkConfig().validate()
LIMITS = WA_CFG.step_limits()
# As add_walking_controller builds it for a commanded walk (no adaptive stepping).
WA_PLANNER = FootPlanner(WA_CFG.foot_location, land_on_circle=WA_CFG.land_on_circle, adaptive=None,
                         stride_m=WA_CFG.stride_m, lead_s=2.0 * WA_CFG.filter_tau_s, sole=WA_CFG.sole,
                         target_beyond=WA_CFG.walk_anywhere.target_beyond,
                         iota_deadband_m2=WA_CFG.walk_anywhere.iota_deadband_m2)


def _rot(yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


def commanded_swing(pivot=LEFT, pivot_pose=(0.0, FY, 0.0), kick0=(0.0, -FY, 0.0), landing=(0.1, -FY, 0.0),
                    kicking_yaw=None) -> GaitState:
    """A commanded single support: the pivot standing at its pose, the kicking foot from kick0 to the landing."""
    kick = kick0 if kicking_yaw is None else (kick0[0], kick0[1], kicking_yaw)
    left, right = (pivot_pose, kick) if pivot == LEFT else (kick, pivot_pose)
    return gait(phase=SINGLE, pivot=pivot, left=left[:2], right=right[:2], kick0=kick0[:2])._replace(
        commanded=1.0, left_yaw=left[2], right_yaw=right[2], kick0_yaw=kick0[2], landing_x=landing[0],
        landing_y=landing[1], landing_yaw=landing[2])


def test_planner_yaw_targets_are_the_standing_yaws_and_the_landing_yaw():
    """foot_yaw_targets: both standing yaws in double support; the kicking foot's landing yaw in a swing."""
    double = gait()._replace(commanded=1.0, left_yaw=0.3, right_yaw=-0.2, landing_yaw=0.9)
    np.testing.assert_array_equal(yaw_targets(double), [0.3, -0.2])
    right_swing = double._replace(phase=SINGLE, pivot=float(LEFT))
    np.testing.assert_array_equal(yaw_targets(right_swing), [0.3, 0.9])
    left_swing = double._replace(phase=SINGLE, pivot=float(RIGHT))
    np.testing.assert_array_equal(yaw_targets(left_swing, WA_PLANNER), [0.9, -0.2])
    np.testing.assert_array_equal(yaw_targets(single_right_swing()), [0.0, 0.0])  # the paper's walk: 0


def test_planner_commanded_iota_zero_aims_beyond_the_planned_landing():
    """iota = 0 on both axes: the kicking foot's target is the plan's landing, target_beyond of the step beyond."""
    pivot = (0.0, FY, 0.0)
    plan_ = plan_step(pivot, (0.0, -FY, 0.0), False, WalkCommand.goal(1.0, 0.0, 0.0), 0.0, LIMITS, WA_CFG.sole)
    landing = plan_.landing_pose(pivot)
    g = commanded_swing(landing=tuple(landing))
    same = (0.02, 0.0)
    out = plan(g, com=(*same, 0.0, 0.0), zs=same, zd=same, feet=[0.0, FY, 0.07, -0.03], planner=WA_PLANNER)
    beyond = WA_CFG.walk_anywhere.target_beyond
    expected_x = landing.x + beyond * (landing.x - 0.0)  # along p_K0 -> landing, p_K0 = (0, -FY)
    np.testing.assert_allclose(out, [0.0, FY, expected_x, -FY], rtol=0, atol=1e-15)
    assert landing.x == pytest.approx(0.1, abs=1e-15) and expected_x == pytest.approx(0.105, abs=1e-15)
    further = FootPlanner(WA_CFG.foot_location, sole=WA_CFG.sole, target_beyond=0.2)
    np.testing.assert_allclose(plan(g, com=(*same, 0, 0), zs=same, zd=same, planner=further)[2:],
                               [0.12, -FY], atol=1e-15)


@pytest.mark.parametrize("pivot_side", [LEFT, RIGHT])
def test_planner_commanded_target_turns_with_the_pivot(pivot_side):
    """A turned pivot: target = p_S + R(yaw_S) (u_L + b (u_L - u_K0), w_L + b (w_L - w_K0)) by hand."""
    psi, b = 0.5, WA_CFG.walk_anywhere.target_beyond
    side = -1.0 if pivot_side == LEFT else 1.0  # the kicking foot's side of the pivot
    p = np.array([0.2, 0.1])
    kick0_rel, landing_rel = (0.02, side * 0.09, 0.1 * side), (0.12, side * 0.095, -0.2 * side)

    def world(rel):
        return (*(p + _rot(psi) @ rel[:2]), psi + rel[2])
    g = commanded_swing(pivot=pivot_side, pivot_pose=(*p, psi), kick0=world(kick0_rel), landing=world(landing_rel))
    com = (*(p + _rot(psi) @ [0.03, 0.0]), 0.2, 0.1)
    out = plan(g, com=com, zs=com[:2], zd=com[:2], planner=WA_PLANNER)
    aim = np.array([landing_rel[0] + b * (landing_rel[0] - kick0_rel[0]),
                    landing_rel[1] + b * (landing_rel[1] - kick0_rel[1])])
    k = 1 - pivot_side
    np.testing.assert_allclose(out[2 * k:2 * k + 2], p + _rot(psi) @ aim, rtol=0, atol=1e-14)
    np.testing.assert_array_equal(out[2 * pivot_side:2 * pivot_side + 2], p)


def test_planner_commanded_held_target_put_on_the_grown_inner_boundary():
    """Eq. (8)'s y-bar grows with the sole's yaw: an aimed target inside it is put on it (right foot kicking)."""
    toe, heel, half = WA_CFG.sole
    landing_yaw = -0.4
    g = commanded_swing(landing=(0.05, FY - 0.075, landing_yaw))
    same = (0.02, 0.0)
    out = plan(g, com=(*same, 0, 0), zs=same, zd=same, planner=WA_PLANNER)
    # disjoint_lateral_offset for side -1: half (1 + |cos yaw|) + max(sin(yaw) toe, -sin(yaw) heel).
    s = math.sin(landing_yaw)
    grown = half * (1.0 + abs(math.cos(landing_yaw))) + max(s * toe, -s * heel) - 2.0 * half
    offset = WA_CFG.inner_boundary_offset_m + grown
    aim_w = -0.075 + WA_CFG.walk_anywhere.target_beyond * (-0.075 + 2 * FY)
    assert -aim_w < offset  # the aimed point is inside the grown boundary
    np.testing.assert_allclose(out[2:], [0.05 + 0.05 * 0.05, FY - offset], rtol=0, atol=1e-15)


def test_planner_commanded_iota_dead_band():
    """iota within iota_deadband_m2 below 0 counts as 0 (held at the aim); beyond it eq. (6) in the pivot frame."""
    g = commanded_swing()
    com = (0.05, FY, 0.0, 0.0)
    tiny = plan(g, com=com, zs=(0.0501, FY), zd=(0.0499, FY), planner=WA_PLANNER)  # iota_x = -1e-8
    np.testing.assert_allclose(tiny[2:], [0.105, -FY], atol=1e-15)
    no_band = FootPlanner(WA_CFG.foot_location, sole=WA_CFG.sole, iota_deadband_m2=0.0)
    strict = plan(g, com=com, zs=(0.0501, FY), zd=(0.0499, FY), planner=no_band)
    assert strict[2] == pytest.approx(WA_CFG.lambda_x * 0.0501, rel=1e-12)  # eq. (6), x_S = 0
    big = plan(g, com=com, zs=(0.06, FY), zd=(0.04, FY), planner=WA_PLANNER)  # iota_x = -1e-4
    assert big[2] == pytest.approx(WA_CFG.lambda_x * 0.06, rel=1e-12)


def test_planner_commanded_short_simulation_targets_are_constant_at_rest():
    """Simulated 20 ms with a commanded swing and iota = 0, the target stays on the aimed landing every tick."""
    out = simulate_open_loop(WA_PLANNER, {
        "com_state": [0.02, 0.0, 0.0, 0.0], "simulated_zmp": [0.02, 0.0], "desired_zmp": [0.02, 0.0],
        "gait_state": list(commanded_swing()), "filtered_foot_positions": FEET0}, 0.02)
    t, targets = out["foot_targets"]
    np.testing.assert_allclose(targets, [[0.0, FY, 0.105, -FY]] * len(t), atol=1e-15)
    np.testing.assert_array_equal(out["foot_yaw_targets"][1], [[0.0, 0.0]] * len(t))
