"""simreg_drake.blocks.low_pass_filter: FootTargetFilter, 1 / (tau s + 1)^2 on the foot targets."""

import math

import numpy as np
from pydrake.systems.analysis import Simulator

from simreg_drake.blocks.low_pass_filter import FootTargetFilter
from simreg_drake.config import WalkConfig
from tests.helpers.systems import check_pure_and_side_by_side, feedthrough, ports

CFG = WalkConfig().validate()
TAU = CFG.filter_tau_s
FEET0 = np.array([0.0, CFG.foot_y_m, 0.0, -CFG.foot_y_m])


def test_filter_ports_and_feedthrough():
    """FootTargetFilter: foot_targets(4) -> filtered_foot_positions(4), no direct feedthrough."""
    f = FootTargetFilter(TAU, 4)
    assert ports(f) == ([("foot_targets", 4)], [("filtered_foot_positions", 4)])
    assert feedthrough(f) == {("foot_targets", "filtered_foot_positions"): False}
    assert ports(FootTargetFilter(TAU, 6))[1] == [("filtered_foot_positions", 6)]


def test_filter_derivatives_are_the_cascade():
    """Each stage is y' = (u - y) / tau: the first driven by the target, the second by the first."""
    f = FootTargetFilter(TAU, 4)
    ctx = f.CreateDefaultContext()
    f.foot_targets_input.FixValue(ctx, [1.0, 0.0, 0.0, 0.0])
    y1 = np.array([0.5, 0.0, 0.0, 0.0])
    y2 = np.array([0.2, 0.0, 0.0, 0.0])
    f.first.set_initial_output_value(f.GetMutableSubsystemContext(f.first, ctx), y1)
    f.second.set_initial_output_value(f.GetMutableSubsystemContext(f.second, ctx), y2)
    d = f.EvalTimeDerivatives(ctx).CopyToVector()
    np.testing.assert_allclose(sorted(d[[0, 4]]), sorted([(1.0 - 0.5) / TAU, (0.5 - 0.2) / TAU]), rtol=1e-12)
    np.testing.assert_allclose(f.filtered_foot_positions_output.Eval(ctx), y2)


def test_filter_step_response_matches_second_order():
    """The simulated step response is 1 - (1 + t/tau) exp(-t/tau) of 1/(tau s + 1)^2, to 1e-4."""
    f = FootTargetFilter(TAU, 4)
    sim = Simulator(f)
    ctx = sim.get_mutable_context()
    amp = np.array([1.0, -0.5, 0.3, 2.0])
    f.foot_targets_input.FixValue(ctx, amp)
    sim.get_mutable_integrator().set_maximum_step_size(1e-3)
    sim.Initialize()
    for t in np.linspace(0.005, 0.2, 40):
        sim.AdvanceTo(t)
        y = f.filtered_foot_positions_output.Eval(ctx)
        np.testing.assert_allclose(y, amp * (1 - (1 + t / TAU) * math.exp(-t / TAU)), rtol=0, atol=1e-4)


def test_filter_set_steady_output():
    """set_steady_output puts the output at the value with zero derivatives."""
    f = FootTargetFilter(TAU, 4)
    ctx = f.CreateDefaultContext()
    f.set_steady_output(ctx, FEET0)
    f.foot_targets_input.FixValue(ctx, FEET0)
    np.testing.assert_allclose(f.filtered_foot_positions_output.Eval(ctx), FEET0, atol=1e-15)
    np.testing.assert_allclose(f.EvalTimeDerivatives(ctx).CopyToVector(), 0.0, atol=1e-12)


def test_filter_two_contexts_side_by_side():
    """Two contexts (different targets) advanced alternately end as each does alone."""
    f = FootTargetFilter(TAU, 4)

    def make(target):
        def g():
            ctx = f.CreateDefaultContext()
            f.set_steady_output(ctx, FEET0)
            f.foot_targets_input.FixValue(ctx, target)
            return ctx
        return g
    check_pure_and_side_by_side(f, make(FEET0 + [0.3, 0.0, 0.0, 0.0]), make(FEET0 + [0.0, 0.0, 0.1, -0.01]), 0.05)
