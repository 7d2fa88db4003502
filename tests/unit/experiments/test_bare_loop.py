"""simreg_drake.experiments.bare_loop: bare_walk, the walk as one plain Python loop (its comparison with the
Diagram is in tests/integration/test_bare_loop.py)."""

import numpy as np

from simreg_drake.config import WalkConfig
from simreg_drake.experiments.bare_loop import bare_walk
from simreg_drake.sim.results import WalkResult


def test_bare_walk_is_a_walk_result():
    """bare_walk returns a WalkResult with every log sampled each tick, its events and its loop's wall time."""
    r = bare_walk(WalkConfig().validate(), 0.6)
    assert isinstance(r, WalkResult) and not r.fell and r.wall_time > 0.0
    n = len(r.t)
    assert n == 600 or n == 601
    for name in ("reference_com", "com_state", "simulated_zmp", "desired_zmp", "foot_targets", "foot_positions",
                 "gait_state", "support"):
        assert len(getattr(r, name)) == n, name
    assert [e["event"] for e in r.events][:2] == ["liftoff", "touchdown"]
    assert np.all(np.diff(r.t) > 0)


def test_bare_walk_with_no_steps_stands():
    """With steps = 0 the bare loop stands still: no event, the COM at rest where it started."""
    r = bare_walk(WalkConfig(steps=0).validate(), 0.5)
    assert r.events == [] and np.allclose(r.com_state[-1], [0.0, 0.0, 0.0, 0.0], atol=1e-9)
