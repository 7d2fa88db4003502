"""The pendulum walk of the paper's section IV end to end, with both controllers, and pushed."""

import dataclasses

import numpy as np
import pytest

from simreg_drake.baseline.schedule import FootstepSchedule
from simreg_drake.config import WalkConfig
from simreg_drake.core.gait import Support, support_region
from simreg_drake.core.polygon import point_in_polygon
from simreg_drake.core.push import Push
from simreg_drake.experiments.push_sweep import push_phase_times
from simreg_drake.experiments.trials import TrialSpec, run_trial
from simreg_drake.models.controller import controller_outputs
from simreg_drake.models.mighty_dynamic import mighty_dynamic_walk_config
from simreg_drake.models.pendulum import build_zmp_preview_diagram, run_walk
from simreg_drake.sim.run import simulate_walking

CFG = WalkConfig().validate()
NOMINAL_S = 8.0


def _events(result, kind):
    return [e for e in result.events if e["event"] == kind]


def _strides(result):
    """Each landed x minus the other foot's standing x at that touchdown."""
    stand = {"left": 0.0, "right": 0.0}
    strides = []
    for e in _events(result, "touchdown"):
        other = "right" if e["foot"] == "left" else "left"
        strides.append(e["x"] - stand[other])
        stand[e["foot"]] = e["x"]
    return strides


def _max_lateral_drift(result):
    y0 = np.array([result.config.foot_y_m, -result.config.foot_y_m])
    return float(np.max(np.abs(result.foot_positions[:, [1, 4]] - y0)))


def test_default_walk_first_events_match_paper(default_walk):
    """First lift-off at 0.15 +- 0.05 s and first touchdown at 0.5 +- 0.1 s (Fig. 10); measured 0.162 and 0.496."""
    lift, touch = _events(default_walk, "liftoff"), _events(default_walk, "touchdown")
    assert lift and touch
    assert lift[0]["t"] == pytest.approx(0.15, abs=0.05)
    assert touch[0]["t"] == pytest.approx(0.5, abs=0.1)
    assert lift[0]["t"] == pytest.approx(0.162, abs=1e-3) and touch[0]["t"] == pytest.approx(0.496, abs=1e-3)
    assert lift[0]["foot"] == "right" and touch[0]["foot"] == "right"
    s = default_walk.summary()
    assert (s["first_liftoff_time"], s["first_touchdown_time"]) == (lift[0]["t"], touch[0]["t"])


def test_default_walk_six_touchdowns_with_strides(default_walk):
    """Exactly six touchdowns, alternating feet, each stride 0.3 +- 0.05 m."""
    touch = _events(default_walk, "touchdown")
    assert len(touch) == 6
    assert [e["foot"] for e in touch] == ["right", "left"] * 3
    strides = _strides(default_walk)
    assert np.all(np.abs(np.array(strides) - 0.3) <= 0.05), strides
    for foot in ("left", "right"):  # the same foot's successive footprints are two strides apart
        xs = [0.0] + [e["x"] for e in touch if e["foot"] == foot]
        assert np.all(np.abs(np.diff(xs)[1:] / 2 - 0.3) <= 0.05), xs
    assert default_walk.summary()["steps"] == 6


def test_default_walk_no_sideward_step(default_walk):
    """Each foot's y stays within 0.01 m of its start at every sample and at every event."""
    assert _max_lateral_drift(default_walk) <= 0.01
    y0 = {"left": default_walk.config.foot_y_m, "right": -default_walk.config.foot_y_m}
    for e in default_walk.events:
        assert abs(e["y"] - y0[e["foot"]]) <= 0.01


def test_default_walk_stops_inside_final_support(default_walk):
    """At t = 5 s the COM is at rest (< 0.01 m/s) between the two feet."""
    r = default_walk
    assert r.sim_time == pytest.approx(5.0, abs=1e-9)
    assert not r.fell
    com, v = r.com_state[-1, 0:2], r.com_state[-1, 2:4]
    assert np.hypot(*v) < 0.01
    sup = Support(*r.support[-1].tolist())
    assert sup.grounded() == (True, True)  # double support at the end
    assert min(sup.left_x, sup.right_x) <= com[0] <= max(sup.left_x, sup.right_x)
    assert min(sup.left_y, sup.right_y) <= com[1] <= max(sup.left_y, sup.right_y)
    assert point_in_polygon(support_region(sup, *r.config.sole), com)


def test_default_walk_desired_zmp_inside_support(default_walk):
    """The desired ZMP never leaves the grounded soles' hull (measured ~1e-16 m, asserted < 1e-9 m); no fall."""
    assert not default_walk.fell
    assert default_walk.max_zmp_outside_support() < 1e-9
    s = default_walk.summary()
    assert s["fell"] is False and s["fall_reason"] == "" and s["fall_time_s"] is None


def test_default_walk_logs_consistent(default_walk):
    """Logs are sampled every control tick and the gait-state log ends with six steps done."""
    r = default_walk
    dt = np.diff(r.t)
    assert np.all(dt > 0) and np.max(dt) <= r.config.control_period_s + 1e-9
    assert r.gait(-1).steps_done == 6
    assert len(r.t) == len(r.com_state) == len(r.desired_zmp) == len(r.support)


def _check_walk(result, steps):
    assert not result.fell
    assert result.summary()["steps"] == steps
    assert len(_events(result, "touchdown")) == steps
    assert np.hypot(*result.com_state[-1, 2:4]) < 0.01
    assert result.max_zmp_outside_support() < 1e-9


@pytest.mark.parametrize("stride", [0.1, 0.15, 0.2, 0.25, 0.3])
def test_strides_walk_six_steps_and_stop(stride):
    """Every stride 0.1-0.3 m walks the six commanded steps, stops and keeps the ZMP inside."""
    r = run_walk(WalkConfig(stride_m=stride, steps=6).validate(), 8.0)
    _check_walk(r, 6)
    assert np.all(np.abs(np.array(_strides(r)) - stride) <= 0.05), _strides(r)
    assert _max_lateral_drift(r) <= 0.01


@pytest.mark.parametrize("steps", [1, 3, 10])
def test_step_counts_walk_and_stop(steps):
    """At stride 0.3 m the walk takes 1, 3 or 10 steps as commanded, then stops."""
    r = run_walk(WalkConfig(stride_m=0.3, steps=steps).validate(), 8.0)
    _check_walk(r, steps)
    assert _max_lateral_drift(r) <= 0.01


def test_literal_reading_first_step_then_fails():
    """Literal reading: the first step matches the paper, but six 0.3 m steps end in a fall or a sideward step."""
    r = run_walk(WalkConfig(reading="literal", stride_m=0.3).validate(), 5.0)
    lift, touch = _events(r, "liftoff"), _events(r, "touchdown")
    assert lift[0]["t"] == pytest.approx(0.15, abs=0.05)
    assert touch[0]["t"] == pytest.approx(0.5, abs=0.1)
    completed = r.summary()["steps"] == 6 and not r.fell and _max_lateral_drift(r) <= 0.01
    assert not completed
    assert r.fell or _max_lateral_drift(r) > 0.01
    if r.fell:
        assert r.fall_reason and r.fall_time_s == pytest.approx(r.sim_time, abs=0.11)


def test_tiny_stride_does_not_leave_robot_on_one_foot():
    """Stride 0.03 m (ref inside the pivot sole): no step is taken, so no foot lifts and stays lifted."""
    r = run_walk(WalkConfig(stride_m=0.03).validate(), 2.0)
    assert not r.fell
    assert r.summary()["steps"] == 0
    assert _events(r, "liftoff") == [], r.events
    assert r.support_labels()[-1] == "double"


@pytest.mark.slow
def test_the_dynamic_config_walks_the_pendulum():
    """The pendulum with mighty_dynamic_walk_config's controller walks its 20 steps and stops, no sideward step."""
    r = run_walk(mighty_dynamic_walk_config(), 25.0)
    s = r.summary()
    assert s["steps"] == 20 and not s["fell"] and s["final_com_speed"] < 0.01
    assert max(abs(e["y"]) for e in r.events) < 0.06  # footprints within 2 cm of the feet's y: no sideward step


# ----------------------------------------------------------------------------
# The time-slaved baseline and pushes


def test_undisturbed_baseline_walks_the_schedule_and_stops(nominal_pendulum):
    """The undisturbed baseline steps at the simreg walk's times, ZMP inside, at rest in the end."""
    schedule = FootstepSchedule.from_events(nominal_pendulum.events, CFG.initial_feet, CFG.first_swing_foot)
    walking = build_zmp_preview_diagram(CFG, schedule, NOMINAL_S)
    r = simulate_walking(walking, NOMINAL_S)[0]
    assert not r.fell
    assert [(e["t"], e["event"], e["foot"]) for e in r.events] == [
        (e["t"], e["event"], e["foot"]) for e in nominal_pendulum.events]
    assert r.max_zmp_outside_support() < 1e-9
    assert np.hypot(*r.com_state[-1, 2:4]) < 0.01
    assert point_in_polygon(support_region(r.support[-1], *CFG.sole), r.com_state[-1, 0:2])
    ports = controller_outputs({n: walking.system(n) for n in ("scheduled_gait", "ip_observer", "zmp_saturator")})
    assert set(ports) == {"desired_com", "foot_positions", "support", "gait_state", "desired_zmp", "sole_pitch"}


def test_moderate_backward_push_mid_step(nominal_pendulum):
    """A 2 N s backward push mid-step (beyond the heel's no-step limit): both controllers recover."""
    t = push_phase_times(nominal_pendulum.events, CFG)["mid"]
    push = Push.from_impulse(t, 2.0, 180.0, 0.1)
    assert 2.0 / CFG.mass_kg > CFG.omega * CFG.sole_heel_m
    simreg = run_trial(TrialSpec("pendulum", "simreg", CFG, (push,), duration_s=NOMINAL_S))
    assert simreg.survived and simreg.steps == 6 and not simreg.fell
    baseline = run_trial(TrialSpec("pendulum", "zmp-preview", CFG, (push,), duration_s=NOMINAL_S))
    assert baseline.survived and not baseline.fell


def test_lateral_push_toward_the_stance_foot_mid_step(nominal_pendulum):
    """A 1 N s push toward the stance side mid-step: both survive; simreg without adaptive stepping falls."""
    t = push_phase_times(nominal_pendulum.events, CFG)["mid"]
    push = Push.from_impulse(t, 1.0, 270.0, 0.1)
    assert run_trial(TrialSpec("pendulum", "simreg", CFG, (push,), duration_s=NOMINAL_S)).survived
    assert run_trial(TrialSpec("pendulum", "zmp-preview", CFG, (push,), duration_s=NOMINAL_S)).survived
    paper = dataclasses.replace(CFG, adaptive_stepping=False).validate()
    assert not run_trial(TrialSpec("pendulum", "simreg", paper, (push,), duration_s=NOMINAL_S)).survived


def test_push_events_and_summary_of_a_pushed_walk():
    """run_walk lists a push in the events (time order) and the summary, with its force and duration."""
    push = Push(0.3, 5.0, 0.0, 0.1)
    r = run_walk(CFG, 0.6, pushes=(push,))
    rows = _events(r, "push")
    assert len(rows) == 1 and rows[0]["t"] == 0.3 and rows[0]["fx"] == 5.0 and rows[0]["duration"] == 0.1
    assert r.pushes == (push,) and r.summary()["pushes"] == [[0.3, 5.0, 0.0, 0.1]]
    assert [e["t"] for e in r.events] == sorted(e["t"] for e in r.events)
