"""The benchmark's bare loop is the same walk as the Diagram (so the bench ratio compares like with like).

No test here asserts a wall-clock time: the benchmark prints them.
"""

import io

import numpy as np
import pytest

from simreg_drake.bench import bare_walk, controller_tick_cost, framework_floor, python_leaf_systems, run_bench
from simreg_drake.config import WalkConfig
from simreg_drake.diagram import build_walking_diagram
from simreg_drake.errors import ConfigError
from simreg_drake.walk import run_walk

TICK = WalkConfig().control_period_s


@pytest.mark.parametrize("cfg,duration", [
    (WalkConfig(steps=6), 5.0),                      # the paper's walk, stopping and standing
    (WalkConfig(stride_m=0.1, steps=3), 4.0),
    (WalkConfig(reading="literal"), 2.5),            # falls during the second step
    (WalkConfig(first_swing_foot="left", steps=2), 3.0),
], ids=["default", "stride0.1", "literal-falls", "left-first"])
def test_bare_loop_has_the_diagram_events(cfg, duration):
    """Same lift-offs and touchdowns (kind, foot, place within 1 mm, time within 2 ticks), same fall."""
    cfg = cfg.validate()
    diagram, bare = run_walk(cfg, duration), bare_walk(cfg, duration)
    assert len(diagram.events) == len(bare.events) > 0
    for d, b in zip(diagram.events, bare.events):
        assert (d["event"], d["foot"]) == (b["event"], b["foot"])
        assert abs(d["t"] - b["t"]) <= 2 * TICK + 1e-9, (d, b)
        assert abs(d["x"] - b["x"]) <= 1e-3 and abs(d["y"] - b["y"]) <= 1e-3, (d, b)
    assert diagram.fell == bare.fell
    assert abs(diagram.sim_time - bare.sim_time) <= 2 * TICK + 1e-9
    # The logged signals agree too (RK3 against the exact solution: micrometres).
    n = min(len(diagram.t), len(bare.t))
    if not diagram.fell:
        assert abs(len(diagram.t) - len(bare.t)) <= 2
        for name in ("com_state", "simulated_zmp", "desired_zmp", "foot_targets", "foot_positions", "support"):
            np.testing.assert_allclose(getattr(bare, name)[:n], getattr(diagram, name)[:n], atol=1e-4,
                                       err_msg=name)
        assert bare.max_zmp_outside_support() < 1e-9


def test_controller_tick_cost_measures_every_phase():
    """The tick cost is measured at mid-walk states of every support phase (positive figures)."""
    r = controller_tick_cost(WalkConfig().validate(), sample_times=[0.1, 0.3, 0.75], iterations=5)
    assert len(r["per_stop"]) == 3 and all(v >= 0.0 for v in r["per_stop"])
    assert set(r["phases"]) == {"double", "left", "right"}


def test_run_bench_prints_the_table():
    """A tiny bench prints every row with median and spread and says what is timed."""
    out = io.StringIO()
    rows = run_bench(repeats=1, walk_duration_s=0.3, scaling=(0.2, 0.4), tick_iterations=3, out=out,
                     full_body=(0.2, 0.2))
    text = out.getvalue()
    for needle in ("simulator loop alone", "bare Python loop", "ratio Diagram / bare loop", "controller tick",
                   "walking 0.4 s", "diagram build", "min - max", "EvalUniquePeriodicDiscreteUpdate",
                   "full body (mighty-dynamic): standing 0.2 s", "plant share", "MultibodyPlant alone",
                   "empty Python blocks", "ratio floor / bare loop", "plant alone + "):
        assert needle in text, needle
    assert all(len(r.values) >= 1 for r in rows)


def test_python_leaf_systems_are_the_fig8_blocks():
    """The floor counts the Python blocks of the walking Diagram, C++ systems (loggers, hold) left out."""
    names = {s.get_name() for s in python_leaf_systems(build_walking_diagram(WalkConfig().validate()).diagram)}
    assert {"simulated_regulator", "zmp_saturator", "gait_transition", "foot_planner", "swing_foot"} <= names
    assert not any(n.startswith("log_") or n == "foot_target_hold" for n in names)


def test_framework_floor_runs_its_empty_blocks():
    """The floor simulates a chain of empty blocks (a positive wall time) and refuses a bad block count."""
    assert framework_floor(3, 0.05) > 0.0
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ConfigError, match="n_blocks"):
            framework_floor(bad, 0.05)
