"""Tests of the time-slaved baseline (issue 5): the footstep schedule, its systems, and push outcomes."""

import numpy as np
import pytest

from simreg_drake import gait_state as gs
from simreg_drake.baseline_diagram import build_zmp_preview_diagram, controller_outputs
from simreg_drake.config import WalkConfig
from simreg_drake.errors import SimregError
from simreg_drake.footstep_schedule import (FootstepSchedule, ScheduledGait, gait_state_at, scheduled_feet,
                                            zmp_reference_knots)
from simreg_drake.kernels import point_in_polygon
from simreg_drake.push import Push
from simreg_drake.sweep import TrialSpec, nominal_result, push_phase_times, run_trial
from simreg_drake.walk import simulate_walking
from simreg_drake.zmp_preview import ZmpPreviewController
from simreg_drake.zmp_saturator import support_region

CFG = WalkConfig().validate()
DURATION = 8.0


@pytest.fixture(scope="module")
def nominal():
    return nominal_result("pendulum", CFG, DURATION)


@pytest.fixture(scope="module")
def schedule(nominal):
    return FootstepSchedule.from_events(nominal.events, CFG)


def test_schedule_from_events_pairs_liftoff_and_touchdown(nominal, schedule):
    """The schedule has one step per touchdown of the simreg walk, with its foot, times and spots."""
    downs = [e for e in nominal.events if e["event"] == "touchdown"]
    lifts = [e for e in nominal.events if e["event"] == "liftoff"]
    assert len(schedule.steps) == len(downs) == 6
    for step, lo, td in zip(schedule.steps, lifts, downs):
        assert (step.liftoff_s, step.touchdown_s) == (lo["t"], td["t"])
        assert gs.FOOT_NAMES[step.foot] == lo["foot"] == td["foot"]
        assert step.to_xy == (td["x"], td["y"]) and step.from_xy == (lo["x"], lo["y"])
    assert schedule.first_pivot == gs.LEFT
    with pytest.raises(SimregError, match="without its lift-off"):
        FootstepSchedule.from_events(downs[:1], CFG)


def test_gait_state_at_follows_the_clock(schedule):
    """gait_state_at: double support before a lift-off, single on the other foot until touchdown,
    then the foot stands where scheduled, steps counted, SETTLED after the last one."""
    s1 = schedule.steps[0]
    g = gait_state_at(schedule, s1.liftoff_s - 0.01)
    assert g[gs.PHASE] == gs.DOUBLE and g[gs.STEPS_DONE] == 0
    g = gait_state_at(schedule, s1.liftoff_s)
    assert g[gs.PHASE] == gs.SINGLE and gs.kicking(g) == s1.foot
    assert g[gs.RADIUS] == pytest.approx(np.hypot(*np.subtract(s1.to_xy, s1.from_xy)))
    g = gait_state_at(schedule, s1.touchdown_s)
    assert g[gs.PHASE] == gs.DOUBLE and g[gs.STEPS_DONE] == 1 and gs.pivot(g) == s1.foot
    assert tuple(gs.foot_xy(g, s1.foot)) == s1.to_xy
    g = gait_state_at(schedule, 100.0)
    assert g[gs.STEPS_DONE] == 6 and g[gs.STAGE] == gs.SETTLED
    feet = scheduled_feet(schedule, 0.5 * (s1.liftoff_s + s1.touchdown_s), CFG.swing_height_m)
    k = s1.foot
    assert feet[3 * k + 2] == pytest.approx(CFG.swing_height_m)  # apex mid-swing (eq. 9)
    assert feet[3 * k] == pytest.approx(0.5 * (s1.from_xy[0] + s1.to_xy[0]))


def test_zmp_reference_through_the_soles(schedule):
    """The ZMP reference knots stand on the pivot sole's centre in single support, start at the
    initial COM, end stationary at the final feet's middle."""
    times, points = zmp_reference_knots(schedule, CFG, DURATION)
    assert np.all(np.diff(times) > 0) and times[-1] >= DURATION
    assert points[:, 0].tolist() == CFG.initial_com_m
    assert np.allclose(points[:, -1], points[:, -2])
    centre = 0.5 * (CFG.sole_toe_m - CFG.sole_heel_m)
    s2 = schedule.steps[1]
    i = int(np.searchsorted(times, s2.liftoff_s))
    pivot = gs.foot_xy(gait_state_at(schedule, s2.liftoff_s), 1 - s2.foot)
    assert points[:, i] == pytest.approx([pivot[0] + centre, pivot[1]])


def test_scheduled_gait_ports_and_update(schedule):
    """ScheduledGait: outputs gait_state (13), support (6), foot_targets (4), foot_positions (6); the
    update at t sets the schedule of t + T (logged events fall on the schedule's times)."""
    g = ScheduledGait(CFG, schedule)
    assert g.num_input_ports() == 0
    assert [(g.get_output_port(i).get_name(), g.get_output_port(i).size()) for i in range(g.num_output_ports())] == [
        ("gait_state", gs.SIZE), ("support", 6), ("foot_targets", 4), ("foot_positions", 6)]
    ctx = g.CreateDefaultContext()
    s1 = schedule.steps[0]
    ctx.SetTime(s1.liftoff_s - CFG.control_period_s)
    ctx.SetDiscreteState(g.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).CopyToVector())
    assert g.support_output.Eval(ctx)[4:6].tolist() == ([1.0, 0.0] if s1.foot == gs.RIGHT else [0.0, 1.0])
    assert g.foot_targets_output.Eval(ctx)[2 * s1.foot:2 * s1.foot + 2].tolist() == list(s1.to_xy)
    other = g.CreateDefaultContext()
    assert g.support_output.Eval(other)[4:6].tolist() == [1.0, 1.0]


def test_zmp_preview_controller_is_drakes_policy_as_a_zmp(schedule):
    """ZmpPreviewController: input com_state (4), outputs zmp_command / nominal_com / reference_zmp (2);
    the update's ZMP is p - comdd / omega^2 with Drake's ZmpPlanner optimal comdd (= its comdd_to_cop)."""
    c = ZmpPreviewController(CFG, schedule, DURATION)
    assert [(c.get_input_port(i).get_name(), c.get_input_port(i).size()) for i in range(c.num_input_ports())] == [
        ("com_state", 4)]
    assert [c.get_output_port(i).get_name() for i in range(c.num_output_ports())] == [
        "zmp_command", "nominal_com", "reference_zmp"]
    ctx = c.CreateDefaultContext()
    ctx.SetTime(0.5)
    x = np.array([0.1, 0.02, 0.3, -0.1])
    c.com_state_input.FixValue(ctx, x)
    new = c.EvalUniquePeriodicDiscreteUpdate(ctx).get_vector(0).CopyToVector()
    planner = c.planner
    expected = planner.comdd_to_cop(x, planner.ComputeOptimalCoMdd(0.5, x))
    assert new == pytest.approx(expected, abs=1e-12)
    assert c.nominal_com_output.Eval(ctx) == pytest.approx(planner.get_nominal_com().value(0.5)[:, 0])
    other = c.CreateDefaultContext()
    assert c.zmp_command_output.Eval(other).tolist() == CFG.initial_com_m


def test_undisturbed_baseline_walks_the_schedule_and_stops(nominal, schedule):
    """The baseline, undisturbed, takes the simreg walk's steps at its times, keeps the desired ZMP in
    the scheduled support and comes to rest inside the final support."""
    walking = build_zmp_preview_diagram(CFG, schedule, DURATION)
    r = simulate_walking(walking, DURATION)[0]
    assert not r.fell
    assert [(e["t"], e["event"], e["foot"]) for e in r.events] == [
        (e["t"], e["event"], e["foot"]) for e in nominal.events]
    assert r.max_zmp_outside_support() < 1e-9
    assert np.hypot(*r.com_state[-1, 2:4]) < 0.01
    poly = support_region(r.support[-1], CFG.sole_toe_m, CFG.sole_heel_m, CFG.sole_side_m)
    assert point_in_polygon(poly, r.com_state[-1, 0:2])
    ports = controller_outputs({n: walking.system(n) for n in ("scheduled_gait", "ip_observer", "zmp_saturator")})
    assert set(ports) == {"desired_com", "foot_positions", "support", "gait_state", "desired_zmp"}


def test_moderate_backward_push_mid_step(nominal):
    """A backward push of 2 N s (0.36 m/s, beyond the heel's no-step limit omega * heel = 0.24 m/s)
    in mid single support of the 2nd step: simreg recovers it by stepping (6 steps, at rest in the
    final support), and so does the time-slaved baseline (measured: both survive)."""
    t = push_phase_times(nominal.events, CFG)["mid"]
    push = Push.from_impulse(t, 2.0, 180.0, 0.1)
    assert 2.0 / CFG.mass_kg > CFG.omega * CFG.sole_heel_m
    simreg = run_trial(TrialSpec("pendulum", "simreg", CFG, (push,), duration_s=DURATION))
    assert simreg.survived and simreg.steps == 6 and not simreg.fell
    baseline = run_trial(TrialSpec("pendulum", "zmp-preview", CFG, (push,), duration_s=DURATION))
    assert baseline.survived and not baseline.fell


def test_lateral_push_toward_the_stance_foot_mid_step(nominal):
    """A 1 N s push toward the stance side (right, 270 deg) in mid single support of the 2nd step
    (right foot pivots): simreg falls while the time-slaved baseline survives (measured; see
    README, "Push recovery")."""
    t = push_phase_times(nominal.events, CFG)["mid"]
    push = Push.from_impulse(t, 1.0, 270.0, 0.1)
    assert not run_trial(TrialSpec("pendulum", "simreg", CFG, (push,), duration_s=DURATION)).survived
    assert run_trial(TrialSpec("pendulum", "zmp-preview", CFG, (push,), duration_s=DURATION)).survived
