"""Push recovery of the pendulum with adaptive stepping: whole walks, pushed (models.pendulum, experiments)."""

import numpy as np
import pytest

from simreg_drake.config import WalkConfig
from simreg_drake.core.gait import SETTLED, GaitState
from simreg_drake.core.push import Push
from simreg_drake.experiments.trials import classify
from simreg_drake.models.pendulum import run_walk

MID_STEP2_S = 0.816
"""Mid single support of the default walk's 2nd step (the left foot swinging, the right pivoting)."""


def walk(duration=8.0, pushes=(), **fields):
    return run_walk(WalkConfig().with_overrides(**fields), duration, pushes=pushes)


def touchdowns(result):
    return [e for e in result.events if e["event"] == "touchdown"]


def test_undisturbed_walk_keeps_the_paper_events():
    """With adaptive stepping on (the default) the undisturbed walk's events are those without it."""
    on, off = walk(5.0), walk(5.0, adaptive_stepping=False)
    assert on.config.adapts_steps and not off.config.adapts_steps
    assert on.events == off.events
    first_lift = next(e["t"] for e in on.events if e["event"] == "liftoff")
    assert abs(first_lift - 0.15) <= 0.05 and abs(touchdowns(on)[0]["t"] - 0.5) <= 0.1


def test_literal_reading_is_unchanged():
    """The literal reading is the paper as printed: adaptive stepping does not act on it."""
    on, off = walk(5.0, reading="literal"), walk(5.0, reading="literal", adaptive_stepping=False)
    assert on.events == off.events
    np.testing.assert_array_equal(on.com_state, off.com_state)


@pytest.mark.slow
def test_push_in_mid_swing_lengthens_the_step_under_way():
    """A forward push in mid swing lands the step under way farther than the undisturbed walk, within the bound."""
    undisturbed = touchdowns(walk())[1]
    pushed_run = walk(pushes=(Push.from_impulse(MID_STEP2_S, 4.0, 0.0, 0.1),))
    pushed = touchdowns(pushed_run)[1]
    assert pushed["foot"] == undisturbed["foot"] == "left"
    assert pushed["x"] > undisturbed["x"] + 0.05
    pivot_x = touchdowns(pushed_run)[0]["x"]
    assert pushed["x"] - pivot_x <= pushed_run.config.max_step_length_m + 1e-9
    assert classify(pushed_run, 8.0).survived
    # Without adaptive stepping the same push lands the foot on the circle of eq. (10) and the walk falls.
    fixed = walk(pushes=(Push.from_impulse(MID_STEP2_S, 4.0, 0.0, 0.1),), adaptive_stepping=False)
    assert touchdowns(fixed)[1]["x"] == pytest.approx(undisturbed["x"], abs=0.01)
    assert not classify(fixed, 8.0).survived


@pytest.mark.slow
def test_push_toward_the_stance_side_recovered_without_crossing():
    """A push to the right while the right foot pivots: recovered, the left foot always left of the right one,
    the grounded soles never overlapping."""
    r = walk(pushes=(Push.from_impulse(MID_STEP2_S, 1.6, 270.0, 0.1),))
    assert classify(r, 8.0).survived
    c = r.config
    gap = r.foot_positions[:, 1] - r.foot_positions[:, 4]  # left y - right y, swinging or standing
    assert gap.min() > 0.0
    standing = r.support[:, 1] - r.support[:, 3]  # where the feet stand (last touchdowns)
    assert standing.min() >= c.inner_boundary_offset_m - 1e-9
    # The right foot stepped out to the right: somewhere the feet stood wider than the initial stance.
    assert standing.max() > 2.0 * c.foot_y_m + 0.03
    # Without adaptive stepping the same push falls.
    assert not classify(walk(pushes=(Push.from_impulse(MID_STEP2_S, 1.6, 270.0, 0.1),),
                             adaptive_stepping=False), 8.0).survived


@pytest.mark.slow
def test_recovery_steps_beyond_steps_end_at_rest():
    """Pushed after its last step, the walk takes recovery steps beyond ``steps`` and comes to rest, standing."""
    base = walk(steps=2)
    t_stop = touchdowns(base)[-1]["t"] + 0.5
    r = walk(steps=2, pushes=(Push.from_impulse(t_stop, 6.0, 0.0, 0.1),))
    g = GaitState(*r.gait_state[-1].tolist())
    assert g.steps_done == 2 and g.recovery_steps >= 1
    assert len(touchdowns(r)) == 2 + g.recovery_steps
    assert g.stage == SETTLED
    assert classify(r, 8.0).survived
    # Without adaptive stepping the walk does not step again and falls.
    fixed = walk(steps=2, pushes=(Push.from_impulse(t_stop, 6.0, 0.0, 0.1),), adaptive_stepping=False)
    assert len(touchdowns(fixed)) == 2 and fixed.fell


def test_forward_push_at_short_strides_walks_on_and_stops():
    """The user's run: 6 steps of 0.2 m, 13.8 N forward for 0.1 s at 1.368 s (0.25 m/s): it walks on and stops."""
    pushes = (Push(1.368, 13.8, 0.0, 0.1),)
    r = walk(8.0, pushes, steps=6, stride_m=0.2)
    assert not r.fell
    assert GaitState(*r.gait_state[-1].tolist()).steps_done == 6
    assert classify(r, 8.0).survived
