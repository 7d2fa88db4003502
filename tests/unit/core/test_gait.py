"""simreg_drake.core.gait: GaitState and Support (named vectors) and the support region."""

import numpy as np
import pytest

from simreg_drake.core.gait import (DOUBLE, GAIT_STATE_SIZE, LEFT, RIGHT, SETTLED, SINGLE, STOPPING, SUPPORT_SIZE,
                                    WALKING, GaitState, Support, support_region)
from simreg_drake.core.polygon import point_in_polygon

TOE, HEEL, SIDE = 0.055, 0.04, 0.035
FY = 0.045


def _single_right_swing(**fields):
    """Right foot in the air (left pivots), lifted at (0, -FY) with a landing radius of 0.3 m."""
    g = GaitState(phase=SINGLE, pivot=float(LEFT), left_x=0.0, left_y=FY, right_x=0.0, right_y=-FY, kick0_x=0.0,
                  kick0_y=-FY, radius=0.3, steps_done=0.0, stage=WALKING, ref_x=0.27, ref_y=FY)
    return g._replace(**fields)


def test_fields_and_constants():
    """GaitState has the fields of the gait_state port in order (adaptive stepping's, walk-anywhere's, then landing
    by descent's);
    Support its 6 then the soles' yaws; the sizes are the fields' counts."""
    assert GaitState._fields == ("phase", "pivot", "left_x", "left_y", "right_x", "right_y", "kick0_x", "kick0_y",
                                 "radius", "steps_done", "stage", "ref_x", "ref_y",
                                 "liftoff_t", "recovery", "recovery_steps", "capture",
                                 "commanded", "left_yaw", "right_yaw", "kick0_yaw", "landing_x", "landing_y",
                                 "landing_yaw", "stride_u", "stride_w", "t_touchdown", "last_step_s", "arrival_t")
    assert GAIT_STATE_SIZE == len(GaitState._fields)
    assert Support._fields == ("left_x", "left_y", "right_x", "right_y", "left_down", "right_down",
                               "left_yaw", "right_yaw")
    assert SUPPORT_SIZE == len(Support._fields)
    assert (DOUBLE, SINGLE, LEFT, RIGHT, WALKING, STOPPING, SETTLED) == (0.0, 1.0, 0, 1, 0.0, 1.0, 2.0)


def test_gait_state_reads_a_logged_row():
    """A logged row reads back as GaitState(*row) by name; the paper's 13 values alone leave the others at 0."""
    row = np.arange(GAIT_STATE_SIZE, dtype=float)
    g = GaitState(*row.tolist())
    assert (g.phase, g.left_y, g.radius, g.ref_y) == (0.0, 3.0, 8.0, 12.0)
    assert (g.liftoff_t, g.recovery, g.recovery_steps, g.capture) == (13.0, 14.0, 15.0, 16.0)
    np.testing.assert_array_equal(np.array(g), row)
    paper = GaitState(*row[:13].tolist())
    np.testing.assert_array_equal(np.array(paper), np.concatenate([row[:13], np.zeros(GAIT_STATE_SIZE - 13)]))


def test_single_support_properties():
    """In single support: is_single, the pivot and the kicking foot, grounded, support and its label."""
    g = _single_right_swing()
    assert g.is_single and g.pivot_foot == LEFT and g.kicking_foot == RIGHT
    assert g.grounded() == (True, False)
    assert g.support() == Support(0.0, FY, 0.0, -FY, 1.0, 0.0)
    assert g.support_label() == "left"
    assert g.kick0_xy == (0.0, -FY)
    h = g._replace(pivot=float(RIGHT))
    assert h.kicking_foot == LEFT and h.grounded() == (False, True) and h.support_label() == "right"


def test_double_support_properties():
    """In double support both feet are grounded whatever the pivot, and the label is 'double'."""
    g = _single_right_swing(phase=DOUBLE)
    assert not g.is_single and g.grounded() == (True, True) and g.support_label() == "double"
    assert g.support().grounded() == (True, True)


def test_foot_xy_with_foot_and_midpoint():
    """foot_xy reads a foot's stand, with_foot moves one foot (a copy), feet_midpoint is their middle."""
    g = _single_right_swing()
    assert g.foot_xy(LEFT) == (0.0, FY) and g.foot_xy(RIGHT) == (0.0, -FY)
    moved = g.with_foot(RIGHT, (0.3, -0.05))
    assert moved.foot_xy(RIGHT) == (0.3, -0.05) and g.foot_xy(RIGHT) == (0.0, -FY)
    assert moved.with_foot(LEFT, (0.1, 0.04)).foot_xy(LEFT) == (0.1, 0.04)
    assert moved.feet_midpoint() == pytest.approx((0.15, 0.5 * (FY - 0.05)))


def test_support_vector():
    """Support reads the feet by index and which of them are down (flags > 0.5)."""
    s = Support(0.1, 0.2, 0.3, 0.4, 1.0, 0.0)
    assert s.foot_xy(LEFT) == (0.1, 0.2) and s.foot_xy(RIGHT) == (0.3, 0.4)
    assert s.grounded() == (True, False)


def test_support_region_is_the_hull_of_the_grounded_soles():
    """Double support: the hull of both soles; single support: the grounded sole; none: ValueError."""
    double = support_region([0.0, FY, 0.0, -FY, 1.0, 1.0], TOE, HEEL, SIDE)
    assert len(double) == 4
    assert point_in_polygon(double, (0.0, 0.0)) and point_in_polygon(double, (TOE, FY + SIDE))
    left = support_region([0.0, FY, 0.0, -FY, 1.0, 0.0], TOE, HEEL, SIDE)
    assert not point_in_polygon(left, (0.0, 0.0)) and point_in_polygon(left, (0.0, FY))
    right = support_region(Support(0.3, -FY, 0.0, -FY, 0.0, 1.0), TOE, HEEL, SIDE)
    assert point_in_polygon(right, (0.0, -FY)) and not point_in_polygon(right, (0.3, -FY))
    offset = support_region([0.3, FY, 0.0, -FY, 1.0, 1.0], TOE, HEEL, SIDE)
    assert len(offset) == 6 and point_in_polygon(offset, (0.15, 0.0))
    with pytest.raises(ValueError, match="support"):
        support_region([0.0, FY, 0.0, -FY, 0.0, 0.0], TOE, HEEL, SIDE)
