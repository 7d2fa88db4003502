"""simreg_drake.extensions.bounded_swing: speed- and acceleration-bounded foot trajectories (beyond the paper)."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from simreg_drake.errors import ConfigError
from simreg_drake.extensions.bounded_swing import BoundedFootTrajectory, bounded_step
from tests.helpers.systems import check_pure_and_side_by_side, feedthrough, ports, update_once

FEET0 = [0.0, 0.04, 0.0, -0.04]


def test_bounded_step_reaches_the_target_at_rest_within_bounds():
    """The bounded trajectory arrives exactly, at rest, never faster than v_max nor harder than a_max."""
    T, vmax, amax = 1e-3, 1.0, 20.0
    p, v = (0.0, 0.0), (0.0, 0.0)
    target = (0.2, 0.05)
    speeds, accels = [], []
    for _ in range(1000):
        p_new, v_new = bounded_step(p, v, target, vmax, amax, T)
        speeds.append(math.hypot(*v_new))
        accels.append(math.hypot(v_new[0] - v[0], v_new[1] - v[1]) / T)
        p, v = p_new, v_new
        if p == target and v == (0.0, 0.0):
            break
    assert p == target and v == (0.0, 0.0)
    assert max(speeds) <= vmax + 1e-12
    assert max(accels[:-1]) <= amax + 1e-9  # the last tick stops on the target (a few mm/s)
    d = math.hypot(*target)
    t_min = d / vmax + vmax / amax  # trapezoid: accelerate, cruise, brake
    assert len(speeds) * T == pytest.approx(t_min, rel=0.05)


def test_bounded_step_on_the_target_stays():
    """A point at rest on its target stays there."""
    assert bounded_step((0.1, 0.2), (0.0, 0.0), (0.1, 0.2), 1.0, 10.0, 1e-3) == ((0.1, 0.2), (0.0, 0.0))


def test_ports_and_feedthrough():
    """foot_targets (size) -> filtered_foot_positions (size), from the discrete state only (no feedthrough)."""
    s = BoundedFootTrajectory(1e-3, 0.5, 10.0)
    assert ports(s) == ([("foot_targets", 4)], [("filtered_foot_positions", 4)])
    assert feedthrough(s) == {("foot_targets", "filtered_foot_positions"): False}


def test_one_update_is_one_bounded_step_per_foot():
    """One discrete update moves each (x, y) pair by bounded_step; the velocities are kept in the state."""
    s = BoundedFootTrajectory(1e-3, 0.5, 10.0)
    ctx = s.CreateDefaultContext()
    s.set_steady_output(ctx, FEET0)
    s.foot_targets_input.FixValue(ctx, [0.0, 0.04, 0.1, -0.04])
    new = update_once(s, ctx)
    (px, py), (vx, vy) = bounded_step((0.0, -0.04), (0.0, 0.0), (0.1, -0.04), 0.5, 10.0, 1e-3)
    np.testing.assert_allclose(new, [0.0, 0.04, px, py])
    np.testing.assert_allclose(ctx.get_discrete_state(1).get_value(), [0.0, 0.0, vx, vy])
    np.testing.assert_allclose(s.filtered_foot_positions_output.Eval(ctx), [0.0, 0.04, px, py])


def test_system_follows_its_target_in_a_short_simulation():
    """Steady output, then each foot pair moves on its own to its target and comes to rest there."""
    s = BoundedFootTrajectory(1e-3, 0.5, 10.0)
    ctx = s.CreateDefaultContext()
    s.set_steady_output(ctx, FEET0)
    s.foot_targets_input.FixValue(ctx, [0.0, 0.04, 0.1, -0.04])
    sim = Simulator(s, ctx)
    sim.AdvanceTo(0.1)
    out = s.filtered_foot_positions_output.Eval(sim.get_context())
    assert out[0:2] == pytest.approx([0.0, 0.04])
    assert 0.0 < out[2] < 0.1
    sim.AdvanceTo(0.5)
    assert s.filtered_foot_positions_output.Eval(sim.get_context()) == pytest.approx([0.0, 0.04, 0.1, -0.04])


def test_two_contexts_side_by_side():
    """Two contexts (different targets) advanced alternately end as each alone; Eval changes nothing."""
    s = BoundedFootTrajectory(1e-3, 0.5, 10.0)

    def make(target):
        def f():
            ctx = s.CreateDefaultContext()
            s.set_steady_output(ctx, FEET0)
            s.foot_targets_input.FixValue(ctx, target)
            return ctx
        return f
    check_pure_and_side_by_side(s, make([0.0, 0.04, 0.1, -0.04]), make([0.05, 0.06, 0.0, -0.04]), 0.05)


@pytest.mark.parametrize("args, name", [((0.0, 0.5, 10.0), "period_s"), ((1e-3, -1.0, 10.0), "max_speed_mps"),
                                        ((1e-3, 0.5, math.nan), "max_accel_mps2")])
def test_bad_arguments_name_the_argument(args, name):
    """Non-positive or non-finite bounds are refused naming the argument; an odd size too."""
    with pytest.raises(ConfigError, match=f"^BoundedFootTrajectory {name}"):
        BoundedFootTrajectory(*args)
    with pytest.raises(ConfigError, match="^BoundedFootTrajectory size"):
        BoundedFootTrajectory(1e-3, 0.5, 10.0, size=3)
