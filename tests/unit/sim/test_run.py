"""simreg_drake.sim.run: simulate_walking (the loop, the fall test, pushes, events) and its helpers."""

import math

import numpy as np
import pytest

from simreg_drake.config import WalkConfig
from simreg_drake.core.gait import DOUBLE, LEFT, RIGHT, SINGLE, WALKING, GaitState
from simreg_drake.core.push import Push
from simreg_drake.errors import ConfigError
from simreg_drake.models.pendulum import build_walking_diagram
from simreg_drake.sim.results import WalkResult
from simreg_drake.sim.run import (FALL_DISTANCE_M, MAX_STEPS_PER_TICK, add_push_events, check_duration,
                                  extract_events, integration_step, set_pushes, simulate_walking)
from simreg_drake.sim.diagram import WalkingDiagram

CFG = WalkConfig().validate()
FY = CFG.foot_y_m


@pytest.fixture(scope="module")
def walking():
    """One built pendulum walk: every run below starts from a fresh context of it."""
    return build_walking_diagram(CFG)


def _g(phase, pivot, right=(0.0, -FY)):
    return list(GaitState(phase=phase, pivot=float(pivot), left_x=0.0, left_y=FY, right_x=right[0], right_y=right[1],
                          kick0_x=0.0, kick0_y=-FY, radius=0.3, steps_done=0.0, stage=WALKING, ref_x=0.27, ref_y=FY))


def test_extract_events_from_the_gait_log():
    """A phase change to single is a lift-off of the kicking foot, back to double a touchdown where it landed."""
    t = np.array([0.0, 0.001, 0.002, 0.003, 0.004])
    gait = np.array([_g(DOUBLE, LEFT), _g(SINGLE, LEFT), _g(SINGLE, LEFT), _g(DOUBLE, RIGHT, (0.3, -0.05)),
                     _g(DOUBLE, RIGHT, (0.3, -0.05))])
    assert extract_events(t, gait) == [
        {"t": 0.001, "event": "liftoff", "foot": "right", "x": 0.0, "y": -FY, "yaw": 0.0},
        {"t": 0.003, "event": "touchdown", "foot": "right", "x": 0.3, "y": -0.05, "yaw": 0.0}]
    assert extract_events(t[:1], gait[:1]) == []


def test_extract_events_carry_the_feet_yaws():
    """A lift-off gives the kicking sole's yaw where it stood, a touchdown the yaw it landed with (gait state)."""
    g0 = GaitState(*_g(DOUBLE, LEFT))._replace(left_yaw=0.1, right_yaw=-0.2, commanded=1.0)
    lifted = g0._replace(phase=SINGLE, kick0_yaw=-0.2)
    landed = lifted._replace(phase=DOUBLE, pivot=float(RIGHT), right_x=0.2, right_yaw=0.4)
    events = extract_events(np.array([0.0, 0.001, 0.002]), np.array([list(g0), list(lifted), list(landed)]))
    assert [(e["event"], e["foot"], e["yaw"]) for e in events] == [("liftoff", "right", -0.2),
                                                                  ("touchdown", "right", 0.4)]
    assert (events[1]["x"], events[1]["y"]) == (0.2, -FY)


def test_add_push_events_lists_the_applied_pushes_in_time_order():
    """Each push within the run is a 'push' row in time order; one after the end is not a row."""
    n = 11
    r = WalkResult(config=CFG, t=np.linspace(0.0, 1.0, n), reference_com=np.zeros((n, 2)),
                   com_state=np.column_stack([np.linspace(0, 0.1, n), np.zeros((n, 3))]),
                   simulated_zmp=np.zeros((n, 2)), desired_zmp=np.zeros((n, 2)), foot_targets=np.zeros((n, 4)),
                   foot_positions=np.zeros((n, 6)), gait_state=np.zeros((n, 13)), support=np.zeros((n, 6)),
                   sim_time=1.0, wall_time=0.1, fell=False,
                   events=[{"t": 0.2, "event": "liftoff", "foot": "right", "x": 0.0, "y": -FY}])
    pushes = (Push(0.5, 1.0, 2.0, 0.1), Push(0.1, -3.0, 0.0, 0.2), Push(2.0, 1.0, 0.0, 0.1))
    add_push_events(r, pushes)
    assert r.pushes == pushes
    assert [(e["t"], e["event"]) for e in r.events] == [(0.1, "push"), (0.2, "liftoff"), (0.5, "push")]
    first = r.events[0]
    assert (first["foot"], first["x"], first["y"], first["fx"], first["fy"], first["duration"]) == (
        "", pytest.approx(0.01), 0.0, -3.0, 0.0, 0.2)


def test_integration_step_splits_the_tick_for_fast_blocks():
    """The step is the tick unless a time constant is short, then split (at most MAX_STEPS_PER_TICK)."""
    assert integration_step(CFG) == CFG.control_period_s
    assert integration_step(CFG.with_overrides(filter_tau_s=0.005)) == pytest.approx(CFG.control_period_s / 4)
    assert integration_step(CFG, observer_bandwidth_radps=200.0) == pytest.approx(CFG.control_period_s / 4)
    assert integration_step(CFG.with_overrides(filter_tau_s=1e-9)) == pytest.approx(
        CFG.control_period_s / MAX_STEPS_PER_TICK)


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, True, "1"])
def test_check_duration_names_the_duration(bad):
    """A duration that is not a finite number > 0 is refused naming 'duration'."""
    with pytest.raises(ConfigError, match="^duration"):
        check_duration(bad)
    assert check_duration(2) == 2.0


def test_set_pushes_needs_a_push_system(walking):
    """A diagram without a push_force system takes no pushes (ConfigError naming --push); none is fine."""
    bare = WalkingDiagram(diagram=walking.system("plant"), config=CFG, loggers={})
    ctx = bare.diagram.CreateDefaultContext()
    with pytest.raises(ConfigError, match="^--push"):
        set_pushes(bare, ctx, [Push(0.1, 1.0, 0.0, 0.1)])
    set_pushes(bare, ctx, [])
    full = walking.diagram.CreateDefaultContext()
    set_pushes(walking, full, [Push(0.1, 1.0, 0.0, 0.1)])
    push = walking.system("push_force")
    assert push.pushes(push.GetMyContextFromRoot(full)) == (Push(0.1, 1.0, 0.0, 0.1),)
    with pytest.raises(ConfigError, match=r"^pushes\[0\]"):
        set_pushes(walking, full, [Push(0.1, 1.0, 0.0, -0.1)])


def test_each_run_starts_from_a_fresh_context(walking):
    """Two runs of one built diagram give the same logs; the result's arrays have one row per tick."""
    a, ctx, data = simulate_walking(walking, 0.4)
    b = simulate_walking(walking, 0.4)[0]
    np.testing.assert_array_equal(a.com_state, b.com_state)
    np.testing.assert_array_equal(a.gait_state, b.gait_state)
    assert a.events == b.events and len(a.t) == 401 and ctx.get_time() == pytest.approx(0.4)
    assert set(data) == set(walking.loggers) and not a.fell and not a.partial
    assert (a.fall_reason, math.isnan(a.fall_time_s)) == ("", True)


def test_pushes_take_the_push_force_route_and_are_listed(walking):
    """pushes= reach push_force for that run only: a 5 ms push adds impulse / mass, and is listed."""
    push = Push(0.8, 300.0, 200.0, 0.005)
    base = simulate_walking(walking, push.t_end_s)[0]
    pushed = simulate_walking(walking, push.t_end_s, pushes=(push,))[0]
    dv = pushed.com_state[-1, 2:4] - base.com_state[-1, 2:4]
    assert dv == pytest.approx(np.array([300.0, 200.0]) * 0.005 / CFG.mass_kg, rel=0.02)
    assert pushed.pushes == (push,) and [e for e in pushed.events if e["event"] == "push"][0]["t"] == 0.8
    assert base.pushes == () and simulate_walking(walking, 0.1)[0].pushes == ()


def test_a_fall_ends_the_run_with_its_reason_and_time(walking):
    """A big push ends the run as a fall, with its reason and time, in the result and the summary."""
    r = simulate_walking(walking, 3.0, pushes=(Push(0.3, 500.0, 0.0, 0.1),))[0]
    assert r.fell and r.fall_reason and 0.3 < r.fall_time_s < 1.0
    assert r.sim_time == pytest.approx(r.fall_time_s, abs=0.11) and r.sim_time < 3.0
    distance = np.hypot(*(r.com_state[-1, 0:2] - r.desired_zmp[-1]))
    assert distance > FALL_DISTANCE_M - 0.05
    s = r.summary()
    assert s["fell"] is True and s["fall_reason"] == r.fall_reason and s["fall_time_s"] == r.fall_time_s


def test_fall_check_and_setup_callbacks(walking):
    """fall_check's reason ends the run; setup(context) is called once; progress about every 0.1 s."""
    seen, times = [], []
    r = simulate_walking(walking, 1.0, progress=times.append, setup=lambda ctx: seen.append(ctx.get_time()),
                         fall_check=lambda ctx: "too late" if ctx.get_time() >= 0.25 else None)[0]
    assert seen == [0.0]
    assert r.fell and r.fall_reason == "too late" and r.fall_time_s == pytest.approx(0.25, abs=1e-3)
    assert times and times[0] == pytest.approx(0.1) and times[-1] == pytest.approx(r.sim_time)


def test_interrupted_run_returns_what_was_simulated(walking):
    """Ctrl-C during a run (here raised by the progress callback) gives a partial result of the logs so far."""
    def progress(t):
        if t >= 0.5 - 1e-9:
            raise KeyboardInterrupt
    r = simulate_walking(walking, 60.0, progress=progress)[0]
    assert r.partial and not r.fell
    assert r.sim_time == pytest.approx(0.5, abs=1e-6)
    assert len(r.t) == len(r.com_state) == len(r.gait_state) == len(r.support) > 400
    assert r.events and r.events[0]["event"] == "liftoff"
    assert r.summary()["partial"] is True
    assert simulate_walking(walking, 0.2)[0].summary()["partial"] is False
