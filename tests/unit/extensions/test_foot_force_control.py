"""simreg_drake.extensions.foot_force_control: double-support foot force difference control (beyond the paper)."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from simreg_drake.core.gait import SUPPORT_SIZE, Support
from simreg_drake.errors import ConfigError
from simreg_drake.extensions.foot_force_control import (FootForceDifferenceControl, desired_left_share,
                                                        force_difference_rate)
from tests.helpers.systems import check_pure_and_side_by_side, feedthrough, ports, update_once

LEFT, RIGHT = (0.07, 0.042), (0.0, -0.042)
FEET = [0.07, 0.042, 0.0, 0.0, -0.042, 0.0]
DOUBLE = list(Support(*LEFT, *RIGHT, 1.0, 1.0))
ZMP_75 = (0.0525, 0.021)  # three quarters of the way from the right sole to the left one


def test_desired_left_share_is_the_lever_rule_clamped():
    """The left sole's share is the ZMP's position on the right-to-left segment, clamped to [0, 1]."""
    assert desired_left_share(LEFT, LEFT, RIGHT) == pytest.approx(1.0)
    assert desired_left_share(RIGHT, LEFT, RIGHT) == pytest.approx(0.0)
    assert desired_left_share((0.035, 0.0), LEFT, RIGHT) == pytest.approx(0.5)
    assert desired_left_share(ZMP_75, LEFT, RIGHT) == pytest.approx(0.75)
    assert desired_left_share((0.2, 0.2), LEFT, RIGHT) == 1.0
    assert desired_left_share((0.0, 0.0), (0.0, 0.0), (0.0, 0.0)) == 0.5  # coincident soles


def test_force_difference_rate_lowers_the_underloaded_sole_and_leaks():
    """A left sole carrying less than its share gets dz decreasing at gain x error; dz alone leaks to 0."""
    # Wanted 75 % on the left of 40 N = 30 / 10 N, measured 20 / 20: error 20 N.
    assert force_difference_rate(0.0, 0.75, 20.0, 20.0, 1e-3, 0.2) == pytest.approx(-0.02)
    assert force_difference_rate(0.0, 0.75, 30.0, 10.0, 1e-3, 0.2) == pytest.approx(0.0)
    assert force_difference_rate(0.002, 0.5, 20.0, 20.0, 1e-3, 0.2) == pytest.approx(-0.01)


def _context(system, forces, support=DOUBLE, zmp=ZMP_75, state=None):
    ctx = system.CreateDefaultContext()
    system.foot_positions_input.FixValue(ctx, FEET)
    system.support_input.FixValue(ctx, support)
    system.desired_zmp_input.FixValue(ctx, zmp)
    system.foot_normal_forces_input.FixValue(ctx, forces)
    if state is not None:
        ctx.SetDiscreteState(state)
    return ctx


def test_ports_and_feedthrough():
    """Four inputs, one 6-vector output fed through only from foot_positions."""
    s = FootForceDifferenceControl(0.001, 1e-3, 0.2)
    assert ports(s) == ([("foot_positions", 6), ("support", SUPPORT_SIZE), ("desired_zmp", 2),
                         ("foot_normal_forces", 2)], [("foot_positions", 6)])
    assert [s.HasDirectFeedthrough(i, 0) for i in range(4)] == [True, False, False, False]
    assert feedthrough(s)[("foot_positions", "foot_positions")]


def test_output_splits_dz_between_the_soles():
    """The output is the targets with left z + dz / 2 and right z - dz / 2 (dz the state)."""
    s = FootForceDifferenceControl(0.001, 1e-3, 0.2)
    ctx = _context(s, [20.0, 20.0], state=[0.004, 20.0, 20.0])
    np.testing.assert_allclose(s.foot_positions_output.Eval(ctx), [0.07, 0.042, 0.002, 0.0, -0.042, -0.002])


def test_one_update_is_an_euler_step_of_the_rate_on_filtered_forces():
    """One update low-passes the forces (alpha = T / filter) and steps dz by T times the rate of them."""
    T, gain, leak, filt = 0.001, 1e-3, 0.2, 0.02
    s = FootForceDifferenceControl(T, gain, leak, force_filter_s=filt)
    ctx = _context(s, [10.0, 30.0], state=[0.001, 20.0, 20.0])
    new = update_once(s, ctx)
    alpha = T / filt
    f_l, f_r = 20.0 + alpha * (10.0 - 20.0), 20.0 + alpha * (30.0 - 20.0)
    dz = 0.001 + T * force_difference_rate(0.001, 0.75, f_l, f_r, gain, leak)
    np.testing.assert_allclose(new, [dz, f_l, f_r], rtol=1e-12)


def test_simulation_moves_the_soles_apart_and_two_contexts_stay_independent():
    """Under a weight split off the desired one dz grows (left lowered); a balanced context stays at 0."""
    s = FootForceDifferenceControl(0.001, 1e-3, 0.2)
    off = _context(s, [20.0, 20.0], state=[0.0, 20.0, 20.0])    # wanted 75 % left: the left sole is lowered
    even = _context(s, [30.0, 10.0], state=[0.0, 30.0, 10.0])   # already as wanted
    Simulator(s, off).AdvanceTo(0.01)
    Simulator(s, even).AdvanceTo(0.01)
    out = s.foot_positions_output.Eval(off)
    assert out[2] < 0.0 < out[5] and out[2] == pytest.approx(-out[5])
    np.testing.assert_allclose(out[[0, 1, 3, 4]], np.array(FEET)[[0, 1, 3, 4]])
    np.testing.assert_allclose(s.foot_positions_output.Eval(even), FEET, atol=1e-12)
    check_pure_and_side_by_side(s, lambda: _context(s, [20.0, 20.0]), lambda: _context(s, [30.0, 10.0]), 0.01)


def test_single_support_leaks_the_difference_away():
    """With one sole in the air dz decays to 0 (swing_leak_s) whatever the forces."""
    s = FootForceDifferenceControl(0.001, 1e-3, 0.2, swing_leak_s=0.01)
    ctx = _context(s, [40.0, 0.0], support=list(Support(*LEFT, *RIGHT, 1.0, 0.0)), state=[0.004, 40.0, 0.0])
    Simulator(s, ctx).AdvanceTo(0.1)
    assert abs(ctx.get_discrete_state_vector()[0]) < 1e-6


def test_dz_is_held_within_its_bound():
    """A large force error cannot wind dz beyond max_dz_m (anti-windup)."""
    s = FootForceDifferenceControl(0.001, 1.0, 100.0, max_dz_m=0.002)
    ctx = _context(s, [0.0, 40.0], state=[0.0, 0.0, 40.0])
    Simulator(s, ctx).AdvanceTo(0.05)
    assert ctx.get_discrete_state_vector()[0] == pytest.approx(-0.002)


def test_bad_arguments_name_the_field():
    """Non-positive periods, gains or leaks are refused naming the argument."""
    with pytest.raises(ConfigError, match="^FootForceDifferenceControl gain_m_per_ns"):
        FootForceDifferenceControl(0.001, 0.0, 0.2)
    with pytest.raises(ConfigError, match="^FootForceDifferenceControl leak_s"):
        FootForceDifferenceControl(0.001, 1e-3, -1.0)
    with pytest.raises(ConfigError, match="^FootForceDifferenceControl period_s"):
        FootForceDifferenceControl(0.0, 1e-3, 0.2)
