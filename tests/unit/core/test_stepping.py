"""Adaptive stepping's kernels (simreg_drake.core.stepping)."""

import math

import pytest

from simreg_drake.core.capture import support_reach
from simreg_drake.core.gait import LEFT, RIGHT
from simreg_drake.core.stepping import (StepBounds, adapted_radius, capture_point, clamp_outside_inner_boundary,
                                        clamp_to_step_bounds, predicted_capture_point, pushed_toward_stance,
                                        recovery_kicking_foot, shifted_target, within_step_bounds)

OMEGA = math.sqrt(9.8 / 0.27)
SOLE = (0.055, 0.04, 0.035)
BOUNDS = StepBounds(0.45, 0.25, 0.15)


def test_capture_point():
    """xi = x + xdot / omega."""
    assert capture_point(0.1, 0.6, OMEGA) == pytest.approx(0.1 + 0.6 / OMEGA)


def test_radius_grows_only_beyond_the_nominal_landing_point():
    """The radius of eq. (10) is kept until the capture point plus the margin passes the nominal landing point."""
    # Lift-off at x = 0, nominal radius 0.6 (landing at 0.6).
    assert adapted_radius(0.6, 0.5, 0.0, 0.02) == 0.6
    assert adapted_radius(0.6, 0.58, 0.0, 0.02) == pytest.approx(0.6)
    assert adapted_radius(0.6, 0.7, 0.0, 0.02) == pytest.approx(0.72)
    # A negative margin: the circle grows only once the capture point is that far beyond.
    assert adapted_radius(0.6, 0.61, 0.0, -0.02) == 0.6
    assert adapted_radius(0.6, 0.7, 0.0, -0.02) == pytest.approx(0.68)


def test_shifted_target_moves_forward_by_the_growth():
    """The eq. (6) target moves along +x by as much as the circle grew."""
    assert shifted_target(0.5, 0.04, 0.1) == pytest.approx((0.6, 0.04))


def test_step_bounds():
    """A landing point is within the bounds iff within max length along x and max width across of the pivot."""
    assert within_step_bounds(0.45, 0.25, 0.0, 0.0, BOUNDS)
    assert not within_step_bounds(0.451, 0.0, 0.0, 0.0, BOUNDS)
    assert not within_step_bounds(0.0, -0.26, 0.0, 0.0, BOUNDS)
    assert clamp_to_step_bounds(0.7, -0.4, 0.1, 0.0, BOUNDS) == pytest.approx((0.55, -0.25))
    assert clamp_to_step_bounds(0.2, 0.1, 0.1, 0.0, BOUNDS) == (0.2, 0.1)


def test_step_bounds_as_support_function():
    """The bounds' half extents give the capture bound its step reach: 0.45 m along x, 0.25 m across."""
    ext = BOUNDS.half_extents()
    assert support_reach(ext, 0.0) == pytest.approx(0.45)
    assert support_reach(ext, math.pi / 2) == pytest.approx(0.25)
    assert support_reach(ext, math.pi) == pytest.approx(0.45)


def test_inner_boundary_keeps_feet_apart():
    """A landing foot stays on its side of eq. (8)'s inner boundary: the soles never overlap or cross."""
    assert clamp_outside_inner_boundary(0.0, 0.045, False, 0.07) == pytest.approx(-0.025)
    assert clamp_outside_inner_boundary(-0.1, 0.045, False, 0.07) == -0.1
    assert clamp_outside_inner_boundary(0.0, -0.045, True, 0.07) == pytest.approx(0.025)


def test_push_toward_stance():
    """The capture point beyond the pivot sole's outer edge, away from the kicking foot."""
    # Right foot pivots at y = -0.045 (its outer edge at -0.08), the left foot kicks.
    assert pushed_toward_stance(-0.1, -0.045, True, 0.035, 0.0)
    assert not pushed_toward_stance(-0.07, -0.045, True, 0.035, 0.0)
    assert not pushed_toward_stance(0.2, -0.045, True, 0.035, 0.0)
    assert pushed_toward_stance(0.1, 0.045, False, 0.035, 0.0)


def test_recovery_foot_never_crosses():
    """Beyond a sole laterally the foot on that side steps; otherwise the foot farther from the capture point."""
    left, right = (0.3, 0.045), (0.0, -0.045)
    assert recovery_kicking_foot(0.3, -0.2, left, right, SOLE) == RIGHT
    assert recovery_kicking_foot(0.0, 0.2, left, right, SOLE) == LEFT
    # Ahead of the front (left) foot: the rear (right) foot steps.
    assert recovery_kicking_foot(0.5, 0.0, left, right, SOLE) == RIGHT
    # Behind the rear (right) foot: the front (left) foot steps.
    assert recovery_kicking_foot(-0.2, 0.0, left, right, SOLE) == LEFT


def test_predicted_capture_point_diverges_from_the_centre_of_pressure():
    """xi(t + dt) = p + (xi - p) e^(omega dt); at the centre of pressure it stays."""
    assert predicted_capture_point(0.1, 0.05, OMEGA, 0.15) == pytest.approx(0.05 + 0.05 * math.exp(OMEGA * 0.15))
    assert predicted_capture_point(0.05, 0.05, OMEGA, 0.3) == pytest.approx(0.05)
    assert predicted_capture_point(0.1, 0.05, OMEGA, -1.0) == pytest.approx(0.1)
