"""simreg_drake.experiments.stride_range and full_body_walks: the walking speed, the command's checks."""

import math

import pytest

from simreg_drake.experiments.full_body_walks import walking_speed_mps
from simreg_drake.experiments.stride_range import main


def test_walking_speed_is_the_touchdowns_mean_advance():
    """(last touchdown x - first) / (their times), lift-offs ignored; NaN with fewer than two touchdowns."""
    events = [{"event": "liftoff", "t": 0.1, "x": 0.0}, {"event": "touchdown", "t": 0.5, "x": 0.1},
              {"event": "liftoff", "t": 0.6, "x": 0.0}, {"event": "touchdown", "t": 1.5, "x": 0.3}]
    assert walking_speed_mps(events) == pytest.approx(0.2)
    assert math.isnan(walking_speed_mps(events[:2]))


def test_a_stride_outside_the_schedule_is_refused(capsys):
    """A stride beyond the legs' flat-foot limit: exit 2 naming the range, nothing run."""
    assert main(["--strides", "0.2"]) == 2
    assert "0.14" in capsys.readouterr().err
