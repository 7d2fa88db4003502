"""simreg_drake.extensions.toe_off: the rear heel lifted about the toe edge, the support reduced to it, the swing from it."""

import math

import numpy as np
import pytest

from simreg_drake.blocks.zmp_saturator import ZmpSaturator
from simreg_drake.core.gait import DOUBLE, SINGLE, WALKING, GaitState, support_region
from simreg_drake.core.polygon import Sole, point_in_polygon
from simreg_drake.errors import ConfigError
from simreg_drake.core.toe_off import pitched_offset
from simreg_drake.extensions.toe_off import ToeOff

EDGE = 0.0544
MAX = math.radians(20.0)


def _block(rate_dps=150.0):
    t = ToeOff(edge_m=EDGE, start_m=0.07, full_m=0.13, max_rad=MAX, rate_radps=math.radians(rate_dps),
               unpitch_theta=0.3, period_s=0.001)
    return t, t.CreateDefaultContext()


def _double(rear_x=0.0, front_x=0.1):
    # The left foot landed in front (pivot), the right one behind kicks next.
    return GaitState(DOUBLE, 0.0, front_x, 0.042, rear_x, -0.042, 0, 0, 0, 1, WALKING, front_x + 0.05, 0.042)


def _fix(t, ctx, zmp):
    """The rear (right) foot 0.13 m behind the desired COM in double support, the desired ZMP at ``zmp``."""
    t.gait_state_input.FixValue(ctx, list(_double()))
    t.desired_com_input.FixValue(ctx, [0.13, 0.0, 0.26])
    t.desired_zmp_input.FixValue(ctx, zmp)
    t.foot_positions_input.FixValue(ctx, [0.1, 0.042, 0.0, 0.0, -0.042, 0.0])


def _tick(t, ctx, n=1):
    for _ in range(n):
        ctx.get_mutable_discrete_state().SetFrom(t.EvalUniquePeriodicDiscreteUpdate(ctx))


def test_the_rear_heel_lifts_in_double_support_and_the_support_is_its_toe_edge():
    """COM 0.13 m ahead of the rear footprint, ZMP on the front sole: the rear sole pitches to 20 deg at the
    rate bound, its target moves about the toe edge, and toe_off flags it; the front sole stays flat."""
    t, ctx = _block()
    _fix(t, ctx, [0.09, 0.02])
    _tick(t, ctx, 10)
    assert t.sole_pitch_output.Eval(ctx)[1] == pytest.approx(10 * math.radians(150.0) * 0.001)  # rate-bounded
    _tick(t, ctx, 200)
    pitch = t.sole_pitch_output.Eval(ctx)
    assert pitch[1] == pytest.approx(MAX) and pitch[0] == 0.0
    feet = t.foot_positions_output.Eval(ctx)
    dx, dz = pitched_offset(MAX, EDGE)
    assert np.allclose(feet, [0.1, 0.042, 0.0, dx, -0.042, dz])
    assert list(t.toe_off_output.Eval(ctx)) == [0.0, 1.0]


def test_no_heel_lift_while_the_zmp_is_behind_the_toe_edge():
    """The desired ZMP still on the rear sole, behind its toe edge: the heel stays down."""
    t, ctx = _block()
    _fix(t, ctx, [0.03, -0.02])
    _tick(t, ctx, 50)
    assert list(t.sole_pitch_output.Eval(ctx)) == [0.0, 0.0]
    assert list(t.toe_off_output.Eval(ctx)) == [0.0, 0.0]


def test_the_swing_starts_from_the_pitched_sole():
    """At lift-off the kicking foot's target keeps its pitched pose (continuous), then flattens by theta = 0.3."""
    t, ctx = _block()
    _fix(t, ctx, [0.09, 0.02])
    _tick(t, ctx, 300)
    before = t.foot_positions_output.Eval(ctx).copy()
    g = _double()._replace(phase=SINGLE, kick0_x=0.0, kick0_y=-0.042, radius=0.2)
    t.gait_state_input.FixValue(ctx, list(g))
    _tick(t, ctx)
    assert np.allclose(t.foot_positions_output.Eval(ctx), before, atol=1e-12)
    assert list(t.toe_off_output.Eval(ctx)) == [0.0, 0.0]  # in the air: no support
    t.foot_positions_input.FixValue(ctx, [0.1, 0.042, 0.0, 0.03, -0.042, 0.01])  # theta = 0.15
    _tick(t, ctx)
    assert 0.0 < t.sole_pitch_output.Eval(ctx)[1] < MAX
    t.foot_positions_input.FixValue(ctx, [0.1, 0.042, 0.0, 0.07, -0.042, 0.015])  # theta = 0.35
    _tick(t, ctx)
    assert t.sole_pitch_output.Eval(ctx)[1] == 0.0
    assert np.allclose(t.foot_positions_output.Eval(ctx), [0.1, 0.042, 0.0, 0.07, -0.042, 0.015])


def test_saturator_keeps_the_zmp_on_the_toe_edge_support():
    """With the rear foot in toe-off, a simulated ZMP behind the toe edge goes onto the hull of that edge and the
    front sole: never onto the lifted heel's area."""
    sole = Sole(0.04, 0.035, 0.03)
    sat = ZmpSaturator(sole, EDGE)
    ctx = sat.CreateDefaultContext()
    support = [0.1, 0.042, 0.0, -0.042, 1.0, 1.0, 0.0, 0.0]
    sat.support_input.FixValue(ctx, support)
    sat.toe_off_input.FixValue(ctx, [0.0, 1.0])
    region = support_region(support, *sole, (0.0, 1.0), EDGE)
    assert np.min(region[:, 0]) == pytest.approx(EDGE)  # the rear sole's heel is not in it
    rng = np.random.default_rng(0)
    for q in rng.uniform([-0.06, -0.1], [0.16, 0.1], (200, 2)):
        sat.simulated_zmp_input.FixValue(ctx, q)
        z = sat.desired_zmp_output.Eval(ctx)
        assert z[0] >= EDGE - 1e-12
        assert point_in_polygon(region, z, tol=1e-9)
    # Unconnected (or flags off) it is the paper's hull of both soles.
    plain = ZmpSaturator(sole)
    c2 = plain.CreateDefaultContext()
    plain.support_input.FixValue(c2, support)
    plain.simulated_zmp_input.FixValue(c2, [-0.02, -0.04])
    assert np.allclose(plain.desired_zmp_output.Eval(c2), [-0.02, -0.04])


def test_refuses_bad_arguments():
    """start >= full or a lift of 1 rad or more is refused."""
    with pytest.raises(ConfigError, match="start_m"):
        ToeOff(edge_m=EDGE, start_m=0.2, full_m=0.1, max_rad=MAX)
    with pytest.raises(ConfigError, match="max_rad"):
        ToeOff(edge_m=EDGE, start_m=0.0, full_m=0.1, max_rad=1.2)
