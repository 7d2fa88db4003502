"""simreg_drake.core.foot_damping: foot damping control's kernels (beyond the paper)."""

import math

import pytest

from simreg_drake.core.foot_damping import damping_rates, desired_sole_cop, measured_sole_cop


def test_desired_cop_is_the_nearest_point_of_the_sole_in_its_frame():
    """Inside the rectangle the ZMP itself; outside it clamped to the toe, heel and sides; turned by the yaw."""
    assert desired_sole_cop(0.11, 0.05, 0.1, 0.042, 0.0, 0.04, 0.035, 0.03) == pytest.approx((0.01, 0.008))
    assert desired_sole_cop(0.3, -0.2, 0.1, 0.042, 0.0, 0.04, 0.035, 0.03) == pytest.approx((0.04, -0.03))
    assert desired_sole_cop(0.0, 0.042, 0.1, 0.042, 0.0, 0.04, 0.035, 0.03) == pytest.approx((-0.035, 0.0))
    # A sole turned 90 deg: world +y is its forward axis, world +x its right.
    assert desired_sole_cop(0.01, 0.02, 0.0, 0.0, math.pi / 2, 0.04, 0.035, 0.03) == pytest.approx((0.02, -0.01))


def test_measured_cop_of_a_wrench():
    """A 50 N load 1 cm ahead and 2 cm left of the frame's origin has M_x = 1, M_y = -0.5 N m."""
    assert measured_sole_cop(50.0, 50.0 * 0.02, -50.0 * 0.01) == pytest.approx((0.01, 0.02))


def test_pressure_ahead_pitches_the_toe_up_and_pressure_left_rolls_the_left_edge_up():
    """CoP 1 cm ahead of the desired one under 50 N at D = 10: pitch rate -0.05 rad/s; 1 cm left: roll +0.05."""
    dp, dr = damping_rates(0.0, 0.0, 50.0, (0.01, 0.0), (0.0, 0.0), 10.0, 1.0)
    assert dp == pytest.approx(-0.05) and dr == pytest.approx(0.0)
    dp, dr = damping_rates(0.0, 0.0, 50.0, (0.0, 0.01), (0.0, 0.0), 10.0, 1.0)
    assert dp == pytest.approx(0.0) and dr == pytest.approx(0.05)


def test_angles_leak_back_to_level():
    """With the pressure where it should be the angles decay at angle / leak."""
    assert damping_rates(0.02, -0.01, 50.0, (0.0, 0.0), (0.0, 0.0), 10.0, 0.5) == pytest.approx((-0.04, 0.02))
