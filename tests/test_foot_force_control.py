"""Tests of simreg_drake.foot_force_control (double-support foot force difference control, beyond the paper)."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from simreg_drake.errors import ConfigError
from simreg_drake.foot_force_control import (FootForceDifferenceControl, desired_left_share,
                                             force_difference_rate)

LEFT, RIGHT = (0.07, 0.042), (0.0, -0.042)
FEET = [0.07, 0.042, 0.0, 0.0, -0.042, 0.0]
DOUBLE = [*LEFT, *RIGHT, 1.0, 1.0]


def test_desired_left_share_is_the_lever_rule_clamped():
    """The left sole's share is the ZMP's position on the right-to-left segment, clamped to [0, 1]."""
    assert desired_left_share(LEFT, LEFT, RIGHT) == pytest.approx(1.0)
    assert desired_left_share(RIGHT, LEFT, RIGHT) == pytest.approx(0.0)
    assert desired_left_share((0.035, 0.0), LEFT, RIGHT) == pytest.approx(0.5)
    assert desired_left_share((0.2, 0.2), LEFT, RIGHT) == 1.0
    assert desired_left_share((0.0, 0.0), (0.0, 0.0), (0.0, 0.0)) == 0.5  # coincident soles


def test_force_difference_rate_lowers_the_underloaded_sole_and_leaks():
    """A left sole carrying less than its share gets dz decreasing at gain x error; dz alone leaks to 0."""
    # Wanted 75 % on the left of 40 N = 30 / 10 N, measured 20 / 20: error 20 N.
    assert force_difference_rate(0.0, 0.75, 20.0, 20.0, 1e-3, 0.2) == pytest.approx(-0.02)
    assert force_difference_rate(0.0, 0.75, 30.0, 10.0, 1e-3, 0.2) == pytest.approx(0.0)
    assert force_difference_rate(0.002, 0.5, 20.0, 20.0, 1e-3, 0.2) == pytest.approx(-0.01)


def _context(system, forces, support=DOUBLE, zmp=(0.0525, 0.021)):
    ctx = system.CreateDefaultContext()
    system.foot_positions_input.FixValue(ctx, FEET)
    system.support_input.FixValue(ctx, support)
    system.desired_zmp_input.FixValue(ctx, zmp)
    system.foot_normal_forces_input.FixValue(ctx, forces)
    return ctx


def test_ports_and_feedthrough():
    """Four inputs, one 6-vector output fed through only from foot_positions."""
    s = FootForceDifferenceControl(0.001, 1e-3, 0.2)
    names = [s.get_input_port(i).get_name() for i in range(s.num_input_ports())]
    assert names == ["foot_positions", "support", "desired_zmp", "foot_normal_forces"]
    assert s.foot_positions_output.size() == 6
    assert [s.HasDirectFeedthrough(i, 0) for i in range(4)] == [True, False, False, False]


def test_simulation_moves_the_soles_apart_and_two_contexts_stay_independent():
    """Under a weight split off the desired one dz grows (left lowered); a balanced context stays at 0."""
    s = FootForceDifferenceControl(0.001, 1e-3, 0.2)
    off = _context(s, [20.0, 20.0])    # wanted 75 % left: the left sole is lowered
    even = _context(s, [30.0, 10.0])   # already as wanted
    Simulator(s, off).AdvanceTo(0.01)
    Simulator(s, even).AdvanceTo(0.01)
    out = s.foot_positions_output.Eval(off)
    assert out[2] < 0.0 < out[5] and out[2] == pytest.approx(-out[5])
    np.testing.assert_allclose(out[[0, 1, 3, 4]], np.array(FEET)[[0, 1, 3, 4]])
    np.testing.assert_allclose(s.foot_positions_output.Eval(even), FEET, atol=1e-12)


def test_single_support_leaks_the_difference_away():
    """With one sole in the air dz decays to 0 (swing_leak_s) whatever the forces."""
    s = FootForceDifferenceControl(0.001, 1e-3, 0.2, swing_leak_s=0.01)
    ctx = _context(s, [40.0, 0.0], support=[*LEFT, *RIGHT, 1.0, 0.0])
    ctx.SetDiscreteState([0.004, 40.0, 0.0])
    Simulator(s, ctx).AdvanceTo(0.1)
    assert abs(ctx.get_discrete_state_vector()[0]) < 1e-6


def test_bad_arguments_name_the_field():
    """Non-positive periods, gains or leaks are refused naming the argument."""
    with pytest.raises(ConfigError, match="gain_m_per_ns"):
        FootForceDifferenceControl(0.001, 0.0, 0.2)
    with pytest.raises(ConfigError, match="leak_s"):
        FootForceDifferenceControl(0.001, 1e-3, -1.0)
