"""The baseline's strongest form: re-planning changes nothing, and its schedule keeps the legs' step bounds (baseline.*)."""

import numpy as np
import pytest
from pydrake.planning import ZmpPlanner
from pydrake.trajectories import PiecewisePolynomial

from simreg_drake.baseline.schedule import FootstepSchedule, ScheduledStep, zmp_reference_knots
from simreg_drake.baseline.zmp_preview import DEFAULT_COMDD_WEIGHT, DEFAULT_ZMP_WEIGHT
from simreg_drake.config import WalkConfig
from simreg_drake.core.gait import LEFT, RIGHT
from simreg_drake.core.stepping import StepBounds
from simreg_drake.errors import SimregError

CONFIG = WalkConfig().validate()


def schedule(step_x=0.3, swing_s=0.2):
    """Three steps of ``step_x`` from the initial stance, each swing ``swing_s`` long."""
    feet = {LEFT: (0.0, 0.045), RIGHT: (0.0, -0.045)}
    steps, t, foot, x = [], 0.2, RIGHT, 0.0
    for _ in range(3):
        x += step_x
        to = (x, feet[foot][1])
        steps.append(ScheduledStep(foot, t, t + swing_s, feet[foot], to))
        feet[foot] = to
        t += swing_s + 0.2
        foot = 1 - foot
    return FootstepSchedule((0.0, 0.045), (0.0, -0.045), LEFT, tuple(steps))


def plan(times, points, t0, x0):
    """ZmpPlanner planned on the reference from t0 on, starting at the COM state x0."""
    ref = PiecewisePolynomial.FirstOrderHold(times, points)
    keep = times > t0 + 1e-9
    tt = np.concatenate([[t0], times[keep]])
    pp = np.column_stack([ref.value(t0)[:, 0], points[:, keep]])
    planner = ZmpPlanner()
    planner.Plan(PiecewisePolynomial.FirstOrderHold(tt, pp), np.asarray(x0, float), CONFIG.com_height_m,
                 CONFIG.gravity_mps2, DEFAULT_ZMP_WEIGHT * np.eye(2), DEFAULT_COMDD_WEIGHT * np.eye(2))
    return planner


def test_replanning_from_the_measured_state_gives_the_same_policy():
    """Re-planned at a touchdown from another COM state, ZmpPlanner's optimal COM acceleration is the same:
    the policy of this linear system does not depend on the plan's initial state."""
    s = schedule()
    times, points = zmp_reference_knots(s, CONFIG.sole, CONFIG.initial_com_m, 4.0)
    first = plan(times, points, 0.0, [0.0, 0.0, 0.0, 0.0])
    t1 = s.steps[0].touchdown_s
    again = plan(times, points, t1, [0.35, 0.05, 0.9, -0.3])
    rng = np.random.default_rng(3)
    for _ in range(50):
        t = rng.uniform(t1, 3.5)
        x = np.array([0.3, 0.0, 0.6, 0.0]) + rng.normal(size=4) * [0.2, 0.05, 0.4, 0.2]
        np.testing.assert_allclose(again.ComputeOptimalCoMdd(t, x), first.ComputeOptimalCoMdd(t, x),
                                   rtol=1e-9, atol=1e-9)


def test_schedule_within_the_step_bounds():
    """A schedule of 0.3 m steps in 0.2 s swings keeps the default bounds; longer, wider or faster ones do not."""
    bounds = StepBounds(CONFIG.max_step_length_m, CONFIG.max_step_width_m, CONFIG.min_swing_s)
    assert schedule().check_step_bounds(bounds) is not None
    with pytest.raises(SimregError, match="step 1 .* lands \\+0.500 m along"):
        schedule(step_x=0.5).check_step_bounds(bounds)
    with pytest.raises(SimregError, match="step 1"):
        schedule(swing_s=0.1).check_step_bounds(bounds)
    wide = FootstepSchedule((0.0, 0.045), (0.0, -0.045), LEFT,
                            (ScheduledStep(RIGHT, 0.2, 0.4, (0.0, -0.045), (0.2, -0.3)),))
    with pytest.raises(SimregError, match="across"):
        wide.check_step_bounds(bounds)
