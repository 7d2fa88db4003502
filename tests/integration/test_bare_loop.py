"""The benchmark's bare loop is the same walk as the Diagram, so the bench's ratio compares like with like.

No test here asserts a wall-clock time: the benchmark prints them.
"""

import numpy as np
import pytest

from simreg_drake.config import WalkConfig
from simreg_drake.experiments.bare_loop import bare_walk
from simreg_drake.models.pendulum import run_walk

TICK = WalkConfig().control_period_s


@pytest.mark.parametrize("cfg,duration", [
    (WalkConfig(steps=6), 5.0),                      # the paper's walk, stopping and standing
    (WalkConfig(stride_m=0.1, steps=3), 4.0),
    (WalkConfig(reading="literal"), 2.5),            # falls during the second step
    (WalkConfig(first_swing_foot="left", steps=2), 3.0),
], ids=["default", "stride0.1", "literal-falls", "left-first"])
def test_bare_loop_has_the_diagram_events(cfg, duration, default_walk):
    """Same events (kind, foot, place within 1 mm, time within 2 ticks), same fall, logs within 0.1 mm."""
    cfg = cfg.validate()
    diagram = default_walk if (cfg == default_walk.config and duration == 5.0) else run_walk(cfg, duration)
    bare = bare_walk(cfg, duration)
    assert len(diagram.events) == len(bare.events) > 0
    for d, b in zip(diagram.events, bare.events):
        assert (d["event"], d["foot"]) == (b["event"], b["foot"])
        assert abs(d["t"] - b["t"]) <= 2 * TICK + 1e-9, (d, b)
        assert abs(d["x"] - b["x"]) <= 1e-3 and abs(d["y"] - b["y"]) <= 1e-3, (d, b)
    assert diagram.fell == bare.fell
    assert abs(diagram.sim_time - bare.sim_time) <= 2 * TICK + 1e-9
    n = min(len(diagram.t), len(bare.t))
    if not diagram.fell:  # the logged signals agree too (RK3 against the exact solution: micrometres)
        assert abs(len(diagram.t) - len(bare.t)) <= 2
        for name in ("com_state", "simulated_zmp", "desired_zmp", "foot_targets", "foot_positions", "support"):
            np.testing.assert_allclose(getattr(bare, name)[:n], getattr(diagram, name)[:n], atol=1e-4,
                                       err_msg=name)
        assert bare.max_zmp_outside_support() < 1e-9
