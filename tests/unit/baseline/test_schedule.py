"""simreg_drake.baseline.schedule: FootstepSchedule, the gait as a function of time, and ScheduledGait."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from simreg_drake.baseline.schedule import (FootstepSchedule, ScheduledGait, ScheduledStep, gait_state_at,
                                            scheduled_feet, zmp_reference_knots)
from simreg_drake.config import WalkConfig
from simreg_drake.core.gait import (DOUBLE, FOOT_NAMES, GAIT_STATE_SIZE, LEFT, RIGHT, SETTLED, SINGLE, SUPPORT_SIZE,
                                    WALKING, GaitState, Support)
from simreg_drake.errors import ConfigError, SimregError
from tests.helpers.systems import feedthrough, ports, simulate_open_loop, update_once

CFG = WalkConfig().validate()
FY = CFG.foot_y_m
T = CFG.control_period_s
EVENTS = [  # two steps, as a run logs them (a push row is ignored)
    {"t": 0.162, "event": "liftoff", "foot": "right", "x": 0.0, "y": -FY},
    {"t": 0.3, "event": "push", "foot": "", "x": 0.1, "y": 0.0, "fx": 1.0, "fy": 0.0, "duration": 0.1},
    {"t": 0.496, "event": "touchdown", "foot": "right", "x": 0.3, "y": -FY},
    {"t": 0.7, "event": "liftoff", "foot": "left", "x": 0.0, "y": FY},
    {"t": 1.1, "event": "touchdown", "foot": "left", "x": 0.6, "y": FY},
]


def make_schedule(events=EVENTS):
    return FootstepSchedule.from_events(events, CFG.initial_feet, CFG.first_swing_foot)


def make_gait(schedule, profile="ellipse"):
    return ScheduledGait(schedule, swing_height_m=CFG.swing_height_m, profile=profile, period_s=T)


SCHEDULE = make_schedule()


def test_schedule_from_events_pairs_liftoff_and_touchdown():
    """Each lift-off is paired with the next touchdown of its foot: foot, times, spots; the initial stance."""
    s = SCHEDULE
    assert s.steps == (ScheduledStep(RIGHT, 0.162, 0.496, (0.0, -FY), (0.3, -FY)),
                       ScheduledStep(LEFT, 0.7, 1.1, (0.0, FY), (0.6, FY)))
    assert (s.left_xy, s.right_xy, s.first_pivot) == ((0.0, FY), (0.0, -FY), LEFT)
    assert s.end_s == 1.1
    assert s.double_support_s() == pytest.approx(0.7 - 0.496)
    assert FootstepSchedule.from_events([], CFG.initial_feet, "left").first_pivot == RIGHT
    assert make_schedule(EVENTS[:4]).steps == s.steps[:1]  # a foot still in the air is left out
    assert make_schedule([]).end_s == 0.0 and make_schedule([]).double_support_s() == 0.2


@pytest.mark.parametrize("events", [
    [EVENTS[2]],                                   # touchdown without its lift-off
    [EVENTS[0], EVENTS[3]],                        # lift-off with a foot in the air
    [EVENTS[2], EVENTS[0]],                        # out of time order
    [EVENTS[0], dict(EVENTS[2], foot="left")],     # the other foot lands
])
def test_schedule_refuses_events_that_do_not_alternate(events):
    """Events out of order or not alternating lift-off / touchdown raise SimregError naming the schedule."""
    with pytest.raises(SimregError, match="^footstep schedule"):
        make_schedule(events)


def test_schedule_of_the_simreg_walk(nominal_pendulum):
    """The schedule of the undisturbed 8 s walk has its 6 steps, with their feet, times and spots."""
    schedule = make_schedule(nominal_pendulum.events)
    downs = [e for e in nominal_pendulum.events if e["event"] == "touchdown"]
    lifts = [e for e in nominal_pendulum.events if e["event"] == "liftoff"]
    assert len(schedule.steps) == len(downs) == 6
    for step, lo, td in zip(schedule.steps, lifts, downs):
        assert (step.liftoff_s, step.touchdown_s) == (lo["t"], td["t"])
        assert FOOT_NAMES[step.foot] == lo["foot"] == td["foot"]
        assert step.to_xy == (td["x"], td["y"]) and step.from_xy == (lo["x"], lo["y"])
    assert schedule.first_pivot == LEFT


def test_gait_state_at_follows_the_clock():
    """Double before a lift-off, single until touchdown, then the foot on its spot; SETTLED after the last."""
    s1 = SCHEDULE.steps[0]
    g = gait_state_at(SCHEDULE, s1.liftoff_s - 0.01)
    assert g.phase == DOUBLE and g.steps_done == 0 and g.stage == WALKING
    g = gait_state_at(SCHEDULE, s1.liftoff_s)
    assert g.phase == SINGLE and g.kicking_foot == s1.foot and g.kick0_xy == s1.from_xy
    assert g.radius == pytest.approx(np.hypot(*np.subtract(s1.to_xy, s1.from_xy)))
    g = gait_state_at(SCHEDULE, s1.touchdown_s)
    assert g.phase == DOUBLE and g.steps_done == 1 and g.pivot_foot == s1.foot
    assert g.foot_xy(s1.foot) == s1.to_xy
    g = gait_state_at(SCHEDULE, 100.0)
    assert g.steps_done == 2 and g.stage == SETTLED and (g.ref_x, g.ref_y) == (0.0, 0.0)


def test_scheduled_feet_swing_on_min_jerk_with_eq9_height():
    """Mid-swing the swing foot is half-way (minimum jerk) at the apex h; standing feet are at z = 0."""
    s1 = SCHEDULE.steps[0]
    feet = scheduled_feet(SCHEDULE, 0.5 * (s1.liftoff_s + s1.touchdown_s), CFG.swing_height_m)
    k = s1.foot
    assert feet[3 * k + 2] == pytest.approx(CFG.swing_height_m)  # apex mid-swing (eq. 9)
    assert feet[3 * k] == pytest.approx(0.5 * (s1.from_xy[0] + s1.to_xy[0]))
    assert feet[3 * (1 - k) + 2] == 0.0
    box = scheduled_feet(SCHEDULE, s1.liftoff_s + 0.5 * (s1.touchdown_s - s1.liftoff_s), 0.015, "box")
    assert box[3 * k + 2] == pytest.approx(0.015)
    np.testing.assert_allclose(scheduled_feet(SCHEDULE, 5.0, 0.01), [0.6, FY, 0.0, 0.3, -FY, 0.0])


def test_zmp_reference_through_the_soles():
    """ZMP knots: from the initial COM, on the pivot sole's centre, stationary at the final feet's middle."""
    times, points = zmp_reference_knots(SCHEDULE, CFG.sole, CFG.initial_com_m, 3.0)
    assert np.all(np.diff(times) > 0) and times[-1] >= 3.0
    assert points[:, 0].tolist() == CFG.initial_com_m
    assert np.allclose(points[:, -1], points[:, -2])
    centre = 0.5 * (CFG.sole_toe_m - CFG.sole_heel_m)
    s2 = SCHEDULE.steps[1]
    i = int(np.searchsorted(times, s2.liftoff_s))
    pivot = gait_state_at(SCHEDULE, s2.liftoff_s).foot_xy(1 - s2.foot)
    assert points[:, i] == pytest.approx([pivot[0] + centre, pivot[1]])
    assert points[:, -1] == pytest.approx([0.45 + centre, 0.0])


def test_scheduled_gait_ports_and_feedthrough():
    """ScheduledGait: no input; outputs gait_state, support, foot_targets (4), foot_positions (6)."""
    g = make_gait(SCHEDULE)
    assert ports(g) == ([], [("gait_state", GAIT_STATE_SIZE), ("support", SUPPORT_SIZE), ("foot_targets", 4),
                             ("foot_positions", 6)])
    assert feedthrough(g) == {}
    assert g.schedule is SCHEDULE
    with pytest.raises(ConfigError, match="^swing_profile"):
        make_gait(SCHEDULE, profile="square")


def test_scheduled_gait_update_sets_the_schedule_of_the_next_tick():
    """The update at t sets gait_state_at(t + T); support and landing spot follow; contexts are apart."""
    g = make_gait(SCHEDULE)
    ctx = g.CreateDefaultContext()
    s1 = SCHEDULE.steps[0]
    ctx.SetTime(s1.liftoff_s - T)
    new = GaitState(*update_once(g, ctx).tolist())
    assert new == gait_state_at(SCHEDULE, s1.liftoff_s)
    assert Support(*g.support_output.Eval(ctx).tolist()).grounded() == (True, False)
    assert g.foot_targets_output.Eval(ctx)[2 * s1.foot:2 * s1.foot + 2].tolist() == list(s1.to_xy)
    np.testing.assert_allclose(g.foot_positions_output.Eval(ctx), scheduled_feet(SCHEDULE, ctx.get_time(), 0.01))
    assert Support(*g.support_output.Eval(g.CreateDefaultContext()).tolist()).grounded() == (True, True)


def test_scheduled_gait_short_simulation_plays_the_schedule():
    """Simulated 1.2 s and logged, the phase changes exactly at the schedule's lift-offs and touchdowns."""
    t, rows = simulate_open_loop(make_gait(SCHEDULE), {}, 1.2)["gait_state"]
    phases = [GaitState(*r).phase for r in rows.tolist()]
    changes = [round(float(t[i]), 6) for i in range(1, len(t)) if phases[i] != phases[i - 1]]
    assert changes == [0.162, 0.496, 0.7, 1.1]


def test_scheduled_gait_two_contexts_side_by_side():
    """Contexts started at 0 and 0.4 s, advanced alternately, end as each alone; Eval changes nothing."""
    g = make_gait(SCHEDULE)

    def make(t0):
        ctx = g.CreateDefaultContext()
        ctx.SetTime(t0)
        return ctx

    def outputs(ctx):
        return [g.get_output_port(i).Eval(ctx).copy() for i in range(g.num_output_ports())]

    solo = []
    for t0 in (0.0, 0.4):
        ctx = make(t0)
        sim = Simulator(g, ctx)
        for k in range(1, 9):
            sim.AdvanceTo(t0 + 0.1 * k)
        solo.append(outputs(ctx))
    a, b = make(0.0), make(0.4)
    sim_a, sim_b = Simulator(g, a), Simulator(g, b)
    for k in range(1, 9):
        sim_a.AdvanceTo(0.1 * k)
        outputs(b)
        sim_b.AdvanceTo(0.4 + 0.1 * k)
        outputs(a)
    for got, want in zip((outputs(a), outputs(b)), solo):
        for x, y in zip(got, want):
            np.testing.assert_array_equal(x, y)
    assert not np.array_equal(outputs(a)[0], outputs(b)[0])
    before = a.get_discrete_state_vector().CopyToVector()
    outputs(a)
    g.EvalUniquePeriodicDiscreteUpdate(a)
    np.testing.assert_array_equal(a.get_discrete_state_vector().CopyToVector(), before)


def test_zmp_reference_without_steps_ends_stationary():
    """With no step the ZMP reference goes from the initial COM to the feet's middle: its last two knots are equal."""
    cfg = WalkConfig().validate()
    times, points = zmp_reference_knots(FootstepSchedule.from_events([], cfg.initial_feet, "right"), cfg.sole,
                                        cfg.initial_com_m, 3.0)
    assert times[0] == 0.0 and times[-1] == pytest.approx(3.0)
    np.testing.assert_allclose(points[:, -1], points[:, -2])
    np.testing.assert_allclose(points[:, -1], [0.5 * (cfg.sole_toe_m - cfg.sole_heel_m), 0.0])
