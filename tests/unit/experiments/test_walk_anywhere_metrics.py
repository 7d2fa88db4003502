"""simreg_drake.experiments.walk_anywhere: the segment means of a walk that ended early."""

import math
from types import SimpleNamespace

import numpy as np

from simreg_drake.core.gait import GAIT_STATE_SIZE
from simreg_drake.experiments.walk_anywhere import segment_means


def _result(t_end_s: float):
    t = np.arange(0.0, t_end_s, 0.001)
    com = np.zeros((len(t), 4))
    com[:, 0] = 0.1 * t  # 0.1 m/s forward
    return SimpleNamespace(t=t, com_state=com, gait_state=np.zeros((len(t), GAIT_STATE_SIZE)))


def test_segment_of_a_walk_that_ended_before_it_has_no_mean():
    """A run that stops (falls) before the segment's end gives NaN means, not a fit of what is missing."""
    means = segment_means(_result(2.0), 1.0, 3.0)
    assert all(math.isnan(v) for v in means.values())


def test_segment_mean_of_a_steady_walk():
    """A COM moving at 0.1 m/s along the heading: mean and fitted forward speed 0.1, no lateral speed, no turn."""
    means = segment_means(_result(4.0), 1.0, 3.0)
    assert abs(means["forward_mps"] - 0.1) < 1e-9 and abs(means["forward_fit_mps"] - 0.1) < 1e-9
    assert abs(means["leftward_mps"]) < 1e-12 and means["yaw_rate_degps"] == 0.0
