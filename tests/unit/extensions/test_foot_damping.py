"""simreg_drake.extensions.foot_damping: foot damping control of the full body's soles (beyond the paper)."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from simreg_drake.config import FullBodyConfig
from simreg_drake.core.foot_damping import damping_rates
from simreg_drake.core.gait import SUPPORT_SIZE, Support
from simreg_drake.errors import ConfigError
from simreg_drake.extensions.foot_damping import FootDampingControl
from tests.helpers.systems import check_pure_and_side_by_side, feedthrough, ports, update_once

LEFT, RIGHT = (0.1, 0.042), (0.0, -0.042)
SINGLE_LEFT = list(Support(*LEFT, *RIGHT, 1.0, 0.0))
DOUBLE = list(Support(*LEFT, *RIGHT, 1.0, 1.0))
SOLE = dict(toe_m=0.04, heel_m=0.035, side_m=0.03)
# 50 N on the left sole 1 cm ahead of and 1 cm left of its foot point, none on the right.
AHEAD_LEFT = [50.0, 50.0 * 0.01, -50.0 * 0.01, 0.0, 0.0, 0.0]


def _system(**kw):
    return FootDampingControl(0.001, 10.0, 1.0, math.radians(8.0), **SOLE, **kw)


def _context(s, wrenches=AHEAD_LEFT, support=SINGLE_LEFT, zmp=LEFT, state=None, pitch=None):
    ctx = s.CreateDefaultContext()
    s.foot_wrenches_input.FixValue(ctx, wrenches)
    s.desired_zmp_input.FixValue(ctx, zmp)
    s.support_input.FixValue(ctx, support)
    if pitch is not None:
        s.sole_pitch_input.FixValue(ctx, pitch)
    if state is not None:
        ctx.SetDiscreteState(state)
    return ctx


def test_ports_and_feedthrough():
    """Four inputs, two outputs; only the upstream sole_pitch feeds through (to sole_pitch)."""
    s = _system()
    assert ports(s) == ([("foot_wrenches", 6), ("desired_zmp", 2), ("support", SUPPORT_SIZE), ("sole_pitch", 2)],
                        [("sole_pitch", 2), ("sole_roll", 2)])
    ft = feedthrough(s)
    assert ft[("sole_pitch", "sole_pitch")]
    assert not any(v for (i, o), v in ft.items() if i != "sole_pitch")


def test_outputs_are_the_state_plus_the_upstream_pitch():
    """sole_pitch = the state's pitch (+ the upstream pitch when connected), sole_roll = the state's roll."""
    s = _system()
    state = [0.01, -0.02, 0.03, -0.04]
    np.testing.assert_allclose(s.sole_pitch_output.Eval(_context(s, state=state)), [0.01, -0.02])
    np.testing.assert_allclose(s.sole_pitch_output.Eval(_context(s, state=state, pitch=[0.1, 0.2])), [0.11, 0.18])
    np.testing.assert_allclose(s.sole_roll_output.Eval(_context(s, state=state)), [0.03, -0.04])


def test_single_support_update_is_an_euler_step_of_the_rates():
    """The stance sole steps pitch and roll by T times the damping rates; the swing sole returns to level."""
    s = _system(return_s=0.01)
    ctx = _context(s, state=[0.001, 0.02, 0.002, -0.01])
    new = update_once(s, ctx)
    dp, dr = damping_rates(0.001, 0.002, 50.0, (0.01, 0.01), (0.0, 0.0), 10.0, 1.0)
    np.testing.assert_allclose(new, [0.001 + 0.001 * dp, 0.02 * 0.9, 0.002 + 0.001 * dr, -0.01 * 0.9], rtol=1e-12)
    assert new[0] < 0.001 and new[2] > 0.002  # toe up, left edge up


def test_double_support_turns_the_roll_only():
    """In double support a loaded sole's roll follows its pressure, its pitch is held."""
    s = _system()
    new = update_once(s, _context(s, support=DOUBLE, state=[0.01, 0.0, 0.0, 0.0]))
    assert new[0] == 0.01 and new[2] > 0.0 and new[1] == 0.0 and new[3] == 0.0


def test_an_unloaded_grounded_sole_is_held():
    """A sole down in the support but carrying less than min_load_n keeps its angles."""
    s = _system()
    light = [2.0, 0.1, -0.1, 0.0, 0.0, 0.0]
    assert update_once(s, _context(s, wrenches=light, state=[0.01, 0.0, 0.02, 0.0]))[[0, 2]].tolist() == [0.01, 0.02]


def test_simulation_saturates_at_the_limit_and_two_contexts_stay_independent():
    """Pressure that never moves winds the angles to the limit, not beyond; a balanced context stays level."""
    s = FootDampingControl(0.001, 0.1, 100.0, math.radians(2.0), **SOLE)
    pushed = _context(s)
    balanced = _context(s, wrenches=[50.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    Simulator(s, pushed).AdvanceTo(0.2)
    Simulator(s, balanced).AdvanceTo(0.2)
    lim = math.radians(2.0)
    np.testing.assert_allclose(s.angles(pushed), [-lim, 0.0, lim, 0.0], atol=1e-12)
    np.testing.assert_allclose(s.angles(balanced), [0.0] * 4, atol=1e-12)
    check_pure_and_side_by_side(s, lambda: _context(s), lambda: _context(s, wrenches=[50.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
                                0.01)


def test_bad_arguments_name_the_field():
    """Non-positive periods, dampings, leaks or limits are refused naming the argument."""
    with pytest.raises(ConfigError, match="^FootDampingControl damping_nms_per_rad"):
        FootDampingControl(0.001, 0.0, 1.0, 0.1, **SOLE)
    with pytest.raises(ConfigError, match="^FootDampingControl leak_s"):
        FootDampingControl(0.001, 10.0, -1.0, 0.1, **SOLE)
    with pytest.raises(ConfigError, match="^FootDampingControl limit_rad"):
        FootDampingControl(0.001, 10.0, 1.0, float("nan"), **SOLE)


def test_config_fields_are_validated():
    """full_body.foot_damping_* out of range is a ConfigError naming the field and the range."""
    with pytest.raises(ConfigError, match=r"full_body.foot_damping_nms_per_rad: must be >= 0"):
        FullBodyConfig(foot_damping_nms_per_rad=-1.0).validate()
    with pytest.raises(ConfigError, match=r"full_body.foot_damping_limit_deg: must be in \(0, 30\]"):
        FullBodyConfig(foot_damping_limit_deg=45.0).validate()
    with pytest.raises(ConfigError, match=r"full_body.foot_damping_leak_s"):
        FullBodyConfig(foot_damping_leak_s=0.0).validate()
