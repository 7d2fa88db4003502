"""simreg_drake.baseline.zmp_preview: Drake's ZmpPlanner and its optimal policy as a commanded ZMP."""

import numpy as np
import pytest

from simreg_drake.baseline.schedule import FootstepSchedule, zmp_reference_knots
from simreg_drake.baseline.zmp_preview import ZmpPreviewController, plan_zmp_preview
from simreg_drake.config import WalkConfig
from simreg_drake.errors import ConfigError
from tests.helpers.systems import check_pure_and_side_by_side, feedthrough, fix, ports, simulate_open_loop, update_once

CFG = WalkConfig().validate()
FY = CFG.foot_y_m
HORIZON = 3.0
EVENTS = [{"t": 0.162, "event": "liftoff", "foot": "right", "x": 0.0, "y": -FY},
          {"t": 0.496, "event": "touchdown", "foot": "right", "x": 0.3, "y": -FY},
          {"t": 0.7, "event": "liftoff", "foot": "left", "x": 0.0, "y": FY},
          {"t": 1.1, "event": "touchdown", "foot": "left", "x": 0.6, "y": FY}]
SCHEDULE = FootstepSchedule.from_events(EVENTS, CFG.initial_feet, CFG.first_swing_foot)


def make_controller(**kwargs):
    return ZmpPreviewController(SCHEDULE, HORIZON, com_height_m=CFG.com_height_m, gravity_mps2=CFG.gravity_mps2,
                                sole=CFG.sole, initial_com_m=CFG.initial_com_m, period_s=CFG.control_period_s,
                                **kwargs)


CONTROLLER = make_controller()


def test_ports_and_feedthrough():
    """Input com_state (4); outputs zmp_command, nominal_com, reference_zmp (2), none fed through."""
    assert ports(CONTROLLER) == ([("com_state", 4)], [("zmp_command", 2), ("nominal_com", 2), ("reference_zmp", 2)])
    assert not any(feedthrough(CONTROLLER).values())


def test_update_is_drakes_policy_as_a_zmp():
    """The update's ZMP is p - comdd / omega^2 of ZmpPlanner's optimal comdd; outputs are the plan's."""
    ctx = CONTROLLER.CreateDefaultContext()
    ctx.SetTime(0.5)
    x = np.array([0.1, 0.02, 0.3, -0.1])
    fix(CONTROLLER, ctx, com_state=x)
    planner = CONTROLLER.planner
    expected = planner.comdd_to_cop(x, planner.ComputeOptimalCoMdd(0.5, x))
    assert update_once(CONTROLLER, ctx) == pytest.approx(expected, abs=1e-12)
    np.testing.assert_allclose(CONTROLLER.zmp_command(0.5, x), x[:2] - planner.ComputeOptimalCoMdd(0.5, x) / CFG.omega2)
    assert CONTROLLER.nominal_com_output.Eval(ctx) == pytest.approx(planner.get_nominal_com().value(0.5)[:, 0])
    assert CONTROLLER.reference_zmp_output.Eval(ctx) == pytest.approx(planner.get_desired_zmp().value(0.5)[:, 0])
    assert CONTROLLER.zmp_command_output.Eval(CONTROLLER.CreateDefaultContext()).tolist() == CFG.initial_com_m


def test_plan_follows_the_reference_through_the_soles():
    """The plan's desired ZMP is the first-order hold of the schedule's knots; after its end the last instant holds."""
    planner = plan_zmp_preview(SCHEDULE, HORIZON, com_height_m=CFG.com_height_m, gravity_mps2=CFG.gravity_mps2,
                               sole=CFG.sole)
    times, points = zmp_reference_knots(SCHEDULE, CFG.sole, CFG.initial_com_m, HORIZON)
    for i in (1, 3, len(times) - 1):
        assert planner.get_desired_zmp().value(times[i])[:, 0] == pytest.approx(points[:, i], abs=1e-12)
    ctx = CONTROLLER.CreateDefaultContext()
    ctx.SetTime(100.0)
    assert CONTROLLER.reference_zmp_output.Eval(ctx) == pytest.approx(points[:, -1], abs=1e-12)


def test_bad_weights_are_refused_naming_them():
    """A non-positive ZMP or COM-acceleration weight is refused naming it."""
    with pytest.raises(ConfigError, match="^zmp_weight"):
        make_controller(zmp_weight=0.0)
    with pytest.raises(ConfigError, match="^comdd_weight"):
        make_controller(comdd_weight=-1.0)


def test_short_simulation_holds_each_ticks_command():
    """Simulated 0.3 s at rest, each logged command is the policy's of the tick before (held)."""
    x0 = [*CFG.initial_com_m, 0.0, 0.0]
    t, zmp = simulate_open_loop(make_controller(), {"com_state": x0}, 0.3)["zmp_command"]
    assert zmp[0].tolist() == CFG.initial_com_m
    for i in (1, 100, 200, 300):
        np.testing.assert_allclose(zmp[i], CONTROLLER.zmp_command(t[i] - CFG.control_period_s, x0), atol=1e-12)
    assert np.ptp(zmp[:, 1]) > 0.0  # the command moves with the plan


def test_two_contexts_side_by_side():
    """Two contexts (different measured COM) advanced alternately end as each alone; Eval changes nothing."""
    def make(x):
        def f():
            ctx = CONTROLLER.CreateDefaultContext()
            fix(CONTROLLER, ctx, com_state=x)
            return ctx
        return f
    check_pure_and_side_by_side(CONTROLLER, make([0.0, 0.0, 0.0, 0.0]), make([0.02, -0.01, 0.1, 0.0]), 0.01)
