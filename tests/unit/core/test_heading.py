"""simreg_drake.core.heading: the realigned frame, rotated soles, their hull and separation, eq. (6)-(8), (10)-(11)."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from simreg_drake.config import WalkConfig
from simreg_drake.core.foot_location import iota, kicking_foot_target
from simreg_drake.core.gait import support_region
from simreg_drake.core.heading import (Pose2, angle_difference, arc_displacement, compose, disjoint_lateral_offset,
                                       feet_heading, inner_boundary_offset, interpolate_yaw, mean_angle,
                                       polygons_overlap, pose_distance, pose_swing_progress, posed_support_edges,
                                       posed_support_region, realigned_foot_target, realigned_reference,
                                       relative_pose, rotate, rotated_sole_edges, rotated_sole_polygon,
                                       rotation_matrix, separating_gap, sole_corners, timed_swing_progress, to_heading,
                                       to_world, wrap_angle)
from simreg_drake.core.polygon import Sole, inside_edges, project_edges, sole_edges, sole_polygon
from simreg_drake.core.swing import landing_radius, swing_progress

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
CFG = WalkConfig().validate()
SOLE = CFG.sole
TOE, HEEL, SIDE = SOLE
angle = st.floats(-20.0, 20.0)
coord = st.floats(-2.0, 2.0)
yaw45 = st.floats(-math.pi / 4, math.pi / 4)


def test_wrap_and_difference_of_angles():
    """Angles wrap into [-pi, pi); the signed difference takes the shorter way round; in-range angles are kept."""
    assert wrap_angle(math.pi) == -math.pi
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert wrap_angle(0.3) == 0.3 and wrap_angle(1e-20) == 1e-20
    assert angle_difference(math.radians(170), math.radians(-170)) == pytest.approx(math.radians(-20))
    assert angle_difference(math.radians(-170), math.radians(170)) == pytest.approx(math.radians(20))
    assert mean_angle(math.radians(170), math.radians(-170)) == pytest.approx(-math.pi)
    assert interpolate_yaw(math.radians(170), math.radians(-170), 0.5) == pytest.approx(-math.pi)
    assert interpolate_yaw(0.0, 1.0, 2.0) == 1.0


@FAST
@given(angle)
def test_wrapped_angles_stay_in_range_and_equivalent(a):
    """wrap_angle(a) is in [-pi, pi) and differs from a by a multiple of 2 pi."""
    w = wrap_angle(a)
    assert -math.pi <= w < math.pi
    k = (a - w) / (2 * math.pi)
    assert abs(k - round(k)) < 1e-9


def test_rotations_of_a_quarter_turn():
    """rotate and rotation_matrix turn +x onto +y by +90 deg."""
    assert rotate(1.0, 0.0, math.pi / 2) == pytest.approx((0.0, 1.0))
    assert rotation_matrix(math.pi / 2) @ np.array([1.0, 0.0]) == pytest.approx([0.0, 1.0])


@FAST
@given(coord, coord, angle, coord, coord)
def test_heading_frame_round_trip(x, y, yaw, px, py):
    """to_world inverts to_heading for any pose; relative_pose inverts compose."""
    pose = Pose2(x, y, yaw)
    u, w = to_heading(pose, px, py)
    assert to_world(pose, u, w) == pytest.approx((px, py), abs=1e-12)
    b = compose(pose, px, py, 0.4)
    assert relative_pose(pose, b) == pytest.approx((px, py, 0.4), abs=1e-12)


def test_heading_frame_of_a_pose_turned_left():
    """A point ahead of a pose facing +y is at +y of it in the world; a point at +x of it is to its right."""
    pose = Pose2(1.0, 2.0, math.pi / 2)
    assert to_world(pose, 0.5, 0.0) == pytest.approx((1.0, 2.5))
    assert to_heading(pose, 1.3, 2.0) == pytest.approx((0.0, -0.3))
    assert feet_heading(Pose2(0, 0.1, 0.2), Pose2(0, -0.1, 0.4)) == pytest.approx((0.0, 0.0, 0.3))


def test_arc_displacement_straight_and_quarter_circle():
    """Without turn the move is v t; a quarter turn at 1 m/s and pi/2 rad/s over 1 s ends at (2/pi, 2/pi)."""
    assert arc_displacement(0.2, 0.05, 0.0, 0.4) == pytest.approx((0.08, 0.02))
    r = 2.0 / math.pi
    assert arc_displacement(1.0, 0.0, math.pi / 2, 1.0) == pytest.approx((r, r))
    assert arc_displacement(0.0, 1.0, math.pi / 2, 1.0) == pytest.approx((-r, r))
    assert arc_displacement(1.0, 0.0, 1e-12, 1.0) == pytest.approx((1.0, 5e-13), rel=1e-9)


def test_sole_corners_at_yaw_zero_are_the_papers():
    """At yaw 0 the rotated sole is sole_polygon bit for bit, in the same order; its edges are sole_edges'."""
    corners = sole_corners(0.3, -0.045, 0.0, TOE, HEEL, SIDE)
    assert np.array_equal(np.array(corners), sole_polygon((0.3, -0.045), TOE, HEEL, SIDE))
    assert rotated_sole_edges(0.3, -0.045, 0.0, TOE, HEEL, SIDE) == sole_edges(0.3, -0.045, TOE, HEEL, SIDE)


def test_rotated_sole_corners_by_hand():
    """A sole turned +90 deg around (1, 2): the toe points to +y, the side to -x (hand-computed corners)."""
    corners = np.array(sole_corners(1.0, 2.0, math.pi / 2, TOE, HEEL, SIDE))
    expected = [[1.0 + SIDE, 2.0 + TOE], [1.0 - SIDE, 2.0 + TOE], [1.0 - SIDE, 2.0 - HEEL], [1.0 + SIDE, 2.0 - HEEL]]
    assert corners == pytest.approx(np.array(expected), abs=1e-15)
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    front_left = rotated_sole_polygon(Pose2(0.0, 0.0, math.radians(30)), SOLE)[1]
    assert front_left == pytest.approx([c * TOE - s * SIDE, s * TOE + c * SIDE])


def test_support_region_at_yaw_zero_is_the_papers():
    """posed_support_region at yaw 0 is core.gait.support_region's hull, vertex for vertex."""
    for left_down, right_down in ((True, True), (True, False), (False, True)):
        support = (0.0, 0.045, 0.3, -0.045, float(left_down), float(right_down))
        assert np.array_equal(posed_support_region((0.0, 0.045, 0.0), (0.3, -0.045, 0.0), left_down, right_down,
                                                   SOLE), support_region(support, TOE, HEEL, SIDE))
    with pytest.raises(ValueError):
        posed_support_region((0, 0, 0), (0, 0, 0), False, False, SOLE)


def test_hull_of_two_soles_turned_a_quarter_by_hand():
    """Two soles turned 90 deg side by side along x: the hull is one rectangle; projections land on its edges."""
    sole = Sole(0.05, 0.05, 0.02)  # a symmetric sole: turned 90 deg it spans x +-0.02, y +-0.05
    left, right = Pose2(-0.05, 0.0, math.pi / 2), Pose2(0.05, 0.0, math.pi / 2)
    hull = posed_support_region(left, right, True, True, sole)
    assert sorted(map(tuple, np.round(hull, 12))) == sorted([(-0.07, -0.05), (0.07, -0.05), (0.07, 0.05),
                                                             (-0.07, 0.05)])
    edges = posed_support_edges(left, right, True, True, sole)
    assert project_edges(edges, 0.0, 0.2) == pytest.approx((0.0, 0.05))
    assert project_edges(edges, 0.2, 0.2) == pytest.approx((0.07, 0.05))
    assert project_edges(edges, 0.01, -0.02) == (0.01, -0.02)
    assert inside_edges(edges, 0.069, 0.049) and not inside_edges(edges, 0.071, 0.0)


def test_projection_onto_a_sole_turned_45_deg_by_hand():
    """A point straight ahead of a 45-deg sole projects onto its toe edge at the hand-computed point."""
    sole = Sole(0.05, 0.05, 0.02)
    pose = Pose2(0.0, 0.0, math.pi / 4)
    edges = posed_support_edges(pose, pose, True, False, sole)
    # The point 0.1 m along the sole's axis is 0.05 m beyond its toe edge: it projects on the axis at the toe.
    q = to_world(pose, 0.1, 0.0)
    assert project_edges(edges, *q) == pytest.approx(to_world(pose, 0.05, 0.0))
    # A point beyond the front-left corner (diagonally out) projects onto that corner.
    q = to_world(pose, 0.08, 0.05)
    assert project_edges(edges, *q) == pytest.approx(to_world(pose, 0.05, 0.02))


def test_hull_of_a_straight_and_a_turned_sole_contains_both():
    """The double-support hull of a straight and a 30-deg sole contains every corner of both, and nothing far out."""
    left, right = Pose2(0.0, 0.05, math.radians(30)), Pose2(0.1, -0.05, 0.0)
    edges = posed_support_edges(left, right, True, True, SOLE)
    for pose in (left, right):
        for c in rotated_sole_polygon(pose, SOLE):
            assert inside_edges(edges, c[0], c[1], 1e-12)
    assert not inside_edges(edges, 0.0, 0.2)


def test_separating_gap_of_axis_aligned_rectangles():
    """Two unit squares 0.5 apart have a gap 0.5; overlapping by 0.25 have -0.25; touching 0."""
    a = [(0, 0), (1, 0), (1, 1), (0, 1)]
    assert separating_gap(a, [(x + 1.5, y) for x, y in a]) == pytest.approx(0.5)
    assert separating_gap(a, [(x + 0.75, y + 0.2) for x, y in a]) == pytest.approx(-0.25)
    assert separating_gap(a, [(x + 1.0, y) for x, y in a]) == pytest.approx(0.0)
    assert polygons_overlap(a, [(x + 0.75, y) for x, y in a])
    assert not polygons_overlap(a, [(x + 1.0, y) for x, y in a])


def test_separating_axis_of_a_diamond_is_its_own_edge():
    """A diamond beside a square's corner: no axis of the square separates them, the diamond's edge does."""
    square = [(0, 0), (1, 0), (1, 1), (0, 1)]
    d = 1.0 + 0.05 + 0.5 / math.sqrt(2)  # the diamond's centre on the diagonal, a gap 0.05 / sqrt(2) ... along it
    half = 0.5
    diamond = [(d + half, d), (d, d + half), (d - half, d), (d, d - half)]
    gap = separating_gap(square, diamond)
    assert gap > 0.0
    # Its own edge normal (1, 1) / sqrt(2): square reaches sqrt(2), the diamond starts at (2 d - half) / sqrt(2).
    assert gap == pytest.approx((2 * d - half) / math.sqrt(2) - math.sqrt(2))
    assert polygons_overlap(square, [(x - 0.2, y - 0.2) for x, y in diamond])


def test_disjoint_offset_at_yaw_zero_is_two_half_widths():
    """At yaw 0 the soles need two half widths (0.07 m, the paper's inner_boundary_offset_m) on either side."""
    assert disjoint_lateral_offset(0.0, SOLE, 1.0) == pytest.approx(2 * SIDE)
    assert disjoint_lateral_offset(0.0, SOLE, -1.0) == pytest.approx(CFG.inner_boundary_offset_m)


def test_disjoint_offset_by_hand_at_30_deg():
    """Left sole turned +30 deg: its heel swings in, side (1 + cos) + heel sin; turned -30 deg: its toe, toe sin."""
    a = math.radians(30)
    assert disjoint_lateral_offset(a, SOLE, 1.0) == pytest.approx(SIDE * (1 + math.cos(a)) + HEEL * math.sin(a))
    assert disjoint_lateral_offset(-a, SOLE, 1.0) == pytest.approx(SIDE * (1 + math.cos(a)) + TOE * math.sin(a))
    # The right foot is the mirror image.
    assert disjoint_lateral_offset(-a, SOLE, -1.0) == pytest.approx(disjoint_lateral_offset(a, SOLE, 1.0))


@FAST
@given(yaw45, st.floats(-0.3, 0.3), st.sampled_from([1.0, -1.0]))
def test_disjoint_offset_is_the_smallest_that_separates(yaw, du, side):
    """At the offset the turned sole is disjoint from the pivot at any fore-aft offset; 1 mm nearer, it overlaps at some."""
    off = disjoint_lateral_offset(yaw, SOLE, side)
    pivot = rotated_sole_polygon(Pose2(0, 0, 0), SOLE)
    assert separating_gap(pivot, rotated_sole_polygon(Pose2(du, side * off, yaw), SOLE)) >= -1e-12
    worst = min(separating_gap(pivot, rotated_sole_polygon(Pose2(u, side * (off - 0.001), yaw), SOLE))
                for u in np.linspace(-0.12, 0.12, 241))
    assert worst < 0.0


def test_inner_boundary_grows_with_the_yaw_and_is_the_config_at_zero():
    """Eq. (8)'s y-bar offset is the configured one at yaw 0 and grows with the largest yaw of the swing."""
    base = CFG.inner_boundary_offset_m
    assert inner_boundary_offset(base, (0.0, 0.0), SOLE) == base
    a = math.radians(20)
    grown = inner_boundary_offset(base, (0.0, a), SOLE)
    assert grown == pytest.approx(base + disjoint_lateral_offset(a, SOLE) - 2 * SIDE)
    assert inner_boundary_offset(base, (a / 2, a), SOLE) == grown
    assert inner_boundary_offset(0.1, (0.0,), SOLE) == 0.1


def test_realigned_reference_at_yaw_zero_is_eq_11_bit_for_bit():
    """Eq. (11) realigned with yaw 0 and s = (stride, 0) is (x_S + r s, y_S) exactly, as GaitTransition computes it."""
    sx, sy = 0.30023392121179265, -0.045
    assert realigned_reference((sx, sy, 0.0), CFG.stride_m, 0.0, CFG.r) == (sx + CFG.r * CFG.stride_m, sy)


def test_realigned_reference_turned_and_sideways():
    """Facing +y, a forward step puts the reference r s along +y; a leftward step r s along -x."""
    pivot = Pose2(1.0, 2.0, math.pi / 2)
    assert realigned_reference(pivot, 0.3, 0.0, 0.9) == pytest.approx((1.0, 2.27))
    assert realigned_reference(pivot, 0.0, 0.1, 0.9) == pytest.approx((0.91, 2.0))
    a = math.radians(30)
    assert realigned_reference(Pose2(0, 0, a), 0.2, 0.0, 0.5) == pytest.approx((0.1 * math.cos(a), 0.1 * math.sin(a)))


P = CFG.foot_location


def test_realigned_foot_target_at_yaw_zero_is_eq_6_8():
    """At yaw 0 the realigned eq. (6)-(8) gives kicking_foot_target's target (to rounding), both axes stepping."""
    args = dict(cx=0.35, cy=0.01, sx=0.42, sy=-0.06, dx=0.33, dy=0.02)
    pivot = Pose2(0.3, 0.045, 0.0)
    for hold in ((0.0, -0.045), (0.1, -0.05)):
        ref = kicking_foot_target(P, args["cx"], args["cy"], args["sx"], args["sy"], args["dx"], args["dy"],
                                  pivot.x, pivot.y, hold[0], hold[1], False)
        got = realigned_foot_target(P, pivot, (args["cx"], args["cy"]), (args["sx"], args["sy"]),
                                    (args["dx"], args["dy"]), hold, False, (0.0, 0.0), SOLE)
        assert got == pytest.approx(ref, abs=1e-15)


@FAST
@given(coord, coord, angle, st.floats(-0.2, 0.2), st.floats(-0.2, 0.2), st.floats(-0.2, 0.2), st.floats(-0.2, 0.2),
       st.floats(-0.2, 0.2), st.floats(-0.2, 0.2), st.booleans())
def test_realigned_foot_target_turns_with_the_frame(x, y, yaw, cu, cw, su, sw, du, dw, left):
    """Eq. (6)-(8) realigned are frame-invariant: turning the whole scene about the pivot turns the target with it."""
    # iota (eq. 7) at 0 is a switch: rounding in the turned frame may fall either side of it.
    assume(abs(iota(cu, su, du)) > 1e-9 and abs(iota(cw, sw, dw)) > 1e-9)
    pivot0, pivot = Pose2(0.0, 0.0, 0.0), Pose2(x, y, yaw)
    side = 1.0 if left else -1.0
    hold = (0.05, side * 0.1)
    local = realigned_foot_target(P, pivot0, (cu, cw), (su, sw), (du, dw), hold, left, (0.0,), SOLE)
    world = realigned_foot_target(P, pivot, to_world(pivot, cu, cw), to_world(pivot, su, sw),
                                  to_world(pivot, du, dw), to_world(pivot, *hold), left, (0.0,), SOLE)
    assert to_heading(pivot, *world) == pytest.approx(local, abs=1e-9)
    assert side * local[1] >= P.inner_boundary_offset_m - 1e-12


def test_realigned_foot_target_keeps_a_held_foot_outside_the_grown_boundary():
    """A held target inside the boundary grown by a 30-deg turn is put on it (the soles stay disjoint)."""
    pivot = Pose2(0.0, 0.0, 0.0)
    a = math.radians(30)
    hold = (0.0, 0.075)  # outside the 0.07 of yaw 0, inside the grown boundary
    target = realigned_foot_target(P, pivot, (0.0, 0.0), (0.0, 0.0), (0.0, 0.0), hold, True, (0.0, a), SOLE)
    offset = inner_boundary_offset(P.inner_boundary_offset_m, (0.0, a), SOLE, 1.0)
    assert target == pytest.approx((0.0, offset))
    assert not polygons_overlap(rotated_sole_polygon(pivot, SOLE), rotated_sole_polygon((*target, a), SOLE))


def test_pose_swing_progress_reduces_to_eq_10():
    """Without yaw, landing on the paper's circle, theta is swing_progress's; a turn in place progresses with yaw."""
    kick0, pivot_x, s = (0.0, -0.045), 0.3, 0.3
    landing = (pivot_x + s, -0.045, 0.0)
    radius = landing_radius(pivot_x, kick0[0], s)
    for foot in ((0.2, -0.045), (0.45, -0.04), (0.9, -0.045)):
        assert pose_swing_progress((*foot, 0.0), (*kick0, 0.0), landing, 0.05) == pytest.approx(
            swing_progress(foot, kick0, radius))
    turn = (0.0, 0.0, math.radians(20))
    assert pose_swing_progress((0.0, 0.0, math.radians(10)), (0.0, 0.0, 0.0), turn, 0.05) == pytest.approx(0.5)
    assert pose_swing_progress((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.05) == 1.0
    assert pose_distance((0, 0, 0), (0.03, 0.04, 0.0), 0.05) == pytest.approx(0.05)


@pytest.mark.parametrize("theta, elapsed, min_swing, expected", [
    (0.8, 0.05, 0.2, 0.25),    # the clock holds it: 0.05 / 0.2
    (0.1, 0.05, 0.2, 0.1),     # theta below the elapsed fraction: theta
    (1.0, 0.2, 0.2, 1.0),      # the minimum swing over: theta
    (1.0, 0.5, 0.2, 1.0),      # long after: theta (never above it)
    (0.6, 0.3, 0.2, 0.6),
    (1.0, 0.0, 0.2, 0.0),      # at lift-off: 0
    (0.9, -0.01, 0.2, 0.0),    # before lift-off (negative elapsed): 0, never negative
    (0.7, 0.1, 0.0, 0.7),      # no minimum swing: theta unchanged
    (0.7, -5.0, 0.0, 0.7),
    (0.3, 0.1, -1.0, 0.3),     # a negative minimum counts as none
])
def test_timed_swing_progress_is_theta_held_to_the_elapsed_fraction(theta, elapsed, min_swing, expected):
    """timed_swing_progress = min(theta, max(elapsed, 0) / min_swing); theta itself with min_swing_s <= 0."""
    assert timed_swing_progress(theta, elapsed, min_swing) == pytest.approx(expected, abs=1e-15)


def test_timed_swing_progress_rises_linearly_then_follows_theta():
    """Over a swing with theta = 1 from the start, theta rises as t / min_swing to 1 and stays there."""
    values = [timed_swing_progress(1.0, 0.01 * i, 0.2) for i in range(31)]
    for i, v in enumerate(values):
        assert v == pytest.approx(min(1.0, 0.01 * i / 0.2), abs=1e-15)
    assert all(b >= a for a, b in zip(values, values[1:]))
    assert timed_swing_progress(0.42, 123.0, 0.0) == 0.42  # exactly theta without a minimum
