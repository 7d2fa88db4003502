"""simreg_drake.blocks.swing_foot: SwingFootTrajectory, the half-ellipse lift of eq. (9)-(10)."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from simreg_drake.blocks.swing_foot import SwingFootTrajectory
from simreg_drake.config import WalkConfig
from simreg_drake.core.gait import (DOUBLE, GAIT_STATE_SIZE, LEFT, RIGHT, SETTLED, SINGLE, STOPPING, WALKING,
                                    GaitState)
from simreg_drake.core.swing import box_swing_height, descent_height, height_with_clearance
from simreg_drake.errors import ConfigError
from tests.helpers.systems import feedthrough, fix, ports, simulate_open_loop

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
CFG = WalkConfig().validate()
FY = CFG.foot_y_m
H = CFG.swing_height_m
SWING = SwingFootTrajectory(H, "ellipse")


def gait(phase=DOUBLE, pivot=LEFT, left=(0.0, FY), right=(0.0, -FY), kick0=(0.0, 0.0), radius=0.0,
         stage=WALKING) -> GaitState:
    return GaitState(phase=phase, pivot=float(pivot), left_x=left[0], left_y=left[1], right_x=right[0],
                     right_y=right[1], kick0_x=kick0[0], kick0_y=kick0[1], radius=radius, steps_done=0.0,
                     stage=stage, ref_x=0.27, ref_y=FY)


def single_right_swing() -> GaitState:
    return gait(phase=SINGLE, pivot=LEFT, kick0=(0.0, -FY), radius=0.3)


def feet_out(g, feet, swing=SWING):
    ctx = swing.CreateDefaultContext()
    fix(swing, ctx, gait_state=list(g), filtered_foot_positions=feet)
    return swing.foot_positions_output.Eval(ctx).copy()


def test_swing_ports_and_feedthrough():
    """SwingFootTrajectory: gait_state, filtered_foot_positions(4), filtered_foot_yaws(2) -> foot_positions(6)
    from all three, foot_yaws(2) from the gait state and the yaws."""
    assert ports(SWING) == ([("gait_state", GAIT_STATE_SIZE), ("filtered_foot_positions", 4),
                             ("filtered_foot_yaws", 2)], [("foot_positions", 6), ("foot_yaws", 2)])
    for (i, o), v in feedthrough(SWING).items():
        assert v == (o == "foot_positions" or i != "filtered_foot_positions"), (i, o)


def test_swing_apex_half_way():
    """Half-way along the landing radius the kicking foot is at height h; the pivot stays at its stand, z = 0."""
    out = feet_out(single_right_swing(), [0.01, FY + 0.01, 0.15, -FY])
    np.testing.assert_allclose(out, [0.0, FY, 0.0, 0.15, -FY, H], atol=1e-15)


def test_swing_zero_height_at_landing_and_liftoff():
    """At theta = 0 and at the landing radius the kicking foot height is 0; in between eq. (9)."""
    assert feet_out(single_right_swing(), [0.0, FY, 0.0, -FY])[5] == 0.0
    assert feet_out(single_right_swing(), [0.0, FY, 0.3, -FY])[5] == 0.0
    assert feet_out(single_right_swing(), [0.0, FY, 0.075, -FY])[5] == pytest.approx(
        2 * H * math.sqrt(0.25 * 0.75), rel=1e-12)


def test_swing_double_support_grounded():
    """In double support both feet are at their standing positions with z = 0."""
    out = feet_out(gait(left=(0.3, FY), right=(0.0, -FY)), [0.2, 0.1, 0.1, -0.1])
    np.testing.assert_array_equal(out, [0.3, FY, 0.0, 0.0, -FY, 0.0])


def test_swing_left_foot_swing():
    """A left swing (pivot right) lifts the left foot; the right stays grounded."""
    g = gait(phase=SINGLE, pivot=RIGHT, right=(0.3, -FY), kick0=(0.0, FY), radius=0.6)
    np.testing.assert_allclose(feet_out(g, [0.3, FY, 0.3, -FY]), [0.3, FY, H, 0.3, -FY, 0.0], atol=1e-15)


def test_swing_box_profile():
    """Beyond the paper: profile 'box' lifts by the box profile of theta; an unknown profile is refused."""
    box = SwingFootTrajectory(0.015, "box")
    for x in (0.03, 0.15, 0.28):
        assert feet_out(single_right_swing(), [0.0, FY, x, -FY], box)[5] == pytest.approx(
            box_swing_height(x / 0.3, 0.015), rel=1e-12)
    with pytest.raises(ConfigError, match="^swing_profile"):
        SwingFootTrajectory(0.01, "square")


def test_swing_landing_by_descent():
    """Landing by descent: the box comes down to the clearance, then (arrival_t set) straight down in time."""
    c, v, d = 0.003, 0.05, 0.005
    swing = SwingFootTrajectory(0.015, "box", clearance_m=c, descent_mps=v, search_depth_m=d)
    g = single_right_swing()
    for x in (0.03, 0.2, 0.28, 0.3):
        assert feet_out(g, [0.0, FY, x, -FY], swing)[5] == pytest.approx(
            height_with_clearance(box_swing_height, x / 0.3, 0.015, c), rel=1e-12)
    assert feet_out(g, [0.0, FY, 0.3, -FY], swing)[5] == pytest.approx(c)
    arrived = g._replace(arrival_t=0.5)
    for t in (0.5, 0.52, 0.56, 0.7, 2.0):
        ctx = swing.CreateDefaultContext()
        ctx.SetTime(t)
        fix(swing, ctx, gait_state=list(arrived), filtered_foot_positions=[0.0, FY, 0.3, -FY])
        out = swing.foot_positions_output.Eval(ctx)
        np.testing.assert_allclose(out[:5], [0.0, FY, 0.0, 0.3, -FY])
        assert out[5] == pytest.approx(descent_height(c, v, t - 0.5, d), abs=1e-15)
    # Off (clearance 0): arrival_t is ignored and the profile lands at 0.
    assert feet_out(arrived, [0.0, FY, 0.3, -FY], SwingFootTrajectory(0.015, "box"))[5] == 0.0


def test_swing_short_simulation_draws_half_an_ellipse():
    """Simulated across the landing radius (0.1 s), the height is eq. (9) of theta: up to h and back."""
    out = simulate_open_loop(SwingFootTrajectory(H), {
        "gait_state": list(single_right_swing()),
        "filtered_foot_positions": ([0.0, 0.1], [[0.0, FY, 0.0, -FY], [0.0, FY, 0.3, -FY]])}, 0.1)
    t, feet = out["foot_positions"]
    theta = np.clip(t / 0.1, 0.0, 1.0)
    np.testing.assert_allclose(feet[:, 5], 2 * H * np.sqrt(theta * (1 - theta)), atol=1e-12)
    assert feet[:, 5].max() == pytest.approx(H, rel=1e-6)
    np.testing.assert_array_equal(feet[:, 2], 0.0)


coord = st.floats(-1.0, 1.0)
far = st.floats(-1e3, 1e3)
SWING_CTX = SWING.CreateDefaultContext()


@st.composite
def swing_case(draw, bound=coord):
    g = GaitState(phase=draw(st.sampled_from([DOUBLE, SINGLE])), pivot=float(draw(st.sampled_from([LEFT, RIGHT]))),
                  left_x=draw(coord), left_y=draw(coord), right_x=draw(coord), right_y=draw(coord),
                  kick0_x=draw(coord), kick0_y=draw(coord), radius=draw(st.floats(0.0, 1.0)),
                  steps_done=float(draw(st.integers(0, 10))), stage=draw(st.sampled_from([WALKING, STOPPING, SETTLED])),
                  ref_x=draw(coord), ref_y=draw(coord))
    return g, [draw(bound) for _ in range(4)]


def _swing_fast(g, feet):
    fix(SWING, SWING_CTX, gait_state=list(g), filtered_foot_positions=feet)
    return SWING.foot_positions_output.Eval(SWING_CTX).copy()


@FAST
@given(swing_case())
def test_swing_system_height_within_zero_and_h(case):
    """The kicking foot's z is in [0, h]; standing feet are at their stand with z = 0."""
    g, feet = case
    out = _swing_fast(g, feet)
    assert np.all(np.isfinite(out))
    for foot in (LEFT, RIGHT):
        z = out[3 * foot + 2]
        if g.is_single and foot == g.kicking_foot:
            assert 0.0 <= z <= H * (1 + 1e-15)
        else:
            assert z == 0.0
            np.testing.assert_array_equal(out[3 * foot:3 * foot + 2], g.foot_xy(foot))


@FAST
@given(swing_case(bound=far))
def test_swing_output_finite(case):
    """Finite inputs (|x| <= 1e3 m) give finite foot positions."""
    assert np.all(np.isfinite(_swing_fast(*case)))


# ----------------------------------------------------------------------------
# Walk-anywhere: theta by pose_swing_progress, the soles' yaws

YAW_LENGTH = 0.5 * (CFG.sole_toe_m + CFG.sole_heel_m)
WA_SWING = SwingFootTrajectory(H, "ellipse", yaw_length_m=YAW_LENGTH)
KICK0 = (0.0, -FY, 0.1)
LANDING = (0.12, -FY - 0.01, 0.4)


def commanded_right_swing(kick0=KICK0, landing=LANDING, left_yaw=0.25) -> GaitState:
    return single_right_swing()._replace(
        commanded=1.0, left_yaw=left_yaw, right_yaw=kick0[2], kick0_yaw=kick0[2], landing_x=landing[0],
        landing_y=landing[1], landing_yaw=landing[2], radius=0.0)


def swing_out(g, feet, yaws=None, swing=WA_SWING):
    """(foot_positions, foot_yaws); ``yaws`` None leaves filtered_foot_yaws unconnected."""
    ctx = swing.CreateDefaultContext()
    fix(swing, ctx, gait_state=list(g), filtered_foot_positions=feet)
    if yaws is not None:
        fix(swing, ctx, filtered_foot_yaws=yaws)
    return swing.foot_positions_output.Eval(ctx).copy(), swing.foot_yaws_output.Eval(ctx).copy()


def _between(theta):
    """The pose a fraction theta of the way from KICK0 to LANDING (position and yaw)."""
    return [a + theta * (b - a) for a, b in zip(KICK0, LANDING)]


@pytest.mark.parametrize("theta", [0.5, 0.25, 0.9])
def test_swing_commanded_theta_by_pose_progress(theta):
    """Commanded: the filtered pose theta of the way from kick0 to the landing pose gives eq. (9) at theta."""
    x, y, yaw = _between(theta)
    out, yaws = swing_out(commanded_right_swing(), [0.01, FY, x, y], [0.25, yaw])
    np.testing.assert_allclose(out, [0.0, FY, 0.0, x, y, 2 * H * math.sqrt(theta * (1 - theta))], rtol=1e-12,
                               atol=1e-15)
    np.testing.assert_allclose(yaws, [0.25, yaw], atol=1e-15)  # the standing yaw, the kicking foot's filtered one
    if theta == 0.5:
        assert out[5] == pytest.approx(H, rel=1e-12)


def test_swing_commanded_turn_in_place_progresses_by_the_yaw():
    """A turn in place (landing = lift-off point): theta = L |dyaw| / (L |dyaw_landing|)."""
    g = commanded_right_swing(kick0=(0.0, -FY, 0.0), landing=(0.0, -FY, 0.4))
    out, yaws = swing_out(g, [0.0, FY, 0.0, -FY], [0.25, 0.1])
    assert out[5] == pytest.approx(2 * H * math.sqrt(0.25 * 0.75), rel=1e-12)
    np.testing.assert_allclose(yaws, [0.25, 0.1])
    # The paper's theta would be 0 here (no distance): the yaw counts only when commanded.
    paper, _ = swing_out(g._replace(commanded=0.0, radius=0.3), [0.0, FY, 0.0, -FY], [0.25, 0.1])
    assert paper[5] == 0.0


def test_swing_commanded_unconnected_yaws_fall_back_to_kick0_yaw():
    """filtered_foot_yaws unconnected: the kicking yaw is kick0_yaw (theta of the position only), foot_yaws too."""
    x, y, _ = _between(0.5)
    out, yaws = swing_out(commanded_right_swing(), [0.0, FY, x, y])
    np.testing.assert_array_equal(yaws, [0.25, KICK0[2]])
    d = math.sqrt((x - KICK0[0]) ** 2 + (y - KICK0[1]) ** 2)
    full = math.sqrt((LANDING[0] - KICK0[0]) ** 2 + (LANDING[1] - KICK0[1]) ** 2
                     + (YAW_LENGTH * (LANDING[2] - KICK0[2])) ** 2)
    theta = d / full
    assert out[5] == pytest.approx(2 * H * math.sqrt(theta * (1 - theta)), rel=1e-12)
    assert theta < 0.5


def test_swing_foot_yaws_in_double_support_and_the_left_swing():
    """foot_yaws: both standing yaws in double support (the filtered ones ignored); a left swing's filtered yaw."""
    g = commanded_right_swing()._replace(phase=DOUBLE, right_yaw=-0.3)
    _, yaws = swing_out(g, [0.0, FY, 0.0, -FY], [1.0, 2.0])
    np.testing.assert_array_equal(yaws, [0.25, -0.3])
    left = g._replace(phase=SINGLE, pivot=float(RIGHT))
    _, yaws = swing_out(left, [0.0, FY, 0.0, -FY], [1.0, 2.0])
    np.testing.assert_array_equal(yaws, [1.0, -0.3])
    _, yaws = swing_out(single_right_swing(), [0.0, FY, 0.1, -FY], swing=SWING)  # the paper's walk
    np.testing.assert_array_equal(yaws, [0.0, 0.0])


def test_swing_commanded_short_simulation_follows_the_pose():
    """Simulated across the swing (0.1 s, pose and yaw ramped), the height is eq. (9) of the pose progress."""
    start = [0.0, FY, KICK0[0], KICK0[1]]
    end = [0.0, FY, LANDING[0], LANDING[1]]
    out = simulate_open_loop(SwingFootTrajectory(H, yaw_length_m=YAW_LENGTH), {
        "gait_state": list(commanded_right_swing()),
        "filtered_foot_positions": ([0.0, 0.1], [start, end]),
        "filtered_foot_yaws": ([0.0, 0.1], [[0.25, KICK0[2]], [0.25, LANDING[2]]])}, 0.1)
    t, feet = out["foot_positions"]
    theta = np.clip(t / 0.1, 0.0, 1.0)
    np.testing.assert_allclose(feet[:, 5], 2 * H * np.sqrt(theta * (1 - theta)), atol=1e-9)
    _, yaws = out["foot_yaws"]
    np.testing.assert_allclose(yaws[:, 1], KICK0[2] + theta * (LANDING[2] - KICK0[2]), atol=1e-12)
    np.testing.assert_array_equal(yaws[:, 0], 0.25)
