"""Soak-type checks: one built Diagram run again and again (with pushes, interrupted, as trials) stays the same."""

import dataclasses
import math

import numpy as np
import pytest

from simreg_drake.core.push import Push
from simreg_drake.experiments import trials
from simreg_drake.experiments.executors import InlineExecutor, run_trials
from simreg_drake.experiments.trials import TrialSpec, run_trial
from simreg_drake.models.pendulum import build_walking_diagram
from simreg_drake.sim.run import simulate_walking

PUSH = Push(0.3, 20.0, -10.0, 0.05)


@pytest.fixture(scope="module")
def walking(default_config):
    return build_walking_diagram(default_config)


def _same(a, b):
    for name in ("t", "com_state", "simulated_zmp", "desired_zmp", "foot_positions", "gait_state", "support"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.events == b.events and a.pushes == b.pushes and a.fell == b.fell


def test_one_diagram_many_runs_are_identical(walking):
    """Eight runs of one built Diagram, pushed and not in turn, each equal the first run of its kind."""
    first = {}
    for k in range(8):
        pushes = (PUSH,) if k % 2 else ()
        r = simulate_walking(walking, 0.6, pushes=pushes)[0]
        if pushes not in first:
            first[pushes] = r
        else:
            _same(r, first[pushes])
    assert not np.array_equal(first[()].com_state, first[(PUSH,)].com_state)


def test_an_interrupted_run_leaves_the_diagram_usable(walking, default_config):
    """After a run stopped by Ctrl-C, the next run of the same Diagram is the one a fresh Diagram gives."""
    def progress(t):
        if t >= 0.3 - 1e-9:
            raise KeyboardInterrupt
    stopped = simulate_walking(walking, 5.0, progress=progress)[0]
    assert stopped.partial
    after = simulate_walking(walking, 0.6, pushes=(PUSH,))[0]
    _same(after, simulate_walking(build_walking_diagram(default_config), 0.6, pushes=(PUSH,))[0])


def test_trials_on_a_reused_diagram_match_a_fresh_build(default_config, monkeypatch):
    """A trial on the worker's cached Diagram has the outcome of the same trial on a freshly built one."""
    spec = TrialSpec("pendulum", "simreg", default_config, (Push.from_impulse(0.8, 1.0, 45.0, 0.1),), duration_s=3.0)
    cached = [run_trial(spec) for _ in range(2)]
    monkeypatch.setattr(trials, "_WORKER", type(trials._WORKER)())  # an empty cache: a fresh build
    fresh = run_trial(spec)
    for out in cached:
        assert dataclasses.replace(out, wall_time_s=0.0) == dataclasses.replace(fresh, wall_time_s=0.0)


def test_a_soak_of_random_pushes_gives_finite_outcomes(default_config):
    """Twelve short trials with random pushes in one worker: every outcome is finite, none is an error."""
    rng = np.random.default_rng(11)
    specs = [TrialSpec("pendulum", "simreg", default_config,
                       (Push.from_impulse(float(rng.uniform(0.2, 1.0)), float(rng.uniform(0.0, 3.0)),
                                          float(rng.uniform(0.0, 360.0)), 0.1),), duration_s=1.2, tag=(i,))
             for i in range(12)]
    outs = run_trials(InlineExecutor(), specs)
    assert [o.tag for o in outs] == [(i,) for i in range(12)]
    for o in outs:
        assert not o.error and not o.nan
        assert math.isfinite(o.final_speed_mps) and math.isfinite(o.max_com_zmp_distance_m)
