"""simreg_drake.extensions.terrain: the IK's targets lifted onto a sloped plane, the soles pitched to it."""

import math

import numpy as np
import pytest

from simreg_drake.errors import ConfigError
from simreg_drake.extensions.terrain import SlopeTargets, on_slope


def test_targets_follow_the_plane():
    """3 deg uphill: every height rises by tan(3 deg) x; x and y are unchanged; the soles pitch toe up."""
    a = math.radians(3.0)
    block = SlopeTargets(a)
    ctx = block.CreateDefaultContext()
    block.desired_com_input.FixValue(ctx, [0.5, 0.01, 0.26])
    block.foot_positions_input.FixValue(ctx, [0.45, 0.042, 0.01, 0.55, -0.042, 0.0])
    k = math.tan(a)
    assert np.allclose(block.desired_com_output.Eval(ctx), [0.5, 0.01, 0.26 + 0.5 * k])
    assert np.allclose(block.foot_positions_output.Eval(ctx), [0.45, 0.042, 0.01 + 0.45 * k, 0.55, -0.042, 0.55 * k])
    assert np.allclose(block.sole_pitch_output.Eval(ctx), [-a, -a])
    com, feet = on_slope([0.5, 0.01, 0.26], [0.45, 0.042, 0.01, 0.55, -0.042, 0.0], -a)
    assert com[2] == pytest.approx(0.26 - 0.5 * k) and feet[5] == pytest.approx(-0.55 * k)


def test_refuses_a_vertical_wall():
    """A slope of 0.5 rad or more is refused."""
    with pytest.raises(ConfigError, match="slope_rad"):
        SlopeTargets(0.6)
