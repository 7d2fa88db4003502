"""simreg_drake.blocks.foot_planner: FootPlanner, the kicking foot's target from the simulated ZMP (eq. 6-8)."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from simreg_drake.blocks.foot_planner import FootPlanner
from simreg_drake.config import WalkConfig
from simreg_drake.core.foot_location import iota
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


def _eq8(y_prime, y_bar, a, sign):
    d = y_prime - y_bar
    return y_bar + 0.5 * (d + sign * math.sqrt(d * d + a))


def test_planner_ports_and_feedthrough():
    """FootPlanner: five inputs (gait_state GAIT_STATE_SIZE) -> foot_targets(4), with feedthrough from every input."""
    for planner in (PLANNER, ADAPTIVE_PLANNER):
        assert ports(planner) == (
            [("com_state", 4), ("simulated_zmp", 2), ("desired_zmp", 2), ("gait_state", GAIT_STATE_SIZE),
             ("filtered_foot_positions", 4)], [("foot_targets", 4)])
        assert all(feedthrough(planner).values())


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
